//! The JSON Lines sensor log of `INTERFACES.md`: one record per line, `{"t", "type", …}`.
//!
//! Reading keeps the file order. A decreasing `t` is a warning naming the line, or an error
//! with [`LogReadOptions::strict`]. Unknown fields are ignored; unknown record types are
//! counted and skipped, so that logs from newer writers still load.

use super::text::create_text;
use super::text::numbered_lines;
use nalgebra::Matrix3;
use sensorkit_core::error::{Error, Result};
use sensorkit_core::geometry::Pose2;
use sensorkit_core::log::{
    LandmarkObservation, OdometryNoise, RangeObservation, Record, RobotParams, SonarImage, SonarImageBeam,
    SonarReading, Stamped,
};
use sensorkit_core::scan::LaserScan;
use serde_json::{json, Map, Value};
use std::io::Write;
use std::path::Path;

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
        let perr = |message: String| Error::Parse { path: path.into(), line: lineno, message };
        let value: Value = serde_json::from_str(&line).map_err(|e| perr(format!("invalid JSON: {e}")))?;
        let obj = value.as_object().ok_or_else(|| perr("a record must be a JSON object".into()))?;
        let t = field_f64(obj, "t").map_err(perr)?;
        if t < last_t {
            let msg = format!("{}:{lineno}: time decreases from {last_t} to {t}", path.display());
            if options.strict {
                return Err(perr(format!("time decreases from {last_t} to {t}")));
            }
            log.warnings.push(msg);
        }
        last_t = last_t.max(t);
        match parse_record(obj).map_err(perr)? {
            Some(record) => {
                crate::plausible::check_physically_possible(&record).map_err(perr)?;
                log.records.push(Stamped { t, record })
            }
            None => log.unknown_records += 1,
        }
    }
    Ok(log)
}

/// Parses one record object; `Ok(None)` for an unknown type.
pub fn parse_record(obj: &Map<String, Value>) -> std::result::Result<Option<Record>, String> {
    let kind = obj.get("type").and_then(Value::as_str).ok_or("missing \"type\"")?;
    Ok(Some(match kind {
        "robot" => Record::Robot(RobotParams {
            wheel_diameter: field_f64(obj, "wheel_diameter")?,
            encoder_resolution: field_f64(obj, "encoder_resolution")?,
            gear_ratio: field_f64(obj, "gear_ratio")?,
            wheelbase: field_f64(obj, "wheelbase")?,
            odometry_noise: match obj.get("odometry_noise") {
                None | Some(Value::Null) => None,
                Some(Value::Object(n)) => {
                    Some(OdometryNoise { k_left: field_f64(n, "k_left")?, k_right: field_f64(n, "k_right")? })
                }
                Some(_) => return Err("\"odometry_noise\" must be an object {k_left, k_right}".into()),
            },
            encoder_bits: match obj.get("encoder_bits") {
                None | Some(Value::Null) => None,
                Some(v) => Some(
                    v.as_u64()
                        .filter(|b| (1..=64).contains(b))
                        .ok_or("\"encoder_bits\" must be an integer in 1..=64")? as u32,
                ),
            },
        }),
        "start" => Record::Start { pose: field_pose(obj, "pose")?, cov: opt_cov(obj, "cov")? },
        "encoders" => Record::Encoders { left: field_i64(obj, "left")?, right: field_i64(obj, "right")? },
        "odometry" => Record::Odometry { delta: field_pose(obj, "delta")?, cov: opt_cov(obj, "cov")? },
        "control" => Record::Control {
            speed: field_f64(obj, "speed")?,
            steering: opt_f64(obj, "steering")?,
            omega: opt_f64(obj, "omega")?,
        },
        "scan" => Record::Scan(LaserScan {
            angle_min: field_f64(obj, "angle_min")?,
            angle_increment: field_f64(obj, "angle_increment")?,
            range_min: field_f64(obj, "range_min")?,
            range_max: field_f64(obj, "range_max")?,
            ranges: obj
                .get("ranges")
                .and_then(Value::as_array)
                .ok_or("missing array \"ranges\"")?
                .iter()
                .map(|v| match v {
                    Value::Null => Ok(f64::NAN),
                    v => v.as_f64().ok_or_else(|| format!("range {v} is not a number or null")),
                })
                .collect::<std::result::Result<_, _>>()?,
            sensor_pose: if obj.contains_key("sensor_pose") {
                field_pose(obj, "sensor_pose")?
            } else {
                Pose2::identity()
            },
            range_sigma: opt_f64(obj, "range_sigma")?,
            bearing_sigma: opt_f64(obj, "bearing_sigma")?,
        }),
        "sonar" => Record::Sonar {
            beam_width: field_f64(obj, "beam_width")?,
            range_max: field_f64(obj, "range_max")?,
            readings: field_array(obj, "readings")?
                .iter()
                .map(|r| {
                    let r = r.as_object().ok_or("a sonar reading must be an object")?;
                    // `null` is no echo, kept as NaN (so are ≤ 0 and ≥ range_max, by value).
                    let range = match r.get("range") {
                        Some(Value::Null) => f64::NAN,
                        _ => field_f64(r, "range")?,
                    };
                    Ok(SonarReading { sensor_pose: field_pose(r, "sensor_pose")?, range })
                })
                .collect::<std::result::Result<_, String>>()?,
            range_min: opt_f64(obj, "range_min")?,
            range_sigma: opt_f64(obj, "range_sigma")?,
        },
        "sonar_image" => Record::SonarImage(SonarImage {
            range_resolution: field_f64(obj, "range_resolution")?,
            beam_width: field_f64(obj, "beam_width")?,
            beams: field_array(obj, "beams")?
                .iter()
                .map(|b| {
                    let b = b.as_object().ok_or("a sonar_image beam must be an object")?;
                    let bins = field_array(b, "bins")?
                        .iter()
                        .map(|v| {
                            v.as_u64().filter(|&x| x <= 255).map(|x| x as u8).ok_or("a bin must be an integer 0..=255")
                        })
                        .collect::<std::result::Result<Vec<u8>, &str>>()?;
                    Ok(SonarImageBeam { angle: field_f64(b, "angle")?, t: field_f64(b, "t")?, bins })
                })
                .collect::<std::result::Result<_, String>>()?,
        }),
        "landmarks" => Record::Landmarks {
            observations: field_array(obj, "observations")?
                .iter()
                .map(|o| {
                    let o = o.as_object().ok_or("an observation must be an object")?;
                    Ok(LandmarkObservation {
                        range: field_f64(o, "range")?,
                        bearing: field_f64(o, "bearing")?,
                        id: opt_id(o)?,
                    })
                })
                .collect::<std::result::Result<_, String>>()?,
            range_sigma: opt_f64(obj, "range_sigma")?,
            bearing_sigma: opt_f64(obj, "bearing_sigma")?,
        },
        "ranges" => Record::Ranges {
            observations: field_array(obj, "observations")?
                .iter()
                .map(|o| {
                    let o = o.as_object().ok_or("an observation must be an object")?;
                    Ok(RangeObservation {
                        range: field_f64(o, "range")?,
                        id: opt_id(o)?.ok_or("a range observation needs an \"id\"")?,
                    })
                })
                .collect::<std::result::Result<_, String>>()?,
            range_sigma: opt_f64(obj, "range_sigma")?,
        },
        "truth" => Record::Truth { pose: field_pose(obj, "pose")? },
        _ => return Ok(None),
    }))
}

fn field_f64(obj: &Map<String, Value>, key: &str) -> std::result::Result<f64, String> {
    match obj.get(key) {
        None => Err(format!("missing field \"{key}\"")),
        Some(v) => {
            v.as_f64().filter(|x| x.is_finite()).ok_or_else(|| format!("field \"{key}\" = {v} is not a finite number"))
        }
    }
}

fn opt_f64(obj: &Map<String, Value>, key: &str) -> std::result::Result<Option<f64>, String> {
    match obj.get(key) {
        None | Some(Value::Null) => Ok(None),
        Some(_) => field_f64(obj, key).map(Some),
    }
}

fn field_i64(obj: &Map<String, Value>, key: &str) -> std::result::Result<i64, String> {
    let v = obj.get(key).ok_or_else(|| format!("missing field \"{key}\""))?;
    v.as_i64().ok_or_else(|| format!("field \"{key}\" = {v} is not an integer"))
}

fn opt_id(obj: &Map<String, Value>) -> std::result::Result<Option<u64>, String> {
    match obj.get("id") {
        None | Some(Value::Null) => Ok(None),
        Some(v) => v.as_u64().map(Some).ok_or_else(|| format!("\"id\" = {v} is not a non-negative integer")),
    }
}

fn field_array<'a>(obj: &'a Map<String, Value>, key: &str) -> std::result::Result<&'a Vec<Value>, String> {
    obj.get(key).and_then(Value::as_array).ok_or_else(|| format!("missing array \"{key}\""))
}

fn numbers(v: &Value, n: usize, what: &str) -> std::result::Result<Vec<f64>, String> {
    let arr = v.as_array().filter(|a| a.len() == n).ok_or_else(|| format!("{what} must be an array of {n} numbers"))?;
    arr.iter()
        .map(|x| x.as_f64().filter(|x| x.is_finite()).ok_or_else(|| format!("{what} has a non-finite entry {x}")))
        .collect()
}

fn field_pose(obj: &Map<String, Value>, key: &str) -> std::result::Result<Pose2, String> {
    let v = numbers(obj.get(key).ok_or_else(|| format!("missing field \"{key}\""))?, 3, &format!("\"{key}\""))?;
    Ok(Pose2::new(v[0], v[1], v[2]))
}

fn opt_cov(obj: &Map<String, Value>, key: &str) -> std::result::Result<Option<Matrix3<f64>>, String> {
    match obj.get(key) {
        None | Some(Value::Null) => Ok(None),
        Some(v) => Ok(Some(parse_cov3(v).map_err(|e| format!("\"{key}\": {e}"))?)),
    }
}

/// Parses a 3×3 row-major nested array.
pub fn parse_cov3(v: &Value) -> std::result::Result<Matrix3<f64>, String> {
    let rows = v.as_array().filter(|a| a.len() == 3).ok_or("a covariance must be a 3×3 nested array")?;
    let mut m = Matrix3::zeros();
    for (i, row) in rows.iter().enumerate() {
        for (j, x) in numbers(row, 3, "a covariance row")?.into_iter().enumerate() {
            m[(i, j)] = x;
        }
    }
    Ok(m)
}

/// A matrix as a row-major nested JSON array.
pub fn matrix_json<R: nalgebra::Dim, C: nalgebra::Dim, S: nalgebra::RawStorage<f64, R, C>>(
    m: &nalgebra::Matrix<f64, R, C, S>,
) -> Value {
    Value::Array((0..m.nrows()).map(|i| Value::Array((0..m.ncols()).map(|j| json!(m[(i, j)])).collect())).collect())
}

/// A pose as `[x, y, theta]`.
pub fn pose_json(p: &Pose2) -> Value {
    json!([p.x, p.y, p.theta])
}

/// A record as its JSON object (with `t` and `type`).
pub fn record_json(s: &Stamped) -> Value {
    let mut v = match &s.record {
        Record::Robot(r) => {
            let mut v = json!({
                "wheel_diameter": r.wheel_diameter, "encoder_resolution": r.encoder_resolution,
                "gear_ratio": r.gear_ratio, "wheelbase": r.wheelbase,
            });
            if let Some(n) = r.odometry_noise {
                v["odometry_noise"] = json!({"k_left": n.k_left, "k_right": n.k_right});
            }
            if let Some(b) = r.encoder_bits {
                v["encoder_bits"] = json!(b);
            }
            v
        }
        Record::Start { pose, cov } => with_cov(json!({"pose": pose_json(pose)}), cov),
        Record::Encoders { left, right } => json!({"left": left, "right": right}),
        Record::Odometry { delta, cov } => with_cov(json!({"delta": pose_json(delta)}), cov),
        Record::Control { speed, steering, omega } => {
            let mut v = json!({"speed": speed});
            if let Some(s) = steering {
                v["steering"] = json!(s);
            }
            if let Some(w) = omega {
                v["omega"] = json!(w);
            }
            v
        }
        Record::Scan(scan) => {
            let ranges: Vec<Value> = scan
                .ranges
                .iter()
                .map(|&r| {
                    // JSON has no infinities: "no return" (+∞) is written as a value above range_max;
                    // NaN and "too close" (−∞) are written as null, which INTERFACES.md reads as an
                    // invalid reading (it has no separate too-close value): neither becomes a point.
                    if r == f64::INFINITY {
                        json!(scan.range_max + 1.0)
                    } else if r.is_finite() {
                        json!(r)
                    } else {
                        Value::Null
                    }
                })
                .collect();
            let mut v = json!({
                "angle_min": scan.angle_min, "angle_increment": scan.angle_increment,
                "range_min": scan.range_min, "range_max": scan.range_max, "ranges": ranges,
                "sensor_pose": pose_json(&scan.sensor_pose),
            });
            if let Some(s) = scan.range_sigma {
                v["range_sigma"] = json!(s);
            }
            if let Some(s) = scan.bearing_sigma {
                v["bearing_sigma"] = json!(s);
            }
            v
        }
        Record::Sonar { beam_width, range_max, readings, range_min, range_sigma } => {
            // A non-finite range (no echo) is written as null.
            let range = |r: f64| if r.is_finite() { json!(r) } else { Value::Null };
            let mut v = json!({
                "beam_width": beam_width, "range_max": range_max,
                "readings": readings.iter().map(|r| json!({"sensor_pose": pose_json(&r.sensor_pose), "range": range(r.range)})).collect::<Vec<_>>(),
            });
            if let Some(m) = range_min {
                v["range_min"] = json!(m);
            }
            if let Some(s) = range_sigma {
                v["range_sigma"] = json!(s);
            }
            v
        }
        Record::SonarImage(img) => json!({
            "range_resolution": img.range_resolution, "beam_width": img.beam_width,
            "beams": img.beams.iter().map(|b| json!({"angle": b.angle, "t": b.t, "bins": b.bins})).collect::<Vec<_>>(),
        }),
        Record::Landmarks { observations, range_sigma, bearing_sigma } => {
            let obs: Vec<Value> = observations
                .iter()
                .map(|o| {
                    let mut v = json!({"range": o.range, "bearing": o.bearing});
                    if let Some(id) = o.id {
                        v["id"] = json!(id);
                    }
                    v
                })
                .collect();
            let mut v = json!({"observations": obs});
            if let Some(s) = range_sigma {
                v["range_sigma"] = json!(s);
            }
            if let Some(s) = bearing_sigma {
                v["bearing_sigma"] = json!(s);
            }
            v
        }
        Record::Ranges { observations, range_sigma } => {
            let mut v = json!({"observations": observations.iter().map(|o| json!({"range": o.range, "id": o.id})).collect::<Vec<_>>()});
            if let Some(s) = range_sigma {
                v["range_sigma"] = json!(s);
            }
            v
        }
        Record::Truth { pose } => json!({"pose": pose_json(pose)}),
    };
    v["t"] = json!(s.t);
    v["type"] = json!(s.record.type_name());
    v
}

fn with_cov(mut v: Value, cov: &Option<Matrix3<f64>>) -> Value {
    if let Some(c) = cov {
        v["cov"] = matrix_json(c);
    }
    v
}

/// Writes records as JSON Lines (gzipped when the name ends in `.gz`).
pub fn write_log(path: &Path, records: &[Stamped]) -> Result<()> {
    let mut w = create_text(path)?;
    let io = |e| Error::Io { path: path.into(), source: e };
    for r in records {
        writeln!(w, "{}", record_json(r)).map_err(io)?;
    }
    w.flush().map_err(io)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample_records() -> Vec<Stamped> {
        vec![
            Stamped {
                t: 0.0,
                record: Record::Robot(RobotParams {
                    wheel_diameter: 0.1,
                    encoder_resolution: 512.0,
                    gear_ratio: 30.0,
                    wheelbase: 0.4,
                    odometry_noise: Some(OdometryNoise { k_left: 1e-4, k_right: 2e-4 }),
                    encoder_bits: Some(16),
                }),
            },
            Stamped {
                t: 0.0,
                record: Record::Start { pose: Pose2::new(1.0, 2.0, 0.5), cov: Some(Matrix3::identity() * 0.01) },
            },
            Stamped { t: 0.1, record: Record::Encoders { left: 10, right: -3 } },
            Stamped { t: 0.2, record: Record::Odometry { delta: Pose2::new(0.1, 0.0, 0.01), cov: None } },
            Stamped {
                t: 0.3,
                record: Record::Scan(LaserScan {
                    angle_min: -1.0,
                    angle_increment: 0.5,
                    range_min: 0.1,
                    range_max: 10.0,
                    ranges: vec![1.0, f64::NAN, 2.5, f64::INFINITY, 0.0],
                    sensor_pose: Pose2::new(0.2, 0.0, 0.0),
                    range_sigma: Some(0.01),
                    bearing_sigma: None,
                }),
            },
            Stamped {
                t: 0.4,
                record: Record::Landmarks {
                    observations: vec![LandmarkObservation { range: 3.0, bearing: -0.2, id: Some(4) }],
                    range_sigma: Some(0.1),
                    bearing_sigma: Some(0.01),
                },
            },
            Stamped {
                t: 0.5,
                record: Record::Ranges {
                    observations: vec![RangeObservation { range: 7.0, id: 2 }],
                    range_sigma: None,
                },
            },
            Stamped { t: 0.6, record: Record::Truth { pose: Pose2::new(0.0, 0.0, 3.0) } },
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
