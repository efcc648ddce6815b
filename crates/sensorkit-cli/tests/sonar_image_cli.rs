//! `sensorkit sonar-image` through the real binary, on a scan simulated with the library.
#![allow(clippy::unwrap_used)]

use rand::SeedableRng;
use sensorkit::geometry::{Point2, Pose2};
use sensorkit::io::jsonl::write_log;
use sensorkit::log::{Record, Stamped};
use sensorkit::sim::{Polygon, World};
use sensorkit::sonar::{lines_agree, simulate_scan, ImagingSonarParams};
use std::process::Command;

#[test]
fn a_scan_taken_while_moving_gives_the_four_tank_walls_in_the_world_frame() {
    let tank = Polygon::room(
        vec![Point2::new(2.0, 2.0), Point2::new(18.0, 2.0), Point2::new(18.0, 12.0), Point2::new(2.0, 12.0)],
        None,
    );
    let world = World { polygons: vec![tank], landmarks: vec![], ceiling_height: None };
    // Away from the origin, so that no wall has ρ ≈ 0 (where α is ambiguous).
    // 3 m and 30° during the 20 s scan, odometry at 10 Hz (exact increments).
    let path = |t: f64| Pose2::new(7.0 + 0.15 * t, 7.0, std::f64::consts::FRAC_PI_6 * t / 20.0);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(2);
    let scan = simulate_scan(&world, &path, 0.0, &ImagingSonarParams::default(), &mut rng).unwrap();
    let mut log = vec![Stamped::new(0.0, Record::Start { pose: path(0.0), cov: None })];
    for k in 1..=200 {
        let (a, b) = (path((k - 1) as f64 * 0.1), path(k as f64 * 0.1));
        log.push(Stamped::new(k as f64 * 0.1, Record::Odometry { delta: a.between(&b), cov: None }));
    }
    log.push(Stamped::new(20.0, Record::SonarImage(scan)));
    let dir = std::env::temp_dir().join(format!(
        "sensorkit-sonar-image-cli-{}-{}",
        std::process::id(),
        std::thread::current().name().unwrap_or("main").replace("::", "-")
    ));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join("scan.jsonl");
    write_log(&p, &log).unwrap();
    let out =
        Command::new(env!("CARGO_BIN_EXE_sensorkit")).args(["sonar-image", p.to_str().unwrap()]).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_str(String::from_utf8_lossy(&out.stdout).trim()).unwrap();
    let found: Vec<sensorkit::geometry::Line2> = v["lines"]
        .as_array()
        .unwrap()
        .iter()
        .map(|l| sensorkit::geometry::Line2::new(l["rho"].as_f64().unwrap(), l["alpha"].as_f64().unwrap()))
        .collect();
    let hits =
        world.walls().iter().filter(|w| found.iter().any(|f| lines_agree(f, &w.line, 0.15, 3f64.to_radians()))).count();
    assert_eq!(hits, 4, "{found:?}");
    // A log without scans is bad input.
    let q = dir.join("none.jsonl");
    write_log(&q, &log[..3]).unwrap();
    let out =
        Command::new(env!("CARGO_BIN_EXE_sensorkit")).args(["sonar-image", q.to_str().unwrap()]).output().unwrap();
    assert_eq!(out.status.code(), Some(3));
}

/// The example of `sensorkit sonar-image --help` (on the office), then the corridor:
/// `simulate --sonar-image` writes one scan per 20 s turn, the log without the option is the
/// same log without its `sonar_image` lines, byte for byte, and `sonar-image` finds a corridor
/// wall in the first scan (later scans carry the dead-reckoning drift of a 10 m drive, which
/// moves ρ by x · Δθ far from the origin).
#[test]
fn simulated_scans_leave_the_other_records_unchanged_and_show_the_corridor_walls() {
    let dir = std::env::temp_dir().join(format!("sensorkit-sonar-image-sim-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let run = |args: &[&str]| {
        let out = Command::new(env!("CARGO_BIN_EXE_sensorkit")).current_dir(&dir).args(args).output().unwrap();
        assert!(out.status.success(), "{args:?}: {}", String::from_utf8_lossy(&out.stderr));
    };
    let office = ["simulate", "--scenario", "office", "--seed", "1", "--duration", "60"];
    run(&[&office[..], &["--sonar-image", "--out", "scans.jsonl"]].concat());
    run(&["sonar-image", "scans.jsonl", "--out", "walls.jsonl"]);
    assert_eq!(std::fs::read_to_string(dir.join("walls.jsonl")).unwrap().lines().count(), 3);
    run(&[&office[..], &["--out", "plain.jsonl"]].concat());
    let scans = std::fs::read_to_string(dir.join("scans.jsonl")).unwrap();
    let plain = std::fs::read_to_string(dir.join("plain.jsonl")).unwrap();
    let without: Vec<&str> = scans.lines().filter(|l| !l.contains("\"type\":\"sonar_image\"")).collect();
    assert_eq!(without, plain.lines().collect::<Vec<_>>());
    assert_eq!(scans.lines().count() - without.len(), 3);

    run(&[
        "simulate",
        "--scenario",
        "corridor",
        "--seed",
        "1",
        "--duration",
        "25",
        "--sonar-image",
        "--out",
        "c.jsonl",
    ]);
    run(&["sonar-image", "c.jsonl", "--out", "c-walls.jsonl"]);
    let world = sensorkit::sim::scenario("corridor").unwrap().world;
    let walls = std::fs::read_to_string(dir.join("c-walls.jsonl")).unwrap();
    let first: serde_json::Value = serde_json::from_str(walls.lines().next().unwrap()).unwrap();
    let found: Vec<sensorkit::geometry::Line2> = first["lines"]
        .as_array()
        .unwrap()
        .iter()
        .take(3)
        .map(|l| sensorkit::geometry::Line2::new(l["rho"].as_f64().unwrap(), l["alpha"].as_f64().unwrap()))
        .collect();
    let true_ones =
        found.iter().filter(|f| world.walls().iter().any(|w| lines_agree(f, &w.line, 0.15, 3f64.to_radians()))).count();
    assert!(true_ones >= 1, "none of the 3 strongest lines {found:?} is a corridor wall");
}
