//! The plane estimator over f32 cloud points, with a batched scoring kernel.

use nalgebra::{Matrix3, Vector3};
use sensorkit_core::geometry::{Plane3, Point3};
use sensorkit_robust::{plane_from_scatter, Estimator, Score};

/// Points per block: the block is transposed to three f32 arrays (3 KiB) that stay in L1
/// while every hypothesis of the batch is scored against it.
const BLOCK: usize = 256;
/// Blocks per work unit; the unit is also the granularity of the `parallel` feature.
const UNIT: usize = 16 * BLOCK;

/// RANSAC plane model over cloud points `[x, y, z]` (f32); the residual is the signed
/// distance `n·p + d`, evaluated in f32.
///
/// Scoring transposes blocks of the cloud to structure-of-arrays form and scores a whole
/// batch of hypotheses per block, so that the cloud is read once per batch rather than once
/// per hypothesis. Counts are exact: a point is an inlier exactly when `|residual| ≤ t`, as
/// for [`Estimator::residual`]. Sums are taken in a fixed order, so the `parallel` feature
/// gives the same numbers.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct CloudPlaneEstimator;

/// `(nx, ny, nz, d)` in f32.
fn coefficients(p: &Plane3) -> [f32; 4] {
    let n = p.normal;
    [n.x as f32, n.y as f32, n.z as f32, p.d as f32]
}

/// The residual in f32, in the same operation order as the kernel.
fn residual32(c: &[f32; 4], x: f32, y: f32, z: f32) -> f32 {
    c[0] * x + c[1] * y + c[2] * z + c[3]
}

/// Scores every hypothesis on one block of points (already transposed).
fn score_block(xs: &[f32], ys: &[f32], zs: &[f32], coefs: &[[f32; 4]], t: f32, msac: bool, out: &mut [(usize, f64)]) {
    let n = xs.len();
    let (xs, ys, zs) = (&xs[..n], &ys[..n], &zs[..n]);
    let t2 = t * t;
    for (c, o) in coefs.iter().zip(out.iter_mut()) {
        let mut count = 0u32;
        for i in 0..n {
            let r = residual32(c, xs[i], ys[i], zs[i]);
            count += u32::from(r.abs() <= t);
        }
        o.0 += count as usize;
    }
    if !msac {
        return;
    }
    for (c, o) in coefs.iter().zip(out.iter_mut()) {
        {
            // Eight interleaved partial sums: vectorizable and in a fixed order.
            let mut acc = [0f32; 8];
            let full = n / 8 * 8;
            for base in (0..full).step_by(8) {
                for (l, a) in acc.iter_mut().enumerate() {
                    let i = base + l;
                    let r = residual32(c, xs[i], ys[i], zs[i]);
                    *a += (r * r).min(t2);
                }
            }
            for i in full..n {
                let r = residual32(c, xs[i], ys[i], zs[i]);
                acc[0] += (r * r).min(t2);
            }
            o.1 += acc.iter().map(|&a| f64::from(a)).sum::<f64>();
        }
    }
}

/// Scores every hypothesis on one work unit of points.
fn score_unit(points: &[[f32; 3]], coefs: &[[f32; 4]], t: f32, msac: bool) -> Vec<(usize, f64)> {
    let mut out = vec![(0usize, 0f64); coefs.len()];
    let mut xs = [0f32; BLOCK];
    let mut ys = [0f32; BLOCK];
    let mut zs = [0f32; BLOCK];
    for block in points.chunks(BLOCK) {
        for (i, p) in block.iter().enumerate() {
            xs[i] = p[0];
            ys[i] = p[1];
            zs[i] = p[2];
        }
        let n = block.len();
        score_block(&xs[..n], &ys[..n], &zs[..n], coefs, t, msac, &mut out);
    }
    out
}

impl Estimator for CloudPlaneEstimator {
    type Point = [f32; 3];
    type Model = Plane3;

    fn sample_size(&self) -> usize {
        3
    }

    fn fit_minimal(&self, points: &[[f32; 3]], sample: &[usize], models: &mut Vec<Plane3>) {
        let p = |i: usize| Point3::new(f64::from(points[i][0]), f64::from(points[i][1]), f64::from(points[i][2]));
        models.extend(Plane3::from_points(&p(sample[0]), &p(sample[1]), &p(sample[2])));
    }

    fn residual(&self, model: &Plane3, point: &[f32; 3]) -> f64 {
        f64::from(residual32(&coefficients(model), point[0], point[1], point[2]))
    }

    fn refit(&self, points: &[[f32; 3]], inliers: &[usize]) -> Option<Plane3> {
        pca_plane(points, inliers).map(|f| f.plane)
    }

    fn score(&self, model: &Plane3, points: &[[f32; 3]], threshold: f64, msac: bool) -> Score {
        self.score_batch(std::slice::from_ref(model), points, threshold, msac, 0)[0]
    }

    fn score_batch(
        &self,
        models: &[Plane3],
        points: &[[f32; 3]],
        threshold: f64,
        msac: bool,
        beat: usize,
    ) -> Vec<Score> {
        let coefs: Vec<[f32; 4]> = models.iter().map(coefficients).collect();
        let t = sensorkit_robust::threshold32(threshold);
        let mut scores = vec![Score::default(); models.len()];
        #[cfg(feature = "parallel")]
        {
            use rayon::prelude::*;
            let _ = beat;
            let units: Vec<Vec<(usize, f64)>> =
                points.par_chunks(UNIT).map(|u| score_unit(u, &coefs, t, msac)).collect();
            for unit in units {
                for (s, (count, cost)) in scores.iter_mut().zip(unit) {
                    s.inliers += count;
                    s.cost += cost;
                }
            }
        }
        #[cfg(not(feature = "parallel"))]
        {
            // Hypotheses that can no longer reach `beat` inliers are dropped after each unit
            // (the exact bail-out: count so far + points left < beat).
            let mut active: Vec<usize> = (0..models.len()).collect();
            let mut left = points.len();
            for unit in points.chunks(UNIT) {
                if active.is_empty() {
                    break;
                }
                let sub: Vec<[f32; 4]> = active.iter().map(|&k| coefs[k]).collect();
                for (&k, (count, cost)) in active.iter().zip(score_unit(unit, &sub, t, msac)) {
                    scores[k].inliers += count;
                    scores[k].cost += cost;
                }
                left -= unit.len();
                active.retain(|&k| scores[k].inliers + left >= beat);
            }
        }
        scores
    }
}

/// The PCA plane fit of `points[inliers[i]]`, accumulated in f64 about the first point.
pub(crate) fn pca_plane(points: &[[f32; 3]], inliers: &[usize]) -> Option<sensorkit_robust::PlaneFit> {
    let (sum, outer, origin) = moments(points, inliers)?;
    let m = inliers.len() as f64;
    let mean = sum / m;
    let scatter = outer - mean * sum.transpose();
    plane_from_scatter(origin + mean, scatter, inliers.len())
}

/// `Σ q`, `Σ q qᵀ` of `q = p − origin` over the inliers (origin = the first inlier, for
/// precision far from the sensor), and the origin. `None` for fewer than three points.
pub(crate) fn moments(points: &[[f32; 3]], inliers: &[usize]) -> Option<(Vector3<f64>, Matrix3<f64>, Vector3<f64>)> {
    if inliers.len() < 3 {
        return None;
    }
    let v = |i: usize| Vector3::new(f64::from(points[i][0]), f64::from(points[i][1]), f64::from(points[i][2]));
    let origin = v(inliers[0]);
    let mut sum = Vector3::zeros();
    let mut outer = Matrix3::zeros();
    for &i in inliers {
        let q = v(i) - origin;
        sum += q;
        outer += q * q.transpose();
    }
    Some((sum, outer, origin))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn batched_kernel_counts_exactly_what_the_residual_says() {
        // 1000 points straddling z = −1 at distances that include the threshold itself.
        let pts: Vec<[f32; 3]> =
            (0..1000).map(|i| [i as f32 * 0.01, 0.5, -1.0 + (i % 41) as f32 * 0.0005 - 0.01]).collect();
        let est = CloudPlaneEstimator;
        let models = [
            Plane3::new(Vector3::new(0.0, 0.0, 1.0), 1.0).unwrap(),
            Plane3::new(Vector3::new(0.01, 0.0, 1.0), 1.0).unwrap(),
        ];
        for t in [0.005, 0.01, 0.0005] {
            let scores = est.score_batch(&models, &pts, t, true, 0);
            for (m, s) in models.iter().zip(&scores) {
                let naive = pts.iter().filter(|p| est.residual(m, p).abs() <= t).count();
                assert_eq!(s.inliers, naive, "t = {t}");
                let cost: f64 = pts.iter().map(|p| est.residual(m, p).powi(2).min(t * t)).sum();
                // f32 squares against f64 ones: relative 1e-6 is f32 precision.
                assert!((s.cost - cost).abs() <= 1e-6 * cost.max(1e-12), "{} vs {cost}", s.cost);
            }
        }
        // With a count to beat, the models that reach it are still counted exactly, and the
        // others stay below it (here 10 000 points, so several work units).
        let many: Vec<[f32; 3]> = (0..10_000).map(|i| [i as f32 * 1e-3, 0.0, -1.0 + (i % 3) as f32 * 0.004]).collect();
        let exact = est.score_batch(&models, &many, 0.005, false, 0);
        let beat = exact[0].inliers.max(exact[1].inliers);
        let bounded = est.score_batch(&models, &many, 0.005, false, beat);
        for (e, b) in exact.iter().zip(&bounded) {
            assert!(if e.inliers >= beat { b.inliers == e.inliers } else { b.inliers < beat }, "{e:?} {b:?}");
        }
        let t = sensorkit_robust::threshold32(0.01);
        assert!(f64::from(t) <= 0.01 && f64::from(t * 1.000_001) > 0.01);
    }
}
