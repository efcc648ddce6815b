//! Dead reckoning: compounding odometry increments with their covariance.
//!
//! ```text
//! x_k = x_{k−1} ⊕ u_k
//! P_k = J1⊕ P_{k−1} J1⊕ᵀ + J2⊕ Q_k J2⊕ᵀ
//! ```
//!
//! The covariance grows without bound: nothing but an external observation can shrink it.
//! [`dead_reckon`] takes increments that already carry their covariance; [`dead_reckon_log`]
//! builds them from the `encoders`, `odometry` or `control` records of a log with the error
//! models of [`crate::odometry::noise`], validating every input once on entry.

use super::differential::{
    increment_from_wheels, increment_with_jacobian_wrt_motion, DifferentialDrive, PoseUpdateForm, WheelDistances,
};
use super::noise::{
    increment_covariance_ackermann, increment_covariance_from_wheels, increment_covariance_rtr,
    increment_covariance_synchro, ControlNoise, ThrunAlphas,
};
use super::ticks::{tick_delta, CounterWidth};
use super::velocity::{ackermann_motion, synchro_motion};
use crate::error::{ensure_finite, ensure_positive, Error, Result};
use crate::geometry::Pose2;
use crate::log::{OdometryNoise, Record, RobotParams, Stamped};
use crate::trajectory::{Trajectory, TrajectoryPoint};
use crate::uncertainty::covariance::validate_covariance;
use crate::uncertainty::UncertainPose2;
use nalgebra::Matrix3;

/// One odometry increment `prev_from_next` with its covariance, at the time it ends.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TimedIncrement {
    /// Time at the end of the increment (s).
    pub t: f64,
    /// The increment and its covariance Q.
    pub increment: UncertainPose2,
}

/// Compounds increments from `start` at time `t0`: one trajectory point at `t0` and one after
/// each increment.
///
/// Increments must be finite with valid covariances and non-decreasing times; they are checked
/// once here, and the loop then uses [`UncertainPose2::compose_unchecked`].
///
/// ```
/// use sensorkit::geometry::Pose2;
/// use sensorkit::odometry::{dead_reckon, TimedIncrement};
/// use sensorkit::uncertainty::UncertainPose2;
/// use nalgebra::Matrix3;
/// let step = UncertainPose2::new(Pose2::new(1.0, 0.0, 0.0), Matrix3::from_diagonal_element(1e-4))?;
/// let steps: Vec<_> = (1..=4).map(|k| TimedIncrement { t: k as f64, increment: step }).collect();
/// let traj = dead_reckon(&UncertainPose2::certain(Pose2::identity()), 0.0, &steps)?;
/// assert_eq!(traj.len(), 5);
/// assert!((traj.points[4].pose.x - 4.0).abs() < 1e-15);
/// # Ok::<(), sensorkit::Error>(())
/// ```
pub fn dead_reckon(start: &UncertainPose2, t0: f64, increments: &[TimedIncrement]) -> Result<Trajectory> {
    let start = UncertainPose2::new(start.mean, start.cov)?;
    ensure_finite(t0, "start time")?;
    for (i, inc) in increments.iter().enumerate() {
        inc.increment.mean.checked(&format!("increment {i}"))?;
        validate_covariance(&inc.increment.cov, &format!("increment {i}"))?;
        ensure_finite(inc.t, "increment time")?;
    }
    let mut points = Vec::with_capacity(increments.len() + 1);
    points.push(TrajectoryPoint { t: t0, pose: start.mean, cov: Some(start.cov) });
    let mut pose = start;
    for inc in increments {
        pose = pose.compose_unchecked(&inc.increment);
        points.push(TrajectoryPoint { t: inc.t, pose: pose.mean, cov: Some(pose.cov) });
    }
    Trajectory::new(points)
}

/// One dead-reckoning step from wheel distances under the per-wheel noise model: the
/// increment, its covariance `Q = Jw Σ_wheels Jwᵀ`, and `pose ⊕ increment` with
/// `P = J1 P J1ᵀ + J2 Q J2ᵀ`. No checks: for hot loops over validated data. The products are
/// expanded by hand (one `sin_cos` for the increment, one for the pose); a test checks it
/// against the dense form.
pub fn wheel_odometry_step(
    pose: &UncertainPose2,
    wheels: &WheelDistances,
    wheelbase: f64,
    form: PoseUpdateForm,
    noise: &OdometryNoise,
) -> UncertainPose2 {
    let (mean, ju) = increment_with_jacobian_wrt_motion(wheels.forward(), wheels.rotation(wheelbase), form);
    // Q = σ_L² j_L j_Lᵀ + σ_R² j_R j_Rᵀ with the columns of Jw = J_u [[1/2, 1/2], [−1/b, 1/b]]
    // (the third row of J_u is [0, 1], so the third entries are ∓1/b).
    let inv_b = 1.0 / wheelbase;
    let (a0, a1) = (0.5 * ju[(0, 0)], inv_b * ju[(0, 1)]);
    let (b0, b1) = (0.5 * ju[(1, 0)], inv_b * ju[(1, 1)]);
    let (l0, l1, l2) = (a0 - a1, b0 - b1, -inv_b);
    let (r0, r1, r2) = (a0 + a1, b0 + b1, inv_b);
    let (sl, sr) = (noise.k_left * wheels.left.abs(), noise.k_right * wheels.right.abs());
    let q00 = sl * l0 * l0 + sr * r0 * r0;
    let q01 = sl * l0 * l1 + sr * r0 * r1;
    let q02 = sl * l0 * l2 + sr * r0 * r2;
    let q11 = sl * l1 * l1 + sr * r1 * r1;
    let q12 = sl * l1 * l2 + sr * r1 * r2;
    let q22 = sl * l2 * l2 + sr * r2 * r2;
    #[rustfmt::skip]
    let cov = Matrix3::new(
        q00, q01, q02,
        q01, q11, q12,
        q02, q12, q22,
    );
    pose.compose_unchecked(&UncertainPose2 { mean, cov })
}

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
    /// Noise of `odometry` increments that carry no `cov`. Default [`ThrunAlphas::default`].
    pub increment_noise: ThrunAlphas,
    /// Noise of `control` records. Default [`ControlNoise::default`].
    pub control_noise: ControlNoise,
}

impl Default for DeadReckoningParams {
    fn default() -> Self {
        DeadReckoningParams {
            form: PoseUpdateForm::Arc,
            source: None,
            default_wheel_noise: OdometryNoise { k_left: 1e-4, k_right: 1e-4 },
            increment_noise: ThrunAlphas::default(),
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

/// Builds the increments of a log and dead-reckons them.
///
/// - `encoders`: tick increments (unwrapped for `encoder_bits`) through the course's model and
///   the per-wheel noise of the `robot` record (or `default_wheel_noise`). The `robot` record
///   must come before the first `encoders` record and have positive diameter, resolution,
///   gear ratio and wheelbase.
/// - `odometry`: the increments, with their `cov` or the rotate-translate-rotate model.
/// - `control`: each record applied from its time until the next `control` record, with a
///   pose at every record in between; `steering` needs a `robot` record with a positive
///   wheelbase, and the speed is that of the reference point (the rear-axle centre).
///
/// The trajectory starts at the `start` record (default `[0,0,0]` with zero covariance) at the
/// time of the first record of the source.
pub fn dead_reckon_log(records: &[Stamped], params: &DeadReckoningParams) -> Result<DeadReckoning> {
    let source = match params.source.or_else(|| default_source(records)) {
        Some(s) => s,
        None => return Err(Error::invalid("the log has no encoders, odometry or control records")),
    };
    let mut warnings = Vec::new();
    let mut start = UncertainPose2::certain(Pose2::identity());
    let mut robot: Option<RobotParams> = None;
    let mut increments = Vec::new();
    let mut t0: Option<f64> = None;
    let mut motion_seen = false;
    // Encoders state.
    let mut drive: Option<(DifferentialDrive, CounterWidth, OdometryNoise)> = None;
    let mut last_ticks: Option<(i64, i64)> = None;
    let mut warned_noise = false;
    // Control state: the control in force and its start time.
    let mut pending_control: Option<(f64, f64, Option<f64>, Option<f64>)> = None;
    let mut latest_t = f64::NEG_INFINITY;
    let mut warned_time = false;

    for (index, s) in records.iter().enumerate() {
        let at = || format!("record {} (t = {})", index + 1, s.t);
        ensure_finite(s.t, "record time")?;
        // A time that goes back (the reader has warned about it) is held at the latest time,
        // so that the trajectory keeps the file order with non-decreasing stamps.
        let t = s.t.max(latest_t);
        if s.t < latest_t && !warned_time {
            warnings.push(format!("{}: time goes back; such records are placed at the latest earlier time", at()));
            warned_time = true;
        }
        latest_t = t;
        // A control stays in force until the next control record; other records in between
        // split its interval so that the trajectory has a pose at their times.
        if let Some((tc, speed, steering, omega)) = pending_control {
            let dt = t - tc;
            if dt > 0.0 || matches!(s.record, Record::Control { .. }) {
                increments.push(control_increment(
                    speed,
                    steering,
                    omega,
                    dt,
                    t,
                    robot.as_ref(),
                    &params.control_noise,
                )?);
            }
            pending_control = Some((t, speed, steering, omega));
        }
        match &s.record {
            Record::Robot(r) => {
                robot = Some(*r);
                if source == OdometrySource::Encoders {
                    let dd = DifferentialDrive::from_robot(r).map_err(|e| Error::invalid(format!("{}: {e}", at())))?;
                    let width = CounterWidth::from_bits(r.encoder_bits)?;
                    let noise = match r.odometry_noise {
                        Some(n) => {
                            for (k, name) in
                                [(n.k_left, "odometry_noise.k_left"), (n.k_right, "odometry_noise.k_right")]
                            {
                                if !(k >= 0.0 && k.is_finite()) {
                                    return Err(Error::invalid(format!("{}: {name} is {k}, expected ≥ 0", at())));
                                }
                            }
                            n
                        }
                        None => {
                            if !warned_noise {
                                warnings.push(format!(
                                    "the robot record has no odometry_noise; assuming k_left = {}, k_right = {} m²/m",
                                    params.default_wheel_noise.k_left, params.default_wheel_noise.k_right
                                ));
                                warned_noise = true;
                            }
                            params.default_wheel_noise
                        }
                    };
                    drive = Some((dd, width, noise));
                }
            }
            Record::Start { pose, cov } => {
                if motion_seen {
                    warnings.push(format!("{}: a start record after motion is ignored", at()));
                } else {
                    start = UncertainPose2::new(*pose, cov.unwrap_or_else(Matrix3::zeros))
                        .map_err(|e| Error::invalid(format!("{}: start: {e}", at())))?;
                }
            }
            Record::Encoders { left, right } if source == OdometrySource::Encoders => {
                let Some((dd, width, noise)) = drive else {
                    return Err(Error::invalid(format!(
                        "{}: encoders record before any robot record (wheel_diameter, encoder_resolution, gear_ratio, wheelbase are needed)",
                        at()
                    )));
                };
                motion_seen = true;
                t0.get_or_insert(t);
                if let Some((l0, r0)) = last_ticks {
                    let wheels = dd.wheel_distances(tick_delta(l0, *left, width), tick_delta(r0, *right, width));
                    let mean = increment_from_wheels(&wheels, dd.wheelbase, params.form);
                    let cov = increment_covariance_from_wheels(&wheels, dd.wheelbase, params.form, &noise);
                    increments.push(TimedIncrement { t, increment: UncertainPose2 { mean, cov } });
                }
                last_ticks = Some((*left, *right));
            }
            Record::Odometry { delta, cov } if source == OdometrySource::Odometry => {
                motion_seen = true;
                t0.get_or_insert(t);
                let mean = delta.checked("odometry delta").map_err(|e| Error::invalid(format!("{}: {e}", at())))?;
                let cov = match cov {
                    Some(c) => {
                        validate_covariance(c, "odometry cov").map_err(|e| Error::invalid(format!("{}: {e}", at())))?
                    }
                    None => increment_covariance_rtr(&mean, &params.increment_noise),
                };
                increments.push(TimedIncrement { t, increment: UncertainPose2 { mean, cov } });
            }
            Record::Control { speed, steering, omega } if source == OdometrySource::Control => {
                motion_seen = true;
                t0.get_or_insert(t);
                ensure_finite(*speed, "control speed").map_err(|e| Error::invalid(format!("{}: {e}", at())))?;
                if steering.is_none() && omega.is_none() {
                    return Err(Error::invalid(format!("{}: control has neither steering nor omega", at())));
                }
                if steering.is_some() && !robot.is_some_and(|r| r.wheelbase > 0.0 && r.wheelbase.is_finite()) {
                    return Err(Error::invalid(format!(
                        "{}: control with steering needs a robot record with a positive wheelbase before it",
                        at()
                    )));
                }
                pending_control = Some((t, *speed, *steering, *omega));
            }
            _ => {}
        }
    }
    let Some(t0) = t0 else {
        return Err(Error::invalid(format!("the log has no {} records", source.name())));
    };
    let steps = increments.len();
    let trajectory = dead_reckon(&start, t0, &increments)?;
    Ok(DeadReckoning { trajectory, source, steps, warnings })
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
        Stamped { t, record }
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
    fn ackermann_controls_need_a_wheelbase_and_odometry_increments_get_the_rtr_covariance() {
        let control = stamped(0.0, Record::Control { speed: 2.0, steering: Some(0.1), omega: None });
        let end = stamped(1.0, Record::Control { speed: 0.0, steering: Some(0.1), omega: None });
        assert!(dead_reckon_log(&[control.clone(), end.clone()], &DeadReckoningParams::default()).is_err());
        let robot = RobotParams {
            wheel_diameter: 0.0,
            encoder_resolution: 0.0,
            gear_ratio: 0.0,
            wheelbase: 2.83,
            odometry_noise: None,
            encoder_bits: None,
        };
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
        // Facing +y, the increment's along-track variance α₃ d² = 1e-3 lands on y.
        assert!((p1.cov.unwrap()[(1, 1)] - 1e-3).abs() < 1e-15);
        let bad = vec![stamped(0.0, Record::Odometry { delta, cov: Some(-Matrix3::identity()) })];
        assert!(dead_reckon_log(&bad, &DeadReckoningParams::default()).is_err());
    }

    #[test]
    fn fused_wheel_step_matches_the_dense_products() {
        let noise = OdometryNoise { k_left: 1e-3, k_right: 3e-3 };
        let pose = UncertainPose2 {
            mean: Pose2::new(1.0, -2.0, 2.5),
            cov: Matrix3::new(1e-2, 1e-3, 2e-3, 1e-3, 2e-2, -1e-3, 2e-3, -1e-3, 5e-3),
        };
        for form in [PoseUpdateForm::Slide, PoseUpdateForm::Midpoint, PoseUpdateForm::Arc] {
            for w in [WheelDistances { left: 0.1, right: 0.13 }, WheelDistances { left: -0.2, right: 0.05 }] {
                let fused = wheel_odometry_step(&pose, &w, 0.45, form, &noise);
                let inc = UncertainPose2 {
                    mean: increment_from_wheels(&w, 0.45, form),
                    cov: increment_covariance_from_wheels(&w, 0.45, form, &noise),
                };
                let dense = pose.compose_unchecked(&inc);
                assert!((fused.mean.to_vector() - dense.mean.to_vector()).norm() < 1e-15);
                assert!((fused.cov - dense.cov).norm() < 1e-16, "{}", fused.cov - dense.cov);
            }
        }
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
