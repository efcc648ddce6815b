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
