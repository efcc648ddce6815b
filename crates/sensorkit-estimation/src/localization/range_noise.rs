//! Estimating the range noise σ from the innovations alone, without ground truth.
//!
//! A range sensor's σ is rarely known: the data sheet gives a best case, and multipath, the
//! antennas and the timing add their own. Choosing σ against a ground-truth path tunes the
//! product to one data set; here it is chosen by covariance matching, so that the range
//! updates' innovations are as large as the filter says they should be. Every range record's
//! σ is set to the candidate, the localizer runs over the whole log, and the statistic is the
//! mean NIS of the range updates that pass the gate:
//!
//! ```text
//! m(σ) = (1/n) Σ_{νᵢ²/Sᵢ ≤ g} νᵢ²/Sᵢ,   Sᵢ = Hᵢ Pᵢ Hᵢᵀ + σ²,   g = χ²₁(gate_probability)
//! target = E[χ²₁ | χ²₁ ≤ g] = F₃(g) / F₁(g)      (0.988 for the default gate 0.999)
//! σ̂ solves m(σ) = target, by false position (Illinois) on ln σ
//! ```
//!
//! The Illinois rule halves the value kept at a bracket end that survives twice, so the bracket
//! shrinks from both sides; it falls back to bisection while an end's m is +∞ (every range
//! gated). Each candidate is one filter run over the log prepared once (`range_run`);
//! about 8 runs from the default bracket, fewer from a warm start in later rounds.
//!
//! For a consistent filter each NIS is χ²₁, so its mean is 1; the gate removes the tail above
//! g, and `x f₁(x) = f₃(x)` gives the truncated mean above. `m` falls as σ grows (S grows with
//! σ², and P with it), so the root is unique in practice; when the bracket does not hold, the
//! nearer bound is returned with `bracketed = false`.
//!
//! σ̂ absorbs whatever the filter does not model elsewhere: with an odometry noise that is too
//! small, the ranges take the blame. [`estimate_range_model`] estimates the range scale
//! ([`super::range_scale`]) and σ together, alternating the two searches until the scale stops
//! moving, because the scale's score is computed with a σ and σ's with a scale.

use super::localizer::LocalizationParams;
use super::range_run::RangeRun;
use super::range_scale::{map_ranges, scale_ranges, search_scale, RangeScaleEstimate, RangeScaleParams};
use sensorkit_core::error::{ensure_positive, Error, Result};
use sensorkit_core::log::Stamped;
use sensorkit_core::map::LandmarkMap;
use sensorkit_core::uncertainty::chi2::{chi2_cdf, chi2_quantile};

/// The search of [`estimate_range_sigma`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RangeSigmaParams {
    /// Smallest σ searched (m) (default 0.01).
    pub min_sigma: f64,
    /// Largest σ searched (m) (default 10).
    pub max_sigma: f64,
    /// The search stops when the bracket's ratio is below `1 + relative_tolerance`, or m is
    /// within 1e-4 of its target (default 1e-3).
    pub relative_tolerance: f64,
    /// The localizer run for each candidate (default [`LocalizationParams::default`]).
    pub localization: LocalizationParams,
}

impl Default for RangeSigmaParams {
    fn default() -> Self {
        RangeSigmaParams {
            min_sigma: 0.01,
            max_sigma: 10.0,
            relative_tolerance: 1e-3,
            localization: LocalizationParams::default(),
        }
    }
}

/// The result of [`estimate_range_sigma`].
#[derive(Debug, Clone, PartialEq)]
pub struct RangeSigmaEstimate {
    /// The estimated range σ̂ (m).
    pub sigma: f64,
    /// The mean gated NIS of the range updates at σ̂ (+∞ when none passed the gate).
    pub mean_nis: f64,
    /// What the mean gated NIS should be, `F₃(g) / F₁(g)`.
    pub target: f64,
    /// The number of range updates inside the gate at σ̂.
    pub count: usize,
    /// False when the root was not inside `[min_sigma, max_sigma]` (σ̂ is then that bound).
    pub bracketed: bool,
    /// Every `(σ, mean gated NIS)` evaluated, in order.
    pub evaluated: Vec<(f64, f64)>,
}

/// The log with the σ of every `ranges` record set to `sigma`.
pub fn set_range_sigma(records: &[Stamped], sigma: f64) -> Vec<Stamped> {
    map_ranges(records, |obs, _| (obs.to_vec(), Some(sigma)))
}

/// `F₃(g) / F₁(g)`: the mean of a χ²₁ variable below the gate g.
fn truncated_chi2_1_mean(gate: f64) -> Result<f64> {
    Ok(chi2_cdf(gate, 3.0)? / chi2_cdf(gate, 1.0)?)
}

/// Estimates the range σ of a log from its innovations (see the module doc), or `None` when no
/// range is associated with the map. The log's ranges are used as they are (scale them first, or
/// use [`estimate_range_model`]); the σ the records carry is replaced by each candidate.
///
/// ```
/// use sensorkit::localization::{estimate_range_sigma, RangeSigmaParams};
/// # use sensorkit::map::{Landmark, LandmarkKind, LandmarkMap};
/// # use sensorkit::log::{RangeObservation, Record, Stamped};
/// # use sensorkit::geometry::Pose2;
/// # use nalgebra::{Matrix2, Matrix3, Vector2};
/// let map = LandmarkMap::new(vec![
///     Landmark::from_mean(1, LandmarkKind::Beacon, Vector2::new(10.0, 0.0), Matrix2::zeros()),
///     Landmark::from_mean(2, LandmarkKind::Beacon, Vector2::new(0.0, 10.0), Matrix2::zeros()),
/// ])?;
/// // A robot standing at the origin, whose ranges alternate ± 0.2 m about the truth; the
/// // records claim σ = 1 m.
/// let mut log = vec![Stamped::new(0.0, Record::Start { pose: Pose2::identity(), cov: Some(Matrix3::identity() * 1e-4) })];
/// for k in 1..200 {
///     let range = 10.0 + if k % 4 < 2 { 0.2 } else { -0.2 };
///     let observations = vec![RangeObservation { id: 1 + k % 2, range }];
///     log.push(Stamped::new(k as f64, Record::Ranges { observations, range_sigma: Some(1.0) }));
/// }
/// let est = estimate_range_sigma(&log, &map, &RangeSigmaParams::default())?.unwrap();
/// assert!(est.bracketed && (est.sigma - 0.2).abs() < 0.01, "{}", est.sigma);
/// # Ok::<(), sensorkit::Error>(())
/// ```
pub fn estimate_range_sigma(
    records: &[Stamped],
    map: &LandmarkMap,
    params: &RangeSigmaParams,
) -> Result<Option<RangeSigmaEstimate>> {
    let run = RangeRun::new(records, &params.localization)?;
    search_sigma(&run, map, params, 1.0, None)
}

/// The σ search on a prepared run whose ranges are divided by `scale`. With `start`, the
/// bracket begins at `start / 2 … 2 start` and widens fourfold (within the bounds) until it holds.
pub(crate) fn search_sigma(
    run: &RangeRun,
    map: &LandmarkMap,
    params: &RangeSigmaParams,
    scale: f64,
    start: Option<f64>,
) -> Result<Option<RangeSigmaEstimate>> {
    let p = params;
    ensure_positive(p.min_sigma, "range σ search minimum")?;
    ensure_positive(p.relative_tolerance, "range σ search tolerance")?;
    if !(p.max_sigma >= p.min_sigma && p.max_sigma.is_finite()) {
        return Err(Error::invalid(format!("range σ search [{}, {}] is not valid", p.min_sigma, p.max_sigma)));
    }
    let gate = chi2_quantile(p.localization.gate_probability, 1.0)?;
    let target = truncated_chi2_1_mean(gate)?;
    let mut evaluated = Vec::new();
    // (mean gated NIS, count) at σ; +∞ when every range fails the gate (σ far too small), None
    // when there is no range update at all.
    let mut stat = |sigma: f64| -> Result<Option<(f64, usize)>> {
        let nis = run.range_nis(map, scale, Some(sigma))?;
        if nis.is_empty() {
            return Ok(None);
        }
        let inside: Vec<f64> = nis.into_iter().filter(|n| *n <= gate).collect();
        let mean = if inside.is_empty() { f64::INFINITY } else { inside.iter().sum::<f64>() / inside.len() as f64 };
        evaluated.push((sigma, mean));
        Ok(Some((mean, inside.len())))
    };
    let done = |sigma: f64, (mean_nis, count): (f64, usize), bracketed: bool, evaluated: Vec<(f64, f64)>| {
        Ok(Some(RangeSigmaEstimate { sigma, mean_nis, target, count, bracketed, evaluated }))
    };
    // A bracket m(lo) > target > m(hi), from the warm start outwards or the whole range.
    let (mut lo, mut hi) = match start.filter(|s| s.is_finite() && *s > 0.0) {
        Some(s) => ((s / 2.0).clamp(p.min_sigma, p.max_sigma), (s * 2.0).clamp(p.min_sigma, p.max_sigma)),
        None => (p.min_sigma, p.max_sigma),
    };
    let Some(mut at_lo) = stat(lo)? else { return Ok(None) };
    while at_lo.0 <= target && lo > p.min_sigma {
        hi = lo;
        lo = (lo / 4.0).max(p.min_sigma);
        let Some(v) = stat(lo)? else { return Ok(None) };
        at_lo = v;
    }
    if at_lo.0 <= target {
        return done(lo, at_lo, false, evaluated);
    }
    let Some(mut at_hi) = stat(hi)? else { return Ok(None) };
    while at_hi.0 >= target && hi < p.max_sigma {
        (lo, at_lo) = (hi, at_hi);
        hi = (hi * 4.0).min(p.max_sigma);
        let Some(v) = stat(hi)? else { return Ok(None) };
        at_hi = v;
    }
    if at_hi.0 >= target {
        return done(hi, at_hi, false, evaluated);
    }
    // m(lo) > target > m(hi): false position on ln σ with the Illinois rule.
    let g = |m: f64| m - target;
    let (mut a, mut ga, mut b, mut gb) = (lo.ln(), g(at_lo.0), hi.ln(), g(at_hi.0));
    let mut best = if ga.abs() < gb.abs() { (lo, at_lo) } else { (hi, at_hi) };
    let mut side = 0;
    while b - a > p.relative_tolerance.ln_1p() && (best.1 .0 - target).abs() > 1e-4 {
        let secant = (a * gb - b * ga) / (gb - ga);
        let u = if ga.is_finite() && secant > a && secant < b { secant } else { 0.5 * (a + b) };
        let Some(at) = stat(u.exp())? else { return Ok(None) };
        if (at.0 - target).abs() < (best.1 .0 - target).abs() {
            best = (u.exp(), at);
        }
        let gu = g(at.0);
        if gu > 0.0 {
            (a, ga) = (u, gu);
            if side == 1 {
                gb *= 0.5;
            }
            side = 1;
        } else {
            (b, gb) = (u, gu);
            if side == -1 && ga.is_finite() {
                ga *= 0.5;
            }
            side = -1;
        }
    }
    done(best.0, best.1, true, evaluated)
}

/// The search of [`estimate_range_model`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RangeModelParams {
    /// The scale search (its `localization` is used for both searches).
    pub scale: RangeScaleParams,
    /// The σ search (its `localization` is replaced by the scale search's).
    pub sigma: RangeSigmaParams,
    /// At most this many rounds of (scale, σ) (default 4).
    pub max_rounds: usize,
}

impl Default for RangeModelParams {
    fn default() -> Self {
        RangeModelParams { scale: RangeScaleParams::default(), sigma: RangeSigmaParams::default(), max_rounds: 4 }
    }
}

/// The result of [`estimate_range_model`].
#[derive(Debug, Clone, PartialEq)]
pub struct RangeModelEstimate {
    /// The scale of the last round (estimated with the σ of the round before).
    pub scale: RangeScaleEstimate,
    /// The σ of the last round (estimated on the ranges divided by `scale.scale`).
    pub sigma: RangeSigmaEstimate,
    /// Scale searches run (the last one repeated the scale before it to the scale search's
    /// tolerance, unless `max_rounds`
    /// stopped the search).
    pub rounds: usize,
    /// Filter runs the search cost, over all rounds (each candidate scale or σ is one run).
    pub runs: usize,
}

impl RangeModelEstimate {
    /// The log with its ranges divided by the estimated scale and the estimated σ in every
    /// `ranges` record.
    pub fn apply(&self, records: &[Stamped]) -> Vec<Stamped> {
        set_range_sigma(&scale_ranges(records, self.scale.scale), self.sigma.sigma)
    }
}

/// Estimates the range scale and σ of a log together, without ground truth: the scale search
/// of [`estimate_range_scale`](super::estimate_range_scale) with the records' σ, then [`estimate_range_sigma`] on the scaled
/// ranges, then the scale again with that σ, and so on until the scale repeats to the scale
/// search's tolerance (at most `max_rounds`). Later rounds search only about the scale and σ
/// of the round before. `None` when no range is associated with the map.
pub fn estimate_range_model(
    records: &[Stamped],
    map: &LandmarkMap,
    params: &RangeModelParams,
) -> Result<Option<RangeModelEstimate>> {
    let run = RangeRun::new(records, &params.scale.localization)?;
    model_on_run(&run, map, params)
}

/// [`estimate_range_model`] on a prepared run.
pub(crate) fn model_on_run(
    run: &RangeRun,
    map: &LandmarkMap,
    params: &RangeModelParams,
) -> Result<Option<RangeModelEstimate>> {
    let sigma_params = RangeSigmaParams { localization: params.scale.localization, ..params.sigma };
    let mut last: Option<RangeModelEstimate> = None;
    let mut runs = 0;
    for round in 1..=params.max_rounds.max(1) {
        let (sigma, around) = match &last {
            Some(l) => (Some(l.sigma.sigma), Some(l.scale.scale)),
            None => (None, None),
        };
        let Some(scale) = search_scale(run, map, &params.scale, sigma, around)? else { return Ok(None) };
        runs += scale.evaluated.len();
        if let Some(prev) = last.as_mut() {
            if (prev.scale.scale - scale.scale).abs() <= params.scale.tolerance {
                prev.rounds = round;
                prev.runs = runs;
                break;
            }
        }
        let start = last.as_ref().map(|l| l.sigma.sigma);
        let Some(sigma) = search_sigma(run, map, &sigma_params, scale.scale, start)? else { return Ok(None) };
        runs += sigma.evaluated.len();
        last = Some(RangeModelEstimate { scale, sigma, rounds: round, runs });
    }
    Ok(last)
}

#[cfg(test)]
mod tests {
    use super::*;
    use sensorkit_core::log::{RangeObservation, Record};

    #[test]
    fn the_target_is_the_mean_of_a_chi2_1_below_the_gate() {
        // scipy: chi2.cdf(g, 3) / chi2.cdf(g, 1) at g = chi2.ppf(0.999, 1) = 10.8276.
        let g = chi2_quantile(0.999, 1.0).unwrap();
        assert!((truncated_chi2_1_mean(g).unwrap() - 0.988_292_507_8).abs() < 1e-8);
        // Without a gate it is the plain mean, 1.
        assert!((truncated_chi2_1_mean(1e6).unwrap() - 1.0).abs() < 1e-12);
    }

    #[test]
    fn bad_searches_are_errors_and_logs_without_ranges_have_no_estimate() {
        let map = LandmarkMap::new(vec![]).unwrap();
        let log = vec![Stamped::new(0.0, Record::Ranges { observations: vec![], range_sigma: None })];
        let p = RangeSigmaParams::default();
        for bad in [
            RangeSigmaParams { min_sigma: 0.0, ..p },
            RangeSigmaParams { max_sigma: 0.001, ..p },
            RangeSigmaParams { max_sigma: f64::INFINITY, ..p },
            RangeSigmaParams { relative_tolerance: f64::NAN, ..p },
        ] {
            assert!(estimate_range_sigma(&log, &map, &bad).is_err(), "{bad:?}");
        }
        assert_eq!(estimate_range_sigma(&log, &map, &p).unwrap(), None);
        assert_eq!(estimate_range_model(&log, &map, &RangeModelParams::default()).unwrap(), None);
        let obs = vec![RangeObservation { id: 1, range: 2.0 }];
        let log = vec![Stamped::new(1.0, Record::Ranges { observations: obs, range_sigma: None })];
        let set = set_range_sigma(&log, 0.3);
        assert!(
            matches!(&set[0].record, Record::Ranges { range_sigma: Some(s), observations } if *s == 0.3 && observations.len() == 1)
        );
    }
}
