//! The motion model of a robot pose: odometry increments composed with ⊕.
//!
//! ```text
//! x_k = x_{k−1} ⊕ u_k,   F = J1⊕(x, u),   Q = J2⊕(x, u) Σ_u J2⊕ᵀ
//! ```
//!
//! The increments `u` with `Σ_u` come from the motion front-end
//! (`sensorkit_sensors::odometry::MotionFrontEnd`), for encoders, odometry and controls alike.

use crate::filters::MotionModel;
use nalgebra::{Matrix3, Vector3};
use sensorkit_core::geometry::Pose2;

/// One odometry increment `u` (in the previous robot frame) with its covariance `Σ_u`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OdometryStep {
    /// The increment `robot_{k−1}_from_robot_k`.
    pub delta: Pose2,
    /// Its covariance over `(dx, dy, dθ)`.
    pub cov: Matrix3<f64>,
}

/// The odometry motion model `x ⊕ u` of the course.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct OdometryMotion;

impl MotionModel<3> for OdometryMotion {
    type Input = OdometryStep;
    #[inline]
    fn predict(&self, x: &Vector3<f64>, u: &OdometryStep) -> Vector3<f64> {
        Pose2::from_vector(x).compose(&u.delta).to_vector()
    }
    #[inline]
    fn jacobian(&self, x: &Vector3<f64>, u: &OdometryStep) -> Matrix3<f64> {
        Pose2::from_vector(x).compose_jacobians(&u.delta).wrt_a
    }
    #[inline]
    fn noise(&self, x: &Vector3<f64>, u: &OdometryStep) -> Matrix3<f64> {
        let j2 = Pose2::from_vector(x).compose_jacobians(&u.delta).wrt_b;
        j2 * u.cov * j2.transpose()
    }
    fn state_angles(&self) -> &[usize] {
        &[2]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use sensorkit_core::numdiff::{jacobians_agree, numerical_jacobian};

    #[test]
    fn odometry_jacobian_matches_central_differences() {
        let u = OdometryStep { delta: Pose2::new(0.3, -0.1, 0.2), cov: Matrix3::identity() * 1e-3 };
        for x in [Vector3::new(1.0, 2.0, 3.1), Vector3::new(-1.0, 0.5, -std::f64::consts::PI)] {
            let num = numerical_jacobian(|v| OdometryMotion.predict(v, &u), &x, 1e-6, &[2]);
            assert!(jacobians_agree(&OdometryMotion.jacobian(&x, &u), &num, 1e-6, 1e-6));
        }
        // Hand value: facing +y, a 1 m step: ∂x'/∂θ = −dx sin θ − dy cos θ = −1.
        let u = OdometryStep { delta: Pose2::new(1.0, 0.0, 0.0), cov: Matrix3::zeros() };
        let f = OdometryMotion.jacobian(&Vector3::new(0.0, 0.0, std::f64::consts::FRAC_PI_2), &u);
        assert!((f[(0, 2)] + 1.0).abs() < 1e-15);
    }
}
