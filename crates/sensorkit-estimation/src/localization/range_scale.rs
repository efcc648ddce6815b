//! Estimating a range scale factor from the innovations alone, without ground truth.
//!
//! Range sensors (UWB, sonar time of flight) often report distances that are a few percent
//! too long or short. Fitting that factor against a ground-truth path tunes the product to
//! one data set; here it is estimated from the log itself. For a candidate scale `s` every
//! range is divided by `s`, the localizer runs over the whole log, and the score is the mean
//! truncated NIS of the associated range observations:
//!
//! ```text
//! score(s) = (1/n) Σᵢ min(νᵢ² / Sᵢ, g),   g = χ²₁(gate_probability)   (the localizer's gate)
//! ŝ = argmin_s score(s)   over a coarse grid, then a fine grid around the best coarse value
//! ```
//!
//! This is the innovation log-likelihood `Σ −½(ν²/S + ln S)` with the `ln S` term dropped and
//! outliers capped: `S = H P Hᵀ + σ²` has the fixed range variance σ² and a covariance P driven
//! by the same odometry for every `s`, so `ln S` hardly depends on `s`, while a wrong scale
//! makes the innovations systematically large. Capping at the gate gives a rejected range the
//! same penalty for every `s`, so every candidate is scored on the same observations.
//!
//! The estimate is truth-free: it reads only the motion records, the ranges and the map
//! (`truth` records are never read by the localizer except to report errors, and the score
//! does not use those errors).

use super::localizer::LocalizationParams;
use super::run::localize;
use sensorkit_core::error::{Error, Result};
use sensorkit_core::log::{RangeObservation, Record, Stamped};
use sensorkit_core::map::LandmarkMap;
use sensorkit_core::uncertainty::chi2_quantile;

/// The search of [`estimate_range_scale`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RangeScaleParams {
    /// Smallest scale of the coarse grid (default 0.90).
    pub min: f64,
    /// Largest scale of the coarse grid (default 1.10).
    pub max: f64,
    /// Step of the coarse grid (default 0.01).
    pub coarse_step: f64,
    /// The fine grid spans the best coarse value ± this (default 0.01).
    pub fine_half_width: f64,
    /// Step of the fine grid (default 0.001).
    pub fine_step: f64,
    /// The localizer run for each candidate (default [`LocalizationParams::default`]).
    pub localization: LocalizationParams,
}

impl Default for RangeScaleParams {
    fn default() -> Self {
        RangeScaleParams {
            min: 0.90,
            max: 1.10,
            coarse_step: 0.01,
            fine_half_width: 0.01,
            fine_step: 0.001,
            localization: LocalizationParams::default(),
        }
    }
}

/// The result of [`estimate_range_scale`].
#[derive(Debug, Clone, PartialEq)]
pub struct RangeScaleEstimate {
    /// The estimated scale ŝ: divide the measured ranges by it.
    pub scale: f64,
    /// The score (mean truncated NIS) at ŝ.
    pub score: f64,
    /// Every `(s, score)` evaluated, coarse grid first.
    pub evaluated: Vec<(f64, f64)>,
}

/// The log with every `ranges` record's observations and σ replaced by `f(observations, σ)`.
pub(crate) fn map_ranges(
    records: &[Stamped],
    f: impl Fn(&[RangeObservation], Option<f64>) -> (Vec<RangeObservation>, Option<f64>),
) -> Vec<Stamped> {
    records
        .iter()
        .map(|s| match &s.record {
            Record::Ranges { observations, range_sigma } => {
                let (observations, range_sigma) = f(observations, *range_sigma);
                Stamped::new(s.t, Record::Ranges { observations, range_sigma })
            }
            _ => s.clone(),
        })
        .collect()
}

/// The log with every range of its `ranges` records divided by `scale`.
pub fn scale_ranges(records: &[Stamped], scale: f64) -> Vec<Stamped> {
    map_ranges(records, |obs, sigma| {
        (obs.iter().map(|o| RangeObservation { range: o.range / scale, ..*o }).collect(), sigma)
    })
}

/// True when the log has range observations and no other kind of landmark observation (the
/// logs for which a range scale is estimated by default).
pub fn has_only_range_observations(records: &[Stamped]) -> bool {
    let ranges =
        records.iter().any(|s| matches!(&s.record, Record::Ranges { observations, .. } if !observations.is_empty()));
    ranges && !records.iter().any(|s| matches!(s.record, Record::Landmarks { .. }))
}

/// Estimates the range scale of a log from its innovations (see the module doc), or `None`
/// when no range observation is associated with the map.
///
/// ```
/// use sensorkit::localization::{estimate_range_scale, scale_ranges, RangeScaleParams};
/// # use sensorkit::map::{Landmark, LandmarkKind, LandmarkMap};
/// # use sensorkit::log::{RangeObservation, Record, Stamped};
/// # use sensorkit::geometry::Pose2;
/// # use nalgebra::{Matrix2, Matrix3, Vector2};
/// let map = LandmarkMap::new(vec![
///     Landmark::from_mean(1, LandmarkKind::Beacon, Vector2::new(10.0, 0.0), Matrix2::zeros()),
///     Landmark::from_mean(2, LandmarkKind::Beacon, Vector2::new(0.0, 10.0), Matrix2::zeros()),
/// ])?;
/// // A robot standing at the origin whose ranges are 5 % too long.
/// let mut log = vec![Stamped::new(0.0, Record::Start { pose: Pose2::identity(), cov: Some(Matrix3::identity() * 1e-4) })];
/// for k in 1..20 {
///     let observations = vec![RangeObservation { id: 1 + k % 2, range: 10.0 * 1.05 }];
///     log.push(Stamped::new(k as f64, Record::Ranges { observations, range_sigma: Some(0.05) }));
/// }
/// let est = estimate_range_scale(&log, &map, &RangeScaleParams::default())?.unwrap();
/// assert!((est.scale - 1.05).abs() < 0.002);
/// # Ok::<(), sensorkit::Error>(())
/// ```
pub fn estimate_range_scale(
    records: &[Stamped],
    map: &LandmarkMap,
    params: &RangeScaleParams,
) -> Result<Option<RangeScaleEstimate>> {
    let p = params;
    for (v, name) in [(p.min, "min"), (p.coarse_step, "coarse step"), (p.fine_step, "fine step")] {
        sensorkit_core::error::ensure_positive(v, &format!("range scale {name}"))?;
    }
    if !(p.max >= p.min && p.max.is_finite() && p.fine_half_width.is_finite() && p.fine_half_width >= 0.0) {
        return Err(Error::invalid(format!(
            "range scale grid [{}, {}] ± {} is not valid",
            p.min, p.max, p.fine_half_width
        )));
    }
    let gate = chi2_quantile(p.localization.gate_probability, 1.0)?;
    let score = |s: f64| -> Result<Option<f64>> {
        let out = localize(&scale_ranges(records, s), map, &p.localization)?;
        let nis: Vec<f64> = out.stats.nis.iter().filter(|n| n.1 == 1).map(|n| n.0.min(gate)).collect();
        Ok((!nis.is_empty()).then(|| nis.iter().sum::<f64>() / nis.len() as f64))
    };
    let grid = |lo: f64, hi: f64, step: f64| -> Vec<f64> {
        let n = ((hi - lo) / step + 1e-9).floor() as usize;
        (0..=n).map(|i| lo + i as f64 * step).collect()
    };
    let mut evaluated: Vec<(f64, f64)> = Vec::new();
    let mut best: Option<(f64, f64)> = None;
    let visit = |s: f64, evaluated: &mut Vec<(f64, f64)>, best: &mut Option<(f64, f64)>| -> Result<()> {
        if let Some(v) = score(s)? {
            evaluated.push((s, v));
            if best.map_or(true, |b| v < b.1) {
                *best = Some((s, v));
            }
        }
        Ok(())
    };
    for s in grid(p.min, p.max, p.coarse_step) {
        visit(s, &mut evaluated, &mut best)?;
    }
    let Some((coarse, _)) = best else { return Ok(None) };
    let lo = (coarse - p.fine_half_width).max(f64::MIN_POSITIVE);
    for s in grid(lo, coarse + p.fine_half_width, p.fine_step) {
        visit(s, &mut evaluated, &mut best)?;
    }
    Ok(best.map(|(scale, score)| RangeScaleEstimate { scale, score, evaluated }))
}
