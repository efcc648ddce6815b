//! What an update returns, the gate, and the covariance forms behind every update path.
//!
//! ```text
//! ν = z ⊖ ẑ,   S = H P Hᵀ + R,   NIS = νᵀ S⁻¹ ν,   K = P Hᵀ S⁻¹
//! Joseph form:  P⁺ = (I − K H) P (I − K H)ᵀ + K R Kᵀ      (valid for any gain K)
//! short form:   P⁺ = (I − K H) P                           (valid only for the optimal K)
//! ```
//!
//! The Joseph form is a sum of positive semidefinite terms, so P⁺ stays symmetric positive
//! semidefinite under round-off and under a suboptimal gain; the short form does neither. The
//! short form is public only so that this can be shown (see the tests).

use super::chol::SmallCholesky;
use crate::error::{Error, Result};
use crate::uncertainty::chi2_quantile;
use crate::uncertainty::covariance::{cholesky, symmetrize, validate_covariance};
use crate::uncertainty::Gaussian;
use nalgebra::{SMatrix, SVector};

/// Options of an update.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct UpdateParams {
    /// χ² gate on the NIS: a measurement with NIS above it is rejected and the state is left
    /// unchanged (default `None`: every measurement is applied).
    pub gate: Option<f64>,
}

impl UpdateParams {
    /// A gate that accepts a consistent measurement of size `dof` with probability `p`:
    /// threshold `χ²_dof(p)` (e.g. 9.21 for p = 0.99, dof = 2).
    pub fn with_gate_probability(p: f64, dof: usize) -> Result<Self> {
        Ok(UpdateParams { gate: Some(chi2_quantile(p, dof as f64)?) })
    }
}

/// The result of one measurement update, with the statistics consistency checks need.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Update<const N: usize, const M: usize> {
    /// The posterior (the prior unchanged when the gate rejected the measurement).
    pub state: Gaussian<N>,
    /// The innovation ν = z ⊖ ẑ (angles differenced on the circle).
    pub innovation: SVector<f64, M>,
    /// The innovation covariance S.
    pub innovation_cov: SMatrix<f64, M, M>,
    /// The normalized innovation squared νᵀ S⁻¹ ν, computed before gating.
    pub nis: f64,
    /// The Kalman gain K.
    pub gain: SMatrix<f64, N, M>,
    /// The gate decision: `true` when the measurement was applied.
    pub accepted: bool,
}

/// The Joseph-form posterior covariance `(I − K H) P (I − K H)ᵀ + K R Kᵀ`, symmetrized.
/// Correct for any gain K.
#[inline]
pub fn joseph_covariance<const N: usize, const M: usize>(
    p: &SMatrix<f64, N, N>,
    k: &SMatrix<f64, N, M>,
    h: &SMatrix<f64, M, N>,
    r: &SMatrix<f64, M, M>,
) -> SMatrix<f64, N, N> {
    let a = SMatrix::<f64, N, N>::identity() - k * h;
    symmetrize(&(a * p * a.transpose() + k * r * k.transpose()))
}

/// The short-form posterior covariance `(I − K H) P`: correct only for the optimal gain, and
/// not symmetric under round-off. For comparison only; the filters use the Joseph form.
pub fn short_form_covariance<const N: usize, const M: usize>(
    p: &SMatrix<f64, N, N>,
    k: &SMatrix<f64, N, M>,
    h: &SMatrix<f64, M, N>,
) -> SMatrix<f64, N, N> {
    (SMatrix::<f64, N, N>::identity() - k * h) * p
}

/// The posterior covariance for any gain K when only the cross-covariance `P_xz` and `S` are
/// known (UKF): `P − K P_xzᵀ − P_xz Kᵀ + K S Kᵀ`, symmetrized. With `P_xz = P Hᵀ` and
/// `S = H P Hᵀ + R` this is exactly the Joseph form.
pub fn general_gain_covariance<const N: usize, const M: usize>(
    p: &SMatrix<f64, N, N>,
    k: &SMatrix<f64, N, M>,
    p_xz: &SMatrix<f64, N, M>,
    s: &SMatrix<f64, M, M>,
) -> SMatrix<f64, N, N> {
    let kx = k * p_xz.transpose();
    symmetrize(&(p - kx - kx.transpose() + k * s * k.transpose()))
}

/// Checks `S` (finite, symmetric positive definite) and returns its Cholesky factor and the NIS.
#[inline]
pub(crate) fn innovation_statistics<const M: usize>(
    nu: &SVector<f64, M>,
    s: &SMatrix<f64, M, M>,
) -> Result<(SmallCholesky<M>, f64)> {
    if !nu.iter().all(|v| v.is_finite()) {
        return Err(Error::invalid("innovation has a non-finite entry (measurement or prediction)"));
    }
    let Some(chol) = SmallCholesky::new(s) else {
        // The general routine names the failure (non-finite entry or not positive definite).
        cholesky(s, "innovation covariance S")?;
        return Err(Error::not_pd("innovation covariance S is not positive definite"));
    };
    let nis = chol.quadratic_form(nu);
    if !nis.is_finite() {
        return Err(Error::not_pd("innovation covariance S is numerically singular (NIS not finite)"));
    }
    Ok((chol, nis))
}

/// True when `a` is exactly symmetric and positive definite (finite entries follow): the fast
/// path of the checks below. Anything else (round-off asymmetry, a singular but valid matrix,
/// bad entries) goes through the general test, which tolerates or names the problem.
#[inline]
fn quickly_positive_definite<const N: usize>(a: &SMatrix<f64, N, N>) -> bool {
    for i in 0..N {
        for j in 0..i {
            if a[(i, j)] != a[(j, i)] {
                return false;
            }
        }
    }
    SmallCholesky::new(a).is_some()
}

/// Checks a posterior: finite mean, and a finite, symmetric, positive semidefinite covariance
/// (Cholesky first, an eigenvalue test when it is singular).
#[inline]
pub(crate) fn checked_state<const N: usize>(mean: SVector<f64, N>, cov: &SMatrix<f64, N, N>) -> Result<Gaussian<N>> {
    if !mean.iter().all(|v| v.is_finite()) {
        return Err(Error::invalid("filter state became non-finite"));
    }
    let cov = symmetrize(cov);
    // Exactly symmetric now, so only the factorization is needed on the fast path.
    if SmallCholesky::new(&cov).is_some() {
        return Ok(Gaussian { mean, cov });
    }
    Ok(Gaussian { mean, cov: validate_covariance(&cov, "P")? })
}

/// Checks a predicted state: finite mean and covariance, symmetrized. `F P Fᵀ + Q` (or the
/// weighted sigma-point sum plus Q) is positive semidefinite by construction when P and Q are,
/// which the previous update and [`checked_noise`] ensured; the next update checks it by
/// Cholesky.
#[inline]
pub(crate) fn checked_prediction<const N: usize>(
    mean: SVector<f64, N>,
    cov: &SMatrix<f64, N, N>,
) -> Result<Gaussian<N>> {
    if !mean.iter().all(|v| v.is_finite()) {
        return Err(Error::invalid("predicted state became non-finite"));
    }
    if !cov.iter().all(|v| v.is_finite()) {
        return Err(Error::invalid("predicted covariance has a non-finite entry"));
    }
    Ok(Gaussian { mean, cov: symmetrize(cov) })
}

/// True for a diagonal matrix with finite, non-negative diagonal (a valid covariance).
#[inline]
fn is_valid_diagonal<const N: usize>(a: &SMatrix<f64, N, N>) -> bool {
    (0..N).all(|i| a[(i, i)] >= 0.0 && a[(i, i)].is_finite() && (0..N).all(|j| i == j || a[(i, j)] == 0.0))
}

/// Checks a noise covariance given by a model (finite, symmetric, positive semidefinite).
#[inline]
pub(crate) fn checked_noise<const N: usize>(cov: &SMatrix<f64, N, N>, name: &str) -> Result<SMatrix<f64, N, N>> {
    if is_valid_diagonal(cov) || quickly_positive_definite(cov) {
        return Ok(symmetrize(cov));
    }
    validate_covariance(cov, name)
}
