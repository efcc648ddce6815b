//! Consistency checks for any filter: NEES, NIS, ANEES bands, time-averaged NIS, whiteness.
//!
//! A filter is consistent when its errors are as large as it claims (Bar-Shalom, Li and
//! Kirubarajan, ch. 5). With estimation error `e = x ⊖ x̂` and innovation `ν`:
//!
//! ```text
//! NEES = eᵀ P⁻¹ e ~ χ²(n),   NIS = νᵀ S⁻¹ ν ~ χ²(m)
//! ANEES over N Monte Carlo runs:  (1/N) Σ NEESᵢ,  N·ANEES ~ χ²(N n)
//! two-sided band at probability p:  [χ²_{N n}((1 − p)/2), χ²_{N n}((1 + p)/2)] / N
//! time-averaged NIS over K steps:   (1/K) Σ NISₖ,  K·avg ~ χ²(Σ mₖ)
//! whiteness: ρ(j) = Σₖ νₖᵀ νₖ₊ⱼ / √(Σₖ νₖᵀνₖ · Σₖ νₖ₊ⱼᵀνₖ₊ⱼ) ≈ N(0, 1/((K − j) m)) for white normalized ν
//!             (the sums run over the K − j pairs k = 1 … K − j)
//! ```
//!
//! Compute the NIS before gating (the update functions do): gating first would hide exactly
//! the large innovations that reveal an inconsistent filter.

use nalgebra::{SMatrix, SVector};
use sensorkit_core::error::{Error, Result};
use sensorkit_core::uncertainty::chi2_quantile;
use sensorkit_core::uncertainty::covariance::cholesky;

/// The normalized estimation error squared `eᵀ P⁻¹ e`, with `e` the error (angles already
/// differenced on the circle). P must be positive definite.
pub fn nees<const N: usize>(error: &SVector<f64, N>, cov: &SMatrix<f64, N, N>) -> Result<f64> {
    quadratic_form(error, cov, "state covariance P")
}

/// The normalized innovation squared `νᵀ S⁻¹ ν`.
pub fn nis<const M: usize>(innovation: &SVector<f64, M>, cov: &SMatrix<f64, M, M>) -> Result<f64> {
    quadratic_form(innovation, cov, "innovation covariance S")
}

fn quadratic_form<const N: usize>(v: &SVector<f64, N>, cov: &SMatrix<f64, N, N>, name: &str) -> Result<f64> {
    if !v.iter().all(|x| x.is_finite()) {
        return Err(Error::invalid(format!("error vector for {name} is not finite")));
    }
    let chol = cholesky(cov, name)?;
    Ok(v.dot(&chol.solve(v)))
}

/// A statistic and its two-sided χ² acceptance band.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BandCheck {
    /// The averaged statistic (ANEES, time-averaged NIS…).
    pub value: f64,
    /// Lower end of the band.
    pub lower: f64,
    /// Upper end of the band.
    pub upper: f64,
    /// `lower ≤ value ≤ upper`.
    pub inside: bool,
}

/// The two-sided band at probability `p` for the mean of `count` values whose sum is
/// χ²(`total_dof`): `[χ²((1 − p)/2), χ²((1 + p)/2)] / count`.
pub fn chi2_band(total_dof: f64, count: usize, p: f64) -> Result<(f64, f64)> {
    if count == 0 {
        return Err(Error::invalid("a χ² band needs at least one sample"));
    }
    if !(p > 0.0 && p < 1.0) {
        return Err(Error::invalid(format!("band probability {p} is not in (0, 1)")));
    }
    let n = count as f64;
    Ok((chi2_quantile((1.0 - p) / 2.0, total_dof)? / n, chi2_quantile((1.0 + p) / 2.0, total_dof)? / n))
}

/// ANEES: the mean of NEES values of `dof` states over Monte Carlo runs (at one time step),
/// checked against its two-sided band at probability `p`.
pub fn anees(nees_values: &[f64], dof: usize, p: f64) -> Result<BandCheck> {
    averaged(nees_values, (dof * nees_values.len()) as f64, p)
}

/// The time-averaged NIS of one run: `samples` are `(nis, measurement size)`; the band uses
/// the sum of the measurement sizes as degrees of freedom.
pub fn time_averaged_nis(samples: &[(f64, usize)], p: f64) -> Result<BandCheck> {
    let dof: usize = samples.iter().map(|s| s.1).sum();
    let values: Vec<f64> = samples.iter().map(|s| s.0).collect();
    averaged(&values, dof as f64, p)
}

fn averaged(values: &[f64], total_dof: f64, p: f64) -> Result<BandCheck> {
    let (lower, upper) = chi2_band(total_dof, values.len(), p)?;
    if let Some(v) = values.iter().find(|v| !v.is_finite()) {
        return Err(Error::invalid(format!("consistency statistic {v} is not finite")));
    }
    let value = values.iter().sum::<f64>() / values.len() as f64;
    Ok(BandCheck { value, lower, upper, inside: lower <= value && value <= upper })
}

/// The result of the innovation whiteness test.
#[derive(Debug, Clone, PartialEq)]
pub struct Whiteness {
    /// ρ(j) for lags j = 1 … max_lag.
    pub autocorrelation: Vec<f64>,
    /// The bound `z / √((K − j) M)` for lags j = 1 … max_lag (index j − 1), with `z` the
    /// two-sided normal quantile Bonferroni-corrected over the lags.
    pub bound: Vec<f64>,
    /// True when every |ρ(j)| is within its bound.
    pub white: bool,
}

/// Tests an innovation sequence for whiteness: the normalized autocorrelation at lags
/// 1 … `max_lag`, each against `z/√((K − j) M)` where `z` is the two-sided normal quantile at
/// probability `1 − (1 − p)/max_lag` (Bonferroni over the lags).
///
/// The bound assumes normalized innovations (`S^{-1/2} ν`, identity covariance). At lag j the
/// sums run over the `K − j` pairs, so the numerator has variance `(K − j) M` and the
/// denominator is ≈ `(K − j) M`: ρ(j) has variance `1/((K − j) M)`, and the bound of lag j is
/// `z/√((K − j) M)`. (A single bound `z/√(K M)` would be too tight by `√(K/(K − j))` and reject
/// white sequences too often when `max_lag` is not small against K.)
pub fn innovation_whiteness<const M: usize>(
    innovations: &[SVector<f64, M>],
    max_lag: usize,
    p: f64,
) -> Result<Whiteness> {
    let k = innovations.len();
    if max_lag == 0 || max_lag >= k {
        return Err(Error::invalid(format!("whiteness test needs 0 < max_lag < {k} samples, got {max_lag}")));
    }
    if !(p > 0.0 && p < 1.0) {
        return Err(Error::invalid(format!("whiteness probability {p} is not in (0, 1)")));
    }
    let per_lag = 1.0 - (1.0 - p) / max_lag as f64;
    let z = chi2_quantile(per_lag, 1.0)?.sqrt();
    let mut autocorrelation = Vec::with_capacity(max_lag);
    for j in 1..=max_lag {
        let (mut num, mut a, mut b) = (0.0, 0.0, 0.0);
        for i in 0..k - j {
            num += innovations[i].dot(&innovations[i + j]);
            a += innovations[i].norm_squared();
            b += innovations[i + j].norm_squared();
        }
        let den = (a * b).sqrt();
        if !(den > 0.0 && den.is_finite()) {
            return Err(Error::invalid("whiteness test of a zero or non-finite innovation sequence"));
        }
        autocorrelation.push(num / den);
    }
    let bound: Vec<f64> = (1..=max_lag).map(|j| z / (((k - j) * M) as f64).sqrt()).collect();
    let white = autocorrelation.iter().zip(&bound).all(|(r, b)| r.abs() <= *b);
    Ok(Whiteness { autocorrelation, bound, white })
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector1;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;
    use rand_distr::{Distribution, StandardNormal};

    #[test]
    fn whiteness_bounds_grow_with_the_lag() {
        let v: Vec<SVector<f64, 2>> =
            (0..10).map(|i| nalgebra::Vector2::new((i as f64).sin(), (i as f64).cos())).collect();
        let w = innovation_whiteness(&v, 4, 0.95).unwrap();
        let z = chi2_quantile(1.0 - 0.05 / 4.0, 1.0).unwrap().sqrt();
        assert_eq!(w.bound.len(), 4);
        for (j, b) in (1..=4).zip(&w.bound) {
            assert!((b - z / ((2 * (10 - j)) as f64).sqrt()).abs() < 1e-12, "{w:?}");
        }
    }

    #[test]
    fn a_white_sequence_passes_at_large_lags_about_as_often_as_promised() {
        // K = 40 scalar samples tested up to lag 30: the pairs at lag 30 are only 10, where a
        // single bound z/√K would be twice too tight. Seeds 1, 2, 3 give rates 0.010, 0.008, 0.013
        // (single bound: 0.52, 0.51, 0.51).
        let seed = 5;
        println!("seed {seed}");
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let (trials, k, max_lag, p) = (400, 40, 30, 0.95);
        let z = chi2_quantile(1.0 - (1.0 - p) / max_lag as f64, 1.0).unwrap().sqrt();
        let (mut rejected, mut rejected_by_single_bound) = (0, 0);
        for _ in 0..trials {
            let v: Vec<SVector<f64, 1>> = (0..k).map(|_| Vector1::new(StandardNormal.sample(&mut rng))).collect();
            let w = innovation_whiteness(&v, max_lag, p).unwrap();
            rejected += usize::from(!w.white);
            // The former single bound z/√(K M), for comparison.
            rejected_by_single_bound += usize::from(w.autocorrelation.iter().any(|r| r.abs() > z / (k as f64).sqrt()));
        }
        let rate = rejected as f64 / trials as f64;
        let single = rejected_by_single_bound as f64 / trials as f64;
        println!("rejection rate {rate}, with the single bound z/√K {single}");
        // The single bound is far too strict here: the comparison shows the test can fail.
        assert!(single > 0.10, "{single}");
        // Bonferroni makes the test conservative, so the rate should be at most 1 − p = 0.05;
        // 0.10 is 1 − p plus > 4.5 binomial standard deviations (√(0.05·0.95/400) ≈ 0.011).
        assert!(rate <= 0.10, "white sequence rejected in {rate} of the trials");
    }
}
