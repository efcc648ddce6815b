//! `sensorkit features` and `sensorkit match` through the real binary: JSON, overlay, exit codes.

mod common;
use common::sensorkit;

use sensorkit::io::image_file::write_gray_png;
use sensorkit::vision::GrayImage;
use std::path::PathBuf;

fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!(
        "sensorkit-features-cli-{}-{}",
        std::process::id(),
        std::thread::current().name().unwrap_or("main").replace("::", "-")
    ));
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir.join(name)
}

/// Four bright squares with brighter corner pixels on a blocky random texture.
fn scene() -> GrayImage {
    GrayImage::from_fn(160, 120, |x, y| {
        // A hash of the 6-pixel block: a texture without repeats, so that matches are unique.
        let h = ((x / 6) as u32).wrapping_mul(2_654_435_761) ^ ((y / 6) as u32).wrapping_mul(2_246_822_519);
        let block = (h.wrapping_mul(3_266_489_917) >> 28) % 8;
        match (x % 80, y % 60) {
            (20 | 59, 15 | 44) => 250,
            (20..=59, 15..=44) => 200,
            _ => 20 + 10 * block as u8,
        }
    })
}

fn json(out: &std::process::Output) -> serde_json::Value {
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    serde_json::from_slice(&out.stdout).expect("JSON on stdout")
}

#[test]
fn features_prints_keypoints_strongest_first_for_every_detector() {
    let img = tmp("scene.png");
    write_gray_png(&img, scene().view()).unwrap();
    let overlay = tmp("overlay.png");
    for det in ["harris", "shi-tomasi", "fast", "orb", "sift"] {
        let out = json(&sensorkit(&[
            "features",
            img.to_str().unwrap(),
            "--detector",
            det,
            "--overlay",
            overlay.to_str().unwrap(),
        ]));
        assert_eq!(out["width"], 160);
        assert_eq!(out["height"], 120);
        let kps = out["keypoints"].as_array().unwrap();
        assert!(!kps.is_empty(), "{det} found nothing");
        let scores: Vec<f64> = kps.iter().map(|k| k["score"].as_f64().unwrap()).collect();
        assert!(scores.windows(2).all(|w| w[0] >= w[1]), "{det} not strongest first");
        for k in kps {
            for f in ["x", "y", "size", "angle", "octave"] {
                assert!(k[f].is_number(), "{det}: {f} missing in {k}");
            }
        }
        assert!(std::fs::metadata(&overlay).unwrap().len() > 100);
    }
    let out = json(&sensorkit(&["features", img.to_str().unwrap(), "--detector", "orb", "--descriptors"]));
    let d = out["descriptors"].as_array().unwrap();
    assert_eq!(d.len(), out["keypoints"].as_array().unwrap().len());
    assert_eq!(d[0].as_array().unwrap().len(), 32);
    let out = json(&sensorkit(&["features", img.to_str().unwrap(), "--detector", "fast", "--max", "3"]));
    assert_eq!(out["keypoints"].as_array().unwrap().len(), 3);
}

#[test]
fn match_pairs_an_image_with_its_shifted_copy() {
    let a = scene();
    let b = GrayImage::from_fn(160, 120, |x, y| a.get((x + 5).min(159), (y + 3).min(119)).unwrap());
    let (pa, pb) = (tmp("a.png"), tmp("b.png"));
    write_gray_png(&pa, a.view()).unwrap();
    write_gray_png(&pb, b.view()).unwrap();
    for det in ["sift", "orb"] {
        let out = json(&sensorkit(&["match", pa.to_str().unwrap(), pb.to_str().unwrap(), "--detector", det]));
        let m = out["matches"].as_array().unwrap();
        assert!(!m.is_empty(), "{det}: no matches");
        let correct = m
            .iter()
            .filter(|m| {
                let (ax, ay) = (m["a"][0].as_f64().unwrap(), m["a"][1].as_f64().unwrap());
                let (bx, by) = (m["b"][0].as_f64().unwrap(), m["b"][1].as_f64().unwrap());
                ((ax - 5.0 - bx).powi(2) + (ay - 3.0 - by).powi(2)).sqrt() < 2.0
            })
            .count();
        assert!(correct * 10 >= m.len() * 8, "{det}: {correct} of {} correct", m.len());
    }
}

#[test]
fn bad_arguments_exit_2_and_bad_files_exit_3_naming_the_file() {
    let img = tmp("ok.png");
    write_gray_png(&img, scene().view()).unwrap();
    let p = img.to_str().unwrap();
    for args in [
        vec!["features", p, "--detector", "fast", "--threshold", "-1"],
        vec!["features", p, "--detector", "shi-tomasi", "--quality", "1.5"],
        vec!["features", p, "--detector", "harris", "--block-size", "4"],
        vec!["match", p, p, "--detector", "sift", "--ratio", "1.5"],
    ] {
        assert_eq!(sensorkit(&args).status.code(), Some(2), "{args:?}");
    }
    let corrupt = tmp("corrupt.png");
    let bytes = std::fs::read(&img).unwrap();
    std::fs::write(&corrupt, &bytes[..bytes.len() / 2]).unwrap();
    let garbage = tmp("garbage.png");
    std::fs::write(&garbage, b"not an image at all").unwrap();
    for f in [&corrupt, &garbage, &tmp("missing.png")] {
        let out = sensorkit(&["features", f.to_str().unwrap(), "--detector", "fast"]);
        assert_eq!(out.status.code(), Some(3), "{}", f.display());
        assert!(String::from_utf8_lossy(&out.stderr).contains(f.file_name().unwrap().to_str().unwrap()));
    }
}
