//! Covariance hygiene: validation, symmetrization and Cholesky checks.
//!
//! Every estimator calls these where a covariance is consumed, so that a bad matrix becomes
//! the library's error instead of a NaN three steps later.

use crate::error::{Error, Result};
use nalgebra::{Cholesky, DMatrix, SMatrix};

/// Relative asymmetry tolerated before a matrix is called non-symmetric: |A − Aᵀ| ≤ 1e-9·max|A|.
/// Round-off in J P Jᵀ products is ~1e-16 relative; 1e-9 only rejects genuinely wrong input.
pub const SYMMETRY_TOLERANCE: f64 = 1e-9;

/// `(A + Aᵀ)/2`.
pub fn symmetrize<const N: usize>(a: &SMatrix<f64, N, N>) -> SMatrix<f64, N, N> {
    (a + a.transpose()) * 0.5
}

/// Checks that a covariance is finite, symmetric and positive semidefinite (zero is allowed:
/// a perfectly known quantity). Returns the symmetrized matrix.
pub fn validate_covariance<const N: usize>(cov: &SMatrix<f64, N, N>, name: &str) -> Result<SMatrix<f64, N, N>> {
    if !cov.iter().all(|v| v.is_finite()) {
        return Err(Error::invalid(format!("covariance {name} has a non-finite entry")));
    }
    let scale = cov.abs().max();
    if (cov - cov.transpose()).abs().max() > SYMMETRY_TOLERANCE * scale.max(f64::MIN_POSITIVE) {
        return Err(Error::not_pd(format!("covariance {name} is not symmetric")));
    }
    let sym = symmetrize(cov);
    if Cholesky::new(sym).is_some() {
        return Ok(sym);
    }
    let min_eig = DMatrix::from_column_slice(N, N, sym.as_slice()).symmetric_eigenvalues().min();
    // Eigenvalues of a PSD matrix computed in f64 can come out as −ε·scale.
    if min_eig < -1e-12 * scale {
        return Err(Error::not_pd(format!("covariance {name} has a negative eigenvalue {min_eig:e}")));
    }
    Ok(sym)
}

/// The Cholesky factor of a symmetric positive-definite matrix, or `NotPositiveDefinite`.
pub fn cholesky<const N: usize>(a: &SMatrix<f64, N, N>, name: &str) -> Result<Cholesky<f64, nalgebra::Const<N>>> {
    if !a.iter().all(|v| v.is_finite()) {
        return Err(Error::invalid(format!("matrix {name} has a non-finite entry")));
    }
    Cholesky::new(symmetrize(a))
        .ok_or_else(|| Error::not_pd(format!("{name} is not positive definite (Cholesky failed)")))
}

/// A matrix square root `L` with `L Lᵀ = A` for a positive *semi*definite `A`: Cholesky when
/// it succeeds, else the eigen-decomposition `V √Λ` with negative round-off clamped to 0.
pub fn psd_sqrt<const N: usize>(a: &SMatrix<f64, N, N>) -> SMatrix<f64, N, N> {
    if let Some(c) = Cholesky::new(symmetrize(a)) {
        return c.l();
    }
    let eig = DMatrix::from_column_slice(N, N, symmetrize(a).as_slice()).symmetric_eigen();
    SMatrix::<f64, N, N>::from_fn(|i, j| eig.eigenvectors[(i, j)] * eig.eigenvalues[j].max(0.0).sqrt())
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Matrix3;

    #[test]
    fn bad_covariances_are_rejected() {
        let ok = Matrix3::new(2.0, 0.5, 0.0, 0.5, 1.0, 0.0, 0.0, 0.0, 0.1);
        assert!(validate_covariance(&ok, "P").is_ok());
        assert!(validate_covariance(&Matrix3::zeros(), "P").is_ok());
        let mut nan = ok;
        nan[(1, 1)] = f64::NAN;
        assert!(matches!(validate_covariance(&nan, "P"), Err(Error::InvalidInput { .. })));
        let mut asym = ok;
        asym[(0, 1)] = 0.7;
        assert!(matches!(validate_covariance(&asym, "P"), Err(Error::NotPositiveDefinite { .. })));
        let indefinite = Matrix3::new(1.0, 2.0, 0.0, 2.0, 1.0, 0.0, 0.0, 0.0, 1.0);
        assert!(matches!(validate_covariance(&indefinite, "P"), Err(Error::NotPositiveDefinite { .. })));
        assert!(cholesky(&Matrix3::zeros(), "S").is_err());
        assert!(cholesky(&ok, "S").is_ok());
    }

    #[test]
    fn psd_sqrt_reconstructs_singular_matrices() {
        let a = Matrix3::new(1.0, 1.0, 0.0, 1.0, 1.0, 0.0, 0.0, 0.0, 0.0);
        let l = psd_sqrt(&a);
        assert!((l * l.transpose() - a).abs().max() < 1e-12);
    }
}
