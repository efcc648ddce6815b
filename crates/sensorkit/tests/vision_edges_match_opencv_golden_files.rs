//! Canny, HoughLines and HoughLinesP against OpenCV's outputs on a 160×120 crop of
//! `building.jpg`, stored in `tests/data/` by `scripts/make_vision_edges_golden.py`.
//! `SENSORKIT_REGEN_GOLDEN=1` runs that script first (it needs Python with opencv-python-headless).

use sensorkit::io::image_file::read_gray_image;
use sensorkit::vision::{canny, hough_lines, hough_segments, CannyParams, HoughLinesParams, HoughSegmentsParams};
use std::path::{Path, PathBuf};

fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data").join(name)
}

fn regenerate_if_asked() {
    if std::env::var("SENSORKIT_REGEN_GOLDEN").is_ok_and(|v| v == "1") {
        let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scripts/make_vision_edges_golden.py");
        let status = std::process::Command::new("python3")
            .arg(&script)
            .arg(sensorkit::testdata::data_root())
            .status()
            .expect("python3");
        assert!(status.success(), "{} failed", script.display());
    }
}

#[test]
fn canny_is_opencvs_pixel_for_pixel_on_the_golden_crop() {
    regenerate_if_asked();
    let img = read_gray_image(&data("building_crop.png")).unwrap();
    for (l2, file) in [(false, "building_crop_canny_l1.png"), (true, "building_crop_canny_l2.png")] {
        let want = read_gray_image(&data(file)).unwrap();
        let got = canny(img.view(), &CannyParams { l2_gradient: l2, ..Default::default() }).unwrap();
        let differ = got.edges.as_slice().iter().zip(want.as_slice()).filter(|(a, b)| a != b).count();
        let n_edges = want.as_slice().iter().filter(|&&v| v != 0).count();
        println!("L2 {l2}: {differ} of {} pixels differ ({n_edges} OpenCV edge pixels)", want.as_slice().len());
        assert!(n_edges > 500, "the golden crop has edges");
        assert_eq!(differ, 0);
    }
}

#[test]
fn hough_lines_and_segments_are_opencvs_on_the_golden_crop() {
    regenerate_if_asked();
    let img = read_gray_image(&data("building_crop.png")).unwrap();
    let edges = canny(img.view(), &CannyParams::default()).unwrap();
    let golden: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(data("building_crop_hough.json")).unwrap()).unwrap();
    let want_lines = golden["lines"].as_array().unwrap();
    let got = hough_lines(edges.edges.view(), &HoughLinesParams { threshold: 40, ..Default::default() }).unwrap();
    assert!(want_lines.len() > 10);
    assert_eq!(got.lines.len(), want_lines.len());
    for (g, w) in got.lines.iter().zip(want_lines) {
        let w: Vec<f64> = w.as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
        assert!((g.rho - w[0]).abs() < 1e-4 && (g.theta - w[1]).abs() < 1e-6, "{g:?} vs {w:?}");
        assert_eq!(f64::from(g.votes), w[2]);
    }
    let want_segs = golden["segments"].as_array().unwrap();
    let params = HoughSegmentsParams { threshold: 30, min_length: 20.0, max_gap: 4.0, ..Default::default() };
    let got = hough_segments(edges.edges.view(), &params).unwrap();
    assert!(!want_segs.is_empty());
    assert_eq!(got.segments.len(), want_segs.len());
    for (g, w) in got.segments.iter().zip(want_segs) {
        let w: Vec<i64> = w.as_array().unwrap().iter().map(|v| v.as_i64().unwrap()).collect();
        assert_eq!([g.start[0], g.start[1], g.end[0], g.end[1]].map(i64::from).to_vec(), w);
    }
}
