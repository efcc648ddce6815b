//! Dead reckoning of the simulator's encoder logs against its ground truth: with the noise the
//! robot record declares and no systematic error, the covariance is consistent.

// Helpers outside the #[test] functions unwrap too: a failure there is a test failure.
#![allow(clippy::unwrap_used)]

use nalgebra::Vector3;
use sensorkit::angle::angle_diff;
use sensorkit::log::Record;
use sensorkit::odometry::{dead_reckon_log, DeadReckoningParams, OdometrySource};
use sensorkit::sim::{scenario, simulate, RobotSimParams, SimParams};
use sensorkit::uncertainty::chi2_quantile;

/// ANEES over `runs` simulations (seeds `first_seed..`) at 5 evenly spaced truth times.
fn anees(first_seed: u64, runs: u64, params: &SimParams) -> Vec<f64> {
    let office = scenario("office").unwrap();
    let mut sums = [0.0; 5];
    for seed in first_seed..first_seed + runs {
        let log = simulate(&office, seed, params).unwrap();
        let dr = dead_reckon_log(&log, &DeadReckoningParams::default()).unwrap();
        assert_eq!(dr.source, OdometrySource::Encoders);
        let truth: Vec<_> = log
            .iter()
            .filter_map(|s| if let Record::Truth { pose } = s.record { Some((s.t, pose)) } else { None })
            .collect();
        for (k, sum) in sums.iter_mut().enumerate() {
            let (t, pose) = truth[(k + 1) * (truth.len() - 1) / 5];
            let i = dr.trajectory.nearest_index(t, 1e-9).unwrap();
            let est = &dr.trajectory.points[i];
            let e = Vector3::new(pose.x - est.pose.x, pose.y - est.pose.y, angle_diff(pose.theta, est.pose.theta));
            *sum += e.dot(&(est.cov.unwrap().try_inverse().unwrap() * e));
        }
    }
    sums.iter().map(|s| s / runs as f64).collect()
}

#[test]
fn simulated_encoder_odometry_is_consistent_over_short_horizons_without_systematic_error() {
    let (first_seed, runs) = (1000, 200);
    // 50 steps: the banana's along-track bias is ≈ ΔU σθ n^1.5 / (2b) ≈ 0.17 σ_x here (see the
    // next test), small enough for the first-order covariance to hold.
    let params = SimParams { robot: RobotSimParams::model_matched(1e-4), duration: Some(5.0), ..Default::default() };
    let a = anees(first_seed, runs, &params);
    // Two-sided 99 % per look: 95 % Bonferroni-corrected for 5 looks, 3 states × 200 runs.
    let dof = 3.0 * runs as f64;
    let (lo, hi) = (chi2_quantile(0.005, dof).unwrap() / runs as f64, chi2_quantile(0.995, dof).unwrap() / runs as f64);
    println!("seeds {first_seed}..{}: ANEES {a:?}, band [{lo:.3}, {hi:.3}]", first_seed + runs);
    assert!(a.iter().all(|&v| lo <= v && v <= hi), "{a:?}");
}

#[test]
fn over_long_horizons_the_linearized_covariance_misses_the_banana() {
    // 600 steps of 5 cm at ≈ 0.45° of heading noise per step: the second-order along-track
    // bias ≈ ΔU σθ² n²/4 ≈ 0.28 m dwarfs the along-track σ ≈ σθ (b/2) √n ≈ 4 cm.
    let params = SimParams { robot: RobotSimParams::model_matched(1e-4), duration: Some(60.0), ..Default::default() };
    let a = anees(1000, 50, &params);
    let hi = chi2_quantile(0.995, 150.0).unwrap() / 50.0;
    println!("60 s without systematic error: ANEES {a:?}, upper bound {hi:.3}");
    assert!(a[4] > hi, "{a:?}");
}

#[test]
fn the_simulators_systematic_errors_make_dead_reckoning_overconfident() {
    let params = SimParams { robot: RobotSimParams::default(), duration: Some(60.0), ..Default::default() };
    let a = anees(1000, 50, &params);
    let hi = chi2_quantile(0.995, 150.0).unwrap() / 50.0;
    println!("default robot (diameter and wheelbase errors): ANEES {a:?}, upper bound {hi:.3}");
    assert!(a[4] > hi, "{a:?}");
}

/// Run by hand: `cargo test --test dead_reckoning_on_the_simulator -- --ignored --nocapture`.
#[test]
#[ignore]
fn short_horizon_consistency_holds_for_other_seed_blocks() {
    let params = SimParams { robot: RobotSimParams::model_matched(1e-4), duration: Some(5.0), ..Default::default() };
    let (lo, hi) = (chi2_quantile(0.005, 600.0).unwrap() / 200.0, chi2_quantile(0.995, 600.0).unwrap() / 200.0);
    let passed = [0u64, 2000, 3000, 4000, 5000, 6000, 7000, 8000, 9000, 10000]
        .iter()
        .filter(|&&first| {
            let a = anees(first, 200, &params);
            let ok = a.iter().all(|&v| lo <= v && v <= hi);
            println!("seeds {first}..{}: {} {a:?}", first + 200, if ok { "pass" } else { "FAIL" });
            ok
        })
        .count();
    println!("{passed} of 10 seed blocks pass");
    assert!(passed >= 8);
}
