//! The range scale and σ estimated from the innovations recover the simulator's values: the
//! office scenario's 4 beacons, a model-matched robot (per-wheel slip only) and a range-only
//! sensor with a known σ whose ranges are made a known factor too long.
//!
//! Seed sweep (`SENSORKIT_MC_SEED` = 1…20, optimized test build): all pass, with σ from 0.2926
//! to 0.3081 m (±2.7 %, against the 8 % tolerance: the estimates' spread is ≈ 1.7 %, so the
//! tolerance is ≈ 4.7 standard deviations, a false alarm well below one seed in a thousand) and
//! the scale 1.040–1.042 (tolerance ±0.004 around 1.04).
#![allow(clippy::unwrap_used)] // helpers outside #[test] functions unwrap too

use sensorkit::localization::{
    estimate_range_model, localize, scale_ranges, set_range_sigma, LocalizationParams, RangeModelParams,
};
use sensorkit::sim::{ground_truth_map, office, simulate, BeaconRangeSensor, RobotSimParams, SimParams};

const SIGMA: f64 = 0.3;
const SCALE: f64 = 1.04;

#[test]
fn range_scale_and_sigma_are_recovered_from_a_simulated_range_only_log() {
    let seed = sensorkit::testdata::mc_seed(2026);
    let scenario =
        office().with_sensor(Box::new(BeaconRangeSensor { range_sigma: SIGMA, ..BeaconRangeSensor::default() }));
    let map = ground_truth_map(&scenario.world).unwrap();
    let sim = SimParams { robot: RobotSimParams::model_matched(1e-4), duration: Some(300.0), ..Default::default() };
    let log = simulate(&scenario, seed, &sim).unwrap();
    // Ranges SCALE too long, and records that claim σ = 1 m: both must be estimated.
    let log = set_range_sigma(&scale_ranges(&log, 1.0 / SCALE), 1.0);
    let est = estimate_range_model(&log, &map, &RangeModelParams::default()).unwrap().unwrap();
    let out = localize(&est.apply(&log), &map, &LocalizationParams::default()).unwrap();
    println!(
        "seed {seed}: scale {:.4} (true {SCALE}), σ {:.4} m (true {SIGMA}), {} ranges, {} rounds, ATE {:.3} m",
        est.scale.scale,
        est.sigma.sigma,
        est.sigma.count,
        est.rounds,
        out.ate_rmse().unwrap()
    );
    // About 2400 ranges: the mean NIS has a standard error of √(2/2400) ≈ 2.9 %, σ about half of
    // that; 8 % is more than 5 standard errors. The scale's fine grid step is 0.001.
    assert!(est.sigma.bracketed);
    assert!((est.sigma.sigma / SIGMA - 1.0).abs() < 0.08, "σ {}", est.sigma.sigma);
    assert!((est.scale.scale - SCALE).abs() < 0.004, "scale {}", est.scale.scale);
}
