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
use super::real_log::{parse_fields, LogBuilder, ReadOptions};
use super::text::open_text;
use crate::error::{Error, Result};
use crate::geometry::Pose2;
use crate::log::{Record, RobotParams, ScanData};
use std::io::BufRead;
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
    let reader = open_text(path)?;
    let mut b = LogBuilder::new(path, options);
    let geometry = breezyslam_scan_geometry();
    let mut robot_written = false;
    for (i, line) in reader.lines().enumerate() {
        let lineno = i + 1;
        let line = line.map_err(|e| Error::Parse {
            path: path.into(),
            line: lineno,
            message: format!("unreadable line: {e}"),
        })?;
        let fields: Vec<&str> = line.split_ascii_whitespace().collect();
        if fields.is_empty() || fields[0].starts_with('#') {
            continue;
        }
        if fields.len() < FIRST_RANGE + BEAMS {
            b.malformed(lineno, format!("{} fields, expected at least {}", fields.len(), FIRST_RANGE + BEAMS))?;
            continue;
        }
        let head = match parse_fields::<i64>(&fields[..4], 0) {
            Ok(h) => h,
            Err(m) => {
                b.malformed(lineno, m)?;
                continue;
            }
        };
        let ranges_mm = match parse_fields::<f64>(&fields[FIRST_RANGE..FIRST_RANGE + BEAMS], FIRST_RANGE) {
            Ok(r) => r,
            Err(m) => {
                b.malformed(lineno, m)?;
                continue;
            }
        };
        if let Some(r) = ranges_mm.iter().find(|r| !(r.is_finite() && **r >= 0.0)) {
            b.malformed(lineno, format!("range {r} mm is negative or not finite"))?;
            continue;
        }
        let t = head[0] as f64 * 1e-6;
        if !robot_written {
            b.push(lineno, t, Record::Robot(breezyslam_robot()))?;
            robot_written = true;
        }
        b.push(lineno, t, Record::Encoders { left: head[2], right: head[3] })?;
        let ranges = ranges_mm.iter().map(|&mm| if mm == 0.0 { f64::INFINITY } else { mm * 1e-3 }).collect();
        b.push(lineno, t, Record::Scan(ScanData { ranges, ..geometry.clone() }))?;
    }
    Ok(b.finish())
}
