//! Monte Carlo consistency of map-based localization with range-bearing observations of known
//! point landmarks (known association), the simulated noise equal to the filter's model.
//!
//! 1000 runs × 500 steps. The robot drives a circle of radius 5 m (0.1 m and 1.15° per step)
//! among 8 landmarks; odometry noise σ = (1 cm, 0.5 cm, 0.5°) per step; range-bearing noise
//! σ = (5 cm, 1°); each step observes the landmarks within 6 m. Checks:
//! - ANEES at 10 evenly spaced steps inside the two-sided χ² band for 3·N dof / N, at
//!   1 − 0.05/10 = 99.5% (Bonferroni over the 10 looks);
//! - the time-averaged NIS of each run inside its 95% band (dof = sum of measurement sizes)
//!   for at least 92% of the runs.
//!
//! The seed is printed; `SENSORKIT_MC_SEED=N` runs another one (seeds 1–10 were checked by hand,
//! see README).
#![allow(clippy::unwrap_used)] // helpers outside #[test] functions unwrap too

use nalgebra::{Matrix2, Matrix3, Vector2, Vector3};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use sensorkit::angle::{angle_diff, wrap_angle};
use sensorkit::filters::consistency::{anees, nees, time_averaged_nis};
use sensorkit::geometry::Pose2;
use sensorkit::localization::motion::OdometryStep;
use sensorkit::localization::{FilterKind, Landmark, LandmarkKind, LandmarkMap, LocalizationParams, Localizer};
use sensorkit::uncertainty::Gaussian;

const RUNS: usize = 1000;
const STEPS: usize = 500;
const LOOKS: usize = 10;

fn normal(rng: &mut ChaCha8Rng) -> f64 {
    StandardNormal.sample(rng)
}

struct McResult {
    anees: Vec<(f64, f64, f64, bool)>,
    nis_inside_fraction: f64,
}

fn monte_carlo(filter: FilterKind, seed: u64) -> McResult {
    let map = LandmarkMap::new(
        (0..8)
            .map(|i| {
                let a = i as f64 * std::f64::consts::TAU / 8.0;
                let r = if i % 2 == 0 { 8.0 } else { 2.5 };
                Landmark {
                    id: i,
                    kind: LandmarkKind::Point,
                    mean: Vector2::new(r * a.cos(), 5.0 + r * a.sin()),
                    cov: Matrix2::zeros(),
                }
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
    let mut nees_at: Vec<Vec<f64>> = (0..LOOKS).map(|_| Vec::with_capacity(RUNS)).collect();
    let mut nis_inside = 0;
    for run in 0..RUNS {
        let mut rng = ChaCha8Rng::seed_from_u64(seed.wrapping_mul(1_000_003).wrapping_add(run as u64));
        let start = Gaussian::new(Vector3::zeros(), p0).unwrap();
        let mut truth = Pose2::from_vector(&start.sample(&mut rng));
        let mut loc = Localizer::new(&map, params, start).unwrap();
        for k in 1..=STEPS {
            let v =
                Pose2::new(q_sigma[0] * normal(&mut rng), q_sigma[1] * normal(&mut rng), q_sigma[2] * normal(&mut rng));
            truth = truth.compose(&Pose2::new(u.x + v.x, u.y + v.y, u.theta + v.theta));
            loc.predict(&OdometryStep { delta: u, cov: q }).unwrap();
            for l in &map.landmarks {
                let (dx, dy) = (l.mean.x - truth.x, l.mean.y - truth.y);
                let range = dx.hypot(dy);
                if range > 6.0 {
                    continue;
                }
                let z_r = range + sr * normal(&mut rng);
                let z_b = wrap_angle(dy.atan2(dx) - truth.theta + sb * normal(&mut rng));
                loc.observe_point(z_r, z_b, Some(l.id), &r).unwrap();
            }
            if k % (STEPS / LOOKS) == 0 {
                let est = loc.state.mean;
                let e = Vector3::new(truth.x - est[0], truth.y - est[1], angle_diff(truth.theta, est[2]));
                nees_at[k / (STEPS / LOOKS) - 1].push(nees(&e, &loc.state.cov).unwrap());
            }
        }
        if time_averaged_nis(&loc.stats.nis, 0.95).unwrap().inside {
            nis_inside += 1;
        }
    }
    let p_look = 1.0 - 0.05 / LOOKS as f64;
    McResult {
        anees: nees_at
            .iter()
            .map(|v| {
                let b = anees(v, 3, p_look).unwrap();
                (b.value, b.lower, b.upper, b.inside)
            })
            .collect(),
        nis_inside_fraction: nis_inside as f64 / RUNS as f64,
    }
}

fn seed() -> u64 {
    sensorkit::testdata::mc_seed(2026)
}

fn check(filter: FilterKind) {
    let seed = seed();
    println!("{filter:?}: seed {seed} ({RUNS} runs × {STEPS} steps)");
    let res = monte_carlo(filter, seed);
    for (k, (v, lo, hi, inside)) in res.anees.iter().enumerate() {
        println!(
            "  step {:3}: ANEES {v:.3} in [{lo:.3}, {hi:.3}] {}",
            (k + 1) * STEPS / LOOKS,
            if *inside { "ok" } else { "OUT" }
        );
    }
    println!("  time-averaged NIS inside its 95% band in {:.1}% of runs", 100.0 * res.nis_inside_fraction);
    assert!(res.anees.iter().all(|a| a.3), "{filter:?}: ANEES outside the Bonferroni band (seed {seed})");
    assert!(res.nis_inside_fraction >= 0.92, "{filter:?}: {} (seed {seed})", res.nis_inside_fraction);
}

#[test]
fn ekf_localization_is_consistent_over_1000_runs() {
    check(FilterKind::Ekf);
}

#[test]
fn ukf_localization_is_consistent_over_1000_runs() {
    check(FilterKind::Ukf);
}
