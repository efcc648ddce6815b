//! `sensorkit localize` and `sensorkit run` share one localization pipeline: the same log and
//! map give the same answer, the range model is estimated in both, and both read the same
//! inputs (any log format, a Plaza prefix or file).
#![allow(clippy::unwrap_used)] // helpers outside #[test] functions unwrap too

mod common;
use common::{sensorkit, tmp};

fn json_file(path: &std::path::Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

#[test]
fn run_and_localize_give_the_same_plaza_estimate() {
    let Some(data) = sensorkit::testdata::dataset("plaza-range-only-cmu") else { return };
    let dir = tmp("plaza-agree");
    let (loc_out, run_out) = (dir.join("loc"), dir.join("run"));
    let prefix = data.join("Plaza1");
    let o = sensorkit(&["localize", prefix.to_str().unwrap(), "--out", loc_out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    // The summary is printed as well as written.
    let printed: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let loc = json_file(&loc_out.join("summary.json"));
    assert_eq!(printed, loc);
    assert_eq!(loc["range_scale_source"], "estimated");
    let map = loc_out.join("map.json");
    let dr = data.join("Plaza1_DR.txt.gz");
    let o = sensorkit(&[
        "run",
        "--log",
        dr.to_str().unwrap(),
        "--map",
        map.to_str().unwrap(),
        "--out",
        run_out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let run = json_file(&run_out.join("summary.json"));
    let (a, b) = (loc["ate_rmse"].as_f64().unwrap(), run["localization"]["ate_rmse"].as_f64().unwrap());
    // The README's Plaza1 EKF row (0.438 m), not the 31 m of raw ranges.
    assert!((a - b).abs() < 1e-9 && a < 0.5, "localize {a} m, run {b} m");
    assert_eq!(loc["updates_rejected_by_gate"], run["localization"]["updates_rejected_by_gate"]);
    // run takes the prefix too.
    let o = sensorkit(&[
        "run",
        "--log",
        prefix.to_str().unwrap(),
        "--map",
        map.to_str().unwrap(),
        "--out",
        run_out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn localize_reads_every_log_format_and_names_a_missing_file() {
    let dir = tmp("localize-formats");
    let map = dir.join("map.json");
    std::fs::write(&map, r#"{"landmarks":[{"id":1,"kind":"point","mean":[5,0]}]}"#).unwrap();
    // A mistyped path: "no such file", not "--map is required" (with or without --map).
    for with_map in [false, true] {
        let missing = dir.join("mistyped.jsonl");
        let mut args = vec!["localize", missing.to_str().unwrap(), "--out", dir.to_str().unwrap()];
        if with_map {
            args.extend(["--map", map.to_str().unwrap()]);
        }
        let o = sensorkit(&args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(3), "{err}");
        assert!(err.contains("mistyped.jsonl") && err.to_lowercase().contains("no such file"), "{err}");
    }
    // A BreezySLAM file is detected as every other command detects it.
    let Some(data) = sensorkit::testdata::dataset("mines-paristech-breezyslam") else { return };
    let file = std::fs::read_dir(&data)
        .unwrap()
        .filter_map(|e| e.ok())
        .map(|e| e.path())
        .find(|p| p.file_name().unwrap().to_string_lossy().contains(".dat"));
    let file = file.unwrap();
    let out = dir.join("breezy");
    let o = sensorkit(&[
        "localize",
        file.to_str().unwrap(),
        "--map",
        map.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(!err.contains("invalid JSON"), "{err}");
    std::fs::remove_dir_all(dir).ok();
}
