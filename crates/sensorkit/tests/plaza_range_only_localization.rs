//! Range-only localization on the real CMU Plaza logs: EKF and UKF against dead reckoning,
//! with the range scale estimated from the innovations (no ground truth).
#![allow(clippy::unwrap_used)] // helpers outside #[test] functions unwrap too

use sensorkit::io::plaza::{read_plaza, PlazaOptions};
use sensorkit::localization::{
    estimate_range_scale, localize, scale_ranges, FilterKind, LocalizationParams, RangeScaleParams,
};
use sensorkit::log::Record;
use sensorkit::testdata::dataset;

#[test]
fn filters_beat_dead_reckoning_threefold_on_both_plaza_logs_with_the_estimated_range_scale() {
    let Some(dir) = dataset("plaza-range-only-cmu") else { return };
    let mut failures = Vec::new();
    for name in ["Plaza1", "Plaza2"] {
        let log = read_plaza(&dir, name, &PlazaOptions::default()).unwrap();
        let dr_records: Vec<_> =
            log.records.iter().filter(|s| !matches!(s.record, Record::Ranges { .. })).cloned().collect();
        let dr = localize(&dr_records, &log.map, &LocalizationParams::default()).unwrap();
        let dr_ate = dr.ate_rmse().unwrap();
        let t = std::time::Instant::now();
        let est = estimate_range_scale(&log.records, &log.map, &RangeScaleParams::default()).unwrap().unwrap();
        println!("{name}: estimated range scale {:.3} in {:.1} s", est.scale, t.elapsed().as_secs_f64());
        let records = scale_ranges(&log.records, est.scale);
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
