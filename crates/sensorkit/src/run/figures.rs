//! What the main job hands to the report: one scan through every line method, the banana of a
//! long stretch of the run's own motion, laser points placed with the estimate, truth checks.

use crate::geometry::{Point2, Pose2, Segment2};
use crate::laser::lines::{extract_lines, LineExtractionParams, LineMethod};
use crate::log::{Record, Stamped};
use crate::odometry::{
    linearization_check_path, sample_path, DeadReckoningParams, LinearizationCheckParams, MotionFrontEnd,
};
use crate::report::{BananaFigure, ScanFigure};
use crate::trajectory::Trajectory;
use crate::uncertainty::UncertainPose2;
use std::collections::HashSet;

/// The scan a third of the way through the log, through each of the five line methods.
pub fn scan_figure(records: &[Stamped]) -> Option<ScanFigure> {
    let scans: Vec<(f64, &crate::laser::LaserScan)> = records
        .iter()
        .filter_map(|s| match &s.record {
            Record::Scan(scan) => Some((s.t, scan)),
            _ => None,
        })
        .collect();
    let (t, scan) = *scans.get(scans.len() / 3)?;
    let points = scan.points_in_sensor().points.iter().map(|p| p.point).collect();
    let methods = LineMethod::all()
        .into_iter()
        .map(|method| {
            let lines = extract_lines(scan, &LineExtractionParams { method, ..Default::default() });
            (method.name().to_string(), lines.segments.iter().map(|s| Segment2::new(s.start, s.end)).collect())
        })
        .collect();
    Some(ScanFigure { t, points, methods })
}

/// Segments (split-and-merge, sensor frame) of every scan, for the MCAP `/features` topic.
pub fn scan_segments(records: &[Stamped]) -> Vec<(f64, Vec<Segment2>)> {
    let params = LineExtractionParams::default();
    records
        .iter()
        .filter_map(|s| match &s.record {
            Record::Scan(scan) => {
                let lines = extract_lines(scan, &params);
                Some((s.t, lines.segments.iter().map(|l| Segment2::new(l.start, l.end)).collect()))
            }
            _ => None,
        })
        .collect()
}

/// The banana of the run's first `distance` metres of motion (at most 400 increments), from a
/// certain start: 2000 sampled end poses and the fraction of 10 000 inside the linearized ellipse.
pub fn banana(records: &[Stamped], distance: f64, seed: u64) -> Option<BananaFigure> {
    let mut front = MotionFrontEnd::new(records, &DeadReckoningParams::default()).ok()?;
    let mut increments: Vec<UncertainPose2> = Vec::new();
    let mut travelled = 0.0;
    for (i, s) in records.iter().enumerate() {
        if let Ok(Some(inc)) = front.step(i, s) {
            travelled += inc.increment.mean.x.hypot(inc.increment.mean.y);
            increments.push(inc.increment);
            if travelled >= distance || increments.len() >= 400 {
                break;
            }
        }
    }
    if increments.is_empty() || travelled <= 0.0 {
        return None;
    }
    let start = UncertainPose2::certain(Pose2::identity());
    let samples = sample_path(&start, &increments, 2000, seed).ok()?;
    let check =
        linearization_check_path(&start, &increments, &LinearizationCheckParams { seed, ..Default::default() }).ok()?;
    Some(BananaFigure {
        start: start.mean,
        samples,
        linearized: check.linearized,
        fraction_inside: check.fraction_inside,
        description: format!(
            "the run's first {travelled:.1} m of travel ({} {} increments with the robot's own noise model)",
            increments.len(),
            front.source().name()
        ),
    })
}

/// Laser points of every 5th scan placed with `trajectory`, one per 10 cm cell, at most 60 000.
pub fn laser_points(records: &[Stamped], trajectory: &Trajectory) -> Vec<Point2> {
    let mut cells = HashSet::new();
    let mut out = Vec::new();
    let scans = records.iter().filter_map(|s| match &s.record {
        Record::Scan(scan) => Some((s.t, scan)),
        _ => None,
    });
    for (t, scan) in scans.step_by(5) {
        let Some(pose) = trajectory.pose_at(t) else { continue };
        for q in scan.points_in_world(&pose, None).points {
            let cell = ((q.point.x / 0.1).floor() as i64, (q.point.y / 0.1).floor() as i64);
            if out.len() < 60_000 && cells.insert(cell) {
                out.push(q.point);
            }
        }
    }
    out
}

/// True when the log's `truth` is its own odometry (a "corrected" log): dead reckoning then
/// matches it to within `tolerance` metres RMS, and an ATE against it would measure nothing.
pub(super) fn truth_is_the_odometry(dead_reckoning_ate: Option<f64>, tolerance: f64) -> bool {
    dead_reckoning_ate.is_some_and(|a| a < tolerance)
}
