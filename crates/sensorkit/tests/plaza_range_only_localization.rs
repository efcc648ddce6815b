//! Range-only localization on the real CMU Plaza logs: EKF and UKF against dead reckoning,
//! with the range scale and the range σ estimated from the innovations (no ground truth).
#![allow(clippy::unwrap_used)] // helpers outside #[test] functions unwrap too

use sensorkit::io::plaza::{read_plaza, PlazaOptions};
use sensorkit::localization::{estimate_range_model, localize, FilterKind, LocalizationParams, RangeModelParams};
use sensorkit::log::Record;
use sensorkit::testdata::dataset;

#[test]
fn filters_beat_dead_reckoning_threefold_on_both_plaza_logs_with_the_estimated_range_scale_and_sigma() {
    let Some(dir) = dataset("plaza-range-only-cmu") else { return };
    let mut failures = Vec::new();
    // The estimates, pinned to the README's table: the scale to 0.002 (the golden-section search
    // stops at a bracket of 5e-4, the table rounds to 0.001), σ to 5 mm (the search stops at
    // 0.1 %; this guards the method, not round-off).
    for (name, scale, sigma) in [("Plaza1", 1.071, 0.493), ("Plaza2", 1.070, 0.505)] {
        let log = read_plaza(&dir, name, &PlazaOptions::default()).unwrap();
        let dr_records: Vec<_> =
            log.records.iter().filter(|s| !matches!(s.record, Record::Ranges { .. })).cloned().collect();
        let dr = localize(&dr_records, &log.map, &LocalizationParams::default()).unwrap();
        let dr_ate = dr.ate_rmse().unwrap();
        let t = std::time::Instant::now();
        let est = estimate_range_model(&log.records, &log.map, &RangeModelParams::default()).unwrap().unwrap();
        println!(
            "{name}: estimated range scale {:.5}, σ {:.5} m (mean gated NIS {:.3} for {:.3}, {} ranges, {} rounds) in {:.1} s",
            est.scale.scale,
            est.sigma.sigma,
            est.sigma.mean_nis,
            est.sigma.target,
            est.sigma.count,
            est.rounds,
            t.elapsed().as_secs_f64()
        );
        failures.extend(((est.scale.scale - scale).abs() > 0.002 || (est.sigma.sigma - sigma).abs() > 0.005).then(
            || format!("{name}: scale {} and σ {} moved from {scale} and {sigma}", est.scale.scale, est.sigma.sigma),
        ));
        // The search does not depend on the σ the reader writes into the records (from below on
        // one log, from above on the other, to keep the test short), to 0.1 %: the scale search
        // stops at a bracket of 5e-4 and σ's at 0.1 %.
        let start_sigma = if name == "Plaza1" { 0.1 } else { 2.0 };
        let other = read_plaza(&dir, name, &PlazaOptions { range_sigma: start_sigma, ..Default::default() }).unwrap();
        let e = estimate_range_model(&other.records, &other.map, &RangeModelParams::default()).unwrap().unwrap();
        println!("{name} starting from σ = {start_sigma}: scale {:.5}, σ {:.5} m", e.scale.scale, e.sigma.sigma);
        failures.extend(
            ((e.scale.scale / est.scale.scale - 1.0).abs() > 1e-3
                || (e.sigma.sigma / est.sigma.sigma - 1.0).abs() > 2e-3)
                .then(|| format!("{name} from σ = {start_sigma}: {} {}", e.scale.scale, e.sigma.sigma)),
        );
        let records = est.apply(&log.records);
        for filter in [FilterKind::Ekf, FilterKind::Ukf] {
            let params = LocalizationParams { filter, ..Default::default() };
            let out = localize(&records, &log.map, &params).unwrap();
            let ate = out.ate_rmse().unwrap();
            println!(
                "{name} {filter:?}: ATE {ate:.3} m, dead reckoning {dr_ate:.3} m, applied {}, rejected {}",
                out.stats.applied, out.stats.rejected
            );
            failures
                .extend((ate > dr_ate / 3.0).then(|| format!("{name} {filter:?}: {ate} vs dead reckoning {dr_ate}")));
        }
    }
    assert!(failures.is_empty(), "{failures:?}");
}
