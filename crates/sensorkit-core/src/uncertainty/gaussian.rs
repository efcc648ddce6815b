//! Multivariate Gaussians: density, Mahalanobis distance, sampling, propagation, ellipses.

use super::chi2::chi2_quantile;
use super::covariance::{cholesky, psd_sqrt, symmetrize, validate_covariance};
use crate::error::{Error, Result};
use nalgebra::{Matrix2, SMatrix, SVector, Vector2};
use rand::Rng;
use rand_distr::StandardNormal;

/// A Gaussian `N(μ, Σ)` over `N` variables.
///
/// ```text
/// p(x) = exp(−½ (x − μ)ᵀ Σ⁻¹ (x − μ)) / ((2π)^{N/2} |Σ|^{1/2})
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gaussian<const N: usize> {
    /// Mean μ.
    pub mean: SVector<f64, N>,
    /// Covariance Σ (symmetric, positive semidefinite).
    pub cov: SMatrix<f64, N, N>,
}

/// A confidence ellipse `(x − c)ᵀ Σ⁻¹ (x − c) ≤ γ` of a 2D Gaussian, `γ = χ²₂(p)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ConfidenceEllipse {
    /// Centre.
    pub center: Vector2<f64>,
    /// Semi-axis along the major direction: `√(γ λ_max)`.
    pub semi_major: f64,
    /// Semi-axis along the minor direction: `√(γ λ_min)`.
    pub semi_minor: f64,
    /// Angle of the major axis from +x (rad).
    pub orientation: f64,
    /// The scale `√γ` in standard deviations (2.4477 for p = 0.95).
    pub sigma_scale: f64,
}

impl ConfidenceEllipse {
    /// `n` points on the ellipse, for plotting.
    pub fn boundary(&self, n: usize) -> Vec<Vector2<f64>> {
        let (s, c) = self.orientation.sin_cos();
        (0..n)
            .map(|i| {
                let t = std::f64::consts::TAU * i as f64 / n as f64;
                let (u, v) = (self.semi_major * t.cos(), self.semi_minor * t.sin());
                self.center + Vector2::new(c * u - s * v, s * u + c * v)
            })
            .collect()
    }
}

impl<const N: usize> Gaussian<N> {
    /// A Gaussian; the mean must be finite and the covariance finite, symmetric and positive
    /// semidefinite (it is symmetrized).
    pub fn new(mean: SVector<f64, N>, cov: SMatrix<f64, N, N>) -> Result<Self> {
        if !mean.iter().all(|v| v.is_finite()) {
            return Err(Error::invalid("Gaussian mean has a non-finite entry"));
        }
        Ok(Gaussian { mean, cov: validate_covariance(&cov, "Σ")? })
    }

    /// The squared Mahalanobis distance `(x − μ)ᵀ Σ⁻¹ (x − μ)`; needs Σ positive definite.
    pub fn mahalanobis_squared(&self, x: &SVector<f64, N>) -> Result<f64> {
        let chol = cholesky(&self.cov, "Σ")?;
        let d = x - self.mean;
        Ok(d.dot(&chol.solve(&d)))
    }

    /// The Mahalanobis distance `√((x − μ)ᵀ Σ⁻¹ (x − μ))`.
    pub fn mahalanobis(&self, x: &SVector<f64, N>) -> Result<f64> {
        Ok(self.mahalanobis_squared(x)?.sqrt())
    }

    /// `ln p(x)`.
    pub fn log_pdf(&self, x: &SVector<f64, N>) -> Result<f64> {
        let chol = cholesky(&self.cov, "Σ")?;
        let d = x - self.mean;
        let m2 = d.dot(&chol.solve(&d));
        let log_det: f64 = chol.l_dirty().diagonal().iter().map(|v| 2.0 * v.ln()).sum();
        Ok(-0.5 * (m2 + log_det + N as f64 * (std::f64::consts::TAU).ln()))
    }

    /// The density `p(x)`.
    pub fn pdf(&self, x: &SVector<f64, N>) -> Result<f64> {
        Ok(self.log_pdf(x)?.exp())
    }

    /// True when `x` is inside the gate `(x − μ)ᵀ Σ⁻¹ (x − μ) ≤ χ²_N(p)`.
    pub fn within_gate(&self, x: &SVector<f64, N>, p: f64) -> Result<bool> {
        Ok(self.mahalanobis_squared(x)? <= chi2_quantile(p, N as f64)?)
    }

    /// One sample `μ + L ε`, `L Lᵀ = Σ`, `ε ~ N(0, I)`. Works for singular Σ.
    pub fn sample<R: Rng + ?Sized>(&self, rng: &mut R) -> SVector<f64, N> {
        let l = psd_sqrt(&self.cov);
        self.sample_with_sqrt(&l, rng)
    }

    /// `n` samples; the square root is computed once.
    pub fn samples<R: Rng + ?Sized>(&self, rng: &mut R, n: usize) -> Vec<SVector<f64, N>> {
        let l = psd_sqrt(&self.cov);
        (0..n).map(|_| self.sample_with_sqrt(&l, rng)).collect()
    }

    fn sample_with_sqrt<R: Rng + ?Sized>(&self, l: &SMatrix<f64, N, N>, rng: &mut R) -> SVector<f64, N> {
        let eps = SVector::<f64, N>::from_fn(|_, _| rng.sample(StandardNormal));
        self.mean + l * eps
    }

    /// The affine image `y = A x + b`: `N(A μ + b, A Σ Aᵀ)`.
    pub fn affine<const M: usize>(&self, a: &SMatrix<f64, M, N>, b: &SVector<f64, M>) -> Gaussian<M> {
        Gaussian { mean: a * self.mean + b, cov: symmetrize(&(a * self.cov * a.transpose())) }
    }

    /// First-order propagation through a nonlinear `f` with Jacobian `J` at μ:
    /// `N(f(μ), J Σ Jᵀ)`.
    pub fn propagate<const M: usize>(&self, f_of_mean: SVector<f64, M>, jacobian: &SMatrix<f64, M, N>) -> Gaussian<M> {
        Gaussian { mean: f_of_mean, cov: symmetrize(&(jacobian * self.cov * jacobian.transpose())) }
    }

    /// The marginal over components `i` and `j`.
    ///
    /// # Panics
    /// When `i` or `j` is not below `N` (a caller bug).
    pub fn marginal2(&self, i: usize, j: usize) -> Gaussian<2> {
        Gaussian {
            mean: Vector2::new(self.mean[i], self.mean[j]),
            cov: Matrix2::new(self.cov[(i, i)], self.cov[(i, j)], self.cov[(j, i)], self.cov[(j, j)]),
        }
    }
}

impl Gaussian<2> {
    /// The ellipse that holds probability `p` of this 2D Gaussian. The scale is the χ² quantile
    /// with 2 degrees of freedom: 95% is `√5.991 = 2.448σ`, not 2σ.
    pub fn confidence_ellipse(&self, p: f64) -> Result<ConfidenceEllipse> {
        let gamma = chi2_quantile(p, 2.0)?;
        let eig = self.cov.symmetric_eigen();
        let (imax, imin) = if eig.eigenvalues[0] >= eig.eigenvalues[1] { (0, 1) } else { (1, 0) };
        let v = eig.eigenvectors.column(imax);
        Ok(ConfidenceEllipse {
            center: self.mean,
            semi_major: (gamma * eig.eigenvalues[imax].max(0.0)).sqrt(),
            semi_minor: (gamma * eig.eigenvalues[imin].max(0.0)).sqrt(),
            orientation: crate::angle::wrap_angle(v[1].atan2(v[0])),
            sigma_scale: gamma.sqrt(),
        })
    }
}

/// The correlation coefficient `ρᵢⱼ = Σᵢⱼ / √(Σᵢᵢ Σⱼⱼ)`, or `None` when a variance is zero.
pub fn correlation_coefficient<const N: usize>(cov: &SMatrix<f64, N, N>, i: usize, j: usize) -> Option<f64> {
    let d = (cov[(i, i)] * cov[(j, j)]).sqrt();
    (d > 0.0 && d.is_finite()).then(|| cov[(i, j)] / d)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Matrix3, Vector3};
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn pdf_of_the_course_example_matrices() {
        // Σ = diag(25, 9): p(μ) = 1 / (2π · 5 · 3).
        let g = Gaussian::new(Vector2::zeros(), Matrix2::new(25.0, 0.0, 0.0, 9.0)).unwrap();
        assert!((g.pdf(&Vector2::zeros()).unwrap() - 1.0 / (std::f64::consts::TAU * 15.0)).abs() < 1e-15);
        // At (5, 0) the Mahalanobis distance is 1.
        assert!((g.mahalanobis(&Vector2::new(5.0, 0.0)).unwrap() - 1.0).abs() < 1e-15);
        // Σ = [[10, 5], [5, 5]]: ρ = 5 / √50.
        let c = Matrix2::new(10.0, 5.0, 5.0, 5.0);
        assert!((correlation_coefficient(&c, 0, 1).unwrap() - 5.0 / 50f64.sqrt()).abs() < 1e-15);
        // |Σ| = 25, so p(μ) = 1/(2π·5).
        let g = Gaussian::new(Vector2::zeros(), c).unwrap();
        assert!((g.pdf(&Vector2::zeros()).unwrap() - 1.0 / (std::f64::consts::TAU * 5.0)).abs() < 1e-15);
        assert_eq!(correlation_coefficient(&Matrix2::zeros(), 0, 1), None);
    }

    #[test]
    fn the_95_percent_ellipse_is_2_448_sigma() {
        let g = Gaussian::new(Vector2::new(1.0, 2.0), Matrix2::new(4.0, 0.0, 0.0, 1.0)).unwrap();
        let e = g.confidence_ellipse(0.95).unwrap();
        assert!((e.sigma_scale - 2.447746830680816).abs() < 1e-9);
        assert!((e.semi_major - 2.0 * 2.447746830680816).abs() < 1e-9);
        assert!((e.semi_minor - 2.447746830680816).abs() < 1e-9);
        assert!(e.orientation.abs() < 1e-12 || (e.orientation.abs() - std::f64::consts::PI).abs() < 1e-12);
        for p in e.boundary(16) {
            assert!((g.mahalanobis_squared(&p).unwrap() - 5.991464547107979).abs() < 1e-9);
        }
    }

    #[test]
    fn samples_have_the_covariance_and_are_seeded() {
        let cov = Matrix3::new(0.04, 0.01, 0.0, 0.01, 0.09, -0.005, 0.0, -0.005, 0.0025);
        let g = Gaussian::new(Vector3::new(1.0, -1.0, 0.5), cov).unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let xs = g.samples(&mut rng, 200_000);
        let n = xs.len() as f64;
        let mean = xs.iter().fold(Vector3::zeros(), |a, x| a + x) / n;
        let c = xs.iter().fold(Matrix3::zeros(), |a, x| a + (x - mean) * (x - mean).transpose()) / (n - 1.0);
        // Relative standard error of a sample covariance entry ≈ √(2/n) ≈ 0.3%; allow 2%.
        assert!((c - cov).norm() / cov.norm() < 0.02, "{c}");
        let again = g.samples(&mut ChaCha8Rng::seed_from_u64(7), 3);
        assert_eq!(&xs[..3], &again[..]);
    }

    #[test]
    fn bad_inputs_give_errors() {
        assert!(Gaussian::new(Vector2::new(f64::NAN, 0.0), Matrix2::identity()).is_err());
        assert!(Gaussian::new(Vector2::zeros(), Matrix2::new(1.0, 2.0, 2.0, 1.0)).is_err());
        let singular = Gaussian::new(Vector2::zeros(), Matrix2::new(1.0, 1.0, 1.0, 1.0)).unwrap();
        assert!(singular.pdf(&Vector2::zeros()).is_err());
        assert!(singular.mahalanobis(&Vector2::zeros()).is_err());
        // Sampling a singular Gaussian still works: every sample lies on x = y.
        let s = singular.sample(&mut ChaCha8Rng::seed_from_u64(1));
        assert!((s[0] - s[1]).abs() < 1e-9);
    }

    #[test]
    fn linear_propagation_is_a_sigma_at() {
        let g = Gaussian::new(Vector2::new(1.0, 2.0), Matrix2::new(1.0, 0.0, 0.0, 4.0)).unwrap();
        let a = SMatrix::<f64, 1, 2>::new(1.0, 1.0);
        let y = g.affine(&a, &SVector::<f64, 1>::new(0.5));
        assert!((y.mean[0] - 3.5).abs() < 1e-15 && (y.cov[(0, 0)] - 5.0).abs() < 1e-15);
    }
}
