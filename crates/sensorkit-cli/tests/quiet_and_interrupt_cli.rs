//! `--quiet` silences every command's notes and warnings (errors stay), and Ctrl-C stops a long
//! `run` with exit 3, keeping the trajectory it has written so far.
#![allow(clippy::unwrap_used)] // helpers outside #[test] functions unwrap too

mod common;
use common::{sensorkit, simulate_office, tmp};

use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

#[test]
fn quiet_silences_notes_and_warnings_but_not_errors() {
    let dir = tmp("quiet");
    let log = dir.join("office.jsonl");
    simulate_office(&log, "5", &[]);
    // Without --quiet, odometry notes its final pose on stderr.
    let loud = sensorkit(&["odometry", log.to_str().unwrap()]);
    assert!(loud.status.success());
    assert!(!loud.stderr.is_empty(), "odometry says nothing without --quiet");
    // With it (before or after the subcommand), stderr is empty and stdout unchanged.
    for args in [["--quiet", "odometry", log.to_str().unwrap()], ["odometry", log.to_str().unwrap(), "--quiet"]] {
        let quiet = sensorkit(&args);
        assert!(quiet.status.success());
        assert!(quiet.stderr.is_empty(), "{}", String::from_utf8_lossy(&quiet.stderr));
        assert_eq!(quiet.stdout, loud.stdout);
    }
    // Errors are still reported.
    let missing = dir.join("no-such-log.jsonl");
    let err = sensorkit(&["--quiet", "odometry", missing.to_str().unwrap()]);
    assert_eq!(err.status.code(), Some(3));
    assert!(String::from_utf8_lossy(&err.stderr).contains("no-such-log.jsonl"));
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn ctrl_c_stops_a_long_run_and_keeps_its_trajectory() {
    let Some(data) = sensorkit::testdata::dataset("intel-lab-mrpt") else {
        eprintln!("skipped: the intel-lab-mrpt data set is missing");
        return;
    };
    let dir = tmp("interrupt");
    let out = dir.join("run");
    let log = data.join("intel_odom_scans.txt.gz");
    let mut child = Command::new(env!("CARGO_BIN_EXE_sensorkit"))
        .args(["run", "--log", log.to_str().unwrap(), "--out", out.to_str().unwrap()])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Wait until the run has written some steps, then interrupt it.
    let trajectory = out.join("trajectory.jsonl");
    let started = Instant::now();
    let lines = || std::fs::read_to_string(&trajectory).map_or(0, |t| t.lines().count());
    while lines() < 20 {
        if child.try_wait().unwrap().is_some() {
            panic!("the run ended before it could be interrupted");
        }
        assert!(started.elapsed() < Duration::from_secs(120), "no trajectory written after 120 s");
        std::thread::sleep(Duration::from_millis(50));
    }
    let status = Command::new("kill").args(["-INT", &child.id().to_string()]).status().unwrap();
    assert!(status.success());
    let output = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(3), "{stderr}");
    assert!(stderr.contains("interrupted"), "{stderr}");
    // What was written is kept: every trajectory line is a whole JSON record.
    let text = std::fs::read_to_string(&trajectory).unwrap();
    assert!(text.lines().count() >= 20);
    for line in text.lines() {
        let v: serde_json::Value = serde_json::from_str(line).unwrap();
        assert!(v["pose"].is_array());
    }
    let _ = std::fs::remove_dir_all(dir);
}
