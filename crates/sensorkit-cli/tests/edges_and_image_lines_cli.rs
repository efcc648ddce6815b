//! `sensorkit edges` and `sensorkit image-lines` through the real binary: outputs, overlays,
//! vertical bearings, exit codes for bad files (3, naming the file) and bad parameters (2).

mod common;
use common::sensorkit;

use sensorkit::io::image_file::{read_gray_image, write_gray_png};
use sensorkit::vision::{GrayImage, Image};
use std::path::PathBuf;

fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!(
        "sensorkit-edges-cli-{}-{}",
        std::process::id(),
        std::thread::current().name().unwrap_or("main").replace("::", "-")
    ));
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir.join(name)
}

/// A 200 × 120 image with a bright door between columns 60 and 140.
fn door() -> PathBuf {
    let img: GrayImage = Image::from_fn(200, 120, |x, _| if (60..140).contains(&x) { 210 } else { 30 });
    let path = tmp("door.png");
    write_gray_png(&path, img.view()).unwrap();
    path
}

#[test]
fn edges_writes_a_binary_png_and_an_overlay() {
    let input = door();
    let (out, overlay) = (tmp("edges.png"), tmp("overlay.png"));
    let o = sensorkit(&[
        "edges",
        input.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--overlay",
        overlay.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let json: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let edges = read_gray_image(&out).unwrap();
    let n = edges.as_slice().iter().filter(|&&v| v == 255).count();
    assert!(edges.as_slice().iter().all(|&v| v == 0 || v == 255));
    assert_eq!(json["edge_pixels"].as_u64().unwrap() as usize, n);
    assert_eq!(n, 2 * 120, "two one-pixel-wide vertical edges");
    assert!(overlay.exists());
}

#[test]
fn image_lines_gives_lines_segments_and_bearings() {
    let input = door();
    let o = sensorkit(&["image-lines", input.to_str().unwrap(), "--threshold", "100"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let json: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let lines = json["lines"].as_array().unwrap();
    assert_eq!(lines.len(), 2, "{lines:?}");
    assert!(lines.iter().all(|l| l["theta"].as_f64().unwrap().abs() < 1e-6 && l["votes"].as_u64().unwrap() == 120));
    let o = sensorkit(&[
        "image-lines",
        input.to_str().unwrap(),
        "--probabilistic",
        "--threshold",
        "50",
        "--min-length",
        "50",
    ]);
    assert!(o.status.success());
    let json: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(json["segments"].as_array().unwrap().len(), 2);
    let o = sensorkit(&["image-lines", input.to_str().unwrap(), "--vertical", "--intrinsics", "150,150,100,60"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let json: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let b = json["bearings"].as_array().unwrap();
    assert_eq!(b.len(), 2);
    for e in b {
        let u = e["u"].as_f64().unwrap();
        assert!((e["bearing"].as_f64().unwrap() - (100.0 - u).atan2(150.0)).abs() < 1e-12);
    }
}

#[test]
fn corrupt_files_exit_3_naming_the_file_and_bad_parameters_exit_2() {
    let bad = tmp("truncated.png");
    let good = std::fs::read(door()).unwrap();
    std::fs::write(&bad, &good[..good.len() / 2]).unwrap();
    let out = tmp("x.png");
    let o = sensorkit(&["edges", bad.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(3));
    assert!(String::from_utf8_lossy(&o.stderr).contains("truncated.png"));
    let o = sensorkit(&["image-lines", "/nonexistent/none.png"]);
    assert_eq!(o.status.code(), Some(3));
    let input = door();
    let i = input.to_str().unwrap();
    for args in [
        vec!["edges", i, "--out", out.to_str().unwrap(), "--low", "-5"],
        vec!["image-lines", i, "--rho", "0"],
        vec!["image-lines", i, "--vertical"],
        vec!["image-lines", i, "--min-length", "3"],
        vec!["image-lines", i, "--vertical", "--intrinsics", "1,2"],
    ] {
        assert_eq!(sensorkit(&args).status.code(), Some(2), "{args:?}");
    }
}
