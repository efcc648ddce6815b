//! Odometry benches: one dead-reckoning step from wheel distances with covariance, and the
//! BreezySLAM exp1 log end to end (parse every line, then integrate with covariance).
#![allow(missing_docs)] // criterion_group! generates undocumented items

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use nalgebra::Matrix3;
use sensorkit::geometry::Pose2;
use sensorkit::io::breezyslam::{breezyslam_robot, breezyslam_scan_geometry, BEAMS};
use sensorkit::io::{read_any_log, ReadOptions};
use sensorkit::laser::LaserScan;
use sensorkit::log::OdometryNoise;
use sensorkit::log::{Record, Stamped};
use sensorkit::odometry::{dead_reckon_log, wheel_odometry_step, DeadReckoningParams, PoseUpdateForm, WheelDistances};
use sensorkit::uncertainty::UncertainPose2;

fn odometry_step(c: &mut Criterion) {
    let noise = OdometryNoise { k_left: 1e-4, k_right: 1e-4 };
    let wheels = WheelDistances { left: 0.099, right: 0.101 };
    for (name, form) in [
        ("odometry_step_arc_with_covariance", PoseUpdateForm::Arc),
        ("odometry_step_slide_with_covariance", PoseUpdateForm::Slide),
    ] {
        c.bench_function(name, |b| {
            let mut pose = UncertainPose2 { mean: Pose2::new(1.0, 2.0, 0.3), cov: Matrix3::identity() * 1e-4 };
            b.iter(|| {
                pose = wheel_odometry_step(black_box(&pose), black_box(&wheels), 0.5, form, &noise);
                pose
            })
        });
    }
}

fn odometry_step_independent(c: &mut Criterion) {
    // The same step on a fixed pose: throughput without the loop-carried dependency on θ.
    let noise = OdometryNoise { k_left: 1e-4, k_right: 1e-4 };
    let wheels = WheelDistances { left: 0.099, right: 0.101 };
    let pose = UncertainPose2 { mean: Pose2::new(1.0, 2.0, 0.3), cov: Matrix3::identity() * 1e-4 };
    c.bench_function("odometry_step_arc_with_covariance_independent", |b| {
        b.iter(|| wheel_odometry_step(black_box(&pose), black_box(&wheels), 0.5, PoseUpdateForm::Arc, &noise))
    });
}

/// The plain reader the fast one is measured against: the same whole-buffer decompression, then
/// `str::lines`, `split_ascii_whitespace` and `str::parse` per field, into the same records.
fn simple_breezyslam(path: &std::path::Path) -> Vec<Stamped> {
    let bytes = sensorkit::io::read_bytes(path).expect("reads");
    let text = std::str::from_utf8(&bytes).expect("ASCII");
    let geometry = breezyslam_scan_geometry();
    let mut out = Vec::new();
    for line in text.lines().filter(|l| !l.trim().is_empty() && !l.trim_start().starts_with('#')) {
        let f: Vec<&str> = line.split_ascii_whitespace().collect();
        assert!(f.len() >= 24 + BEAMS, "short line");
        let head: Vec<i64> = f[..4].iter().map(|x| x.parse().expect("integer")).collect();
        let t = head[0] as f64 * 1e-6;
        let ranges = f[24..24 + BEAMS]
            .iter()
            .map(|x| {
                let mm = x.parse::<f64>().expect("range");
                if mm == 0.0 {
                    f64::INFINITY
                } else {
                    mm * 1e-3
                }
            })
            .collect();
        if out.is_empty() {
            out.push(Stamped::new(t, Record::Robot(breezyslam_robot())));
        }
        out.push(Stamped::new(t, Record::Encoders { left: head[2], right: head[3] }));
        out.push(Stamped::new(t, Record::Scan(LaserScan { ranges, ..geometry.clone() })));
    }
    out
}

fn breezyslam_end_to_end(c: &mut Criterion) {
    let Some(dir) = sensorkit::testdata::dataset("mines-paristech-breezyslam") else { return };
    let path = dir.join("exp1.dat.gz");
    let mut group = c.benchmark_group("breezyslam");
    group.sample_size(20);
    // What the reader does: the whole file decompressed into one preallocated buffer.
    group.bench_function("breezyslam_exp1_gunzip_only", |b| {
        b.iter(|| sensorkit::io::read_bytes(&path).expect("reads").len())
    });
    // The streaming path of the other readers (`open_text`).
    group.bench_function("breezyslam_exp1_gunzip_streaming", |b| {
        b.iter(|| {
            let mut text = String::new();
            std::io::Read::read_to_string(&mut sensorkit::io::open_text(&path).expect("opens"), &mut text)
                .expect("reads");
            text.len()
        })
    });
    let fast = read_any_log(&path, &ReadOptions::default()).expect("exp1 reads").records;
    assert_eq!(simple_breezyslam(&path), fast, "the simple reader gives the same records");
    group.bench_function("breezyslam_exp1_simple_reader", |b| b.iter(|| simple_breezyslam(&path).len()));
    group.bench_function("breezyslam_exp1_parse_only", |b| {
        b.iter(|| read_any_log(&path, &ReadOptions::default()).expect("exp1 reads").records.len())
    });
    group.bench_function("breezyslam_exp1_parse_and_integrate", |b| {
        b.iter(|| {
            let log = read_any_log(&path, &ReadOptions::default()).expect("exp1 reads");
            dead_reckon_log(&log.records, &DeadReckoningParams::default()).expect("exp1 integrates")
        })
    });
    group.finish();
}

criterion_group!(benches, odometry_step, odometry_step_independent, breezyslam_end_to_end);
criterion_main!(benches);
