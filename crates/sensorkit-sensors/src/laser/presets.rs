//! Sensor presets: the beam geometry, range limits and noise of common 2D laser scanners.
//!
//! A preset gives the [`LaserScan`] fields for a sensor, so that simulated scans look like the
//! real ones and the extractors can be tested on every geometry they will meet.

use sensorkit_core::geometry::Pose2;
use sensorkit_core::scan::LaserScan;
use std::f64::consts::PI;

/// The beam geometry, limits and noise of one laser scanner model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LaserPreset {
    /// Model name.
    pub name: &'static str,
    /// Number of beams per scan.
    pub beams: usize,
    /// Bearing of the first beam (rad).
    pub angle_min: f64,
    /// Angle between beams (rad).
    pub angle_increment: f64,
    /// Minimum valid range (m).
    pub range_min: f64,
    /// Maximum valid range (m).
    pub range_max: f64,
    /// Range noise σ (m).
    pub range_sigma: f64,
    /// Bearing noise σ (rad).
    pub bearing_sigma: f64,
    /// Range quantization step (m).
    pub range_resolution: f64,
    /// Scans per second at this beam count (Hz).
    pub scan_rate_hz: f64,
}

/// The angular step of a SICK LMS 2xx.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LmsStep {
    /// 1° (181 beams over 180°), 75 Hz.
    OneDegree,
    /// 0.5° (361 beams over 180°), 37.5 Hz (two interlaced sweeps).
    HalfDegree,
}

fn centred(name: &'static str, beams: usize, step: f64) -> LaserPreset {
    LaserPreset {
        name,
        beams,
        angle_min: -0.5 * (beams.saturating_sub(1)) as f64 * step,
        angle_increment: step,
        range_min: 0.0,
        range_max: 0.0,
        range_sigma: 0.0,
        bearing_sigma: 0.0,
        range_resolution: 0.0,
        scan_rate_hz: 0.0,
    }
}

impl LaserPreset {
    /// The noise-free geometry of a logged scan (beams, angles, limits), named `"log"`: what a
    /// ray cast needs to see the walls as that scanner saw them.
    pub fn from_scan(scan: &sensorkit_core::scan::LaserScan) -> Self {
        LaserPreset {
            name: "log",
            beams: scan.ranges.len(),
            angle_min: scan.angle_min,
            angle_increment: scan.angle_increment,
            range_min: scan.range_min,
            range_max: scan.range_max,
            range_sigma: 0.0,
            bearing_sigma: 0.0,
            range_resolution: 0.0,
            scan_rate_hz: 0.0,
        }
    }

    /// SICK LMS200: 180°, 1° or 0.5°, 10 mm range resolution, up to 80 m, 75 Hz at 181 beams.
    pub fn sick_lms200(step: LmsStep) -> Self {
        let (beams, rate) = match step {
            LmsStep::OneDegree => (181, 75.0),
            LmsStep::HalfDegree => (361, 37.5),
        };
        LaserPreset {
            range_min: 0.1,
            range_max: 80.0,
            range_sigma: 0.01,
            bearing_sigma: 1e-3,
            range_resolution: 0.01,
            scan_rate_hz: rate,
            ..centred("SICK LMS200", beams, PI / (beams - 1) as f64)
        }
    }

    /// SICK LMS291 (outdoor LMS 2xx): 180°, 1° or 0.5°, 10 mm resolution, up to 80 m.
    pub fn sick_lms291(step: LmsStep) -> Self {
        LaserPreset { name: "SICK LMS291", range_sigma: 0.015, ..Self::sick_lms200(step) }
    }

    /// Hokuyo URG-04LX: 682 beams of 360°/1024 (about 240°), 0.02–5.6 m, 1 mm resolution, 10 Hz.
    pub fn hokuyo_urg_04lx() -> Self {
        LaserPreset {
            range_min: 0.02,
            range_max: 5.6,
            range_sigma: 0.01,
            bearing_sigma: 1e-3,
            range_resolution: 0.001,
            scan_rate_hz: 10.0,
            ..centred("Hokuyo URG-04LX", 682, 2.0 * PI / 1024.0)
        }
    }

    /// Hokuyo UTM-30LX: 1081 beams of 0.25° (270°), 0.1–30 m, 1 mm resolution, 40 Hz.
    pub fn hokuyo_utm_30lx() -> Self {
        LaserPreset {
            range_min: 0.1,
            range_max: 30.0,
            range_sigma: 0.03,
            bearing_sigma: 1e-3,
            range_resolution: 0.001,
            scan_rate_hz: 40.0,
            ..centred("Hokuyo UTM-30LX", 1081, 0.25f64.to_radians())
        }
    }

    /// A 360° scanner with `beams` evenly spaced beams from −π, whose last beam neighbours the
    /// first: 0.1–`range_max` m, 1 cm σ, 1 mm resolution, 10 Hz.
    pub fn full_circle(beams: usize, range_max: f64) -> Self {
        let step = 2.0 * PI / beams.max(1) as f64;
        LaserPreset {
            angle_min: -PI + 0.5 * step,
            range_min: 0.1,
            range_max,
            range_sigma: 0.01,
            bearing_sigma: 1e-3,
            range_resolution: 0.001,
            scan_rate_hz: 10.0,
            ..centred("360° scanner", beams, step)
        }
    }

    /// A preset with a different beam count over the same field of view.
    pub fn with_beams(&self, beams: usize) -> Self {
        let fov = self.angle_increment * (self.beams.saturating_sub(1)) as f64;
        let step = if beams > 1 { fov / (beams - 1) as f64 } else { self.angle_increment };
        LaserPreset { beams, angle_increment: step, angle_min: self.angle_min, ..*self }
    }

    /// A scan of this sensor with the given ranges, mounted at `robot_from_laser`.
    pub fn scan(&self, ranges: Vec<f64>, robot_from_laser: Pose2) -> LaserScan {
        LaserScan {
            angle_min: self.angle_min,
            angle_increment: self.angle_increment,
            range_min: self.range_min,
            range_max: self.range_max,
            ranges,
            sensor_pose: robot_from_laser,
            range_sigma: Some(self.range_sigma),
            bearing_sigma: Some(self.bearing_sigma),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn presets_have_the_datasheet_geometry() {
        let lms = LaserPreset::sick_lms200(LmsStep::OneDegree);
        assert_eq!(lms.beams, 181);
        assert!((lms.angle_min + PI / 2.0).abs() < 1e-12);
        assert!((lms.angle_min + 180.0 * lms.angle_increment - PI / 2.0).abs() < 1e-12);
        assert_eq!(lms.scan_rate_hz, 75.0);
        assert_eq!(LaserPreset::sick_lms200(LmsStep::HalfDegree).beams, 361);
        let urg = LaserPreset::hokuyo_urg_04lx();
        let fov = (urg.beams - 1) as f64 * urg.angle_increment;
        assert!((fov.to_degrees() - 239.4).abs() < 0.1, "{}", fov.to_degrees());
        let utm = LaserPreset::hokuyo_utm_30lx();
        assert!(((utm.beams - 1) as f64 * utm.angle_increment - 1.5 * PI).abs() < 1e-12);
        assert_eq!(utm.range_max, 30.0);
        let ring = LaserPreset::full_circle(720, 10.0).scan(vec![1.0; 720], Pose2::identity());
        assert!(ring.is_full_circle());
        let lms722 = LaserPreset::sick_lms200(LmsStep::HalfDegree).with_beams(722);
        assert!((lms722.angle_increment * 721.0 - PI).abs() < 1e-12);
    }
}
