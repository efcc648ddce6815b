//! Sequential RANSAC line extraction with the course's trial count
//! `t = ⌈log z / log(1 − wⁿ)⌉` (n = 2), on the generic engine [`crate::robust::ransac`].
//!
//! Each round fits the line with the largest consensus among the remaining points, refits it by
//! least squares, and splits its inliers into runs of neighbouring beams: each run long enough
//! is a candidate segment and leaves the pool; the points of shorter runs go back to it. The
//! rounds stop when no line has `min_points` inliers.

use super::fit::Moments;
use super::prepare::{runs, Prepared};
use super::LineExtractionParams;
use crate::geometry::Point2;
use crate::robust::{ransac, ransac_trials, Estimator, RansacParams, Score};
use rand::SeedableRng;

/// RANSAC line options.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RansacLineParams {
    /// Acceptable probability z of missing a line. Default 0.01.
    pub failure_probability: f64,
    /// Assumed fraction w of the points on the line being sought. Default 0.05, so that
    /// `t = ⌈log 0.01 / log(1 − 0.05²)⌉ = 1840`, capped by `max_trials`.
    pub inlier_fraction: f64,
    /// Upper bound on trials per line. Default 1000.
    pub max_trials: usize,
    /// Inlier distance as a fraction of the shared threshold. Default 0.6 (3σ at the defaults).
    pub threshold_fraction: f64,
    /// Seed of the sampler (the same seed gives the same lines). Default 0.
    pub seed: u64,
}

impl Default for RansacLineParams {
    fn default() -> Self {
        RansacLineParams {
            failure_probability: 0.01,
            inlier_fraction: 0.05,
            max_trials: 1000,
            threshold_fraction: 0.6,
            seed: 0,
        }
    }
}

impl RansacLineParams {
    /// The course's trial count `⌈log z / log(1 − w²)⌉`, capped by `max_trials`.
    pub fn trials(&self) -> usize {
        ransac_trials(self.inlier_fraction, 2, self.failure_probability, self.max_trials)
    }
}

/// A line as a unit normal and offset, `n·p = d`: hypotheses need no trigonometry.
#[derive(Debug, Clone, Copy, PartialEq)]
struct NormalLine {
    nx: f64,
    ny: f64,
    d: f64,
}

/// The scan-line estimator of the engine: two-point hypotheses as normals (no trigonometry), a
/// TLS refit from moments, and a branch-free counting kernel that counts exactly the points with
/// `|n·p − d| ≤ threshold`, as the contract requires.
#[derive(Debug, Clone, Copy, Default)]
struct ScanLineEstimator;

impl Estimator for ScanLineEstimator {
    type Point = Point2;
    type Model = NormalLine;

    fn sample_size(&self) -> usize {
        2
    }

    fn fit_minimal(&self, points: &[Point2], sample: &[usize]) -> Option<NormalLine> {
        let (a, b) = (points[sample[0]], points[sample[1]]);
        let (ex, ey) = (b.x - a.x, b.y - a.y);
        let len = ex.hypot(ey);
        if !(len > 1e-12 && len.is_finite()) {
            return None;
        }
        let (nx, ny) = (-ey / len, ex / len);
        Some(NormalLine { nx, ny, d: nx * a.x + ny * a.y })
    }

    fn residual(&self, model: &NormalLine, point: &Point2) -> f64 {
        model.nx * point.x + model.ny * point.y - model.d
    }

    fn refit(&self, points: &[Point2], inliers: &[usize]) -> Option<NormalLine> {
        let mut m = Moments::default();
        inliers.iter().for_each(|&i| m.add(&points[i]));
        m.normal().map(|(nx, ny, d)| NormalLine { nx, ny, d })
    }

    fn score(&self, model: &NormalLine, points: &[Point2], threshold: f64, msac: bool) -> Score {
        let t2 = threshold * threshold;
        let (nx, ny, d) = (model.nx, model.ny, model.d);
        if msac {
            let cost = points.iter().map(|p| (nx * p.x + ny * p.y - d).powi(2).min(t2)).sum();
            let inliers = points.iter().filter(|p| (nx * p.x + ny * p.y - d).abs() <= threshold).count();
            return Score { inliers, cost };
        }
        // Four independent counters so that the loop vectorises.
        let mut counts = [0u64; 4];
        let chunks = points.chunks_exact(4);
        let rest = chunks.remainder();
        for c in chunks {
            for (k, p) in c.iter().enumerate() {
                counts[k] += u64::from((nx * p.x + ny * p.y - d).abs() <= threshold);
            }
        }
        let tail = rest.iter().filter(|p| (nx * p.x + ny * p.y - d).abs() <= threshold).count();
        Score { inliers: counts.iter().sum::<u64>() as usize + tail, cost: 0.0 }
    }
}

/// The candidate point sets of sequential RANSAC.
pub fn candidates(prep: &Prepared, params: &LineExtractionParams) -> Vec<Vec<usize>> {
    let p = &params.ransac;
    let min_points = params.min_points.max(2);
    let threshold = p.threshold_fraction * prep.threshold;
    let engine = RansacParams {
        threshold,
        max_trials: p.trials(),
        adaptive: false,
        min_inliers: min_points,
        refit_iterations: 2,
        ..Default::default()
    };
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(p.seed);
    let mut pool: Vec<usize> = (0..prep.points.len()).collect();
    let mut out = Vec::new();
    let mut sub: Vec<Point2> = Vec::with_capacity(pool.len());
    while pool.len() >= min_points {
        sub.clear();
        sub.extend(pool.iter().map(|&i| prep.points[i].point));
        let Some(fit) = ransac(&sub, &ScanLineEstimator, &engine, &mut rng) else { break };
        let inliers: Vec<usize> = fit.inliers.iter().map(|&k| pool[k]).collect();
        let (long, _short): (Vec<Vec<usize>>, Vec<Vec<usize>>) =
            runs(prep, &inliers, params.max_skipped).into_iter().partition(|r| r.len() >= min_points);
        // Without any run long enough the line is clutter: its inliers leave the pool so that
        // the rounds progress; otherwise only the accepted runs leave it.
        let taken: Vec<usize> = if long.is_empty() { inliers } else { long.iter().flatten().copied().collect() };
        let mut mark = vec![false; prep.points.len()];
        taken.iter().for_each(|&i| mark[i] = true);
        pool.retain(|&i| !mark[i]);
        out.extend(long);
    }
    out
}
