//! The UCI "Wall-Following Robot Navigation" sonar data (`sensor_readings_24.csv[.gz]`): 24
//! ultrasonic ranges per row from the ring of a SCITOS G5, read as `sonar` records.
//!
//! The ring is [`SonarRing::ring24`]: 24 sensors 15° apart, numbered clockwise from the front
//! (US1 at the front, US7 to the right, US19 to the left). The data give neither the ring's
//! radius nor the beam width: they are taken as 0.25 m and the Polaroid default (25°). Rows
//! are 9 Hz apart; the maximum range is 5 m (readings of 5.000 are no echo). The data have no
//! odometry, so each row is a separate position whose pose is unknown: vote rows one at a time.

use super::text::numbered_lines;
use sensorkit_core::error::{Error, Result};
use sensorkit_core::log::{Record, SonarReading, Stamped};
use sensorkit_sonar::{SonarParams, SonarRing};
use std::path::Path;

/// Sampling rate of the rows (Hz), from the data's description.
pub const UCI_SONAR_RATE_HZ: f64 = 9.0;
/// Readings at or above this are no echo (m).
pub const UCI_SONAR_RANGE_MAX: f64 = 5.0;
/// Assumed ring radius (m).
pub const UCI_SONAR_RING_RADIUS: f64 = 0.25;

/// The rows of the file: one `sonar` record each, and the row's action label.
#[derive(Debug, Clone, PartialEq)]
pub struct UciSonarLog {
    /// `sonar` records at t = row / 9 Hz.
    pub records: Vec<Stamped>,
    /// The action label of each row (`Move-Forward`, `Sharp-Right-Turn`, …).
    pub labels: Vec<String>,
}

/// Reads the 24-sensor file (a header line `S1,…,S24,OUTPUT` is skipped when present).
///
/// # Errors
/// `Parse` naming the line when a row has fewer than 24 numbers or a non-number;
/// `Io` when the file cannot be read.
pub fn read_uci_sonar(path: &Path) -> Result<UciSonarLog> {
    let ring = SonarRing::ring24(UCI_SONAR_RING_RADIUS);
    let params = SonarParams::default();
    let mut out = UciSonarLog { records: Vec::new(), labels: Vec::new() };
    for line in numbered_lines(path)? {
        let (no, text) = line?;
        let text = text.trim();
        if text.is_empty() || text.starts_with('S') {
            continue;
        }
        let fields: Vec<&str> = text.split(',').collect();
        let perr = |message: String| Error::Parse { path: path.into(), line: no, message };
        if fields.len() < 24 {
            return Err(perr(format!("{} fields, expected 24 ranges and a label", fields.len())));
        }
        let readings = fields[..24]
            .iter()
            .zip(&ring.robot_from_sonar)
            .map(|(f, m)| {
                let r: f64 = f.trim().parse().map_err(|_| perr(format!("range \"{f}\" is not a number")))?;
                Ok(SonarReading { sensor_pose: *m, range: r })
            })
            .collect::<Result<Vec<_>>>()?;
        out.records.push(Stamped::new(
            out.records.len() as f64 / UCI_SONAR_RATE_HZ,
            Record::Sonar {
                beam_width: params.beam_width,
                range_max: UCI_SONAR_RANGE_MAX,
                readings,
                range_min: Some(params.range_min),
                range_sigma: Some(params.range_sigma),
            },
        ));
        out.labels.push(fields.get(24).map_or(String::new(), |s| s.trim().to_string()));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use sensorkit_core::angle::angle_diff;
    use sensorkit_sonar::{sonar_log, vote_window, SonarFeatureKind, SonarVotingParams};

    #[test]
    fn the_uci_ring_reads_5456_rows_and_single_positions_see_the_wall_on_the_left() {
        let Some(dir) = sensorkit_core::testdata::dataset("uci-wall-following-sonar") else { return };
        let log = read_uci_sonar(&dir.join("sensor_readings_24.csv.gz")).unwrap();
        assert_eq!(log.records.len(), 5456);
        assert_eq!(log.labels.iter().filter(|l| *l == "Move-Forward").count(), 2205);
        let sonar = sonar_log(&log.records, &Default::default()).unwrap();
        assert!(!sonar.has_odometry);
        // Max-range readings (5.000) are no echo; the data's minimum is 0.34 m.
        let ranges: Vec<f64> = sonar.positions.iter().flat_map(|p| p.readings.iter().map(|r| r.range)).collect();
        let no_echo = ranges.iter().filter(|&&r| r >= UCI_SONAR_RANGE_MAX).count();
        println!("{} readings, {no_echo} at max range", ranges.len());
        assert!(no_echo > 0 && no_echo < ranges.len() / 2);
        // Single-position votes (every 20th row): the robot follows the wall clockwise, so the
        // wall is on its left; the strongest wall of one firing should face left (α ≈ +90°).
        let params = SonarVotingParams {
            kind: SonarFeatureKind::Lines,
            min_votes: 2.0,
            min_positions: 1,
            ..SonarVotingParams::default()
        };
        let (mut left, mut total) = (0, 0);
        for p in sonar.positions.iter().step_by(20) {
            let w = vote_window(std::slice::from_ref(p), &params).unwrap();
            if let Some(l) = w.lines.first() {
                total += 1;
                if angle_diff(l.line.alpha, std::f64::consts::FRAC_PI_2).abs() < 45f64.to_radians() && l.line.rho < 1.5
                {
                    left += 1;
                }
            }
        }
        println!("{left} of {total} single firings put their strongest wall on the left, within 1.5 m");
        assert!(total > 200 && left * 2 > total, "{left} of {total}");
    }
}
