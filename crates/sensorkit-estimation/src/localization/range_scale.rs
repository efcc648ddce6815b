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
//! ŝ = argmin_s score(s)   over a coarse grid, then a golden-section search around the best
//!                         grid value until the bracket is narrower than the tolerance
//! ```
//!
//! This is the innovation log-likelihood `Σ −½(ν²/S + ln S)` with the `ln S` term dropped and
//! outliers capped: `S = H P Hᵀ + σ²` has the fixed range variance σ² and a covariance P driven
//! by the same odometry for every `s`, so `ln S` hardly depends on `s`, while a wrong scale
//! makes the innovations systematically large. Capping at the gate gives a rejected range the
//! same penalty for every `s`, so every candidate is scored on the same observations.
//!
//! Each candidate is one run of the filter over a log prepared once (`range_run`: the
//! motion front-end's increments, composed between ranges for the EKF), and the defaults cost
//! 11 grid runs and about 10 golden-section runs (the former 0.001 grid cost 42).
//!
//! The estimate is truth-free: it reads only the motion records, the ranges and the map
//! (`truth` records are never read by the localizer except to report errors, and the score
//! does not use those errors).

use super::localizer::LocalizationParams;
use super::range_run::RangeRun;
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
    /// Step of the coarse grid (default 0.02); the golden-section search spans the best grid
    /// value ± this.
    pub coarse_step: f64,
    /// The golden-section search stops when its bracket is narrower than this (default 5e-4:
    /// ŝ to 0.05 %).
    pub tolerance: f64,
    /// The localizer run for each candidate (default [`LocalizationParams::default`]).
    pub localization: LocalizationParams,
}

impl Default for RangeScaleParams {
    fn default() -> Self {
        RangeScaleParams {
            min: 0.90,
            max: 1.10,
            coarse_step: 0.02,
            tolerance: 5e-4,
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

/// True when the log has range observations and no record of another exteroceptive sensor
/// (`landmarks`, `scan`, `sonar`, `sonar_image`): the logs for which a range scale and σ are
/// estimated by default. A log with scans and beacon ranges keeps its ranges as they are.
pub fn has_only_range_observations(records: &[Stamped]) -> bool {
    let ranges =
        records.iter().any(|s| matches!(&s.record, Record::Ranges { observations, .. } if !observations.is_empty()));
    ranges
        && !records.iter().any(|s| {
            matches!(
                s.record,
                Record::Landmarks { .. } | Record::Scan(_) | Record::Sonar { .. } | Record::SonarImage(_)
            )
        })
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
    check_scale_params(params)?;
    let run = RangeRun::new(records, &params.localization)?;
    search_scale(&run, map, params, None, None)
}

fn check_scale_params(p: &RangeScaleParams) -> Result<()> {
    for (v, name) in [(p.min, "min"), (p.coarse_step, "coarse step"), (p.tolerance, "tolerance")] {
        sensorkit_core::error::ensure_positive(v, &format!("range scale {name}"))?;
    }
    if !(p.max >= p.min && p.max.is_finite()) {
        return Err(Error::invalid(format!("range scale grid [{}, {}] is not valid", p.min, p.max)));
    }
    Ok(())
}

/// The scale search on a prepared run with range σ `sigma` (`None`: the records' own). With
/// `around` (a later round of [`super::estimate_range_model`]): when it scores no worse than its
/// neighbours at ± the tolerance it is returned as it is (the scale repeats); otherwise only the
/// golden-section search about it runs, and when its best value lands on that bracket's edge,
/// the full search runs instead.
pub(crate) fn search_scale(
    run: &RangeRun,
    map: &LandmarkMap,
    p: &RangeScaleParams,
    sigma: Option<f64>,
    around: Option<f64>,
) -> Result<Option<RangeScaleEstimate>> {
    check_scale_params(p)?;
    let gate = chi2_quantile(p.localization.gate_probability, 1.0)?;
    let mut evaluated: Vec<(f64, f64)> = Vec::new();
    // The score at s, +∞ when no range is associated (recorded only when finite).
    let mut score = |s: f64| -> Result<f64> {
        let nis = run.range_nis(map, s, sigma)?;
        if nis.is_empty() {
            return Ok(f64::INFINITY);
        }
        let v = nis.iter().map(|n| n.min(gate)).sum::<f64>() / nis.len() as f64;
        evaluated.push((s, v));
        Ok(v)
    };
    let lowest = f64::MIN_POSITIVE;
    if let Some(centre) = around.filter(|c| c.is_finite() && *c > 0.0) {
        // The former scale still best at the tolerance's resolution: it repeats (3 runs).
        let at = [score(centre)?, score((centre - p.tolerance).max(lowest))?, score(centre + p.tolerance)?];
        if at[0].is_finite() && at[0] <= at[1] && at[0] <= at[2] {
            return Ok(Some(RangeScaleEstimate { scale: centre, score: at[0], evaluated }));
        }
        let (lo, hi) = ((centre - p.coarse_step).max(lowest), centre + p.coarse_step);
        let (s, _) = golden_section(&mut score, lo, hi, p.tolerance)?;
        if s - lo > p.tolerance && hi - s > p.tolerance {
            return Ok(best_of(evaluated));
        }
    }
    let n = ((p.max - p.min) / p.coarse_step + 1e-9).floor() as usize;
    let mut coarse: Option<(f64, f64)> = None;
    for s in (0..=n).map(|i| p.min + i as f64 * p.coarse_step) {
        let v = score(s)?;
        if v.is_finite() && coarse.is_none_or(|b| v < b.1) {
            coarse = Some((s, v));
        }
    }
    let Some((c, _)) = coarse else { return Ok(None) };
    golden_section(&mut score, (c - p.coarse_step).max(lowest), c + p.coarse_step, p.tolerance)?;
    Ok(best_of(evaluated))
}

fn best_of(evaluated: Vec<(f64, f64)>) -> Option<RangeScaleEstimate> {
    let (scale, score) = evaluated.iter().copied().min_by(|a, b| a.1.total_cmp(&b.1))?;
    Some(RangeScaleEstimate { scale, score, evaluated })
}

/// Golden-section search for a minimum of `f` in `[lo, hi]` until the bracket is narrower than
/// `tolerance`; returns the best point evaluated and its value.
fn golden_section(
    f: &mut impl FnMut(f64) -> Result<f64>,
    mut lo: f64,
    mut hi: f64,
    tolerance: f64,
) -> Result<(f64, f64)> {
    let r = (5f64.sqrt() - 1.0) / 2.0;
    let (mut c, mut d) = (hi - r * (hi - lo), lo + r * (hi - lo));
    let (mut fc, mut fd) = (f(c)?, f(d)?);
    while hi - lo > tolerance {
        if fc <= fd {
            (hi, d, fd) = (d, c, fc);
            c = hi - r * (hi - lo);
            fc = f(c)?;
        } else {
            (lo, c, fc) = (c, d, fd);
            d = lo + r * (hi - lo);
            fd = f(d)?;
        }
    }
    Ok(if fc <= fd { (c, fc) } else { (d, fd) })
}
