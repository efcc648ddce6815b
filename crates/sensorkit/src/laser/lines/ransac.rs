//! Sequential RANSAC line extraction with the course's trial count
//! `t = ⌈log z / log(1 − wⁿ)⌉` (n = 2), on the generic engine [`crate::robust::ransac`].
//!
//! Each round fits the line with the largest consensus among the remaining points, refits it by
//! least squares, and splits its inliers into runs of neighbouring beams: each run long enough
//! is a candidate segment and leaves the pool; the points of shorter runs go back to it. The
//! rounds stop when no line has `min_points` inliers.

use super::prepare::{runs, Prepared};
use super::LineExtractionParams;
use crate::geometry::{Line2, Point2};
use crate::robust::{ransac, ransac_trials, Estimator, LineEstimator, RansacParams, Score};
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

/// The line estimator of the engine with a branch-free counting kernel for scoring: it counts
/// exactly the points with `|n·p − ρ| ≤ threshold`, as the contract requires.
#[derive(Debug, Clone, Copy, Default)]
struct ScanLineEstimator;

impl Estimator for ScanLineEstimator {
    type Point = Point2;
    type Model = Line2;

    fn sample_size(&self) -> usize {
        2
    }

    fn fit_minimal(&self, points: &[Point2], sample: &[usize]) -> Option<Line2> {
        LineEstimator.fit_minimal(points, sample)
    }

    fn residual(&self, model: &Line2, point: &Point2) -> f64 {
        model.signed_distance(point)
    }

    fn refit(&self, points: &[Point2], inliers: &[usize]) -> Option<Line2> {
        LineEstimator.refit(points, inliers)
    }

    fn score(&self, model: &Line2, points: &[Point2], threshold: f64, msac: bool) -> Score {
        let (c, s) = (model.alpha.cos(), model.alpha.sin());
        if msac {
            return LineEstimator.score(model, points, threshold, msac);
        }
        let inliers = points.iter().map(|p| usize::from((p.x * c + p.y * s - model.rho).abs() <= threshold)).sum();
        Score { inliers, cost: 0.0 }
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
            runs(prep, &inliers).into_iter().partition(|r| r.len() >= min_points);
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
