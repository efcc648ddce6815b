//! What one run's NEES or NIS values say, in numbers a report can show: mean, median, the
//! fraction inside the per-sample band, the band of the mean, and a verdict.
//!
//! A mean alone lies: one pose with a near-singular covariance gives a NEES of 10¹¹ and a mean
//! of 10⁸ while nearly every pose is fine. So the summary carries the median and the fraction of
//! samples inside their own two-sided χ² band beside the mean, and the NEES of a rank-deficient
//! covariance is taken on its supported subspace ([`nees_on_support`]):
//!
//! ```text
//! P = Σᵢ λᵢ vᵢ vᵢᵀ,   supported: λᵢ > ε λ_max  (ε = 1e-9)
//! NEES = Σ_supported (vᵢᵀ e)² / λᵢ  ~ χ²(rank)
//! ```
//!
//! The error along an unsupported direction is left out (a covariance that claims certainty
//! there cannot be tested by a quadratic form); such samples are counted as `rank_deficient`,
//! and a covariance with no supported direction (zero, or not finite) is skipped and counted.
//! Non-finite values (an outlier's NIS) are counted apart and left out of the mean and median;
//! they count as outside the band.
//!
//! Verdict: the mean against the band of the mean, `[χ²_{Σd}((1 − p)/2), χ²_{Σd}((1 + p)/2)] / K`
//! (Bar-Shalom's time-averaged test). The band assumes independent samples; the NEES of one run
//! is correlated in time, so the band is narrow for it, and a flag is a reason to look.

use super::consistency::chi2_band;
use nalgebra::{SMatrix, SVector};
use sensorkit_core::error::{Error, Result};
use sensorkit_core::uncertainty::chi2_quantile;

/// Eigenvalues at or below this fraction of the largest are treated as zero.
pub const SUPPORT_TOLERANCE: f64 = 1e-9;

/// NEES `eᵀ P⁺ e` on the supported subspace of `cov` and its degrees of freedom (the rank), or
/// `None` when `cov` or `error` is not finite or `cov` has no supported direction.
pub fn nees_on_support<const N: usize>(error: &SVector<f64, N>, cov: &SMatrix<f64, N, N>) -> Option<(f64, usize)> {
    if !(error.iter().all(|v| v.is_finite()) && cov.iter().all(|v| v.is_finite())) {
        return None;
    }
    let sym = 0.5 * (cov + cov.transpose());
    let eig = nalgebra::DMatrix::from_column_slice(N, N, sym.as_slice()).symmetric_eigen();
    let max = eig.eigenvalues.max();
    if !(max > 0.0) {
        return None;
    }
    let (mut value, mut rank) = (0.0, 0);
    for (i, &l) in eig.eigenvalues.iter().enumerate() {
        if l > SUPPORT_TOLERANCE * max {
            value += eig.eigenvectors.column(i).iter().zip(error.iter()).map(|(a, b)| a * b).sum::<f64>().powi(2) / l;
            rank += 1;
        }
    }
    Some((value, rank))
}

/// Whether a run's statistic agrees with its χ² model.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Verdict {
    /// The mean is inside the band of the mean.
    Inside,
    /// The mean is above the band: errors larger than the filter claims (optimistic, or diverging).
    Above,
    /// The mean is below the band: errors smaller than the filter claims (pessimistic).
    Below,
}

impl Verdict {
    /// `"inside"`, `"above"` or `"below"`.
    pub fn name(self) -> &'static str {
        match self {
            Verdict::Inside => "inside",
            Verdict::Above => "above",
            Verdict::Below => "below",
        }
    }
}

/// The summary of one run's NEES or NIS values (see the module doc).
#[derive(Debug, Clone, PartialEq)]
pub struct ConsistencySummary {
    /// Finite values used.
    pub count: usize,
    /// Values left out because they were not finite (counted as outside the band).
    pub non_finite: usize,
    /// Samples with a rank-deficient covariance, taken on the supported subspace.
    pub rank_deficient: usize,
    /// Samples skipped: no supported direction, or not finite.
    pub skipped: usize,
    /// Mean of the finite values.
    pub mean: f64,
    /// Median of the finite values.
    pub median: f64,
    /// The mean a consistent filter gives: the mean degrees of freedom.
    pub expected_mean: f64,
    /// The band probability p (default 0.95).
    pub probability: f64,
    /// Fraction of all values (non-finite ones included) inside their own two-sided band at p.
    pub fraction_inside: f64,
    /// The band of the mean at p.
    pub mean_band: (f64, f64),
    /// The mean against its band.
    pub verdict: Verdict,
}

impl ConsistencySummary {
    /// True when the verdict is not [`Verdict::Inside`].
    pub fn flagged(&self) -> bool {
        self.verdict != Verdict::Inside
    }
}

/// Summarizes `samples` = `(value, degrees of freedom)` at band probability `p`; `rank_deficient`
/// and `skipped` are passed through (the caller computed the values). `None` without a finite
/// value with at least one degree of freedom.
///
/// ```
/// use sensorkit::filters::consistency_summary::{summarize, Verdict};
/// // Nine ordinary χ²₁ values and one huge one: the mean flags it, the median does not move.
/// let mut v: Vec<(f64, usize)> = [0.1, 0.5, 1.0, 0.3, 2.0, 0.8, 1.5, 0.2, 0.6].iter().map(|&x| (x, 1)).collect();
/// v.push((1e6, 1));
/// let s = summarize(&v, 0, 0, 0.95)?.unwrap();
/// assert_eq!(s.verdict, Verdict::Above);
/// assert!((s.median - 0.7).abs() < 1e-12 && (s.fraction_inside - 0.9).abs() < 1e-12);
/// # Ok::<(), sensorkit::Error>(())
/// ```
pub fn summarize(
    samples: &[(f64, usize)],
    rank_deficient: usize,
    skipped: usize,
    p: f64,
) -> Result<Option<ConsistencySummary>> {
    if !(p > 0.0 && p < 1.0) {
        return Err(Error::invalid(format!("band probability {p} is not in (0, 1)")));
    }
    let usable: Vec<(f64, usize)> = samples.iter().copied().filter(|s| s.1 > 0 && !s.0.is_nan()).collect();
    let mut finite: Vec<(f64, usize)> = usable.iter().copied().filter(|s| s.0.is_finite()).collect();
    if finite.is_empty() {
        return Ok(None);
    }
    let n = finite.len();
    let dof: usize = finite.iter().map(|s| s.1).sum();
    let mean = finite.iter().map(|s| s.0).sum::<f64>() / n as f64;
    finite.sort_by(|a, b| a.0.total_cmp(&b.0));
    let median = if n % 2 == 1 { finite[n / 2].0 } else { 0.5 * (finite[n / 2 - 1].0 + finite[n / 2].0) };
    // Per-sample bands, once per number of degrees of freedom.
    let mut bands: Vec<(usize, f64, f64)> = Vec::new();
    let mut inside = 0usize;
    for &(v, d) in &finite {
        let band = match bands.iter().find(|b| b.0 == d) {
            Some(b) => *b,
            None => {
                let b = (d, chi2_quantile((1.0 - p) / 2.0, d as f64)?, chi2_quantile((1.0 + p) / 2.0, d as f64)?);
                bands.push(b);
                b
            }
        };
        inside += usize::from(band.1 <= v && v <= band.2);
    }
    let mean_band = chi2_band(dof as f64, n, p)?;
    let verdict = if mean > mean_band.1 {
        Verdict::Above
    } else if mean < mean_band.0 {
        Verdict::Below
    } else {
        Verdict::Inside
    };
    Ok(Some(ConsistencySummary {
        count: n,
        non_finite: usable.len() - n,
        rank_deficient,
        skipped,
        mean,
        median,
        expected_mean: dof as f64 / n as f64,
        probability: p,
        fraction_inside: inside as f64 / usable.len() as f64,
        mean_band,
        verdict,
    }))
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Matrix3, Vector3};

    #[test]
    fn a_rank_deficient_covariance_is_tested_on_its_support_only() {
        // P = diag(4, 1, 6e-23): the third direction is unsupported; its error 1e-5 would give
        // a NEES of 1.7e12 through the inverse.
        let p = Matrix3::from_diagonal(&Vector3::new(4.0, 1.0, 6e-23));
        let e = Vector3::new(2.0, 1.0, 1e-5);
        let (v, rank) = nees_on_support(&e, &p).unwrap();
        assert_eq!(rank, 2);
        assert!((v - 2.0).abs() < 1e-12, "{v}");
        // A full-rank covariance gives eᵀP⁻¹e (hand value 1 + 1 + 1).
        let p = Matrix3::from_diagonal(&Vector3::new(4.0, 1.0, 0.25));
        let (v, rank) = nees_on_support(&Vector3::new(2.0, 1.0, 0.5), &p).unwrap();
        assert_eq!(rank, 3);
        assert!((v - 3.0).abs() < 1e-12);
        // Nothing supported, or not finite: no value.
        assert!(nees_on_support(&e, &Matrix3::zeros()).is_none());
        assert!(nees_on_support(&Vector3::new(f64::NAN, 0.0, 0.0), &p).is_none());
        assert!(nees_on_support(&e, &(p * f64::INFINITY)).is_none());
    }

    #[test]
    fn the_summary_reports_median_fraction_and_verdict_and_counts_non_finite_values() {
        let mut s: Vec<(f64, usize)> = (0..99).map(|i| (3.0 + ((i % 7) as f64 - 3.0) * 0.5, 3)).collect();
        let consistent = summarize(&s, 0, 0, 0.95).unwrap().unwrap();
        assert_eq!(consistent.verdict, Verdict::Inside, "{consistent:?}");
        assert!((consistent.expected_mean - 3.0).abs() < 1e-12);
        s.push((f64::INFINITY, 3));
        let with_outlier = summarize(&s, 2, 1, 0.95).unwrap().unwrap();
        assert_eq!((with_outlier.count, with_outlier.non_finite, with_outlier.rank_deficient), (99, 1, 2));
        assert!((with_outlier.mean - consistent.mean).abs() < 1e-12);
        assert!(with_outlier.fraction_inside < consistent.fraction_inside);
        // A filter whose errors are twice what it claims.
        let big: Vec<(f64, usize)> = s.iter().map(|v| (v.0 * 2.0, v.1)).collect();
        assert!(summarize(&big, 0, 0, 0.95).unwrap().unwrap().flagged());
        let small: Vec<(f64, usize)> = s.iter().map(|v| (v.0 * 0.5, v.1)).collect();
        assert_eq!(summarize(&small, 0, 0, 0.95).unwrap().unwrap().verdict, Verdict::Below);
        assert!(summarize(&[], 0, 0, 0.95).unwrap().is_none());
        assert!(summarize(&s, 0, 0, 1.0).is_err());
    }
}
