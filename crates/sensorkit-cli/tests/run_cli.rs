//! The main job through the real binary: the simulated default runs EKF-SLAM and writes its
//! folder, report and summary; a short real log gives the same kind of report without truth.
#![allow(clippy::unwrap_used)]

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;

fn out_dir(name: &str) -> PathBuf {
    std::env::temp_dir().join(format!("sensorkit-run-cli-{}-{name}", std::process::id()))
}

fn run(args: &[&str], out: &Path) -> (Value, String) {
    let o = Command::new(env!("CARGO_BIN_EXE_sensorkit")).args(args).arg("--out").arg(out).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let printed: Value = serde_json::from_slice(&o.stdout).unwrap();
    let written: Value = serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(printed, written, "stdout and summary.json agree");
    (written, std::fs::read_to_string(out.join("report.html")).unwrap())
}

#[test]
fn run_on_the_built_in_scenario_maps_with_slam_far_better_than_dead_reckoning() {
    let out = out_dir("default");
    let (s, html) = run(&["run", "--seed", "3", "--quiet", "--mcap"], &out);
    let slam = s["ate_rmse"].as_f64().unwrap();
    let dr = s["dead_reckoning_ate_rmse"].as_f64().unwrap();
    // The office's walls and corners bound the error that odometry lets grow: a factor 20 is
    // far from both (seeds 1–3: 1–3 mm against 0.7–1.3 m).
    assert!(slam < dr / 20.0 && slam < 0.1, "SLAM {slam} m vs dead reckoning {dr} m");
    let nees = &s["nees"];
    assert!(nees["fraction_inside_95"].as_f64().unwrap() > 0.8, "{nees}");
    assert!(nees["median"].as_f64().unwrap() < 9.35, "{nees}");
    assert!(s["features_per_scan"]["lines"].as_f64().unwrap() > 2.0);
    assert!(s["landmarks"]["lines"].as_u64().unwrap() >= 10);
    for stage in ["simulation", "EKF-SLAM", "report", "MCAP"] {
        assert!(s["stages"][stage].as_f64().unwrap() >= 0.0, "stage {stage}");
    }
    for f in [
        "trajectory.jsonl",
        "trajectory.tum",
        "odometry.jsonl",
        "odometry.tum",
        "truth.tum",
        "map.json",
        "map.svg",
        "graph.g2o",
        "run.mcap",
    ] {
        assert!(out.join(f).is_file(), "{f}");
    }
    assert!(s["mcap"]["topics"]["/estimate"].as_u64().unwrap() > 100);
    assert_eq!(s["mcap"]["topics"]["/landmarks"], 1);
    for heading in ["Trajectory", "Map", "Line extraction on one scan", "Consistency", "Time per stage"] {
        assert!(html.contains(&format!("<h2>{heading}</h2>")), "{heading}");
    }
    assert!(!html.contains("class=\"warning\""), "a good run has no warning");
    std::fs::remove_dir_all(out).ok();
}

#[test]
fn run_on_a_short_real_log_makes_the_report_without_truth() {
    let Some(data) = sensorkit::testdata::dataset("malaga-2006-mrpt") else {
        return;
    };
    let out = out_dir("malaga");
    let log = data.join("localization_demo.txt.gz");
    let (s, html) = run(&["run", "--quiet", "--log", log.to_str().unwrap()], &out);
    assert!(s.get("ate_rmse").is_none() && s.get("nees").is_none(), "no truth, no ATE: {s}");
    assert!(s["poses"].as_u64().unwrap() > 10 && s["stages"]["EKF-SLAM"].is_number());
    assert!(html.contains("<h2>Trajectory</h2>") && !html.contains("true path") && !html.contains("NEES of"));
    std::fs::remove_dir_all(out).ok();
}

#[test]
fn run_on_a_missing_log_exits_3_and_an_unknown_scenario_exits_2() {
    let out = out_dir("missing");
    let missing = Command::new(env!("CARGO_BIN_EXE_sensorkit"))
        .args(["run", "--log", "/nonexistent/log.jsonl", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(missing.status.code(), Some(3));
    assert!(String::from_utf8_lossy(&missing.stderr).contains("/nonexistent/log.jsonl"));
    let unknown = Command::new(env!("CARGO_BIN_EXE_sensorkit"))
        .args(["run", "--scenario", "moon", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(unknown.status.code(), Some(2));
    std::fs::remove_dir_all(out).ok();
}
