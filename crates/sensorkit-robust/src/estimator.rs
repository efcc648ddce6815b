//! The estimator contract that the RANSAC engine is generic over.

/// The score of one model hypothesis on a data set.
///
/// `inliers` counts the points with `|residual| ≤ threshold`; `cost` is the MSAC cost
/// `Σ min(r², t²)` (only filled when MSAC scoring is asked for; 0 otherwise).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Score {
    /// Number of points within the threshold.
    pub inliers: usize,
    /// MSAC cost `Σ min(r², t²)` over all points (0 under plain RANSAC scoring).
    pub cost: f64,
}

/// A model family that RANSAC can hypothesise from minimal samples and refine from inliers.
///
/// The engine only draws sample indices, asks for the models through them, scores each with
/// [`Estimator::residual`] and, at the end, asks for a least-squares refit from the inliers.
/// `fit_minimal` pushes every model a minimal sample admits: one for a line, a plane or a
/// circle, up to three for the 7-point fundamental matrix, up to four for P3P. It pushes none
/// for a degenerate sample (two identical points for a line, three collinear points for a
/// plane); the engine counts the trial as degenerate and moves on. Every model pushed is
/// scored; a sample counts as one trial however many models it gave.
///
/// [`Estimator::score`] and [`Estimator::score_batch`] have defaults built on `residual`;
/// estimators over large clouds override `score_batch` with a kernel that scores several
/// hypotheses in one pass over the data. An override must count exactly the points whose
/// `|residual| ≤ threshold`, so that the numbers do not depend on the kernel.
pub trait Estimator {
    /// One data point (a 2D point, a 3D point, …).
    type Point;
    /// The fitted model.
    type Model: Clone;

    /// Number of points in a minimal sample (2 for a line, 3 for a plane or a circle).
    fn sample_size(&self) -> usize;

    /// Appends to `models` every model through the points `points[sample[i]]` (none when the
    /// sample is degenerate). `sample.len() == self.sample_size()` and its indices are
    /// distinct; `models` may hold models of earlier samples, which must be left as they are.
    fn fit_minimal(&self, points: &[Self::Point], sample: &[usize], models: &mut Vec<Self::Model>);

    /// The residual of one point (a distance, in the data's units; its sign is ignored).
    fn residual(&self, model: &Self::Model, point: &Self::Point) -> f64;

    /// The least-squares model through `points[inliers[i]]`, or `None` when they are degenerate.
    fn refit(&self, points: &[Self::Point], inliers: &[usize]) -> Option<Self::Model>;

    /// The score of `model` on `points` with inlier threshold `threshold`.
    ///
    /// The MSAC cost is accumulated only when `msac` is true.
    fn score(&self, model: &Self::Model, points: &[Self::Point], threshold: f64, msac: bool) -> Score {
        let t2 = threshold * threshold;
        let mut score = Score::default();
        for p in points {
            let r = self.residual(model, p).abs();
            if r <= threshold {
                score.inliers += 1;
            }
            if msac {
                score.cost += (r * r).min(t2);
            }
        }
        score
    }

    /// The scores of several hypotheses, `out[k] = score(models[k])`.
    ///
    /// `beat` is the inlier count to beat (0 when every score is wanted exactly): a model that
    /// cannot reach `beat` inliers may be abandoned early and given any count below `beat`.
    /// When `beat > 0`, a model that cannot have more inliers than an earlier, fully counted
    /// model of the same batch may also be abandoned and given any count not above that
    /// model's (ties keep the earlier model). Neither can change the outcome of the search.
    /// The default scores every model fully, one after the other (in parallel with the
    /// `parallel` feature).
    fn score_batch(
        &self,
        models: &[Self::Model],
        points: &[Self::Point],
        threshold: f64,
        msac: bool,
        beat: usize,
    ) -> Vec<Score>
    where
        Self: Sync,
        Self::Model: Sync,
        Self::Point: Sync,
    {
        let _ = beat;
        #[cfg(feature = "parallel")]
        {
            use rayon::prelude::*;
            models.par_iter().map(|m| self.score(m, points, threshold, msac)).collect()
        }
        #[cfg(not(feature = "parallel"))]
        {
            models.iter().map(|m| self.score(m, points, threshold, msac)).collect()
        }
    }
}

/// For f32 inlier kernels: the largest f32 not above `t`, so that for any f32 `r`:
/// `r ≤ t` ⇔ `r ≤ threshold32(t)`.
pub fn threshold32(t: f64) -> f32 {
    let t32 = t as f32;
    if f64::from(t32) > t && t32 > 0.0 {
        f32::from_bits(t32.to_bits() - 1)
    } else {
        t32
    }
}
