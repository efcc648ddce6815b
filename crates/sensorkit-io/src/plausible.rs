//! What a record may hold on a real robot: the readers refuse a file whose values no sensor or
//! vehicle can give (a file of another kind read as this one, such as a GPS file read as speed
//! and steering), with a message that names the line and the value.
//!
//! | record | physically possible |
//! |---|---|
//! | `control` | \|speed\| ≤ [`MAX_SPEED`], \|steering\| ≤ π/2, \|ω\| ≤ [`MAX_TURN_RATE`] |
//! | `scan` | 0 ≤ `range_min` < `range_max` ≤ [`MAX_SENSOR_RANGE`], the beams within one turn |
//! | `sonar` | 0 < `beam_width` ≤ π, 0 < `range_max` ≤ [`MAX_SENSOR_RANGE`] |
//! | `landmarks`, `ranges` | ranges ≥ 0 (a huge range is an outlier the estimator gates, not a bad file) |
//!
//! Readings outside a scan's `[range_min, range_max]` are not errors: they are the invalid and
//! no-return readings of REP 117.

use sensorkit_core::log::Record;
use std::f64::consts::{FRAC_PI_2, PI, TAU};

/// The largest speed a ground robot or vehicle in these logs can have (m/s; 180 km/h).
pub const MAX_SPEED: f64 = 50.0;
/// The largest turn rate (rad/s; five turns a second).
pub const MAX_TURN_RATE: f64 = 10.0 * PI;
/// The largest range a laser or sonar reports (m).
pub const MAX_SENSOR_RANGE: f64 = 1e4;

/// `Err(what is impossible)` when `record` holds a value no robot or sensor can give.
pub fn check_physically_possible(record: &Record) -> Result<(), String> {
    match record {
        Record::Control { speed, steering, omega } => {
            if !(speed.abs() <= MAX_SPEED) {
                return Err(format!("speed {speed} m/s is not possible for a vehicle (|v| ≤ {MAX_SPEED} m/s)"));
            }
            if let Some(s) = steering.filter(|s| !(s.abs() <= FRAC_PI_2)) {
                return Err(format!("steering {s} rad is outside ±π/2"));
            }
            if let Some(w) = omega.filter(|w| !(w.abs() <= MAX_TURN_RATE)) {
                return Err(format!("turn rate {w} rad/s is not possible (|ω| ≤ {MAX_TURN_RATE:.1} rad/s)"));
            }
        }
        Record::Scan(s) => {
            if !(s.range_min >= 0.0 && s.range_min < s.range_max && s.range_max <= MAX_SENSOR_RANGE) {
                return Err(format!(
                    "scan limits range_min {} and range_max {} are not those of a sensor (0 ≤ min < max ≤ {MAX_SENSOR_RANGE} m)",
                    s.range_min, s.range_max
                ));
            }
            let span = s.angle_increment.abs() * s.ranges.len().saturating_sub(1) as f64;
            if !(s.angle_min.abs() <= TAU && span <= TAU * (1.0 + 1e-9)) {
                return Err(format!(
                    "scan beams from {} rad by {} rad over {} readings span more than one turn",
                    s.angle_min,
                    s.angle_increment,
                    s.ranges.len()
                ));
            }
        }
        Record::Sonar { beam_width, range_max, .. }
            if !(*beam_width > 0.0 && *beam_width <= PI && *range_max > 0.0 && *range_max <= MAX_SENSOR_RANGE) =>
        {
            return Err(format!(
                "sonar beam width {beam_width} rad and range_max {range_max} m are not those of a sensor"
            ));
        }
        Record::Landmarks { observations, .. } => {
            if let Some(o) = observations.iter().find(|o| !(o.range >= 0.0)) {
                return Err(format!("landmark range {} is negative", o.range));
            }
        }
        Record::Ranges { observations, .. } => {
            if let Some(o) = observations.iter().find(|o| !(o.range >= 0.0)) {
                return Err(format!("beacon range {} is negative", o.range));
            }
        }
        _ => {}
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_gps_row_read_as_speed_and_steering_is_impossible_and_a_car_is_not() {
        let gps = Record::Control { speed: -67.6, steering: Some(-41.7), omega: None };
        assert!(check_physically_possible(&gps).unwrap_err().contains("speed"));
        let gps = Record::Control { speed: 3.0, steering: Some(-41.7), omega: None };
        assert!(check_physically_possible(&gps).unwrap_err().contains("steering -41.7 rad is outside ±π/2"));
        let car = Record::Control { speed: 12.0, steering: Some(0.4), omega: None };
        assert!(check_physically_possible(&car).is_ok());
        let spin = Record::Control { speed: 0.0, steering: None, omega: Some(1e3) };
        assert!(check_physically_possible(&spin).is_err());
        let nan = Record::Control { speed: f64::NAN, steering: None, omega: None };
        assert!(check_physically_possible(&nan).is_err());
        let ranges = |range| Record::Ranges {
            observations: vec![sensorkit_core::log::RangeObservation { id: 1, range }],
            range_sigma: None,
        };
        assert!(check_physically_possible(&ranges(-1.0)).is_err());
        assert!(check_physically_possible(&ranges(1e308)).is_ok());
    }
}
