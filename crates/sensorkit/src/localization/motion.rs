//! Motion models of a robot pose: odometry increments composed with ⊕, and velocity commands.
//!
//! ```text
//! odometry:  x_k = x_{k−1} ⊕ u_k,   F = J1⊕(x, u),   Q = J2⊕(x, u) Σ_u J2⊕ᵀ
//! velocity:  d = v Δt, φ = ω Δt,   u = (d cos(φ/2), d sin(φ/2), φ)   (mid-point arc)
//! ```

use crate::error::{ensure_finite, Error, Result};
use crate::filters::MotionModel;
use crate::geometry::Pose2;
use nalgebra::{Matrix3, Matrix3x2, Vector3};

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

/// Noise of velocity commands: standard deviations of the speed and the turn rate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VelocityNoise {
    /// σ of the speed (m/s) (default 0.05).
    pub speed_sigma: f64,
    /// σ of the turn rate (rad/s) (default 0.02).
    pub omega_sigma: f64,
}

impl Default for VelocityNoise {
    fn default() -> Self {
        VelocityNoise { speed_sigma: 0.05, omega_sigma: 0.02 }
    }
}

/// The odometry increment of driving at `speed` and turn rate `omega` for `dt`, with the
/// covariance from `noise` (mid-point arc model, propagated to first order).
///
/// `dt = 0` gives a zero increment with zero covariance (a no-op); `dt < 0` or non-finite
/// values are an error.
pub fn velocity_step(speed: f64, omega: f64, dt: f64, noise: &VelocityNoise) -> Result<OdometryStep> {
    ensure_finite(speed, "speed")?;
    ensure_finite(omega, "turn rate")?;
    if !(dt >= 0.0 && dt.is_finite()) {
        return Err(Error::invalid(format!("time step {dt} must be finite and ≥ 0")));
    }
    let (d, phi) = (speed * dt, omega * dt);
    let (s, c) = (0.5 * phi).sin_cos();
    let delta = Pose2::new(d * c, d * s, phi);
    // ∂u/∂(d, φ), then (d, φ) has covariance diag(σ_v², σ_ω²) Δt².
    let j = Matrix3x2::new(c, -0.5 * d * s, s, 0.5 * d * c, 0.0, 1.0);
    let sig = nalgebra::Matrix2::new((noise.speed_sigma * dt).powi(2), 0.0, 0.0, (noise.omega_sigma * dt).powi(2));
    Ok(OdometryStep { delta, cov: j * sig * j.transpose() })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::numdiff::{jacobians_agree, numerical_jacobian};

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

    #[test]
    fn velocity_steps_follow_the_arc_and_reject_negative_time() {
        let s = velocity_step(1.0, 0.0, 2.0, &VelocityNoise::default()).unwrap();
        assert_eq!(s.delta, Pose2::new(2.0, 0.0, 0.0));
        assert!((s.cov[(0, 0)] - (0.05 * 2.0f64).powi(2)).abs() < 1e-15);
        let z = velocity_step(1.0, 0.5, 0.0, &VelocityNoise::default()).unwrap();
        assert_eq!(z.delta, Pose2::identity());
        assert_eq!(z.cov, Matrix3::zeros());
        assert!(velocity_step(1.0, 0.5, -0.1, &VelocityNoise::default()).is_err());
        assert!(velocity_step(f64::NAN, 0.5, 0.1, &VelocityNoise::default()).is_err());
        // A quarter turn of radius 1: the mid-point chord is √2 long at 45°.
        let q = velocity_step(std::f64::consts::FRAC_PI_2, 1.0, 1.0, &VelocityNoise::default()).unwrap();
        assert!((q.delta.x.hypot(q.delta.y) - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
    }
}
