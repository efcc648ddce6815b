//! Sequential RANSAC: several models from one data set, each fitted on what the earlier ones
//! left.
//!
//! Laser lines and cloud planes both fit the largest model, decide what to keep of it, take
//! those points out and start again. [`sequential_ransac`] is that loop, once: the caller
//! builds the estimator for each round's pool (so that a fast kernel can lay out the pool's
//! coordinates once per round) and says, for each model found, what to keep and which points
//! leave the pool ([`SequentialStep`]). [`ransac_sequential`] is the plain use: keep every
//! model and remove its inliers.

use super::estimator::Estimator;
use super::ransac::{ransac_with_rng, RansacParams, RansacResult};
use rand::Rng;

/// Parameters of [`ransac_sequential`] and [`sequential_ransac`].
#[derive(Debug, Clone, PartialEq)]
pub struct SequentialParams {
    /// At most this many models kept. Default 10.
    pub max_models: usize,
    /// Each model must hold at least this fraction of the original points (on top of
    /// [`RansacParams::min_inliers`]). Default 0.03.
    pub min_fraction: f64,
}

impl Default for SequentialParams {
    fn default() -> Self {
        SequentialParams { max_models: 10, min_fraction: 0.03 }
    }
}

/// One round of [`sequential_ransac`], as the caller's `accept` sees it.
#[derive(Debug, Clone, PartialEq)]
pub struct SequentialRound<'a, P, M> {
    /// The pool: the points that no earlier round took, in their original order.
    pub points: &'a [P],
    /// `original[k]` is the index in the input of `points[k]`.
    pub original: &'a [usize],
    /// RANSAC's model on the pool; its `inliers` index into `points`.
    pub fit: RansacResult<M>,
}

impl<P, M> SequentialRound<'_, P, M> {
    /// The input indices of pool positions `pool`.
    pub fn original_indices(&self, pool: &[usize]) -> Vec<usize> {
        pool.iter().map(|&k| self.original[k]).collect()
    }
}

/// What the caller makes of a round's model.
#[derive(Debug, Clone, PartialEq)]
pub enum SequentialStep<T> {
    /// Keep `output`; the pool positions `taken` leave the pool.
    Keep {
        /// What the round yields.
        output: T,
        /// Pool positions (indices into [`SequentialRound::points`]) taken out of the pool.
        taken: Vec<usize>,
    },
    /// Keep nothing, but take the pool positions `taken` out of the pool (clutter), and go on.
    Discard {
        /// Pool positions taken out of the pool.
        taken: Vec<usize>,
    },
    /// Stop the extraction.
    Stop,
}

/// The sequential RANSAC engine: fit on the pool, let `accept` decide, shrink the pool, repeat.
///
/// Every round builds the estimator for the pool with `estimator_for(pool)` and runs
/// [`ransac`](super::ransac) on it with `params`, where the minimum support is raised to
/// `⌈min_fraction · N⌉` of the `N` input points. The loop stops after `max_models` kept outputs,
/// when the pool is smaller than the minimum support, when RANSAC finds no consensus, when
/// `accept` says [`SequentialStep::Stop`], or when a round takes no point (it would repeat).
/// Outputs come in the order found. One random stream, seeded by `params.seed`, runs through
/// all rounds: the same seed gives the same outputs.
pub fn sequential_ransac<E, T>(
    points: Vec<E::Point>,
    estimator_for: impl FnMut(&[E::Point]) -> E,
    params: &RansacParams,
    sequential: &SequentialParams,
    accept: impl FnMut(SequentialRound<'_, E::Point, E::Model>) -> SequentialStep<T>,
) -> Vec<T>
where
    E: Estimator + Sync,
    E::Model: Send + Sync,
    E::Point: Sync,
{
    let mut rng = params.rng();
    sequential_ransac_with_rng(points, estimator_for, params, sequential, &mut rng, accept)
}

/// [`sequential_ransac`] drawing from a caller's generator.
pub(crate) fn sequential_ransac_with_rng<E, T, R>(
    points: Vec<E::Point>,
    mut estimator_for: impl FnMut(&[E::Point]) -> E,
    params: &RansacParams,
    sequential: &SequentialParams,
    rng: &mut R,
    mut accept: impl FnMut(SequentialRound<'_, E::Point, E::Model>) -> SequentialStep<T>,
) -> Vec<T>
where
    E: Estimator + Sync,
    E::Model: Send + Sync,
    E::Point: Sync,
    R: Rng + ?Sized,
{
    let total = points.len();
    let min_count = (sequential.min_fraction.max(0.0) * total as f64).ceil() as usize;
    let mut params = params.clone();
    params.min_inliers = params.min_inliers.max(min_count);
    let mut pool = points;
    let mut original: Vec<usize> = (0..total).collect();
    let mut mark = Vec::with_capacity(total);
    let mut out = Vec::new();
    while out.len() < sequential.max_models && pool.len() >= params.min_inliers {
        let estimator = estimator_for(&pool);
        let Some(fit) = ransac_with_rng(&pool, &estimator, &params, rng) else { break };
        let taken = match accept(SequentialRound { points: &pool, original: &original, fit }) {
            SequentialStep::Keep { output, taken } => {
                out.push(output);
                taken
            }
            SequentialStep::Discard { taken } => taken,
            SequentialStep::Stop => break,
        };
        mark.clear();
        mark.resize(pool.len(), false);
        for &k in &taken {
            if let Some(m) = mark.get_mut(k) {
                *m = true;
            }
        }
        let before = pool.len();
        let mut keep = 0;
        for k in 0..before {
            if !mark[k] {
                pool.swap(keep, k);
                original[keep] = original[k];
                keep += 1;
            }
        }
        pool.truncate(keep);
        original.truncate(keep);
        if keep == before {
            break;
        }
    }
    out
}

/// Several models by sequential RANSAC: fit, remove the inliers, repeat
/// ([`sequential_ransac`], keeping every model).
///
/// Inlier indices refer to the original `points` and `inlier_ratio` to their number; each
/// point belongs to at most one model. Models come out in the order found, which under plain
/// RANSAC scoring is usually, but not always, by size.
pub fn ransac_sequential<E>(
    points: &[E::Point],
    estimator: &E,
    params: &RansacParams,
    sequential: &SequentialParams,
) -> Vec<RansacResult<E::Model>>
where
    E: Estimator + Sync + Clone,
    E::Model: Send + Sync,
    E::Point: Sync + Clone,
{
    let total = points.len() as f64;
    sequential_ransac(
        points.to_vec(),
        |_| estimator.clone(),
        params,
        sequential,
        |round| {
            let inliers = round.original_indices(&round.fit.inliers);
            let fit = round.fit;
            let taken = fit.inliers;
            let output = RansacResult { inlier_ratio: inliers.len() as f64 / total, inliers, ..fit };
            SequentialStep::Keep { output, taken }
        },
    )
}
