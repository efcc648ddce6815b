#![allow(missing_docs)] // criterion_group! generates undocumented items
//! EKF-SLAM benchmarks: one step (1 predict + 10 observation updates of known landmarks) at
//! N = 50, 200, 800 landmarks, and JCBB with 10 observations against 200 landmarks.
//!
//! The state is a mature map: N landmarks initialized from several poses, so that P is full
//! (every landmark correlated with the robot and with every other landmark), as in the peers'
//! benchmark (`bench_ekf_slam.py`, `run_mrpt_ekf_slam.sh`).

use criterion::{black_box, criterion_group, criterion_main, BenchmarkId, Criterion};
use nalgebra::{Matrix2, Matrix3, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use sensorkit::geometry::Pose2;
use sensorkit::slam::{
    individual_compatibility, jcbb, slam_step, update::linearize_landmark, Association, JcbbParams, SlamObservation,
    SlamParams, SlamState, StepMotion,
};
use std::time::Duration;

fn r() -> Matrix2<f64> {
    Matrix2::new(0.05f64.powi(2), 0.0, 0.0, 1f64.to_radians().powi(2))
}

fn q() -> Matrix3<f64> {
    Matrix3::from_diagonal(&Vector3::new(0.02f64.powi(2), 0.01f64.powi(2), 1f64.to_radians().powi(2)))
}

/// A map of `n` landmarks within 20 m, added while the robot moves (so P is full).
fn mature_map(n: usize, seed: u64) -> SlamState {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut s = SlamState::new(&Pose2::identity(), &(Matrix3::identity() * 1e-4), n).unwrap();
    for k in 0..n {
        if k % 10 == 0 {
            s.predict(&Pose2::new(0.1, 0.0, 0.01), &q(), false).unwrap();
        }
        let z = SlamObservation::point(rng.random_range(1.0..20.0), rng.random_range(-3.1..3.1), r(), Some(k as u64));
        s.add_landmark(&z, true, true).unwrap();
    }
    s
}

/// Observations of landmarks `ids` near their predictions (with known ids).
fn observations(s: &SlamState, ids: &[usize], rng: &mut ChaCha8Rng) -> Vec<SlamObservation> {
    ids.iter()
        .map(|&k| {
            let p = linearize_landmark(s, k, false).unwrap().predicted;
            SlamObservation::point(
                p[0] + rng.random_range(-0.03..0.03),
                p[1] + rng.random_range(-0.01..0.01),
                r(),
                Some(s.landmarks[k].id),
            )
        })
        .collect()
}

/// The calling thread's CPU time (its run time in `/proc/thread-self/schedstat`), when the
/// system has it: on a loaded machine the wall time of a long step is mostly preemption. The
/// count advances at scheduler ticks, so it serves samples of several milliseconds: run the `…_cpu`
/// groups with few, long samples (`--sample-size 10 --measurement-time 5`).
fn thread_cpu_time() -> Option<Duration> {
    let text = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    Some(Duration::from_nanos(text.split_whitespace().next()?.parse().ok()?))
}

/// One step at N = 50, 200, 800: wall time, and the thread's CPU time (`…_cpu`).
fn bench_step(c: &mut Criterion) {
    for cpu in [false, true] {
        if cpu && thread_cpu_time().is_none() {
            continue;
        }
        let name = if cpu { "slam_step_predict_plus_10_updates_cpu" } else { "slam_step_predict_plus_10_updates" };
        let mut g = c.benchmark_group(name);
        for n in [50usize, 200, 800] {
            let mut s = mature_map(n, 1);
            let mut rng = ChaCha8Rng::seed_from_u64(2);
            let ids: Vec<usize> = (0..10).map(|k| k * n / 10).collect();
            let obs = observations(&s, &ids, &mut rng);
            let params = SlamParams { association: Association::Known, ..Default::default() };
            let motion = StepMotion::Increment { delta: Pose2::new(0.0, 0.0, 0.0), cov: q() };
            let mut step = move || slam_step(&mut s, &motion, black_box(&obs), &params).unwrap().nis;
            g.bench_with_input(BenchmarkId::from_parameter(n), &n, |b, _| {
                if cpu {
                    b.iter_custom(|iters| {
                        let t0 = thread_cpu_time().unwrap_or_default();
                        for _ in 0..iters {
                            black_box(step());
                        }
                        thread_cpu_time().unwrap_or_default().saturating_sub(t0)
                    })
                } else {
                    b.iter(|| black_box(step()))
                }
            });
        }
        g.finish();
    }
}

fn bench_jcbb(c: &mut Criterion) {
    let s = mature_map(200, 3);
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    let ids: Vec<usize> = (0..10).map(|k| 7 + 19 * k).collect();
    let obs: Vec<SlamObservation> =
        observations(&s, &ids, &mut rng).into_iter().map(|o| SlamObservation { id: None, ..o }).collect();
    let params = JcbbParams::default();
    c.bench_function("jcbb_10_observations_200_landmarks", |b| {
        b.iter(|| {
            let cand = individual_compatibility(&s, black_box(&obs), 9.21, false);
            jcbb(&s, &cand, &params).unwrap().nodes
        })
    });
}

/// The whole Victoria Park graph (6969 poses, 151 trees, 3640 sightings) with known
/// association, when the data set is present.
fn bench_victoria(c: &mut Criterion) {
    let Some(dir) = sensorkit::testdata::dataset("victoria-park") else { return };
    let g = sensorkit::io::victoria_graph::read_victoria_graph(&dir.join("victoria_park_gtsam_graph.txt.gz")).unwrap();
    let inputs = g.slam_inputs().unwrap();
    for (name, association) in [("known", Association::Known), ("jcbb", Association::Jcbb)] {
        let params = SlamParams { association, ..Default::default() };
        let run = || {
            sensorkit::slam::slam_run(&Pose2::identity(), &Matrix3::zeros(), &inputs, &params, 160).unwrap().poses.len()
        };
        c.bench_function(&format!("victoria_park_whole_graph_{name}"), |b| b.iter(run));
        if thread_cpu_time().is_some() {
            c.bench_function(&format!("victoria_park_whole_graph_{name}_cpu"), |b| {
                b.iter_custom(|iters| {
                    let t0 = thread_cpu_time().unwrap_or_default();
                    for _ in 0..iters {
                        black_box(run());
                    }
                    thread_cpu_time().unwrap_or_default().saturating_sub(t0)
                })
            });
        }
    }
}

criterion_group!(benches, bench_step, bench_jcbb, bench_victoria);
criterion_main!(benches);
