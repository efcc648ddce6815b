//! Dead reckoning of the simulator's encoder logs against its ground truth: with the noise the
//! robot record declares and no systematic error, the covariance is consistent; told a 20 %
//! too small per-wheel k, or over long horizons, or with the simulator's systematic errors, it
//! is not.

// Helpers outside the #[test] functions unwrap too: a failure there is a test failure.
#![allow(clippy::unwrap_used)]

mod common;

use common::{anees_looks, print_looks, FAMILY_ALPHA};
use nalgebra::{Matrix3, Vector3};
use sensorkit::angle::angle_diff;
use sensorkit::filters::consistency::{anees, nees, BandCheck};
use sensorkit::geometry::Pose2;
use sensorkit::log::{OdometryNoise, Record, Stamped};
use sensorkit::odometry::{dead_reckon_log, DeadReckoningParams, OdometrySource};
use sensorkit::sim::{scenario, simulate, RobotSimParams, SimParams};
use sensorkit::trajectory::truth_trajectory;

const LOOKS: usize = 5;

/// The log as a dead reckoning told `k_scale` times the robot record's per-wheel k reads it.
fn with_k_scaled(log: &[Stamped], k_scale: f64) -> Vec<Stamped> {
    let mut log = log.to_vec();
    for s in &mut log {
        if let Record::Robot(r) = &mut s.record {
            let n = r.odometry_noise.unwrap();
            r.odometry_noise = Some(OdometryNoise { k_left: n.k_left * k_scale, k_right: n.k_right * k_scale });
        }
    }
    log
}

/// The NEES of `runs` simulations (seeds `first_seed..`) at 5 evenly spaced truth times, and
/// of the 5 segments between them, for dead reckonings that read the robot record's k times
/// `k_scale`, each on the first `n` of the runs, for each `(k_scale, n)` of `filters`.
///
/// The segment statistic: with `e_k` the error at look k and `Φ_k` = J1⊕ of the segment
/// `x̂_{k−1} → x̂_k` (the product of the steps' J1⊕), the first-order dead reckoning has
/// `e_k = Φ_k e_{k−1} + w_k` with `w_k` independent of the past and
/// `Cov w_k = P_k − Φ_k P_{k−1} Φ_kᵀ`. So the segments' NEES `w_kᵀ Cov(w_k)⁻¹ w_k` are
/// independent χ²(3), and their sum over the 5 segments and all runs is χ²(15·runs): a pooled
/// statistic with an exact band, unlike the looks, which share the error of the path so far.
struct Nees {
    /// `looks[k][run]`.
    looks: Vec<Vec<f64>>,
    /// All segments of all runs.
    segments: Vec<f64>,
}

fn nees_of_runs(first_seed: u64, params: &SimParams, filters: &[(f64, u64)]) -> Vec<Nees> {
    let office = scenario("office").unwrap();
    let mut out: Vec<Nees> =
        filters.iter().map(|_| Nees { looks: vec![Vec::new(); LOOKS], segments: Vec::new() }).collect();
    let runs = filters.iter().map(|f| f.1).max().unwrap_or(0);
    for seed in first_seed..first_seed + runs {
        let log = simulate(&office, seed, params).unwrap();
        let truth = truth_trajectory(&log);
        for (&(k_scale, n), out) in filters.iter().zip(&mut out) {
            if seed >= first_seed + n {
                continue;
            }
            let dr = if k_scale == 1.0 {
                dead_reckon_log(&log, &DeadReckoningParams::default()).unwrap()
            } else {
                dead_reckon_log(&with_k_scaled(&log, k_scale), &DeadReckoningParams::default()).unwrap()
            };
            assert_eq!(dr.source, OdometrySource::Encoders);
            let start = &dr.trajectory.points[0];
            let (mut prev_pose, mut prev_cov, mut prev_err) =
                (start.pose, start.cov.unwrap(), error(&truth.points[0].pose, &start.pose));
            for k in 0..LOOKS {
                let t = &truth.points[(k + 1) * (truth.points.len() - 1) / LOOKS];
                let est = &dr.trajectory.points[dr.trajectory.nearest_index(t.t, 1e-9).unwrap()];
                let (e, p) = (error(&t.pose, &est.pose), est.cov.unwrap());
                out.looks[k].push(nees(&e, &p).unwrap());
                let phi = prev_pose.compose_jacobians(&prev_pose.between(&est.pose)).wrt_a;
                let seg_cov: Matrix3<f64> = p - phi * prev_cov * phi.transpose();
                out.segments.push(nees(&(e - phi * prev_err), &seg_cov).unwrap());
                (prev_pose, prev_cov, prev_err) = (est.pose, p, e);
            }
        }
    }
    out
}

/// `truth ⊖ estimate` componentwise, the angle on the circle.
fn error(truth: &Pose2, est: &Pose2) -> Vector3<f64> {
    Vector3::new(truth.x - est.x, truth.y - est.y, angle_diff(truth.theta, est.theta))
}

/// The family check at α = 0.1 %: the looks' ANEES inside their bands at 1 − 0.9 α/5 each and
/// the pooled segment ANEES inside its exact χ²(15·runs) band at 1 − 0.1 α. Printed. The pooled
/// statistic gets the small share because it is the sharp one and the first-order covariance
/// leaves it slightly high (over 21 blocks of 200 runs: mean 3.025, spread 0.089 where the exact
/// χ² has 0.077); with the 0.1 % share that costs about 0.1 % of seeds, with half of α 0.3 %.
fn consistent(name: &str, n: &Nees) -> bool {
    let looks = anees_looks(&n.looks, 3, 0.9 * FAMILY_ALPHA);
    let steps: Vec<usize> = (1..=LOOKS).collect();
    print_looks(&format!("{name} look"), &steps, &looks);
    let pooled: BandCheck = anees(&n.segments, 3, 1.0 - 0.1 * FAMILY_ALPHA).unwrap();
    println!("  {name}: pooled segment ANEES {:.3} in [{:.3}, {:.3}]", pooled.value, pooled.lower, pooled.upper);
    looks.iter().all(|b| b.inside) && pooled.inside
}

/// Seed sweep (`SENSORKIT_MC_SEED` = N runs the 200 seeds from 1000·N; N = 1…21, optimized
/// test build): the model-matched dead reckoning passes for all 21 blocks (looks' ANEES
/// 2.737–3.621 in [2.394, 3.693], pooled segment ANEES 2.899–3.229 in [2.708, 3.311]); told a
/// 20 % too small k it fails for all 21 (pooled segment ANEES 3.623–4.037).
#[test]
fn simulated_encoder_odometry_is_consistent_over_short_horizons_and_a_20_percent_too_small_k_is_caught() {
    let first_seed = sensorkit::testdata::mc_seed(1) * 1000;
    let runs = 200;
    // 50 steps: the banana's along-track bias is ≈ ΔU σθ n^1.5 / (2b) ≈ 0.17 σ_x here (see the
    // next test), small enough for the first-order covariance to hold.
    let params = SimParams { robot: RobotSimParams::model_matched(1e-4), duration: Some(5.0), ..Default::default() };
    println!("seeds {first_seed}..{}", first_seed + runs);
    // The 20 % too small k on the same runs: pooled ANEES ≈ 3.75 against an upper bound of 3.31.
    let n = nees_of_runs(first_seed, &params, &[(1.0, runs), (0.8, runs)]);
    let (model, small_k) = (consistent("model", &n[0]), consistent("k×0.8", &n[1]));
    assert!(model, "the model-matched dead reckoning is inconsistent (seeds {first_seed}..)");
    assert!(!small_k, "a 20% too small k passes the consistency check (seeds {first_seed}..)");
}

#[test]
fn over_long_horizons_the_linearized_covariance_misses_the_banana() {
    // 600 steps of 5 cm at ≈ 0.45° of heading noise per step: the second-order along-track
    // bias ≈ ΔU σθ² n²/4 ≈ 0.28 m dwarfs the along-track σ ≈ σθ (b/2) √n ≈ 4 cm.
    let params = SimParams { robot: RobotSimParams::model_matched(1e-4), duration: Some(60.0), ..Default::default() };
    let n = nees_of_runs(1000, &params, &[(1.0, 50)]);
    assert!(!consistent("60 s", &n[0]));
    let last = anees(&n[0].looks[LOOKS - 1], 3, 1.0 - 0.9 * FAMILY_ALPHA / LOOKS as f64).unwrap();
    assert!(last.value > last.upper, "{last:?}");
}

#[test]
fn the_simulators_systematic_errors_make_dead_reckoning_overconfident() {
    let params = SimParams { robot: RobotSimParams::default(), duration: Some(60.0), ..Default::default() };
    let n = nees_of_runs(1000, &params, &[(1.0, 50)]);
    assert!(!consistent("diameter and wheelbase errors", &n[0]));
    let last = anees(&n[0].looks[LOOKS - 1], 3, 1.0 - 0.9 * FAMILY_ALPHA / LOOKS as f64).unwrap();
    assert!(last.value > last.upper, "{last:?}");
}
