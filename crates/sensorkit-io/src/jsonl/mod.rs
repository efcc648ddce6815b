//! The JSON Lines sensor log of `INTERFACES.md`: one record per line, `{"t", "type", …}`.
//!
//! Reading keeps the file order. A decreasing `t` is a warning naming the line, or an error
//! with [`LogReadOptions::strict`]. Unknown fields are ignored; unknown record types are
//! counted and skipped, so that logs from newer writers still load. The optional `"sensor"`
//! field names the sensor of a record ([`Stamped::sensor`]); it is written only when set, so
//! logs without it keep their bytes.
//!
//! The line format is a set of serde derives (`wire`); the shared encodings of poses and
//! matrices are in [`crate::json`].

mod wire;

use super::text::create_text;
use super::text::numbered_lines;
use crate::json::to_sorted_string;
use sensorkit_core::error::{Error, Result};
use sensorkit_core::log::Stamped;
use std::io::Write;
use std::path::Path;

pub use crate::json::{matrix_json, pose_json};

/// How to read a log.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LogReadOptions {
    /// Stop with an error at a decreasing time stamp instead of warning.
    pub strict: bool,
}

/// A log read into memory.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Log {
    /// The records in file order.
    pub records: Vec<Stamped>,
    /// Warnings, each naming the file and line.
    pub warnings: Vec<String>,
    /// Lines with a `type` this version does not know.
    pub unknown_records: usize,
    /// Malformed lines skipped by a lenient reader of a real log.
    pub skipped_lines: usize,
}

/// Reads a JSON Lines log (`.jsonl` or `.jsonl.gz`).
pub fn read_log(path: &Path, options: &LogReadOptions) -> Result<Log> {
    let mut log = Log::default();
    let mut last_t = f64::NEG_INFINITY;
    for line in numbered_lines(path)? {
        let (lineno, line) = line?;
        if line.trim().is_empty() {
            continue;
        }
        let (t, record) = parse_timed(&line, path, lineno)?;
        if t < last_t {
            if options.strict {
                let message = format!("time decreases from {last_t} to {t}");
                return Err(Error::Parse { path: path.into(), line: lineno, message });
            }
            log.warnings.push(format!("{}:{lineno}: time decreases from {last_t} to {t}", path.display()));
        }
        last_t = last_t.max(t);
        match record {
            Some(record) => log.records.push(record),
            None => log.unknown_records += 1,
        }
    }
    Ok(log)
}

/// Parses one line of a log; `Ok(None)` for a record type this version does not know.
///
/// `path` and `line` only name the place in the [`Error::Parse`] of a malformed line.
pub fn parse_line(text: &str, path: &Path, line: usize) -> Result<Option<Stamped>> {
    parse_timed(text, path, line).map(|(_, record)| record)
}

/// The time of a line (known type or not) and its record.
fn parse_timed(text: &str, path: &Path, line: usize) -> Result<(f64, Option<Stamped>)> {
    let perr = |message: String| Error::Parse { path: path.into(), line, message };
    let wire: wire::Line = serde_json::from_str(text).map_err(|e| perr(format!("invalid record: {e}")))?;
    let record = wire.record.into_record().map_err(perr)?;
    if let Some(record) = &record {
        crate::plausible::check_physically_possible(record).map_err(perr)?;
    }
    let t = wire.t;
    Ok((
        t,
        record.map(|record| {
            let mut s = Stamped::new(t, record);
            s.sensor = wire.sensor;
            s
        }),
    ))
}

/// One record as its JSON line (without the newline), keys in alphabetical order.
pub fn record_to_json(s: &Stamped) -> String {
    to_sorted_string(&wire::Line::from_stamped(s))
}

/// Writes records as JSON Lines (gzipped when the name ends in `.gz`).
pub fn write_log(path: &Path, records: &[Stamped]) -> Result<()> {
    let mut w = create_text(path)?;
    write_log_to(&mut w, records).and_then(|_| w.flush()).map_err(|e| Error::Io { path: path.into(), source: e })
}

/// Writes records as JSON Lines to `w`, one line each.
pub fn write_log_to<W: Write + ?Sized>(w: &mut W, records: &[Stamped]) -> std::io::Result<()> {
    for r in records {
        writeln!(w, "{}", record_to_json(r))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Matrix3;
    use sensorkit_core::geometry::Pose2;
    use sensorkit_core::log::{ImageFrame, LandmarkObservation, OdometryNoise, RangeObservation, Record, RobotParams};
    use sensorkit_core::scan::LaserScan;

    fn sample_records() -> Vec<Stamped> {
        vec![
            Stamped::new(
                0.0,
                Record::Robot(RobotParams {
                    wheel_diameter: 0.1,
                    encoder_resolution: 512.0,
                    gear_ratio: 30.0,
                    wheelbase: 0.4,
                    odometry_noise: Some(OdometryNoise { k_left: 1e-4, k_right: 2e-4 }),
                    encoder_bits: Some(16),
                }),
            ),
            Stamped::new(0.0, Record::Start { pose: Pose2::new(1.0, 2.0, 0.5), cov: Some(Matrix3::identity() * 0.01) }),
            Stamped::new(0.1, Record::Encoders { left: 10, right: -3 }),
            Stamped::new(0.2, Record::Odometry { delta: Pose2::new(0.1, 0.0, 0.01), cov: None }),
            Stamped::new(
                0.3,
                Record::Scan(LaserScan {
                    angle_min: -1.0,
                    angle_increment: 0.5,
                    range_min: 0.1,
                    range_max: 10.0,
                    ranges: vec![1.0, f64::NAN, 2.5, f64::INFINITY, 0.0],
                    sensor_pose: Pose2::new(0.2, 0.0, 0.0),
                    range_sigma: Some(0.01),
                    bearing_sigma: None,
                }),
            ),
            Stamped::new(
                0.4,
                Record::Landmarks {
                    observations: vec![LandmarkObservation { range: 3.0, bearing: -0.2, id: Some(4) }],
                    range_sigma: Some(0.1),
                    bearing_sigma: Some(0.01),
                },
            ),
            Stamped::new(
                0.5,
                Record::Ranges { observations: vec![RangeObservation { range: 7.0, id: 2 }], range_sigma: None },
            ),
            Stamped::new(0.6, Record::Truth { pose: Pose2::new(0.0, 0.0, 3.0) }),
            Stamped::new(0.7, Record::Image(ImageFrame { path: "cam/000001.png".into(), camera: Some("left".into()) }))
                .with_sensor("left_camera"),
            Stamped::new(0.8, Record::Image(ImageFrame { path: "cam/000002.png".into(), camera: None })),
        ]
    }

    #[test]
    fn log_round_trips_through_json_lines() {
        let dir = std::env::temp_dir().join(format!("sensorkit-jsonl-{}", std::process::id()));
        let path = dir.join("log.jsonl.gz");
        let records = sample_records();
        write_log(&path, &records).unwrap();
        let log = read_log(&path, &LogReadOptions::default()).unwrap();
        assert_eq!(log.records.len(), records.len());
        for (a, b) in log.records.iter().zip(&records) {
            match (&a.record, &b.record) {
                (Record::Scan(x), Record::Scan(y)) => {
                    assert_eq!(x.ranges[0], y.ranges[0]);
                    assert!(x.ranges[1].is_nan());
                    assert!(x.ranges[3] > x.range_max, "no return stays above range_max");
                }
                _ => assert_eq!(a, b),
            }
        }
        std::fs::remove_dir_all(dir).ok();
    }

    #[test]
    fn the_sensor_field_is_written_only_when_set_and_lines_keep_their_bytes() {
        let line = r#"{"pose":[1.0,2.0,0.5],"t":0.25,"type":"truth"}"#;
        let s = parse_line(line, Path::new("a.jsonl"), 1).unwrap().unwrap();
        assert_eq!(s.sensor, None);
        assert_eq!(record_to_json(&s), line);
        let named = s.with_sensor("gps");
        assert_eq!(record_to_json(&named), r#"{"pose":[1.0,2.0,0.5],"sensor":"gps","t":0.25,"type":"truth"}"#);
        let image = r#"{"camera":"left","path":"img/1.png","t":1.0,"type":"image"}"#;
        let back = parse_line(image, Path::new("a.jsonl"), 2).unwrap().unwrap();
        assert_eq!(back.record, Record::Image(ImageFrame { path: "img/1.png".into(), camera: Some("left".into()) }));
        assert_eq!(record_to_json(&back), image);
    }

    #[test]
    fn malformed_lines_name_the_file_and_line() {
        let dir = std::env::temp_dir().join(format!("sensorkit-jsonl-bad-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("bad.jsonl");
        std::fs::write(
            &path,
            "{\"t\": 0, \"type\": \"truth\", \"pose\": [0,0,0]}\n{\"t\": 1, \"type\": \"encoders\", \"left\": 3\n",
        )
        .unwrap();
        let err = read_log(&path, &LogReadOptions::default()).unwrap_err().to_string();
        assert!(err.contains("bad.jsonl:2"), "{err}");
        std::fs::write(
            &path,
            "{\"t\": 1, \"type\": \"truth\", \"pose\": [0,0,0]}\n{\"t\": 0.5, \"type\": \"truth\", \"pose\": [0,0]}\n",
        )
        .unwrap();
        let err = read_log(&path, &LogReadOptions::default()).unwrap_err().to_string();
        assert!(err.contains(":2") && err.contains("3 numbers"), "{err}");
        std::fs::write(
            &path,
            "{\"t\": 1, \"type\": \"truth\", \"pose\": [0,0,0]}\n{\"t\": 0.5, \"type\": \"future\"}\n",
        )
        .unwrap();
        let log = read_log(&path, &LogReadOptions::default()).unwrap();
        assert_eq!(log.warnings.len(), 1);
        assert!(log.warnings[0].contains("bad.jsonl:2"));
        assert_eq!(log.unknown_records, 1);
        let err = read_log(&path, &LogReadOptions { strict: true }).unwrap_err().to_string();
        assert!(err.contains("bad.jsonl:2") && err.contains("decreases"), "{err}");
        std::fs::remove_dir_all(dir).ok();
    }
}
