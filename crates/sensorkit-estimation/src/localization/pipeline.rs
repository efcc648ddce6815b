//! One localization pipeline for every command: the range model, the filter run, and what the
//! run says about its own consistency.
//!
//! `sensorkit localize` and the main job (`sensorkit run`) both call [`localize_log`], so the
//! same log and map give the same answer in both. The steps:
//!
//! 1. The range model. For a log whose only observations are ranges
//!    ([`has_only_range_observations`]), `Auto` estimates the range scale and σ from the
//!    innovations ([`super::estimate_range_model`], no truth); every other log keeps its
//!    ranges and their σ, as the command help says. `Keep` keeps them, `Given` sets them.
//! 2. The filter over the whole log ([`localize`]).
//! 3. The run's NIS (every associated update, before gating) and, with `truth` records, its
//!    NEES, summarized with mean, median, fraction inside the band and a verdict
//!    ([`crate::filters::consistency_summary`]).
//! 4. Warnings when the estimate is clearly diverging: most updates rejected by the gate, or
//!    the NIS far outside its band (more than half the updates outside their own 95 % band, or
//!    a median NIS above three times its expected mean).

use super::localizer::LocalizationParams;
use super::range_noise::{model_on_run, search_sigma, set_range_sigma, RangeModelParams, RangeSigmaParams};
use super::range_run::RangeRun;
use super::range_scale::{has_only_range_observations, scale_ranges, search_scale};
use super::run::{localize, Localization};
use crate::filters::consistency_summary::{summarize, ConsistencySummary};
use sensorkit_core::error::{ensure_positive, Result};
use sensorkit_core::log::Stamped;
use sensorkit_core::map::LandmarkMap;
use std::time::Instant;

/// What to do with the ranges' scale or σ.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum RangeSetting {
    /// Estimate it from the innovations for range-only logs; keep it for every other log (default).
    #[default]
    Auto,
    /// Keep the ranges (scale 1) or the records' σ.
    Keep,
    /// Use this value.
    Given(f64),
}

impl RangeSetting {
    /// `auto`, `none` (keep) or a finite number > 0; `None` for anything else.
    ///
    /// ```
    /// use sensorkit::localization::RangeSetting;
    /// assert_eq!(RangeSetting::parse("auto"), Some(RangeSetting::Auto));
    /// assert_eq!(RangeSetting::parse("none"), Some(RangeSetting::Keep));
    /// assert_eq!(RangeSetting::parse("1.07"), Some(RangeSetting::Given(1.07)));
    /// assert_eq!(RangeSetting::parse("-1"), None);
    /// assert_eq!(RangeSetting::parse("inf"), None);
    /// ```
    pub fn parse(text: &str) -> Option<RangeSetting> {
        match text {
            "auto" => Some(RangeSetting::Auto),
            "none" => Some(RangeSetting::Keep),
            _ => text.parse::<f64>().ok().filter(|v| v.is_finite() && *v > 0.0).map(RangeSetting::Given),
        }
    }
}

/// Where a range scale or σ came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SettingSource {
    /// Estimated from the innovations.
    Estimated,
    /// Given by the caller.
    Given,
    /// Not changed: the raw ranges, or the records' σ.
    None,
}

impl SettingSource {
    /// `"estimated"`, `"given"` or `"none"`.
    pub fn name(self) -> &'static str {
        match self {
            SettingSource::Estimated => "estimated",
            SettingSource::Given => "given",
            SettingSource::None => "none",
        }
    }
}

/// Parameters of [`localize_log`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LogLocalizationParams {
    /// The filter (default [`LocalizationParams::default`]); the range-model searches use it too.
    pub localization: LocalizationParams,
    /// The range scale (default `Auto`).
    pub range_scale: RangeSetting,
    /// The range σ (default `Auto`).
    pub range_sigma: RangeSetting,
    /// The searches of the range model (default [`RangeModelParams::default`]; their
    /// `localization` is replaced by the one above).
    pub search: RangeModelParams,
    /// Probability of the consistency bands (default 0.95).
    pub band_probability: f64,
}

impl Default for LogLocalizationParams {
    fn default() -> Self {
        LogLocalizationParams {
            localization: LocalizationParams::default(),
            range_scale: RangeSetting::Auto,
            range_sigma: RangeSetting::Auto,
            search: RangeModelParams::default(),
            band_probability: 0.95,
        }
    }
}

/// The result of [`localize_log`].
#[derive(Debug, Clone, PartialEq)]
pub struct LogLocalization {
    /// The filter run: trajectory, counts, NIS and errors against truth.
    pub localization: Localization,
    /// The scale every range was divided by.
    pub range_scale: f64,
    /// Where the scale came from.
    pub range_scale_source: SettingSource,
    /// The σ every range got (`None`: the records' own).
    pub range_sigma: Option<f64>,
    /// Where σ came from.
    pub range_sigma_source: SettingSource,
    /// The NIS of every associated update (before gating), summarized.
    pub nis: Option<ConsistencySummary>,
    /// The NEES against the log's `truth` records, summarized.
    pub nees: Option<ConsistencySummary>,
    /// What a user should know: a diverging estimate.
    pub warnings: Vec<String>,
    /// Time spent estimating the range model (s).
    pub range_model_seconds: f64,
    /// Time of the filter run (s).
    pub filter_seconds: f64,
}

impl LogLocalization {
    /// True when the NIS or the NEES is outside its band (see [`ConsistencySummary::flagged`]).
    pub fn flagged(&self) -> bool {
        self.nis.as_ref().is_some_and(|s| s.flagged()) || self.nees.as_ref().is_some_and(|s| s.flagged())
    }
}

/// Localizes a log against a map with the range model of `params` (see the module doc).
///
/// ```
/// use sensorkit::localization::{localize_log, LogLocalizationParams, SettingSource};
/// use sensorkit::map::{Landmark, LandmarkKind, LandmarkMap};
/// use sensorkit::log::{RangeObservation, Record, Stamped};
/// use sensorkit::geometry::Pose2;
/// use nalgebra::{Matrix2, Matrix3, Vector2};
/// let map = LandmarkMap::new(vec![
///     Landmark::from_mean(1, LandmarkKind::Beacon, Vector2::new(10.0, 0.0), Matrix2::zeros()),
///     Landmark::from_mean(2, LandmarkKind::Beacon, Vector2::new(0.0, 10.0), Matrix2::zeros()),
/// ])?;
/// // A robot standing at the origin whose ranges are 5 % too long.
/// let mut log = vec![Stamped::new(0.0, Record::Start { pose: Pose2::identity(), cov: Some(Matrix3::identity() * 1e-4) })];
/// for k in 1..40 {
///     let range = 10.0 * 1.05 + if k % 4 < 2 { 0.02 } else { -0.02 };
///     let observations = vec![RangeObservation { id: 1 + k % 2, range }];
///     log.push(Stamped::new(k as f64, Record::Ranges { observations, range_sigma: Some(0.05) }));
/// }
/// let out = localize_log(&log, &map, &LogLocalizationParams::default())?;
/// assert_eq!(out.range_scale_source, SettingSource::Estimated);
/// assert!((out.range_scale - 1.05).abs() < 0.002, "{}", out.range_scale);
/// assert!(out.nis.is_some() && out.warnings.is_empty());
/// # Ok::<(), sensorkit::Error>(())
/// ```
pub fn localize_log(records: &[Stamped], map: &LandmarkMap, params: &LogLocalizationParams) -> Result<LogLocalization> {
    for s in [params.range_scale, params.range_sigma] {
        if let RangeSetting::Given(v) = s {
            ensure_positive(v, "given range scale or σ")?;
        }
    }
    let started = Instant::now();
    let loc = params.localization;
    let range_only = has_only_range_observations(records);
    let (mut sigma, mut sigma_source) = match params.range_sigma {
        RangeSetting::Given(v) => (Some(v), SettingSource::Given),
        _ => (None, SettingSource::None),
    };
    let auto_sigma = range_only && params.range_sigma == RangeSetting::Auto;
    let estimating = range_only && (auto_sigma || params.range_scale == RangeSetting::Auto);
    let run = if estimating { Some(RangeRun::new(records, &loc)?) } else { None };
    let search = RangeModelParams {
        scale: super::RangeScaleParams { localization: loc, ..params.search.scale },
        sigma: RangeSigmaParams { localization: loc, ..params.search.sigma },
        ..params.search
    };
    let (mut scale, mut scale_source) = match params.range_scale {
        RangeSetting::Given(v) => (v, SettingSource::Given),
        _ => (1.0, SettingSource::None),
    };
    if let Some(run) = &run {
        if params.range_scale == RangeSetting::Auto && auto_sigma {
            if let Some(e) = model_on_run(run, map, &search)? {
                (scale, scale_source) = (e.scale.scale, SettingSource::Estimated);
                (sigma, sigma_source) = (Some(e.sigma.sigma), SettingSource::Estimated);
            }
        } else if params.range_scale == RangeSetting::Auto {
            if let Some(e) = search_scale(run, map, &search.scale, sigma, None)? {
                (scale, scale_source) = (e.scale, SettingSource::Estimated);
            }
        } else if let Some(e) = search_sigma(run, map, &search.sigma, scale, None)? {
            (sigma, sigma_source) = (Some(e.sigma), SettingSource::Estimated);
        }
    }
    let range_model_seconds = started.elapsed().as_secs_f64();
    let filter_started = Instant::now();
    let localization = match (scale != 1.0, sigma) {
        (false, None) => localize(records, map, &loc)?,
        (true, None) => localize(&scale_ranges(records, scale), map, &loc)?,
        (_, Some(s)) => localize(&set_range_sigma(&scale_ranges(records, scale), s), map, &loc)?,
    };
    let filter_seconds = filter_started.elapsed().as_secs_f64();
    let p = params.band_probability;
    let nis = summarize(&localization.stats.nis, 0, 0, p)?;
    let nees_samples: Vec<(f64, usize)> =
        localization.truth_errors.iter().filter_map(|e| e.nees.map(|v| (v, e.nees_dof))).collect();
    let rank_deficient = localization.truth_errors.iter().filter(|e| e.nees.is_some() && e.nees_dof < 3).count();
    let skipped = localization.truth_errors.len() - nees_samples.len();
    let nees = summarize(&nees_samples, rank_deficient, skipped, p)?;
    let warnings = divergence_warnings(&localization, nis.as_ref());
    Ok(LogLocalization {
        localization,
        range_scale: scale,
        range_scale_source: scale_source,
        range_sigma: sigma,
        range_sigma_source: sigma_source,
        nis,
        nees,
        warnings,
        range_model_seconds,
        filter_seconds,
    })
}

/// The warnings of a clearly diverging estimate (see the module doc).
fn divergence_warnings(out: &Localization, nis: Option<&ConsistencySummary>) -> Vec<String> {
    let mut warnings = Vec::new();
    let s = &out.stats;
    let associated = s.applied + s.rejected;
    if associated > 0 && 2 * s.rejected > associated {
        warnings.push(format!(
            "{} of {associated} updates were rejected by the gate: the estimate is probably diverging \
             (check the map, the range scale and σ, and the odometry)",
            s.rejected
        ));
    }
    if let Some(n) = nis {
        if n.fraction_inside < 0.5 || n.median > 3.0 * n.expected_mean {
            warnings.push(format!(
                "the NIS is far outside its band (median {:.3} for an expected mean of {:.3}, {:.0} % of the \
                 updates inside their {:.0} % band): the filter's model does not fit the log",
                n.median,
                n.expected_mean,
                100.0 * n.fraction_inside,
                100.0 * n.probability
            ));
        }
    }
    warnings
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Matrix2, Matrix3, Vector2};
    use sensorkit_core::geometry::Pose2;
    use sensorkit_core::log::{RangeObservation, Record};
    use sensorkit_core::map::{Landmark, LandmarkKind};
    use sensorkit_core::scan::LaserScan;

    fn beacons() -> LandmarkMap {
        LandmarkMap::new(vec![
            Landmark::from_mean(1, LandmarkKind::Beacon, Vector2::new(10.0, 0.0), Matrix2::zeros()),
            Landmark::from_mean(2, LandmarkKind::Beacon, Vector2::new(0.0, 10.0), Matrix2::zeros()),
        ])
        .unwrap()
    }

    /// A robot standing at the origin with ranges `factor` too long (± 2 cm), σ 5 cm claimed.
    fn standing(factor: f64, with_scan: bool) -> Vec<Stamped> {
        let mut log =
            vec![Stamped::new(0.0, Record::Start { pose: Pose2::identity(), cov: Some(Matrix3::identity() * 1e-4) })];
        for k in 1..40 {
            let range = 10.0 * factor + if k % 4 < 2 { 0.02 } else { -0.02 };
            let observations = vec![RangeObservation { id: 1 + k % 2, range }];
            log.push(Stamped::new(k as f64, Record::Ranges { observations, range_sigma: Some(0.05) }));
            log.push(Stamped::new(k as f64, Record::Truth { pose: Pose2::identity() }));
        }
        if with_scan {
            let scan = LaserScan {
                angle_min: 0.0,
                angle_increment: 0.1,
                range_min: 0.1,
                range_max: 30.0,
                ranges: vec![5.0; 10],
                sensor_pose: Pose2::identity(),
                range_sigma: None,
                bearing_sigma: None,
            };
            log.push(Stamped::new(1.0, Record::Scan(scan)));
        }
        log
    }

    #[test]
    fn a_log_with_scans_and_ranges_keeps_its_ranges_as_the_help_says() {
        // The same ranges, 5 % long: estimated for the range-only log, kept once a scan is there.
        let map = beacons();
        let only = localize_log(&standing(1.05, false), &map, &LogLocalizationParams::default()).unwrap();
        assert_eq!(
            (only.range_scale_source, only.range_sigma_source),
            (SettingSource::Estimated, SettingSource::Estimated)
        );
        let mixed = localize_log(&standing(1.05, true), &map, &LogLocalizationParams::default()).unwrap();
        assert_eq!((mixed.range_scale, mixed.range_sigma), (1.0, None));
        assert_eq!((mixed.range_scale_source, mixed.range_sigma_source), (SettingSource::None, SettingSource::None));
    }

    #[test]
    fn a_diverging_estimate_is_flagged_and_warned_about() {
        // 30 % long ranges kept as they are: most updates are gated and the NIS is far too large.
        let map = beacons();
        let keep = LogLocalizationParams {
            range_scale: RangeSetting::Keep,
            range_sigma: RangeSetting::Keep,
            ..Default::default()
        };
        let bad = localize_log(&standing(1.3, false), &map, &keep).unwrap();
        assert!(bad.flagged(), "{:?}", bad.nis);
        assert!(bad.warnings.iter().any(|w| w.contains("rejected by the gate")), "{:?}", bad.warnings);
        assert!(bad.warnings.iter().any(|w| w.contains("NIS is far outside")), "{:?}", bad.warnings);
        // The same log with the scale given: no warning.
        let given = LogLocalizationParams { range_scale: RangeSetting::Given(1.3), ..keep };
        let good = localize_log(&standing(1.3, false), &map, &given).unwrap();
        assert!(good.warnings.is_empty(), "{:?}", good.warnings);
        assert!(good.nees.is_some() && good.nis.is_some());
        assert!(localize_log(
            &standing(1.3, false),
            &map,
            &LogLocalizationParams { range_sigma: RangeSetting::Given(0.0), ..keep }
        )
        .is_err());
    }

    #[test]
    fn an_absurd_range_is_gated_and_counted_and_the_run_goes_on() {
        let map = beacons();
        let mut log = standing(1.0, false);
        if let Record::Ranges { observations, .. } = &mut log[5].record {
            observations[0].range = 1e308;
        }
        let out = localize_log(&log, &map, &LogLocalizationParams::default()).unwrap();
        let s = &out.localization.stats;
        assert_eq!((s.applied, s.rejected), (38, 1), "{s:?}");
        assert_eq!(out.nis.as_ref().unwrap().non_finite + out.nis.as_ref().unwrap().count, 39);
        assert!(out.localization.ate_rmse().unwrap() < 0.1);
    }
}
