//! Every line extractor gives a defined result, without panicking, on degenerate scans.

use sensorkit::geometry::{Point2, Pose2};
use sensorkit::laser::lines::{
    extract_lines, extract_lines_from_points, LineExtraction, LineExtractionParams, LineMethod,
};
use sensorkit::laser::{LaserPreset, LaserScan, LmsStep, ScanPoint, ScanPoints};
use std::f64::consts::PI;

fn params(method: LineMethod) -> LineExtractionParams {
    LineExtractionParams { method, ..Default::default() }
}

/// Every reading is counted exactly once.
fn assert_accounted(scan_len: usize, r: &LineExtraction) {
    let d = r.dropped;
    let in_segments: usize = r.segments.iter().map(|s| s.indices.len()).sum();
    assert_eq!(
        d.invalid + d.no_return + d.too_close + d.isolated + d.unsupported + d.pruned + in_segments,
        scan_len,
        "{d:?}"
    );
    for s in &r.segments {
        assert!(s.line.rho >= 0.0 && s.line.rho.is_finite() && s.line.alpha.is_finite());
        assert!(s.cov[(0, 0)] >= 0.0 && s.cov[(1, 1)] >= 0.0 && s.cov.determinant() >= -1e-30, "PSD {}", s.cov);
    }
}

/// A scan of `preset` where each beam sees the wall `x cos α + y sin α = ρ` (if in front of it
/// and `keep(bearing)`), else NaN.
fn wall_scan(preset: &LaserPreset, rho: f64, alpha: f64, keep: impl Fn(f64) -> bool) -> LaserScan {
    let ranges = (0..preset.beams)
        .map(|i| {
            let phi = preset.angle_min + i as f64 * preset.angle_increment;
            let c = (phi - alpha).cos();
            if c > 0.05 && keep(phi) {
                rho / c
            } else {
                f64::NAN
            }
        })
        .collect();
    preset.scan(ranges, Pose2::identity())
}

#[test]
fn empty_and_tiny_scans_give_no_segments() {
    let preset = LaserPreset::sick_lms200(LmsStep::OneDegree);
    for m in LineMethod::all() {
        for n in [0usize, 1, 2] {
            let scan = LaserScan { ranges: vec![2.0; n], ..preset.scan(vec![], Pose2::identity()) };
            let r = extract_lines(&scan, &params(m));
            assert!(r.segments.is_empty(), "{} with {n} points", m.name());
            assert_accounted(n, &r);
        }
    }
}

#[test]
fn all_nan_and_all_max_range_scans_give_no_segments() {
    let preset = LaserPreset::sick_lms200(LmsStep::HalfDegree);
    for m in LineMethod::all() {
        let r = extract_lines(&preset.scan(vec![f64::NAN; preset.beams], Pose2::identity()), &params(m));
        assert!(r.segments.is_empty());
        assert_eq!(r.dropped.invalid, preset.beams);
        assert_accounted(preset.beams, &r);
        for no_return in [f64::INFINITY, preset.range_max + 1.0] {
            let r = extract_lines(&preset.scan(vec![no_return; preset.beams], Pose2::identity()), &params(m));
            assert!(r.segments.is_empty());
            assert_eq!(r.dropped.no_return, preset.beams, "{}", m.name());
        }
    }
}

#[test]
fn duplicated_points_give_no_segments() {
    let p = ScanPoint {
        index: 0,
        range: 2.0_f64.sqrt(),
        point: Point2::new(1.0, 1.0),
        cov: nalgebra::Matrix2::identity() * 1e-4,
    };
    let pts = ScanPoints {
        points: (0..50).map(|i| ScanPoint { index: i, ..p }).collect(),
        counts: sensorkit::laser::ReadingCounts { valid: 50, ..Default::default() },
        full_circle: false,
        angle_increment: 0.01,
        range_sigma: 0.01,
        beams: 50,
    };
    for m in LineMethod::all() {
        let r = extract_lines_from_points(&pts, &params(m));
        assert!(r.segments.is_empty(), "{}: {:?}", m.name(), r.segments);
        assert_accounted(50, &r);
    }
}

#[test]
fn collinear_points_give_exactly_one_segment_for_vertical_and_horizontal_walls() {
    for preset in [
        LaserPreset::sick_lms200(LmsStep::OneDegree),
        LaserPreset::sick_lms200(LmsStep::HalfDegree),
        LaserPreset::hokuyo_urg_04lx(),
        LaserPreset::hokuyo_utm_30lx(),
    ] {
        for (rho, alpha) in [(2.0, 0.0), (1.5, -PI / 2.0), (1.0, PI / 2.0), (2.5, 0.3)] {
            let scan = wall_scan(&preset, rho, alpha, |phi| (phi - alpha).abs() < 1.0);
            for m in LineMethod::all() {
                let r = extract_lines(&scan, &params(m));
                assert_eq!(
                    r.segments.len(),
                    1,
                    "{} on {} (ρ {rho}, α {alpha}): {:?}",
                    m.name(),
                    preset.name,
                    r.segments
                );
                let s = &r.segments[0];
                assert!((s.line.rho - rho).abs() < 1e-6, "{}", s.line.rho);
                assert!(sensorkit::angle::angle_diff(s.line.alpha, alpha).abs() < 1e-6, "{}", s.line.alpha);
                assert_accounted(preset.beams, &r);
            }
        }
    }
}

#[test]
fn a_wall_across_the_seam_of_a_360_degree_scan_is_one_segment() {
    let preset = LaserPreset::full_circle(720, 20.0);
    // A wall behind the robot, x = −2, seen over ±50° around the seam at ±π.
    let behind = wall_scan(&preset, 2.0, PI, |phi| (phi.abs() - PI).abs() < 0.9);
    // A closed square room: every beam sees a wall, and the wall behind crosses the seam.
    let room: Vec<f64> = (0..preset.beams)
        .map(|i| {
            let phi = preset.angle_min + i as f64 * preset.angle_increment;
            let (c, s) = (phi.cos(), phi.sin());
            let tx = if c > 0.0 { 3.0 / c } else { -2.0 / c };
            let ty = if s > 0.0 { 2.5 / s } else { -1.5 / s };
            tx.min(ty)
        })
        .collect();
    let room = preset.scan(room, Pose2::identity());
    for m in LineMethod::all() {
        let r = extract_lines(&behind, &params(m));
        assert_eq!(r.segments.len(), 1, "{}: {:?}", m.name(), r.segments);
        assert!((r.segments[0].line.rho - 2.0).abs() < 1e-6 && (r.segments[0].line.alpha.abs() - PI).abs() < 1e-6);
        assert_accounted(preset.beams, &r);
        let r = extract_lines(&room, &params(m));
        assert_eq!(r.segments.len(), 4, "{}: {:?}", m.name(), r.segments.iter().map(|s| s.line).collect::<Vec<_>>());
        let back: Vec<_> = r.segments.iter().filter(|s| (s.line.alpha.abs() - PI).abs() < 1e-3).collect();
        assert_eq!(back.len(), 1, "{}", m.name());
        assert!((back[0].line.rho - 2.0).abs() < 1e-6, "{}: {:?}", m.name(), back[0]);
        assert_accounted(preset.beams, &r);
    }
}
