//! `read_any_log` recognises CARMEN logs (including those that begin with `ODOM`, like MRPT
//! text) and gives the scan counts of the CARMEN golden test.

use sensorkit::io::{detect_log_format, read_any_log, LogFormat, ReadOptions};
use sensorkit::log::Record;
use sensorkit::testdata::dataset;

#[test]
fn read_any_log_gives_the_golden_scan_counts_of_carmen_logs() {
    let Some(dir) = dataset("carmen-radish-corrected") else { return };
    // The golden counts of tests/carmen_logs_match_their_golden_counts.rs. acapulco and orebro
    // begin with an ODOM line, aces with PARAM lines.
    for (file, scans) in
        [("acapulco-corrected.log.gz", 861), ("aces-corrected.log.gz", 440), ("orebro-corrected.log.gz", 237)]
    {
        let path = dir.join(file);
        assert_eq!(detect_log_format(&path).unwrap(), LogFormat::Carmen, "{file}");
        let log = read_any_log(&path, &ReadOptions::default()).unwrap();
        let n = log.records.iter().filter(|s| matches!(s.record, Record::Scan(_))).count();
        assert_eq!(n, scans, "{file}");
        assert_eq!(log.skipped_lines, 0, "{file}");
        assert!(log.records.windows(2).all(|w| w[1].t >= w[0].t), "{file}");
    }
}
