//! Running the localizer over a sensor log: motion from the motion front-end, updates from
//! `landmarks`, `ranges` and laser lines, and errors against `truth` when the log has it.
//!
//! Records are processed in file order. All records with the same time stamp form one step;
//! after each step the pose and its covariance go to the trajectory, and a `truth` record of
//! that step is compared with it (the estimator never reads truth otherwise). Motion comes
//! from [`MotionFrontEnd`] with [`LocalizationParams::motion`], exactly as dead reckoning
//! does: the source is `encoders`, else `odometry`, else `control` (or the one
//! `motion.source` names), and records of the other motion types are skipped and counted.
//! The initial pose is [`initial_pose`] (without a `start` record, `[0, 0, 0]` with zero
//! covariance, as in `INTERFACES.md`).

use super::localizer::{LocalizationParams, LocalizationStats, Localizer};
use super::motion::OdometryStep;
use crate::filters::consistency_summary::nees_on_support;
use nalgebra::Vector3;
use sensorkit_core::angle::angle_diff;
use sensorkit_core::error::{Error, Result};
use sensorkit_core::geometry::Pose2;
use sensorkit_core::log::{Record, Stamped};
use sensorkit_core::map::{LandmarkKind, LandmarkMap};
use sensorkit_core::observation::{FeatureFrontEnd, LandmarkFrontEnd};
use sensorkit_core::trajectory::{Trajectory, TrajectoryPoint};
use sensorkit_core::uncertainty::Gaussian;
use sensorkit_sensors::laser::LineFrontEnd;
use sensorkit_sensors::odometry::{default_source, initial_pose, MotionFrontEnd, OdometrySource};

/// The error of the estimate against one `truth` record.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TruthError {
    /// Time (s).
    pub t: f64,
    /// `truth − estimate` over `(x, y, θ)`, heading differenced on the circle.
    pub error: Vector3<f64>,
    /// NEES of the error on the supported subspace of the covariance
    /// ([`nees_on_support`]), `None` when the covariance supports no direction.
    pub nees: Option<f64>,
    /// The degrees of freedom of `nees`: the rank of the covariance (3 when it is full).
    pub nees_dof: usize,
}

/// The result of [`localize`].
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Localization {
    /// The estimated trajectory with covariance, one pose per time step.
    pub trajectory: Trajectory,
    /// Counts and NIS.
    pub stats: LocalizationStats,
    /// Errors against the log's `truth` records.
    pub truth_errors: Vec<TruthError>,
    /// Records the localizer does not use (`scan`, `sonar`, and the odometry source not chosen).
    pub skipped_records: usize,
}

impl Localization {
    /// The position RMSE against truth, `√(mean ‖t_true − t_est‖²)`, or `None` without truth.
    pub fn ate_rmse(&self) -> Option<f64> {
        if self.truth_errors.is_empty() {
            return None;
        }
        let s: f64 = self.truth_errors.iter().map(|e| e.error[0].powi(2) + e.error[1].powi(2)).sum();
        Some((s / self.truth_errors.len() as f64).sqrt())
    }
}

/// Localizes along the log `records` against `map`, with the default front-ends: the log's
/// `landmarks` and `ranges` records ([`LandmarkFrontEnd`] with the parameters' default σ), and,
/// when the map has lines and [`LocalizationParams::scan_lines`] is set, split-and-merge lines
/// of every `scan` ([`LineFrontEnd`]). [`localize_with`] takes any other front-ends.
///
/// ```
/// use sensorkit::geometry::{Point2, Pose2};
/// use sensorkit::localization::{localize, LocalizationParams};
/// use sensorkit::map::{Landmark, LandmarkMap};
/// use sensorkit::log::{LandmarkObservation, Record, Stamped};
/// use nalgebra::{Matrix2, Matrix3};
///
/// let map = LandmarkMap::new(vec![Landmark::point(7, Point2::new(5.0, 0.0), Matrix2::zeros())])?;
/// let log = vec![
///     Stamped::new(0.0, Record::Start { pose: Pose2::identity(), cov: Some(Matrix3::identity() * 0.01) }),
///     Stamped::new(1.0, Record::Odometry { delta: Pose2::new(1.0, 0.0, 0.0), cov: None }),
///     Stamped::new(1.0, Record::Landmarks { observations: vec![
///         LandmarkObservation { range: 4.0, bearing: 0.0, id: Some(7) }], range_sigma: Some(0.05), bearing_sigma: None }),
/// ];
/// let out = localize(&log, &map, &LocalizationParams::default())?;
/// assert_eq!(out.stats.applied, 1);
/// assert!((out.trajectory.points.last().unwrap().pose.x - 1.0).abs() < 1e-9);
/// # Ok::<(), sensorkit::Error>(())
/// ```
pub fn localize(records: &[Stamped], map: &LandmarkMap, params: &LocalizationParams) -> Result<Localization> {
    let mut landmarks = LandmarkFrontEnd { range_sigma: params.range_sigma, bearing_sigma: params.bearing_sigma };
    let mut lines = LineFrontEnd::default();
    if params.scan_lines && map.of_kind(LandmarkKind::Line).next().is_some() {
        localize_with(records, map, params, &mut [&mut landmarks, &mut lines])
    } else {
        localize_with(records, map, params, &mut [&mut landmarks])
    }
}

/// Localizes along `records` against `map`, with motion from the motion front-end and
/// observations from `front_ends` (any sensors'), in record order. An error that stops the
/// run names the record.
pub fn localize_with(
    records: &[Stamped],
    map: &LandmarkMap,
    params: &LocalizationParams,
    front_ends: &mut [&mut dyn FeatureFrontEnd],
) -> Result<Localization> {
    let (mut motion, start) = motion_and_start(records, params)?;
    let source = motion.as_ref().map(|m| m.source()).unwrap_or(OdometrySource::Odometry);
    let mut loc = Localizer::new(map.clone(), *params, start)?;
    let mut out = Localization::default();
    let mut points = Vec::new();
    let mut last_t: Option<f64> = None;
    let mut truth: Option<Pose2> = None;
    let mut observations = Vec::new();
    for (i, s) in records.iter().enumerate() {
        let place = || format!("record {} (t = {})", i + 1, s.t);
        if !s.t.is_finite() {
            return Err(Error::invalid(format!("record {} has a non-finite time", i + 1)));
        }
        // Close step t0 first (its pose and truth belong to t0), then move over (t0, s.t].
        if let Some(t0) = last_t {
            if s.t > t0 {
                finish_step(&loc, t0, truth.take(), &mut points, &mut out)?;
            }
        }
        last_t = Some(last_t.map_or(s.t, |t0: f64| t0.max(s.t)));
        if let Some(front) = motion.as_mut() {
            if let Some(inc) = front.step(i, s)? {
                let step = OdometryStep { delta: inc.increment.mean, cov: inc.increment.cov };
                loc.predict(&step).map_err(|e| e.at(&place()))?;
            }
        }
        match &s.record {
            Record::Truth { pose } => truth = Some(*pose),
            Record::Robot(_) | Record::Start { .. } => {}
            Record::Encoders { .. } | Record::Odometry { .. } | Record::Control { .. } => {
                if !source.drives(&s.record) {
                    out.skipped_records += 1
                }
            }
            _ => {
                observations.clear();
                for front in front_ends.iter_mut() {
                    front.observe(s, &mut observations).map_err(|e| e.at(&place()))?;
                }
                if observations.is_empty() {
                    out.skipped_records += 1;
                }
                for o in &observations {
                    loc.observe(o).map_err(|e| e.at(&place()))?;
                }
            }
        }
    }
    if let Some(t0) = last_t {
        finish_step(&loc, t0, truth.take(), &mut points, &mut out)?;
    }
    out.trajectory = Trajectory::new(points)?;
    out.stats = loc.stats;
    Ok(out)
}

/// The motion front-end of `records` (the source `params` names, else the log's default) and
/// the filter's start state. A log without motion records has no front-end: it can still be
/// localized from its observations alone.
pub(crate) fn motion_and_start(
    records: &[Stamped],
    params: &LocalizationParams,
) -> Result<(Option<MotionFrontEnd>, Gaussian<3>)> {
    let motion = params
        .motion
        .source
        .or_else(|| default_source(records))
        .map(|source| MotionFrontEnd::with_source(source, &params.motion));
    let source = motion.as_ref().map(|m| m.source()).unwrap_or(OdometrySource::Odometry);
    let (start, _) = initial_pose(records, source)?;
    Ok((motion, Gaussian::new(start.mean.checked("start pose")?.to_vector(), start.cov)?))
}

fn finish_step(
    loc: &Localizer,
    t: f64,
    truth: Option<Pose2>,
    points: &mut Vec<TrajectoryPoint>,
    out: &mut Localization,
) -> Result<()> {
    let est = Pose2::from_vector(&loc.state.mean);
    points.push(TrajectoryPoint { t, pose: est, cov: Some(loc.state.cov) });
    if let Some(tp) = truth {
        let error = Vector3::new(tp.x - est.x, tp.y - est.y, angle_diff(tp.theta, est.theta));
        let (nees, nees_dof) = match nees_on_support(&error, &loc.state.cov) {
            Some((v, d)) => (Some(v), d),
            None => (None, 0),
        };
        out.truth_errors.push(TruthError { t, error, nees, nees_dof });
    }
    Ok(())
}
