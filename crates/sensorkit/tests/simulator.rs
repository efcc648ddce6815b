//! The simulator end to end: determinism, routes, encoders against the true wheel travel,
//! sensors at their own rates, drift, and the model-matched noise mode.

use nalgebra::Matrix3;
use rand_chacha::ChaCha8Rng;
use sensorkit::angle::angle_diff;
use sensorkit::geometry::{Point2, Pose2};
use sensorkit::io::jsonl::{read_log, write_log, LogReadOptions};
use sensorkit::log::{RangeObservation, Record, Stamped};
use sensorkit::sim::{
    corridor, office, scenario, simulate, RobotSimParams, Scenario, SimParams, SimSensor, World, SCENARIO_NAMES,
};
use sensorkit::uncertainty::{chi2_quantile, UncertainPose2};

fn truth(log: &[Stamped]) -> Vec<(f64, Pose2)> {
    log.iter()
        .filter_map(|s| match s.record {
            Record::Truth { pose } => Some((s.t, pose)),
            _ => None,
        })
        .collect()
}

fn encoders(log: &[Stamped]) -> Vec<(i64, i64)> {
    log.iter()
        .filter_map(|s| match s.record {
            Record::Encoders { left, right } => Some((left, right)),
            _ => None,
        })
        .collect()
}

fn short(duration: f64, robot: RobotSimParams) -> SimParams {
    SimParams { robot, duration: Some(duration), ..SimParams::default() }
}

fn temp(name: &str) -> std::path::PathBuf {
    std::env::temp_dir().join(format!("sensorkit-sim-{}-{name}", std::process::id()))
}

#[test]
fn the_same_seed_writes_the_same_bytes_and_another_seed_differs() {
    let sc = office();
    let params = short(30.0, RobotSimParams::default());
    let (a, b, c) = (temp("a.jsonl"), temp("b.jsonl"), temp("c.jsonl"));
    write_log(&a, &simulate(&sc, 42, &params).unwrap()).unwrap();
    write_log(&b, &simulate(&sc, 42, &params).unwrap()).unwrap();
    write_log(&c, &simulate(&sc, 43, &params).unwrap()).unwrap();
    let (ba, bb, bc) = (std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap(), std::fs::read(&c).unwrap());
    assert!(ba.len() > 10_000);
    assert_eq!(ba, bb, "seed 42 twice");
    assert_ne!(ba, bc, "seeds 42 and 43");
    for p in [a, b, c] {
        let _ = std::fs::remove_file(p);
    }
}

#[test]
fn a_written_log_reads_back_as_the_same_records() {
    let log =
        simulate(&office(), 2, &short(5.0, RobotSimParams { encoder_bits: Some(16), ..Default::default() })).unwrap();
    let path = temp("roundtrip.jsonl.gz");
    write_log(&path, &log).unwrap();
    let back = read_log(&path, &LogReadOptions { strict: true }).unwrap();
    let _ = std::fs::remove_file(&path);
    assert!(back.warnings.is_empty() && back.unknown_records == 0);
    assert_eq!(back.records, log, "JSON numbers round-trip exactly");
}

#[test]
fn every_scenario_drives_through_all_its_waypoints_without_touching_a_wall() {
    for name in SCENARIO_NAMES {
        let sc = scenario(name).unwrap();
        let log = simulate(&sc, 7, &SimParams::default()).unwrap();
        let path = truth(&log);
        // Waypoints in order, each passed within 0.3 m (the follower leaves a leg within half
        // its 0.5 m look-ahead, and cuts corners by less than that).
        let mut next = 0;
        for (_, p) in &path {
            if next < sc.waypoints.len() && (Point2::new(p.x, p.y) - sc.waypoints[next]).norm() < 0.3 {
                next += 1;
            }
        }
        assert_eq!(next, sc.waypoints.len(), "{name}: reached {next} of {} waypoints", sc.waypoints.len());
        let (_, last) = path.last().unwrap();
        let goal = sc.waypoints.last().unwrap();
        assert!((Point2::new(last.x, last.y) - goal).norm() < 0.1, "{name} ends at its last waypoint");
        let min_clearance =
            path.iter().map(|(_, p)| sc.world.clearance(&Point2::new(p.x, p.y))).fold(f64::INFINITY, f64::min);
        assert!(min_clearance > 0.4, "{name}: came within {min_clearance} m of an obstacle");
        assert!(log.last().unwrap().t < 600.0, "{name} finishes in reasonable time");
    }
}

#[test]
fn time_never_decreases_and_the_log_starts_with_robot_and_start() {
    for name in SCENARIO_NAMES {
        let log = simulate(&scenario(name).unwrap(), 3, &short(20.0, RobotSimParams::default())).unwrap();
        assert!(log.windows(2).all(|w| w[0].t <= w[1].t), "{name}");
        assert_eq!(log[0].record.type_name(), "robot");
        assert_eq!(log[1].record.type_name(), "start");
        // 20 s at 10 Hz: 201 truth records, the last at exactly t = 20.
        let path = sensorkit::trajectory::truth_trajectory(&log);
        assert_eq!(path.len(), 201);
        assert_eq!(path.points.last().unwrap().t, 20.0);
    }
}

#[test]
fn noiseless_encoders_match_the_exact_wheel_travel_up_to_quantization() {
    let p = RobotSimParams::noiseless();
    let log = simulate(&office(), 1, &short(60.0, p)).unwrap();
    let path = truth(&log);
    let ticks = encoders(&log);
    assert_eq!(path.len(), ticks.len());
    let c_m = p.meters_per_tick();
    let (mut heading, mut length, mut turning) = (0.0, 0.0, 0.0);
    for (i, w) in path.windows(2).enumerate() {
        let (a, b) = (w[0].1, w[1].1);
        let dth = angle_diff(b.theta, a.theta);
        let chord = (b.translation() - a.translation()).norm();
        // Arc length from the chord of a circular arc: s = c (Δθ/2) / sin(Δθ/2).
        let s = if dth.abs() > 1e-9 { chord * (0.5 * dth) / (0.5 * dth).sin() } else { chord };
        heading += dth;
        turning += dth.abs();
        length += s;
        let (l, r) = (ticks[i + 1].0 as f64 * c_m, ticks[i + 1].1 as f64 * c_m);
        // Cumulative counts are within half a tick of the true travel on each wheel.
        assert!(((l + r) / 2.0 - length).abs() <= 0.5 * c_m + 1e-9, "step {i}: distance");
        assert!(((r - l) / p.wheelbase - heading).abs() <= c_m / p.wheelbase + 1e-9, "step {i}: heading");
    }
    assert!(length > 20.0 && turning > 3.0, "the route has both travel ({length} m) and turns ({turning} rad)");
}

#[test]
fn sixteen_bit_counters_wrap_and_unwrap_to_the_same_travel() {
    let wrapped =
        simulate(&corridor(), 5, &short(30.0, RobotSimParams { encoder_bits: Some(16), ..Default::default() }))
            .unwrap();
    let plain = simulate(&corridor(), 5, &short(30.0, RobotSimParams::default())).unwrap();
    let (w, p) = (encoders(&wrapped), encoders(&plain));
    assert!(w.iter().all(|&(l, r)| (0..65_536).contains(&l) && (0..65_536).contains(&r)));
    // 30 s at up to 0.5 m/s is more than 1.34 m = 2^16 ticks, so the counters wrap at least once.
    assert!(p.last().unwrap().0 > 65_536);
    for (a, b) in w.iter().zip(&p) {
        assert_eq!(a.0, b.0.rem_euclid(65_536));
        assert_eq!(a.1, b.1.rem_euclid(65_536));
    }
}

#[test]
fn zero_or_negative_wheelbase_or_diameter_is_an_error() {
    for robot in [
        RobotSimParams { wheelbase: 0.0, ..Default::default() },
        RobotSimParams { wheelbase: -0.3, ..Default::default() },
        RobotSimParams { wheel_diameter: 0.0, ..Default::default() },
        RobotSimParams { wheel_diameter: -0.1, ..Default::default() },
    ] {
        assert!(simulate(&office(), 1, &short(1.0, robot)).is_err(), "{robot:?}");
    }
    assert!(simulate(&office(), 1, &short(-1.0, RobotSimParams::default())).is_err());
    assert!(simulate(&office(), 1, &short(f64::NAN, RobotSimParams::default())).is_err());
    assert!(simulate(&office(), 1, &short(1e9, RobotSimParams::default())).is_err(), "too many steps");
}

/// A noiseless range to beacon 0 at the origin, every `period` seconds.
struct OriginRange {
    period: f64,
}

impl SimSensor for OriginRange {
    fn name(&self) -> &str {
        "origin-range"
    }
    fn period(&self) -> f64 {
        self.period
    }
    fn observe(&self, _: &World, world_from_robot: &Pose2, _: f64, _: &mut ChaCha8Rng) -> Option<Record> {
        let range = world_from_robot.translation().norm();
        Some(Record::Ranges { observations: vec![RangeObservation { range, id: 0 }], range_sigma: None })
    }
}

#[test]
fn sensors_observe_at_their_own_rate_at_the_exact_true_pose() {
    let params = short(10.0, RobotSimParams::default());
    let sc = office().with_sensor(Box::new(OriginRange { period: 0.25 }));
    let log = simulate(&sc, 9, &params).unwrap();
    assert!(log.windows(2).all(|w| w[0].t <= w[1].t));
    let ranges: Vec<(f64, f64)> = log
        .iter()
        .filter_map(|s| match &s.record {
            Record::Ranges { observations, .. } => Some((s.t, observations[0].range)),
            _ => None,
        })
        .collect();
    // t = 0, 0.25, …, 10: 41 observations.
    assert_eq!(ranges.len(), 41);
    assert!(ranges.iter().enumerate().all(|(i, (t, _))| (t - 0.25 * i as f64).abs() < 1e-12));
    // At the full steps (t = 0.5 k) the range is that of the truth record.
    let path = truth(&log);
    for (t, r) in ranges.iter().step_by(2) {
        let (_, p) = path.iter().find(|(tt, _)| (tt - t).abs() < 1e-9).unwrap();
        assert!((p.translation().norm() - r).abs() < 1e-12);
    }
    // At quarter steps the pose lies between its neighbours.
    let (t, r) = ranges[1];
    assert_eq!(t, 0.25);
    let (before, after) = (path[2].1.translation().norm(), path[3].1.translation().norm());
    assert!(r >= before.min(after) - 1e-12 && r <= before.max(after) + 1e-12);
    // The robot's own records do not change when a sensor is attached.
    let alone = simulate(&office(), 9, &params).unwrap();
    let robot_only: Vec<&Stamped> = log.iter().filter(|s| s.record.type_name() != "ranges").collect();
    assert_eq!(robot_only.len(), alone.len());
    assert!(robot_only.iter().zip(&alone).all(|(a, b)| **a == *b));
}

fn dead_reckon(log: &[Stamped]) -> UncertainPose2 {
    let mut pose = UncertainPose2::certain(Pose2::identity());
    for s in log {
        match &s.record {
            Record::Start { pose: p, .. } => pose = UncertainPose2::certain(*p),
            Record::Odometry { delta, cov } => {
                let step = UncertainPose2::new(*delta, cov.unwrap_or_else(Matrix3::zeros)).expect("valid step");
                pose = pose.compose(&step).expect("finite pose");
            }
            _ => {}
        }
    }
    pose
}

#[test]
fn systematic_wheel_errors_make_odometry_drift_and_noiseless_odometry_does_not() {
    let sc = corridor();
    let end_error = |robot: RobotSimParams| {
        let log = simulate(&sc, 11, &SimParams { robot, ..SimParams::default() }).unwrap();
        let (_, t) = *truth(&log).last().unwrap();
        (dead_reckon(&log).mean.translation() - t.translation()).norm()
    };
    let exact = end_error(RobotSimParams::noiseless());
    let drifting = end_error(RobotSimParams { k_left: 0.0, k_right: 0.0, ..RobotSimParams::default() });
    // Noiseless: only quantization, whose heading error stays below c_m / b = 5e-5 rad, so
    // after 155 m the end is within a centimetre.
    assert!(exact < 0.01, "noiseless odometry ends {exact} m off");
    // A 0.4% diameter difference curves the path by E/b per metre: metres off after 155 m.
    assert!(drifting > 1.0, "odometry with systematic error ends only {drifting} m off");
}

#[test]
fn model_matched_noise_gives_a_consistent_dead_reckoning_covariance() {
    // k = 1e-5 m²/m: 0.14° of heading noise per 5 cm step, where linearization is good. (At
    // k = 1e-4, 0.45° per step, the ANEES of this route is 4–8% high from linearization alone
    // and still inside the band for ten seed blocks checked by hand; at 1e-5 and 1e-6 the seed
    // blocks 0, 5000, 9000, 20000 give 2.85, 3.02, 3.29, 3.17.)
    const K: f64 = 1e-5;
    // 300 runs of a 20 s route without walls (200 steps): straight, then a left turn. The mean
    // of the final NEES (3 dof) over 300 runs is χ²(900)/300; it must lie in the two-sided
    // 99.9% band, which a correct filter misses once in a thousand seeds.
    // `SENSORKIT_MC_SEED` = N runs the 300 seeds from 1000·N: N = 1…20 all pass, ANEES 2.796–3.297
    // (optimized test build).
    let sc = Scenario::new(
        "open",
        "open ground",
        World::default(),
        Pose2::identity(),
        vec![Point2::new(4.0, 0.0), Point2::new(4.0, 10.0)],
    );
    let params = short(20.0, RobotSimParams::model_matched(K));
    let runs = 300;
    let seed0 = sensorkit::testdata::mc_seed(1) * 1000;
    println!("seeds {seed0}..{}", seed0 + runs);
    let mut sum = 0.0;
    for seed in seed0..seed0 + runs {
        let log = simulate(&sc, seed, &params).unwrap();
        let (_, t) = *truth(&log).last().unwrap();
        let est = dead_reckon(&log);
        let e = nalgebra::Vector3::new(t.x - est.mean.x, t.y - est.mean.y, angle_diff(t.theta, est.mean.theta));
        sum += e.dot(&(est.cov.try_inverse().unwrap() * e));
    }
    let anees = sum / runs as f64;
    let dof = 3.0 * runs as f64;
    let (lo, hi) =
        (chi2_quantile(0.0005, dof).unwrap() / runs as f64, chi2_quantile(0.9995, dof).unwrap() / runs as f64);
    println!("ANEES {anees:.3}, band [{lo:.3}, {hi:.3}]");
    assert!(lo < anees && anees < hi, "ANEES {anees} outside [{lo}, {hi}]");
}
