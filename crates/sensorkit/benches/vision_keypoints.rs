//! Corner and keypoint detectors on 640×480 gray images, single thread, beside
//! `python3 ../shared/bench-peers/bench_image_features.py --threads 1`.
//!
//! The images are the peer's own (the synthetic corridor and the resized scikit-image camera),
//! exported by `benches/peers/export_vision_images.py` into `$SENSORKIT_VISION_BENCH_DIR`
//! (default `target/vision-bench`). Without them the bench falls back to `camera.png` of the
//! shared data, cropped/tiled to 640×480, and says so.
//!
//! Run: `cargo bench -p sensorkit --bench vision_keypoints -- --warm-up-time 1 --measurement-time 3`

#![allow(missing_docs)] // criterion_group! generates undocumented functions.

use criterion::{criterion_group, criterion_main, Criterion};
use sensorkit::io::image_file::read_gray_image;
use sensorkit::vision::{
    corner_response, fast, good_features_to_track, orb, sift, CornerMeasure, CornerResponseParams, FastParams,
    GoodFeaturesParams, GrayImage, OrbParams, SiftParams,
};
use std::hint::black_box;
use std::path::PathBuf;

fn images() -> Vec<(String, GrayImage)> {
    let dir = std::env::var_os("SENSORKIT_VISION_BENCH_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../target/vision-bench")));
    let mut out = Vec::new();
    for name in ["synthetic-corridor", "skimage-camera-resized"] {
        if let Ok(img) = read_gray_image(&dir.join(format!("{name}.pgm"))) {
            out.push((name.to_string(), img));
        }
    }
    if out.is_empty() {
        eprintln!(
            "peer images not found in {} (run benches/peers/export_vision_images.py); using camera.png",
            dir.display()
        );
        let cam = sensorkit::testdata::data_root().join("skimage-images/camera.png");
        if let Ok(img) = read_gray_image(&cam) {
            let tiled = GrayImage::from_fn(640, 480, |x, y| img.get(x % img.width(), y % img.height()).unwrap_or(0));
            out.push(("camera-tiled".into(), tiled));
        }
    }
    out
}

fn bench(c: &mut Criterion) {
    for (name, img) in images() {
        let v = img.view();
        let harris = CornerResponseParams { measure: CornerMeasure::Harris { k: 0.04 }, ..Default::default() };
        c.bench_function(&format!("{name}/cornerHarris block 3 k 0.04"), |b| {
            b.iter(|| corner_response(black_box(v), &harris).unwrap())
        });
        c.bench_function(&format!("{name}/cornerMinEigenVal block 3"), |b| {
            b.iter(|| corner_response(black_box(v), &CornerResponseParams::default()).unwrap())
        });
        let st = GoodFeaturesParams::default();
        let n = good_features_to_track(v, &st).map(|k| k.len()).unwrap_or(0);
        c.bench_function(&format!("{name}/goodFeaturesToTrack max 1000 q 0.01 d 10 -> {n}"), |b| {
            b.iter(|| good_features_to_track(black_box(v), &st).unwrap())
        });
        let gh = GoodFeaturesParams::harris();
        let n = good_features_to_track(v, &gh).map(|k| k.len()).unwrap_or(0);
        c.bench_function(&format!("{name}/goodFeaturesToTrack Harris -> {n}"), |b| {
            b.iter(|| good_features_to_track(black_box(v), &gh).unwrap())
        });
        let fp = FastParams::default();
        let n = fast(v, &fp).map(|k| k.len()).unwrap_or(0);
        c.bench_function(&format!("{name}/FAST-9 t 20 nonmax -> {n}"), |b| b.iter(|| fast(black_box(v), &fp).unwrap()));
        let fnn = FastParams { nonmax_suppression: false, ..fp };
        let n = fast(v, &fnn).map(|k| k.len()).unwrap_or(0);
        c.bench_function(&format!("{name}/FAST-9 t 20 no-nonmax -> {n}"), |b| {
            b.iter(|| fast(black_box(v), &fnn).unwrap())
        });
        let n = orb(v, &OrbParams::default()).map(|f| f.keypoints.len()).unwrap_or(0);
        c.bench_function(&format!("{name}/ORB 500 detect+describe -> {n}"), |b| {
            b.iter(|| orb(black_box(v), &OrbParams::default()).unwrap())
        });
        let n = sift(v, &SiftParams::default()).map(|f| f.keypoints.len()).unwrap_or(0);
        let mut slow = c.benchmark_group(format!("{name}/SIFT"));
        slow.sample_size(10);
        slow.bench_function(format!("detect+describe -> {n}"), |b| {
            b.iter(|| sift(black_box(v), &SiftParams::default()).unwrap())
        });
        slow.finish();
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
