//! Monte Carlo consistency of map-based localization with range-bearing observations of known
//! point landmarks (known association), the simulated noise equal to the filter's model.
//!
//! The robot drives a circle of radius 5 m (0.1 m and 1.15° per step, 500 steps) among 8
//! landmarks; odometry noise σ = (1 cm, 0.5 cm, 0.5°) per step; range-bearing noise
//! σ = (5 cm, 1°); each step observes the landmarks within 6 m. 800 runs are checked at a
//! family-wise false-alarm rate of 0.1 % (`common::FilterRuns::consistent`):
//! - the ANEES at 10 evenly spaced steps inside the exact two-sided χ²(3·N)/N band at
//!   1 − 0.0009/10 each (Bonferroni over the looks);
//! - the mean over the runs of `u = Pr{χ²(Σ m) ≤ Σ NIS}` (uniform for a consistent filter)
//!   within 0.5 ± 3.89/√(12 N) (two-sided, 0.0001).
//!
//! Power: the same check, on the first 100 runs' truths and measurements, must reject a filter
//! whose Q is 20 % too small and one whose R is 20 % too small.
//!
//! Seed sweep (`SENSORKIT_MC_SEED` = 1…20 and the CI seed 2026, optimized test build), EKF and
//! UKF alike: the model-matched filter passes for all of them (looks' ANEES 2.800–3.204 in
//! [2.673, 3.351]; NIS z from −0.58 to 2.96, mean 0.71); Q × 0.8 fails for all (z 6.74–10.19,
//! while 75–92 % of its runs still have their time-averaged NIS inside the 95 % band) and so
//! does R × 0.8 (z 17.3: every run's NIS is high).
//!
//! The seed is printed; `SENSORKIT_MC_SEED=N` runs another one.
#![allow(clippy::unwrap_used)] // helpers outside #[test] functions unwrap too

mod common;

use common::FilterRuns;
use nalgebra::{Matrix2, Matrix3, Vector2, Vector3};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use sensorkit::angle::{angle_diff, wrap_angle};
use sensorkit::filters::consistency::nees;
use sensorkit::geometry::Pose2;
use sensorkit::localization::motion::OdometryStep;
use sensorkit::localization::{FilterKind, LocalizationParams, Localizer};
use sensorkit::map::{Landmark, LandmarkKind, LandmarkMap};
use sensorkit::uncertainty::Gaussian;

const STEPS: usize = 500;
const LOOKS: usize = 10;

fn normal(rng: &mut ChaCha8Rng) -> f64 {
    StandardNormal.sample(rng)
}

/// One filter of the experiment: its Q and R are the true ones times `q_scale`, `r_scale`;
/// it runs on the first `runs` Monte Carlo runs.
#[derive(Clone, Copy)]
struct Variant {
    name: &'static str,
    q_scale: f64,
    r_scale: f64,
    runs: usize,
}

fn monte_carlo(filter: FilterKind, seed: u64, variants: &[Variant]) -> Vec<FilterRuns> {
    let map = LandmarkMap::new(
        (0..8)
            .map(|i| {
                let a = i as f64 * std::f64::consts::TAU / 8.0;
                let r = if i % 2 == 0 { 8.0 } else { 2.5 };
                Landmark::from_mean(
                    i,
                    LandmarkKind::Point,
                    Vector2::new(r * a.cos(), 5.0 + r * a.sin()),
                    Matrix2::zeros(),
                )
            })
            .collect(),
    )
    .unwrap();
    let u = Pose2::new(0.1, 0.0, 0.02);
    let q_sigma = Vector3::new(0.01, 0.005, 0.5f64.to_radians());
    let q = Matrix3::from_diagonal(&q_sigma.component_mul(&q_sigma));
    let (sr, sb) = (0.05, 1.0f64.to_radians());
    let r = Matrix2::new(sr * sr, 0.0, 0.0, sb * sb);
    let p0 = Matrix3::from_diagonal(&Vector3::new(0.01, 0.01, 0.001));
    let params = LocalizationParams { filter, ..Default::default() };
    let steps: Vec<usize> = (1..=LOOKS).map(|k| k * STEPS / LOOKS).collect();
    let mut out: Vec<FilterRuns> = variants.iter().map(|_| FilterRuns::new(steps.clone())).collect();
    let total_runs = variants.iter().map(|v| v.runs).max().unwrap_or(0);
    for run in 0..total_runs {
        let mut rng = ChaCha8Rng::seed_from_u64(seed.wrapping_mul(1_000_003).wrapping_add(run as u64));
        let start = Gaussian::new(Vector3::zeros(), p0).unwrap();
        let mut truth = Pose2::from_vector(&start.sample(&mut rng));
        let active: Vec<usize> = (0..variants.len()).filter(|&i| run < variants[i].runs).collect();
        let mut locs: Vec<Localizer> =
            active.iter().map(|_| Localizer::new(map.clone(), params, start).unwrap()).collect();
        let mut nees_at: Vec<Vec<f64>> = active.iter().map(|_| Vec::with_capacity(LOOKS)).collect();
        for k in 1..=STEPS {
            let v =
                Pose2::new(q_sigma[0] * normal(&mut rng), q_sigma[1] * normal(&mut rng), q_sigma[2] * normal(&mut rng));
            truth = truth.compose(&Pose2::new(u.x + v.x, u.y + v.y, u.theta + v.theta));
            for (loc, &i) in locs.iter_mut().zip(&active) {
                loc.predict(&OdometryStep { delta: u, cov: q * variants[i].q_scale }).unwrap();
            }
            for l in map.landmarks() {
                let (dx, dy) = (l.mean().x - truth.x, l.mean().y - truth.y);
                let range = dx.hypot(dy);
                if range > 6.0 {
                    continue;
                }
                let z_r = range + sr * normal(&mut rng);
                let z_b = wrap_angle(dy.atan2(dx) - truth.theta + sb * normal(&mut rng));
                for (loc, &i) in locs.iter_mut().zip(&active) {
                    loc.observe_point(z_r, z_b, Some(l.id), &(r * variants[i].r_scale)).unwrap();
                }
            }
            if k % (STEPS / LOOKS) == 0 {
                for (loc, nees_at) in locs.iter().zip(&mut nees_at) {
                    let est = loc.state.mean;
                    let e = Vector3::new(truth.x - est[0], truth.y - est[1], angle_diff(truth.theta, est[2]));
                    nees_at.push(nees(&e, &loc.state.cov).unwrap());
                }
            }
        }
        for ((loc, &i), nees_at) in locs.iter().zip(&active).zip(&nees_at) {
            out[i].add_run(nees_at, &loc.stats.nis);
        }
    }
    out
}

fn check(filter: FilterKind) {
    let seed = sensorkit::testdata::mc_seed(2026);
    let variants = [
        Variant { name: "model", q_scale: 1.0, r_scale: 1.0, runs: 800 },
        Variant { name: "Q×0.8", q_scale: 0.8, r_scale: 1.0, runs: 100 },
        Variant { name: "R×0.8", q_scale: 1.0, r_scale: 0.8, runs: 100 },
    ];
    println!("{filter:?}: seed {seed} (800 runs × {STEPS} steps; the faults on the first 100)");
    let out = monte_carlo(filter, seed, &variants);
    let verdicts: Vec<bool> = variants.iter().zip(&out).map(|(v, o)| o.consistent(v.name)).collect();
    println!(
        "{filter:?} seed {seed}: verdicts {:?}",
        variants.iter().map(|v| v.name).zip(&verdicts).collect::<Vec<_>>()
    );
    assert!(verdicts[0], "{filter:?}: the model-matched filter fails the consistency check (seed {seed})");
    assert!(!verdicts[1], "{filter:?}: a 20% too small Q passes the consistency check (seed {seed})");
    assert!(!verdicts[2], "{filter:?}: a 20% too small R passes the consistency check (seed {seed})");
}

#[test]
fn ekf_localization_is_consistent_and_a_20_percent_noise_error_is_caught() {
    check(FilterKind::Ekf);
}

#[test]
fn ukf_localization_is_consistent_and_a_20_percent_noise_error_is_caught() {
    check(FilterKind::Ukf);
}
