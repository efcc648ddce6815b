//! `sensorkit planes` through the real binary: JSON, labels, depth images, exit codes.

mod common;
use common::sensorkit;

use sensorkit::cloud::{DepthImage, PointCloud};
use std::path::PathBuf;

fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("sensorkit-planes-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir.join(name)
}

/// A floor (z = −1, 600 points) and a wall (x = 2, 300 points) plus a NaN point.
fn two_planes() -> PointCloud {
    let mut pts: Vec<[f32; 3]> = (0..600).map(|i| [(i % 30) as f32 * 0.05, (i / 30) as f32 * 0.05, -1.0]).collect();
    pts.extend((0..300).map(|i| [2.0, (i % 20) as f32 * 0.05, (i / 20) as f32 * 0.05 - 0.5]));
    pts.push([f32::NAN; 3]);
    PointCloud::from_points(pts)
}

#[test]
fn planes_prints_largest_first_with_normals_toward_the_sensor_and_writes_labels() {
    let cloud = tmp("two.pcd");
    sensorkit::io::pcd::write_pcd(&cloud, &two_planes(), None, false).unwrap();
    let labels = tmp("two.labels");
    let coloured = tmp("two.ply");
    let run = || {
        sensorkit(&[
            "planes",
            cloud.to_str().unwrap(),
            "--labels",
            labels.to_str().unwrap(),
            "--cloud-out",
            coloured.to_str().unwrap(),
            "--seed",
            "3",
        ])
    };
    let out = run();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let planes = v["planes"].as_array().unwrap();
    assert_eq!(planes.len(), 2);
    assert_eq!(planes[0]["inliers"], 600);
    assert_eq!(planes[1]["inliers"], 300);
    // Floor below the sensor: n = (0, 0, 1), d = 1. Wall ahead: n = (−1, 0, 0), d = 2.
    assert!(
        (planes[0]["normal"][2].as_f64().unwrap() - 1.0).abs() < 1e-6
            && (planes[0]["d"].as_f64().unwrap() - 1.0).abs() < 1e-6
    );
    assert!(
        (planes[1]["normal"][0].as_f64().unwrap() + 1.0).abs() < 1e-6
            && (planes[1]["d"].as_f64().unwrap() - 2.0).abs() < 1e-6
    );
    assert_eq!(v["invalid_points"], 1);
    let text = std::fs::read_to_string(&labels).unwrap();
    let l: Vec<i32> = text.lines().map(|s| s.parse().unwrap()).collect();
    assert_eq!(l.len(), 901);
    assert_eq!((l[0], l[700], l[900]), (0, 1, -1));
    assert_eq!(sensorkit::io::ply::read_ply(&coloured).unwrap().len(), 901);
    // Same seed, same bytes.
    let again = run();
    assert_eq!(out.stdout, again.stdout);
}

#[test]
fn depth_png_planes_are_in_the_optical_frame() {
    // A wall 2 m ahead (TUM units: 10 000 = 2 m), with a hole.
    let mut data = vec![10_000u16; 64 * 48];
    data[5] = 0;
    let path = tmp("wall.png");
    sensorkit::io::depth_png::write_depth_png(&path, &DepthImage { width: 64, height: 48, data }).unwrap();
    let out =
        sensorkit(&["planes", path.to_str().unwrap(), "--intrinsics", "525,525,31.5,23.5", "--depth-scale", "5000"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["frame"], "optical");
    assert_eq!(v["planes"][0]["inliers"], 64 * 48 - 1);
    assert!((v["planes"][0]["normal"][2].as_f64().unwrap() + 1.0).abs() < 1e-6);
    assert!((v["planes"][0]["d"].as_f64().unwrap() - 2.0).abs() < 1e-6);
    let preset = sensorkit(&["planes", path.to_str().unwrap(), "--intrinsics", "tum1", "--depth-scale", "5000"]);
    assert!(preset.status.success());
}

#[test]
fn bad_files_exit_3_and_bad_arguments_exit_2() {
    let truncated = tmp("short.pcd");
    std::fs::write(&truncated, "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 3\nHEIGHT 1\nPOINTS 3\nDATA ascii\n1 2 3\n").unwrap();
    let out = sensorkit(&["planes", truncated.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(3));
    let msg = String::from_utf8_lossy(&out.stderr);
    assert!(msg.contains("short.pcd:11") && msg.contains("promises 3"), "{msg}");
    assert_eq!(sensorkit(&["planes", "/no/such/file.pcd"]).status.code(), Some(3));
    assert_eq!(sensorkit(&["planes", truncated.to_str().unwrap(), "--threshold", "-1"]).status.code(), Some(2));
    assert_eq!(sensorkit(&["planes", truncated.to_str().unwrap(), "--depth-scale", "5000"]).status.code(), Some(2));
    let empty = tmp("empty.pcd");
    sensorkit::io::pcd::write_pcd(&empty, &PointCloud::default(), None, false).unwrap();
    let out = sensorkit(&["planes", empty.to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["planes"].as_array().unwrap().len(), 0);
}
