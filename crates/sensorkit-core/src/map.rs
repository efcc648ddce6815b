//! A map of landmarks: points, beacons and lines, each with its geometry and a covariance.
//!
//! This is the map a localizer works against and the map SLAM estimates. The geometry is an
//! enum, so a point and a line cannot be confused; [`Landmark::mean`] gives the 2-vector the
//! covariance is over (`[x, y]` or `[ρ, α]`). Look-up by id is a hash map.

use crate::error::{Error, Result};
use crate::geometry::{Line2, Point2};
use crate::uncertainty::covariance::validate_covariance;
use nalgebra::{Matrix2, Vector2};
use std::collections::HashMap;

/// What a landmark is, without its geometry (for filtering and file names).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum LandmarkKind {
    /// A point seen by range and bearing.
    Point,
    /// A beacon seen by range only.
    Beacon,
    /// A wall line.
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

/// A landmark's geometry in the world frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LandmarkGeometry {
    /// A point landmark (a corner, a tree), seen by range and bearing.
    Point(Point2),
    /// A beacon, seen by range only.
    Beacon(Point2),
    /// A wall line in Hessian normal form.
    Line(Line2),
}

/// One landmark of a map, in the world frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Landmark {
    /// Identity (as in the logs' `id` fields).
    pub id: u64,
    /// Where it is.
    pub geometry: LandmarkGeometry,
    /// Covariance of [`Landmark::mean`] (zero for a surveyed landmark).
    pub cov: Matrix2<f64>,
}

impl Landmark {
    /// A point landmark.
    pub fn point(id: u64, at: Point2, cov: Matrix2<f64>) -> Self {
        Landmark { id, geometry: LandmarkGeometry::Point(at), cov }
    }

    /// A beacon.
    pub fn beacon(id: u64, at: Point2, cov: Matrix2<f64>) -> Self {
        Landmark { id, geometry: LandmarkGeometry::Beacon(at), cov }
    }

    /// A wall line.
    pub fn line(id: u64, line: Line2, cov: Matrix2<f64>) -> Self {
        Landmark { id, geometry: LandmarkGeometry::Line(line), cov }
    }

    /// A landmark of `kind` from the 2-vector of a map file: `[x, y]` for points and beacons,
    /// `[ρ, α]` for lines.
    pub fn from_mean(id: u64, kind: LandmarkKind, mean: Vector2<f64>, cov: Matrix2<f64>) -> Self {
        let geometry = match kind {
            LandmarkKind::Point => LandmarkGeometry::Point(Point2::new(mean.x, mean.y)),
            LandmarkKind::Beacon => LandmarkGeometry::Beacon(Point2::new(mean.x, mean.y)),
            LandmarkKind::Line => LandmarkGeometry::Line(Line2::new(mean.x, mean.y)),
        };
        Landmark { id, geometry, cov }
    }

    /// Its kind.
    pub fn kind(&self) -> LandmarkKind {
        match self.geometry {
            LandmarkGeometry::Point(_) => LandmarkKind::Point,
            LandmarkGeometry::Beacon(_) => LandmarkKind::Beacon,
            LandmarkGeometry::Line(_) => LandmarkKind::Line,
        }
    }

    /// The 2-vector its covariance is over: `[x, y]` for points and beacons, `[ρ, α]` for lines.
    pub fn mean(&self) -> Vector2<f64> {
        match self.geometry {
            LandmarkGeometry::Point(p) | LandmarkGeometry::Beacon(p) => Vector2::new(p.x, p.y),
            LandmarkGeometry::Line(l) => Vector2::new(l.rho, l.alpha),
        }
    }

    /// The position of a point or beacon (`None` for a line).
    pub fn position(&self) -> Option<Point2> {
        match self.geometry {
            LandmarkGeometry::Point(p) | LandmarkGeometry::Beacon(p) => Some(p),
            LandmarkGeometry::Line(_) => None,
        }
    }

    fn validate(&self) -> Result<()> {
        if !self.mean().iter().all(|v| v.is_finite()) {
            return Err(Error::invalid(format!("landmark {} has a non-finite mean", self.id)));
        }
        validate_covariance(&self.cov, &format!("of landmark {}", self.id))?;
        Ok(())
    }
}

/// A map of landmarks with unique ids, in insertion order, looked up by id in O(1).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct LandmarkMap {
    landmarks: Vec<Landmark>,
    index: HashMap<u64, usize>,
}

impl LandmarkMap {
    /// A map; ids must be unique, means finite and covariances valid.
    pub fn new(landmarks: Vec<Landmark>) -> Result<Self> {
        let mut map = LandmarkMap { landmarks: Vec::with_capacity(landmarks.len()), index: HashMap::new() };
        for l in landmarks {
            map.insert(l)?;
        }
        Ok(map)
    }

    /// Adds a landmark; fails when its id is taken or it is not valid.
    pub fn insert(&mut self, landmark: Landmark) -> Result<()> {
        if self.index.contains_key(&landmark.id) {
            return Err(Error::invalid(format!("map has landmark id {} twice", landmark.id)));
        }
        landmark.validate()?;
        self.index.insert(landmark.id, self.landmarks.len());
        self.landmarks.push(landmark);
        Ok(())
    }

    /// Removes and returns the landmark with `id`, if any (the order of the others is kept).
    pub fn remove(&mut self, id: u64) -> Option<Landmark> {
        let i = self.index.remove(&id)?;
        let removed = self.landmarks.remove(i);
        for slot in self.index.values_mut() {
            if *slot > i {
                *slot -= 1;
            }
        }
        Some(removed)
    }

    /// Replaces the landmark with the same id (e.g. after an estimate moved it).
    pub fn update(&mut self, landmark: Landmark) -> Result<()> {
        landmark.validate()?;
        let i = *self.index.get(&landmark.id).ok_or_else(|| Error::invalid(format!("no landmark {}", landmark.id)))?;
        self.landmarks[i] = landmark;
        Ok(())
    }

    /// The landmarks, in insertion order.
    pub fn landmarks(&self) -> &[Landmark] {
        &self.landmarks
    }

    /// Number of landmarks.
    pub fn len(&self) -> usize {
        self.landmarks.len()
    }

    /// True when the map has no landmark.
    pub fn is_empty(&self) -> bool {
        self.landmarks.is_empty()
    }

    /// The landmark with `id`, if any.
    pub fn get(&self, id: u64) -> Option<&Landmark> {
        self.index.get(&id).map(|&i| &self.landmarks[i])
    }

    /// The landmarks of one kind.
    pub fn of_kind(&self, kind: LandmarkKind) -> impl Iterator<Item = &Landmark> {
        self.landmarks.iter().filter(move |l| l.kind() == kind)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn maps_look_up_insert_and_remove_by_id() {
        let z = Matrix2::zeros();
        let mut map = LandmarkMap::new(vec![
            Landmark::point(3, Point2::new(1.0, 2.0), z),
            Landmark::line(7, Line2::new(4.0, 0.5), z),
            Landmark::beacon(9, Point2::new(-1.0, 0.0), z),
        ])
        .unwrap();
        assert_eq!(map.get(7).unwrap().kind(), LandmarkKind::Line);
        assert_eq!(map.get(7).unwrap().mean(), Vector2::new(4.0, 0.5));
        assert_eq!(map.get(3).unwrap().position(), Some(Point2::new(1.0, 2.0)));
        assert!(map.insert(Landmark::point(9, Point2::new(0.0, 0.0), z)).is_err());
        assert_eq!(map.remove(3).unwrap().id, 3);
        assert!(map.get(3).is_none());
        assert_eq!(map.get(9).unwrap().id, 9);
        assert_eq!(map.of_kind(LandmarkKind::Beacon).count(), 1);
        assert_eq!(map.len(), 2);
        let bad = Landmark::point(11, Point2::new(f64::NAN, 0.0), z);
        assert!(map.insert(bad).is_err());
        assert!(LandmarkMap::new(vec![Landmark::beacon(1, Point2::new(0.0, 0.0), -Matrix2::identity())]).is_err());
        let mut moved = *map.get(9).unwrap();
        moved.geometry = LandmarkGeometry::Beacon(Point2::new(5.0, 5.0));
        map.update(moved).unwrap();
        assert_eq!(map.get(9).unwrap().position(), Some(Point2::new(5.0, 5.0)));
    }
}
