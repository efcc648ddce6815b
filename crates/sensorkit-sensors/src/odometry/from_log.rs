//! The motion front-end of every command and estimator: a log's `encoders`, `odometry` or
//! `control` records become increments with covariance ([`MotionFrontEnd`]), with the error
//! models of [`crate::odometry::noise`] and one set of defaults ([`DeadReckoningParams`]).
//! [`dead_reckon_log`] compounds them with [`crate::odometry::dead_reckon`]. Every input is
//! validated once here.

use super::dead_reckoning::{dead_reckon, TimedIncrement};
use super::differential::{increment_from_wheels, DifferentialDrive, PoseUpdateForm};
use super::noise::{
    increment_covariance_ackermann, increment_covariance_from_wheels, increment_covariance_synchro, ControlNoise,
    IncrementNoise,
};
use super::ticks::{tick_delta, CounterWidth};
use super::velocity::{ackermann_motion, synchro_motion};
use nalgebra::Matrix3;
use sensorkit_core::error::{ensure_finite, ensure_positive, Error, Result};
use sensorkit_core::geometry::Pose2;
use sensorkit_core::log::{OdometryNoise, Record, RobotParams, Stamped};
use sensorkit_core::trajectory::Trajectory;
use sensorkit_core::uncertainty::covariance::validate_covariance;
use sensorkit_core::uncertainty::UncertainPose2;

/// Which records drive the dead reckoning of a log.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OdometrySource {
    /// `encoders` records with the `robot` parameters (differential drive).
    Encoders,
    /// `odometry` increments.
    Odometry,
    /// `control` records: speed with steering (Ackermann) or turn rate (synchro drive).
    Control,
}

impl OdometrySource {
    /// True when `record` is a motion record of this source.
    pub fn drives(&self, record: &Record) -> bool {
        matches!(
            (record, self),
            (Record::Encoders { .. }, OdometrySource::Encoders)
                | (Record::Odometry { .. }, OdometrySource::Odometry)
                | (Record::Control { .. }, OdometrySource::Control)
        )
    }

    /// The names of the sources, the record types: `encoders`, `odometry`, `control`.
    pub const NAMES: [&'static str; 3] = ["encoders", "odometry", "control"];

    /// The source of a name of [`OdometrySource::NAMES`].
    pub fn from_name(name: &str) -> Option<Self> {
        [OdometrySource::Encoders, OdometrySource::Odometry, OdometrySource::Control]
            .into_iter()
            .find(|s| s.name() == name)
    }

    /// The record type name.
    pub fn name(&self) -> &'static str {
        match self {
            OdometrySource::Encoders => "encoders",
            OdometrySource::Odometry => "odometry",
            OdometrySource::Control => "control",
        }
    }
}

/// How to dead-reckon a log.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DeadReckoningParams {
    /// Pose-update form for encoders. Default [`PoseUpdateForm::Arc`].
    pub form: PoseUpdateForm,
    /// Source; `None` picks `encoders`, else `odometry`, else `control`, whichever the log has.
    pub source: Option<OdometrySource>,
    /// Per-wheel noise when the `robot` record has no `odometry_noise`.
    /// Default `k_left = k_right = 1e-4` m²/m (σ = 1 cm after 1 m on each wheel).
    pub default_wheel_noise: OdometryNoise,
    /// Noise of `odometry` increments that carry no `cov`. Default [`IncrementNoise::default`].
    pub increment_noise: IncrementNoise,
    /// Noise of `control` records. Default [`ControlNoise::default`].
    pub control_noise: ControlNoise,
}

impl Default for DeadReckoningParams {
    fn default() -> Self {
        DeadReckoningParams {
            form: PoseUpdateForm::Arc,
            source: None,
            default_wheel_noise: OdometryNoise { k_left: 1e-4, k_right: 1e-4 },
            increment_noise: IncrementNoise::default(),
            control_noise: ControlNoise::default(),
        }
    }
}

/// The result of [`dead_reckon_log`].
#[derive(Debug, Clone, PartialEq)]
pub struct DeadReckoning {
    /// The trajectory with covariance.
    pub trajectory: Trajectory,
    /// The source that was used.
    pub source: OdometrySource,
    /// Number of motion records integrated.
    pub steps: usize,
    /// What was assumed or skipped, for the user.
    pub warnings: Vec<String>,
}

/// The source a log would use by default: `encoders`, else `odometry`, else `control`.
pub fn default_source(records: &[Stamped]) -> Option<OdometrySource> {
    let has = |f: fn(&Record) -> bool| records.iter().any(|s| f(&s.record));
    if has(|r| matches!(r, Record::Encoders { .. })) {
        Some(OdometrySource::Encoders)
    } else if has(|r| matches!(r, Record::Odometry { .. })) {
        Some(OdometrySource::Odometry)
    } else if has(|r| matches!(r, Record::Control { .. })) {
        Some(OdometrySource::Control)
    } else {
        None
    }
}

/// The motion front-end: turns a log's `encoders`, `odometry` or `control` records into pose
/// increments with covariance, record by record, with one set of documented defaults
/// ([`DeadReckoningParams`]). Dead reckoning ([`dead_reckon_log`]), localization and SLAM all
/// take their motion from it, so that their predictions are the same.
///
/// - `encoders`: tick increments (unwrapped for `encoder_bits`) through the course's model and
///   the per-wheel noise of the `robot` record (or `default_wheel_noise`). The `robot` record
///   must come before the first `encoders` record and have positive diameter, resolution,
///   gear ratio and wheelbase.
/// - `odometry`: the increments, with their `cov` or [`IncrementNoise`].
/// - `control`: each record applied from its time until the next record of any type (so that
///   there is a pose at every record in between); `steering` needs a `robot` record with a
///   positive wheelbase, and the speed is that of the reference point (the rear-axle centre).
///
/// Records of other types pass through without an increment, except that they end the
/// interval of the control in force. A time that goes back is held at the latest time (with
/// one warning), so that increments keep the file order with non-decreasing stamps.
#[derive(Debug, Clone)]
pub struct MotionFrontEnd {
    params: DeadReckoningParams,
    source: OdometrySource,
    robot: Option<RobotParams>,
    drive: Option<(DifferentialDrive, CounterWidth, OdometryNoise)>,
    last_ticks: Option<(i64, i64)>,
    /// The control in force: (start time, speed, steering, omega).
    pending_control: Option<(f64, f64, Option<f64>, Option<f64>)>,
    latest_t: f64,
    first_motion_t: Option<f64>,
    warned_time: bool,
    warned_noise: bool,
    warnings: Vec<String>,
}

impl MotionFrontEnd {
    /// A front-end for `records` (the source is `params.source`, else the log's
    /// [`default_source`]); fails when the log has no motion records at all.
    pub fn new(records: &[Stamped], params: &DeadReckoningParams) -> Result<Self> {
        let source = params
            .source
            .or_else(|| default_source(records))
            .ok_or_else(|| Error::invalid("the log has no encoders, odometry or control records"))?;
        Ok(Self::with_source(source, params))
    }

    /// A front-end that reads motion from `source`.
    pub fn with_source(source: OdometrySource, params: &DeadReckoningParams) -> Self {
        MotionFrontEnd {
            params: *params,
            source,
            robot: None,
            drive: None,
            last_ticks: None,
            pending_control: None,
            latest_t: f64::NEG_INFINITY,
            first_motion_t: None,
            warned_time: false,
            warned_noise: false,
            warnings: Vec::new(),
        }
    }

    /// The source in use.
    pub fn source(&self) -> OdometrySource {
        self.source
    }

    /// The time of the first record of the source seen so far.
    pub fn first_motion_time(&self) -> Option<f64> {
        self.first_motion_t
    }

    /// What was assumed or skipped, for the user.
    pub fn warnings(&self) -> &[String] {
        &self.warnings
    }

    /// Takes the next record (`index` is its zero-based position, for messages) and returns the
    /// increment that ends at it, if any: the control in force over the interval up to this
    /// record, or this record's own `encoders` / `odometry` increment.
    pub fn step(&mut self, index: usize, s: &Stamped) -> Result<Option<TimedIncrement>> {
        let at = || format!("record {} (t = {})", index + 1, s.t);
        ensure_finite(s.t, "record time").map_err(|e| Error::invalid(format!("{}: {e}", at())))?;
        let t = s.t.max(self.latest_t);
        if s.t < self.latest_t && !self.warned_time {
            self.warnings.push(format!("{}: time goes back; such records are placed at the latest earlier time", at()));
            self.warned_time = true;
        }
        self.latest_t = t;
        let mut out = None;
        if let Some((tc, speed, steering, omega)) = self.pending_control {
            let dt = t - tc;
            if dt > 0.0 || matches!(s.record, Record::Control { .. }) {
                let inc =
                    control_increment(speed, steering, omega, dt, t, self.robot.as_ref(), &self.params.control_noise)
                        .map_err(|e| Error::invalid(format!("{}: {e}", at())))?;
                out = Some(inc);
            }
            self.pending_control = Some((t, speed, steering, omega));
        }
        match &s.record {
            Record::Robot(r) => {
                self.robot = Some(*r);
                if self.source == OdometrySource::Encoders {
                    self.drive = Some(self.drive_of(r).map_err(|e| Error::invalid(format!("{}: {e}", at())))?);
                }
            }
            Record::Encoders { left, right } if self.source == OdometrySource::Encoders => {
                let Some((dd, width, noise)) = self.drive else {
                    return Err(Error::invalid(format!(
                        "{}: encoders record before any robot record (wheel_diameter, encoder_resolution, gear_ratio, wheelbase are needed)",
                        at()
                    )));
                };
                self.first_motion_t.get_or_insert(t);
                if let Some((l0, r0)) = self.last_ticks {
                    let wheels = dd.wheel_distances(tick_delta(l0, *left, width), tick_delta(r0, *right, width));
                    let mean = increment_from_wheels(&wheels, dd.wheelbase, self.params.form);
                    let cov = increment_covariance_from_wheels(&wheels, dd.wheelbase, self.params.form, &noise);
                    out = Some(TimedIncrement { t, increment: UncertainPose2 { mean, cov } });
                }
                self.last_ticks = Some((*left, *right));
            }
            Record::Odometry { delta, cov } if self.source == OdometrySource::Odometry => {
                self.first_motion_t.get_or_insert(t);
                let mean = delta.checked("odometry delta").map_err(|e| Error::invalid(format!("{}: {e}", at())))?;
                let cov = match cov {
                    Some(c) => {
                        validate_covariance(c, "odometry cov").map_err(|e| Error::invalid(format!("{}: {e}", at())))?
                    }
                    None => self.params.increment_noise.covariance(&mean),
                };
                out = Some(TimedIncrement { t, increment: UncertainPose2 { mean, cov } });
            }
            Record::Control { speed, steering, omega } if self.source == OdometrySource::Control => {
                self.first_motion_t.get_or_insert(t);
                ensure_finite(*speed, "control speed").map_err(|e| Error::invalid(format!("{}: {e}", at())))?;
                if steering.is_none() && omega.is_none() {
                    return Err(Error::invalid(format!("{}: control has neither steering nor omega", at())));
                }
                if steering.is_some() && !self.robot.is_some_and(|r| r.wheelbase > 0.0 && r.wheelbase.is_finite()) {
                    return Err(Error::invalid(format!(
                        "{}: control with steering needs a robot record with a positive wheelbase before it",
                        at()
                    )));
                }
                self.pending_control = Some((t, *speed, *steering, *omega));
            }
            _ => {}
        }
        Ok(out)
    }

    fn drive_of(&mut self, r: &RobotParams) -> Result<(DifferentialDrive, CounterWidth, OdometryNoise)> {
        let dd = DifferentialDrive::from_robot(r)?;
        let width = CounterWidth::from_bits(r.encoder_bits)?;
        let noise = match r.odometry_noise {
            Some(n) => {
                for (k, name) in [(n.k_left, "odometry_noise.k_left"), (n.k_right, "odometry_noise.k_right")] {
                    if !(k >= 0.0 && k.is_finite()) {
                        return Err(Error::invalid(format!("{name} is {k}, expected ≥ 0")));
                    }
                }
                n
            }
            None => {
                if !self.warned_noise {
                    let d = self.params.default_wheel_noise;
                    self.warnings.push(format!(
                        "the robot record has no odometry_noise; assuming k_left = {}, k_right = {} m²/m",
                        d.k_left, d.k_right
                    ));
                    self.warned_noise = true;
                }
                self.params.default_wheel_noise
            }
        };
        Ok((dd, width, noise))
    }
}

/// The initial pose of a log: its first `start` record if it comes before the first motion
/// record of `source` (a missing `cov` is zero), else `[0, 0, 0]` with zero covariance.
/// A `start` record after motion is ignored; its zero-based index is returned beside the pose
/// so that the caller can warn.
pub fn initial_pose(records: &[Stamped], source: OdometrySource) -> Result<(UncertainPose2, Option<usize>)> {
    let first_motion = records.iter().position(|s| source.drives(&s.record)).unwrap_or(records.len());
    let Some(i) = records.iter().position(|s| matches!(s.record, Record::Start { .. })) else {
        return Ok((UncertainPose2::certain(Pose2::identity()), None));
    };
    if i > first_motion {
        return Ok((UncertainPose2::certain(Pose2::identity()), Some(i)));
    }
    let Record::Start { pose, cov } = &records[i].record else {
        return Ok((UncertainPose2::certain(Pose2::identity()), None));
    };
    let start = UncertainPose2::new(*pose, cov.unwrap_or_else(Matrix3::zeros))
        .map_err(|e| Error::invalid(format!("record {}: start: {e}", i + 1)))?;
    Ok((start, None))
}

/// Dead-reckons a log: the increments of its [`MotionFrontEnd`] compounded from its
/// [`initial_pose`] with `P = J1 P J1ᵀ + J2 Q J2ᵀ`.
///
/// The trajectory starts at the initial pose at the time of the first record of the source
/// (for `odometry` increments, which end at their time, the log's first time when it is
/// earlier), then has a pose at the end of every increment.
pub fn dead_reckon_log(records: &[Stamped], params: &DeadReckoningParams) -> Result<DeadReckoning> {
    let mut front = MotionFrontEnd::new(records, params)?;
    let mut increments = Vec::new();
    for (index, s) in records.iter().enumerate() {
        if let Some(inc) = front.step(index, s)? {
            increments.push(inc);
        }
    }
    let Some(mut t0) = front.first_motion_time() else {
        return Err(Error::invalid(format!("the log has no {} records", front.source().name())));
    };
    // An `odometry` record is itself an increment, which ends at its time: the pose before the
    // first one is stamped with the log's first time (its `start` record, typically), so that
    // the first two poses do not share a stamp.
    if front.source() == OdometrySource::Odometry {
        if let Some(first) = records.first().map(|s| s.t).filter(|t| t.is_finite() && *t < t0) {
            t0 = first;
        }
    }
    let mut warnings = front.warnings().to_vec();
    let (start, ignored) = initial_pose(records, front.source())?;
    if let Some(i) = ignored {
        warnings.push(format!("record {}: a start record after motion is ignored", i + 1));
    }
    let steps = increments.len();
    let trajectory = dead_reckon(&start, t0, &increments)?;
    Ok(DeadReckoning { trajectory, source: front.source(), steps, warnings })
}

fn control_increment(
    speed: f64,
    steering: Option<f64>,
    omega: Option<f64>,
    dt: f64,
    t_end: f64,
    robot: Option<&RobotParams>,
    noise: &ControlNoise,
) -> Result<TimedIncrement> {
    let (mean, cov) = match (steering, omega, robot) {
        (Some(a), _, Some(r)) => {
            let l = ensure_positive(r.wheelbase, "wheelbase")?;
            let a = ensure_finite(a, "steering")?;
            let m = ackermann_motion(speed, a, l, dt);
            (m.increment(), increment_covariance_ackermann(speed, a, l, dt, &m, noise))
        }
        (_, Some(w), _) => {
            let w = ensure_finite(w, "omega")?;
            let m = synchro_motion(speed, w, dt);
            (m.increment(), increment_covariance_synchro(dt, &m, noise))
        }
        _ => return Err(Error::invalid("control needs steering with a wheelbase, or omega")),
    };
    Ok(TimedIncrement { t: t_end, increment: UncertainPose2 { mean, cov } })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    fn stamped(t: f64, record: Record) -> Stamped {
        Stamped::new(t, record)
    }

    #[test]
    fn synchro_controls_drive_a_circle_with_a_pose_at_every_record() {
        // v = 1 m/s, ω = 2π/10 rad/s: a circle of radius 10/(2π) m in 10 s, with a truth
        // record between controls that splits an interval.
        let omega = 2.0 * PI / 10.0;
        let mut log: Vec<Stamped> = (0..=10)
            .map(|k| stamped(k as f64, Record::Control { speed: 1.0, steering: None, omega: Some(omega) }))
            .collect();
        log.insert(3, stamped(2.5, Record::Truth { pose: Pose2::identity() }));
        let dr = dead_reckon_log(&log, &DeadReckoningParams::default()).unwrap();
        assert_eq!(dr.source, OdometrySource::Control);
        assert_eq!(dr.trajectory.len(), 12);
        let last = dr.trajectory.points[11];
        assert_eq!(last.t, 10.0);
        // Exact arcs: back at the start up to round-off.
        assert!(last.pose.translation().norm() < 1e-12 && last.pose.theta.abs() < 1e-12, "{:?}", last.pose);
        let quarter = dr.trajectory.pose_at(2.5).unwrap();
        let r = 10.0 / (2.0 * PI);
        assert!((quarter.x - r).abs() < 1e-12 && (quarter.y - r).abs() < 1e-12);
        assert!(last.cov.unwrap()[(2, 2)] > 0.0);
    }

    #[test]
    fn ackermann_controls_need_a_wheelbase_and_odometry_increments_get_the_distance_covariance() {
        let control = stamped(0.0, Record::Control { speed: 2.0, steering: Some(0.1), omega: None });
        let end = stamped(1.0, Record::Control { speed: 0.0, steering: Some(0.1), omega: None });
        assert!(dead_reckon_log(&[control.clone(), end.clone()], &DeadReckoningParams::default()).is_err());
        let robot = RobotParams::wheelbase_only(2.83);
        let dr = dead_reckon_log(&[stamped(0.0, Record::Robot(robot)), control, end], &DeadReckoningParams::default())
            .unwrap();
        let p = dr.trajectory.points[1].pose;
        assert!((p.theta - 2.0 * 0.1f64.tan() / 2.83).abs() < 1e-15);

        let delta = Pose2::new(1.0, 0.0, 0.0);
        let log = vec![
            stamped(0.0, Record::Start { pose: Pose2::new(0.0, 0.0, PI / 2.0), cov: None }),
            stamped(1.0, Record::Odometry { delta, cov: None }),
            stamped(2.0, Record::Odometry { delta, cov: Some(Matrix3::identity() * 1e-4) }),
        ];
        let dr = dead_reckon_log(&log, &DeadReckoningParams::default()).unwrap();
        let p1 = dr.trajectory.points[1];
        assert!((p1.pose.y - 1.0).abs() < 1e-15);
        // Facing +y, the increment's forward variance k_d d + ε = 0.005 + 1e-8 lands on y.
        assert!((p1.cov.unwrap()[(1, 1)] - (0.005 + 1e-8)).abs() < 1e-15);
        let bad = vec![stamped(0.0, Record::Odometry { delta, cov: Some(-Matrix3::identity()) })];
        assert!(dead_reckon_log(&bad, &DeadReckoningParams::default()).is_err());
    }

    #[test]
    fn time_that_goes_back_is_held_and_warned() {
        let robot = RobotParams {
            wheel_diameter: 0.1,
            encoder_resolution: 100.0,
            gear_ratio: 1.0,
            wheelbase: 0.3,
            odometry_noise: None,
            encoder_bits: None,
        };
        let log = vec![
            stamped(0.0, Record::Robot(robot)),
            stamped(2.0, Record::Encoders { left: 0, right: 0 }),
            stamped(1.0, Record::Encoders { left: 10, right: 10 }),
        ];
        let dr = dead_reckon_log(&log, &DeadReckoningParams::default()).unwrap();
        assert_eq!(dr.trajectory.points[1].t, 2.0);
        assert!(dr.warnings.iter().any(|w| w.contains("time goes back")));
        assert!(dr.warnings.iter().any(|w| w.contains("no odometry_noise")));
    }
}
