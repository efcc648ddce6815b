//! Dense stereo on a 640×480 random-dot pair with 64 disparities, single thread, as the peer
//! `bench-peers/bench_stereo.py --threads 1` (StereoBM block 15; StereoSGBM 5 paths and HH).
//!
//! The pair: a seeded, lightly smoothed random texture shifted by a piecewise-constant
//! disparity of 12…40 px (background, a floor ramp by rows, two boxes), with noise σ = 2.
#![allow(missing_docs)] // criterion_group! generates undocumented items

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use rand::{Rng, SeedableRng};
use rand_distr::{Distribution, Normal};
use sensorkit::vision::stereo::{block_matching, semi_global_matching, BlockMatchingParams, SgmParams, SgmPaths};
use sensorkit::vision::Image;

fn pair() -> (Image<u8>, Image<u8>) {
    let (w, h, pad) = (640usize, 480usize, 48usize);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(0);
    let tw = w + pad + 2;
    let raw: Vec<f32> = (0..tw * h).map(|_| rng.random::<u8>() as f32).collect();
    let tex = |x: usize, y: usize| 0.25 * raw[y * tw + x] + 0.5 * raw[y * tw + x + 1] + 0.25 * raw[y * tw + x + 2];
    let disp = |x: usize, y: usize| -> usize {
        if (100..250).contains(&y) && (80..260).contains(&x) {
            30
        } else if (180..330).contains(&y) && (380..560).contains(&x) {
            40
        } else if y as f64 > 0.55 * h as f64 {
            12 + ((y as f64 - 0.55 * h as f64) / (0.45 * h as f64) * 28.0) as usize
        } else {
            12
        }
    };
    let noise = Normal::new(0.0f32, 2.0).unwrap();
    let mut n = |v: f32| (v + noise.sample(&mut rng)).clamp(0.0, 255.0) as u8;
    let left = Image::from_fn(w, h, |x, y| n(tex(x + pad - disp(x, y), y)));
    let right = Image::from_fn(w, h, |x, y| n(tex(x + pad, y)));
    (left, right)
}

fn stereo(c: &mut Criterion) {
    let (l, r) = pair();
    let mut group = c.benchmark_group("stereo_640x480_64");
    group.sample_size(10);
    let bm = BlockMatchingParams { max_disparity: 64, block_size: 15, ..Default::default() };
    group.bench_function("bm_sad_15", |b| b.iter(|| block_matching(black_box(l.view()), r.view(), &bm).unwrap()));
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
