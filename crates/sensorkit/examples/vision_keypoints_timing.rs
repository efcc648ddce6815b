//! Per-call medians of the corner and keypoint detectors on the peer's 640×480 images: the same
//! statistic as `bench_image_features.py` (the median of single calls), which on a loaded shared
//! machine is less inflated by preemption than criterion's batched means.
//!
//! Run: `python3 crates/sensorkit/benches/peers/export_vision_images.py target/vision-bench &&
//! cargo run --release -p sensorkit --example vision_keypoints_timing`

use sensorkit::io::image_file::read_gray_image;
use sensorkit::vision::{
    corner_response, fast, good_features_to_track, orb, sift, CornerMeasure, CornerResponseParams, FastParams,
    GoodFeaturesParams, OrbParams, SiftParams,
};
use std::time::Instant;

/// A labelled workload: name, repeats, and the call (returning its keypoint count).
type Row<'a> = (&'static str, usize, Box<dyn Fn() -> usize + 'a>);

fn median_ms(repeats: usize, mut f: impl FnMut() -> usize) -> (f64, f64, usize) {
    let mut times = Vec::with_capacity(repeats);
    let mut n = f();
    for _ in 0..repeats {
        let start = Instant::now();
        n = f();
        times.push(start.elapsed().as_secs_f64() * 1e3);
    }
    times.sort_by(f64::total_cmp);
    (times[repeats / 2], times[0], n)
}

fn main() {
    let dir = std::env::var("SENSORKIT_VISION_BENCH_DIR").unwrap_or_else(|_| "target/vision-bench".into());
    for name in ["synthetic-corridor", "skimage-camera-resized"] {
        let Ok(img) = read_gray_image(std::path::Path::new(&format!("{dir}/{name}.pgm"))) else {
            eprintln!("{dir}/{name}.pgm missing: run benches/peers/export_vision_images.py");
            continue;
        };
        let v = img.view();
        println!("image: {name}");
        let harris = CornerResponseParams { measure: CornerMeasure::Harris { k: 0.04 }, ..Default::default() };
        let rows: Vec<Row<'_>> = vec![
            ("cornerHarris block 3 k 0.04", 25, Box::new(|| corner_response(v, &harris).map_or(0, |r| r.width()))),
            (
                "cornerMinEigenVal block 3",
                25,
                Box::new(|| corner_response(v, &CornerResponseParams::default()).map_or(0, |r| r.width())),
            ),
            (
                "goodFeaturesToTrack 1000 0.01 10",
                25,
                Box::new(|| good_features_to_track(v, &GoodFeaturesParams::default()).map_or(0, |k| k.len())),
            ),
            (
                "goodFeaturesToTrack Harris",
                25,
                Box::new(|| good_features_to_track(v, &GoodFeaturesParams::harris()).map_or(0, |k| k.len())),
            ),
            ("FAST-9 t 20 nonmax", 25, Box::new(|| fast(v, &FastParams::default()).map_or(0, |k| k.len()))),
            (
                "FAST-9 t 20 no-nonmax",
                25,
                Box::new(|| {
                    fast(v, &FastParams { nonmax_suppression: false, ..FastParams::default() }).map_or(0, |k| k.len())
                }),
            ),
            (
                "ORB 500 detect+describe",
                15,
                Box::new(|| orb(v, &OrbParams::default()).map_or(0, |f| f.keypoints.len())),
            ),
            ("SIFT detect+describe", 5, Box::new(|| sift(v, &SiftParams::default()).map_or(0, |f| f.keypoints.len()))),
        ];
        for (label, repeats, f) in rows {
            let (med, min, n) = median_ms(repeats, f);
            println!("  {label:<36} -> {n:>5}: median {med:8.3} ms (min {min:.3} ms)");
        }
    }
}
