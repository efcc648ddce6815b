//! Helpers shared by the CLI tests: running the binary, and a fresh temporary folder.
#![allow(dead_code)] // each test crate uses only some of them

use std::path::PathBuf;
use std::process::{Command, Output};

/// Runs the `sensorkit` binary with `args` and waits for it.
pub fn sensorkit(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_sensorkit")).args(args).output().expect("binary runs")
}

/// A temporary folder for test `name`, created; one per process, so parallel runs do not meet.
pub fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("sensorkit-cli-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&d).expect("temp dir");
    d
}

/// Simulates `duration` seconds of the office scenario (seed 1) into `out`, with `extra`
/// arguments (e.g. `--no-sensors`), and asserts that it succeeded.
pub fn simulate_office(out: &std::path::Path, duration: &str, extra: &[&str]) {
    let path = out.to_str().expect("utf-8 path");
    let mut args = vec!["simulate", "--scenario", "office", "--seed", "1", "--duration", duration, "--out", path];
    args.extend_from_slice(extra);
    let o = sensorkit(&args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}
