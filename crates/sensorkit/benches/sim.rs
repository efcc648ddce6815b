#![allow(missing_docs)]
//! The simulator: robot steps per second, and ray casting against a world (what a simulated
//! laser costs per beam).

use criterion::{black_box, criterion_group, criterion_main, Criterion, Throughput};
use nalgebra::Vector2;
use sensorkit::geometry::Point2;
use sensorkit::sim::{office, simulate, RobotSimParams, SimParams};

fn bench_simulate(c: &mut Criterion) {
    let sc = office();
    // 1000 steps at 10 Hz: truth, encoders with slip, odometry with covariance, pure pursuit.
    let params = SimParams { robot: RobotSimParams::default(), duration: Some(100.0), ..SimParams::default() };
    let mut g = c.benchmark_group("sim");
    g.throughput(Throughput::Elements(1000));
    g.bench_function("office_1000_steps", |b| b.iter(|| simulate(black_box(&sc), 42, &params).map(|l| l.len())));
    g.finish();

    let world = sc.world.clone();
    let origin = Point2::new(1.5, 6.0);
    let dirs: Vec<Vector2<f64>> = (0..360)
        .map(|i| {
            let a = (i as f64).to_radians();
            Vector2::new(a.cos(), a.sin())
        })
        .collect();
    let mut g = c.benchmark_group("sim");
    g.throughput(Throughput::Elements(360));
    g.bench_function("office_raycast_360_beams", |b| {
        b.iter(|| dirs.iter().filter_map(|d| world.raycast(black_box(&origin), d, 30.0)).map(|h| h.range).sum::<f64>())
    });
    g.finish();
}

criterion_group!(benches, bench_simulate);
criterion_main!(benches);
