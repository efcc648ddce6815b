//! A stereo rig on a planar robot: triangulated points as range-bearing landmark observations.
//!
//! The left camera sits at `robot_from_camera` (x forward, y left, REP 103) at height `h` above
//! the ground, its optical axis along the mount's x. A point (x, y, z) of the robot frame is,
//! in the mount frame, (a, c, z − h), and in the left optical frame (x right, y down, z forward)
//!
//! ```text
//! X = −c,   Y = −(z − h),   Z = a
//! u_L = cx + f·X/Z,   v = cy + f·Y/Z,   u_R = u_L + doffs − f·b/Z          (measurement model)
//! ```
//!
//! The inverse model triangulates (u_L, v, u_R) to P = (X, Y, Z) with Σ_P = J·σ²·Jᵀ
//! ([`triangulate`]), drops the height, and turns the planar point into range and bearing in the
//! robot frame, propagating the covariance through each step:
//!
//! ```text
//! q = (Z, −X)                       (the point in the mount's plane)
//! p = R(θ_m)·q + t_m                (robot frame)
//! r = |p|,   β = atan2(p_y, p_x)
//! ∂(r, β)/∂(u_L, v, u_R) = J_rb(p) · R(θ_m) · [[0, 0, 1], [−1, 0, 0]] · J
//! ```
//!
//! The range is metric because the baseline is known: SLAM on these observations does not
//! drift in scale, unlike a single camera whose bearings are the same for a world and a path
//! scaled together.

use super::rig::StereoRig;
use super::triangulate::{triangulate, StereoMatch};
use nalgebra::{Matrix2, Matrix2x3, Matrix3, Vector2, Vector3};
use rand::Rng;
use rand_distr::{Distribution, Normal};
use sensorkit_core::error::{Error, Result};
use sensorkit_core::geometry::{Point2, Pose2};
use sensorkit_core::observation::Observation;

/// A rectified stereo rig mounted on a planar robot, with its image size and pixel noise.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlanarStereoRig {
    /// The rectified rig (focal length, principal point, baseline).
    pub rig: StereoRig,
    /// The left camera's mount in the robot frame; the optical axis points along its x.
    pub robot_from_camera: Pose2,
    /// Height of the optical centre above the ground, metres.
    pub camera_height: f64,
    /// Image width, pixels (a point is seen when both columns fall inside).
    pub width: usize,
    /// Image height, pixels.
    pub height: usize,
    /// Standard deviation of each pixel coordinate u_L, v, u_R, pixels.
    pub pixel_sigma: f64,
    /// Smallest disparity kept, pixels (the far limit of the rig: z ≤ f·b/d_min).
    pub min_disparity: f64,
}

/// A stereo point in the robot's plane, with its uncertainty in two forms.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlanarStereoPoint {
    /// The point in the robot frame (x forward, y left), metres.
    pub point_in_robot: Vector2<f64>,
    /// Its 2×2 covariance, m².
    pub cov_xy: Matrix2<f64>,
    /// Range, metres.
    pub range: f64,
    /// Bearing in the robot frame, radians.
    pub bearing: f64,
    /// Covariance over (range, bearing).
    pub cov_range_bearing: Matrix2<f64>,
    /// ∂(range, bearing)/∂(u_L, v, u_R).
    pub jacobian: Matrix2x3<f64>,
}

impl PlanarStereoPoint {
    /// The point as a range-bearing observation for an estimator (EKF-SLAM's point landmarks).
    pub fn observation(&self, id: Option<u64>) -> Observation {
        Observation::RangeBearing { range: self.range, bearing: self.bearing, cov: self.cov_range_bearing, id }
    }
}

impl PlanarStereoRig {
    /// Checks the fields: a valid rig, finite mount and height, a non-empty image, σ ≥ 0 and
    /// d_min > 0.
    pub fn validated(self) -> Result<Self> {
        self.rig.validated()?;
        let finite = [self.robot_from_camera.x, self.robot_from_camera.y, self.robot_from_camera.theta];
        if !finite.iter().chain([&self.camera_height]).all(|v| v.is_finite()) {
            return Err(Error::invalid("stereo mount pose and camera height must be finite"));
        }
        if self.width == 0 || self.height == 0 {
            return Err(Error::invalid(format!("stereo image size {}×{} is empty", self.width, self.height)));
        }
        if !(self.pixel_sigma >= 0.0 && self.pixel_sigma.is_finite()) {
            return Err(Error::invalid(format!("pixel sigma is {}, expected a finite number ≥ 0", self.pixel_sigma)));
        }
        if !(self.min_disparity > 0.0 && self.min_disparity.is_finite()) {
            return Err(Error::invalid(format!("minimum disparity is {}, expected > 0", self.min_disparity)));
        }
        Ok(self)
    }

    /// The exact match of a point (x, y, z) of the robot frame, or `None` when it is behind the
    /// camera, outside either image, or nearer than zero disparity allows (d < d_min).
    pub fn project(&self, point_in_robot: &Vector3<f64>) -> Option<StereoMatch> {
        let q = self.robot_from_camera.inverse_transform_point(&Point2::new(point_in_robot.x, point_in_robot.y));
        let (x, y, z) = (-q.y, -(point_in_robot.z - self.camera_height), q.x);
        if !(z > 0.0) {
            return None;
        }
        let r = &self.rig;
        let u_left = r.cx + r.focal_px * x / z;
        let v = r.cy + r.focal_px * y / z;
        let d = r.focal_px * r.baseline / z;
        let u_right = u_left + r.doffs_px - d;
        let inside = |u: f64, n: usize| (-0.5..n as f64 - 0.5).contains(&u);
        (d >= self.min_disparity && inside(u_left, self.width) && inside(u_right, self.width) && inside(v, self.height))
            .then_some(StereoMatch { u_left, v, u_right })
    }

    /// A simulated measurement: the exact match plus N(0, σ²) on each pixel coordinate; `None`
    /// when the point is not seen or the noisy disparity falls below d_min.
    pub fn simulate(&self, point_in_robot: &Vector3<f64>, rng: &mut impl Rng) -> Option<StereoMatch> {
        let m = self.project(point_in_robot)?;
        let noise = Normal::new(0.0, self.pixel_sigma).ok()?;
        let noisy = StereoMatch {
            u_left: m.u_left + noise.sample(rng),
            v: m.v + noise.sample(rng),
            u_right: m.u_right + noise.sample(rng),
        };
        (noisy.u_left - noisy.u_right + self.rig.doffs_px >= self.min_disparity).then_some(noisy)
    }

    /// The planar point, range and bearing of a match, with covariances (module docs).
    pub fn observe(&self, m: &StereoMatch) -> Result<PlanarStereoPoint> {
        let s = triangulate(&self.rig, m, self.pixel_sigma)?;
        let (c, sn) = (self.robot_from_camera.theta.cos(), self.robot_from_camera.theta.sin());
        let rot = Matrix2::new(c, -sn, sn, c);
        #[rustfmt::skip]
        let drop_height = Matrix2x3::new(
            0.0, 0.0, 1.0,
            -1.0, 0.0, 0.0,
        );
        let q = drop_height * s.point;
        let p = rot * q + self.robot_from_camera.translation();
        let j_xy = rot * drop_height;
        let range = p.norm();
        if !(range > 0.0) {
            return Err(Error::invalid("stereo point at the robot's origin has no bearing"));
        }
        let j_rb = Matrix2::new(p.x / range, p.y / range, -p.y / (range * range), p.x / (range * range));
        let cov_xy = sensorkit_core::uncertainty::covariance::symmetrize(&(j_xy * s.cov * j_xy.transpose()));
        let cov_rb = sensorkit_core::uncertainty::covariance::symmetrize(&(j_rb * cov_xy * j_rb.transpose()));
        Ok(PlanarStereoPoint {
            point_in_robot: p,
            cov_xy,
            range,
            bearing: p.y.atan2(p.x),
            cov_range_bearing: cov_rb,
            jacobian: j_rb * j_xy * s.jacobian,
        })
    }

    /// The 3×3 pixel covariance the observation assumes: σ²·I.
    pub fn pixel_cov(&self) -> Matrix3<f64> {
        Matrix3::identity() * (self.pixel_sigma * self.pixel_sigma)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use sensorkit_core::numdiff::{jacobians_agree, numerical_jacobian};

    fn rig() -> PlanarStereoRig {
        PlanarStereoRig {
            rig: StereoRig::new(700.0, 320.0, 240.0, 0.3).unwrap(),
            robot_from_camera: Pose2::new(0.2, -0.1, 0.3),
            camera_height: 0.5,
            width: 640,
            height: 480,
            pixel_sigma: 0.5,
            min_disparity: 2.0,
        }
    }

    #[test]
    fn projection_and_observation_are_inverse() {
        let r = rig();
        for p in [Vector3::new(4.0, 1.0, 0.5), Vector3::new(7.0, 1.0, 1.2), Vector3::new(2.0, 0.8, 0.0)] {
            let m = r.project(&p).unwrap();
            let o = r.observe(&m).unwrap();
            assert!((o.point_in_robot - p.xy()).norm() < 1e-12, "{p} -> {}", o.point_in_robot);
            assert!((o.range - p.xy().norm()).abs() < 1e-12);
            assert!((o.bearing - p.y.atan2(p.x)).abs() < 1e-12);
        }
        // Behind the camera, and beyond the far limit f·b/d_min = 105 m.
        assert!(r.project(&Vector3::new(-3.0, 0.0, 0.5)).is_none());
        assert!(r.project(&Vector3::new(120.0, 0.0, 0.5)).is_none());
    }

    #[test]
    fn range_bearing_jacobian_matches_central_differences_and_a_hand_value() {
        let r = rig();
        let m = r.project(&Vector3::new(5.0, 2.0, 0.7)).unwrap();
        let f = |x: &Vector3<f64>| {
            let o = r.observe(&StereoMatch { u_left: x[0], v: x[1], u_right: x[2] }).unwrap();
            Vector2::new(o.range, o.bearing)
        };
        let num = numerical_jacobian(f, &m.as_vector(), 1e-5, &[1]);
        let o = r.observe(&m).unwrap();
        // Central differences with h = 1e-5 px on a range of ~5 m: truncation ~1e-10 relative.
        assert!(jacobians_agree(&o.jacobian, &num, 1e-9, 1e-6), "{}\nvs\n{num}", o.jacobian);
        assert!((o.cov_range_bearing - o.jacobian * r.pixel_cov() * o.jacobian.transpose()).norm() < 1e-15);
        // Hand value: a camera at the robot's origin looking ahead, a point 5 m ahead on the axis
        // (u_L = u_R + 42 = cx): ∂r/∂u_R = ∂Z/∂u_R = f·b/d² = 210/1764, and ∂β/∂u_L = −1/f.
        let ahead = PlanarStereoRig { robot_from_camera: Pose2::identity(), ..r };
        let o = ahead.observe(&StereoMatch { u_left: 320.0, v: 240.0, u_right: 278.0 }).unwrap();
        assert!((o.range - 5.0).abs() < 1e-12);
        assert!((o.jacobian[(0, 2)] - 210.0 / 1764.0).abs() < 1e-15);
        assert!((o.jacobian[(1, 0)] + 1.0 / 700.0).abs() < 1e-15);
    }

    #[test]
    fn simulated_matches_are_consistent_with_the_covariance() {
        // Mean NEES of the planar point over 4000 draws at 6 m: χ²(2)/n has mean 2 and σ = √(4/n)
        // = 0.032; the band ±0.2 also holds the O(σ_d²/d²) ≈ 3e-4 bias of the linearization.
        let r = rig();
        let p = Vector3::new(6.0, 1.0, 0.5);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let exact = r.observe(&r.project(&p).unwrap()).unwrap();
        let info = exact.cov_xy.try_inverse().unwrap();
        let n = 4000;
        let mut nees = 0.0;
        for _ in 0..n {
            let o = r.observe(&r.simulate(&p, &mut rng).unwrap()).unwrap();
            let e = o.point_in_robot - p.xy();
            nees += (e.transpose() * info * e)[0];
        }
        let mean = nees / n as f64;
        assert!((1.8..2.2).contains(&mean), "{mean}");
    }

    #[test]
    fn bad_rigs_are_refused() {
        let r = rig();
        assert!(r.validated().is_ok());
        assert!(PlanarStereoRig { pixel_sigma: -1.0, ..r }.validated().is_err());
        assert!(PlanarStereoRig { min_disparity: 0.0, ..r }.validated().is_err());
        assert!(PlanarStereoRig { width: 0, ..r }.validated().is_err());
        assert!(PlanarStereoRig { camera_height: f64::NAN, ..r }.validated().is_err());
    }
}
