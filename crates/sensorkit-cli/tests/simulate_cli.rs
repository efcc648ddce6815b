//! `sensorkit simulate` through the real binary: files, determinism, listing, exit codes.

mod common;
use common::sensorkit;

fn temp(name: &str) -> std::path::PathBuf {
    std::env::temp_dir().join(format!("sensorkit-simcli-{}-{name}", std::process::id()))
}

#[test]
fn simulate_writes_the_same_gzipped_log_twice_and_a_plot() {
    let (a, b, svg) = (temp("a.jsonl.gz"), temp("b.jsonl.gz"), temp("p.svg"));
    let out = sensorkit(&[
        "simulate",
        "--scenario",
        "park",
        "--seed",
        "4",
        "--duration",
        "8",
        "--out",
        a.to_str().unwrap(),
        "--plot",
        svg.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let summary: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(summary["scenario"], "park");
    assert_eq!(summary["duration"].as_f64(), Some(8.0));
    assert!(summary["records"].as_u64().unwrap() > 200);
    let out =
        sensorkit(&["simulate", "--scenario", "park", "--seed", "4", "--duration", "8", "--out", b.to_str().unwrap()]);
    assert!(out.status.success());
    let (ba, bb) = (std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
    assert_eq!(&ba[..2], &[0x1f, 0x8b], "gzip magic");
    assert_eq!(ba, bb);
    assert!(std::fs::read_to_string(&svg).unwrap().contains("</svg>"));
    for p in [a, b, svg] {
        let _ = std::fs::remove_file(p);
    }
}

#[test]
fn the_ground_truth_map_holds_trees_beacons_lines_and_corners() {
    let map = temp("map.json");
    let out = sensorkit(&["simulate", "--scenario", "office", "--duration", "1", "--map", map.to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&map).unwrap()).unwrap();
    let _ = std::fs::remove_file(&map);
    let landmarks = v["landmarks"].as_array().unwrap();
    let count = |kind: &str| landmarks.iter().filter(|l| l["kind"] == kind).count();
    assert_eq!(count("beacon"), 4);
    assert!(count("line") > 10 && count("point") > 20);
    // The outer east wall x = 30: rho = 30, alpha = 0.
    assert!(landmarks.iter().any(|l| l["kind"] == "line"
        && (l["mean"][0].as_f64().unwrap() - 30.0).abs() < 1e-12
        && l["mean"][1].as_f64().unwrap().abs() < 1e-12));
    let mut ids: Vec<u64> = landmarks.iter().map(|l| l["id"].as_u64().unwrap()).collect();
    ids.sort_unstable();
    ids.dedup();
    assert_eq!(ids.len(), landmarks.len(), "ids are unique");
}

#[test]
fn without_out_the_log_goes_to_stdout_as_json_lines() {
    let out =
        sensorkit(&["simulate", "--scenario", "corridor", "--seed", "1", "--duration", "1", "--encoder-bits", "16"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8(out.stdout).unwrap();
    let lines: Vec<serde_json::Value> = text.lines().map(|l| serde_json::from_str(l).unwrap()).collect();
    assert_eq!(lines[0]["type"], "robot");
    assert_eq!(lines[0]["encoder_bits"], 16);
    assert!(lines[0]["odometry_noise"]["k_left"].as_f64().unwrap() > 0.0);
    assert_eq!(lines[1]["type"], "start");
    // 1 s at 10 Hz: 11 truth records.
    assert_eq!(lines.iter().filter(|l| l["type"] == "truth").count(), 11);
    assert_eq!(lines.iter().filter(|l| l["type"] == "odometry").count(), 10);
}

#[test]
fn list_names_every_scenario_and_an_unknown_one_exits_2_with_the_list() {
    let out = sensorkit(&["simulate", "--list"]);
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let names: Vec<&str> = v["scenarios"].as_array().unwrap().iter().map(|s| s["name"].as_str().unwrap()).collect();
    assert_eq!(names, ["office", "corridor", "park"]);
    let out = sensorkit(&["simulate", "--scenario", "moon", "--out", "x.jsonl"]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("moon") && err.contains("office, corridor, park"), "{err}");
}

#[test]
fn bad_parameters_exit_2_and_an_unwritable_file_exits_3() {
    for args in [
        vec!["simulate", "--scenario", "office", "--rate", "0"],
        vec!["simulate", "--scenario", "office", "--duration", "-5"],
        vec!["simulate", "--scenario", "office", "--duration", "1e9"],
        vec!["simulate", "--scenario", "office", "--slip", "-1"],
        vec!["simulate", "--scenario", "office", "--encoder-bits", "0"],
        vec!["simulate"],
        vec!["simulate", "--scenario", "office", "--seed", "x"],
    ] {
        assert_eq!(sensorkit(&args).status.code(), Some(2), "{args:?}");
    }
    // A regular file where a folder should be: no folder can be made there, even as root.
    let blocker = temp("blocker");
    std::fs::write(&blocker, "").unwrap();
    let target = blocker.join("x.jsonl");
    let out = sensorkit(&["simulate", "--scenario", "office", "--duration", "1", "--out", target.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(3));
    assert!(String::from_utf8_lossy(&out.stderr).contains(blocker.to_str().unwrap()));
    let _ = std::fs::remove_file(blocker);
}

#[test]
fn help_shows_a_worked_example() {
    let out = sensorkit(&["simulate", "--help"]);
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("sensorkit simulate --scenario office --seed 1 --out office.jsonl --map office-map.json"));
}
