//! Absolute trajectory error.

use super::align::align_se2;
use super::matching::match_by_time;
use super::stats::ErrorStats;
use sensorkit_core::error::{Error, Result};
use sensorkit_core::geometry::{Point2, Pose2};
use sensorkit_core::trajectory::Trajectory;

/// Options of [`ate`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AteParams {
    /// Largest time difference of a match (s) (default 0.01).
    pub max_dt: f64,
    /// Align the estimate to the reference first (SE(2), no scale) (default false).
    pub align: bool,
}

impl Default for AteParams {
    fn default() -> Self {
        AteParams { max_dt: 0.01, align: false }
    }
}

/// The absolute trajectory error.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AteResult {
    /// Statistics of the position errors `‖t_ref − t_est‖` (m).
    pub translation: ErrorStats,
    /// Number of matched pose pairs.
    pub matched: usize,
    /// The alignment `reference_from_estimate` applied (identity without `align`).
    pub alignment: Pose2,
}

/// The ATE of `estimate` against `reference`: match by time, optionally align, and take the
/// position errors `eᵢ = ‖t_ref,i − (A ⊕ est_i).t‖`.
///
/// ```
/// use sensorkit::eval::{ate, AteParams};
/// use sensorkit::geometry::Pose2;
/// use sensorkit::trajectory::{Trajectory, TrajectoryPoint};
/// let p = |t: f64, x: f64, y: f64| TrajectoryPoint { t, pose: Pose2::new(x, y, 0.0), cov: None };
/// let reference = Trajectory::new(vec![p(0.0, 0.0, 0.0), p(1.0, 1.0, 0.0)])?;
/// let estimate = Trajectory::new(vec![p(0.0, 0.0, 0.3), p(1.0, 1.0, 0.3)])?;
/// let r = ate(&reference, &estimate, &AteParams::default())?;
/// assert!((r.translation.rmse - 0.3).abs() < 1e-12 && r.matched == 2);
/// # Ok::<(), sensorkit::Error>(())
/// ```
///
/// Errors: no matched pose, a non-finite `max_dt`, or an alignment that is undetermined (fewer
/// than 2 matches, or all matched estimates at one point).
pub fn ate(reference: &Trajectory, estimate: &Trajectory, params: &AteParams) -> Result<AteResult> {
    if !(params.max_dt >= 0.0 && params.max_dt.is_finite()) {
        return Err(Error::invalid(format!("max_dt {} must be finite and ≥ 0", params.max_dt)));
    }
    let pairs = match_by_time(reference, estimate, params.max_dt);
    if pairs.is_empty() {
        return Err(Error::invalid(format!("no reference pose has an estimate within {} s", params.max_dt)));
    }
    let est: Vec<Point2> = pairs.iter().map(|&(_, j)| pose_point(&estimate.points[j].pose)).collect();
    let refp: Vec<Point2> = pairs.iter().map(|&(i, _)| pose_point(&reference.points[i].pose)).collect();
    let alignment = if params.align {
        align_se2(&est, &refp).ok_or_else(|| Error::invalid("alignment needs at least 2 distinct matched positions"))?
    } else {
        Pose2::identity()
    };
    let errors: Vec<f64> = est.iter().zip(&refp).map(|(p, q)| (q - alignment.transform_point(p)).norm()).collect();
    let translation = ErrorStats::of(&errors).ok_or_else(|| Error::invalid("no matched poses"))?;
    Ok(AteResult { translation, matched: pairs.len(), alignment })
}

pub(super) fn pose_point(p: &Pose2) -> Point2 {
    Point2::new(p.x, p.y)
}
