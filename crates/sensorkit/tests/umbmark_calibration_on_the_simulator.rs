//! UMBmark on the simulator: a robot with known wheel-diameter and wheelbase errors drives
//! the 4 m square both ways steering on its own odometry; the calibration recovers the errors
//! and removes most of the drift, on the square and on the office loop.

use sensorkit::geometry::Pose2;
use sensorkit::log::{Record, Stamped};
use sensorkit::odometry::SquareDirection;
use sensorkit::odometry::{umbmark_calibration, DifferentialDrive, PoseUpdateForm};
use sensorkit::sim::{
    office, simulate, umbmark, umbmark_square, RobotSimParams, SimParams, Steering, UmbmarkParams, UmbmarkRuns,
};

/// Right wheel 0.4 % larger than the left (their mean is right), wheelbase 1.5 % longer than
/// nominal, slip `k` m²/m on each wheel.
fn robot(k: f64) -> RobotSimParams {
    RobotSimParams {
        diameter_error_left: -0.002,
        diameter_error_right: 0.002,
        wheelbase_error: 0.006,
        k_left: k,
        k_right: k,
        ..UmbmarkParams::default().robot
    }
}

/// Dead reckoning of a log's encoders with `drive` from the first truth pose: the RMS and the
/// final position error against the truth (m).
fn drift(log: &[Stamped], drive: &DifferentialDrive) -> (f64, f64) {
    let (mut est, mut truth): (Option<Pose2>, Option<Pose2>) = (None, None);
    let mut last = None;
    let (mut sum2, mut n) = (0.0, 0);
    for s in log {
        match s.record {
            Record::Truth { pose } => truth = Some(pose),
            Record::Encoders { left, right } => {
                est = match (last, est) {
                    (Some((l0, r0)), Some(e)) => {
                        Some(e.compose(&drive.increment_from_ticks(left - l0, right - r0, PoseUpdateForm::Arc)))
                    }
                    _ => truth,
                };
                last = Some((left, right));
                sum2 += (est.unwrap().translation() - truth.unwrap().translation()).norm_squared();
                n += 1;
            }
            _ => {}
        }
    }
    let end = (est.unwrap().translation() - truth.unwrap().translation()).norm();
    ((sum2 / n as f64).sqrt(), end)
}

/// Standard errors of the mean `E_d` and `E_b` over the runs, from the spread of the per-pair
/// estimates (UMBmark is linear in the end errors, so the estimate from the centres of gravity
/// is the mean of the per-pair ones up to O(β²)).
fn standard_errors(runs: &UmbmarkRuns, side: f64) -> (f64, f64) {
    let n = runs.clockwise.len() as f64;
    let (mut d, mut b) = (Vec::new(), Vec::new());
    for (cw, ccw) in runs.clockwise.iter().zip(&runs.counter_clockwise) {
        let c = umbmark_calibration(side, runs.drive.wheelbase, &[*cw], &[*ccw]).unwrap();
        d.push(c.diameter_ratio);
        b.push(c.wheelbase_scale);
    }
    let se = |v: &[f64]| {
        let m = v.iter().sum::<f64>() / n;
        (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0) / n).sqrt()
    };
    (se(&d), se(&b))
}

#[test]
fn umbmark_on_the_simulator_recovers_the_errors_and_calibration_removes_most_of_the_drift() {
    // A hard floor: slip k = 1e-6 m²/m (1 mm standard deviation per wheel after 1 m).
    let seed = 1;
    println!("seed {seed}");
    let params = UmbmarkParams { robot: robot(1e-6), ..UmbmarkParams::default() };
    let nominal = params.robot.nominal_drive();
    let truth = params.robot.true_drive();
    let (e_d, e_b) = (truth.meters_per_tick_right / truth.meters_per_tick_left, truth.wheelbase / nominal.wheelbase);

    let before = umbmark(&params, seed).unwrap();
    let cal = before.calibrate(&params).unwrap();
    let corrected = cal.apply(&nominal);
    // New seeds for the check, so that it does not reuse the slip it was calibrated on.
    let after = umbmark(&UmbmarkParams { drive: Some(corrected), ..params }, seed + 1000).unwrap();
    let (se_d, se_b) = standard_errors(&before, params.side);
    println!(
        "E_max,syst {:.4} m -> {:.4} m; E_d {:.5} (true {e_d:.5}, se {se_d:.1e}), E_b {:.5} (true {e_b:.5}, se {se_b:.1e})",
        before.max_systematic_error(),
        after.max_systematic_error(),
        cal.diameter_ratio,
        cal.wheelbase_scale
    );
    // Tolerances: 4 standard errors of the slip, plus the first-order model's own error,
    // measured with exact kinematics in `odometry::calibration` (2e-4 on E_d, 2e-3 on E_b for
    // errors of this size). Quantization (20 µm per tick, never accumulated) is negligible.
    assert!((cal.diameter_ratio - e_d).abs() < 4.0 * se_d + 2e-4, "{cal:?}");
    assert!((cal.wheelbase_scale - e_b).abs() < 4.0 * se_b + 2e-3, "{cal:?}");
    // Measured 0.713 → 0.038 m (−95 %); over seeds 1, 11, 21, 31, 41: −92 % to −99 %.
    assert!(after.max_systematic_error() < 0.2 * before.max_systematic_error());

    // The office loop (81 m) with the same robot, steered on the truth: the same ticks dead
    // reckoned with the nominal and the calibrated model.
    let log = simulate(&office(), seed, &SimParams { robot: params.robot, ..SimParams::default() }).unwrap();
    let (rms0, end0) = drift(&log, &nominal);
    let (rms1, end1) = drift(&log, &corrected);
    let (rms_true, end_true) = drift(&log, &truth);
    println!(
        "office: RMS {rms0:.3} -> {rms1:.3} m, end {end0:.3} -> {end1:.3} m (true model: {rms_true:.3}, {end_true:.3})"
    );
    // Measured RMS 5.2 → 0.21 m, end 10.6 → 0.37 m; over the five seeds −90 % to −98 %.
    assert!(rms1 < 0.2 * rms0 && end1 < 0.2 * end0);
}

#[test]
fn with_the_true_geometry_and_no_slip_the_robot_closes_the_square_by_odometry() {
    // Steering on odometry with the true drive model and no slip: what the robot believes is
    // the truth up to quantization (half a tick, 10 µm, per wheel), so the square closes.
    let robot = RobotSimParams { k_left: 0.0, k_right: 0.0, ..robot(0.0) };
    let params = UmbmarkParams { robot, runs: 1, drive: Some(robot.true_drive()), ..UmbmarkParams::default() };
    let runs = umbmark(&params, 3).unwrap();
    // 10 µm of wheel travel is 25 µrad of heading on b = 0.4 m, 0.1 mm over the 4 m legs.
    assert!(runs.max_systematic_error() < 1e-3, "{runs:?}");
    // The nominal model, with the same robot, misses by decimetres.
    let nominal = umbmark(&UmbmarkParams { drive: None, ..params }, 3).unwrap();
    assert!(nominal.max_systematic_error() > 0.3, "{nominal:?}");
}

#[test]
fn steering_on_odometry_is_deterministic_and_leaves_the_logged_odometry_nominal() {
    let robot = robot(1e-5);
    let square = umbmark_square(4.0, SquareDirection::Clockwise);
    let steer = SimParams { robot, steering: Steering::Odometry(robot.true_drive()), ..SimParams::default() };
    let a = simulate(&square, 5, &steer).unwrap();
    assert_eq!(a, simulate(&square, 5, &steer).unwrap());
    let by_truth = simulate(&square, 5, &SimParams { robot, ..SimParams::default() }).unwrap();
    assert_ne!(a, by_truth, "the two modes drive differently");
    // The robot record is nominal in both modes.
    assert_eq!(a[0], by_truth[0]);
    let bad = SimParams {
        steering: Steering::Odometry(DifferentialDrive { wheelbase: 0.0, ..robot.nominal_drive() }),
        ..steer
    };
    assert!(simulate(&square, 5, &bad).is_err());
}
