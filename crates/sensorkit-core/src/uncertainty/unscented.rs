//! Scaled sigma points and the unscented transform (Julier; Wan and van der Merwe).
//!
//! ```text
//! λ = α²(n + κ) − n,   χ₀ = μ,   χᵢ = μ ± [√((n + λ) Σ)]ᵢ
//! W₀ᵐ = λ/(n + λ),   W₀ᶜ = W₀ᵐ + 1 − α² + β,   Wᵢᵐ = Wᵢᶜ = 1/(2(n + λ))
//! ```
//!
//! The defaults are α = 0.1, β = 2 (optimal for Gaussians), κ = 0. Angle components of the
//! output are averaged on the circle and differenced with [`crate::angle::angle_diff`].

use super::covariance::{psd_sqrt, symmetrize};
use super::Gaussian;
use crate::angle::{angle_diff, mean_angle};
use crate::error::{Error, Result};
use nalgebra::{SMatrix, SVector};

/// Parameters of the scaled unscented transform.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UnscentedParams {
    /// Spread of the sigma points around the mean (default 0.1).
    pub alpha: f64,
    /// Prior knowledge of the distribution; 2 is optimal for a Gaussian (default 2).
    pub beta: f64,
    /// Secondary scaling (default 0).
    pub kappa: f64,
}

impl Default for UnscentedParams {
    fn default() -> Self {
        UnscentedParams { alpha: 0.1, beta: 2.0, kappa: 0.0 }
    }
}

/// The 2N + 1 sigma points of a Gaussian and their weights.
#[derive(Debug, Clone, PartialEq)]
pub struct SigmaPoints<const N: usize> {
    /// χ₀ … χ₂ₙ.
    pub points: Vec<SVector<f64, N>>,
    /// Weights for the mean, summing to 1.
    pub mean_weights: Vec<f64>,
    /// Weights for the covariance.
    pub cov_weights: Vec<f64>,
}

/// The scaled sigma points of `N(mean, cov)`. `cov` may be singular (positive semidefinite).
pub fn sigma_points<const N: usize>(
    mean: &SVector<f64, N>,
    cov: &SMatrix<f64, N, N>,
    params: &UnscentedParams,
) -> Result<SigmaPoints<N>> {
    let n = N as f64;
    let lambda = params.alpha * params.alpha * (n + params.kappa) - n;
    let c = n + lambda;
    if !(c > 0.0 && c.is_finite() && params.alpha > 0.0) {
        return Err(Error::invalid(format!(
            "unscented parameters α = {}, κ = {} give n + λ = {c}, which must be > 0",
            params.alpha, params.kappa
        )));
    }
    if !cov.iter().chain(mean.iter()).all(|v| v.is_finite()) {
        return Err(Error::invalid("sigma points of a non-finite mean or covariance"));
    }
    let l = psd_sqrt(&(cov * c));
    let mut points = Vec::with_capacity(2 * N + 1);
    points.push(*mean);
    for i in 0..N {
        points.push(mean + l.column(i));
    }
    for i in 0..N {
        points.push(mean - l.column(i));
    }
    let w = 1.0 / (2.0 * c);
    let mut mean_weights = vec![w; 2 * N + 1];
    let mut cov_weights = vec![w; 2 * N + 1];
    mean_weights[0] = lambda / c;
    cov_weights[0] = lambda / c + 1.0 - params.alpha * params.alpha + params.beta;
    Ok(SigmaPoints { points, mean_weights, cov_weights })
}

/// The weighted mean of vectors whose components in `angle_components` are angles.
pub fn weighted_mean<const M: usize>(
    ys: &[SVector<f64, M>],
    weights: &[f64],
    angle_components: &[usize],
) -> SVector<f64, M> {
    let mut mean = ys.iter().zip(weights).fold(SVector::<f64, M>::zeros(), |acc, (y, w)| acc + y * *w);
    for &k in angle_components {
        // The mean weight W₀ can be negative; the circular mean of the weighted resultant is
        // still the right estimator. If the resultant vanishes, keep the first point's angle.
        mean[k] = mean_angle(ys.iter().zip(weights).map(|(y, w)| (y[k], *w))).unwrap_or(ys[0][k]);
    }
    mean
}

/// `a − b` with the listed components differenced on the circle.
pub fn residual<const M: usize>(
    a: &SVector<f64, M>,
    b: &SVector<f64, M>,
    angle_components: &[usize],
) -> SVector<f64, M> {
    let mut d = a - b;
    for &k in angle_components {
        d[k] = angle_diff(a[k], b[k]);
    }
    d
}

/// The unscented transform of `g` through `f`. `angle_outputs` lists the outputs that are angles.
pub fn unscented_transform<const N: usize, const M: usize>(
    g: &Gaussian<N>,
    f: impl Fn(&SVector<f64, N>) -> SVector<f64, M>,
    params: &UnscentedParams,
    angle_outputs: &[usize],
) -> Result<Gaussian<M>> {
    let sp = sigma_points(&g.mean, &g.cov, params)?;
    let ys: Vec<SVector<f64, M>> = sp.points.iter().map(&f).collect();
    if !ys.iter().all(|y| y.iter().all(|v| v.is_finite())) {
        return Err(Error::invalid("the unscented transform's function gave a non-finite value"));
    }
    let mean = weighted_mean(&ys, &sp.mean_weights, angle_outputs);
    let mut cov = SMatrix::<f64, M, M>::zeros();
    for (y, w) in ys.iter().zip(&sp.cov_weights) {
        let d = residual(y, &mean, angle_outputs);
        cov += d * d.transpose() * *w;
    }
    Ok(Gaussian { mean, cov: symmetrize(&cov) })
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Matrix2, Vector2};

    #[test]
    fn unscented_transform_is_exact_for_linear_maps() {
        let g = Gaussian::new(Vector2::new(1.0, 2.0), Matrix2::new(0.5, 0.1, 0.1, 0.3)).unwrap();
        let a = Matrix2::new(2.0, -1.0, 0.5, 3.0);
        let y = unscented_transform(&g, |x| a * x, &UnscentedParams::default(), &[]).unwrap();
        let exact = g.affine(&a, &Vector2::zeros());
        assert!((y.mean - exact.mean).norm() < 1e-10);
        assert!((y.cov - exact.cov).norm() < 1e-10);
    }

    #[test]
    fn polar_to_cartesian_matches_the_second_order_mean() {
        // r ~ N(1, 0.01), θ ~ N(0, σ²): E[x] = e^{−σ²/2}, which the UT captures and linearization misses.
        let s2 = 0.25;
        let g = Gaussian::new(Vector2::new(1.0, 0.0), Matrix2::new(0.01, 0.0, 0.0, s2)).unwrap();
        let p = UnscentedParams { alpha: 1.0, beta: 2.0, kappa: 1.0 };
        let y = unscented_transform(&g, |v| Vector2::new(v[0] * v[1].cos(), v[0] * v[1].sin()), &p, &[]).unwrap();
        let exact = (-s2 / 2.0f64).exp();
        assert!((y.mean[0] - exact).abs() < 0.01, "{} vs {exact}", y.mean[0]);
        assert!(y.mean[1].abs() < 1e-12);
    }

    #[test]
    fn angle_outputs_are_averaged_on_the_circle() {
        let g = Gaussian::new(Vector2::new(std::f64::consts::PI, 0.0), Matrix2::new(0.01, 0.0, 0.0, 0.01)).unwrap();
        let y = unscented_transform(
            &g,
            |v| SVector::<f64, 1>::new(crate::angle::wrap_angle(v[0])),
            &UnscentedParams::default(),
            &[0],
        )
        .unwrap();
        assert!((y.mean[0].abs() - std::f64::consts::PI).abs() < 1e-9);
        assert!((y.cov[(0, 0)] - 0.01).abs() < 1e-6);
        assert!(sigma_points(
            &Vector2::zeros(),
            &Matrix2::identity(),
            &UnscentedParams { alpha: 0.0, beta: 2.0, kappa: 0.0 }
        )
        .is_err());
    }
}
