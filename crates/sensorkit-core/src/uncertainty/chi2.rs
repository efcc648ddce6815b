//! χ² quantiles and the 1D normal probabilities of the course.

use crate::error::{Error, Result};
use statrs::distribution::{ChiSquared, ContinuousCDF};

/// The quantile of the χ² distribution with `dof` degrees of freedom at probability `p`:
/// the gate `γ` with `Pr{χ²_dof ≤ γ} = p`. For example `chi2_quantile(0.95, 2) = 5.991`.
///
/// ```
/// let g = sensorkit::uncertainty::chi2_quantile(0.95, 2.0).unwrap();
/// assert!((g - 5.991464547107979).abs() < 1e-9);
/// ```
pub fn chi2_quantile(p: f64, dof: f64) -> Result<f64> {
    if !(p > 0.0 && p < 1.0) {
        return Err(Error::invalid(format!("χ² probability {p} is not in (0, 1)")));
    }
    let dist = ChiSquared::new(dof).map_err(|_| Error::invalid(format!("χ² degrees of freedom {dof} must be > 0")))?;
    let q = dist.inverse_cdf(p);
    if q.is_finite() && q >= 0.0 {
        return Ok(q);
    }
    // statrs's inverse gives NaN in the lower tail of small degrees of freedom (χ²₁ at 0.025):
    // bisect the CDF instead, on [0, hi] with hi doubled until it holds p.
    let mut hi = dof.max(1.0);
    while dist.cdf(hi) < p && hi < 1e300 {
        hi *= 2.0;
    }
    let mut lo = 0.0;
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if dist.cdf(mid) < p {
            lo = mid;
        } else {
            hi = mid;
        }
        if hi - lo <= 1e-15 * hi {
            break;
        }
    }
    Ok(0.5 * (lo + hi))
}

/// The χ² cumulative distribution `Pr{χ²_dof ≤ x}`.
pub fn chi2_cdf(x: f64, dof: f64) -> Result<f64> {
    let dist = ChiSquared::new(dof).map_err(|_| Error::invalid(format!("χ² degrees of freedom {dof} must be > 0")))?;
    Ok(dist.cdf(x))
}

/// `Pr{|x − μ| ≤ kσ}` for a 1D Gaussian: `erf(k/√2)` (0.6827, 0.9545, 0.9973 for k = 1, 2, 3).
pub fn probability_within_sigma(k: f64) -> f64 {
    statrs::function::erf::erf(k.abs() / std::f64::consts::SQRT_2)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lower_tail_quantiles_of_one_degree_of_freedom_are_finite() {
        // scipy.stats.chi2.ppf(0.025, 1) = 0.000982069117..., ppf(0.0005, 1) = 3.92699e-07.
        assert!((chi2_quantile(0.025, 1.0).unwrap() - 0.000_982_069_117_175_255_5).abs() < 1e-12);
        assert!((chi2_quantile(0.0005, 1.0).unwrap() / 3.926_991_331_029_226_5e-7 - 1.0).abs() < 1e-6);
        // The upper tail still comes from statrs: ppf(0.975, 1) = 5.02388618731...
        assert!((chi2_quantile(0.975, 1.0).unwrap() - 5.023_886_187_314_888).abs() < 1e-9);
    }

    #[test]
    fn course_sigma_probabilities() {
        assert!((probability_within_sigma(1.0) - 0.682689492).abs() < 1e-9);
        assert!((probability_within_sigma(2.0) - 0.954499736).abs() < 1e-9);
        assert!((probability_within_sigma(3.0) - 0.997300204).abs() < 1e-9);
        // The slides' rounded values.
        assert_eq!((probability_within_sigma(1.0) * 100.0).round() / 100.0, 0.68);
        assert_eq!((probability_within_sigma(2.0) * 100.0).round() / 100.0, 0.95);
        assert_eq!((probability_within_sigma(3.0) * 1000.0).round() / 1000.0, 0.997);
    }

    #[test]
    fn chi2_quantiles_match_tables() {
        // Standard table values.
        assert!((chi2_quantile(0.95, 1.0).unwrap() - 3.841458820694124).abs() < 1e-9);
        assert!((chi2_quantile(0.99, 3.0).unwrap() - 11.344866730144373).abs() < 1e-8);
        // 2 dof is closed-form: −2 ln(1 − p).
        assert!((chi2_quantile(0.95, 2.0).unwrap() + 2.0 * (0.05f64).ln()).abs() < 1e-9);
        assert!(chi2_quantile(1.0, 2.0).is_err());
        assert!(chi2_quantile(0.5, 0.0).is_err());
        assert!((chi2_cdf(5.991464547107979, 2.0).unwrap() - 0.95).abs() < 1e-12);
    }
}
