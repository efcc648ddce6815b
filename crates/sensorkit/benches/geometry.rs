//! Uncertain-geometry benches: ⊕ with covariance propagation (the dead-reckoning step).
#![allow(missing_docs)] // criterion_group! generates undocumented items

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use nalgebra::{Matrix3, Vector3};
use sensorkit::geometry::Pose2;
use sensorkit::uncertainty::UncertainPose2;

fn compose_with_covariance(c: &mut Criterion) {
    let step =
        UncertainPose2::new(Pose2::new(0.1, 0.002, 0.01), Matrix3::from_diagonal(&Vector3::new(1e-4, 1e-5, 1e-5)))
            .expect("valid step");
    c.bench_function("pose2_compose_with_covariance", |b| {
        let mut pose = UncertainPose2::certain(Pose2::identity());
        b.iter(|| {
            pose = black_box(pose).compose_unchecked(black_box(&step));
            pose
        })
    });
    c.bench_function("pose2_compose_with_covariance_checked", |b| {
        let pose = UncertainPose2::new(Pose2::new(1.0, 2.0, 0.3), Matrix3::identity() * 0.01).expect("valid pose");
        b.iter(|| black_box(&pose).compose(black_box(&step)))
    });
    c.bench_function("pose2_compose", |b| {
        let a = Pose2::new(1.0, 2.0, 0.3);
        b.iter(|| black_box(a).compose(black_box(&step.mean)))
    });
}

criterion_group!(benches, compose_with_covariance);
criterion_main!(benches);
