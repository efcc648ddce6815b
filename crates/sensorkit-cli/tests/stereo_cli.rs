//! `sensorkit stereo` and `sensorkit triangulate` through the real binary: outputs, files and
//! exit codes.

use std::path::PathBuf;
use std::process::Command;

fn sensorkit(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_sensorkit")).args(args).output().expect("binary runs")
}

fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!(
        "sensorkit-stereo-cli-{}-{}",
        std::process::id(),
        std::thread::current().name().unwrap_or("main").replace("::", "-")
    ));
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir.join(name)
}

#[test]
fn triangulate_prints_the_point_its_covariance_and_jacobian() {
    let out = sensorkit(&[
        "triangulate",
        "--focal",
        "500",
        "--baseline",
        "0.12",
        "--cx",
        "320",
        "--cy",
        "240",
        "--left",
        "400,200",
        "--right",
        "380",
        "--pixel-sigma",
        "0.5",
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let p: Vec<f64> = v["point"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
    // d = 20: X = 80·0.12/20, Y = −40·0.12/20, Z = 500·0.12/20.
    assert!((p[0] - 0.48).abs() < 1e-12 && (p[1] + 0.24).abs() < 1e-12 && (p[2] - 3.0).abs() < 1e-12);
    // σ_Z = √2 · 0.5 · Z²/(f·b) = √2 · 0.5 · 9/60.
    let sz = v["sigma_z"].as_f64().unwrap();
    assert!((sz - 2f64.sqrt() * 0.5 * 9.0 / 60.0).abs() < 1e-12, "{sz}");
    assert_eq!(v["cov"].as_array().unwrap().len(), 3);
    assert!((v["jacobian"][2][2].as_f64().unwrap() - 0.15).abs() < 1e-12);
    // Zero disparity and a zero baseline are bad input (exit 3).
    let zero = sensorkit(&[
        "triangulate",
        "--focal",
        "500",
        "--baseline",
        "0.12",
        "--cx",
        "0",
        "--cy",
        "0",
        "--left",
        "5,5",
        "--right",
        "5",
    ]);
    assert_eq!(zero.status.code(), Some(3));
    let nob = sensorkit(&[
        "triangulate",
        "--focal",
        "500",
        "--baseline",
        "0",
        "--cx",
        "0",
        "--cy",
        "0",
        "--left",
        "5,5",
        "--right",
        "1",
    ]);
    assert_eq!(nob.status.code(), Some(3));
    assert!(String::from_utf8_lossy(&nob.stderr).contains("baseline"));
}

#[test]
fn stereo_writes_disparity_depth_sigma_and_a_plot_and_rejects_bad_pairs() {
    let Some(mb) = sensorkit::testdata::dataset("middlebury-stereo") else { return };
    let dir = mb.join("tsukuba");
    let (l, r) = (dir.join("im3.png"), dir.join("im4.png"));
    let (disp, depth, sigma, plot) = (tmp("d.pfm"), tmp("z.pfm"), tmp("s.pfm"), tmp("d.png"));
    let s = |p: &PathBuf| p.to_str().unwrap().to_string();
    let args = [
        "stereo".to_string(),
        s(&l),
        s(&r),
        "--max-disparity".into(),
        "16".into(),
        "--out".into(),
        s(&disp),
        "--focal".into(),
        "500".into(),
        "--baseline".into(),
        "0.1".into(),
        "--depth-out".into(),
        s(&depth),
        "--sigma-out".into(),
        s(&sigma),
        "--plot".into(),
        s(&plot),
    ];
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let out = sensorkit(&args);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!((v["width"].as_u64(), v["height"].as_u64()), (Some(384), Some(288)));
    assert!(v["density"].as_f64().unwrap() > 0.8);
    let d = sensorkit::io::pfm::read_pfm(&disp).unwrap();
    let z = sensorkit::io::pfm::read_pfm(&depth).unwrap();
    let sg = sensorkit::io::pfm::read_pfm(&sigma).unwrap();
    // z = f·b/d and σ_z = z²·0.5/(f·b) pixel by pixel, +inf where the disparity is invalid.
    for ((&di, &zi), &si) in d.as_slice().iter().zip(z.as_slice()).zip(sg.as_slice()) {
        if di.is_finite() && di > 0.0 {
            assert!((zi - 50.0 / di).abs() < 1e-4 * zi);
            assert!((si - zi * zi * 0.5 / 50.0).abs() < 1e-4 * si);
        } else if !di.is_finite() {
            assert!(zi.is_infinite() && si.is_infinite());
        }
    }
    assert!(std::fs::metadata(&plot).unwrap().len() > 100);
    // A right image of another size is bad input (3); depth without a baseline is a usage error (2).
    let other = mb.join("venus/im6.png");
    let bad = sensorkit(&["stereo", &s(&l), other.to_str().unwrap(), "--max-disparity", "16", "--out", &s(&disp)]);
    assert_eq!(bad.status.code(), Some(3));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("sizes differ"));
    let zero = sensorkit(&["stereo", &s(&l), &s(&r), "--max-disparity", "0", "--out", &s(&disp)]);
    assert_eq!(zero.status.code(), Some(3));
    let usage =
        sensorkit(&["stereo", &s(&l), &s(&r), "--max-disparity", "16", "--out", &s(&disp), "--depth-out", &s(&depth)]);
    assert_eq!(usage.status.code(), Some(2));
    let missing = sensorkit(&["stereo", "/nonexistent/a.png", &s(&r), "--max-disparity", "16", "--out", &s(&disp)]);
    assert_eq!(missing.status.code(), Some(3));
    assert!(String::from_utf8_lossy(&missing.stderr).contains("/nonexistent/a.png"));
}
