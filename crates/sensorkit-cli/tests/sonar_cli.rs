//! `sensorkit sonar` and `simulate --sonar` through the real binary.
#![allow(clippy::unwrap_used)]

use std::path::PathBuf;
use std::process::{Command, Output};

fn sensorkit(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_sensorkit")).args(args).output().expect("binary runs")
}

fn dir() -> PathBuf {
    let d = std::env::temp_dir().join(format!(
        "sensorkit-sonar-cli-{}-{}",
        std::process::id(),
        std::thread::current().name().unwrap_or("main").replace("::", "-")
    ));
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn simulated_sonar_log_gives_windows_of_features_and_a_plot() {
    let d = dir();
    let log = d.join("office-sonar.jsonl");
    let (features, plot) = (d.join("features.jsonl"), d.join("features.svg"));
    let out = sensorkit(&[
        "simulate",
        "--scenario",
        "office",
        "--seed",
        "1",
        "--duration",
        "30",
        "--sonar",
        "pioneer16",
        "--out",
        log.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = std::fs::read_to_string(&log).unwrap();
    let sonar = text.lines().filter(|l| l.contains("\"type\":\"sonar\"")).count();
    assert_eq!(sonar, 61, "a firing every 0.5 s over 30 s");
    let out = sensorkit(&[
        "sonar",
        log.to_str().unwrap(),
        "--window",
        "20",
        "--out",
        features.to_str().unwrap(),
        "--plot",
        plot.to_str().unwrap(),
        "--scenario",
        "office",
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let windows: Vec<serde_json::Value> =
        std::fs::read_to_string(&features).unwrap().lines().map(|l| serde_json::from_str(l).unwrap()).collect();
    assert_eq!(windows.len(), 4, "61 records in windows of 20");
    let corners: usize = windows.iter().map(|w| w["points"].as_array().unwrap().len()).sum();
    let walls: usize = windows.iter().map(|w| w["lines"].as_array().unwrap().len()).sum();
    assert!(corners > 3 && walls > 3, "{corners} corners, {walls} walls");
    let w = &windows[0];
    assert!(w["t_end"].as_f64().unwrap() > w["t_start"].as_f64().unwrap());
    // Strongest first, with at least min_votes and 2 positions.
    let votes: Vec<f64> = w["lines"].as_array().unwrap().iter().map(|l| l["votes"].as_f64().unwrap()).collect();
    assert!(votes.windows(2).all(|v| v[0] >= v[1]) && votes.iter().all(|&v| v >= 3.0), "{votes:?}");
    let l = &w["lines"][0];
    assert!(l["rho"].as_f64().unwrap() >= 0.0 && l["positions"].as_u64().unwrap() >= 2);
    assert_eq!(l["cov"].as_array().unwrap().len(), 2);
    assert!(l["returns"].as_array().unwrap().len() as f64 >= l["votes"].as_f64().unwrap());
    assert!(std::fs::read_to_string(&plot).unwrap().contains("<svg"));
    // Without --window: one line for the whole log.
    let out = sensorkit(&["sonar", log.to_str().unwrap(), "--features", "points"]);
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    assert_eq!(text.lines().count(), 1);
    let one: serde_json::Value = serde_json::from_str(text.trim()).unwrap();
    assert!(one["lines"].as_array().unwrap().is_empty() && !one["points"].as_array().unwrap().is_empty());
}

#[test]
fn bad_sonar_input_exits_3_with_a_message_and_bad_options_exit_2() {
    let d = dir();
    let write = |name: &str, text: &str| {
        let p = d.join(name);
        std::fs::write(&p, text).unwrap();
        p
    };
    let rec = |beam: f64, readings: &str| {
        format!(r#"{{"t":0,"type":"sonar","beam_width":{beam},"range_max":5,"readings":[{readings}]}}"#)
    };
    let cases = [
        ("beam0.jsonl", rec(0.0, r#"{"sensor_pose":[0,0,0],"range":1}"#), "beam width"),
        ("beam4.jsonl", rec(4.0, r#"{"sensor_pose":[0,0,0],"range":1}"#), "beam width"),
        ("empty.jsonl", rec(0.4, ""), "no sensors"),
        (
            "dup.jsonl",
            rec(0.4, r#"{"sensor_pose":[0,0,0],"range":1},{"sensor_pose":[0,0,0],"range":2}"#),
            "same mounting",
        ),
        ("none.jsonl", r#"{"t":0,"type":"truth","pose":[0,0,0]}"#.to_string(), "no sonar records"),
    ];
    for (name, text, msg) in cases {
        let p = write(name, &text);
        let out = sensorkit(&["sonar", p.to_str().unwrap()]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(3), "{name}: {err}");
        assert!(err.contains(msg), "{name}: {err}");
    }
    // Zero, max-range, null and NaN-free no-echo readings: an empty result, not an error.
    let p = write(
        "noecho.jsonl",
        &rec(
            0.4,
            r#"{"sensor_pose":[0,0,0],"range":0},{"sensor_pose":[0,0,1],"range":5},{"sensor_pose":[0,0,2],"range":null}"#,
        ),
    );
    let out = sensorkit(&["sonar", p.to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    // A window larger than the log, and two records without odometry voted together.
    let two = format!(
        "{}\n{}\n",
        rec(0.4, r#"{"sensor_pose":[0,0,0],"range":1}"#),
        rec(0.4, r#"{"sensor_pose":[0,0,0],"range":1}"#)
    );
    let p = write("two.jsonl", &two);
    let out = sensorkit(&["sonar", p.to_str().unwrap(), "--window", "5"]);
    assert_eq!(out.status.code(), Some(3));
    let out = sensorkit(&["sonar", p.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(3));
    assert!(String::from_utf8_lossy(&out.stderr).contains("a window of 1"));
    assert!(sensorkit(&["sonar", p.to_str().unwrap(), "--window", "1"]).status.success());
    assert_eq!(sensorkit(&["sonar", p.to_str().unwrap(), "--window", "0"]).status.code(), Some(2));
    assert_eq!(sensorkit(&["sonar", p.to_str().unwrap(), "--features", "corners"]).status.code(), Some(2));
}
