//! The covariance of a least-squares plane: two angles of the normal and the offset d.

use nalgebra::{Matrix3, Vector3};
use sensorkit_robust::PlaneFit;

/// The uncertainty of a fitted plane `n·p + d = 0`.
///
/// The normal is perturbed in its tangent plane, `n(δ₁, δ₂) ∝ n + δ₁ t₁ + δ₂ t₂`, so `δ₁`, `δ₂`
/// are the two small angles (rad) by which the normal tilts toward `t₁` and `t₂`; unlike
/// azimuth and elevation they have no singular direction.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlaneCovariance {
    /// Covariance of `(δ₁, δ₂, d)` (rad², rad·m, m²).
    pub cov: Matrix3<f64>,
    /// The tangent directions `t₁`, `t₂` of the two angles (the plane's principal axes).
    pub tangents: [Vector3<f64>; 2],
    /// The point noise used (m): given, or the RMS distance of the points to the plane.
    pub sigma: f64,
}

/// The covariance of the PCA plane of `fit`, for points with independent isotropic noise σ.
///
/// The residual of point `pᵢ` is `rᵢ = n·pᵢ + d`, with Jacobian `Jᵢ = [t₁·pᵢ, t₂·pᵢ, 1]` in
/// `(δ₁, δ₂, d)`. Gauss–Newton at the optimum gives
///
/// ```text
/// Σ = σ² (Σᵢ JᵢᵀJᵢ)⁻¹,   Σᵢ JᵢᵀJᵢ = [[tₖᵀ P tₗ, m tₖ·c], [m tₗ·c, m]],  P = S + m c cᵀ
/// ```
///
/// with centroid `c` and scatter `S` (`tₖᵀ S tₗ = λₖ δₖₗ`).
///
/// σ is `sigma` when given. Otherwise it is estimated from the `m − 3` residual degrees of
/// freedom with one pseudo-residual of size `prior_sigma` (a scaled-inverse-χ² prior with one
/// degree of freedom):
///
/// ```text
/// σ² = (λ_min + σ₀²) / (m − 2)
/// ```
///
/// so a plane through exactly three points (no residual left) gets `σ = σ₀`, and exactly planar
/// data gets a floor `σ₀ / √(m − 2)` that shrinks with the number of points instead of a zero
/// covariance, while for noisy planes of many points the prior is negligible. With
/// `prior_sigma = 0` the estimate is the plain `λ_min / (m − 3)` (and needs four points).
/// [`extract_planes`](super::extract_planes) takes `σ₀ = threshold / √3`, the spread of points
/// spread evenly over the inlier band `±threshold`: the largest noise RANSAC would have accepted.
///
/// `None` when σ is not positive and finite, or when the information matrix is singular (all
/// points on one line: the plane turns freely about it).
pub fn plane_covariance(fit: &PlaneFit, sigma: Option<f64>, prior_sigma: f64) -> Option<PlaneCovariance> {
    let m = fit.count as f64;
    if fit.count < 3 {
        return None;
    }
    let lambda_min = fit.eigenvalues[0].max(0.0);
    let sigma = match sigma {
        Some(s) => s,
        None if prior_sigma > 0.0 && prior_sigma.is_finite() => {
            ((lambda_min + prior_sigma * prior_sigma) / (m - 2.0)).sqrt()
        }
        None if fit.count > 3 => (lambda_min / (m - 3.0)).sqrt(),
        None => return None,
    };
    if !(sigma > 0.0 && sigma.is_finite()) {
        return None;
    }
    let c = fit.centroid.coords;
    let [t1, t2] = fit.tangents;
    let (a, b) = (t1.dot(&c), t2.dot(&c));
    let info = Matrix3::new(
        fit.eigenvalues[1] + m * a * a,
        m * a * b,
        m * a,
        m * a * b,
        fit.eigenvalues[2] + m * b * b,
        m * b,
        m * a,
        m * b,
        m,
    );
    let inv = info.cholesky()?.inverse();
    let cov = sensorkit_core::uncertainty::covariance::symmetrize(&(inv * (sigma * sigma)));
    Some(PlaneCovariance { cov, tangents: fit.tangents, sigma })
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;
    use rand_distr::{Distribution, Normal};
    use sensorkit_core::geometry::Point3;
    use sensorkit_robust::fit_plane_pca;

    #[test]
    fn predicted_covariance_matches_monte_carlo_spread() {
        // A 2 m × 1 m patch of the plane z = 1.5 (seen from below: n = (0, 0, −1), d = 1.5),
        // centred at (1, 0.5), 200 points with σ = 5 mm; 400 repetitions. Seeds 0..40 pass too.
        let seed = 17;
        println!("seed {seed}");
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let noise = Normal::new(0.0, 0.005).unwrap();
        let xy: Vec<(f64, f64)> = (0..200).map(|_| (rng.random_range(0.0..2.0), rng.random_range(0.0..1.0))).collect();
        let exact: Vec<Point3> = xy.iter().map(|&(x, y)| Point3::new(x, y, 1.5)).collect();
        let idx: Vec<usize> = (0..200).collect();
        let design = fit_plane_pca(&exact, &idx).unwrap();
        // The design is noise-free; give the true σ and the exact points' moments.
        let mut design_fit = design.clone();
        design_fit.eigenvalues[0] = 0.0;
        let predicted = plane_covariance(&design_fit, Some(0.005), 0.0).unwrap();
        let [t1, t2] = predicted.tangents;
        let n0 = design.plane.normal.into_inner();
        let mut samples = Vec::new();
        for _ in 0..400 {
            let pts: Vec<Point3> = exact.iter().map(|p| Point3::new(p.x, p.y, p.z + noise.sample(&mut rng))).collect();
            let fit = fit_plane_pca(&pts, &idx).unwrap();
            let n = fit.plane.normal.into_inner();
            let s = if n.dot(&n0) < 0.0 { -1.0 } else { 1.0 };
            samples.push(Vector3::new(s * n.dot(&t1), s * n.dot(&t2), fit.plane.d));
        }
        let mean = samples.iter().fold(Vector3::zeros(), |a, s| a + s) / 400.0;
        let emp = samples.iter().fold(Matrix3::zeros(), |a, s| a + (s - mean) * (s - mean).transpose()) / 399.0;
        // A sample variance from 400 draws has a relative sd of √(2/399) ≈ 7 %: ±25 % is > 3.5 sd
        // for each of the three diagonal terms (Bonferroni over 3 checks).
        for k in 0..3 {
            let ratio = emp[(k, k)] / predicted.cov[(k, k)];
            assert!(
                (0.75..1.25).contains(&ratio),
                "term {k}: empirical {} predicted {}",
                emp[(k, k)],
                predicted.cov[(k, k)]
            );
        }
        // The residual-based σ recovers the noise level.
        let pts: Vec<Point3> = exact.iter().map(|p| Point3::new(p.x, p.y, p.z + noise.sample(&mut rng))).collect();
        let est = plane_covariance(&fit_plane_pca(&pts, &idx).unwrap(), None, 0.0).unwrap();
        assert!((est.sigma / 0.005 - 1.0).abs() < 0.2, "{}", est.sigma);
    }
}
