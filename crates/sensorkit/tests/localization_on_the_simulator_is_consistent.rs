//! Map-based localization on logs from the simulator: the park scenario (trees as point
//! landmarks), a model-matched robot (per-wheel slip only, k = 1e-4 m²/m, about 0.45° of
//! heading noise per 0.1 s step) and a range-bearing sensor written here (σ = 5 cm, 1°, known
//! ids, trees within 8 m, at 10 Hz), so that the simulated noise is the filter's model.
//!
//! 700 runs of 500 steps (50 s) through `localize`, from the log's encoders, checked at a
//! family-wise false-alarm rate of 0.1 % (`common::FilterRuns::consistent`): the ANEES at 10
//! evenly spaced steps inside the exact two-sided χ²(3·N)/N band at 1 − 0.0009/10 each
//! (Bonferroni), and the mean over the runs of `u = Pr{χ²(Σ m) ≤ Σ NIS}` (uniform for a
//! consistent filter) within 0.5 ± 3.89/√(12 N) (two-sided, 0.0001).
//!
//! Power: the same check on the same simulated logs must reject a filter told a 20 % too
//! small Q (the robot record's per-wheel k × 0.8; 250 runs: it moves the NIS by less than 1 %,
//! z ≈ 4.2 at 100 runs) and one told a 20 % too small R (the records' σ × √0.8; 50 runs).
//! The simulations are shared, so the 1000 localizations cost what the 1000 runs did before.
//!
//! Seed sweep (`SENSORKIT_MC_SEED` = 1…20 and the CI seed 2026, optimized test build), EKF and
//! UKF alike: the model-matched filter passes for all of them (looks' ANEES 2.704–3.286 in
//! [2.651, 3.376]; NIS z from −1.38 to 2.45); Q × 0.8 fails for all (z 6.16–10.07, although
//! 87–95 % of its runs have their time-averaged NIS inside the 95 % band, which the former
//! "≥ 92 % of runs inside" rule would have passed), and so does R × 0.8 (z 12.2).
//!
//! Seed printed; `SENSORKIT_MC_SEED=N` runs another.
#![allow(clippy::unwrap_used)] // helpers outside #[test] functions unwrap too

mod common;

use common::FilterRuns;

use nalgebra::{Matrix2, Vector2};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use sensorkit::angle::wrap_angle;
use sensorkit::geometry::Pose2;
use sensorkit::localization::{localize, FilterKind, LocalizationParams};
use sensorkit::log::{LandmarkObservation, OdometryNoise, Record, Stamped};
use sensorkit::map::{Landmark, LandmarkKind, LandmarkMap};
use sensorkit::sim::{park, simulate, LandmarkKind as SimKind, RobotSimParams, SimParams, SimSensor, World};

const LOOKS: usize = 10;
const STEPS: usize = 500;
const SIGMA_R: f64 = 0.05;
const SIGMA_B_DEG: f64 = 1.0;

/// Range and bearing to every tree within `max_range`, with Gaussian noise and known ids.
struct RangeBearingSensor {
    max_range: f64,
}

impl SimSensor for RangeBearingSensor {
    fn name(&self) -> &str {
        "range-bearing"
    }
    fn period(&self) -> f64 {
        0.1
    }
    fn observe(&self, world: &World, world_from_robot: &Pose2, _: f64, rng: &mut ChaCha8Rng) -> Option<Record> {
        let (nr, nb) = (Normal::new(0.0, SIGMA_R).unwrap(), Normal::new(0.0, SIGMA_B_DEG.to_radians()).unwrap());
        let observations: Vec<_> = world
            .landmarks_of(SimKind::Tree)
            .iter()
            .filter_map(|l| {
                let (dx, dy) = (l.position.x - world_from_robot.x, l.position.y - world_from_robot.y);
                let range = dx.hypot(dy);
                (range <= self.max_range).then(|| LandmarkObservation {
                    range: range + nr.sample(rng),
                    bearing: wrap_angle(dy.atan2(dx) - world_from_robot.theta + nb.sample(rng)),
                    id: Some(l.id),
                })
            })
            .collect();
        (!observations.is_empty()).then_some(Record::Landmarks {
            observations,
            range_sigma: Some(SIGMA_R),
            bearing_sigma: Some(SIGMA_B_DEG.to_radians()),
        })
    }
}

/// The log as a filter with a `q_scale` times too small per-wheel k and an `r_scale` times too
/// small range-bearing variance would read it (the simulated data unchanged).
fn misinformed(log: &[Stamped], q_scale: f64, r_scale: f64) -> Vec<Stamped> {
    let mut log = log.to_vec();
    for s in &mut log {
        match &mut s.record {
            Record::Robot(r) => {
                let n = r.odometry_noise.unwrap();
                r.odometry_noise = Some(OdometryNoise { k_left: n.k_left * q_scale, k_right: n.k_right * q_scale });
            }
            Record::Landmarks { range_sigma, bearing_sigma, .. } => {
                *range_sigma = range_sigma.map(|v| v * r_scale.sqrt());
                *bearing_sigma = bearing_sigma.map(|v| v * r_scale.sqrt());
            }
            _ => {}
        }
    }
    log
}

fn check(filter: FilterKind) {
    let seed = sensorkit::testdata::mc_seed(2026);
    // The model-matched filter, Q × 0.8 and R × 0.8, each on the first n simulated logs.
    let variants = [("model", 1.0, 1.0, 700u64), ("Q×0.8", 0.8, 1.0, 250), ("R×0.8", 1.0, 0.8, 50)];
    println!("{filter:?}: seed {seed} ({variants:?} simulator runs × {STEPS} steps)");
    let scenario = park().with_sensor(Box::new(RangeBearingSensor { max_range: 8.0 }));
    let map = LandmarkMap::new(
        scenario
            .world
            .landmarks_of(SimKind::Tree)
            .iter()
            .map(|l| {
                Landmark::from_mean(
                    l.id,
                    LandmarkKind::Point,
                    Vector2::new(l.position.x, l.position.y),
                    Matrix2::zeros(),
                )
            })
            .collect(),
    )
    .unwrap();
    let sim = SimParams {
        robot: RobotSimParams::model_matched(1e-4),
        duration: Some(STEPS as f64 * 0.1),
        ..Default::default()
    };
    let params = LocalizationParams { filter, ..Default::default() };
    let steps: Vec<usize> = (1..=LOOKS).map(|k| k * STEPS / LOOKS).collect();
    let mut out: Vec<FilterRuns> = variants.iter().map(|_| FilterRuns::new(steps.clone())).collect();
    for run in 0..variants.iter().map(|v| v.3).max().unwrap_or(0) {
        let log = simulate(&scenario, seed.wrapping_mul(7919).wrapping_add(run), &sim).unwrap();
        for (&(_, q_scale, r_scale, n), o) in variants.iter().zip(&mut out) {
            if run >= n {
                continue;
            }
            let out = if q_scale == 1.0 && r_scale == 1.0 {
                localize(&log, &map, &params).unwrap()
            } else {
                localize(&misinformed(&log, q_scale, r_scale), &map, &params).unwrap()
            };
            assert_eq!(out.truth_errors.len(), STEPS + 1);
            let nees_at: Vec<f64> = steps.iter().map(|&s| out.truth_errors[s].nees.unwrap()).collect();
            o.add_run(&nees_at, &out.stats.nis);
        }
    }
    let verdicts: Vec<bool> = variants.iter().zip(&out).map(|(v, o)| o.consistent(v.0)).collect();
    println!("{filter:?} seed {seed}: verdicts {:?}", variants.iter().map(|v| v.0).zip(&verdicts).collect::<Vec<_>>());
    assert!(verdicts[0], "{filter:?}: the model-matched filter fails the consistency check (seed {seed})");
    assert!(!verdicts[1], "{filter:?}: a 20% too small Q passes the consistency check (seed {seed})");
    assert!(!verdicts[2], "{filter:?}: a 20% too small R passes the consistency check (seed {seed})");
}

#[test]
fn ekf_localization_on_simulated_logs_is_consistent_and_a_20_percent_noise_error_is_caught() {
    check(FilterKind::Ekf);
}

#[test]
fn ukf_localization_on_simulated_logs_is_consistent_and_a_20_percent_noise_error_is_caught() {
    check(FilterKind::Ukf);
}
