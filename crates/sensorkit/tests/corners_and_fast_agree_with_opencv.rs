//! Corners and FAST keypoints against OpenCV's on real images, without Python: a small golden
//! file of OpenCV's output (`tests/data/opencv_keypoints_box.json`, written by
//! `scripts/opencv_keypoints_golden.py`; `SENSORKIT_REGENERATE_GOLDEN=1` re-runs it), and the
//! stored sub-pixel chessboard corners of `opencv-samples/stereo-chessboard`.

use sensorkit::io::image_file::read_gray_image;
use sensorkit::testdata::dataset;
use sensorkit::vision::{
    fast, good_features_to_track, refine_corners, FastParams, GoodFeaturesParams, GrayImage, SubPixParams,
};
use std::path::PathBuf;

fn golden_path() -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/opencv_keypoints_box.json"))
}

fn share_within(a: &[[f32; 2]], b: &[[f32; 2]], tol: f32) -> f64 {
    let hits =
        a.iter().filter(|p| b.iter().any(|q| (p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) <= tol * tol)).count();
    hits as f64 / a.len().max(1) as f64
}

fn box_crop() -> Option<GrayImage> {
    let dir = dataset("opencv-samples")?;
    let img = read_gray_image(&dir.join("box.png")).expect("box.png decodes");
    Some(img.sub_view(0, 0, 160, 112).expect("box.png is at least 160 × 112").to_image())
}

#[test]
fn fast_and_good_features_match_opencvs_golden_output_on_box_png() {
    if std::env::var("SENSORKIT_REGENERATE_GOLDEN").is_ok_and(|v| v == "1") {
        let data = sensorkit::testdata::data_root();
        let script = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scripts/opencv_keypoints_golden.py");
        let status = std::process::Command::new("python3")
            .args([script, data.to_str().unwrap(), golden_path().to_str().unwrap()])
            .status()
            .expect("python3 runs");
        assert!(status.success(), "regenerating the golden file failed");
    }
    let Some(img) = box_crop() else { return };
    let golden: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(golden_path()).unwrap()).unwrap();
    let pairs = |key: &str| -> Vec<[f32; 2]> {
        golden[key]
            .as_array()
            .unwrap()
            .iter()
            .map(|p| [p[0].as_f64().unwrap() as f32, p[1].as_f64().unwrap() as f32])
            .collect()
    };

    // FAST: the same pixels and the same scores, exactly (integer arithmetic on both sides).
    let mut want: Vec<[i64; 3]> = golden["fast9_t20_nms"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| [p[0].as_i64().unwrap(), p[1].as_i64().unwrap(), p[2].as_i64().unwrap()])
        .collect();
    let mut got: Vec<[i64; 3]> = fast(img.view(), &FastParams::default())
        .unwrap()
        .iter()
        .map(|k| [k.x as i64, k.y as i64, k.score as i64])
        .collect();
    want.sort();
    got.sort();
    assert!(want.len() > 100, "the golden file has {} FAST keypoints", want.len());
    assert_eq!(got, want);

    // goodFeaturesToTrack: f32 sums in a different order can swap near-ties, so 95 % both ways.
    for (key, params) in [
        ("shi_tomasi_1000_0.01_10", GoodFeaturesParams::default()),
        ("harris_1000_0.01_10_k0.04", GoodFeaturesParams::harris()),
    ] {
        let want = pairs(key);
        let got: Vec<[f32; 2]> =
            good_features_to_track(img.view(), &params).unwrap().iter().map(|k| [k.x, k.y]).collect();
        let (a, b) = (share_within(&want, &got, 1.0), share_within(&got, &want, 1.0));
        println!(
            "{key}: OpenCV {} ours {}, {:.1} % / {:.1} % within 1 px",
            want.len(),
            got.len(),
            100.0 * a,
            100.0 * b
        );
        assert!(a >= 0.95 && b >= 0.95, "{key}: {a} / {b}");
    }
}

#[test]
fn refined_chessboard_corners_match_the_stored_reference() {
    let Some(dir) = dataset("opencv-samples") else { return };
    let folder = dir.join("stereo-chessboard");
    let text = std::fs::read_to_string(folder.join("corners_opencv_reference.txt")).unwrap();
    let mut by_image: Vec<(String, Vec<[f32; 2]>)> = Vec::new();
    for line in text.lines().filter(|l| !l.starts_with('#') && !l.trim().is_empty()) {
        let f: Vec<&str> = line.split_whitespace().collect();
        let p = [f[2].parse::<f32>().unwrap(), f[3].parse::<f32>().unwrap()];
        match by_image.last_mut() {
            Some((name, pts)) if name == f[0] => pts.push(p),
            _ => by_image.push((f[0].to_string(), vec![p])),
        }
    }
    // Three of the thirteen images keep the test fast.
    let mut errors = Vec::new();
    for (name, reference) in by_image.iter().step_by(4) {
        let img = read_gray_image(&folder.join(name)).unwrap();
        // Start one pixel off the rounded reference, as a detector's integer corner would be.
        let start: Vec<[f32; 2]> = reference.iter().map(|p| [p[0].round() + 1.0, p[1].round() - 1.0]).collect();
        // The reference used cornerSubPix with winSize (11, 11), i.e. a 23 × 23 window.
        let params = SubPixParams { half_window: 11, max_iterations: 30, epsilon: 0.01, ..SubPixParams::default() };
        let refined = refine_corners(img.view(), &start, &params).unwrap();
        errors
            .extend(refined.iter().zip(reference).map(|(r, p)| ((r[0] - p[0]).powi(2) + (r[1] - p[1]).powi(2)).sqrt()));
    }
    errors.sort_by(f32::total_cmp);
    let median = errors[errors.len() / 2];
    let p95 = errors[errors.len() * 95 / 100];
    println!("{} corners: median error {median:.4} px, 95th percentile {p95:.4} px", errors.len());
    // Both sides stop at a 0.01 px step, from different starts, and decode the JPEG separately
    // (±1 grey level): a hundredth of a pixel is what the same method can promise.
    assert!(median < 0.01 && p95 < 0.03, "median {median}, 95th percentile {p95}");
}
