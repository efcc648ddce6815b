//! The laser's front-end for estimators: every `scan` record becomes line observations in the
//! robot frame.
//!
//! A segment's line `(ρ, α)` in the sensor frame is moved to the robot frame through the
//! mounting pose `robot_from_laser`, and its covariance with it: `Σ_robot = J Σ_sensor Jᵀ`,
//! `J = ∂line_robot / ∂line_sensor` ([`sensorkit_core::geometry::Line2::transform_jacobians`]).

use super::lines::{extract_lines, LineExtractionParams};
use sensorkit_core::error::Result;
use sensorkit_core::log::{Record, Stamped};
use sensorkit_core::observation::{FeatureFrontEnd, Observation};

/// Turns scans into [`Observation::Line`]s with a line extractor.
#[derive(Debug, Clone, Default)]
pub struct LineFrontEnd {
    /// The extractor and its parameters (default: split-and-merge).
    pub params: LineExtractionParams,
}

impl FeatureFrontEnd for LineFrontEnd {
    fn observe(&mut self, record: &Stamped, out: &mut Vec<Observation>) -> Result<()> {
        let Record::Scan(scan) = &record.record else {
            return Ok(());
        };
        for seg in extract_lines(scan, &self.params).segments {
            let j = seg.line.transform_jacobians(&scan.sensor_pose).wrt_line;
            out.push(Observation::Line {
                line: seg.line.transform(&scan.sensor_pose),
                cov: j * seg.cov * j.transpose(),
            });
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::laser::{LaserPreset, LmsStep};
    use sensorkit_core::geometry::{Line2, Pose2};

    #[test]
    fn a_wall_ahead_of_a_mounted_laser_becomes_a_line_in_the_robot_frame() {
        // A wall x = 3 in the robot frame; the laser sits at (0.5, 0) facing forward, so it sees
        // the wall at ρ = 2.5 in its own frame.
        let preset = LaserPreset::sick_lms200(LmsStep::HalfDegree);
        let ranges = (0..preset.beams)
            .map(|i| {
                let a = preset.angle_min + i as f64 * preset.angle_increment;
                if a.cos() > 0.3 {
                    2.5 / a.cos()
                } else {
                    f64::INFINITY
                }
            })
            .collect();
        let scan = preset.scan(ranges, Pose2::new(0.5, 0.0, 0.0));
        let mut out = Vec::new();
        LineFrontEnd::default().observe(&Stamped::new(0.0, Record::Scan(scan)), &mut out).unwrap();
        assert_eq!(out.len(), 1, "{out:?}");
        let Observation::Line { line, cov } = out[0] else { panic!("{:?}", out[0]) };
        let expected = Line2::new(3.0, 0.0);
        assert!((line.rho - expected.rho).abs() < 1e-9 && line.alpha.abs() < 1e-9, "{line:?}");
        assert!(cov[(0, 0)] > 0.0 && cov[(1, 1)] > 0.0);
    }
}
