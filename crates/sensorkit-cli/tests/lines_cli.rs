//! The `sensorkit lines` command: output format, evaluation, exit codes.
#![allow(clippy::unwrap_used)] // helpers of the tests unwrap like the tests do

use std::path::PathBuf;
use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_sensorkit"))
}

/// A fresh file path: tests run in parallel and must not share files.
fn tmp(name: &str) -> PathBuf {
    static NEXT: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let k = NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let d = std::env::temp_dir().join(format!("sensorkit-lines-cli-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d.join(format!("{k}-{name}"))
}

/// A log with one 181-beam scan over [−90°, 90°] whose range at bearing φ is `range(φ)` (None: no
/// return), with a truth pose at the origin when `truth` is set.
fn scan_log(name: &str, truth: bool, range: impl Fn(f64) -> Option<f64>) -> PathBuf {
    let step = std::f64::consts::PI / 180.0;
    let ranges: Vec<String> = (0..181)
        .map(|i| range(-std::f64::consts::FRAC_PI_2 + i as f64 * step).map_or("null".into(), |r| format!("{r}")))
        .collect();
    let truth = if truth { "{\"t\":0.0,\"type\":\"truth\",\"pose\":[0,0,0]}\n" } else { "" };
    let text = format!(
        "{truth}{{\"t\":0.0,\"type\":\"scan\",\"angle_min\":{},\"angle_increment\":{step},\"range_min\":0.1,\"range_max\":8.0,\"ranges\":[{}]}}\n",
        -std::f64::consts::FRAC_PI_2,
        ranges.join(",")
    );
    let p = tmp(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// A log with one scan of the wall x = 2 (and its truth pose at the origin).
fn wall_log() -> PathBuf {
    scan_log("wall.jsonl", true, |phi| (phi.abs() < 0.8).then(|| 2.0 / phi.cos()))
}

/// A log with one scan of a room corner: the walls x = 2 and y = 1.5 seen from the origin.
fn corner_log() -> PathBuf {
    scan_log("corner.jsonl", false, |phi| {
        let (c, s) = (phi.cos(), phi.sin());
        let to_x = if c > 1e-9 { 2.0 / c } else { f64::INFINITY };
        let to_y = if s > 1e-9 { 1.5 / s } else { f64::INFINITY };
        Some(to_x.min(to_y)).filter(|r| *r < 7.9)
    })
}

#[test]
fn lines_prints_one_json_line_per_scan_for_every_method() {
    let log = wall_log();
    for m in ["split-merge", "incremental", "regression", "ransac", "hough"] {
        let out = bin().args(["lines", log.to_str().unwrap(), "--method", m]).output().unwrap();
        assert!(out.status.success(), "{m}: {}", String::from_utf8_lossy(&out.stderr));
        let text = String::from_utf8(out.stdout).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines.len(), 1);
        let v: serde_json::Value = serde_json::from_str(lines[0]).unwrap();
        let l = &v["lines"][0];
        assert!((l["rho"].as_f64().unwrap() - 2.0).abs() < 1e-6, "{m}: {v}");
        assert!(l["alpha"].as_f64().unwrap().abs() < 1e-6);
        assert_eq!(l["cov"].as_array().unwrap().len(), 2);
        assert!(l["points"].as_u64().unwrap() > 50 && l["start"].is_array() && l["end"].is_array());
    }
}

#[test]
fn lines_evaluate_prints_the_table_and_writes_the_summary() {
    let log = wall_log();
    let summary = tmp("summary.json");
    let out = bin()
        .args(["lines", log.to_str().unwrap(), "--evaluate", "--scenario", "office-room", "--out"])
        .arg(&summary)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let table = String::from_utf8(out.stdout).unwrap();
    assert!(table.contains("| split-merge |") && table.contains("| hough |"), "{table}");
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&summary).unwrap()).unwrap();
    assert_eq!(v["methods"].as_array().unwrap().len(), 5);
}

#[test]
fn lines_exit_codes_follow_the_contract() {
    let log = wall_log();
    // Without --method: split-and-merge, the default.
    let default = bin().args(["lines", log.to_str().unwrap()]).output().unwrap();
    let split = bin().args(["lines", log.to_str().unwrap(), "--method", "split-merge"]).output().unwrap();
    assert!(default.status.success() && default.stdout == split.stdout, "default method");
    let usage = bin().args(["lines", log.to_str().unwrap(), "--method", "spline"]).output().unwrap();
    assert_eq!(usage.status.code(), Some(2), "unknown method");
    let usage = bin().args(["lines", log.to_str().unwrap(), "--evaluate"]).output().unwrap();
    assert_eq!(usage.status.code(), Some(2), "no scenario");
    let bad = tmp("bad.jsonl");
    std::fs::write(&bad, "{\"t\": 0, \"type\": \"scan\", \"ranges\": 3}\n").unwrap();
    let input = bin().args(["lines", bad.to_str().unwrap(), "--method", "hough"]).output().unwrap();
    assert_eq!(input.status.code(), Some(3));
    assert!(String::from_utf8_lossy(&input.stderr).contains("bad.jsonl:1"));
}

#[test]
fn lines_reports_the_corner_where_two_walls_meet_with_its_covariance() {
    let log = corner_log();
    let out = bin().args(["lines", log.to_str().unwrap(), "--method", "split-merge"]).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_str(String::from_utf8(out.stdout).unwrap().trim()).unwrap();
    let corners = v["corners"].as_array().unwrap();
    assert_eq!(corners.len(), 1, "{v}");
    let c = &corners[0];
    // Noise-free ranges: the intersection is exact up to the fit's rounding.
    assert!((c["x"].as_f64().unwrap() - 2.0).abs() < 1e-6 && (c["y"].as_f64().unwrap() - 1.5).abs() < 1e-6, "{c}");
    let cov = c["cov"].as_array().unwrap();
    assert!(cov[0][0].as_f64().unwrap() > 0.0 && cov[1][1].as_f64().unwrap() > 0.0);
    let ids: Vec<u64> = c["lines"].as_array().unwrap().iter().map(|i| i.as_u64().unwrap()).collect();
    assert_eq!(ids, vec![0, 1]);
    // The single-wall scan has none.
    let out = bin().args(["lines", wall_log().to_str().unwrap(), "--method", "split-merge"]).output().unwrap();
    let v: serde_json::Value = serde_json::from_str(String::from_utf8(out.stdout).unwrap().trim()).unwrap();
    assert!(v["corners"].as_array().unwrap().is_empty());
}
