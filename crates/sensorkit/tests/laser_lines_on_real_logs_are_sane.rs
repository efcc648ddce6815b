//! Every line extractor on real scans: the 13 CARMEN logs and the MRPT text logs of the Intel
//! lab and Málaga, every 20th scan. The outputs must be finite, ρ ≥ 0, covariances PSD, every
//! reading accounted for, and the counts plausible for indoor scans.

use sensorkit::io::carmen::{read_carmen, CarmenOptions};
use sensorkit::io::{read_any_log, ReadOptions};
use sensorkit::laser::lines::{extract_lines, LineExtractionParams, LineMethod};
use sensorkit::laser::LaserScan;
use sensorkit::log::{Record, Stamped};
use sensorkit::testdata::dataset;

fn scans(records: &[Stamped], every: usize) -> Vec<&LaserScan> {
    records
        .iter()
        .filter_map(|s| match &s.record {
            Record::Scan(d) => Some(d),
            _ => None,
        })
        .step_by(every)
        .collect()
}

/// Checks every method on the scans; returns the mean number of lines per scan per method.
fn check(name: &str, scans: &[&LaserScan]) -> Vec<f64> {
    assert!(!scans.is_empty(), "{name}: no scans");
    LineMethod::all()
        .iter()
        .map(|&method| {
            let params = LineExtractionParams { method, ..Default::default() };
            let mut total = 0;
            for scan in scans {
                let r = extract_lines(scan, &params);
                let d = r.dropped;
                let used: usize = r.segments.iter().map(|s| s.indices.len()).sum();
                assert_eq!(
                    d.invalid + d.no_return + d.too_close + d.isolated + d.unsupported + d.pruned + used,
                    scan.ranges.len()
                );
                assert!(r.segments.len() <= scan.ranges.len() / params.min_points, "{name}");
                for s in &r.segments {
                    assert!(s.line.rho >= 0.0 && s.line.rho.is_finite() && s.line.alpha.abs() <= std::f64::consts::PI);
                    // PSD: non-negative diagonal and determinant (up to rounding of tiny values).
                    let c = s.cov;
                    assert!(c[(0, 0)] >= 0.0 && c[(1, 1)] >= 0.0 && c.determinant() >= -1e-18, "{name}: {c}");
                    assert!(s.indices.len() >= params.min_points && s.length() >= params.min_length);
                    assert!(s.start.coords.iter().chain(s.end.coords.iter()).all(|v| v.is_finite()));
                }
                total += r.segments.len();
            }
            let mean = total as f64 / scans.len() as f64;
            println!("{name:40} {:12} {mean:5.2} lines/scan", method.name());
            mean
        })
        .collect()
}

#[test]
fn every_method_gives_sane_lines_on_every_carmen_log() {
    let Some(dir) = dataset("carmen-radish-corrected") else { return };
    let mut files: Vec<_> = std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().path()).collect();
    files.retain(|p| p.to_string_lossy().ends_with(".log.gz"));
    files.sort();
    assert_eq!(files.len(), 13);
    for f in files {
        let log = read_carmen(&f, &CarmenOptions::default()).unwrap();
        let name = f.file_name().unwrap().to_string_lossy().to_string();
        let every = if name.starts_with("freiburg-079") { 100 } else { 20 };
        let means = check(&name, &scans(&log.records, every));
        // Indoor scans hold walls: on average at least one line per scan, and not a flood.
        // (The Freiburg campus is outdoors; it still has building fronts.)
        for m in means {
            assert!((0.5..40.0).contains(&m), "{name}: {m} lines per scan");
        }
    }
}

#[test]
fn every_method_gives_sane_lines_on_the_mrpt_logs() {
    for (set, file) in [
        ("intel-lab-mrpt", "intel_odom_scans.txt.gz"),
        ("malaga-2006-mrpt", "localization_demo.txt.gz"),
        ("malaga-2006-mrpt", "telecom_faculty_one_loop.txt.gz"),
    ] {
        let Some(dir) = dataset(set) else { return };
        let log = read_any_log(&dir.join(file), &ReadOptions::default()).unwrap();
        let every = 20;
        let means = check(file, &scans(&log.records, every));
        for m in means {
            assert!((0.5..40.0).contains(&m), "{file}: {m} lines per scan");
        }
    }
}
