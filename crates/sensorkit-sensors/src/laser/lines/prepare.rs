//! The first stage shared by all extractors: isolated-point removal, breakpoints at range jumps,
//! clusters, and the seam of 360° scans.

use super::LineExtractionParams;
use sensorkit_core::scan::{ScanPoint, ScanPoints};
use std::ops::Range;

/// The points of a scan ready for a method: in working order, cut into clusters.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Prepared {
    /// The kept points in working order: beam order, rotated for a 360° scan so that it starts
    /// right after a breakpoint.
    pub points: Vec<ScanPoint>,
    /// Runs of `points` without a breakpoint, in order; they cover `points`.
    pub clusters: Vec<Range<usize>>,
    /// True for a 360° scan without any breakpoint: the last point neighbours the first.
    pub closed_loop: bool,
    /// Points dropped as isolated.
    pub isolated: usize,
    /// The distance threshold (m) for this scan's noise.
    pub threshold: f64,
    /// The breakpoint rule of this scan.
    pub breaks: BreakRule,
}

/// The adaptive breakpoint rule of one scan.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct BreakRule {
    /// Beam step (rad).
    pub angle_increment: f64,
    /// Number of beams, for the gap across the seam.
    pub beams: usize,
    /// λ (rad).
    pub lambda: f64,
    /// `breakpoint_sigmas · σ_range` (m).
    pub noise: f64,
    /// Whether the beams close the circle.
    pub full_circle: bool,
    /// Gaps up to this (m) never break.
    pub min_gap: f64,
    /// `sin(kΔφ) / sin(λ − kΔφ)` for beam gaps k = 0…7, precomputed.
    pub factors: [f64; 8],
}

impl BreakRule {
    /// True when `b` does not continue the surface of `a` (with `a` before `b` in scan order):
    ///
    /// ```text
    /// |p_b − p_a| > r_a sin Δφ / sin(λ − Δφ) + k σ_r,  Δφ = (beam gap) · step;  always when Δφ ≥ λ
    /// ```
    pub fn is_break(&self, a: &ScanPoint, b: &ScanPoint) -> bool {
        self.exceeds(a, b, self.min_gap)
    }

    /// The adaptive rule alone, with `floor` in place of `min_gap`.
    fn exceeds(&self, a: &ScanPoint, b: &ScanPoint, floor: f64) -> bool {
        self.gap(a, b).exceeds(floor)
    }

    /// The squared distance of `a` and `b` and the rule's limit before the floor, so that one
    /// evaluation answers the test with any floor.
    fn gap(&self, a: &ScanPoint, b: &ScanPoint) -> Gap {
        let gap = if b.index >= a.index {
            b.index - a.index
        } else if self.full_circle {
            b.index + self.beams - a.index
        } else {
            a.index - b.index
        };
        let factor = match self.factors.get(gap) {
            Some(&f) => f,
            None => gap_factor(gap, self.angle_increment, self.lambda),
        };
        Gap {
            always: !(factor.is_finite()),
            limit: if a.range < b.range { a.range } else { b.range } * factor + self.noise,
            d2: (b.point - a.point).norm_squared(),
        }
    }
}

/// One evaluation of the breakpoint rule between two points.
#[derive(Debug, Clone, Copy)]
struct Gap {
    /// The beam gap reaches λ: always a break.
    always: bool,
    /// `r sin Δφ / sin(λ − Δφ) + k σ_r` (m).
    limit: f64,
    /// Squared distance of the points (m²).
    d2: f64,
}

impl Gap {
    /// The rule with `floor` as the smallest limit.
    fn exceeds(&self, floor: f64) -> bool {
        // `max` that keeps `floor` when the limit is NaN, without the NaN handling of f64::max.
        let limit = if self.limit > floor { self.limit } else { floor };
        self.always || self.d2 > limit * limit
    }
}

/// `sin(kΔφ) / sin(λ − kΔφ)`, or +∞ when `kΔφ ≥ λ` (always a break).
fn gap_factor(gap: usize, step: f64, lambda: f64) -> f64 {
    let dphi = gap as f64 * step;
    if dphi < lambda {
        dphi.sin() / (lambda - dphi).sin()
    } else {
        f64::INFINITY
    }
}

/// [`gap_factor`] for k = 0…7 with two `sin_cos` calls: `sin kΔφ` and `cos kΔφ` by the angle
/// addition recurrence, `sin(λ − kΔφ) = sin λ cos kΔφ − cos λ sin kΔφ`.
fn gap_factors(step: f64, lambda: f64) -> [f64; 8] {
    let (sd, cd) = step.sin_cos();
    let (sl, cl) = lambda.sin_cos();
    let (mut sk, mut ck) = (0.0, 1.0);
    let mut out = [0.0; 8];
    for (k, f) in out.iter_mut().enumerate() {
        *f = if (k as f64) * step < lambda { sk / (sl * ck - cl * sk) } else { f64::INFINITY };
        (sk, ck) = (sk * cd + ck * sd, ck * cd - sk * sd);
    }
    out
}

/// Prepares the points of a scan: drops isolated points (a jump by the adaptive rule, without
/// the `min_gap` floor, from both neighbours that do not break from each other), finds breakpoints and clusters.
pub fn prepare(points: &ScanPoints, params: &LineExtractionParams) -> Prepared {
    let rule = BreakRule {
        angle_increment: points.angle_increment,
        beams: points.beams,
        lambda: params.breakpoint_lambda,
        noise: params.breakpoint_sigmas * points.range_sigma,
        full_circle: points.full_circle,
        min_gap: params.breakpoint_min_gap,
        factors: gap_factors(points.angle_increment, params.breakpoint_lambda),
    };
    let threshold = params.distance_threshold(points.range_sigma);
    let src = &points.points;
    let n = src.len();
    let circular = points.full_circle && n >= 3;
    let mut kept: Vec<ScanPoint> = Vec::with_capacity(n);
    // Positions j in `kept` where kept[j] does not continue the surface of kept[j − 1].
    let mut breaks: Vec<usize> = Vec::new();
    let mut isolated = 0;
    // Each rule evaluation between beam neighbours serves three tests: the isolation of either
    // point and the breakpoint between them. Kept points are copied in runs.
    let seam = if circular { Some(rule.gap(&src[n - 1], &src[0])) } else { None };
    let mut before = seam; // between src[i − 1] and src[i]
    let mut last_kept: Option<usize> = None;
    let mut run_start = 0;
    for i in 0..n {
        let after = if i + 1 < n { Some(rule.gap(&src[i], &src[i + 1])) } else { seam };
        let drop = match (before, after) {
            (Some(p), Some(q)) if params.remove_isolated => {
                p.exceeds(0.0) && q.exceeds(0.0) && !rule.is_break(&src[(i + n - 1) % n], &src[(i + 1) % n])
            }
            _ => false,
        };
        if drop {
            isolated += 1;
            kept.extend_from_slice(&src[run_start..i]);
            run_start = i + 1;
        } else {
            let broken = match (last_kept, before) {
                (None, _) => false,
                (Some(l), Some(g)) if l + 1 == i => g.exceeds(rule.min_gap),
                (Some(l), _) => rule.is_break(&src[l], &src[i]),
            };
            if broken {
                breaks.push(kept.len() + i - run_start);
            }
            last_kept = Some(i);
        }
        before = after;
    }
    kept.extend_from_slice(&src[run_start..n]);
    let m = kept.len();
    let mut closed_loop = false;
    if points.full_circle && m >= 2 {
        // Start right after the first breakpoint in circular order, if there is one.
        if !rule.is_break(&kept[m - 1], &kept[0]) {
            match breaks.first() {
                Some(&start) => {
                    kept.rotate_left(start);
                    breaks.iter_mut().for_each(|b| *b -= start);
                }
                None => closed_loop = true,
            }
        }
    }
    let mut clusters = Vec::with_capacity(breaks.len() + 1);
    let mut start = 0;
    for &b in breaks.iter().filter(|&&b| b > 0) {
        clusters.push(start..b);
        start = b;
    }
    if m > 0 {
        clusters.push(start..m);
    }
    Prepared { points: kept, clusters, closed_loop, isolated, threshold, breaks: rule }
}

/// Splits sorted positions of `prep.points` (a method's inliers) into runs of neighbours: two
/// consecutive inliers stay in one run unless the breakpoint rule separates them or more than
/// `max_skipped` other points lie between them (a door in a wall whose two parts are collinear).
/// In a closed loop the last run joins the first when they meet across the seam.
pub fn runs(prep: &Prepared, positions: &[usize], max_skipped: usize) -> Vec<Vec<usize>> {
    let mut out: Vec<Vec<usize>> = Vec::new();
    for &i in positions {
        match out.last_mut() {
            Some(run)
                if run.last().is_some_and(|&j| {
                    i - j <= max_skipped + 1 && !prep.breaks.is_break(&prep.points[j], &prep.points[i])
                }) =>
            {
                run.push(i)
            }
            _ => out.push(vec![i]),
        }
    }
    if prep.closed_loop && out.len() >= 2 {
        let (first, last) = (out[0][0], *out[out.len() - 1].last().unwrap_or(&0));
        let skipped = first + prep.points.len() - last - 1;
        if skipped <= max_skipped && !prep.breaks.is_break(&prep.points[last], &prep.points[first]) {
            let head = out.remove(0);
            if let Some(tail) = out.last_mut() {
                tail.extend(head);
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::laser::presets::LaserPreset;
    use sensorkit_core::geometry::Pose2;

    #[test]
    fn a_spike_is_isolated_and_a_jump_is_a_breakpoint() {
        let preset = LaserPreset::full_circle(8, 10.0).with_beams(8);
        let mut ranges = vec![2.0; 8];
        ranges[3] = 1.0; // a spike: both neighbours at 2 m agree
        let scan = LaserPreset { angle_min: 0.0, angle_increment: 0.01, ..preset }.scan(ranges, Pose2::identity());
        let prep = prepare(&scan.points_in_sensor(), &LineExtractionParams::default());
        assert_eq!(prep.isolated, 1);
        assert_eq!(prep.clusters, vec![0..7]);
        let mut ranges = vec![2.0; 8];
        ranges[4..].iter_mut().for_each(|r| *r = 3.0);
        let scan = LaserPreset { angle_min: 0.0, angle_increment: 0.01, ..preset }.scan(ranges, Pose2::identity());
        let prep = prepare(&scan.points_in_sensor(), &LineExtractionParams::default());
        assert_eq!(prep.clusters, vec![0..4, 4..8]);
    }

    #[test]
    fn the_gap_factor_table_matches_the_direct_formula() {
        for (step, lambda) in [
            (0.5f64.to_radians(), 10f64.to_radians()),
            (0.25f64.to_radians(), 0.2),
            (2f64.to_radians(), 10f64.to_radians()),
        ] {
            let table = gap_factors(step, lambda);
            for (k, &f) in table.iter().enumerate() {
                let direct = gap_factor(k, step, lambda);
                assert!(f == direct || (f - direct).abs() <= 1e-12 * direct.abs(), "k {k}: {f} vs {direct}");
            }
        }
    }
}
