#![allow(missing_docs)]
//! Image basics, edges and lines on 640×480 gray images, single thread, against
//! `python3 ../shared/bench-peers/bench_image_features.py --threads 1`.
//!
//! The images are the peer's own (its synthetic corridor and scikit-image's `camera` resized to
//! 640×480), exported by `python3 scripts/export_bench_images.py` into `target/bench-images/`.
//! Without them the bench falls back to a generated scene and says so.

use criterion::{criterion_group, criterion_main, Criterion};
use sensorkit::io::image_file::read_gray_image;
use sensorkit::vision::{
    canny, gaussian_blur, hough_lines, hough_segments, sobel_3x3, CannyParams, GaussianParams, GrayImage,
    HoughLinesParams, HoughSegmentsParams, Image,
};
use std::hint::black_box;
use std::path::PathBuf;

fn load(name: &str) -> Option<GrayImage> {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../target/bench-images").join(name);
    match read_gray_image(&path) {
        Ok(img) => Some(img),
        Err(e) => {
            println!("{e}: run `python3 scripts/export_bench_images.py` for the peer's images");
            None
        }
    }
}

/// A stand-in scene: blocks, a ramp and hash noise.
fn fallback() -> GrayImage {
    Image::from_fn(640, 480, |x, y| {
        let block = ((x / 40 + y / 60) % 2) as u32 * 90;
        let noise = ((x as u32).wrapping_mul(2_654_435_761) ^ (y as u32).wrapping_mul(40_503)) >> 29;
        (40 + block + (y as u32) / 8 + noise).min(255) as u8
    })
}

/// The peer's timing: the median (and minimum) of single calls after 3 warm-up calls. Under a
/// shared, loaded machine a single short call usually runs within one time slice, so this is
/// what `bench_image_features.py` reports; criterion's batch means include preemption.
fn peer_style<T>(name: &str, repeats: usize, mut f: impl FnMut() -> T) {
    for _ in 0..3 {
        black_box(f());
    }
    let mut samples: Vec<f64> = (0..repeats)
        .map(|_| {
            let t = std::time::Instant::now();
            black_box(f());
            t.elapsed().as_secs_f64() * 1e3
        })
        .collect();
    samples.sort_by(f64::total_cmp);
    println!("peer-style {name:<36} median {:>8.3} ms  (min {:.3} ms)", samples[repeats / 2], samples[0]);
}

fn peer_style_table(synthetic: &GrayImage, real: Option<&GrayImage>) {
    let n = std::env::var("PEER_STYLE_REPEATS").ok().and_then(|v| v.parse().ok()).unwrap_or(25);
    let blur = GaussianParams { sigma: 1.0, ksize: 5 };
    let lines = HoughLinesParams { threshold: 120, ..Default::default() };
    let segs = HoughSegmentsParams { threshold: 60, min_length: 30.0, max_gap: 5.0, ..Default::default() };
    for (label, img) in [("synthetic", Some(synthetic)), ("real", real)] {
        let Some(img) = img else { continue };
        let e = canny(img.view(), &CannyParams::default()).expect("canny");
        let l2 = CannyParams { l2_gradient: true, ..CannyParams::default() };
        println!("image: {label} ({} edge pixels)", e.n_edges);
        peer_style("gaussian_blur 5x5 s=1", n, || gaussian_blur(img.view(), &blur));
        peer_style("sobel dx+dy 3x3 i16", n, || sobel_3x3(img.view()));
        peer_style("canny 50/150 L1", n, || canny(img.view(), &CannyParams::default()));
        peer_style("canny 50/150 L2", n, || canny(img.view(), &l2));
        peer_style("hough_lines thr=120", n, || hough_lines(e.edges.view(), &lines));
        peer_style("hough_segments thr=60 len=30 gap=5", n, || hough_segments(e.edges.view(), &segs));
    }
}

fn edges_and_lines(c: &mut Criterion) {
    let synthetic = load("synthetic_vga.pgm").unwrap_or_else(fallback);
    let real = load("camera_vga.pgm");
    peer_style_table(&synthetic, real.as_ref());
    let blur = GaussianParams { sigma: 1.0, ksize: 5 };
    c.bench_function("gaussian_blur_5x5_s1", |b| {
        b.iter(|| black_box(gaussian_blur(black_box(synthetic.view()), &blur)))
    });
    c.bench_function("sobel_dx_dy_3x3_i16", |b| b.iter(|| black_box(sobel_3x3(black_box(synthetic.view())))));
    let l1 = CannyParams::default();
    let l2 = CannyParams { l2_gradient: true, ..CannyParams::default() };
    let edges = canny(synthetic.view(), &l1).expect("canny");
    println!("synthetic: {} edge pixels", edges.n_edges);
    c.bench_function("canny_50_150_l1_synthetic", |b| b.iter(|| black_box(canny(black_box(synthetic.view()), &l1))));
    c.bench_function("canny_50_150_l2_synthetic", |b| b.iter(|| black_box(canny(black_box(synthetic.view()), &l2))));
    if let Some(real) = &real {
        println!("real: {} edge pixels", canny(real.view(), &l1).expect("canny").n_edges);
        c.bench_function("canny_50_150_l1_real", |b| b.iter(|| black_box(canny(black_box(real.view()), &l1))));
        c.bench_function("canny_50_150_l2_real", |b| b.iter(|| black_box(canny(black_box(real.view()), &l2))));
    }
    let lines = HoughLinesParams { threshold: 120, ..Default::default() };
    println!("HoughLines: {} lines", hough_lines(edges.edges.view(), &lines).expect("hough").lines.len());
    c.bench_function("hough_lines_thr120_synthetic", |b| {
        b.iter(|| black_box(hough_lines(black_box(edges.edges.view()), &lines)))
    });
    let segs = HoughSegmentsParams { threshold: 60, min_length: 30.0, max_gap: 5.0, ..Default::default() };
    println!("HoughLinesP: {} segments", hough_segments(edges.edges.view(), &segs).expect("houghp").segments.len());
    c.bench_function("hough_lines_p_thr60_synthetic", |b| {
        b.iter(|| black_box(hough_segments(black_box(edges.edges.view()), &segs)))
    });
    if let Some(real) = &real {
        let e = canny(real.view(), &l1).expect("canny");
        c.bench_function("hough_lines_thr120_real", |b| {
            b.iter(|| black_box(hough_lines(black_box(e.edges.view()), &lines)))
        });
        c.bench_function("hough_lines_p_thr60_real", |b| {
            b.iter(|| black_box(hough_segments(black_box(e.edges.view()), &segs)))
        });
    }
}

criterion_group!(benches, edges_and_lines);
criterion_main!(benches);
