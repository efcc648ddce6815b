//! Running the localizer over a sensor log: motion from `odometry` and `control` records,
//! updates from `landmarks` and `ranges`, and errors against `truth` when the log has it.
//!
//! Records are processed in file order. All records with the same time stamp form one step;
//! after each step the pose and its covariance go to the trajectory, and a `truth` record of
//! that step is compared with it (the estimator never reads truth otherwise). A `control`
//! record is applied over the time to the next record. `encoders` records go through the
//! differential-drive model of [`crate::odometry`] (arc form, per-wheel noise of the `robot`
//! record, else `k = 1e-3 m²/m`). When a log has both `encoders` and `odometry`, the encoders
//! are used and the `odometry` records skipped, unless [`LocalizationParams::source`] says
//! otherwise. Without a `start` record the robot starts at `[0, 0, 0]` with zero covariance
//! (as in `INTERFACES.md`).

use super::localizer::{LocalizationParams, LocalizationStats, Localizer};
use super::map::LandmarkMap;
use super::motion::{velocity_step, OdometryStep};
use crate::angle::angle_diff;
use crate::error::{Error, Result};
use crate::filters::consistency::nees;
use crate::geometry::Pose2;
use crate::laser::lines::{extract_lines, LineExtractionParams};
use crate::log::{OdometryNoise, Record, Stamped};
use crate::odometry::{
    increment_covariance_from_wheels, tick_delta, CounterWidth, DifferentialDrive, OdometrySource, PoseUpdateForm,
};
use crate::trajectory::{Trajectory, TrajectoryPoint};
use crate::uncertainty::Gaussian;
use nalgebra::{Matrix3, Vector3};

/// The error of the estimate against one `truth` record.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TruthError {
    /// Time (s).
    pub t: f64,
    /// `truth − estimate` over `(x, y, θ)`, heading differenced on the circle.
    pub error: Vector3<f64>,
    /// NEES of the error, when the covariance is positive definite.
    pub nees: Option<f64>,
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

/// Localizes along the log `records` against `map`.
///
/// ```
/// use sensorkit::geometry::Pose2;
/// use sensorkit::localization::{localize, Landmark, LandmarkKind, LandmarkMap, LocalizationParams};
/// use sensorkit::log::{LandmarkObservation, Record, Stamped};
/// use nalgebra::{Matrix2, Matrix3, Vector2};
///
/// let map = LandmarkMap::new(vec![Landmark { id: 7, kind: LandmarkKind::Point,
///     mean: Vector2::new(5.0, 0.0), cov: Matrix2::zeros() }])?;
/// let log = vec![
///     Stamped { t: 0.0, record: Record::Start { pose: Pose2::identity(), cov: Some(Matrix3::identity() * 0.01) } },
///     Stamped { t: 1.0, record: Record::Odometry { delta: Pose2::new(1.0, 0.0, 0.0), cov: None } },
///     Stamped { t: 1.0, record: Record::Landmarks { observations: vec![
///         LandmarkObservation { range: 4.0, bearing: 0.0, id: Some(7) }], range_sigma: Some(0.05), bearing_sigma: None } },
/// ];
/// let out = localize(&log, &map, &LocalizationParams::default())?;
/// assert_eq!(out.stats.applied, 1);
/// assert!((out.trajectory.points.last().unwrap().pose.x - 1.0).abs() < 1e-9);
/// # Ok::<(), sensorkit::Error>(())
/// ```
pub fn localize(records: &[Stamped], map: &LandmarkMap, params: &LocalizationParams) -> Result<Localization> {
    let start = records.iter().find_map(|s| match &s.record {
        Record::Start { pose, cov } => Some((*pose, cov.unwrap_or_else(Matrix3::zeros))),
        _ => None,
    });
    let (pose, cov) = start.unwrap_or((Pose2::identity(), Matrix3::zeros()));
    let mut loc = Localizer::new(map, *params, Gaussian::new(pose.checked("start pose")?.to_vector(), cov)?)?;
    let mut out = Localization::default();
    let mut points = Vec::new();
    let mut wheelbase: Option<f64> = None;
    let source = params.source.or_else(|| crate::odometry::default_source(records));
    let mut drive: Option<(DifferentialDrive, CounterWidth, OdometryNoise)> = None;
    let mut last_ticks: Option<(i64, i64)> = None;
    // The active control (speed, turn rate) and when it was last integrated.
    let mut control: Option<(f64, f64)> = None;
    let mut last_t: Option<f64> = None;
    let mut truth: Option<Pose2> = None;
    let use_lines = params.scan_lines && map.of_kind(super::map::LandmarkKind::Line).next().is_some();
    let line_params = LineExtractionParams::default();
    for (i, s) in records.iter().enumerate() {
        if !s.t.is_finite() {
            return Err(Error::invalid(format!("record {} has a non-finite time", i + 1)));
        }
        // Close step t0 first (its pose and truth belong to t0), then integrate the active
        // control over (t0, s.t].
        if let Some(t0) = last_t {
            if s.t != t0 {
                finish_step(&loc, t0, truth.take(), &mut points, &mut out)?;
            }
        }
        if let (Some((v, w)), Some(t0)) = (control, last_t) {
            if s.t > t0 {
                loc.predict(&velocity_step(v, w, s.t - t0, &params.velocity_noise)?)?;
            }
        }
        last_t = Some(last_t.map_or(s.t, |t0: f64| t0.max(s.t)));
        match &s.record {
            Record::Start { .. } => {}
            Record::Robot(r) => {
                wheelbase = Some(r.wheelbase);
                if source == Some(OdometrySource::Encoders) {
                    let dd = DifferentialDrive::from_robot(r)?;
                    let noise = r.odometry_noise.unwrap_or(OdometryNoise { k_left: 1e-3, k_right: 1e-3 });
                    drive = Some((dd, CounterWidth::from_bits(r.encoder_bits)?, noise));
                }
            }
            Record::Encoders { left, right } if source == Some(OdometrySource::Encoders) => {
                let (dd, width, noise) = drive
                    .ok_or_else(|| Error::invalid(format!("record {}: encoders before any robot record", i + 1)))?;
                if let Some((l0, r0)) = last_ticks {
                    let wheels = dd.wheel_distances(tick_delta(l0, *left, width), tick_delta(r0, *right, width));
                    let form = PoseUpdateForm::Arc;
                    let delta = crate::odometry::increment_from_wheels(&wheels, dd.wheelbase, form);
                    let cov = increment_covariance_from_wheels(&wheels, dd.wheelbase, form, &noise);
                    loc.predict(&OdometryStep { delta, cov })?;
                }
                last_ticks = Some((*left, *right));
            }
            Record::Odometry { delta, cov } if source != Some(OdometrySource::Encoders) => {
                let cov = cov.unwrap_or_else(|| params.odometry_noise.covariance(delta));
                loc.predict(&OdometryStep { delta: delta.checked("odometry delta")?, cov })?;
            }
            Record::Control { speed, steering, omega } => {
                let w = match (omega, steering) {
                    (Some(w), _) => *w,
                    (None, Some(st)) => {
                        let b = wheelbase.ok_or_else(|| {
                            Error::invalid(format!(
                                "record {}: steering control needs a robot record with the wheelbase",
                                i + 1
                            ))
                        })?;
                        speed * st.tan() / b
                    }
                    (None, None) => 0.0,
                };
                control = Some((*speed, w));
            }
            Record::Landmarks { observations, range_sigma, bearing_sigma } => {
                let noise = loc.range_bearing_noise(*range_sigma, *bearing_sigma)?;
                for o in observations {
                    loc.observe_point(o.range, o.bearing, o.id, &noise)?;
                }
            }
            Record::Ranges { observations, range_sigma } => {
                let var = loc.range_variance(*range_sigma)?;
                for o in observations {
                    loc.observe_range(o.id, o.range, var)?;
                }
            }
            Record::Truth { pose } => truth = Some(*pose),
            Record::Scan(scan) if use_lines => {
                for seg in extract_lines(scan, &line_params).segments {
                    // The line in the robot frame, its covariance through the mounting transform.
                    let j = seg.line.transform_jacobians(&scan.sensor_pose).wrt_line;
                    let line_in_robot = seg.line.transform(&scan.sensor_pose);
                    loc.observe_line_nearest(&line_in_robot, &(j * seg.cov * j.transpose()))?;
                }
            }
            Record::Encoders { .. }
            | Record::Odometry { .. }
            | Record::Scan(_)
            | Record::Sonar { .. }
            | Record::SonarImage(_) => out.skipped_records += 1,
        }
    }
    if let Some(t0) = last_t {
        finish_step(&loc, t0, truth.take(), &mut points, &mut out)?;
    }
    out.trajectory = Trajectory::new(points)?;
    out.stats = loc.stats;
    Ok(out)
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
        out.truth_errors.push(TruthError { t, error, nees: nees(&error, &loc.state.cov).ok() });
    }
    Ok(())
}
