//! Running a scenario: the robot drives its route and every sensor observes at its rate.

use super::controller::{Command, PurePursuit};
use super::robot::{arc, odometry_increment, Encoders, RobotSimParams};
use super::scenario::Scenario;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use sensorkit_core::error::{ensure_positive, Error, Result};
use sensorkit_core::geometry::{Point2, Pose2};
use sensorkit_core::log::{Record, Stamped};

use sensorkit_sensors::odometry::differential::{DifferentialDrive, PoseUpdateForm};

/// The most robot steps one simulation may take (a day at 100 Hz is 8.6 million), so that a
/// mistyped duration fails instead of filling the memory.
pub const MAX_STEPS: f64 = 1e7;

/// How long and with which robot to simulate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimParams {
    /// The robot, its encoders and errors.
    pub robot: RobotSimParams,
    /// Simulated time (s). `None` (default): until the robot reaches its last waypoint. With a
    /// duration, the robot drives the route again from the first waypoint when it finishes
    /// early, and stops at the duration.
    pub duration: Option<f64>,
    /// Upper bound on simulated time when `duration` is `None` (s), in case a route cannot be
    /// finished. Default 3600.
    pub max_duration: f64,
    /// Which pose the waypoint follower steers on. Default [`Steering::Truth`].
    pub steering: Steering,
}

impl Default for SimParams {
    fn default() -> Self {
        SimParams { robot: RobotSimParams::default(), duration: None, max_duration: 3600.0, steering: Steering::Truth }
    }
}

/// The pose the pure-pursuit follower steers on.
///
/// With [`Steering::Truth`] the robot follows its route exactly, whatever its encoders say:
/// odometry drifts away from a path that is right. With [`Steering::Odometry`] it steers on
/// its own dead reckoning, as a real robot without external sensing does: the *believed* path
/// follows the route and the true path drifts away from it. That is how Borenstein's UMBmark
/// is driven ([`umbmark_square`](super::umbmark_square)): the robot believes it closed the
/// square, and the true end position shows its systematic errors.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum Steering {
    /// Steer on the true pose (the default; the logs of earlier versions).
    #[default]
    Truth,
    /// Steer on dead reckoning from the quantized tick increments with this drive model
    /// (exact-arc updates from the true start pose). The nominal model is
    /// [`RobotSimParams::nominal_drive`]; a calibrated one is what
    /// [`UmbmarkCalibration::apply`](sensorkit_sensors::odometry::UmbmarkCalibration::apply) returns. The
    /// logged `odometry` records stay those of the nominal model of the `robot` record.
    Odometry(DifferentialDrive),
}

/// Simulates `scenario` with `seed`: the log of `INTERFACES.md`, in time order.
///
/// At t = 0 come `robot`, `start` (the true start pose, zero covariance), `truth` and
/// `encoders` (0, 0). Every step of `1 / rate_hz` then adds `truth`, `encoders` and
/// `odometry` (the increment from the tick increments, with covariance) at the step's end.
/// Each sensor observes at `0, T, 2T, …` for its period `T`, at the exact true pose of that
/// instant (the step's arc, cut at that time); its records are merged in time order (at equal
/// times, robot records first, then sensors in the order they were attached).
///
/// Randomness: the robot's slip draws from `ChaCha8Rng` seeded with `seed` on stream 0, sensor
/// `i` from stream `i + 1`; the same seed gives the same records, and attaching a sensor does
/// not change the others' draws.
///
/// ```
/// use sensorkit::sim::{scenario, simulate, SimParams};
/// let office = scenario("office").expect("built in");
/// let log = simulate(&office, 42, &SimParams { duration: Some(5.0), ..SimParams::default() })?;
/// assert!(log.windows(2).all(|w| w[0].t <= w[1].t));
/// assert_eq!(log.iter().filter(|r| r.record.type_name() == "truth").count(), 51);
/// # Ok::<(), sensorkit::Error>(())
/// ```
///
/// # Errors
/// `InvalidInput` for bad robot parameters or steering drive model, a non-positive duration or one of more than
/// [`MAX_STEPS`] steps, an invalid world, a non-finite start pose or waypoint, or a sensor whose
/// period is not finite and positive.
pub fn simulate(scenario: &Scenario, seed: u64, params: &SimParams) -> Result<Vec<Stamped>> {
    let p = &params.robot;
    p.validate()?;
    scenario.world.validate()?;
    let start = scenario.start.checked("start")?;
    if scenario.waypoints.iter().any(|w| !(w.x.is_finite() && w.y.is_finite())) {
        return Err(Error::invalid(format!("scenario {} has a non-finite waypoint", scenario.name)));
    }
    let end_time = match params.duration {
        Some(d) => ensure_positive(d, "duration")?,
        None => ensure_positive(params.max_duration, "max_duration")?,
    };
    let periods: Vec<f64> = scenario
        .sensors
        .iter()
        .map(|s| ensure_positive(s.period(), &format!("period of sensor {}", s.name())))
        .collect::<Result<_>>()?;

    if end_time * p.rate_hz > MAX_STEPS {
        return Err(Error::invalid(format!(
            "{end_time} s at {} Hz is more than {MAX_STEPS} steps; simulate a shorter time",
            p.rate_hz
        )));
    }
    if let Steering::Odometry(drive) = &params.steering {
        ensure_positive(drive.meters_per_tick_left, "meters_per_tick_left of the steering odometry")?;
        ensure_positive(drive.meters_per_tick_right, "meters_per_tick_right of the steering odometry")?;
        ensure_positive(drive.wheelbase, "wheelbase of the steering odometry")?;
    }
    let dt = 1.0 / p.rate_hz;
    let true_b = p.wheelbase + p.wheelbase_error;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut sensors = SensorClock::new(scenario, periods, seed, 1e-9 * dt);

    let mut out = Vec::new();
    let mut pose = start;
    // What the robot believes, for `Steering::Odometry`.
    let mut believed = start;
    let mut encoders = Encoders::new();
    let [left, right] = encoders.reading(p.encoder_bits);
    out.push(Stamped::new(0.0, Record::Robot(p.robot_params())));
    out.push(Stamped::new(0.0, Record::Start { pose: start, cov: None }));
    out.push(Stamped::new(0.0, Record::Truth { pose }));
    out.push(Stamped::new(0.0, Record::Encoders { left, right }));
    out.extend(sensors.observe(&Step { from: pose, t0: 0.0, t1: 0.0, ds: 0.0, dtheta: 0.0 }, true));

    let still = Command { v: 0.0, omega: 0.0 };
    let mut follower = PurePursuit::new(Point2::new(pose.x, pose.y), &scenario.waypoints);
    let steps = (end_time / dt + 1e-9).floor() as u64;
    for k in 1..=steps {
        let (t0, t1) = ((k - 1) as f64 / p.rate_hz, k as f64 / p.rate_hz);
        let steer_on = match params.steering {
            Steering::Truth => pose,
            Steering::Odometry(_) => believed,
        };
        let cmd = match follower.command(&steer_on, p.lookahead, p.goal_tolerance, p.max_speed, p.max_turn_rate) {
            Some(c) => c,
            // With a duration, drive the route again from where the robot (believes it) stands.
            None if params.duration.is_some() => {
                follower = PurePursuit::new(Point2::new(steer_on.x, steer_on.y), &scenario.waypoints);
                follower
                    .command(&steer_on, p.lookahead, p.goal_tolerance, p.max_speed, p.max_turn_rate)
                    .unwrap_or(still)
            }
            None => break,
        };
        let step = Step { from: pose, t0, t1, ds: cmd.v * dt, dtheta: cmd.omega * dt };
        let travel = [step.ds - 0.5 * step.dtheta * true_b, step.ds + 0.5 * step.dtheta * true_b];
        let ticks = encoders.advance(p, travel, &mut rng);
        let (delta, cov) = odometry_increment(p, ticks);
        if let Steering::Odometry(drive) = &params.steering {
            believed = believed.compose(&drive.increment_from_ticks(ticks[0], ticks[1], PoseUpdateForm::Arc));
        }
        pose = step.pose_at(t1);
        // Sensors due strictly before t1 come first, those at t1 after the robot's records.
        let (before, at_end): (Vec<Stamped>, Vec<Stamped>) =
            sensors.observe(&step, false).into_iter().partition(|s| s.t < t1);
        out.extend(before);
        let [left, right] = encoders.reading(p.encoder_bits);
        out.push(Stamped::new(t1, Record::Truth { pose }));
        out.push(Stamped::new(t1, Record::Encoders { left, right }));
        out.push(Stamped::new(t1, Record::Odometry { delta, cov: Some(cov) }));
        out.extend(at_end.into_iter().map(|mut s| {
            s.t = t1;
            s
        }));
    }
    Ok(out)
}

/// One integration step: the arc of length `ds` turning by `dtheta` from `from`, over (t0, t1].
struct Step {
    from: Pose2,
    t0: f64,
    t1: f64,
    ds: f64,
    dtheta: f64,
}

impl Step {
    /// The true pose at `t` in [t0, t1]: the arc cut at that fraction of the step.
    fn pose_at(&self, t: f64) -> Pose2 {
        let frac = if self.t1 > self.t0 { ((t - self.t0) / (self.t1 - self.t0)).clamp(0.0, 1.0) } else { 0.0 };
        self.from.compose(&arc(self.ds * frac, self.dtheta * frac))
    }
}

/// When each sensor is due, and its random stream.
struct SensorClock<'a> {
    scenario: &'a Scenario,
    periods: Vec<f64>,
    rngs: Vec<ChaCha8Rng>,
    /// Observations made so far by each sensor; the next is due at `count · period`.
    count: Vec<u64>,
    /// Slack for "due at the end of the step" (s), against rounding of `count · period`.
    slack: f64,
}

impl<'a> SensorClock<'a> {
    fn new(scenario: &'a Scenario, periods: Vec<f64>, seed: u64, slack: f64) -> Self {
        let rngs = (0..periods.len())
            .map(|i| {
                let mut r = ChaCha8Rng::seed_from_u64(seed);
                r.set_stream(i as u64 + 1);
                r
            })
            .collect();
        let count = vec![0; periods.len()];
        SensorClock { scenario, periods, rngs, count, slack }
    }

    /// The observations due in (t0, t1] of `step` (in [t0, t1] when `include_t0`), in time
    /// order, then sensor order.
    fn observe(&mut self, step: &Step, include_t0: bool) -> Vec<Stamped> {
        let mut due: Vec<(f64, usize)> = Vec::new();
        for (i, &period) in self.periods.iter().enumerate() {
            loop {
                let ts = self.count[i] as f64 * period;
                let after_start = if include_t0 { ts >= step.t0 } else { ts > step.t0 };
                if !(after_start && ts <= step.t1 + self.slack) {
                    break;
                }
                due.push((ts, i));
                self.count[i] += 1;
            }
        }
        due.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        let mut out = Vec::with_capacity(due.len());
        for (ts, i) in due {
            let at = step.pose_at(ts);
            if let Some(record) = self.scenario.sensors[i].observe(&self.scenario.world, &at, ts, &mut self.rngs[i]) {
                out.push(Stamped::new(ts, record));
            }
        }
        out
    }
}
