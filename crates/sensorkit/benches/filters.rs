#![allow(missing_docs)]
#![allow(clippy::unwrap_used)] // benchmark set-up on fixed inputs
//! Filter steps, the same workloads as `bench-peers/bench_kalman.py`:
//! a 4-state / 2-measurement constant-velocity KF, and map-based localization of a pose with
//! an odometry prediction and one range-bearing update of a known landmark (EKF and UKF).

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use nalgebra::{Matrix2, Matrix2x4, Matrix3, Matrix4, Vector2, Vector3, Vector4};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use sensorkit::filters::{
    ekf_predict, ekf_update, kf_predict, kf_update, ukf_predict, ukf_update, MeasurementModel, UpdateParams,
};
use sensorkit::geometry::{Point2, Pose2};
use sensorkit::localization::measurements::RangeBearing;
use sensorkit::localization::motion::{OdometryMotion, OdometryStep};
use sensorkit::uncertainty::unscented::UnscentedParams;
use sensorkit::uncertainty::Gaussian;

fn kf(c: &mut Criterion) {
    let dt = 0.1;
    #[rustfmt::skip]
    let f = Matrix4::new(1.0, 0.0, dt, 0.0, 0.0, 1.0, 0.0, dt, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0);
    let h = Matrix2x4::new(1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0);
    let q = Matrix4::identity() * 1e-3;
    let r = Matrix2::identity() * 0.05;
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    let n = Normal::new(0.0, 0.2).unwrap();
    let zs: Vec<Vector2<f64>> = (0..2000).map(|_| Vector2::new(n.sample(&mut rng), n.sample(&mut rng))).collect();
    let mut state = Gaussian { mean: Vector4::zeros(), cov: Matrix4::identity() * 10.0 };
    let mut k = 0;
    let params = UpdateParams::default();
    c.bench_function("kf cv dim_x=4 dim_z=2 predict+update", |b| {
        b.iter(|| {
            let pred = kf_predict(&state, &f, &q).unwrap();
            state = kf_update(&pred, &zs[k % zs.len()], &h, &Vector2::zeros(), &r, &params).unwrap().state;
            k += 1;
            black_box(&state);
        })
    });
}

fn localization_workload() -> (OdometryStep, RangeBearing, Vec<Vector2<f64>>) {
    let u = Pose2::new(0.1, 0.0, 0.02);
    let q = Matrix3::from_diagonal(&Vector3::new(0.01f64.powi(2), 0.005f64.powi(2), 0.5f64.to_radians().powi(2)));
    let model = RangeBearing {
        landmark: Point2::new(4.0, 3.0),
        noise: Matrix2::new(0.02f64.powi(2), 0.0, 0.0, 1.0f64.to_radians().powi(2)),
    };
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    let (nr, nb) = (Normal::new(0.0, 0.02).unwrap(), Normal::new(0.0, 1.0f64.to_radians()).unwrap());
    let mut truth = Pose2::identity();
    let zs = (0..2000)
        .map(|_| {
            truth = truth.compose(&u);
            let z = model.predict(&truth.to_vector());
            Vector2::new(z[0] + nr.sample(&mut rng), sensorkit::angle::wrap_angle(z[1] + nb.sample(&mut rng)))
        })
        .collect();
    (OdometryStep { delta: u, cov: q }, model, zs)
}

fn ekf(c: &mut Criterion) {
    let (step, model, zs) = localization_workload();
    let start = Gaussian { mean: Vector3::zeros(), cov: Matrix3::identity() * 1e-4 };
    let params = UpdateParams::default();
    let (mut state, mut k) = (start, 0);
    c.bench_function("ekf localization odometry predict + 1 range-bearing update", |b| {
        b.iter(|| {
            if k % zs.len() == 0 {
                state = start;
            }
            let pred = ekf_predict(&state, &OdometryMotion, &step).unwrap();
            state = ekf_update(&pred, &zs[k % zs.len()], &model, &params).unwrap().state;
            k += 1;
            black_box(&state);
        })
    });
    let ut = UnscentedParams::default();
    let (mut state, mut k) = (start, 0);
    c.bench_function("ukf localization odometry predict + 1 range-bearing update", |b| {
        b.iter(|| {
            if k % zs.len() == 0 {
                state = start;
            }
            let pred = ukf_predict(&state, &OdometryMotion, &step, &ut).unwrap();
            state = ukf_update(&pred, &zs[k % zs.len()], &model, &params, &ut).unwrap().state;
            k += 1;
            black_box(&state);
        })
    });
}

criterion_group!(benches, kf, ekf);
criterion_main!(benches);
