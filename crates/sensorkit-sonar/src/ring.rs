//! Sonar rings: the mounting poses of the sensors in the robot frame, with two presets.

use sensorkit_core::error::{Error, Result};
use sensorkit_core::geometry::Pose2;
use std::f64::consts::PI;

/// A ring of ultrasonic sensors: each one's mounting pose `robot_from_sonar`.
#[derive(Debug, Clone, PartialEq)]
pub struct SonarRing {
    /// Mounting poses in the robot frame, in firing order.
    pub robot_from_sonar: Vec<Pose2>,
}

/// Two mounting poses closer than this (m, rad) are the same sensor.
const SAME_POSE_TOL: f64 = 1e-9;

impl SonarRing {
    /// The 16-sonar ring of a Pioneer 2/3-DX: a front array of 8 at 90°, 50°, 30°, 10°, −10°,
    /// −30°, −50°, −90° and a rear array of 8 at −90°, −130°, −150°, −170°, 170°, 150°, 130°,
    /// 90°, on the body outline (positions from the Pioneer operations manual, to the mm).
    pub fn pioneer16() -> Self {
        // (x, y, heading°) of the left half, front to back along the body: the front array's
        // sonars 0–3 and the rear array's 15–12; the right half is the mirror image.
        let front = [(0.069, 0.136, 90.0), (0.114, 0.119, 50.0), (0.148, 0.078, 30.0), (0.166, 0.027, 10.0)];
        let rear = [(-0.157, 0.136, 90.0), (-0.203, 0.119, 130.0), (-0.237, 0.078, 150.0), (-0.255, 0.027, 170.0)];
        let left = |&(x, y, a): &(f64, f64, f64)| Pose2::new(x, y, f64::to_radians(a));
        let right = |&(x, y, a): &(f64, f64, f64)| Pose2::new(x, -y, -f64::to_radians(a));
        let mut poses: Vec<Pose2> = front.iter().map(left).collect();
        poses.extend(front.iter().rev().map(right));
        poses.extend(rear.iter().map(right));
        poses.extend(rear.iter().rev().map(left));
        SonarRing { robot_from_sonar: poses }
    }

    /// A ring of 24 sensors evenly spaced (15°) on a circle of `radius` metres, numbered
    /// clockwise from the front as on the SCITOS G5 of the UCI wall-following data: sensor `k`
    /// (0-based) looks at −15°·k.
    pub fn ring24(radius: f64) -> Self {
        SonarRing::uniform(24, radius)
    }

    /// `n` sensors evenly spaced on a circle of `radius`, sensor `k` at heading −2πk/n (clockwise).
    pub fn uniform(n: usize, radius: f64) -> Self {
        let poses = (0..n)
            .map(|k| {
                let a = sensorkit_core::angle::wrap_angle(-2.0 * PI * k as f64 / n as f64);
                Pose2::new(radius * a.cos(), radius * a.sin(), a)
            })
            .collect();
        SonarRing { robot_from_sonar: poses }
    }

    /// The names [`SonarRing::from_name`] accepts.
    pub const NAMES: [&'static str; 2] = ["pioneer16", "ring24"];

    /// The preset of a name of [`SonarRing::NAMES`]: `pioneer16` ([`SonarRing::pioneer16`]) or
    /// `ring24` ([`SonarRing::ring24`] on a circle of 0.25 m).
    pub fn from_name(name: &str) -> Option<Self> {
        match name {
            "pioneer16" => Some(SonarRing::pioneer16()),
            "ring24" => Some(SonarRing::ring24(0.25)),
            _ => None,
        }
    }

    /// Checks that the ring has sensors, finite poses and no two at the same pose.
    pub fn validate(&self) -> Result<()> {
        validate_mounts(&self.robot_from_sonar)
    }
}

/// Checks mounting poses: at least one, all finite, no duplicates.
pub fn validate_mounts(poses: &[Pose2]) -> Result<()> {
    if poses.is_empty() {
        return Err(Error::invalid("the sonar ring has no sensors"));
    }
    if let Some(i) = poses.iter().position(|p| !p.is_finite()) {
        return Err(Error::invalid(format!("sonar {i} has a non-finite mounting pose")));
    }
    for (i, a) in poses.iter().enumerate() {
        for (j, b) in poses.iter().enumerate().skip(i + 1) {
            let d = a.between(b);
            if d.x.abs() < SAME_POSE_TOL && d.y.abs() < SAME_POSE_TOL && d.theta.abs() < SAME_POSE_TOL {
                return Err(Error::invalid(format!("sonars {i} and {j} have the same mounting pose")));
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use sensorkit_core::angle::angle_diff;

    #[test]
    fn each_name_gives_its_preset_and_other_names_none() {
        assert_eq!(SonarRing::from_name("pioneer16"), Some(SonarRing::pioneer16()));
        assert_eq!(SonarRing::from_name("ring24"), Some(SonarRing::ring24(0.25)));
        for name in SonarRing::NAMES {
            assert!(SonarRing::from_name(name).is_some_and(|r| r.validate().is_ok()), "{name}");
        }
        assert_eq!(SonarRing::from_name("ring16"), None);
    }

    #[test]
    fn pioneer_ring_has_sixteen_sonars_symmetric_about_the_x_axis() {
        let ring = SonarRing::pioneer16();
        ring.validate().unwrap();
        let p = &ring.robot_from_sonar;
        assert_eq!(p.len(), 16);
        let deg: Vec<f64> = p.iter().map(|q| q.theta.to_degrees().round()).collect();
        assert_eq!(
            deg,
            vec![
                90.0, 50.0, 30.0, 10.0, -10.0, -30.0, -50.0, -90.0, -90.0, -130.0, -150.0, -170.0, 170.0, 150.0, 130.0,
                90.0
            ]
        );
        // Sonar k and its mirror image 7 − k (front) have mirrored poses.
        for k in 0..4 {
            assert!((p[k].y + p[7 - k].y).abs() < 1e-12 && (p[k].x - p[7 - k].x).abs() < 1e-12);
            assert!(angle_diff(p[k].theta, -p[7 - k].theta).abs() < 1e-12);
        }
    }

    #[test]
    fn ring24_looks_clockwise_from_the_front_every_15_degrees() {
        let ring = SonarRing::ring24(0.25);
        ring.validate().unwrap();
        assert_eq!(ring.robot_from_sonar.len(), 24);
        assert!(ring.robot_from_sonar[0].theta.abs() < 1e-12 && (ring.robot_from_sonar[0].x - 0.25).abs() < 1e-12);
        // Sensor 6 looks to the right (−90°) and sits at y = −0.25.
        let s6 = ring.robot_from_sonar[6];
        assert!((s6.theta + PI / 2.0).abs() < 1e-12 && (s6.y + 0.25).abs() < 1e-12);
    }

    #[test]
    fn empty_rings_nan_poses_and_duplicate_poses_are_rejected() {
        assert!(SonarRing { robot_from_sonar: vec![] }.validate().is_err());
        let mut ring = SonarRing::ring24(0.2);
        ring.robot_from_sonar[3] = Pose2::new(f64::NAN, 0.0, 0.0);
        assert!(ring.validate().is_err());
        let mut ring = SonarRing::ring24(0.2);
        ring.robot_from_sonar[5] = ring.robot_from_sonar[2];
        let err = ring.validate().unwrap_err().to_string();
        assert!(err.contains("2 and 5"), "{err}");
    }
}
