//! Settings that would give unreadable logs are usage errors, and every command follows the same
//! edge rules: empty logs, file endings, warnings, messages, time stamps.
#![allow(clippy::unwrap_used)] // helpers outside #[test] functions unwrap too

mod common;
use common::{sensorkit, simulate_office, tmp};

fn stderr(o: &std::process::Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn simulate_settings_that_give_unreadable_logs_are_usage_errors() {
    let dir = tmp("sim-settings");
    let out = dir.join("s.jsonl");
    let base = ["simulate", "--scenario", "office", "--no-sensors", "--out", out.to_str().unwrap()];
    for extra in [
        &["--slip", "1e300"][..],
        &["--encoder-bits", "1"],
        &["--encoder-bits", "8"],
        &["--rate", "1e9"],
        &["--duration", "1e9"],
        &["--rate", "nan"],
    ] {
        let args: Vec<&str> = base.iter().chain(extra).copied().collect();
        let o = sensorkit(&args);
        assert_eq!(o.status.code(), Some(2), "{extra:?}: {}", stderr(&o));
    }
    let o = sensorkit(&["simulate", "--scenario", "office", "--encoder-bits", "8", "--out", out.to_str().unwrap()]);
    assert!(stderr(&o).contains("alias"), "{}", stderr(&o));
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn every_command_refuses_an_empty_log_and_a_wrong_file_ending() {
    let dir = tmp("edges");
    let empty = dir.join("empty.jsonl");
    std::fs::write(&empty, "").unwrap();
    let map = dir.join("map.json");
    std::fs::write(&map, r#"{"landmarks":[]}"#).unwrap();
    let (e, m, d) = (empty.to_str().unwrap(), map.to_str().unwrap(), dir.to_str().unwrap());
    let out = dir.join("o.jsonl");
    for args in [
        vec!["odometry", e],
        vec!["lines", e],
        vec!["localize", e, "--map", m, "--out", d],
        vec!["convert", e, out.to_str().unwrap()],
        vec!["sonar", e],
    ] {
        let o = sensorkit(&args);
        assert_eq!(o.status.code(), Some(3), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains("empty.jsonl") && !stderr(&o).contains(":0:"), "{args:?}: {}", stderr(&o));
    }
    // A simulated log, written where each command refuses a name that is not its format.
    let log = dir.join("sim.jsonl");
    simulate_office(&log, "3", &[]);
    let l = log.to_str().unwrap();
    for args in [
        vec!["odometry", l, "--out", "x.csv"],
        vec!["odometry", l, "--plot", "x.png"],
        vec!["simulate", "--scenario", "office", "--plot", "x.png"],
        vec!["simulate", "--scenario", "office", "--out", "x.csv"],
        vec!["lines", l, "--out", "x.csv"],
    ] {
        let o = sensorkit(&args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains("must end in"), "{}", stderr(&o));
    }
    // lines has a default method (split-merge).
    let o = sensorkit(&["lines", l]);
    assert!(o.status.success(), "{}", stderr(&o));
    let scans = std::fs::read_to_string(&log).unwrap().matches("\"type\":\"scan\"").count();
    assert!(scans > 0);
    assert_eq!(String::from_utf8_lossy(&o.stdout).lines().count(), scans);
    // Scoring a log against the walls of another world warns; against its own it does not.
    let o = sensorkit(&["lines", l, "--evaluate", "--scenario", "office-room", "--method", "split-merge"]);
    assert!(o.status.success() && stderr(&o).contains("another world"), "{}", stderr(&o));
    let o = sensorkit(&["lines", l, "--evaluate", "--scenario", "office", "--method", "split-merge"]);
    assert!(o.status.success() && !stderr(&o).contains("another world"), "{}", stderr(&o));
    // A whole-file error names the file without a line 0, and no Rust debug text leaks.
    let junk = dir.join("junk.bin");
    std::fs::write(&junk, "\u{1}\u{2}\u{3}\n").unwrap();
    let o = sensorkit(&["odometry", junk.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(3));
    assert!(stderr(&o).contains("junk.bin: unknown log format"), "{}", stderr(&o));
    std::fs::write(&map, r#"{"landmarks":[{"id":1,"kind":"tree","mean":[0,0]}]}"#).unwrap();
    let o = sensorkit(&["localize", l, "--map", map.to_str().unwrap(), "--out", d]);
    assert!(stderr(&o).contains("found \"tree\"") && !stderr(&o).contains("Some("), "{}", stderr(&o));
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn many_time_stamp_warnings_are_summarized_and_odometry_starts_before_its_first_increment() {
    let dir = tmp("stamps");
    let log = dir.join("shuffled.jsonl");
    let mut text = String::from("{\"t\":0,\"type\":\"start\",\"pose\":[0,0,0]}\n");
    for k in 0..300 {
        // Decreasing every other record.
        let t = if k % 2 == 0 { 1000.0 - k as f64 } else { k as f64 };
        text += &format!("{{\"t\":{t},\"type\":\"odometry\",\"delta\":[0.1,0,0]}}\n");
    }
    std::fs::write(&log, text).unwrap();
    let o = sensorkit(&["odometry", log.to_str().unwrap(), "--out", dir.join("o.tum").to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    // 299 decreasing stamps: the first five by line, then their count.
    let err = stderr(&o);
    let listed = err.lines().filter(|l| l.contains("time decreases")).count();
    assert_eq!(listed, 5, "{err}");
    assert!(err.contains("294 more warnings (299 in all)"), "{err}");
    // Odometry increments in TUM: the start pose has the start record's stamp, not the first
    // increment's.
    let sim = dir.join("sim.jsonl");
    simulate_office(&sim, "2", &["--no-sensors"]);
    let o = sensorkit(&["odometry", sim.to_str().unwrap(), "--source", "odometry", "--format", "tum"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let stamps: Vec<f64> = String::from_utf8_lossy(&o.stdout)
        .lines()
        .map(|l| l.split_whitespace().next().unwrap().parse().unwrap())
        .collect();
    assert!(stamps.windows(2).all(|w| w[1] > w[0]), "{:?}", &stamps[..3]);
    assert_eq!(stamps[0], 0.0);
    std::fs::remove_dir_all(dir).ok();
}
