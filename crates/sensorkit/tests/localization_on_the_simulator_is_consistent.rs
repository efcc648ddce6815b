//! Map-based localization on logs from the simulator: the park scenario (trees as point
//! landmarks), a model-matched robot (per-wheel slip only, k = 1e-4 m²/m, about 0.45° of
//! heading noise per 0.1 s step) and a range-bearing sensor written here (σ = 5 cm, 1°, known
//! ids, trees within 8 m, at 10 Hz), so that the simulated noise is the filter's model.
//!
//! 1000 runs × 500 steps (50 s) through `localize`, from the log's encoders: ANEES at 10 evenly
//! spaced steps inside the 99.5% band (95% Bonferroni-corrected over 10 looks) for 3·N dof / N,
//! and the time-averaged NIS of each run inside its 95% band for at least 92% of the runs.
//! Seed printed; `SENSORKIT_MC_SEED=N` runs another.
#![allow(clippy::unwrap_used)] // helpers outside #[test] functions unwrap too

use nalgebra::{Matrix2, Vector2};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use sensorkit::angle::wrap_angle;
use sensorkit::filters::consistency::{anees, time_averaged_nis};
use sensorkit::geometry::Pose2;
use sensorkit::localization::{localize, FilterKind, Landmark, LandmarkKind, LandmarkMap, LocalizationParams};
use sensorkit::log::{LandmarkObservation, Record};
use sensorkit::sim::{park, simulate, LandmarkKind as SimKind, RobotSimParams, SimParams, SimSensor, World};

const RUNS: u64 = 1000;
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

fn check(filter: FilterKind) {
    let seed = sensorkit::testdata::mc_seed(2026);
    println!("{filter:?}: seed {seed} ({RUNS} simulator runs × {STEPS} steps)");
    let scenario = park().with_sensor(Box::new(RangeBearingSensor { max_range: 8.0 }));
    let map = LandmarkMap::new(
        scenario
            .world
            .landmarks_of(SimKind::Tree)
            .iter()
            .map(|l| Landmark {
                id: l.id,
                kind: LandmarkKind::Point,
                mean: Vector2::new(l.position.x, l.position.y),
                cov: Matrix2::zeros(),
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
    let mut looks: Vec<Vec<f64>> = (0..LOOKS).map(|_| Vec::new()).collect();
    let mut nis_inside = 0;
    for run in 0..RUNS {
        let log = simulate(&scenario, seed.wrapping_mul(7919).wrapping_add(run), &sim).unwrap();
        let out = localize(&log, &map, &params).unwrap();
        assert_eq!(out.truth_errors.len(), STEPS + 1);
        for (k, look) in looks.iter_mut().enumerate() {
            look.push(out.truth_errors[(k + 1) * STEPS / LOOKS].nees.unwrap());
        }
        nis_inside += time_averaged_nis(&out.stats.nis, 0.95).unwrap().inside as usize;
    }
    let mut all_inside = true;
    for (k, look) in looks.iter().enumerate() {
        let b = anees(look, 3, 1.0 - 0.05 / LOOKS as f64).unwrap();
        println!("  step {:3}: ANEES {:.3} in [{:.3}, {:.3}]", (k + 1) * STEPS / LOOKS, b.value, b.lower, b.upper);
        all_inside &= b.inside;
    }
    let frac = nis_inside as f64 / RUNS as f64;
    println!("  time-averaged NIS inside its 95% band in {:.1}% of runs", 100.0 * frac);
    assert!(all_inside, "{filter:?}: ANEES outside the Bonferroni band (seed {seed})");
    assert!(frac >= 0.92, "{filter:?}: {frac} (seed {seed})");
}

#[test]
fn ekf_localization_on_simulated_logs_is_consistent() {
    check(FilterKind::Ekf);
}

#[test]
fn ukf_localization_on_simulated_logs_is_consistent() {
    check(FilterKind::Ukf);
}
