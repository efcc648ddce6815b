//! The main job through the real binary: the simulated default writes its report and summary.

use std::process::Command;

#[test]
fn run_on_the_built_in_scenario_writes_a_report_and_beats_dead_reckoning() {
    let out = std::env::temp_dir().join(format!("sensorkit-run-cli-{}", std::process::id()));
    let status = Command::new(env!("CARGO_BIN_EXE_sensorkit"))
        .args(["run", "--seed", "3", "--out"])
        .arg(&out)
        .output()
        .expect("binary runs");
    assert!(status.status.success(), "{}", String::from_utf8_lossy(&status.stderr));
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let odo = summary["odometry"]["ate_rmse"].as_f64().unwrap();
    let loc = summary["localization"]["ate_rmse"].as_f64().unwrap();
    // Beacon ranges bound the error that odometry lets grow: a factor 3 is far from either.
    assert!(loc < odo / 3.0, "localization {loc} m vs dead reckoning {odo} m");
    assert!(summary["lines"]["scans"].as_u64().unwrap() > 100);
    assert!(summary["lines"]["segments_per_scan"].as_f64().unwrap() > 1.0);
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert!(html.contains("<svg") && html.contains("ATE RMSE"));
    for f in ["odometry.jsonl", "odometry.tum", "lines.jsonl", "localization.jsonl", "localization.tum", "map.json"] {
        assert!(out.join(f).is_file(), "{f}");
    }
    std::fs::remove_dir_all(out).ok();
}

#[test]
fn run_on_a_missing_log_exits_3() {
    let out = Command::new(env!("CARGO_BIN_EXE_sensorkit"))
        .args(["run", "--log", "/nonexistent/log.jsonl", "--out"])
        .arg(std::env::temp_dir().join("sensorkit-run-missing"))
        .output()
        .expect("binary runs");
    assert_eq!(out.status.code(), Some(3));
}
