//! SLAM observations from a laser scan: its lines, and the corners where adjacent lines meet
//! (as point landmarks seen by range and bearing).
//!
//! The lines are extracted from the scan's points in the robot frame (through the mounting pose
//! `robot_from_laser`), so that they and their covariances are in the frame SLAM observes from.
//! A corner `p = (x, y)` in the robot frame with covariance `C` becomes
//!
//! ```text
//! r = |p|,  b = atan2(y, x),   J = [[x/r, y/r], [−y/r², x/r²]],   R = J C Jᵀ
//! ```

use super::state::SlamObservation;
use nalgebra::Matrix2;
use sensorkit_core::scan::LaserScan;
use sensorkit_sensors::laser::corners::{corners, CornerParams};
use sensorkit_sensors::laser::lines::{extract_lines_from_points, LineExtractionParams};

/// The observations of one scan.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ScanFeatures {
    /// Lines `(ρ, α)` in the robot frame.
    pub lines: Vec<SlamObservation>,
    /// Corners as range-bearing points from the robot.
    pub corners: Vec<SlamObservation>,
}

/// The range-bearing observation of a point `(x, y)` in the robot frame with covariance `cov`;
/// `None` at the robot's origin or when the result is not finite.
pub fn range_bearing_of_point(x: f64, y: f64, cov: &Matrix2<f64>) -> Option<SlamObservation> {
    let r2 = x * x + y * y;
    let r = r2.sqrt();
    if !(r > 0.0) {
        return None;
    }
    let j = Matrix2::new(x / r, y / r, -y / r2, x / r2);
    let c = j * cov * j.transpose();
    let c = 0.5 * (c + c.transpose());
    let o = SlamObservation::point(r, y.atan2(x), c, None);
    (o.z.iter().chain(c.iter()).all(|v| v.is_finite())).then_some(o)
}

/// Lines and (with `corner_params`) corners of `scan`, in the robot frame; no ids.
pub fn scan_features(
    scan: &LaserScan,
    line_params: &LineExtractionParams,
    corner_params: Option<&CornerParams>,
) -> ScanFeatures {
    let points = scan.points_in_robot();
    let full_circle = points.full_circle;
    let segments = extract_lines_from_points(&points, line_params).segments;
    let mut out = ScanFeatures::default();
    for s in &segments {
        out.lines.push(SlamObservation::line(s.line.rho, s.line.alpha, s.cov, None));
    }
    if let Some(cp) = corner_params {
        for c in corners(&segments, full_circle, cp) {
            if let Some(o) = range_bearing_of_point(c.point.x, c.point.y, &c.cov) {
                out.corners.push(o);
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector2;
    use sensorkit_core::geometry::Pose2;
    use sensorkit_core::numdiff::{jacobians_agree, numerical_jacobian};
    use sensorkit_sensors::laser::LaserPreset;

    #[test]
    fn a_point_becomes_range_and_bearing_with_the_jacobian_of_central_differences() {
        let (x, y) = (3.0, -2.0);
        let f = |v: &Vector2<f64>| Vector2::new(v.norm(), v[1].atan2(v[0]));
        let jn = numerical_jacobian(f, &Vector2::new(x, y), 1e-6, &[]);
        let c = Matrix2::new(0.04, 0.01, 0.01, 0.09);
        let o = range_bearing_of_point(x, y, &c).unwrap();
        let expected = jn * c * jn.transpose();
        assert!(jacobians_agree(&o.cov, &expected, 1e-8, 1e-8), "{}\n{expected}", o.cov);
        assert!((o.z[0] - 13f64.sqrt()).abs() < 1e-12 && (o.z[1] - (-2f64).atan2(3.0)).abs() < 1e-12);
        assert!(range_bearing_of_point(0.0, 0.0, &c).is_none());
        assert!(range_bearing_of_point(f64::NAN, 1.0, &c).is_none());
    }

    #[test]
    fn a_room_seen_by_a_mounted_360_degree_laser_gives_its_walls_and_corners_in_the_robot_frame() {
        // Walls x = 3, x = −2, y = 2.5, y = −1.5 in the robot frame; the laser sits at (0.5, 0).
        let preset = LaserPreset::full_circle(720, 20.0);
        let mount = Pose2::new(0.5, 0.0, 0.0);
        let ranges = (0..preset.beams)
            .map(|i| {
                let phi = preset.angle_min + i as f64 * preset.angle_increment;
                let (c, s) = (phi.cos(), phi.sin());
                let tx = if c > 0.0 { 2.5 / c } else { -2.5 / c };
                let ty = if s > 0.0 { 2.5 / s } else { -1.5 / s };
                tx.min(ty)
            })
            .collect();
        let f = scan_features(&preset.scan(ranges, mount), &LineExtractionParams::default(), Some(&Default::default()));
        assert_eq!(f.lines.len(), 4, "{:?}", f.lines);
        assert!(f.lines.iter().any(|l| (l.z[0] - 3.0).abs() < 0.02 && l.z[1].abs() < 0.01), "{:?}", f.lines);
        assert!(f.lines.iter().any(|l| (l.z[0] - 2.0).abs() < 0.02), "{:?}", f.lines);
        assert_eq!(f.corners.len(), 4, "{:?}", f.corners);
        // The corner (3, 2.5) in the robot frame.
        let want = (3f64.hypot(2.5), 2.5f64.atan2(3.0));
        assert!(
            f.corners.iter().any(|c| (c.z[0] - want.0).abs() < 0.03 && (c.z[1] - want.1).abs() < 0.01),
            "{:?}",
            f.corners
        );
        assert!(f.corners.iter().all(|c| c.checked().is_ok()));
        let none = scan_features(&preset.scan(vec![f64::INFINITY; 720], mount), &Default::default(), None);
        assert!(none.lines.is_empty() && none.corners.is_empty());
    }
}
