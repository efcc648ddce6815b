//! Hough-transform line extraction on the points, on the generic accumulator
//! [`crate::robust::HoughAccumulator`].
//!
//! The grid is (ρ, α) with ρ from 0 to the farthest point of the scan and α over the full turn
//! (so that ρ ≥ 0), at the resolutions of [`HoughLineParams`]. Each point votes along
//! `ρ = x cos α + y sin α` within a window of α around its local normal (the TLS normal of its
//! neighbours), which keeps the votes few without losing the point's line. Peaks are found by
//! non-maximum suppression that wraps around in α. Each peak, strongest first, takes the
//! unassigned points within the threshold of its line, refits the line, and splits its support
//! into runs of neighbouring beams; runs with `min_points` points are candidate segments.

use super::fit::Moments;
use super::prepare::{runs, Prepared};
use super::LineExtractionParams;
use crate::geometry::Line2;
use crate::robust::{HoughAccumulator, HoughAxis, HoughPeakParams};
use std::f64::consts::PI;

/// Hough line options.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HoughLineParams {
    /// ρ cell size (m). Default 0.01 m.
    pub rho_resolution: f64,
    /// α cell size (rad). Default 0.9°.
    pub alpha_resolution: f64,
    /// Half-width of the α window a point votes in, around its local normal (rad); points
    /// without a local normal vote over the full turn. Default 15°.
    pub vote_window: f64,
    /// Neighbours on each side for the local normal, at least. Default 3.
    pub normal_neighbours: usize,
    /// The neighbours of a local normal span at least this (m), up to 8 × `normal_neighbours`
    /// on each side. Default 0.15 m.
    pub normal_span: f64,
    /// Non-maximum suppression radius in cells, (ρ, α). Default (5, 3).
    pub suppression_radius: [usize; 2],
    /// At most this many peaks. Default 40.
    pub max_peaks: usize,
}

impl Default for HoughLineParams {
    fn default() -> Self {
        HoughLineParams {
            rho_resolution: 0.01,
            alpha_resolution: 0.9f64.to_radians(),
            vote_window: 15f64.to_radians(),
            normal_neighbours: 3,
            normal_span: 0.15,
            suppression_radius: [5, 3],
            max_peaks: 40,
        }
    }
}

/// The local normal direction of each point: the TLS normal of its neighbours in the same
/// cluster, at least `k` on each side and more until they span `span` metres (at most 8k), so
/// that dense scans do not give normals made of noise. Windows come from prefix sums.
fn local_normals(prep: &Prepared, k: usize, span: f64) -> Vec<Option<f64>> {
    let pts = &prep.points;
    let mut out = vec![None; pts.len()];
    let mut prefix = Vec::with_capacity(pts.len() + 1);
    for c in &prep.clusters {
        if c.len() < 3 {
            continue;
        }
        prefix.clear();
        let mut m = Moments::default();
        prefix.push(m);
        for p in &pts[c.clone()] {
            m.add(&p.point);
            prefix.push(m);
        }
        for i in c.clone() {
            let mut h = k.max(1);
            let (mut a, mut b) = (i.saturating_sub(h).max(c.start), (i + h + 1).min(c.end));
            while h < 8 * k.max(1) && (pts[b - 1].point - pts[a].point).norm() < span && (a > c.start || b < c.end) {
                h *= 2;
                (a, b) = (i.saturating_sub(h).max(c.start), (i + h + 1).min(c.end));
            }
            out[i] = prefix[b - c.start].minus(&prefix[a - c.start]).line().map(|l| l.alpha);
        }
    }
    out
}

/// The candidate point sets of the Hough transform.
pub fn candidates(prep: &Prepared, params: &LineExtractionParams) -> Vec<Vec<usize>> {
    let h = &params.hough;
    let min_points = params.min_points.max(2);
    let pts = &prep.points;
    if pts.len() < min_points || !(h.rho_resolution > 0.0 && h.alpha_resolution > 0.0) {
        return Vec::new();
    }
    let rho_max = pts.iter().map(|p| p.point.coords.norm()).fold(0.0, f64::max);
    let rho_bins = ((rho_max / h.rho_resolution).ceil() as usize + 1).min(1 << 20);
    let alpha_bins = ((2.0 * PI / h.alpha_resolution).round() as usize).max(1);
    let (Ok(rho_axis), Ok(alpha_axis)) =
        (HoughAxis::linear(0.0, rho_bins as f64 * h.rho_resolution, rho_bins), HoughAxis::angle(alpha_bins))
    else {
        return Vec::new();
    };
    let mut acc = HoughAccumulator::new(rho_axis, alpha_axis);
    let (cos, sin): (Vec<f64>, Vec<f64>) =
        (0..alpha_bins).map(|j| alpha_axis.center(j).sin_cos()).map(|(s, c)| (c, s)).unzip();
    let normals = local_normals(prep, h.normal_neighbours, h.normal_span);
    let window = (h.vote_window / alpha_axis.width()).ceil() as isize;
    for (p, normal) in pts.iter().zip(&normals) {
        let (x, y) = (p.point.x, p.point.y);
        let mut vote = |j: usize| {
            let rho = x * cos[j] + y * sin[j];
            if rho >= 0.0 {
                acc.add((rho / h.rho_resolution) as usize, j, 1.0);
            }
        };
        match normal.and_then(|a| alpha_axis.bin(a)) {
            Some(centre) if (2 * window as usize + 1) < alpha_bins => {
                for d in -window..=window {
                    vote((centre as isize + d).rem_euclid(alpha_bins as isize) as usize);
                }
            }
            _ => (0..alpha_bins).for_each(&mut vote),
        }
    }
    let peaks = acc.peaks(&HoughPeakParams {
        min_votes: min_points as f64,
        suppression_radius: h.suppression_radius,
        max_peaks: h.max_peaks,
    });
    let thr = params.ransac.threshold_fraction * prep.threshold;
    let mut free = vec![true; pts.len()];
    let mut out = Vec::new();
    for peak in peaks {
        let mut line = Line2 { rho: peak.value[0], alpha: peak.value[1] };
        let mut support: Vec<usize> = Vec::new();
        for _ in 0..2 {
            support = (0..pts.len()).filter(|&i| free[i] && line.signed_distance(&pts[i].point).abs() <= thr).collect();
            let mut m = Moments::default();
            support.iter().for_each(|&i| m.add(&pts[i].point));
            match m.line() {
                Some(l) => line = l,
                None => break,
            }
        }
        for run in runs(prep, &support, params.max_skipped) {
            if run.len() >= min_points {
                run.iter().for_each(|&i| free[i] = false);
                out.push(run);
            }
        }
    }
    out
}
