//! `sensorkit slam` through the real binary: the SLAM output folder, the help's example, usage
//! and input errors, and what an interrupted run leaves.
#![allow(clippy::unwrap_used)] // helpers outside #[test] functions unwrap too

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;

fn sensorkit_in(dir: &Path, args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_sensorkit")).current_dir(dir).args(args).output().expect("binary runs")
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("sensorkit-cli-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn json(path: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// The `--help` text's first example, as written: simulate the park, then `slam` it.
#[test]
fn the_help_example_on_the_simulated_park_writes_the_whole_output_folder() {
    let dir = tmp("slam-park");
    let help = sensorkit_in(&dir, &["slam", "--help"]);
    let text = String::from_utf8_lossy(&help.stdout).to_string();
    let examples: Vec<&str> = text.lines().filter(|l| l.trim_start().starts_with("sensorkit ")).take(2).collect();
    assert_eq!(examples.len(), 2, "{text}");
    let mut last = None;
    for ex in &examples {
        let args: Vec<&str> = ex.split_whitespace().skip(1).collect();
        let o = sensorkit_in(&dir, &args);
        assert!(o.status.success(), "{ex}: {}", String::from_utf8_lossy(&o.stderr));
        last = Some(o);
    }
    let out = dir.join("park-slam");
    let printed: Value = serde_json::from_slice(&last.unwrap().stdout).unwrap();
    let s = json(&out.join("summary.json"));
    assert_eq!(printed, s);
    assert_eq!(s["complete"], true);
    assert_eq!((s["association"].as_str(), s["features"].as_str()), (Some("jcbb"), Some("both")));
    let (ate, dr) = (s["ate_rmse"].as_f64().unwrap(), s["dead_reckoning_ate_rmse"].as_f64().unwrap());
    assert!(ate < 0.25 * dr && ate < 0.2, "ATE {ate} vs dead reckoning {dr}");
    let a = &s["association_vs_true_ids"];
    assert!(a["precision"].as_f64().unwrap() >= 0.99 && a["recall"].as_f64().unwrap() >= 0.95, "{a}");
    let poses = s["poses"].as_u64().unwrap() as usize;
    let jsonl = std::fs::read_to_string(out.join("trajectory.jsonl")).unwrap();
    assert_eq!(jsonl.lines().count(), poses);
    let first: Value = serde_json::from_str(jsonl.lines().next().unwrap()).unwrap();
    assert!(first["pose"].as_array().unwrap().len() == 3 && first["cov"].as_array().unwrap().len() == 3);
    let tum = std::fs::read_to_string(out.join("trajectory.tum")).unwrap();
    assert_eq!(tum.lines().count(), poses);
    assert!(tum.lines().all(|l| l.split_whitespace().count() == 8));
    let map = json(&out.join("map.json"));
    let lms = map["landmarks"].as_array().unwrap();
    assert_eq!(lms.len() as u64, s["landmarks"]["total"].as_u64().unwrap());
    assert!(lms.iter().all(|l| l["kind"] == "point" && l["mean"].as_array().unwrap().len() == 2));
    let svg = std::fs::read_to_string(out.join("map.svg")).unwrap();
    assert!(svg.starts_with("<svg") && svg.contains("landmarks (2σ)"));
    let g2o = std::fs::read_to_string(out.join("graph.g2o")).unwrap();
    let count = |tag: &str| g2o.lines().filter(|l| l.starts_with(&format!("{tag} "))).count() as u64;
    assert_eq!(count("VERTEX_SE2"), s["slam_steps"].as_u64().unwrap());
    assert_eq!(count("VERTEX_XY"), lms.len() as u64);
    assert_eq!(count("EDGE_SE2"), count("VERTEX_SE2") - 1);
    assert_eq!(count("EDGE_SE2_XY"), s["graph_g2o"]["edges_se2_xy"].as_u64().unwrap());
    assert!(!dir.join("park-slam/map.json.tmp").exists());
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn lines_and_corners_of_the_simulated_office_beat_dead_reckoning() {
    let dir = tmp("slam-office");
    let o = sensorkit_in(
        &dir,
        &["simulate", "--scenario", "office", "--seed", "2", "--duration", "60", "--out", "o.jsonl"],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let o = sensorkit_in(&dir, &["slam", "o.jsonl", "--features", "lines", "--association", "nn", "--out", "out"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s: Value = serde_json::from_slice(&o.stdout).unwrap();
    let (ate, dr) = (s["ate_rmse"].as_f64().unwrap(), s["dead_reckoning_ate_rmse"].as_f64().unwrap());
    assert!(ate < 0.5 * dr, "ATE {ate} vs dead reckoning {dr}");
    assert!(s["landmarks"]["lines"].as_u64().unwrap() >= 4, "{s}");
    assert!(s["observations"]["corners"].as_u64().unwrap() > 0, "{s}");
    assert_eq!(s["observations"]["points"], 0);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn usage_errors_exit_2_bad_logs_exit_3_and_an_interrupted_run_keeps_its_trajectory() {
    let dir = tmp("slam-bad");
    let o = sensorkit_in(&dir, &["slam", "x.jsonl", "--features", "walls", "--out", "o"]);
    assert_eq!(o.status.code(), Some(2));
    std::fs::write(
        dir.join("bad.jsonl"),
        "{\"t\":0,\"type\":\"start\",\"pose\":[0,0,0]}\n{\"t\":1,\"type\":\"odometry\"\n",
    )
    .unwrap();
    let o = sensorkit_in(&dir, &["slam", "bad.jsonl", "--out", "o"]);
    assert_eq!(o.status.code(), Some(3));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("bad.jsonl") && err.contains('2'), "{err}");
    // Known association stops at the first observation without an id (record 8, t = 3) and
    // names it; the two steps before are in the trajectory.
    let mut log = String::from("{\"t\":0,\"type\":\"start\",\"pose\":[0,0,0]}\n");
    for k in 1..=3 {
        let id = if k < 3 { ",\"id\":5" } else { "" };
        log += &format!("{{\"t\":{k},\"type\":\"odometry\",\"delta\":[0.5,0,0]}}\n");
        log +=
            &format!("{{\"t\":{k},\"type\":\"landmarks\",\"observations\":[{{\"range\":4,\"bearing\":0.1{id}}}]}}\n");
    }
    std::fs::write(dir.join("ids.jsonl"), log).unwrap();
    let o = sensorkit_in(&dir, &["slam", "ids.jsonl", "--association", "known", "--out", "o"]);
    assert_eq!(o.status.code(), Some(3));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("ids.jsonl") && err.contains("record 7") && err.contains("id"), "{err}");
    let kept = std::fs::read_to_string(dir.join("o/trajectory.jsonl")).unwrap();
    assert_eq!(kept.lines().count(), 3, "{kept}");
    std::fs::remove_dir_all(&dir).ok();
}
