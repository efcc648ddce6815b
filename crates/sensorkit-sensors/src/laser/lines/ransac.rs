//! Sequential RANSAC line extraction with the course's trial count
//! `t = ⌈log z / log(1 − wⁿ)⌉` (n = 2), on the engine's one sequential loop [`sensorkit_robust::sequential_ransac`].
//!
//! Each round fits the line with the largest consensus among the remaining points, refits it by
//! least squares, and splits its inliers into runs of neighbouring beams: each run long enough
//! is a candidate segment and leaves the pool; the points of shorter runs go back to it. The
//! rounds stop when no line has `min_points` inliers.

use super::fit::Moments;
use super::prepare::{runs, Prepared};
use super::LineExtractionParams;
use sensorkit_core::geometry::Point2;
use sensorkit_robust::{
    ransac_trials, sequential_ransac, Estimator, RansacParams, Score, SequentialParams, SequentialStep,
};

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

/// Points scored per step of the counting kernel; after each step, hypotheses that can no
/// longer win are dropped.
const CHUNK: usize = 64;

/// A line as a unit normal and offset, `n·p = d`: hypotheses need no trigonometry.
#[derive(Debug, Clone, Copy, PartialEq)]
struct NormalLine {
    nx: f64,
    ny: f64,
    d: f64,
}

impl NormalLine {
    /// `(nx, ny, d)` in f32, the precision of the counting kernel.
    fn coefficients(&self) -> [f32; 3] {
        [self.nx as f32, self.ny as f32, self.d as f32]
    }
}

/// The residual `n·p − d` in f32, in the operation order of the kernel.
fn residual32(c: &[f32; 3], x: f32, y: f32) -> f32 {
    c[0] * x + c[1] * y - c[2]
}

/// Number of points `(xs[i], ys[i])` with `|residual32| ≤ t`; branch-free, so it vectorises.
fn count_within(xs: &[f32], ys: &[f32], c: &[f32; 3], t: f32) -> usize {
    let mut count = 0u32;
    for (&x, &y) in xs.iter().zip(ys) {
        count += u32::from(residual32(c, x, y).abs() <= t);
    }
    count as usize
}

/// The scan-line estimator of the engine: two-point hypotheses as normals (no trigonometry), a
/// TLS refit from moments, and a counting kernel over the f32 coordinates `xs`, `ys`, which
/// mirror the points handed to the engine (structure of arrays, built once per round by
/// [`ScanLineEstimator::new`]).
///
/// The residual is evaluated in f32, by the kernel and by [`Estimator::residual`] alike, so the
/// kernel counts exactly the points with `|residual| ≤ threshold`, as the contract requires
/// (f32 resolves 1 µm at 8 m, far below the centimetre threshold).
#[derive(Debug, Clone)]
struct ScanLineEstimator {
    xs: Vec<f32>,
    ys: Vec<f32>,
}

impl ScanLineEstimator {
    /// The estimator for a round's pool of points.
    fn new(points: &[Point2]) -> Self {
        ScanLineEstimator {
            xs: points.iter().map(|q| q.x as f32).collect(),
            ys: points.iter().map(|q| q.y as f32).collect(),
        }
    }
}

impl Estimator for ScanLineEstimator {
    type Point = Point2;
    type Model = NormalLine;

    fn sample_size(&self) -> usize {
        2
    }

    fn fit_minimal(&self, points: &[Point2], sample: &[usize], models: &mut Vec<NormalLine>) {
        let (a, b) = (points[sample[0]], points[sample[1]]);
        let (ex, ey) = (b.x - a.x, b.y - a.y);
        let len = (ex * ex + ey * ey).sqrt();
        if len > 1e-12 && len.is_finite() {
            let (nx, ny) = (-ey / len, ex / len);
            models.push(NormalLine { nx, ny, d: nx * a.x + ny * a.y });
        }
    }

    fn residual(&self, model: &NormalLine, point: &Point2) -> f64 {
        f64::from(residual32(&model.coefficients(), point.x as f32, point.y as f32))
    }

    fn refit(&self, points: &[Point2], inliers: &[usize]) -> Option<NormalLine> {
        let mut m = Moments::default();
        inliers.iter().for_each(|&i| m.add(&points[i]));
        m.normal().map(|(nx, ny, d)| NormalLine { nx, ny, d })
    }

    fn score_batch(
        &self,
        models: &[NormalLine],
        points: &[Point2],
        threshold: f64,
        msac: bool,
        beat: usize,
    ) -> Vec<Score> {
        let (xs, ys) = (&self.xs[..], &self.ys[..]);
        let n = points.len();
        if msac || xs.len() != n || ys.len() != n {
            return models.iter().map(|m| self.score(m, points, threshold, msac)).collect();
        }
        let t = sensorkit_robust::threshold32(threshold);
        // The count a hypothesis must reach to matter: `beat`, or one more than the best fully
        // counted hypothesis of this batch (ties keep the earlier one).
        let mut need = beat;
        models
            .iter()
            .map(|m| {
                let c = m.coefficients();
                let mut count = 0;
                let mut start = 0;
                while start < n {
                    let end = (start + CHUNK).min(n);
                    count += count_within(&xs[start..end], &ys[start..end], &c, t);
                    start = end;
                    if count + (n - end) < need {
                        break; // abandoned: cannot win; its count stays below `need`
                    }
                }
                if beat > 0 && start == n && count >= need {
                    need = count + 1;
                }
                Score { inliers: count, cost: 0.0 }
            })
            .collect()
    }
}

/// The candidate point sets of sequential RANSAC, on the engine's loop
/// [`sequential_ransac`]: each line's inliers split into runs of neighbouring beams; the runs
/// long enough are candidates and leave the pool. Without any run long enough the line is
/// clutter: its inliers leave the pool so that the rounds progress.
pub fn candidates(prep: &Prepared, params: &LineExtractionParams, p: &RansacLineParams) -> Vec<Vec<usize>> {
    let min_points = params.min_points.max(2);
    let threshold = p.threshold_fraction * prep.threshold;
    let engine = RansacParams {
        threshold,
        max_trials: p.trials(),
        adaptive: false,
        min_inliers: min_points,
        refit_iterations: 2,
        seed: p.seed,
        ..Default::default()
    };
    let sequential = SequentialParams { max_models: usize::MAX, min_fraction: 0.0 };
    let points: Vec<Point2> = prep.points.iter().map(|q| q.point).collect();
    let rounds = sequential_ransac(points, ScanLineEstimator::new, &engine, &sequential, |round| {
        // Pool positions are positions in `prep.points`, in beam order.
        let inliers = round.original_indices(&round.fit.inliers);
        let long: Vec<Vec<usize>> =
            runs(prep, &inliers, params.max_skipped).into_iter().filter(|r| r.len() >= min_points).collect();
        if long.is_empty() {
            return SequentialStep::Discard { taken: round.fit.inliers };
        }
        let mut taken: Vec<usize> = long.iter().flatten().copied().collect();
        // Back from positions in `prep.points` to pool positions (both increase together).
        taken.sort_unstable();
        let taken = pool_positions(round.original, &taken);
        SequentialStep::Keep { output: long, taken }
    });
    rounds.into_iter().flatten().collect()
}

/// The pool positions of the sorted original indices `wanted` (`original` increases).
fn pool_positions(original: &[usize], wanted: &[usize]) -> Vec<usize> {
    let mut out = Vec::with_capacity(wanted.len());
    let mut k = 0;
    for &w in wanted {
        while k < original.len() && original[k] < w {
            k += 1;
        }
        if k < original.len() && original[k] == w {
            out.push(k);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    #[test]
    fn kernel_counts_exactly_what_the_residual_says_and_abandons_only_losers() {
        // Seed 3 (also checked by hand with seeds 0..20): 203 points, a third of them on
        // y = 0.5 x + 1 with 1 cm noise (boundary cases), the rest uniform in a 10 m box.
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let points: Vec<Point2> = (0..203)
            .map(|i| {
                let x: f64 = rng.random_range(-5.0..5.0);
                let y = if i % 3 == 0 {
                    0.5 * x + 1.0 + rng.random_range(-0.01..0.01)
                } else {
                    rng.random_range(-5.0..5.0)
                };
                Point2::new(x, y)
            })
            .collect();
        let est = ScanLineEstimator::new(&points);
        // Every fourth hypothesis through two points of the line, the others through two others.
        let pairs = (0..16).map(|k: usize| if k % 4 == 0 { [3 * k, 3 * k + 30] } else { [3 * k + 1, 5 * k + 50] });
        let mut models: Vec<NormalLine> = Vec::new();
        pairs.for_each(|pair| est.fit_minimal(&points, &pair, &mut models));
        assert_eq!(models.len(), 16);
        let t = 0.006;
        let exact: Vec<usize> =
            models.iter().map(|m| points.iter().filter(|p| est.residual(m, p).abs() <= t).count()).collect();
        let full: Vec<usize> = est.score_batch(&models, &points, t, false, 0).iter().map(|s| s.inliers).collect();
        assert_eq!(full, exact);
        assert!(exact.iter().any(|&c| c > 30), "some hypothesis lies on the line: {exact:?}");
        // With a count to beat, a hypothesis is exact or below what it needed to win; the winner
        // (first with the most inliers) and its count are unchanged.
        for beat in [1, 10, 40, 200] {
            let scores: Vec<usize> =
                est.score_batch(&models, &points, t, false, beat).iter().map(|s| s.inliers).collect();
            let mut need = beat;
            for (k, (&s, &e)) in scores.iter().zip(&exact).enumerate() {
                assert!(s == e || (s < need && e < need), "beat {beat}, model {k}: {s} vs {e}");
                if e >= need {
                    need = e + 1;
                }
            }
            let winner = |c: &[usize]| {
                (0..c.len()).fold(None, |b: Option<usize>, k| match b {
                    Some(j) if c[j] >= c[k] => Some(j),
                    _ if c[k] >= beat => Some(k),
                    _ => b,
                })
            };
            assert_eq!(winner(&scores), winner(&exact), "beat {beat}");
        }
    }
}
