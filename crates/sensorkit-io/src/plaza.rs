//! The CMU Plaza range-only logs (Djugash et al., ICRA 2006), as shipped in gzip text.
//!
//! A data set folder holds `<name>_DR.txt.gz` (time, distance, heading change), `_DRp`
//! (dead-reckoned path), `_GT` (ground truth), `_TD` (time, antenna, beacon, range) and `_TL`
//! (beacon, x, y). [`read_plaza`] turns them into log records:
//!
//! - `start`: the first pose of the shipped dead-reckoned path (`_DRp`), which is where the
//!   data set's own dead reckoning starts, with the covariance of [`PlazaOptions`];
//! - `odometry`: each DR row `(d, φ)` as the mid-point arc increment `(d cos φ/2, d sin φ/2, φ)`
//!   (this reproduces the shipped Plaza2 dead reckoning to 5 cm over 1.35 km), without covariance;
//! - `ranges`: one per TD row, divided by the scale and with the σ of [`PlazaOptions`];
//! - `truth`: the GT poses. In Plaza2 the GT heading points backwards (π from the direction
//!   of travel): a GT heading whose median differs from the direction of travel by more than
//!   π/2 is turned by π, and [`PlazaLog::truth_heading_flipped`] says so.
//!
//! Records are merged in time order (stable: DR before TD at equal times).

use super::text::read_text_lines;
use nalgebra::{Matrix2, Matrix3, Vector2};
use sensorkit_core::error::{Error, Result};
use sensorkit_core::geometry::Pose2;
use sensorkit_core::log::{RangeObservation, Record, Stamped};
use sensorkit_core::map::{Landmark, LandmarkKind, LandmarkMap};
use std::path::Path;

/// A Plaza log as records, with its beacon map.
#[derive(Debug, Clone, PartialEq)]
pub struct PlazaLog {
    /// The records in time order.
    pub records: Vec<Stamped>,
    /// The surveyed beacons (kind `beacon`, zero covariance).
    pub map: LandmarkMap,
    /// True when the GT headings were turned by π (see the module doc).
    pub truth_heading_flipped: bool,
}

fn table(path: &Path, columns: usize) -> Result<Vec<Vec<f64>>> {
    let mut rows = Vec::new();
    for (i, line) in read_text_lines(path)?.iter().enumerate() {
        let text = line.trim();
        if text.is_empty() || text.starts_with('#') {
            continue;
        }
        let perr = |message: String| Error::Parse { path: path.into(), line: i + 1, message };
        let row: Vec<f64> = text
            .split_whitespace()
            .map(|s| {
                s.parse::<f64>()
                    .ok()
                    .filter(|v| v.is_finite())
                    .ok_or_else(|| perr(format!("\"{s}\" is not a finite number")))
            })
            .collect::<Result<_>>()?;
        if row.len() != columns {
            return Err(perr(format!("expected {columns} columns, found {}", row.len())));
        }
        rows.push(row);
    }
    Ok(rows)
}

/// How to read a Plaza log.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlazaOptions {
    /// Covariance of the `start` record (default σ = 1 m in x and y, 0.1 rad in heading).
    pub start_cov: Matrix3<f64>,
    /// Every range is divided by this factor (default 1.0: the raw ranges).
    ///
    /// The UWB ranges of both logs are a few percent long. Estimate the factor without ground
    /// truth with [`sensorkit_estimation::localization::estimate_range_scale`] (from the innovations; it gives
    /// 1.071 on Plaza1 and 1.070 on Plaza2) and apply it with
    /// [`sensorkit_estimation::localization::scale_ranges`], as `sensorkit localize` does by default.
    pub range_scale: f64,
    /// The range σ written into each `ranges` record (default 0.5 m). Localization re-estimates it from the
    /// innovations (`localization::estimate_range_model`); this is only its starting value.
    pub range_sigma: f64,
}

impl Default for PlazaOptions {
    fn default() -> Self {
        PlazaOptions {
            start_cov: Matrix3::from_diagonal(&nalgebra::Vector3::new(1.0, 1.0, 0.01)),
            range_scale: 1.0,
            range_sigma: 0.5,
        }
    }
}

/// Reads data set `name` (`Plaza1`, `Plaza2`) from `dir`.
pub fn read_plaza(dir: &Path, name: &str, options: &PlazaOptions) -> Result<PlazaLog> {
    sensorkit_core::error::ensure_positive(options.range_scale, "range scale")?;
    sensorkit_core::error::ensure_positive(options.range_sigma, "range σ")?;
    let start_cov = &options.start_cov;
    let file = |suffix: &str| dir.join(format!("{name}_{suffix}.txt.gz"));
    let dr = table(&file("DR"), 3)?;
    let drp = table(&file("DRp"), 4)?;
    let gt = table(&file("GT"), 4)?;
    let td = table(&file("TD"), 4)?;
    let tl = table(&file("TL"), 3)?;
    let first = drp.first().ok_or_else(|| Error::Parse { path: file("DRp"), line: 0, message: "empty".into() })?;
    let mut landmarks = Vec::new();
    for r in &tl {
        let id = beacon_id(r[0], &file("TL"))?;
        landmarks.push(Landmark::from_mean(id, LandmarkKind::Beacon, Vector2::new(r[1], r[2]), Matrix2::zeros()));
    }
    let flip = heading_points_backwards(&gt);
    let mut timed: Vec<(f64, u8, Record)> = Vec::with_capacity(dr.len() + gt.len() + td.len() + 1);
    timed.push((first[0], 0, Record::Start { pose: Pose2::new(first[1], first[2], first[3]), cov: Some(*start_cov) }));
    for r in &dr {
        let (d, phi) = (r[1], r[2]);
        let (s, c) = (0.5 * phi).sin_cos();
        timed.push((r[0], 1, Record::Odometry { delta: Pose2::new(d * c, d * s, phi), cov: None }));
    }
    for r in &td {
        let obs = RangeObservation { range: r[3] / options.range_scale, id: beacon_id(r[2], &file("TD"))? };
        timed.push((r[0], 2, Record::Ranges { observations: vec![obs], range_sigma: Some(options.range_sigma) }));
    }
    for r in &gt {
        let theta = if flip { r[3] + std::f64::consts::PI } else { r[3] };
        timed.push((r[0], 3, Record::Truth { pose: Pose2::new(r[1], r[2], theta) }));
    }
    timed.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    Ok(PlazaLog {
        records: timed.into_iter().map(|(t, _, record)| Stamped::new(t, record)).collect(),
        map: LandmarkMap::new(landmarks)?,
        truth_heading_flipped: flip,
    })
}

fn beacon_id(v: f64, path: &Path) -> Result<u64> {
    if v >= 0.0 && v.fract() == 0.0 {
        Ok(v as u64)
    } else {
        Err(Error::Parse {
            path: path.into(),
            line: 0,
            message: format!("beacon id {v} is not a non-negative integer"),
        })
    }
}

/// True when the median angle between the heading and the direction of travel (over steps
/// longer than 5 cm) exceeds π/2.
fn heading_points_backwards(gt: &[Vec<f64>]) -> bool {
    let mut diffs: Vec<f64> = gt
        .windows(2)
        .filter_map(|w| {
            let (dx, dy) = (w[1][1] - w[0][1], w[1][2] - w[0][2]);
            (dx.hypot(dy) > 0.05).then(|| sensorkit_core::angle::angle_diff(dy.atan2(dx), w[1][3]).abs())
        })
        .collect();
    if diffs.is_empty() {
        return false;
    }
    diffs.sort_by(f64::total_cmp);
    diffs[diffs.len() / 2] > std::f64::consts::FRAC_PI_2
}
