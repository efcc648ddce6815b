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
//! Records are merged in time order (stable: DR before TD at equal times). The TD rows come in
//! batches whose times may step back (Plaza1 has two such steps); the other files' times never
//! decrease.
//!
//! Like every log reader, [`read_plaza`] refuses values no robot or sensor can give
//! ([`crate::plausible`]), naming the file and the line: a time that decreases in DR, DRp or GT;
//! a DR step `(d, φ)` faster than [`MAX_SPEED`] or turning faster than [`MAX_TURN_RATE`] over the
//! time since the previous DR row; a DRp or GT step faster than [`MAX_SPEED`]; a range that is
//! negative or beyond [`MAX_SENSOR_RANGE`] (a column of another kind, not an outlier).

use super::plausible::{check_physically_possible, MAX_SENSOR_RANGE, MAX_SPEED, MAX_TURN_RATE};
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

/// The numeric rows of a table, each with its 1-based line number.
fn table(path: &Path, columns: usize) -> Result<Vec<(usize, Vec<f64>)>> {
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
        rows.push((i + 1, row));
    }
    Ok(rows)
}

/// Checks what a robot can do between consecutive rows `(t, x, y, …)` of a path (DRp, GT): time
/// does not decrease and the speed stays within [`MAX_SPEED`].
fn check_path(path: &Path, rows: &[(usize, Vec<f64>)]) -> Result<()> {
    for w in rows.windows(2) {
        let ((_, a), (line, b)) = (&w[0], &w[1]);
        let (dt, step) = (b[0] - a[0], (b[1] - a[1]).hypot(b[2] - a[2]));
        check_step(path, *line, dt, step, 0.0)?;
    }
    Ok(())
}

/// A step of `distance` (m) and `turn` (rad) in `dt` (s) since the previous row, or a named
/// parse error: time must not decrease, speed and turn rate must be possible.
fn check_step(path: &Path, line: usize, dt: f64, distance: f64, turn: f64) -> Result<()> {
    let perr = |message: String| Error::Parse { path: path.into(), line, message };
    if dt < 0.0 {
        return Err(perr(format!("time decreases by {} s", -dt)));
    }
    if !(distance.abs() <= MAX_SPEED * dt) {
        return Err(perr(format!(
            "a step of {distance} m in {dt} s is faster than a vehicle ({MAX_SPEED} m/s); is the file of another kind?"
        )));
    }
    if !(turn.abs() <= MAX_TURN_RATE * dt) {
        return Err(perr(format!(
            "a turn of {turn} rad in {dt} s is faster than {MAX_TURN_RATE:.1} rad/s; is the file of another kind?"
        )));
    }
    Ok(())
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
    let (_, first) = drp.first().ok_or_else(|| Error::Parse { path: file("DRp"), line: 0, message: "empty".into() })?;
    check_path(&file("DRp"), &drp)?;
    check_path(&file("GT"), &gt)?;
    for w in dr.windows(2) {
        let ((_, a), (line, b)) = (&w[0], &w[1]);
        check_step(&file("DR"), *line, b[0] - a[0], b[1], b[2])?;
    }
    let mut landmarks = Vec::new();
    for (_, r) in &tl {
        let id = beacon_id(r[0], &file("TL"))?;
        landmarks.push(Landmark::from_mean(id, LandmarkKind::Beacon, Vector2::new(r[1], r[2]), Matrix2::zeros()));
    }
    let flip = heading_points_backwards(&gt);
    let mut timed: Vec<(f64, u8, Record)> = Vec::with_capacity(dr.len() + gt.len() + td.len() + 1);
    timed.push((first[0], 0, Record::Start { pose: Pose2::new(first[1], first[2], first[3]), cov: Some(*start_cov) }));
    for (_, r) in &dr {
        let (d, phi) = (r[1], r[2]);
        let (s, c) = (0.5 * phi).sin_cos();
        timed.push((r[0], 1, Record::Odometry { delta: Pose2::new(d * c, d * s, phi), cov: None }));
    }
    for (line, r) in &td {
        if !(r[3] <= MAX_SENSOR_RANGE) {
            let message = format!("range {} m is beyond any ranging sensor ({MAX_SENSOR_RANGE} m)", r[3]);
            return Err(Error::Parse { path: file("TD"), line: *line, message });
        }
        let obs = RangeObservation { range: r[3] / options.range_scale, id: beacon_id(r[2], &file("TD"))? };
        let record = Record::Ranges { observations: vec![obs], range_sigma: Some(options.range_sigma) };
        check_physically_possible(&record).map_err(|message| Error::Parse {
            path: file("TD"),
            line: *line,
            message,
        })?;
        timed.push((r[0], 2, record));
    }
    for (_, r) in &gt {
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
fn heading_points_backwards(gt: &[(usize, Vec<f64>)]) -> bool {
    let mut diffs: Vec<f64> = gt
        .windows(2)
        .filter_map(|w| {
            let (a, b) = (&w[0].1, &w[1].1);
            let (dx, dy) = (b[1] - a[1], b[2] - a[2]);
            (dx.hypot(dy) > 0.05).then(|| sensorkit_core::angle::angle_diff(dy.atan2(dx), b[3]).abs())
        })
        .collect();
    if diffs.is_empty() {
        return false;
    }
    diffs.sort_by(f64::total_cmp);
    diffs[diffs.len() / 2] > std::f64::consts::FRAC_PI_2
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Write;

    /// Writes a small Plaza data set `name` into a fresh folder, with `dr`, `gt` and `td` rows.
    fn write_set(name: &str, dr: &str, gt: &str, td: &str) -> std::path::PathBuf {
        let dir = std::env::temp_dir().join(format!("sensorkit-plaza-{name}-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let drp = "0.0 0 0 0\n0.2 0.2 0 0\n0.4 0.4 0 0\n";
        for (suffix, text) in [("DR", dr), ("DRp", drp), ("GT", gt), ("TD", td), ("TL", "5 10 0\n")] {
            let mut w = crate::text::create_text(&dir.join(format!("{name}_{suffix}.txt.gz"))).unwrap();
            w.write_all(text.as_bytes()).unwrap();
            w.flush().unwrap();
        }
        dir
    }

    const DR: &str = "0.2 0.2 0.0\n0.4 0.2 0.01\n";
    const GT: &str = "0.0 0 0 0\n0.2 0.2 0 0\n0.4 0.4 0 0\n";
    const TD: &str = "0.3 2 5 9.8\n0.1 2 5 10.0\n";

    fn message(dir: &Path, name: &str) -> String {
        read_plaza(dir, name, &PlazaOptions::default()).unwrap_err().to_string()
    }

    #[test]
    fn a_plausible_set_reads_with_its_range_batches_sorted_in_time() {
        let dir = write_set("ok", DR, GT, TD);
        let log = read_plaza(&dir, "ok", &PlazaOptions::default()).unwrap();
        assert!(log.records.windows(2).all(|w| w[0].t <= w[1].t));
        assert_eq!(log.records.iter().filter(|s| matches!(s.record, Record::Ranges { .. })).count(), 2);
        std::fs::remove_dir_all(dir).unwrap();
    }

    #[test]
    fn impossible_speeds_turns_times_and_ranges_are_refused_with_their_line() {
        let cases = [
            ("fast", "0.2 0.2 0.0\n0.4 500.0 0.0\n", GT, TD, "a step of 500 m in 0.2", "fast_DR.txt.gz:2:"),
            ("spin", "0.2 0.2 0.0\n0.4 0.2 41.7\n", GT, TD, "a turn of 41.7 rad", "spin_DR.txt.gz:2:"),
            ("back", DR, "0.0 0 0 0\n0.2 0.2 0 0\n0.1 0.2 0 0\n", TD, "time decreases", "back_GT.txt.gz:3:"),
            ("jump", DR, "0.0 0 0 0\n0.2 0.2 0 0\n0.4 90.0 0 0\n", TD, "faster than a vehicle", "jump_GT.txt.gz:3:"),
            ("far", DR, GT, "0.3 2 5 9.8\n0.1 2 5 1e6\n", "beyond any ranging sensor", "far_TD.txt.gz:2:"),
            ("neg", DR, GT, "0.3 2 5 -3.0\n", "negative", "neg_TD.txt.gz:1:"),
        ];
        for (name, dr, gt, td, what, place) in cases {
            let dir = write_set(name, dr, gt, td);
            let m = message(&dir, name);
            assert!(m.contains(what) && m.contains(place), "{name}: {m}");
            std::fs::remove_dir_all(dir).unwrap();
        }
    }
}
