//! A known map of landmarks: points, beacons and lines, each with a mean and a covariance.

use crate::error::{Error, Result};
use crate::uncertainty::covariance::validate_covariance;
use nalgebra::{Matrix2, Vector2};

/// What a landmark is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LandmarkKind {
    /// A point seen by range and bearing (mean `[x, y]`).
    Point,
    /// A beacon seen by range only (mean `[x, y]`).
    Beacon,
    /// A wall line (mean `[ρ, α]`).
    Line,
}

impl LandmarkKind {
    /// The name used in map files: `point`, `beacon`, `line`.
    pub fn name(&self) -> &'static str {
        match self {
            LandmarkKind::Point => "point",
            LandmarkKind::Beacon => "beacon",
            LandmarkKind::Line => "line",
        }
    }
}

/// One landmark of a map, in the world frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Landmark {
    /// Identity (as in the logs' `id` fields).
    pub id: u64,
    /// Kind.
    pub kind: LandmarkKind,
    /// `[x, y]` for points and beacons, `[ρ, α]` for lines.
    pub mean: Vector2<f64>,
    /// Covariance of the mean (zero for a surveyed landmark).
    pub cov: Matrix2<f64>,
}

/// A map of landmarks with unique ids.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct LandmarkMap {
    /// The landmarks.
    pub landmarks: Vec<Landmark>,
}

impl LandmarkMap {
    /// A map; ids must be unique, means finite and covariances valid.
    pub fn new(landmarks: Vec<Landmark>) -> Result<Self> {
        let mut ids: Vec<u64> = landmarks.iter().map(|l| l.id).collect();
        ids.sort_unstable();
        if let Some(w) = ids.windows(2).find(|w| w[0] == w[1]) {
            return Err(Error::invalid(format!("map has landmark id {} twice", w[0])));
        }
        for l in &landmarks {
            if !l.mean.iter().all(|v| v.is_finite()) {
                return Err(Error::invalid(format!("landmark {} has a non-finite mean", l.id)));
            }
            validate_covariance(&l.cov, &format!("of landmark {}", l.id))?;
        }
        Ok(LandmarkMap { landmarks })
    }

    /// The landmark with `id`, if any.
    pub fn get(&self, id: u64) -> Option<&Landmark> {
        self.landmarks.iter().find(|l| l.id == id)
    }

    /// The landmarks of one kind.
    pub fn of_kind(&self, kind: LandmarkKind) -> impl Iterator<Item = &Landmark> {
        self.landmarks.iter().filter(move |l| l.kind == kind)
    }
}
