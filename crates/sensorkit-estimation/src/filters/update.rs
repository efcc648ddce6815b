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
use super::small::{mul, mul_t};
use nalgebra::{SMatrix, SVector};
use sensorkit_core::error::{Error, Result};
use sensorkit_core::uncertainty::chi2_quantile;
use sensorkit_core::uncertainty::covariance::{cholesky, symmetrize, validate_covariance, SYMMETRY_TOLERANCE};
use sensorkit_core::uncertainty::Gaussian;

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
    // Multiply owned copies: the by-reference products are not inlined for fixed sizes.
    let (p, h) = (*p, *h);
    joseph_with_hp(&p, &(h * p), k, &h, r)
}

/// [`joseph_covariance`] when `H P` is known already (the update computed it for S and K):
/// the first factor `(I − K H) P` is evaluated as `P − K (H P)`, which is the same product.
#[inline]
fn joseph_with_hp<const N: usize, const M: usize>(
    p: &SMatrix<f64, N, N>,
    hp: &SMatrix<f64, M, N>,
    k: &SMatrix<f64, N, M>,
    h: &SMatrix<f64, M, N>,
    r: &SMatrix<f64, M, M>,
) -> SMatrix<f64, N, N> {
    let a = SMatrix::<f64, N, N>::identity() - mul(k, h);
    let ap = p - mul(k, hp);
    symmetrize(&(mul_t(&ap, &a) + mul_t(&mul(k, r), k)))
}

/// The update of a linear(ized) measurement: innovation `nu`, Jacobian `h` and a checked
/// noise `r`, shared by the KF and the EKF. `H P` is formed once and gives S, the gain and the
/// first Joseph factor; S is factored once for the NIS and the gain; `normalize` brings the
/// updated mean to its canonical form.
#[inline]
pub(crate) fn linear_update<const N: usize, const M: usize>(
    state: &Gaussian<N>,
    nu: &SVector<f64, M>,
    h: &SMatrix<f64, M, N>,
    r: &SMatrix<f64, M, M>,
    params: &UpdateParams,
    normalize: impl Fn(&SVector<f64, N>) -> SVector<f64, N>,
) -> Result<Update<N, M>> {
    let (p, nu) = (&state.cov, *nu);
    let hp = mul(h, p);
    let s = symmetrize(&(mul_t(&hp, h) + r));
    let (chol, nis) = innovation_statistics(&nu, &s)?;
    // K = P Hᵀ S⁻¹ = (S⁻¹ H P)ᵀ, S and P symmetric.
    let gain = chol.solve(&hp).transpose();
    if !gain.iter().all(|v| v.is_finite()) {
        return Err(Error::not_pd("Kalman gain is not finite"));
    }
    let accepted = gate_decision(nis, params)?;
    let posterior = if accepted {
        let mean = normalize(&(state.mean + gain * nu));
        checked_state(mean, &joseph_with_hp(p, &hp, &gain, h, r))?
    } else {
        *state
    };
    Ok(Update { state: posterior, innovation: nu, innovation_cov: s, nis, gain, accepted })
}

/// The linear(ized) prediction `x⁻ = mean`, `P⁻ = F P Fᵀ + Q` with a checked `q`, shared by
/// the KF and the EKF.
#[inline]
pub(crate) fn linear_prediction<const N: usize>(
    mean: SVector<f64, N>,
    p: &SMatrix<f64, N, N>,
    f: &SMatrix<f64, N, N>,
    q: &SMatrix<f64, N, N>,
) -> Result<Gaussian<N>> {
    checked_prediction(mean, &(mul_t(&mul(f, p), f) + q))
}

/// The short-form posterior covariance `(I − K H) P`: correct only for the optimal gain, and
/// not symmetric under round-off. For comparison only; the filters use the Joseph form.
pub fn short_form_covariance<const N: usize, const M: usize>(
    p: &SMatrix<f64, N, N>,
    k: &SMatrix<f64, N, M>,
    h: &SMatrix<f64, M, N>,
) -> SMatrix<f64, N, N> {
    (SMatrix::<f64, N, N>::identity() - *k * *h) * *p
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
    let (p, k, p_xz, s) = (*p, *k, *p_xz, *s);
    let kx = k * p_xz.transpose();
    symmetrize(&(p - kx - kx.transpose() + k * s * k.transpose()))
}

/// The error of an S that failed the fast factorization: the general routine names the
/// failure (non-finite entry or not positive definite). Out of line, so that the checks inline.
#[cold]
#[inline(never)]
fn innovation_covariance_error<const M: usize>(s: &SMatrix<f64, M, M>) -> Error {
    match cholesky(s, "innovation covariance S") {
        Err(e) => e,
        Ok(_) => Error::not_pd("innovation covariance S is not positive definite"),
    }
}

/// Whether an update with this NIS passes `params`' gate; an infinite NIS without a gate is an
/// error (the update would overflow the state).
#[inline]
pub(crate) fn gate_decision(nis: f64, params: &UpdateParams) -> Result<bool> {
    match params.gate {
        Some(g) => Ok(nis <= g),
        None if nis.is_finite() => Ok(true),
        None => Err(Error::invalid("innovation far too large for an ungated update (NIS overflows); set a gate")),
    }
}

/// Checks `S` (finite, symmetric positive definite) and returns its Cholesky factor and the NIS
/// (+∞ when it overflows).
#[inline(always)]
pub(crate) fn innovation_statistics<const M: usize>(
    nu: &SVector<f64, M>,
    s: &SMatrix<f64, M, M>,
) -> Result<(SmallCholesky<M>, f64)> {
    if !nu.iter().all(|v| v.is_finite()) {
        return Err(Error::invalid("innovation has a non-finite entry (measurement or prediction)"));
    }
    let Some(chol) = SmallCholesky::new(s) else {
        return Err(innovation_covariance_error(s));
    };
    // S factored, ν finite: a NIS that overflows is an innovation far too large (an outlier such
    // as a range of 1e308), +∞, which any gate rejects; [`gate_decision`] refuses it ungated.
    let nis = chol.quadratic_form(nu);
    Ok((chol, if nis.is_finite() { nis } else { f64::INFINITY }))
}

/// The symmetrized `a` when `a` is finite, symmetric to [`SYMMETRY_TOLERANCE`] (relative, as
/// in [`validate_covariance`]) and positive definite: the fast path of the checks below.
/// Anything else (a singular but valid matrix, bad entries) goes through the general test,
/// which tolerates or names the problem.
#[inline]
fn quickly_positive_definite<const N: usize>(a: &SMatrix<f64, N, N>) -> Option<SMatrix<f64, N, N>> {
    let mut scale = 0.0f64;
    let mut asym = 0.0f64;
    for j in 0..N {
        for i in 0..N {
            scale = scale.max(a[(i, j)].abs());
            asym = asym.max((a[(i, j)] - a[(j, i)]).abs());
        }
    }
    // Written so that NaN fails (a non-finite entry also fails the factorization).
    if !(asym <= SYMMETRY_TOLERANCE * scale) {
        return None;
    }
    let sym = symmetrize(a);
    SmallCholesky::new(&sym).map(|_| sym)
}

/// Checks a posterior: finite mean, and a finite, positive semidefinite covariance (Cholesky
/// first, an eigenvalue test when it is singular). `cov` comes symmetrized from one of the
/// covariance forms above (`(A + Aᵀ)/2` is exactly symmetric), so only the factorization is
/// needed on the fast path.
#[inline]
pub(crate) fn checked_state<const N: usize>(mean: SVector<f64, N>, cov: &SMatrix<f64, N, N>) -> Result<Gaussian<N>> {
    if !mean.iter().all(|v| v.is_finite()) {
        return Err(Error::invalid("filter state became non-finite"));
    }
    if SmallCholesky::new(cov).is_some() {
        return Ok(Gaussian { mean, cov: *cov });
    }
    Ok(Gaussian { mean, cov: validate_covariance(cov, "P")? })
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
    if is_valid_diagonal(cov) {
        return Ok(*cov);
    }
    if let Some(sym) = quickly_positive_definite(cov) {
        return Ok(sym);
    }
    validate_covariance(cov, name)
}
