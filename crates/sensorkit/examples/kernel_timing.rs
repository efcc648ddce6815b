//! Per-call medians (and minima) of the kernels compared with their peers in
//! `docs/benchmarks/speed.md`: the statistic of the peers' scripts (the median of single
//! calls after warm-up), which a loaded shared machine inflates far less than batched means.
//!
//! Run: `python3 crates/sensorkit/benches/peers/export_vision_images.py target/vision-bench &&
//! cargo run --release -p sensorkit --example kernel_timing -- [sonar] [fast] [orb] [sift] [canny] [hough] [stereo]`
//! (no argument: all).

use sensorkit::io::image_file::read_gray_image;
use sensorkit::robust::{HoughAccumulator, HoughAxis, HoughPeakParams};
use sensorkit::sonar::{LineArcVote, PointArcVote};
use sensorkit::vision::stereo::{block_matching, semi_global_matching, BlockMatchingParams, SgmParams, SgmPaths};
use sensorkit::vision::Keypoint;
use sensorkit::vision::{
    canny, fast, hough_lines, hough_segments, orb, sift, sift_with, CannyParams, FastParams, GrayImage,
    HoughLinesParams, HoughSegmentsParams, OrbParams, SiftParams, SiftWorkspace,
};
use std::collections::hash_map::DefaultHasher;
use std::hash::{Hash, Hasher};
use std::hint::black_box;
use std::time::Instant;

#[path = "../benches/workloads/sonar_arcs.rs"]
mod sonar_arcs;
#[path = "../benches/workloads/stereo_pair.rs"]
mod stereo_pair;

/// A digest of the output, printed beside the times so that two builds can be checked to give
/// identical results.
fn digest<T: Hash + ?Sized>(v: &T) -> usize {
    let mut h = DefaultHasher::new();
    v.hash(&mut h);
    h.finish() as usize
}

/// The bits of keypoints (position, score, size, angle, octave).
fn kp_bits(kps: &[Keypoint]) -> Vec<u32> {
    kps.iter()
        .flat_map(|k| [k.x, k.y, k.score, k.size, k.angle].map(f32::to_bits).into_iter().chain([k.octave as u32]))
        .collect()
}

/// CPU time of this thread (ns) from `/proc/thread-self/schedstat` (Linux), when readable.
fn thread_cpu_ns() -> Option<u64> {
    std::fs::read_to_string("/proc/thread-self/schedstat").ok()?.split_whitespace().next()?.parse().ok()
}

/// Median and minimum (ms) of `repeats` single calls after two warm-up calls, and the CPU time
/// per call; `d` gives the digest of the first call's output (outside the timed calls).
fn time_ms<T>(label: &str, repeats: usize, mut f: impl FnMut() -> T, d: impl Fn(&T) -> usize) {
    let n = d(&f());
    black_box(f());
    let mut times = Vec::with_capacity(repeats);
    let cpu0 = thread_cpu_ns();
    for _ in 0..repeats {
        let start = Instant::now();
        black_box(f());
        times.push(start.elapsed().as_secs_f64() * 1e3);
    }
    if let (Some(a), Some(b)) = (cpu0, thread_cpu_ns()) {
        println!("  {label:<40}    CPU {:9.4} ms per call", (b - a) as f64 * 1e-6 / repeats as f64);
    }
    times.sort_by(f64::total_cmp);
    println!("  {label:<40} -> {n:016x}: median {:9.4} ms (min {:.4} ms)", times[repeats / 2], times[0]);
}

fn sonar() -> Option<()> {
    println!("sonar (14 880 arc samples)");
    let arcs = sonar_arcs::workload();
    let step = 1f64.to_radians();
    let pa = (HoughAxis::linear(-6.0, 6.0, 240).ok()?, HoughAxis::linear(-6.0, 6.0, 240).ok()?);
    let la = (HoughAxis::linear(0.0, 24.0, 1200).ok()?, HoughAxis::angle(360).ok()?);
    let mut points = HoughAccumulator::new(pa.0, pa.1);
    let mut lines = HoughAccumulator::new(la.0, la.1);
    time_ms(
        "vote points 240x240",
        2001,
        || {
            points.reset(pa.0, pa.1);
            points.vote_all(black_box(&arcs), &PointArcVote { arc_step: step });
            points.votes().len()
        },
        |n| *n,
    );
    let cells = |a: &HoughAccumulator| a.votes().iter().filter(|&&v| v > 0.0).count();
    println!("  voted cells: points {}, lines {}", cells(&points), cells(&lines));
    time_ms(
        "vote lines 1200x360",
        2001,
        || {
            lines.reset(la.0, la.1);
            lines.vote_all(black_box(&arcs), &LineArcVote { arc_step: step });
            lines.votes().len()
        },
        |n| *n,
    );
    println!("  voted cells: points {}, lines {}", cells(&points), cells(&lines));
    let peak_params = HoughPeakParams { min_votes: 15.0, suppression_radius: [2, 2], max_peaks: usize::MAX };
    time_ms("peaks points 240x240", 2001, || points.peaks(black_box(&peak_params)), |p| p.len());
    time_ms("peaks lines 1200x360", 2001, || lines.peaks(black_box(&peak_params)), |p| p.len());
    // The digests outside the timed calls (hashing a 3.4 MB grid takes longer than the vote).
    let bits = |a: &HoughAccumulator| digest(&a.votes().iter().map(|v| v.to_bits()).collect::<Vec<_>>());
    println!("  digests: points {:016x}, lines {:016x}", bits(&points), bits(&lines));
    Some(())
}

/// The digest of a disparity map's bits.
fn disp_digest(d: &sensorkit::Result<sensorkit::vision::stereo::DisparityMap>) -> usize {
    d.as_ref().map_or(0, |d| digest(&d.disparity.as_slice().iter().map(|v| v.to_bits()).collect::<Vec<_>>()))
}

fn stereo() {
    // The peer's own pair when `benches/peers/opencv_stereo_cpu_time.py` has written it.
    let dir = std::env::var("SENSORKIT_VISION_BENCH_DIR").unwrap_or_else(|_| "target/vision-bench".into());
    let read = |side: &str| read_gray_image(std::path::Path::new(&format!("{dir}/stereo-{side}.pgm"))).ok();
    let (l, r) = match (read("left"), read("right")) {
        (Some(l), Some(r)) => {
            println!("stereo 640x480, 64 disparities: the peer's pair from {dir}");
            (l, r)
        }
        _ => {
            println!("stereo 640x480, 64 disparities: the bench's pair");
            stereo_pair::pair()
        }
    };
    let bm = BlockMatchingParams { max_disparity: 64, block_size: 15, ..Default::default() };
    time_ms("BM SAD block 15", 21, || block_matching(l.view(), r.view(), &bm), disp_digest);
    // StereoBM's defaults (the peer's settings) have no left-right check: the same work.
    let bm_plain = BlockMatchingParams { left_right_max_diff: None, ..bm };
    time_ms("BM SAD block 15, no left-right check", 21, || block_matching(l.view(), r.view(), &bm_plain), disp_digest);
    let sgm5 = SgmParams { max_disparity: 64, paths: SgmPaths::Five, ..Default::default() };
    time_ms("SGM 5 paths", 11, || semi_global_matching(l.view(), r.view(), &sgm5), disp_digest);
    let sgm8 = SgmParams { paths: SgmPaths::Eight, ..sgm5 };
    time_ms("SGM 8 paths", 7, || semi_global_matching(l.view(), r.view(), &sgm8), disp_digest);
}

fn images() -> Vec<(&'static str, GrayImage)> {
    let dir = std::env::var("SENSORKIT_VISION_BENCH_DIR").unwrap_or_else(|_| "target/vision-bench".into());
    let mut out = Vec::new();
    for name in ["synthetic-corridor", "skimage-camera-resized"] {
        match read_gray_image(std::path::Path::new(&format!("{dir}/{name}.pgm"))) {
            Ok(img) => out.push((name, img)),
            Err(_) => eprintln!("{dir}/{name}.pgm missing: run benches/peers/export_vision_images.py"),
        }
    }
    out
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let on = |k: &str| args.is_empty() || args.iter().any(|a| a == k);
    if on("sonar") {
        sonar();
    }
    for (name, img) in images() {
        let v = img.view();
        println!("image: {name}");
        if on("fast") {
            time_ms(
                "FAST-9 t 20 nonmax",
                51,
                || fast(v, &FastParams::default()),
                |k| k.as_ref().map_or(0, |k| digest(&kp_bits(k))),
            );
            let no = FastParams { nonmax_suppression: false, ..FastParams::default() };
            time_ms("FAST-9 t 20 no-nonmax", 51, || fast(v, &no), |k| k.as_ref().map_or(0, |k| digest(&kp_bits(k))));
        }
        if on("orb") {
            time_ms(
                "ORB 500 detect+describe",
                21,
                || orb(v, &OrbParams::default()),
                |f| f.as_ref().map_or(0, |f| digest(&(kp_bits(&f.keypoints), &f.descriptors))),
            );
        }
        if on("sift") {
            let sift_digest = |f: &sensorkit::Result<sensorkit::vision::SiftFeatures>| {
                f.as_ref().map_or(0, |f| {
                    let d: Vec<u32> = f.descriptors.iter().flatten().map(|v| v.to_bits()).collect();
                    digest(&(kp_bits(&f.keypoints), d))
                })
            };
            time_ms("SIFT detect+describe", 7, || sift(v, &SiftParams::default()), sift_digest);
            let mut workspace = SiftWorkspace::default();
            time_ms(
                "SIFT detect+describe, kept workspace",
                7,
                || sift_with(v, &SiftParams::default(), &mut workspace),
                sift_digest,
            );
        }
        if on("canny") {
            let l2 = CannyParams { l2_gradient: true, ..CannyParams::default() };
            time_ms(
                "Canny 50/150 L1",
                51,
                || canny(v, &CannyParams::default()),
                |e| e.as_ref().map_or(0, |e| digest(e.edges.as_slice())),
            );
            time_ms("Canny 50/150 L2", 51, || canny(v, &l2), |e| e.as_ref().map_or(0, |e| digest(e.edges.as_slice())));
        }
        if on("hough") {
            // On Canny 50/150's edges, which are OpenCV's pixel for pixel (the peer's input).
            let Ok(e) = canny(v, &CannyParams::default()) else { continue };
            let lines = HoughLinesParams { threshold: 120, ..Default::default() };
            time_ms(
                "HoughLines rho 1 theta 1deg thr 120",
                51,
                || hough_lines(e.edges.view(), &lines),
                |r| {
                    r.as_ref().map_or(0, |r| {
                        let votes: Vec<u32> = (0..r.numangle).flat_map(|n| r.vote_row(n).to_vec()).collect();
                        digest(&(
                            votes,
                            r.lines.iter().map(|l| (l.rho.to_bits(), l.theta.to_bits(), l.votes)).collect::<Vec<_>>(),
                        ))
                    })
                },
            );
            let segs = HoughSegmentsParams { threshold: 60, min_length: 30.0, max_gap: 5.0, ..Default::default() };
            time_ms(
                "HoughLinesP thr 60 len 30 gap 5",
                51,
                || hough_segments(e.edges.view(), &segs),
                |r| r.as_ref().map_or(0, |r| digest(&format!("{:?}", r.segments))),
            );
        }
    }
    if on("stereo") {
        stereo();
    }
}
