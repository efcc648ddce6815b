//! `sensorkit convert IN OUT.mcap` read back by the PyPI `mcap` reader with `mcap-protobuf-support`:
//! channels, schemas, message counts and decoded ranges (∞ and NaN included) against the log.
//!
//! Needs `python3` with `mcap` and `mcap-protobuf-support` (`pip install mcap mcap-protobuf-support`);
//! without them the test is skipped with a message, unless `SENSORKIT_REQUIRE_PEERS=1` (as in CI).
#![allow(clippy::unwrap_used)]

use sensorkit::io::{read_any_log, ReadOptions};
use sensorkit::log::Record;
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;

/// Prints, as JSON, each channel's schema, encoding and count, the decoded count per topic, and
/// the first 5 scans (angles, frame, ranges as Python `repr` so that `inf` and `nan` survive).
const READER: &str = r#"
import json, sys
from mcap.reader import make_reader
from mcap_protobuf.decoder import DecoderFactory
out = {"channels": {}, "decoded": {}, "scans": []}
with open(sys.argv[1], "rb") as f:
    reader = make_reader(f, decoder_factories=[DecoderFactory()])
    summary = reader.get_summary()
    for cid, ch in summary.channels.items():
        out["channels"][ch.topic] = {"schema": summary.schemas[ch.schema_id].name, "encoding": ch.message_encoding,
                                     "count": summary.statistics.channel_message_counts.get(cid, 0)}
    for schema, channel, message, decoded in reader.iter_decoded_messages(log_time_order=True):
        out["decoded"][channel.topic] = out["decoded"].get(channel.topic, 0) + 1
        if channel.topic == "/scan" and len(out["scans"]) < 5:
            out["scans"].append({"log_time": message.log_time, "frame_id": decoded.frame_id,
                                 "start_angle": decoded.start_angle, "end_angle": decoded.end_angle,
                                 "stamp": decoded.timestamp.seconds + 1e-9 * decoded.timestamp.nanos,
                                 "ranges": [repr(r) for r in decoded.ranges]})
print(json.dumps(out))
"#;

fn python_has_mcap() -> bool {
    Command::new("python3").args(["-c", "import mcap, mcap_protobuf"]).output().is_ok_and(|o| o.status.success())
}

fn skip_or_fail(what: &str) -> bool {
    if std::env::var("SENSORKIT_REQUIRE_PEERS").is_ok_and(|v| v == "1") {
        panic!("{what} is required (SENSORKIT_REQUIRE_PEERS=1)");
    }
    eprintln!("skipped: {what} is not installed (pip install mcap mcap-protobuf-support)");
    true
}

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("sensorkit-mcap-cli-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn convert_and_read(input: &Path, out: &Path) -> (Value, Value) {
    let c = Command::new(env!("CARGO_BIN_EXE_sensorkit")).arg("convert").arg(input).arg(out).output().unwrap();
    assert!(c.status.success(), "{}", String::from_utf8_lossy(&c.stderr));
    let printed: Value = serde_json::from_slice(&c.stdout).unwrap();
    let py = Command::new("python3").args(["-c", READER]).arg(out).output().unwrap();
    assert!(py.status.success(), "{}", String::from_utf8_lossy(&py.stderr));
    (printed, serde_json::from_slice(&py.stdout).unwrap())
}

fn parse_repr(s: &Value) -> f64 {
    match s.as_str().unwrap() {
        "inf" => f64::INFINITY,
        "-inf" => f64::NEG_INFINITY,
        "nan" => f64::NAN,
        x => x.parse().unwrap(),
    }
}

/// Compares the decoded scans with the log's first scans, reading for reading.
fn check_scans(log: &Path, read: &Value) -> (usize, usize) {
    let records = read_any_log(log, &ReadOptions::default()).unwrap().records;
    let scans: Vec<_> = records
        .iter()
        .filter_map(|s| match &s.record {
            Record::Scan(scan) => Some((s.t, scan)),
            _ => None,
        })
        .collect();
    let (mut inf, mut nan) = (0, 0);
    for (decoded, (t, scan)) in read["scans"].as_array().unwrap().iter().zip(&scans) {
        assert_eq!(decoded["frame_id"], "laser");
        assert!((decoded["stamp"].as_f64().unwrap() - t).abs() < 1e-6);
        assert_eq!(decoded["log_time"].as_u64().unwrap(), (t * 1e9).round() as u64);
        let n = scan.ranges.len();
        assert!((decoded["start_angle"].as_f64().unwrap() - scan.angle_min).abs() < 1e-12);
        let last = scan.angle_min + (n - 1) as f64 * scan.angle_increment;
        assert!((decoded["end_angle"].as_f64().unwrap() - last).abs() < 1e-12, "end_angle is the last ray's angle");
        let ranges: Vec<f64> = decoded["ranges"].as_array().unwrap().iter().map(parse_repr).collect();
        assert_eq!(ranges.len(), n);
        for (a, b) in ranges.iter().zip(&scan.ranges) {
            assert!(a == b || (a.is_nan() && b.is_nan()), "{a} vs {b}");
            inf += usize::from(a.is_infinite());
            nan += usize::from(a.is_nan());
        }
    }
    (inf, nan)
}

fn count(read: &Value, topic: &str) -> u64 {
    read["channels"][topic]["count"].as_u64().unwrap_or(0)
}

#[test]
fn a_json_lines_log_with_invalid_readings_converts_to_mcap_that_the_python_reader_decodes() {
    if !python_has_mcap() && skip_or_fail("python3 with mcap and mcap-protobuf-support") {
        return;
    }
    let d = dir("jsonl");
    let log = d.join("log.jsonl");
    let mut text = String::from("{\"t\":0,\"type\":\"start\",\"pose\":[1,2,0.5]}\n");
    for k in 1..=20 {
        let t = 0.1 * k as f64;
        text += &format!("{{\"t\":{t},\"type\":\"odometry\",\"delta\":[0.1,0,0.01]}}\n");
        text += &format!("{{\"t\":{t},\"type\":\"truth\",\"pose\":[{},2,0.5]}}\n", 1.0 + 0.1 * k as f64);
        text += &format!(
            "{{\"t\":{t},\"type\":\"scan\",\"angle_min\":-1.5,\"angle_increment\":0.5,\"range_min\":0.1,\"range_max\":8,\"ranges\":[1.5,null,2.5,9.5,3,{k},4]}}\n"
        );
    }
    std::fs::write(&log, text).unwrap();
    let (printed, read) = convert_and_read(&log, &d.join("log.mcap"));
    let schemas = [
        ("/scan", "foxglove.LaserScan"),
        ("/tf", "foxglove.FrameTransform"),
        ("/odometry", "foxglove.PosesInFrame"),
        ("/truth", "foxglove.PosesInFrame"),
    ];
    for (topic, schema) in schemas {
        assert_eq!(read["channels"][topic]["schema"], schema, "{topic}");
        assert_eq!(read["channels"][topic]["encoding"], "protobuf");
        assert_eq!(read["decoded"][topic], read["channels"][topic]["count"], "{topic}: every message decodes");
        assert_eq!(printed["topics"][topic], read["channels"][topic]["count"]);
    }
    assert_eq!((count(&read, "/scan"), count(&read, "/truth")), (20, 20));
    // Dead reckoning: the start pose and one pose per increment.
    assert_eq!(count(&read, "/odometry"), 21);
    // map → odom once, odom → base_link per pose, base_link → laser per scan.
    assert_eq!(count(&read, "/tf"), 1 + 21 + 20);
    let (_, nan) = check_scans(&log, &read);
    assert_eq!(nan, 5, "the null reading of each of the 5 scans read back is NaN");
    std::fs::remove_dir_all(d).ok();
}

#[test]
fn a_breezyslam_log_keeps_its_no_return_readings_as_infinity_in_mcap() {
    if !python_has_mcap() && skip_or_fail("python3 with mcap and mcap-protobuf-support") {
        return;
    }
    let Some(data) = sensorkit::testdata::dataset("mines-paristech-breezyslam") else {
        return;
    };
    let d = dir("breezy");
    let log = data.join("exp1.dat.gz");
    let (printed, read) = convert_and_read(&log, &d.join("exp1.mcap"));
    let records = read_any_log(&log, &ReadOptions::default()).unwrap().records;
    assert_eq!(printed["records"].as_u64().unwrap(), records.len() as u64);
    let scans = records.iter().filter(|s| matches!(s.record, Record::Scan(_))).count() as u64;
    assert_eq!(count(&read, "/scan"), scans);
    assert!(count(&read, "/odometry") >= scans, "a dead-reckoned pose per odometry row");
    let (inf, _) = check_scans(&log, &read);
    assert!(inf > 0, "BreezySLAM's zero ranges are no returns (+inf) and stay so");
    std::fs::remove_dir_all(d).ok();
}

#[test]
fn inspect_summarizes_a_simulated_log_and_names_a_missing_file() {
    let d = dir("inspect");
    let log = d.join("office.jsonl");
    let sim = Command::new(env!("CARGO_BIN_EXE_sensorkit"))
        .args(["simulate", "--scenario", "office", "--seed", "1", "--duration", "3", "--out"])
        .arg(&log)
        .output()
        .unwrap();
    assert!(sim.status.success(), "{}", String::from_utf8_lossy(&sim.stderr));
    let out = Command::new(env!("CARGO_BIN_EXE_sensorkit")).arg("inspect").arg(&log).output().unwrap();
    assert!(out.status.success());
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!((v["kind"].as_str(), v["format"].as_str()), (Some("log"), Some("jsonl")));
    let types = &v["record_types"];
    assert_eq!(types["robot"], 1);
    // 3 s: truth and encoders at 10 Hz, the laser at 5 Hz.
    assert_eq!((types["truth"].as_u64(), types["scan"].as_u64()), (Some(31), Some(16)));
    assert_eq!(v["scans"]["grids"][0]["beams"], 361, "the SICK LMS200 of the office scenario");
    assert!((v["time"]["span"].as_f64().unwrap() - 3.0).abs() < 0.2);
    let missing =
        Command::new(env!("CARGO_BIN_EXE_sensorkit")).args(["inspect", "/nonexistent/x.jsonl"]).output().unwrap();
    assert_eq!(missing.status.code(), Some(3));
    assert!(String::from_utf8_lossy(&missing.stderr).contains("/nonexistent/x.jsonl"));
    std::fs::remove_dir_all(d).ok();
}

#[test]
fn run_with_mcap_writes_the_estimate_features_and_map_that_the_python_reader_decodes() {
    if !python_has_mcap() && skip_or_fail("python3 with mcap and mcap-protobuf-support") {
        return;
    }
    let d = dir("run");
    let o = Command::new(env!("CARGO_BIN_EXE_sensorkit"))
        .args(["run", "--quiet", "--mcap", "--out"])
        .arg(&d)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let summary: Value = serde_json::from_slice(&o.stdout).unwrap();
    let py = Command::new("python3").args(["-c", READER]).arg(d.join("run.mcap")).output().unwrap();
    assert!(py.status.success(), "{}", String::from_utf8_lossy(&py.stderr));
    let read: Value = serde_json::from_slice(&py.stdout).unwrap();
    for (topic, schema) in [
        ("/estimate", "foxglove.PosesInFrame"),
        ("/features", "foxglove.SceneUpdate"),
        ("/landmarks", "foxglove.SceneUpdate"),
    ] {
        assert_eq!(read["channels"][topic]["schema"], schema, "{topic}");
        assert_eq!(read["decoded"][topic], summary["mcap"]["topics"][topic], "{topic}: every message decodes");
    }
    assert_eq!(count(&read, "/estimate"), summary["poses"].as_u64().unwrap());
    assert_eq!(count(&read, "/scan"), summary["scans"].as_u64().unwrap());
    std::fs::remove_dir_all(d).ok();
}
