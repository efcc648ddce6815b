//! Dense stereo on a 640×480 random-dot pair with 64 disparities, single thread, as the peer
//! `bench-peers/bench_stereo.py --threads 1` (StereoBM block 15; StereoSGBM 5 paths and HH).
//!
//! The pair: a seeded, lightly smoothed random texture shifted by a piecewise-constant
//! disparity of 12…40 px (background, a floor ramp by rows, two boxes), with noise σ = 2.
#![allow(missing_docs)] // criterion_group! generates undocumented items

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use sensorkit::vision::stereo::{block_matching, semi_global_matching, BlockMatchingParams, SgmParams, SgmPaths};

#[path = "workloads/stereo_pair.rs"]
mod stereo_pair;
use stereo_pair::pair;

fn stereo(c: &mut Criterion) {
    let (l, r) = pair();
    let mut group = c.benchmark_group("stereo_640x480_64");
    group.sample_size(10);
    let bm = BlockMatchingParams { max_disparity: 64, block_size: 15, ..Default::default() };
    group.bench_function("bm_sad_15", |b| b.iter(|| block_matching(black_box(l.view()), r.view(), &bm).unwrap()));
    // StereoBM's own defaults have no left-right check (disp12MaxDiff = -1): the same work.
    let bm_plain = BlockMatchingParams { left_right_max_diff: None, ..bm };
    group.bench_function("bm_sad_15_no_left_right_check", |b| {
        b.iter(|| block_matching(black_box(l.view()), r.view(), &bm_plain).unwrap())
    });
    let sgm5 = SgmParams { max_disparity: 64, paths: SgmPaths::Five, ..Default::default() };
    group.bench_function("sgm_5_paths", |b| {
        b.iter(|| semi_global_matching(black_box(l.view()), r.view(), &sgm5).unwrap())
    });
    let sgm8 = SgmParams { paths: SgmPaths::Eight, ..sgm5 };
    group.bench_function("sgm_8_paths", |b| {
        b.iter(|| semi_global_matching(black_box(l.view()), r.view(), &sgm8).unwrap())
    });
    group.finish();
}

criterion_group!(benches, stereo);
criterion_main!(benches);
