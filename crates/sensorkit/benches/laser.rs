//! Laser line extraction on the peer benchmark's office-room scans (`bench-peers/_common.py`:
//! origin (0, 0.5), heading 0, 180° field of view, σ = 1 cm), at 361, 722 and 1081 beams.
//!
//! `extract/*` times extraction from the points (as the peer does, which starts from x, y);
//! `scan_to_lines/*` adds the conversion of the ranges to points with covariance.
#![allow(missing_docs)] // criterion_group! generates undocumented items

use criterion::{black_box, criterion_group, criterion_main, BenchmarkId, Criterion};
use rand::SeedableRng;
use sensorkit::geometry::Pose2;
use sensorkit::laser::lines::{extract_lines, extract_lines_from_points, LineExtractionParams, LineMethod};
use sensorkit::laser::simulate::{simulate_scan, LaserSimParams};
use sensorkit::laser::{LaserPreset, LaserScan, LmsStep};
use sensorkit::sim::office_room;

/// Five seeded scans like the peer's `laser_scan(beams, 180, 0.01, seed)`.
fn peer_scans(beams: usize) -> Vec<LaserScan> {
    let preset = LaserPreset { range_max: 8.0, ..LaserPreset::sick_lms200(LmsStep::HalfDegree).with_beams(beams) };
    let sim = LaserSimParams { range_sigma: Some(0.01), quantization: Some(0.0), ..Default::default() };
    let walls = office_room().segments();
    (0..5)
        .map(|seed| {
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
            simulate_scan(&walls, &preset, &Pose2::new(0.0, 0.5, 0.0), &Pose2::identity(), &sim, &mut rng).scan
        })
        .collect()
}

fn lines(c: &mut Criterion) {
    let mut group = c.benchmark_group("extract");
    for beams in [361, 722, 1081] {
        let scans = peer_scans(beams);
        let points: Vec<_> = scans.iter().map(|s| s.points_in_sensor()).collect();
        for mut method in LineMethod::all() {
            if let LineMethod::Ransac(r) = &mut method {
                r.max_trials = 1000; // 1000 trials per line, as the numpy peer
            }
            let params = LineExtractionParams { method, ..Default::default() };
            group.bench_with_input(BenchmarkId::new(method.name(), beams), &points, |b, pts| {
                let mut k = 0;
                b.iter(|| {
                    k = (k + 1) % pts.len();
                    extract_lines_from_points(black_box(&pts[k]), &params)
                })
            });
        }
    }
    group.finish();
    let mut group = c.benchmark_group("scan_to_lines");
    for beams in [361, 722, 1081] {
        let scans = peer_scans(beams);
        let params = LineExtractionParams::default();
        group.bench_with_input(BenchmarkId::new("split-merge", beams), &scans, |b, s| {
            let mut k = 0;
            b.iter(|| {
                k = (k + 1) % s.len();
                extract_lines(black_box(&s[k]), &params)
            })
        });
        group.bench_with_input(BenchmarkId::new("points_in_sensor", beams), &scans, |b, s| {
            let mut k = 0;
            b.iter(|| {
                k = (k + 1) % s.len();
                black_box(&s[k]).points_in_sensor()
            })
        });
    }
    group.finish();
}

criterion_group!(benches, lines);
criterion_main!(benches);
