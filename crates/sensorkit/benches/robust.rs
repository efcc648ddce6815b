#![allow(missing_docs)]
//! RANSAC planes and voxel grid on the 307 200-point Kinect-like cloud of the peer benchmarks
//! (`bench_pointcloud_ransac.py`, `run_pcl_plane.sh`): 1 cm threshold, 3-point samples.

use criterion::{criterion_group, criterion_main, Criterion};
use sensorkit::cloud::{synthetic_room_cloud, voxel_downsample, CloudPlaneEstimator};
use sensorkit::robust::{ransac, RansacParams};
use std::hint::black_box;
use std::time::Duration;

fn planes(c: &mut Criterion) {
    let room = synthetic_room_cloud(0);
    let points = room.cloud.points.clone();
    let fixed = RansacParams { threshold: 0.01, max_trials: 1000, adaptive: false, seed: 0, ..Default::default() };
    let adaptive =
        RansacParams { threshold: 0.01, max_trials: 1000, adaptive: true, confidence: 0.99, ..Default::default() };
    for (name, params) in [("ransac_plane_1000_hypotheses", &fixed), ("ransac_plane_adaptive_p0.99", &adaptive)] {
        let r = ransac(&points, &CloudPlaneEstimator, params).expect("plane");
        println!("{name}: {} trials, {} inliers", r.trials, r.inliers.len());
        c.bench_function(name, |b| b.iter(|| black_box(ransac(black_box(&points), &CloudPlaneEstimator, params))));
    }
    println!("voxel 2 cm: {} points", voxel_downsample(&points, 0.02).expect("leaf").len());
    c.bench_function("voxel_grid_2cm", |b| b.iter(|| black_box(voxel_downsample(black_box(&points), 0.02))));
    if thread_cpu_time().is_some() {
        c.bench_function("voxel_grid_2cm_cpu", |b| {
            b.iter_custom(|iters| {
                let t0 = thread_cpu_time().unwrap_or_default();
                for _ in 0..iters {
                    black_box(voxel_downsample(black_box(&points), 0.02)).ok();
                }
                thread_cpu_time().unwrap_or_default().saturating_sub(t0)
            })
        });
    }
}

/// The calling thread's CPU time (its run time in `/proc/thread-self/schedstat`), when the
/// system has it: on a loaded machine wall time is mostly waiting for a core. It advances at
/// scheduler ticks, so run the `…_cpu` benchmark with long samples (`--measurement-time 10`).
fn thread_cpu_time() -> Option<Duration> {
    let text = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    Some(Duration::from_nanos(text.split_whitespace().next()?.parse().ok()?))
}

criterion_group!(benches, planes);
criterion_main!(benches);
