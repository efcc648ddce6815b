//! Scoring extracted lines against ground-truth walls, as Nguyen et al. (2005, 2007) did.
//!
//! A segment is a true positive when a true wall has |Δρ| < 5 cm and |Δα| < 2° and at least
//! half of the segment's length projects onto that wall; otherwise it is a false positive. A
//! wall is *eligible* when its visible part is longer than 0.5 m and holds at least 10 beams
//! (from a noise-free ray cast); an eligible wall with no true positive is missed.
//!
//! The ground truth is a list of walls: a simulated world's (`sim::World::segments`, e.g. the
//! peer benchmark's room `sim::office_room`), or any map of wall segments.

use super::lines::LineSegment;
use super::presets::LaserPreset;
use super::simulate::ideal_ranges;
use sensorkit_core::angle::angle_diff;
use sensorkit_core::geometry::{Point2, Pose2, Segment2};
use sensorkit_core::log::{Record, Stamped};
use sensorkit_core::scan::LaserScan;
use sensorkit_core::trajectory::truth_at_each_record;

/// Scoring thresholds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScoreParams {
    /// |Δρ| bound (m). Default 0.05.
    pub max_drho: f64,
    /// |Δα| bound (rad). Default 2°.
    pub max_dalpha: f64,
    /// Fraction of the segment that must lie on the wall. Default 0.5.
    pub min_overlap: f64,
    /// Shortest visible part of an eligible wall (m). Default 0.5.
    pub min_visible_length: f64,
    /// Fewest beams on an eligible wall. Default 10.
    pub min_visible_beams: usize,
}

impl Default for ScoreParams {
    fn default() -> Self {
        ScoreParams {
            max_drho: 0.05,
            max_dalpha: 2f64.to_radians(),
            min_overlap: 0.5,
            min_visible_length: 0.5,
            min_visible_beams: 10,
        }
    }
}

/// What a noise-free scan sees of one wall.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VisibleWall {
    /// The wall in the sensor frame.
    pub wall: Segment2,
    /// Beams that hit it.
    pub beams: usize,
    /// Distance between the extreme hit points (m).
    pub visible_length: f64,
}

/// The walls in the sensor frame and what a noise-free scan of `preset` from `world_from_laser`
/// sees of each.
pub fn visible_walls(walls_in_world: &[Segment2], preset: &LaserPreset, world_from_laser: &Pose2) -> Vec<VisibleWall> {
    let ideal = ideal_ranges(walls_in_world, preset, world_from_laser);
    let mut first: Vec<Option<Point2>> = vec![None; walls_in_world.len()];
    let mut out: Vec<VisibleWall> = walls_in_world
        .iter()
        .map(|w| VisibleWall {
            wall: Segment2::new(
                world_from_laser.inverse_transform_point(&w.start),
                world_from_laser.inverse_transform_point(&w.end),
            ),
            beams: 0,
            visible_length: 0.0,
        })
        .collect();
    for (i, &(r, hit)) in ideal.iter().enumerate() {
        if let Some(k) = hit {
            let phi = preset.angle_min + i as f64 * preset.angle_increment;
            let p = Point2::new(r * phi.cos(), r * phi.sin());
            let f = *first[k].get_or_insert(p);
            out[k].beams += 1;
            out[k].visible_length = out[k].visible_length.max((p - f).norm());
        }
    }
    out
}

/// The score of one scan.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ScanScore {
    /// Segments that match a wall.
    pub true_positives: usize,
    /// Segments that match none.
    pub false_positives: usize,
    /// Eligible walls.
    pub eligible_walls: usize,
    /// Eligible walls with no true positive.
    pub missed_walls: usize,
    /// Δρ (m) of every true positive.
    pub drho: Vec<f64>,
    /// Δα (rad) of every true positive.
    pub dalpha: Vec<f64>,
}

/// Scores segments (in the sensor frame) against the visible walls of the same scan.
pub fn score_scan(segments: &[LineSegment], walls: &[VisibleWall], params: &ScoreParams) -> ScanScore {
    let mut score = ScanScore::default();
    let mut found = vec![false; walls.len()];
    for s in segments {
        let mut best: Option<(usize, f64, f64)> = None;
        for (k, w) in walls.iter().enumerate() {
            let Some(truth) = w.wall.line() else { continue };
            let (dr, da) = (s.line.rho - truth.rho, angle_diff(s.line.alpha, truth.alpha));
            if !(dr.abs() < params.max_drho && da.abs() < params.max_dalpha) {
                continue;
            }
            if overlap(s, &w.wall) < params.min_overlap * s.length() {
                continue;
            }
            if best.is_none_or(|b| dr.abs() < b.1.abs()) {
                best = Some((k, dr, da));
            }
        }
        match best {
            Some((k, dr, da)) => {
                score.true_positives += 1;
                found[k] = true;
                score.drho.push(dr);
                score.dalpha.push(da);
            }
            None => score.false_positives += 1,
        }
    }
    for (k, w) in walls.iter().enumerate() {
        if w.beams >= params.min_visible_beams && w.visible_length > params.min_visible_length {
            score.eligible_walls += 1;
            if !found[k] {
                score.missed_walls += 1;
            }
        }
    }
    score
}

/// Length (m) of the part of segment `s` whose projection falls on `wall`.
fn overlap(s: &LineSegment, wall: &Segment2) -> f64 {
    let d = wall.end - wall.start;
    let len = d.norm();
    if len <= 0.0 {
        return 0.0;
    }
    let u = d / len;
    let (a, b) = ((s.start - wall.start).dot(&u), (s.end - wall.start).dot(&u));
    let (lo, hi) = (a.min(b).max(0.0), a.max(b).min(len));
    (hi - lo).max(0.0)
}

/// Totals over many scans.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct EvaluationSummary {
    /// Scans scored.
    pub scans: usize,
    /// True positives.
    pub true_positives: usize,
    /// False positives.
    pub false_positives: usize,
    /// Eligible walls.
    pub eligible_walls: usize,
    /// Missed eligible walls.
    pub missed_walls: usize,
    /// Standard deviation of Δρ over the true positives (m).
    pub sigma_drho: f64,
    /// Standard deviation of Δα over the true positives (rad).
    pub sigma_dalpha: f64,
    /// Seconds spent extracting lines (for scans per second).
    pub seconds: f64,
}

impl EvaluationSummary {
    /// Sums scan scores; `seconds` is the extraction time.
    pub fn from_scores(scores: &[ScanScore], seconds: f64) -> Self {
        let mut s = EvaluationSummary { scans: scores.len(), seconds, ..Default::default() };
        let (mut sr, mut sa, mut n) = (0.0, 0.0, 0usize);
        for sc in scores {
            s.true_positives += sc.true_positives;
            s.false_positives += sc.false_positives;
            s.eligible_walls += sc.eligible_walls;
            s.missed_walls += sc.missed_walls;
            sr += sc.drho.iter().map(|d| d * d).sum::<f64>();
            sa += sc.dalpha.iter().map(|d| d * d).sum::<f64>();
            n += sc.drho.len();
        }
        if n > 0 {
            s.sigma_drho = (sr / n as f64).sqrt();
            s.sigma_dalpha = (sa / n as f64).sqrt();
        }
        s
    }

    /// False positives over all segments (0 when there are none).
    pub fn false_positive_rate(&self) -> f64 {
        let total = self.true_positives + self.false_positives;
        if total == 0 {
            0.0
        } else {
            self.false_positives as f64 / total as f64
        }
    }

    /// Missed eligible walls over eligible walls (0 when there are none).
    pub fn missed_rate(&self) -> f64 {
        if self.eligible_walls == 0 {
            0.0
        } else {
            self.missed_walls as f64 / self.eligible_walls as f64
        }
    }

    /// A warning when more than 90 % of the lines match no wall of `world` (its name, as the
    /// caller gave it): the log is likely from another world than the one it is scored against.
    pub fn other_world_warning(&self, world: &str) -> Option<String> {
        (self.false_positives > 0 && self.false_positive_rate() > 0.9).then(|| {
            format!(
                "{:.0}% of the {} lines match no wall of {world}: is the log from another world?",
                100.0 * self.false_positive_rate(),
                self.true_positives + self.false_positives,
            )
        })
    }

    /// Scans per second of the extraction.
    pub fn scans_per_second(&self) -> f64 {
        if self.seconds > 0.0 {
            self.scans as f64 / self.seconds
        } else {
            f64::INFINITY
        }
    }
}

/// A logged scan with the true pose of the robot when it was taken.
#[derive(Debug, Clone, Copy)]
pub struct ScanWithTruth<'a> {
    /// Time of the scan (s).
    pub t: f64,
    /// The scan.
    pub scan: &'a LaserScan,
    /// `world_from_robot` from the log's `truth` records
    /// ([`sensorkit_core::trajectory::truth_at_each_record`]); `None` before the first.
    pub truth: Option<Pose2>,
}

/// The scans of a log, in file order, with their true poses.
pub fn scans_with_truth(log: &[Stamped]) -> Vec<ScanWithTruth<'_>> {
    let truth = truth_at_each_record(log);
    log.iter()
        .zip(truth)
        .filter_map(|(s, truth)| match &s.record {
            Record::Scan(scan) => Some(ScanWithTruth { t: s.t, scan, truth }),
            _ => None,
        })
        .collect()
}

/// Extracts lines from every scan that has a true pose and scores them against `walls` (in the
/// world frame), seen from the truth pose composed with the scan's `sensor_pose`; the time is
/// that of the extraction alone. Scans without truth are left out.
pub fn evaluate_logged(
    walls: &[Segment2],
    scans: &[ScanWithTruth<'_>],
    params: &super::lines::LineExtractionParams,
    score: &ScoreParams,
) -> EvaluationSummary {
    let mut scores = Vec::with_capacity(scans.len());
    let mut seconds = 0.0;
    for s in scans {
        let Some(truth) = s.truth else { continue };
        let visible = visible_walls(walls, &LaserPreset::from_scan(s.scan), &truth.compose(&s.scan.sensor_pose));
        let t0 = std::time::Instant::now();
        let lines = super::lines::extract_lines(s.scan, params);
        seconds += t0.elapsed().as_secs_f64();
        scores.push(score_scan(&lines.segments, &visible, score));
    }
    EvaluationSummary::from_scores(&scores, seconds)
}

/// [`evaluate_logged`] for each of `methods` with its default parameters: the rows of
/// [`markdown_table`], in the order of `methods`.
pub fn evaluate_methods(
    walls: &[Segment2],
    scans: &[ScanWithTruth<'_>],
    methods: &[super::lines::LineMethod],
    score: &ScoreParams,
) -> Vec<(&'static str, EvaluationSummary)> {
    methods
        .iter()
        .map(|&method| {
            let params = super::lines::LineExtractionParams { method, ..Default::default() };
            (method.name(), evaluate_logged(walls, scans, &params, score))
        })
        .collect()
}

/// The Markdown table of the line-extraction benchmark, one row per method: scans, scans/s,
/// TP, FP, FP rate, σΔρ (mm), σΔα (°) and missed walls.
pub fn markdown_table(rows: &[(&str, EvaluationSummary)]) -> String {
    let mut table = String::from(
        "| method | scans | scans/s | TP | FP | FP rate | σΔρ (mm) | σΔα (°) | missed walls |\n|---|---|---|---|---|---|---|---|---|\n",
    );
    for (name, s) in rows {
        table += &format!(
            "| {} | {} | {:.0} | {} | {} | {:.2}% | {:.1} | {:.3} | {:.2}% ({} of {}) |\n",
            name,
            s.scans,
            s.scans_per_second(),
            s.true_positives,
            s.false_positives,
            100.0 * s.false_positive_rate(),
            1000.0 * s.sigma_drho,
            s.sigma_dalpha.to_degrees(),
            100.0 * s.missed_rate(),
            s.missed_walls,
            s.eligible_walls
        );
    }
    table
}

/// Simulates one scan per pose (seeded), extracts lines with `params` and scores them; the time
/// is that of the extraction alone (points included).
pub fn evaluate_simulated(
    walls: &[Segment2],
    preset: &LaserPreset,
    world_from_laser: &[Pose2],
    sim: &super::simulate::LaserSimParams,
    params: &super::lines::LineExtractionParams,
    score: &ScoreParams,
    seed: u64,
) -> EvaluationSummary {
    use rand::SeedableRng;
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let mut scores = Vec::with_capacity(world_from_laser.len());
    let mut seconds = 0.0;
    for pose in world_from_laser {
        let s = super::simulate::simulate_scan(walls, preset, pose, &Pose2::identity(), sim, &mut rng);
        let t0 = std::time::Instant::now();
        let lines = super::lines::extract_lines(&s.scan, params);
        seconds += t0.elapsed().as_secs_f64();
        scores.push(score_scan(&lines.segments, &visible_walls(walls, preset, pose), score));
    }
    EvaluationSummary::from_scores(&scores, seconds)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::laser::lines::{LineExtractionParams, LineMethod};
    use crate::laser::simulate::{simulate_scan, LaserSimParams};
    use crate::laser::LmsStep;
    use rand::SeedableRng;

    #[test]
    fn each_method_is_scored_as_evaluate_logged_scores_it() {
        let p = |x, y| Point2::new(x, y);
        let (a, b, c, d) = (p(-2.0, -3.0), p(6.0, -3.0), p(6.0, 4.0), p(-2.0, 4.0));
        let walls = [Segment2::new(a, b), Segment2::new(b, c), Segment2::new(c, d), Segment2::new(d, a)];
        let preset = LaserPreset::sick_lms200(LmsStep::HalfDegree);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let mut log = Vec::new();
        for k in 0..4 {
            let pose = Pose2::new(0.5 * k as f64, 0.2, 0.3 * k as f64);
            let scan = simulate_scan(&walls, &preset, &pose, &Pose2::identity(), &LaserSimParams::default(), &mut rng);
            log.push(Stamped::new(k as f64, Record::Truth { pose }));
            log.push(Stamped::new(k as f64 + 0.01, Record::Scan(scan.scan)));
        }
        let scans = scans_with_truth(&log);
        assert!(scans.len() == 4 && scans.iter().all(|s| s.truth.is_some()));
        let methods = [LineMethod::all()[1], LineMethod::all()[0]];
        let rows = evaluate_methods(&walls, &scans, &methods, &ScoreParams::default());
        assert_eq!(rows.iter().map(|r| r.0).collect::<Vec<_>>(), vec![methods[0].name(), methods[1].name()]);
        for ((_, got), method) in rows.iter().zip(methods) {
            let params = LineExtractionParams { method, ..Default::default() };
            let want = evaluate_logged(&walls, &scans, &params, &ScoreParams::default());
            assert_eq!(
                (got.scans, got.true_positives, got.false_positives),
                (4, want.true_positives, want.false_positives)
            );
            assert_eq!((got.missed_walls, got.eligible_walls), (want.missed_walls, want.eligible_walls));
            assert!(got.true_positives >= 4 && got.missed_walls == 0, "{got:?}");
        }
    }
}
