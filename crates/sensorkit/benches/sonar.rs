#![allow(missing_docs)]
//! Sonar Hough voting on the workload of `bench_sonar_hough.py`: a 24-sonar ring (β = 30°,
//! δ = 1°: 31 arc samples), 20 robot positions along y = 0.5 in the peer's 8 × 5 m room
//! (x from −2 to 3.5, heading 0 to 0.3 rad), 14 880 votes; point grid 5 cm over 12 × 12 m
//! (240 × 240), line grid 2 cm × 1° (1200 × 360); peaks with a 5 × 5 window and ≥ 15 votes.

use criterion::{criterion_group, criterion_main, Criterion};
use sensorkit::geometry::Point2;
use sensorkit::robust::{HoughAccumulator, HoughAxis, HoughPeakParams};
use sensorkit::sonar::{LineArcVote, PointArcVote};
use std::hint::black_box;

#[path = "workloads/sonar_arcs.rs"]
mod sonar_arcs;
use sonar_arcs::workload;

fn sonar(c: &mut Criterion) {
    let arcs = workload();
    let step = 1f64.to_radians();
    let point_axes =
        (HoughAxis::linear(-6.0, 6.0, 240).expect("axis"), HoughAxis::linear(-6.0, 6.0, 240).expect("axis"));
    let line_axes = (HoughAxis::linear(0.0, 24.0, 1200).expect("axis"), HoughAxis::angle(360).expect("axis"));
    let mut points = HoughAccumulator::new(point_axes.0, point_axes.1);
    let mut lines = HoughAccumulator::new(line_axes.0, line_axes.1);
    points.vote_all(&arcs, &PointArcVote { arc_step: step });
    lines.vote_all(&arcs, &LineArcVote { arc_step: step });
    let peak_params = HoughPeakParams { min_votes: 15.0, suppression_radius: [2, 2], max_peaks: usize::MAX };
    println!(
        "{} returns; point votes {} -> {} maxima; line votes {} -> {} maxima",
        arcs.len(),
        points.votes().iter().sum::<f64>(),
        points.peaks(&peak_params).len(),
        lines.votes().iter().sum::<f64>(),
        lines.peaks(&peak_params).len()
    );
    c.bench_function("sonar_vote_points_14880", |b| {
        b.iter(|| {
            points.reset(point_axes.0, point_axes.1);
            points.vote_all(black_box(&arcs), &PointArcVote { arc_step: step });
            black_box(points.votes().len())
        })
    });
    c.bench_function("sonar_vote_lines_14880", |b| {
        b.iter(|| {
            lines.reset(line_axes.0, line_axes.1);
            lines.vote_all(black_box(&arcs), &LineArcVote { arc_step: step });
            black_box(lines.votes().len())
        })
    });
    // Reference on the same machine and load: the engine's classic point-line vote, 41 points
    // × 360 α cells = 14 760 votes on the same line grid.
    let pts: Vec<Point2> = (0..41).map(|i| Point2::new(-2.0 + 0.1 * i as f64, 1.5)).collect();
    let mut reference = HoughAccumulator::new(line_axes.0, line_axes.1);
    c.bench_function("reference_point_line_vote_14760", |b| {
        b.iter(|| {
            reference.reset(line_axes.0, line_axes.1);
            reference.vote_all(black_box(&pts), &sensorkit::robust::PointLineVote);
            black_box(reference.votes().len())
        })
    });
    c.bench_function("sonar_peaks_points_240x240", |b| b.iter(|| black_box(points.peaks(black_box(&peak_params)))));
    c.bench_function("sonar_peaks_lines_1200x360", |b| b.iter(|| black_box(lines.peaks(black_box(&peak_params)))));
}

criterion_group!(benches, sonar);
criterion_main!(benches);
