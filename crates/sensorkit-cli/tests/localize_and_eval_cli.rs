//! `sensorkit localize` and `sensorkit eval` through the real binary.
#![allow(clippy::unwrap_used)] // helpers outside #[test] functions unwrap too

mod common;
use common::{sensorkit, tmp};

use std::path::PathBuf;

fn eval_data(name: &str) -> String {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../sensorkit/tests/data/eval").join(name).display().to_string()
}

#[test]
fn localize_writes_trajectories_and_a_summary_with_truth_errors() {
    let dir = tmp("localize");
    let map = dir.join("map.json");
    std::fs::write(
        &map,
        r#"{"landmarks":[{"id":1,"kind":"point","mean":[5,0]},{"id":2,"kind":"point","mean":[5,5],"cov":[[0.01,0],[0,0.01]]}]}"#,
    )
    .unwrap();
    let mut log =
        String::from("{\"t\":0,\"type\":\"start\",\"pose\":[0,0,0],\"cov\":[[0.01,0,0],[0,0.01,0],[0,0,0.001]]}\n");
    for k in 1..=20 {
        let x = 0.2 * k as f64;
        log += &format!(
            "{{\"t\":{k},\"type\":\"odometry\",\"delta\":[0.2,0,0],\"cov\":[[1e-4,0,0],[0,1e-4,0],[0,0,1e-5]]}}\n"
        );
        let (r1, b1) = ((5.0 - x), 0.0);
        let (r2, b2) = ((5.0 - x).hypot(5.0), 5.0f64.atan2(5.0 - x));
        log += &format!("{{\"t\":{k},\"type\":\"landmarks\",\"range_sigma\":0.05,\"bearing_sigma\":0.01,\"observations\":[{{\"range\":{r1},\"bearing\":{b1},\"id\":1}},{{\"range\":{r2},\"bearing\":{b2}}},{{\"range\":3,\"bearing\":0,\"id\":99}}]}}\n");
        log += &format!("{{\"t\":{k},\"type\":\"truth\",\"pose\":[{x},0,0]}}\n");
    }
    let log_path = dir.join("log.jsonl");
    std::fs::write(&log_path, log).unwrap();
    let out = dir.join("out");
    for filter in ["ekf", "ukf"] {
        let o = sensorkit(&[
            "localize",
            log_path.to_str().unwrap(),
            "--map",
            map.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--filter",
            filter,
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let s: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
        assert_eq!(s["filter"], filter);
        assert_eq!(s["updates_applied"], 40, "{s}");
        assert_eq!(s["observations_of_unknown_landmarks"], 20);
        assert!(s["ate_rmse"].as_f64().unwrap() < 0.01, "{s}");
        assert!(s["nees"]["mean"].as_f64().is_some());
        assert_eq!(std::fs::read_to_string(out.join("trajectory.tum")).unwrap().lines().count(), 21);
        assert_eq!(std::fs::read_to_string(out.join("truth.tum")).unwrap().lines().count(), 20);
        let first = std::fs::read_to_string(out.join("trajectory.jsonl")).unwrap();
        let v: serde_json::Value = serde_json::from_str(first.lines().next().unwrap()).unwrap();
        assert!(v["cov"].is_array() && v["pose"].is_array());
    }
    // The estimate against itself through eval.
    let tum = out.join("trajectory.tum");
    let o = sensorkit(&[
        "eval",
        "ate",
        "--reference",
        tum.to_str().unwrap(),
        "--estimate",
        out.join("trajectory.jsonl").to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(v["ate_rmse"].as_f64().unwrap() < 1e-9 && v["matched"] == 21);
    // Usage and input errors.
    assert_eq!(
        sensorkit(&["localize", log_path.to_str().unwrap(), "--out", out.to_str().unwrap()]).status.code(),
        Some(2)
    );
    std::fs::write(dir.join("bad.jsonl"), "{\"t\":0,\"type\":\"odometry\",\"delta\":[1,2]}\n").unwrap();
    let o = sensorkit(&[
        "localize",
        dir.join("bad.jsonl").to_str().unwrap(),
        "--map",
        map.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(3));
    assert!(String::from_utf8_lossy(&o.stderr).contains("bad.jsonl:1"));
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn eval_prints_evo_compatible_ate_and_rpe() {
    let (r, e) = (eval_data("pair1_reference.tum"), eval_data("pair1_estimate.tum"));
    let o = sensorkit(&["eval", "ate", "--reference", &r, "--estimate", &e, "--align"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    // evo_ape with --align on the same files.
    assert!((v["ate_rmse"].as_f64().unwrap() - 0.1218207307027009).abs() < 1e-6);
    assert_eq!(v["matched"], 115);
    let o = sensorkit(&["eval", "rpe", "--reference", &r, "--estimate", &e, "--delta", "2", "--delta-unit", "m"]);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!((v["rpe_rmse"].as_f64().unwrap() - 0.10137789775181057).abs() < 1e-6);
    assert_eq!(sensorkit(&["eval", "rpe", "--reference", &r, "--estimate", &e, "--align"]).status.code(), Some(2));
    assert_eq!(sensorkit(&["eval", "ate", "--reference", "/nonexistent.tum", "--estimate", &e]).status.code(), Some(3));
}

#[test]
fn eval_rejects_bad_max_dt_and_delta_as_usage_errors() {
    let (r, e) = (eval_data("pair1_reference.tum"), eval_data("pair1_estimate.tum"));
    let base = ["--reference", r.as_str(), "--estimate", e.as_str()];
    let cases: [&[&str]; 7] = [
        &["ate", "--max-dt", "-1"],
        &["ate", "--max-dt", "nan"],
        &["rpe", "--max-dt", "inf"],
        &["rpe", "--delta", "0"],
        &["rpe", "--delta", "-2", "--delta-unit", "m"],
        &["rpe", "--delta", "nan", "--delta-unit", "m"],
        &["rpe", "--delta", "1.5", "--delta-unit", "frames"],
    ];
    for case in cases {
        let args: Vec<&str> = ["eval"].iter().chain(&case[..1]).chain(&base).chain(&case[1..]).copied().collect();
        let o = sensorkit(&args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", String::from_utf8_lossy(&o.stderr));
    }
    // A fractional delta is fine in metres, and max-dt 0 is no usage error.
    let o = sensorkit(&["eval", "rpe", "--reference", &r, "--estimate", &e, "--delta", "1.5", "--delta-unit", "m"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_ne!(
        sensorkit(&["eval", "ate", "--reference", &r, "--estimate", &e, "--max-dt", "0"]).status.code(),
        Some(2)
    );
}

#[test]
fn localize_estimates_the_range_scale_and_sigma_of_a_range_only_log() {
    let dir = tmp("range-scale");
    let map = dir.join("map.json");
    std::fs::write(
        &map,
        r#"{"landmarks":[{"id":1,"kind":"beacon","mean":[10,0]},{"id":2,"kind":"beacon","mean":[0,10]}]}"#,
    )
    .unwrap();
    // A robot standing at the origin whose ranges are 5 % too long.
    let mut log =
        String::from("{\"t\":0,\"type\":\"start\",\"pose\":[0,0,0],\"cov\":[[1e-4,0,0],[0,1e-4,0],[0,0,1e-4]]}\n");
    for k in 1..=20 {
        let id = 1 + k % 2;
        log += &format!(
            "{{\"t\":{k},\"type\":\"ranges\",\"range_sigma\":0.05,\"observations\":[{{\"id\":{id},\"range\":10.5}}]}}\n"
        );
    }
    let log_path = dir.join("log.jsonl");
    std::fs::write(&log_path, log).unwrap();
    let out = dir.join("out");
    let localize_with = |option: &str, value: &str| {
        sensorkit(&[
            "localize",
            log_path.to_str().unwrap(),
            "--map",
            map.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            option,
            value,
        ])
    };
    let run = |scale: &str| localize_with("--range-scale", scale);
    for (arg, scale, source) in [("auto", 1.05, "estimated"), ("none", 1.0, "none"), ("1.02", 1.02, "given")] {
        let o = run(arg);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let s: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
        // The fine grid step is 0.001.
        assert!((s["range_scale"].as_f64().unwrap() - scale).abs() < 1.5e-3, "{arg}: {s}");
        assert_eq!(s["range_scale_source"], source, "{s}");
    }
    for bad in ["0", "-1", "nan", "fast"] {
        assert_eq!(run(bad).status.code(), Some(2), "{bad}");
    }
    // The range σ: estimated with the scale by default (the scaled ranges are exact here, so the
    // search ends at its lower bound, 0.01 m), or given, or the records' own (0.05, reported null).
    let run_sigma = |sigma: &str| localize_with("--range-sigma", sigma);
    for (arg, sigma, source) in [("auto", Some(0.01), "estimated"), ("none", None, "none"), ("0.2", Some(0.2), "given")]
    {
        let o = run_sigma(arg);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let s: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
        assert_eq!(s["range_sigma"].as_f64(), sigma, "{arg}: {s}");
        assert_eq!(s["range_sigma_source"], source, "{s}");
        assert!((s["range_scale"].as_f64().unwrap() - 1.05).abs() < 1.5e-3, "{arg}: {s}");
    }
    for bad in ["0", "inf", "slow"] {
        assert_eq!(run_sigma(bad).status.code(), Some(2), "{bad}");
    }
    std::fs::remove_dir_all(dir).ok();
}
