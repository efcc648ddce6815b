//! Running a scenario: the robot drives its route and every sensor observes at its rate.

use super::controller::PurePursuit;
use super::robot::{arc, odometry_increment, Encoders, RobotSimParams};
use super::scenario::Scenario;
use crate::error::{ensure_positive, Error, Result};
use crate::geometry::{Point2, Pose2};
use crate::log::{Record, Stamped};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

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
}

impl Default for SimParams {
    fn default() -> Self {
        SimParams { robot: RobotSimParams::default(), duration: None, max_duration: 3600.0 }
    }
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
/// `InvalidInput` for bad robot parameters, a non-positive duration, an invalid world, a
/// non-finite start pose or waypoint, or a sensor whose period is not finite and positive.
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

    let dt = 1.0 / p.rate_hz;
    let true_b = p.wheelbase + p.wheelbase_error;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut sensor_rngs: Vec<ChaCha8Rng> = (0..periods.len())
        .map(|i| {
            let mut r = ChaCha8Rng::seed_from_u64(seed);
            r.set_stream(i as u64 + 1);
            r
        })
        .collect();
    let mut sensor_count = vec![0u64; periods.len()];

    let mut out = Vec::new();
    let mut pose = start;
    let mut encoders = Encoders::new();
    let [left, right] = encoders.reading(p.encoder_bits);
    out.push(Stamped { t: 0.0, record: Record::Robot(p.robot_params()) });
    out.push(Stamped { t: 0.0, record: Record::Start { pose: start, cov: None } });
    out.push(Stamped { t: 0.0, record: Record::Truth { pose } });
    out.push(Stamped { t: 0.0, record: Record::Encoders { left, right } });

    let mut follower = PurePursuit::new(Point2::new(pose.x, pose.y), &scenario.waypoints);
    // Sensor observations due in (t_prev, t] along the arc from `from`; the first step also
    // takes t = 0.
    let mut observe_until =
        |out: &mut Vec<Stamped>, from: &Pose2, t_prev: f64, t: f64, ds: f64, dth: f64, inclusive_start: bool| {
            let mut due: Vec<(f64, usize)> = Vec::new();
            for (i, &period) in periods.iter().enumerate() {
                loop {
                    let ts = sensor_count[i] as f64 * period;
                    let after_start = if inclusive_start { ts >= t_prev } else { ts > t_prev };
                    if !(after_start && ts <= t + 1e-9 * dt) {
                        break;
                    }
                    due.push((ts, i));
                    sensor_count[i] += 1;
                }
            }
            due.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
            for (ts, i) in due {
                let frac = if t > t_prev { ((ts - t_prev) / (t - t_prev)).clamp(0.0, 1.0) } else { 0.0 };
                let at = from.compose(&arc(ds * frac, dth * frac));
                if let Some(record) = scenario.sensors[i].observe(&scenario.world, &at, ts, &mut sensor_rngs[i]) {
                    out.push(Stamped { t: ts.max(t_prev), record });
                }
            }
        };
    observe_until(&mut out, &pose, 0.0, 0.0, 0.0, 0.0, true);

    let steps = (end_time / dt + 1e-9).floor() as u64;
    for k in 1..=steps {
        let (t_prev, t) = ((k - 1) as f64 / p.rate_hz, k as f64 / p.rate_hz);
        let cmd = match follower.command(&pose, p.lookahead, p.goal_tolerance, p.max_speed, p.max_turn_rate) {
            Some(c) => c,
            None if params.duration.is_some() && !scenario.waypoints.is_empty() => {
                follower = PurePursuit::new(Point2::new(pose.x, pose.y), &scenario.waypoints);
                follower
                    .command(&pose, p.lookahead, p.goal_tolerance, p.max_speed, p.max_turn_rate)
                    .unwrap_or(super::controller::Command { v: 0.0, omega: 0.0 })
            }
            None if params.duration.is_some() => super::controller::Command { v: 0.0, omega: 0.0 },
            None => break,
        };
        let (ds, dth) = (cmd.v * dt, cmd.omega * dt);
        let travel = [ds - 0.5 * dth * true_b, ds + 0.5 * dth * true_b];
        let ticks = encoders.advance(p, travel, &mut rng);
        let (delta, cov) = odometry_increment(p, ticks);
        let from = pose;
        let next = pose.compose(&arc(ds, dth));
        // Sensors due strictly before t come first, those at t after the robot's records.
        let mut sensor_records = Vec::new();
        observe_until(&mut sensor_records, &from, t_prev, t, ds, dth, false);
        let (before, at_t): (Vec<Stamped>, Vec<Stamped>) = sensor_records.into_iter().partition(|s| s.t < t);
        out.extend(before);
        pose = next;
        let [left, right] = encoders.reading(p.encoder_bits);
        out.push(Stamped { t, record: Record::Truth { pose } });
        out.push(Stamped { t, record: Record::Encoders { left, right } });
        out.push(Stamped { t, record: Record::Odometry { delta, cov: Some(cov) } });
        out.extend(at_t.into_iter().map(|s| Stamped { t, ..s }));
    }
    Ok(out)
}
