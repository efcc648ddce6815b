//! The laser scan model: REP 117 reading classes, beam angles, and points with covariance in
//! the sensor, robot and world frames.
//!
//! [`LaserScan`] holds the fields of ROS `sensor_msgs/LaserScan`. The log's `scan` record
//! carries it, so that one type carries one concept from the log to the extractors.

use crate::angle::wrap_angle;
use crate::geometry::{Point2, Pose2};
use crate::trajectory::Trajectory;
use nalgebra::{Matrix2, Matrix3};
use std::f64::consts::PI;

/// A 2D laser scan, in the fields of ROS `sensor_msgs/LaserScan`.
#[derive(Debug, Clone, PartialEq)]
pub struct LaserScan {
    /// Angle of the first beam (rad), in the sensor frame.
    pub angle_min: f64,
    /// Angle between beams (rad).
    pub angle_increment: f64,
    /// Minimum valid range (m).
    pub range_min: f64,
    /// Maximum valid range (m).
    pub range_max: f64,
    /// Ranges (m); NaN is invalid, +∞ no return, −∞ too close (REP 117).
    pub ranges: Vec<f64>,
    /// Mounting pose `robot_from_laser`.
    pub sensor_pose: Pose2,
    /// Range noise σ (m), if known.
    pub range_sigma: Option<f64>,
    /// Bearing noise σ (rad), if known.
    pub bearing_sigma: Option<f64>,
}

/// Range σ (m) used when a scan does not say: 1 cm, the SICK LMS200 systematic error.
pub const DEFAULT_RANGE_SIGMA: f64 = 0.01;
/// Bearing σ (rad) used when a scan does not say: 1 mrad, well below the 0.25°–1° beam step.
pub const DEFAULT_BEARING_SIGMA: f64 = 1e-3;

/// The class of one reading, after ROS REP 117.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ReadingClass {
    /// `r > 0`, finite, and `range_min ≤ r ≤ range_max`: a measured point.
    Valid,
    /// NaN, zero, negative or finite below `range_min`: no information.
    Invalid,
    /// Above `range_max`, or +∞: nothing within range along the beam.
    NoReturn,
    /// −∞: an obstacle closer than the sensor can measure.
    TooClose,
}

/// Classifies a range reading per REP 117.
///
/// ```text
/// valid ⇔ r > 0 ∧ r finite ∧ range_min ≤ r ≤ range_max   (false for NaN)
/// ```
///
/// +∞ is always "no return", even when `range_max` is +∞.
pub fn classify_range(r: f64, range_min: f64, range_max: f64) -> ReadingClass {
    if r > 0.0 && r.is_finite() && range_min <= r && r <= range_max {
        ReadingClass::Valid
    } else if r == f64::NEG_INFINITY {
        ReadingClass::TooClose
    } else if r == f64::INFINITY || (r > range_max && r > 0.0) {
        ReadingClass::NoReturn
    } else {
        ReadingClass::Invalid
    }
}

/// How many readings of a scan fall in each [`ReadingClass`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct ReadingCounts {
    /// Valid readings.
    pub valid: usize,
    /// Invalid readings (NaN, zero, negative, below `range_min`).
    pub invalid: usize,
    /// Readings without a return (above `range_max`, +∞).
    pub no_return: usize,
    /// Too-close readings (−∞).
    pub too_close: usize,
}

impl ReadingCounts {
    fn add(&mut self, class: ReadingClass) {
        match class {
            ReadingClass::Valid => self.valid += 1,
            ReadingClass::Invalid => self.invalid += 1,
            ReadingClass::NoReturn => self.no_return += 1,
            ReadingClass::TooClose => self.too_close += 1,
        }
    }
}

/// One valid reading as a point, with its covariance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScanPoint {
    /// Index of the beam in `ranges`.
    pub index: usize,
    /// The measured range (m), kept for range-dependent thresholds.
    pub range: f64,
    /// The point (m), in the frame of the [`ScanPoints`] it belongs to.
    pub point: Point2,
    /// 2×2 covariance of the point (m²).
    pub cov: Matrix2<f64>,
}

/// The valid readings of a scan as points, in beam order.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ScanPoints {
    /// The points, in increasing beam index.
    pub points: Vec<ScanPoint>,
    /// The class counts of all readings.
    pub counts: ReadingCounts,
    /// True when the beams cover the full circle, so that the last beam neighbours the first.
    pub full_circle: bool,
    /// Angle between beams (rad), for thresholds that scale with the beam spacing.
    pub angle_increment: f64,
    /// Range σ (m) of the readings, for thresholds that scale with the noise.
    pub range_sigma: f64,
    /// Number of beams of the scan (valid or not).
    pub beams: usize,
}

/// The covariance of the point `r (cos φ, sin φ)` from σ_r and σ_φ:
///
/// ```text
/// J = [[cos φ, −r sin φ], [sin φ, r cos φ]],   C = J diag(σ_r², σ_φ²) Jᵀ
/// ```
pub fn polar_point_covariance(range: f64, bearing: f64, range_sigma: f64, bearing_sigma: f64) -> Matrix2<f64> {
    let (s, c) = bearing.sin_cos();
    let (vr, vb) = (range_sigma * range_sigma, bearing_sigma * bearing_sigma * range * range);
    let xy = (vr - vb) * c * s;
    Matrix2::new(vr * c * c + vb * s * s, xy, xy, vr * s * s + vb * c * c)
}

impl LaserScan {
    /// The bearing of beam `i` in the sensor frame: `wrap(angle_min + i · angle_increment)`.
    pub fn beam_angle(&self, i: usize) -> f64 {
        wrap_angle(self.angle_min + i as f64 * self.angle_increment)
    }

    /// The class of reading `i` per REP 117.
    ///
    /// # Panics
    /// When `i` is out of bounds.
    pub fn classify(&self, i: usize) -> ReadingClass {
        classify_range(self.ranges[i], self.range_min, self.range_max)
    }

    /// The counts of every reading class.
    pub fn counts(&self) -> ReadingCounts {
        let mut counts = ReadingCounts::default();
        for &r in &self.ranges {
            counts.add(classify_range(r, self.range_min, self.range_max));
        }
        counts
    }

    /// True when the beams span the full circle (`n · |Δφ|` within half a beam of 2π), so that
    /// a wall can cross the seam between the last and the first beam.
    pub fn is_full_circle(&self) -> bool {
        let span = self.ranges.len() as f64 * self.angle_increment.abs();
        self.angle_increment != 0.0 && (span - 2.0 * PI).abs() <= 0.5 * self.angle_increment.abs()
    }

    /// (σ_range, σ_bearing): the scan's own values, or the module defaults.
    pub fn sigmas(&self) -> (f64, f64) {
        let pick = |v: Option<f64>, d: f64| v.filter(|s| s.is_finite() && *s >= 0.0).unwrap_or(d);
        (pick(self.range_sigma, DEFAULT_RANGE_SIGMA), pick(self.bearing_sigma, DEFAULT_BEARING_SIGMA))
    }

    /// The valid readings as points in the sensor frame, each with the covariance of
    /// [`polar_point_covariance`]. Other readings are only counted; none becomes a point.
    pub fn points_in_sensor(&self) -> ScanPoints {
        let (sr, sb) = self.sigmas();
        let mut out = ScanPoints {
            points: Vec::with_capacity(self.ranges.len()),
            counts: ReadingCounts::default(),
            full_circle: self.is_full_circle(),
            angle_increment: self.angle_increment.abs(),
            range_sigma: sr,
            beams: self.ranges.len(),
        };
        for (i, &r) in self.ranges.iter().enumerate() {
            let class = classify_range(r, self.range_min, self.range_max);
            out.counts.add(class);
            if class == ReadingClass::Valid {
                let phi = self.angle_min + i as f64 * self.angle_increment;
                let (s, c) = phi.sin_cos();
                out.points.push(ScanPoint {
                    index: i,
                    range: r,
                    point: Point2::new(r * c, r * s),
                    cov: polar_point_covariance(r, phi, sr, sb),
                });
            }
        }
        out
    }

    /// The points in the robot frame, through `sensor_pose` (`robot_from_laser`):
    /// `p_r = R p_s + t`, `C_r = R C_s Rᵀ`.
    pub fn points_in_robot(&self) -> ScanPoints {
        transform_points(self.points_in_sensor(), &self.sensor_pose, None)
    }

    /// The points in the world frame, given `world_from_robot` and optionally its covariance:
    ///
    /// ```text
    /// p_w = world_from_robot ⊕ (robot_from_laser ⊕ p_s)
    /// C_w = J_point C_r J_pointᵀ + J_pose P J_poseᵀ
    /// ```
    pub fn points_in_world(&self, world_from_robot: &Pose2, pose_cov: Option<&Matrix3<f64>>) -> ScanPoints {
        transform_points(self.points_in_robot(), world_from_robot, pose_cov)
    }

    /// The points in the world frame at time `t`, with the robot pose interpolated in
    /// `trajectory` (e.g. dead-reckoning odometry). `None` when `t` is outside the trajectory.
    pub fn points_in_world_at(&self, t: f64, trajectory: &Trajectory) -> Option<ScanPoints> {
        let pose = trajectory.pose_at(t)?;
        Some(self.points_in_world(&pose, None))
    }
}

/// Maps points through `a_from_b`, adding the pose covariance when given.
fn transform_points(mut pts: ScanPoints, a_from_b: &Pose2, pose_cov: Option<&Matrix3<f64>>) -> ScanPoints {
    for p in &mut pts.points {
        let j = a_from_b.transform_point_jacobians(&p.point);
        let mut cov = j.wrt_point * p.cov * j.wrt_point.transpose();
        if let Some(pc) = pose_cov {
            cov += j.wrt_pose * pc * j.wrt_pose.transpose();
        }
        p.cov = 0.5 * (cov + cov.transpose());
        p.point = a_from_b.transform_point(&p.point);
    }
    pts
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::numdiff::{jacobians_agree, numerical_jacobian};
    use crate::trajectory::TrajectoryPoint;
    use nalgebra::Vector2;

    fn scan(ranges: Vec<f64>) -> LaserScan {
        LaserScan {
            angle_min: -PI / 2.0,
            angle_increment: PI / 2.0,
            range_min: 0.1,
            range_max: 10.0,
            ranges,
            sensor_pose: Pose2::identity(),
            range_sigma: Some(0.02),
            bearing_sigma: Some(0.01),
        }
    }

    #[test]
    fn readings_are_classified_per_rep_117() {
        let cases = [
            (1.0, ReadingClass::Valid),
            (0.1, ReadingClass::Valid),
            (10.0, ReadingClass::Valid),
            (f64::NAN, ReadingClass::Invalid),
            (0.0, ReadingClass::Invalid),
            (-1.0, ReadingClass::Invalid),
            (0.05, ReadingClass::Invalid),
            (10.5, ReadingClass::NoReturn),
            (f64::INFINITY, ReadingClass::NoReturn),
            (f64::NEG_INFINITY, ReadingClass::TooClose),
        ];
        for (r, class) in cases {
            assert_eq!(classify_range(r, 0.1, 10.0), class, "r = {r}");
        }
        let s = scan(cases.iter().map(|c| c.0).collect());
        let counts = s.counts();
        assert_eq!((counts.valid, counts.invalid, counts.no_return, counts.too_close), (3, 4, 2, 1));
        let pts = s.points_in_sensor();
        assert_eq!(pts.points.len(), 3);
        assert_eq!(pts.counts, counts);
    }

    #[test]
    fn infinity_is_no_return_even_when_range_max_is_infinite() {
        let inf = f64::INFINITY;
        assert_eq!(classify_range(inf, 0.1, inf), ReadingClass::NoReturn);
        assert_eq!(classify_range(1e300, 0.1, inf), ReadingClass::Valid);
        assert_eq!(classify_range(f64::NAN, 0.1, inf), ReadingClass::Invalid);
        assert_eq!(classify_range(f64::NEG_INFINITY, 0.1, inf), ReadingClass::TooClose);
        let s = LaserScan { range_max: inf, ..scan(vec![1.0, inf, 2.0]) };
        let pts = s.points_in_sensor();
        assert_eq!((pts.counts.valid, pts.counts.no_return), (2, 1));
        assert!(pts.points.iter().all(|p| p.point.x.is_finite() && p.point.y.is_finite()));
    }

    #[test]
    fn point_covariance_matches_the_polar_jacobian() {
        let (r, phi, sr, sb) = (3.0, 0.7, 0.02, 0.01);
        let f = |v: &Vector2<f64>| Vector2::new(v[0] * v[1].cos(), v[0] * v[1].sin());
        let j = numerical_jacobian(f, &Vector2::new(r, phi), 1e-6, &[]);
        let expected = j * Matrix2::new(sr * sr, 0.0, 0.0, sb * sb) * j.transpose();
        assert!(jacobians_agree(&polar_point_covariance(r, phi, sr, sb), &expected, 1e-9, 1e-9));
        // Hand value: straight ahead, σ_x = σ_r and σ_y = r σ_φ.
        let c = polar_point_covariance(2.0, 0.0, 0.01, 0.005);
        assert!((c[(0, 0)] - 1e-4).abs() < 1e-15 && (c[(1, 1)] - 1e-4).abs() < 1e-15 && c[(0, 1)].abs() < 1e-15);
    }

    #[test]
    fn points_follow_the_sensor_pose_and_the_trajectory() {
        // One beam straight ahead at 2 m; the laser is 0.5 m ahead of the robot, turned left.
        let mut s = scan(vec![f64::NAN, 2.0, f64::NAN]);
        s.angle_min = -PI / 2.0;
        s.sensor_pose = Pose2::new(0.5, 0.0, PI / 2.0);
        let in_sensor = s.points_in_sensor();
        assert_eq!(in_sensor.points[0].index, 1);
        assert!((in_sensor.points[0].point - Point2::new(2.0, 0.0)).norm() < 1e-12);
        let in_robot = s.points_in_robot();
        assert!((in_robot.points[0].point - Point2::new(0.5, 2.0)).norm() < 1e-12);
        // Along the sensor's x, σ = σ_r = 0.02; that is the robot's y.
        assert!((in_robot.points[0].cov[(1, 1)] - 4e-4).abs() < 1e-12);
        let traj = Trajectory::new(vec![
            TrajectoryPoint { t: 0.0, pose: Pose2::new(0.0, 0.0, 0.0), cov: None },
            TrajectoryPoint { t: 2.0, pose: Pose2::new(2.0, 0.0, 0.0), cov: None },
        ])
        .unwrap();
        let in_world = s.points_in_world_at(1.0, &traj).unwrap();
        assert!((in_world.points[0].point - Point2::new(1.5, 2.0)).norm() < 1e-12);
        assert!(s.points_in_world_at(3.0, &traj).is_none());
        // The pose covariance adds: a heading σ of 0.1 rad at 2 m lever arm adds (0.2 m)² in x.
        let pc = Matrix3::from_diagonal(&nalgebra::Vector3::new(0.0, 0.0, 0.01));
        let w = s.points_in_world(&Pose2::identity(), Some(&pc));
        assert!((w.points[0].cov[(0, 0)] - (0.04 + (2.0 * 0.01f64).powi(2))).abs() < 1e-12);
    }

    #[test]
    fn full_circle_is_detected_within_half_a_beam() {
        let mut s = scan(vec![1.0; 360]);
        s.angle_increment = 2.0 * PI / 360.0;
        assert!(s.is_full_circle());
        s.ranges.truncate(359);
        assert!(!s.is_full_circle());
        s.angle_increment = -2.0 * PI / 359.0;
        assert!(s.is_full_circle());
        assert!(!scan(vec![]).is_full_circle());
    }
}
