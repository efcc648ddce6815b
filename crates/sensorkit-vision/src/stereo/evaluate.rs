//! Scoring a disparity map against ground truth, as the Middlebury tables do.
//!
//! ```text
//! bad-t = #{ p ∈ G : d(p) invalid or |d(p) − d_gt(p)| > t } / #G
//! ```
//! over the pixels G that have ground truth (and are in the mask, e.g. non-occluded, when one
//! is given). An invalid estimate counts as bad, so a sparse map cannot look good by leaving
//! out the hard pixels; the density and the error over the valid estimates are reported
//! beside it.

use crate::Image;
use sensorkit_core::error::{Error, Result};

/// Bad-pixel rates and density of a disparity map.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DisparityScore {
    /// Pixels with ground truth (inside the mask).
    pub evaluated_pixels: usize,
    /// Fraction with an error > 1 px or no estimate.
    pub bad1: f64,
    /// Fraction with an error > 2 px or no estimate.
    pub bad2: f64,
    /// Fraction with an estimate.
    pub density: f64,
    /// Mean absolute error over the pixels with an estimate, px.
    pub mean_abs_error: f64,
}

/// Scores `estimate` against `truth` (both in pixels; non-finite or ≤ 0 truth means unknown),
/// counting only pixels where `mask` is true when a mask is given.
pub fn evaluate_disparity(
    estimate: &Image<f32>,
    truth: &Image<f32>,
    mask: Option<&Image<bool>>,
) -> Result<DisparityScore> {
    let size = (estimate.width(), estimate.height());
    if size != (truth.width(), truth.height()) || mask.is_some_and(|m| (m.width(), m.height()) != size) {
        return Err(Error::invalid(format!(
            "disparity {}×{} and ground truth {}×{} (or mask) sizes differ",
            size.0,
            size.1,
            truth.width(),
            truth.height()
        )));
    }
    let (mut n, mut bad1, mut bad2, mut valid, mut abs) = (0usize, 0usize, 0usize, 0usize, 0.0f64);
    for (i, (&e, &t)) in estimate.as_slice().iter().zip(truth.as_slice()).enumerate() {
        if !(t.is_finite() && t > 0.0) || mask.is_some_and(|m| !m.as_slice()[i]) {
            continue;
        }
        n += 1;
        if e.is_finite() {
            valid += 1;
            let err = f64::from((e - t).abs());
            abs += err;
            bad1 += usize::from(err > 1.0);
            bad2 += usize::from(err > 2.0);
        } else {
            bad1 += 1;
            bad2 += 1;
        }
    }
    let frac = |k: usize| if n == 0 { 0.0 } else { k as f64 / n as f64 };
    Ok(DisparityScore {
        evaluated_pixels: n,
        bad1: frac(bad1),
        bad2: frac(bad2),
        density: frac(valid),
        mean_abs_error: if valid == 0 { 0.0 } else { abs / valid as f64 },
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn invalid_estimates_count_as_bad_and_unknown_truth_is_skipped() {
        let truth = Image::from_vec(4, 1, vec![10.0, 10.0, 10.0, 0.0]).unwrap();
        let est = Image::from_vec(4, 1, vec![10.5, 11.5, f32::INFINITY, 3.0]).unwrap();
        let s = evaluate_disparity(&est, &truth, None).unwrap();
        assert_eq!(s.evaluated_pixels, 3);
        assert!((s.bad1 - 2.0 / 3.0).abs() < 1e-12);
        assert!((s.bad2 - 1.0 / 3.0).abs() < 1e-12);
        assert!((s.density - 2.0 / 3.0).abs() < 1e-12);
        assert!((s.mean_abs_error - 1.0).abs() < 1e-12);
        let mask = Image::from_vec(4, 1, vec![true, false, false, true]).unwrap();
        let m = evaluate_disparity(&est, &truth, Some(&mask)).unwrap();
        assert_eq!((m.evaluated_pixels, m.bad1), (1, 0.0));
        assert!(evaluate_disparity(&est, &Image::new(3, 1), None).is_err());
    }
}
