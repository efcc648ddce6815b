//! BreezySLAM / CoreSLAM `.dat` logs (Mines ParisTech rover): wheel ticks and URG-04LX scans.
//!
//! One line per scan, space separated: the time in µs, an unused field, the cumulative left
//! and right wheel ticks, 20 status fields, then 682 ranges in mm (0 = no return), and an
//! optional trailing field. Each line becomes an `encoders` record and a `scan` record at the
//! same time. The first record is a `robot` record with BreezySLAM's constants for the rover
//! (`examples/mines.py`): wheel radius 77 mm, half axle 165 mm, 4000 ticks per wheel turn.
//!
//! Scan geometry (Hokuyo URG-04LX as BreezySLAM configures it): 682 beams over 240°,
//! counter-clockwise from −120°, so `angle_increment = 240°/681`; the laser is 145 mm ahead
//! of the axle centre. A range of 0 is no return and becomes +∞ (REP 117); values of 1–19 mm
//! are the URG's error codes and fall below `range_min = 0.02`, so they are invalid. Readings reach
//! 5.6 m, the sensor's reading limit (4 m is its guaranteed range), so `range_max = 5.6`.

use super::jsonl::Log;
use super::real_log::{LogBuilder, ReadOptions};
use super::text::open_text;
use crate::error::{Error, Result};
use crate::geometry::Pose2;
use crate::log::{Record, RobotParams, ScanData};
use std::io::Read;
use std::path::Path;

/// Number of laser beams per line.
pub const BEAMS: usize = 682;
/// Index of the first range field.
const FIRST_RANGE: usize = 24;

/// The rover's parameters (BreezySLAM's `Rover`): D = 0.154 m, b = 0.33 m, 4000 ticks per turn.
pub fn breezyslam_robot() -> RobotParams {
    RobotParams {
        wheel_diameter: 0.154,
        encoder_resolution: 4000.0,
        gear_ratio: 1.0,
        wheelbase: 0.33,
        odometry_noise: None,
        encoder_bits: None,
    }
}

/// The scan geometry with empty ranges.
pub fn breezyslam_scan_geometry() -> ScanData {
    let fov = 240f64.to_radians();
    ScanData {
        angle_min: -0.5 * fov,
        angle_increment: fov / (BEAMS - 1) as f64,
        range_min: 0.02,
        range_max: 5.6,
        ranges: Vec::new(),
        sensor_pose: Pose2::new(0.145, 0.0, 0.0),
        range_sigma: None,
        bearing_sigma: None,
    }
}

/// Reads a BreezySLAM `.dat` (or `.dat.gz`) file.
pub fn read_breezyslam(path: &Path, options: &ReadOptions) -> Result<Log> {
    let mut text = String::new();
    open_text(path)?.read_to_string(&mut text).map_err(|e| Error::Parse {
        path: path.into(),
        line: 0,
        message: format!("unreadable file: {e}"),
    })?;
    let mut b = LogBuilder::new(path, options);
    let geometry = breezyslam_scan_geometry();
    let mut robot_written = false;
    for (i, line) in text.lines().enumerate() {
        let lineno = i + 1;
        let trimmed = line.trim_start();
        if trimmed.is_empty() || trimmed.starts_with('#') {
            continue;
        }
        match parse_line(line) {
            Ok((t, left, right, ranges)) => {
                if !robot_written {
                    b.push(lineno, t, Record::Robot(breezyslam_robot()))?;
                    robot_written = true;
                }
                b.push(lineno, t, Record::Encoders { left, right })?;
                b.push(lineno, t, Record::Scan(ScanData { ranges, ..geometry.clone() }))?;
            }
            Err(m) => b.malformed(lineno, m)?,
        }
    }
    Ok(b.finish())
}

/// One line: (time s, left ticks, right ticks, ranges m with 0 → +∞).
fn parse_line(line: &str) -> std::result::Result<(f64, i64, i64, Vec<f64>), String> {
    let mut fields = line.split_ascii_whitespace();
    let mut head = [0i64; 4];
    for (k, h) in head.iter_mut().enumerate() {
        let f = fields.next().ok_or_else(|| format!("{k} fields, expected at least {}", FIRST_RANGE + BEAMS))?;
        *h = f.parse().map_err(|_| format!("field {} \"{f}\" is not an integer", k + 1))?;
    }
    let mut fields = fields.skip(FIRST_RANGE - 4);
    let mut ranges = Vec::with_capacity(BEAMS);
    for k in 0..BEAMS {
        let f = fields
            .next()
            .ok_or_else(|| format!("{} fields, expected at least {}", FIRST_RANGE + k, FIRST_RANGE + BEAMS))?;
        let mm = parse_millimetres(f)
            .ok_or_else(|| format!("field {} \"{f}\" is not a range in mm", FIRST_RANGE + k + 1))?;
        ranges.push(if mm == 0.0 { f64::INFINITY } else { mm * 1e-3 });
    }
    Ok((head[0] as f64 * 1e-6, head[2], head[3], ranges))
}

/// A non-negative range in mm: the fast path for plain digits (what the files hold), else a
/// general number. Negative or non-finite values are `None`.
fn parse_millimetres(field: &str) -> Option<f64> {
    let bytes = field.as_bytes();
    if !bytes.is_empty() && bytes.len() <= 9 && bytes.iter().all(u8::is_ascii_digit) {
        return Some(bytes.iter().fold(0u32, |acc, d| acc * 10 + u32::from(d - b'0')) as f64);
    }
    field.parse::<f64>().ok().filter(|v| v.is_finite() && *v >= 0.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_parse_as_millimetres_with_zero_as_no_return() {
        assert_eq!(parse_millimetres("0"), Some(0.0));
        assert_eq!(parse_millimetres("5562"), Some(5562.0));
        assert_eq!(parse_millimetres("12.5"), Some(12.5));
        assert_eq!(parse_millimetres("-3"), None);
        assert_eq!(parse_millimetres("nan"), None);
        assert_eq!(parse_millimetres("1e400"), None);
        assert_eq!(parse_millimetres("x1"), None);
    }
}
