//! Golden counts of the 13 Radish CARMEN logs (SLAM-corrected versions). The expected values were
//! computed by an independent script from the raw text with the same rules: valid when
//! `0 < r ≤ range_max` (the log's `robot_front_laser_max`, else 32 m); time stamps as the
//! reader defines them (a bad stamp keeps the last good one).

use sensorkit::io::carmen::{read_carmen, CarmenOptions};
use sensorkit::log::Record;
use sensorkit::testdata::dataset;

/// (file, scans, beams per scan, valid beams, first t, last t, sum of valid ranges in m).
const GOLDEN: [(&str, usize, usize, usize, f64, f64, f64); 13] = [
    ("acapulco-corrected.log.gz", 861, 181, 139821, 18.9984, 1382.92, 1292783.060),
    ("aces-corrected.log.gz", 440, 180, 78164, 21.0199, 1339.08, 291392.080),
    ("belgioioso-corrected.log.gz", 395, 361, 141896, 1018930000.0, 1018930000.0, 548349.070),
    ("csail-corrected.log.gz", 406, 361, 142659, 1134860000.0, 1134870000.0, 437948.090),
    ("edmonton-corrected.log.gz", 340, 180, 40104, 18.0876, 726.068, 201383.530),
    ("fhw-corrected.log.gz", 488, 180, 87144, 180.03, 2187.25, 450832.830),
    ("freiburg-079-corrected.log.gz", 4791, 360, 1688756, 0.227623, 1061.5, 4488282.530),
    ("freiburg-101-corrected.log.gz", 292, 360, 92565, 158.415, 1077.35, 610825.940),
    ("freiburg-campus-corrected.log.gz", 2008, 360, 535712, 0.0, 212.334, 9213218.070),
    ("infinite-corridor-corrected.log.gz", 1941, 180, 343542, 0.0, 4294970000.0, 1102191.140),
    ("intel-corrected.log.gz", 910, 180, 159628, 33.1085, 2684.65, 451532.780),
    ("orebro-corrected.log.gz", 237, 181, 41915, 0.0, 15.363, 158538.121),
    ("seattle-corrected.log.gz", 241, 361, 86175, 1244.18, 2409.51, 214715.140),
];

#[test]
fn every_carmen_log_has_its_golden_scan_counts_times_and_range_sums() {
    let Some(dir) = dataset("carmen-radish-corrected") else { return };
    for (file, scans, beams, valid, t0, t1, sum) in GOLDEN {
        let log = read_carmen(&dir.join(file), &CarmenOptions::default()).unwrap();
        let scan_records: Vec<(f64, &sensorkit::laser::LaserScan)> = log
            .records
            .iter()
            .filter_map(|s| match &s.record {
                Record::Scan(d) => Some((s.t, d)),
                _ => None,
            })
            .collect();
        assert_eq!(log.scans, scans, "{file}");
        assert_eq!(scan_records.len(), scans, "{file}");
        assert!(scan_records.iter().all(|(_, d)| d.ranges.len() == beams), "{file}: beams per scan");
        let n_valid: usize = scan_records.iter().map(|(_, d)| d.counts().valid).sum();
        assert_eq!(n_valid, valid, "{file}: valid beams");
        assert_eq!(scan_records[0].0, t0, "{file}: first t");
        assert_eq!(scan_records[scans - 1].0, t1, "{file}: last t");
        let total: f64 =
            scan_records.iter().flat_map(|(_, d)| d.ranges.iter().filter(|&&r| r > 0.0 && r <= d.range_max)).sum();
        // Both sums add the same decimal values in the same order; 1e-9 relative allows for the
        // script's rounding of the printed total to 1 mm.
        assert!((total - sum).abs() <= 1e-9 * sum + 1e-3, "{file}: sum {total} vs {sum}");
        // Times never decrease in the records.
        assert!(log.records.windows(2).all(|w| w[1].t >= w[0].t), "{file}");
    }
}
