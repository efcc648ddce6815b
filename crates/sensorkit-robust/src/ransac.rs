//! The RANSAC engine: hypothesise from minimal samples, score, stop adaptively, refit.

use super::estimator::{Estimator, Score};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Number of hypotheses drawn and scored together. A constant, so that the random stream, and
/// therefore the result, does not depend on the machine or on the `parallel` feature.
const BATCH: usize = 16;

/// How hypotheses are ranked.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Scoring {
    /// Plain RANSAC: the model with the most inliers wins.
    #[default]
    Ransac,
    /// MSAC (Torr and Zisserman 2000): the model with the lowest `Σ min(r², t²)` wins, so that
    /// among models with the same support the tighter one is kept.
    Msac,
}

/// Why the RANSAC loop stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StopReason {
    /// The adaptive rule was met: with the best inlier ratio so far, the trials run give at
    /// least the asked confidence of having drawn one all-inlier sample.
    Confident,
    /// The consensus set reached the configured consensus threshold `th` (the course's rule).
    ConsensusReached,
    /// The maximum number of trials was run.
    MaxTrials,
}

/// Parameters of [`ransac`].
#[derive(Debug, Clone, PartialEq)]
pub struct RansacParams {
    /// Inlier threshold on `|residual|`, in the residual's units (m for distances). Default 0.01.
    pub threshold: f64,
    /// Ranking of hypotheses. Default [`Scoring::Ransac`].
    pub scoring: Scoring,
    /// Maximum number of trials `t`. Default 1000.
    pub max_trials: usize,
    /// Adaptive stopping: re-estimate the inlier ratio `w` whenever a better model appears and
    /// stop after [`ransac_trials`]`(w, n, 1 − confidence)` trials. Default true.
    pub adaptive: bool,
    /// Probability `p` of drawing at least one all-inlier sample, for adaptive stopping.
    /// Default 0.99.
    pub confidence: f64,
    /// The course's consensus rule: accept as soon as a model has at least this many inliers;
    /// when set and never reached, the search fails (`None`) after `max_trials`. Adaptive
    /// stopping does not apply when it is set. Default `None`.
    pub consensus_threshold: Option<usize>,
    /// A model needs at least this many inliers (and never fewer than the sample size) to be
    /// returned. Default 0.
    pub min_inliers: usize,
    /// Least-squares refits of the best model from its inliers; each is kept only when it scores
    /// no worse than the model it replaces. Default 2.
    pub refit_iterations: usize,
    /// Seed of the sampler (`ChaCha8Rng::seed_from_u64(seed)`): the same seed gives the same
    /// result. Default 0.
    pub seed: u64,
}

impl Default for RansacParams {
    fn default() -> Self {
        RansacParams {
            threshold: 0.01,
            scoring: Scoring::Ransac,
            max_trials: 1000,
            adaptive: true,
            confidence: 0.99,
            consensus_threshold: None,
            min_inliers: 0,
            refit_iterations: 2,
            seed: 0,
        }
    }
}

impl RansacParams {
    /// The sampler of `seed`.
    pub(crate) fn rng(&self) -> ChaCha8Rng {
        ChaCha8Rng::seed_from_u64(self.seed)
    }
}

/// The outcome of [`ransac`].
#[derive(Debug, Clone, PartialEq)]
pub struct RansacResult<M> {
    /// The best model (after the least-squares refit when it helped).
    pub model: M,
    /// Indices of the points within the threshold of `model`, increasing.
    pub inliers: Vec<usize>,
    /// Number of minimal samples drawn (degenerate ones included; a sample that gave several
    /// models counts once).
    pub trials: usize,
    /// Number of those samples that gave no model (degenerate).
    pub degenerate_trials: usize,
    /// `inliers.len() / points.len()`.
    pub inlier_ratio: f64,
    /// The score of `model`.
    pub score: Score,
    /// Why the loop stopped.
    pub stop_reason: StopReason,
}

/// Number of RANSAC trials needed to draw, with probability `1 − z`, at least one sample of
/// `n` inliers when a fraction `w` of the points are inliers.
///
/// ```text
/// k = ⌈ log z / log(1 − wⁿ) ⌉,  clamped to [1, max_trials]
/// ```
///
/// `w ≥ 1` gives 1 and `z ≥ 1` gives 1. When `wⁿ` is 0 (or so small that `1 − wⁿ` rounds to 1),
/// or `w`, `z` are NaN, or `z ≤ 0`, the formula cannot answer and the result is `max_trials`.
/// Never infinite, never NaN.
///
/// ```
/// use sensorkit::robust::ransac_trials;
/// // The course's table: 1 % inliers, lines (n = 2), 95 % confidence.
/// assert_eq!(ransac_trials(0.01, 2, 0.05, 100_000), 29956);
/// assert_eq!(ransac_trials(0.5, 3, 0.01, 1000), 35);
/// ```
pub fn ransac_trials(w: f64, n: usize, z: f64, max_trials: usize) -> usize {
    let max_trials = max_trials.max(1);
    if w.is_nan() || z.is_nan() || z <= 0.0 {
        return max_trials;
    }
    if w >= 1.0 || z >= 1.0 || n == 0 {
        return 1;
    }
    let exponent = i32::try_from(n).unwrap_or(i32::MAX);
    let good = w.max(0.0).powi(exponent);
    let miss = 1.0 - good;
    if !(miss < 1.0) {
        return max_trials;
    }
    let k = (z.ln() / miss.ln()).ceil();
    if !(k.is_finite()) || k >= max_trials as f64 {
        max_trials
    } else {
        (k as usize).max(1)
    }
}

/// Whether score `a` beats score `b` under `scoring` (ties keep the earlier model).
fn better(a: &Score, b: &Score, scoring: Scoring) -> bool {
    match scoring {
        Scoring::Ransac => a.inliers > b.inliers,
        Scoring::Msac => a.cost < b.cost,
    }
}

/// Below this many points an index is drawn by multiply-shift (see [`draw_sample`]).
const FAST_DRAW_LIMIT: usize = 1 << 16;

/// Draws `n` distinct indices below `len` and appends them to `out` (repeats are redrawn; `n`
/// is small).
///
/// Below [`FAST_DRAW_LIMIT`] points each index is `⌊u · len / 2³²⌋` for one 32-bit draw `u`
/// (multiply-shift: one draw, no rejection), whose bias, below `len / 2³² < 2⁻¹⁶` relative, no
/// RANSAC can notice; larger sets use the unbiased range draw.
fn draw_sample<R: Rng + ?Sized>(rng: &mut R, len: usize, n: usize, out: &mut Vec<usize>) {
    let start = out.len();
    while out.len() - start < n {
        let i = if len < FAST_DRAW_LIMIT {
            ((u64::from(rng.next_u32()) * len as u64) >> 32) as usize
        } else {
            rng.random_range(0..len)
        };
        if !out[start..].contains(&i) {
            out.push(i);
        }
    }
}

/// Indices of the points within `threshold` of `model`.
pub(crate) fn inlier_indices<E: Estimator>(
    est: &E,
    model: &E::Model,
    points: &[E::Point],
    threshold: f64,
) -> Vec<usize> {
    points.iter().enumerate().filter(|(_, p)| est.residual(model, p).abs() <= threshold).map(|(i, _)| i).collect()
}

/// Robust model fitting by random sample consensus (Fischler and Bolles 1981).
///
/// Each trial draws `n = estimator.sample_size()` distinct points, fits the models through
/// them ([`Estimator::fit_minimal`]: none, one, or several) and scores each ([`Scoring`]). With `adaptive`, the inlier ratio `w` of the best model so far sets the
/// number of trials `k = ⌈log(1 − p) / log(1 − wⁿ)⌉` ([`ransac_trials`]); with
/// `consensus_threshold = Some(th)` the loop accepts the first model with `th` inliers. The
/// winner is refitted by least squares on its inliers ([`Estimator::refit`]).
///
/// Returns `None` when there is no consensus: fewer points than `n`, only degenerate samples,
/// no model with `max(n, min_inliers)` inliers, a consensus threshold never reached, or a
/// threshold that is not a finite positive number. The same `params.seed` gives the same result.
///
/// ```
/// use sensorkit::geometry::Point2;
/// use sensorkit::robust::{ransac, LineEstimator, RansacParams};
///
/// // Points on y = 1, and one outlier.
/// let mut points: Vec<Point2> = (0..20).map(|i| Point2::new(i as f64 * 0.1, 1.0)).collect();
/// points.push(Point2::new(0.5, 3.0));
/// let params = RansacParams { seed: 7, ..Default::default() };
/// let fit = ransac(&points, &LineEstimator, &params).unwrap();
/// assert_eq!(fit.inliers.len(), 20);
/// assert!((fit.model.rho - 1.0).abs() < 1e-9);
/// ```
pub fn ransac<E>(points: &[E::Point], estimator: &E, params: &RansacParams) -> Option<RansacResult<E::Model>>
where
    E: Estimator + Sync,
    E::Model: Send + Sync,
    E::Point: Sync,
{
    ransac_with_rng(points, estimator, params, &mut params.rng())
}

/// [`ransac`] drawing from a caller's generator (`params.seed` is not used), for loops that run
/// one random stream through several searches.
pub(crate) fn ransac_with_rng<E, R>(
    points: &[E::Point],
    estimator: &E,
    params: &RansacParams,
    rng: &mut R,
) -> Option<RansacResult<E::Model>>
where
    E: Estimator + Sync,
    E::Model: Send + Sync,
    E::Point: Sync,
    R: Rng + ?Sized,
{
    let n = estimator.sample_size();
    if n == 0 || points.len() < n || !(params.threshold > 0.0 && params.threshold.is_finite()) {
        return None;
    }
    let max_trials = params.max_trials.max(1);
    let z = 1.0 - params.confidence;
    let mut needed = max_trials;
    let mut trials = 0;
    let mut degenerate = 0;
    let mut best: Option<(E::Model, Score)> = None;
    let mut stop = StopReason::MaxTrials;
    let msac = params.scoring == Scoring::Msac;
    let mut samples = Vec::with_capacity(n * BATCH);
    // Buffers reused by every batch: the hypotheses, and how many each trial gave.
    let mut models: Vec<E::Model> = Vec::with_capacity(BATCH);
    let mut fitted = [0usize; BATCH];
    'search: while trials < needed {
        let batch = BATCH.min(needed - trials);
        // All samples of the batch first, then the fits, which are independent of each other.
        samples.clear();
        for _ in 0..batch {
            draw_sample(rng, points.len(), n, &mut samples);
        }
        models.clear();
        for (count, sample) in fitted.iter_mut().zip(samples.chunks_exact(n)) {
            let before = models.len();
            estimator.fit_minimal(points, sample, &mut models);
            *count = models.len().saturating_sub(before);
        }
        // Under plain RANSAC a hypothesis only matters if it can beat the best so far.
        let beat = match (params.scoring, &best) {
            (Scoring::Ransac, Some((_, s))) => s.inliers + 1,
            _ => 0,
        };
        let scores = estimator.score_batch(&models, points, params.threshold, msac, beat);
        let mut scored = models.drain(..).zip(scores);
        for &count in &fitted[..batch] {
            trials += 1;
            if count == 0 {
                degenerate += 1;
            }
            // Every model of the sample competes, in the order the estimator gave them.
            for (model, score) in scored.by_ref().take(count) {
                if best.as_ref().is_none_or(|(_, b)| better(&score, b, params.scoring)) {
                    best = Some((model, score));
                    if params.adaptive && params.consensus_threshold.is_none() {
                        let w = score.inliers as f64 / points.len() as f64;
                        needed = ransac_trials(w, n, z, max_trials);
                    }
                }
            }
            let best_inliers = best.as_ref().map_or(0, |(_, s)| s.inliers);
            if params.consensus_threshold.is_some_and(|th| best_inliers >= th) {
                stop = StopReason::ConsensusReached;
                break 'search;
            }
            if trials >= needed {
                stop = if needed < max_trials { StopReason::Confident } else { StopReason::MaxTrials };
                break 'search;
            }
        }
    }
    if params.consensus_threshold.is_some() && stop != StopReason::ConsensusReached {
        return None;
    }
    let (mut model, mut score) = best?;
    let mut inliers = inlier_indices(estimator, &model, points, params.threshold);
    for _ in 0..params.refit_iterations {
        let Some(refit) = estimator.refit(points, &inliers) else { break };
        let refit_score = estimator.score(&refit, points, params.threshold, msac);
        if better(&score, &refit_score, params.scoring) {
            break;
        }
        let refit_inliers = inlier_indices(estimator, &refit, points, params.threshold);
        let unchanged = refit_inliers == inliers;
        (model, score, inliers) = (refit, refit_score, refit_inliers);
        if unchanged {
            break;
        }
    }
    if inliers.len() < n.max(params.min_inliers) {
        return None;
    }
    Some(RansacResult {
        model,
        inlier_ratio: inliers.len() as f64 / points.len() as f64,
        inliers,
        trials,
        degenerate_trials: degenerate,
        score,
        stop_reason: stop,
    })
}
