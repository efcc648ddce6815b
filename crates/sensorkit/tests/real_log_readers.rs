//! Golden numbers of the real-log readers, computed independently from the raw files (awk and
//! Python over the text), and the readers' handling of malformed lines.
// Helpers outside the #[test] functions unwrap too: a failure there is a test failure.
#![allow(clippy::unwrap_used)]

use sensorkit::io::{detect_log_format, read_any_log, LogFormat, ReadOptions};
use sensorkit::log::{Record, Stamped};
use sensorkit::testdata::dataset;
use std::path::PathBuf;

#[derive(Debug, Default)]
struct Stats {
    odometry: usize,
    encoders: usize,
    controls: usize,
    scans: usize,
    beams: Option<usize>,
    valid_beams: usize,
    range_sum: f64,
    odometry_sum: [f64; 3],
    first_scan_t: Option<f64>,
    last_scan_t: f64,
}

fn stats(records: &[Stamped]) -> Stats {
    let mut s = Stats::default();
    for r in records {
        match &r.record {
            Record::Odometry { delta, .. } => {
                s.odometry += 1;
                s.odometry_sum[0] += delta.x;
                s.odometry_sum[1] += delta.y;
                s.odometry_sum[2] += delta.theta;
            }
            Record::Encoders { .. } => s.encoders += 1,
            Record::Control { .. } => s.controls += 1,
            Record::Scan(scan) => {
                s.scans += 1;
                assert!(s.beams.is_none_or(|b| b == scan.ranges.len()), "beams per scan vary");
                s.beams = Some(scan.ranges.len());
                for &x in &scan.ranges {
                    if x > 0.0 && scan.range_min <= x && x <= scan.range_max {
                        s.valid_beams += 1;
                        s.range_sum += x;
                    }
                }
                s.first_scan_t.get_or_insert(r.t);
                s.last_scan_t = r.t;
            }
            _ => {}
        }
    }
    s
}

fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * b.abs().max(1.0)
}

#[test]
fn breezyslam_files_give_ticks_and_urg_scans() {
    let Some(dir) = dataset("mines-paristech-breezyslam") else { return };
    // (file, lines, first t/left/right, last t/left/right, valid beams, Σ ranges in m);
    // valid = at least 20 mm: 0 is no return and 1–19 are URG error codes.
    let golden = [
        ("exp1.dat.gz", 756, (212.387282, 29221, 25178), (287.007421, 211786, 210289), 230670, 409216.683),
        ("exp2.dat.gz", 641, (361.431443, 234835, 231727), (424.593575, 412369, 411147), 184750, 325972.384),
    ];
    for (file, n, first, last, valid, sum) in golden {
        let path = dir.join(file);
        assert_eq!(detect_log_format(&path).unwrap(), LogFormat::BreezySlam);
        let log = read_any_log(&path, &ReadOptions::default()).unwrap();
        assert!(matches!(log.records[0].record, Record::Robot(r) if r.wheel_diameter == 0.154 && r.wheelbase == 0.33));
        let s = stats(&log.records);
        assert_eq!((s.encoders, s.scans, s.beams), (n, n, Some(682)), "{file}");
        let enc: Vec<(f64, i64, i64)> = log
            .records
            .iter()
            .filter_map(|r| match r.record {
                Record::Encoders { left, right } => Some((r.t, left, right)),
                _ => None,
            })
            .collect();
        for (got, want) in [(enc[0], first), (enc[n - 1], last)] {
            assert!((got.0 - want.0).abs() < 1e-9 && got.1 == want.1 && got.2 == want.2, "{file}: {got:?}");
        }
        assert_eq!(s.valid_beams, valid, "{file}");
        // Sums of ~2·10⁵ values in f64: relative round-off ~1e-12.
        assert!(close(s.range_sum, sum, 1e-9), "{file}: {}", s.range_sum);
        assert_eq!(s.first_scan_t, Some(first.0));
        // Zero means no return: +∞, which is never valid.
        let Record::Scan(scan) = &log.records[2].record else { panic!() };
        assert!(scan.ranges.contains(&f64::INFINITY));
        assert!((scan.sensor_pose.x - 0.145).abs() < 1e-15 && (scan.angle_min + 2.0943951023931953).abs() < 1e-15);
        assert!(log.warnings.is_empty() && log.skipped_lines == 0, "{:?}", log.warnings);
    }
}

type MrptGolden = (PathBuf, usize, usize, usize, f64, [f64; 3], f64, f64, f64, f64);

#[test]
fn mrpt_files_give_increments_and_scans_with_invalid_beams_as_nan() {
    let intel = dataset("intel-lab-mrpt");
    let malaga = dataset("malaga-2006-mrpt");
    // (path, steps, beams, valid, Σ valid ranges, Σ increments, first odometry t, first scan t, last scan t, sensor x)
    let mut cases: Vec<MrptGolden> = Vec::new();
    if let Some(d) = &intel {
        cases.push((
            d.join("intel_odom_scans.txt.gz"),
            2725,
            180,
            476929,
            1348261.220,
            [498.201905, -3.475750, 52.806038],
            1155923634.71375,
            1155923634.71375,
            1155923828.9325,
            0.0,
        ));
    }
    if let Some(d) = &malaga {
        cases.push((
            d.join("telecom_faculty_one_loop.txt.gz"),
            224,
            361,
            71604,
            764339.130,
            [76.310422, -1.431512, -8.145520],
            1137834225.843573,
            1137834225.97376,
            1137834284.788331,
            0.78,
        ));
        cases.push((
            d.join("localization_demo.txt.gz"),
            37,
            361,
            13280,
            42395.140,
            [13.000871, 0.176810, 0.957492],
            // The first ODOM has t = 0 and takes the time of the scan after it.
            1137772793.094853,
            1137772793.094853,
            1137772802.378201,
            0.78,
        ));
    }
    for (path, steps, beams, valid, sum, inc, t_odom, t_first, t_last, sx) in cases {
        assert_eq!(detect_log_format(&path).unwrap(), LogFormat::Mrpt);
        let log = read_any_log(&path, &ReadOptions::default()).unwrap();
        let s = stats(&log.records);
        let name = path.display();
        assert_eq!((s.odometry, s.scans, s.beams), (steps, steps, Some(beams)), "{name}");
        assert_eq!(s.valid_beams, valid, "{name}");
        // Ranges have 3 decimals; the sums of 10⁴–10⁵ of them agree to ~1e-12 relative.
        assert!(close(s.range_sum, sum, 1e-9), "{name}: {}", s.range_sum);
        for (got, want) in s.odometry_sum.iter().zip(inc) {
            // The file's 6-decimal values, summed by awk and here: ~1e-9 apart.
            assert!((got - want).abs() < 1e-6, "{name}: {:?}", s.odometry_sum);
        }
        assert!((log.records[0].t - t_odom).abs() < 1e-6, "{name}: {}", log.records[0].t);
        assert!((s.first_scan_t.unwrap() - t_first).abs() < 1e-6 && (s.last_scan_t - t_last).abs() < 1e-6, "{name}");
        let scan =
            log.records.iter().find_map(|r| if let Record::Scan(s) = &r.record { Some(s) } else { None }).unwrap();
        assert!((scan.sensor_pose.x - sx).abs() < 1e-12 && (scan.angle_min + std::f64::consts::FRAC_PI_2).abs() < 1e-6);
        assert!((scan.angle_increment - std::f64::consts::PI / (beams - 1) as f64).abs() < 1e-8);
        let total = beams * steps;
        let nan = log.records.iter().map(|r| match &r.record {
            Record::Scan(s) => s.ranges.iter().filter(|x| x.is_nan()).count(),
            _ => 0,
        });
        assert_eq!(nan.sum::<usize>(), total - valid, "{name}: every invalid beam is NaN");
    }
}

#[test]
fn victoria_park_rows_become_rear_axle_controls() {
    let Some(dir) = dataset("victoria-park") else { return };
    let path = dir.join("dead_reckoning_speed_steering.txt.gz");
    assert_eq!(detect_log_format(&path).unwrap(), LogFormat::VictoriaPark);
    let log = read_any_log(&path, &ReadOptions::default()).unwrap();
    let s = stats(&log.records);
    assert_eq!(s.controls, 61945);
    let controls: Vec<(f64, f64, f64)> = log
        .records
        .iter()
        .filter_map(|r| match r.record {
            Record::Control { speed, steering: Some(a), .. } => Some((r.t, speed, a)),
            _ => None,
        })
        .collect();
    assert_eq!(controls[0], (21.94, 0.0, -0.00347172));
    assert_eq!(controls[61944], (1570.54, 0.0, -0.0290952));
    // Σ steering and Σ centre speed computed by an independent script over the text.
    let steer: f64 = controls.iter().map(|c| c.2).sum();
    let speed: f64 = controls.iter().map(|c| c.1).sum();
    assert!(close(steer, -195.75241883999254, 1e-10), "{steer}");
    assert!(close(speed, 161065.54712319674, 1e-10), "{speed}");
    assert!(matches!(log.records[0].record, Record::Robot(r) if r.wheelbase == 2.83));
}

fn temp_file(name: &str, text: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("sensorkit-readers-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

fn breezy_line(t: u64, left: i64, right: i64) -> String {
    let mut f = vec![t.to_string(), "0".into(), left.to_string(), right.to_string()];
    f.extend((0..20).map(|_| "0".to_string()));
    f.extend((0..682).map(|i| ((i % 7) * 100).to_string()));
    f.push("0".into());
    f.join(" ")
}

#[test]
fn malformed_lines_name_file_and_line_and_lenient_mode_counts_them() {
    let good = breezy_line(1_000_000, 10, 20);
    let truncated: String = breezy_line(2_000_000, 11, 21).chars().take(300).collect();
    let text = format!("{good}\n{truncated}\n{}\n", breezy_line(3_000_000, 12, 22));
    let path = temp_file("bad.dat", &text);
    let err = read_any_log(&path, &ReadOptions::default()).unwrap_err().to_string();
    assert!(err.contains("bad.dat:2:") && err.contains("fields"), "{err}");
    let log = read_any_log(&path, &ReadOptions { lenient: true, ..Default::default() }).unwrap();
    assert_eq!(log.skipped_lines, 1);
    assert_eq!(stats(&log.records).encoders, 2);

    let mrpt = "# header\nODOM 0 0 0.1 0 0 0 0 0\nSCAN 0 5.0 0 0 0 0 3.14159 1 30 3 1 2 3 1 0 1\nODOM 1 6.0 0.1 x 0 0 0 0\nSCAN 1 4.0 0 0 0 0 3.14159 1 30 3 1 2\n";
    let path = temp_file("bad_mrpt.txt", mrpt);
    assert_eq!(detect_log_format(&path).unwrap(), LogFormat::Mrpt);
    let err = read_any_log(&path, &ReadOptions::default()).unwrap_err().to_string();
    assert!(err.contains("bad_mrpt.txt:4:") && err.contains("\"x\""), "{err}");
    let log = read_any_log(&path, &ReadOptions { lenient: true, ..Default::default() }).unwrap();
    assert_eq!(log.skipped_lines, 2, "{:?}", log.warnings);
    // The unstamped ODOM takes the scan's time; the invalid middle beam is NaN.
    assert_eq!(log.records[0].t, 5.0);
    let Record::Scan(s) = &log.records[1].record else { panic!() };
    assert!(s.ranges[1].is_nan() && s.ranges[2] == 3.0);
    assert!(log.warnings.iter().any(|w| w.contains("no time stamp")));

    let vic = "# Victoria Park\n1000 1.0 0.0\n900 1.0 0.0\n1100 1.0\n";
    let path = temp_file("vp.txt", vic);
    let lenient = ReadOptions { lenient: true, ..Default::default() };
    let log = read_any_log(&path, &lenient).unwrap();
    assert_eq!(log.skipped_lines, 1);
    // Decreasing time: a warning naming the line, or an error with strict.
    assert!(log.warnings.iter().any(|w| w.contains("vp.txt:3") && w.contains("decreases")), "{:?}", log.warnings);
    let err = read_any_log(&path, &ReadOptions { strict: true, lenient: true }).unwrap_err().to_string();
    assert!(err.contains("vp.txt:3:"), "{err}");
    let unknown = temp_file("unknown.txt", "hello world\n");
    assert!(read_any_log(&unknown, &ReadOptions::default()).is_err());
}

#[test]
fn plaza_files_dispatch_to_the_plaza_reader() {
    let Some(dir) = dataset("plaza-range-only-cmu") else { return };
    let path = dir.join("Plaza1_DR.txt.gz");
    assert_eq!(detect_log_format(&path).unwrap(), LogFormat::Plaza);
    let log = read_any_log(&path, &ReadOptions::default()).unwrap();
    // One odometry record per DR row (counted with zcat | grep -vc '^#').
    assert_eq!(stats(&log.records).odometry, 9657);
    assert!(log.records.iter().any(|r| matches!(r.record, Record::Truth { .. })));
}
