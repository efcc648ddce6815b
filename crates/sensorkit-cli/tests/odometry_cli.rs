//! `sensorkit odometry` and `sensorkit convert` through the real binary.

// Helpers outside the #[test] functions unwrap too: a failure there is a test failure.
#![allow(clippy::unwrap_used)]

mod common;
use common::sensorkit;

use std::path::PathBuf;
use std::process::Output;

fn data(rel: &str) -> Option<PathBuf> {
    let p = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/data")).join(rel);
    if p.exists() {
        Some(p)
    } else {
        eprintln!("skipped: {} not found", p.display());
        None
    }
}

fn temp(name: &str, text: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("sensorkit-odometry-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

const ROBOT: &str = r#"{"t":0,"type":"robot","wheel_diameter":0.2,"encoder_resolution":500,"gear_ratio":2,"wheelbase":0.4,"odometry_noise":{"k_left":0.001,"k_right":0.001}}"#;

#[test]
fn encoder_log_gives_a_trajectory_with_growing_covariance() {
    let log = temp(
        "enc.jsonl",
        &format!(
            "{ROBOT}\n{{\"t\":0,\"type\":\"encoders\",\"left\":0,\"right\":0}}\n{{\"t\":1,\"type\":\"encoders\",\"left\":500,\"right\":600}}\n{{\"t\":2,\"type\":\"encoders\",\"left\":1000,\"right\":1200}}\n"
        ),
    );
    let out = sensorkit(&["odometry", log.to_str().unwrap(), "--model", "slide"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let lines: Vec<serde_json::Value> =
        String::from_utf8_lossy(&out.stdout).lines().map(|l| serde_json::from_str(l).unwrap()).collect();
    assert_eq!(lines.len(), 3);
    // Step 1 by the course's slide form: ΔU = 0.17279 m, Δθ = 0.15708 rad.
    let c = std::f64::consts::PI * 0.2 / 1000.0;
    let (du, dth) = (550.0 * c, 100.0 * c / 0.4);
    let x1 = lines[1]["pose"][0].as_f64().unwrap();
    assert!((x1 - du * dth.cos()).abs() < 1e-12, "{x1}");
    let var = |i: usize| lines[i]["cov"][0][0].as_f64().unwrap() + lines[i]["cov"][1][1].as_f64().unwrap();
    assert!(var(2) > var(1) && var(1) > 0.0);
    let tum = sensorkit(&["odometry", log.to_str().unwrap(), "--format", "tum"]);
    let text = String::from_utf8_lossy(&tum.stdout);
    assert!(text.lines().all(|l| l.split_whitespace().count() == 8), "{text}");
}

#[test]
fn bad_logs_exit_3_with_file_and_line_and_decreasing_time_warns() {
    let no_robot = temp("norobot.jsonl", "{\"t\":0,\"type\":\"encoders\",\"left\":0,\"right\":0}\n");
    let out = sensorkit(&["odometry", no_robot.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(3));
    assert!(String::from_utf8_lossy(&out.stderr).contains("robot record"));
    let zero_b = temp(
        "zerob.jsonl",
        &format!("{}\n{{\"t\":0,\"type\":\"encoders\",\"left\":0,\"right\":0}}\n", ROBOT.replace("0.4", "0")),
    );
    let out = sensorkit(&["odometry", zero_b.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(3));
    assert!(String::from_utf8_lossy(&out.stderr).contains("wheelbase"));
    let neg_d = temp(
        "negd.jsonl",
        &format!("{}\n{{\"t\":0,\"type\":\"encoders\",\"left\":0,\"right\":0}}\n", ROBOT.replace("0.2", "-0.2")),
    );
    assert_eq!(sensorkit(&["odometry", neg_d.to_str().unwrap()]).status.code(), Some(3));
    let truncated = temp("trunc.jsonl", &format!("{ROBOT}\n{{\"t\":1,\"type\":\"encoders\",\"le\n"));
    let out = sensorkit(&["odometry", truncated.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(3));
    assert!(String::from_utf8_lossy(&out.stderr).contains("trunc.jsonl:2"), "{}", String::from_utf8_lossy(&out.stderr));
    let back = temp(
        "back.jsonl",
        &format!("{ROBOT}\n{{\"t\":2,\"type\":\"encoders\",\"left\":0,\"right\":0}}\n{{\"t\":1,\"type\":\"encoders\",\"left\":10,\"right\":10}}\n"),
    );
    let out = sensorkit(&["odometry", back.to_str().unwrap()]);
    assert!(out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("warning") && err.contains("back.jsonl:3"), "{err}");
    assert_eq!(sensorkit(&["odometry", back.to_str().unwrap(), "--strict"]).status.code(), Some(3));
    assert_eq!(sensorkit(&["odometry", back.to_str().unwrap(), "--model", "spiral"]).status.code(), Some(2));
}

#[test]
fn real_logs_dead_reckon_and_plot_with_95_percent_ellipses() {
    let dir = std::env::temp_dir().join(format!("sensorkit-odometry-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for (rel, n) in [
        ("mines-paristech-breezyslam/exp1.dat.gz", 756),
        ("malaga-2006-mrpt/localization_demo.txt.gz", 38),
        ("intel-lab-mrpt/intel_odom_scans.txt.gz", 2726),
    ] {
        let Some(path) = data(rel) else { continue };
        let out_file = dir.join("traj.jsonl");
        let svg = dir.join("traj.svg");
        let out = sensorkit(&[
            "odometry",
            path.to_str().unwrap(),
            "--out",
            out_file.to_str().unwrap(),
            "--plot",
            svg.to_str().unwrap(),
            "--ellipse-every",
            "50",
        ]);
        assert!(out.status.success(), "{rel}: {}", String::from_utf8_lossy(&out.stderr));
        let text = std::fs::read_to_string(&out_file).unwrap();
        assert_eq!(text.lines().count(), n, "{rel}");
        let plot = std::fs::read_to_string(&svg).unwrap();
        assert!(plot.starts_with("<svg") && plot.contains("95 % ellipse"), "{rel}");
    }
}

#[test]
fn convert_writes_json_lines_that_read_back() {
    let Some(path) = data("malaga-2006-mrpt/localization_demo.txt.gz") else { return };
    let out = temp("demo.jsonl", "");
    let r = sensorkit(&["convert", path.to_str().unwrap(), out.to_str().unwrap()]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let v: serde_json::Value = serde_json::from_slice(&r.stdout).unwrap();
    assert_eq!(v["records"], 74);
    let text = std::fs::read_to_string(&out).unwrap();
    assert_eq!(text.lines().count(), 74);
    // The converted log dead-reckons like the original.
    let a = sensorkit(&["odometry", path.to_str().unwrap()]);
    let b = sensorkit(&["odometry", out.to_str().unwrap()]);
    assert!(a.status.success() && b.status.success());
    let last = |o: &Output| -> serde_json::Value {
        serde_json::from_str(String::from_utf8_lossy(&o.stdout).lines().last().unwrap()).unwrap()
    };
    let (pa, pb) = (last(&a)["pose"].clone(), last(&b)["pose"].clone());
    for k in 0..3 {
        assert!((pa[k].as_f64().unwrap() - pb[k].as_f64().unwrap()).abs() < 1e-9);
    }
    assert_eq!(sensorkit(&["convert", path.to_str().unwrap(), "x.csv"]).status.code(), Some(2));
}

#[test]
fn convert_and_odometry_read_a_carmen_log() {
    let Some(path) = data("carmen-radish-corrected/orebro-corrected.log.gz") else { return };
    let out = temp("orebro.jsonl", "");
    let r = sensorkit(&["convert", path.to_str().unwrap(), out.to_str().unwrap()]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let text = std::fs::read_to_string(&out).unwrap();
    let scans = text.lines().filter(|l| l.contains("\"type\":\"scan\"")).count();
    // The golden scan count of orebro-corrected (tests/carmen_logs_match_their_golden_counts.rs).
    assert_eq!(scans, 237);
    let v: serde_json::Value = serde_json::from_slice(&r.stdout).unwrap();
    assert_eq!(v["records"].as_u64().unwrap() as usize, text.lines().count());
    let o = sensorkit(&["odometry", path.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}
