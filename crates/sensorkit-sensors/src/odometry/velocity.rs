//! Vehicles driven by a speed and a turn: Ackermann (bicycle) and synchro drive.
//!
//! Both give, over a time step `Δt` with constant inputs, a forward distance ΔU and a heading
//! change Δθ of the reference point. The increment is then the exact arc
//! ([`crate::odometry::increment_from_motion`] with [`PoseUpdateForm::Arc`]), so the same
//! composition and covariance machinery as for wheel encoders applies.
//!
//! ```text
//! Ackermann / bicycle (reference point at the centre of the rear axle, wheelbase L):
//!     ΔU = v Δt,   Δθ = v Δt tan(α) / L
//! Synchro drive (v and ω given directly):
//!     ΔU = v Δt,   Δθ = ω Δt
//! ```

use super::differential::{increment_from_motion, increment_jacobian_wrt_motion, PoseUpdateForm};
use nalgebra::{Matrix2, Matrix3x2};
use sensorkit_core::geometry::Pose2;

/// A planar motion over one step: forward distance and heading change.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PlanarMotion {
    /// ΔU (m).
    pub forward: f64,
    /// Δθ (rad).
    pub rotation: f64,
}

impl PlanarMotion {
    /// The exact-arc increment `prev_from_next` of this motion.
    pub fn increment(&self) -> Pose2 {
        increment_from_motion(self.forward, self.rotation, PoseUpdateForm::Arc)
    }

    /// ∂increment/∂(ΔU, Δθ) of the exact arc.
    pub fn increment_jacobian(&self) -> Matrix3x2<f64> {
        increment_jacobian_wrt_motion(self.forward, self.rotation, PoseUpdateForm::Arc)
    }
}

/// The bicycle model: speed `v` of the rear-axle centre, steering angle `α` of the front
/// wheel, wheelbase `L`, over `dt`.
///
/// ```
/// use sensorkit::odometry::ackermann_motion;
/// // 45° steering on a 2 m wheelbase turns on a 2 m radius: π m of travel is a quarter turn.
/// let m = ackermann_motion(std::f64::consts::PI, std::f64::consts::FRAC_PI_4, 2.0, 1.0);
/// assert!((m.rotation - std::f64::consts::FRAC_PI_2).abs() < 1e-15);
/// ```
pub fn ackermann_motion(speed: f64, steering: f64, wheelbase: f64, dt: f64) -> PlanarMotion {
    let forward = speed * dt;
    PlanarMotion { forward, rotation: forward * steering.tan() / wheelbase }
}

/// `∂(ΔU, Δθ)/∂(v, α) = [[Δt, 0], [Δt tan α / L, v Δt / (L cos² α)]]`.
pub fn ackermann_motion_jacobian(speed: f64, steering: f64, wheelbase: f64, dt: f64) -> Matrix2<f64> {
    let c = steering.cos();
    Matrix2::new(dt, 0.0, dt * steering.tan() / wheelbase, speed * dt / (wheelbase * c * c))
}

/// The speed of the rear-axle centre from the speed `v_e` measured by an encoder on a rear
/// wheel at lateral offset `H` from the centre (Guivant and Nebot's Victoria Park vehicle):
///
/// ```text
/// v_c = v_e / (1 − (H / L) tan α)
/// ```
///
/// It is `None` when the steering makes the denominator vanish or change sign (the encoder
/// wheel would stand still or run backwards while the centre moves forward).
pub fn rear_axle_speed_from_wheel_encoder(
    encoder_speed: f64,
    steering: f64,
    wheelbase: f64,
    encoder_offset: f64,
) -> Option<f64> {
    let denominator = 1.0 - encoder_offset / wheelbase * steering.tan();
    (denominator > 1e-6).then(|| encoder_speed / denominator)
}

/// Synchro drive: speed `v` and turn rate `ω` over `dt`.
pub fn synchro_motion(speed: f64, omega: f64, dt: f64) -> PlanarMotion {
    PlanarMotion { forward: speed * dt, rotation: omega * dt }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector2;
    use sensorkit_core::numdiff::{jacobians_agree, numerical_jacobian};

    #[test]
    fn bicycle_on_a_circle_closes_it() {
        // L = 2.83 m, α = 0.2 rad: radius L / tan α = 14.0 m. 100 steps of the circumference.
        let (l, a) = (2.83, 0.2);
        let radius = l / f64::tan(a);
        let v = 2.0 * std::f64::consts::PI * radius / 100.0;
        let mut p = Pose2::identity();
        for _ in 0..100 {
            p = p.compose(&ackermann_motion(v, a, l, 1.0).increment());
        }
        // 100 exact arcs: back at the start up to round-off of ~100 compositions.
        assert!(p.translation().norm() < 1e-11 && p.theta.abs() < 1e-12, "{p:?}");
    }

    #[test]
    fn ackermann_jacobian_matches_numerical_one() {
        for (v, a) in [(3.0, 0.2), (1.0, -0.5), (0.0, 0.1), (2.0, 0.0)] {
            let f = |x: &Vector2<f64>| {
                let m = ackermann_motion(x[0], x[1], 2.83, 0.025);
                Vector2::new(m.forward, m.rotation)
            };
            let numeric = numerical_jacobian(f, &Vector2::new(v, a), 1e-6, &[]);
            // Central differences: truncation ~h² ≈ 1e-12 times the third derivatives.
            assert!(jacobians_agree(&ackermann_motion_jacobian(v, a, 2.83, 0.025), &numeric, 1e-10, 1e-7));
        }
        // Hand value: straight ahead, ∂Δθ/∂α = v Δt / L.
        let j = ackermann_motion_jacobian(2.0, 0.0, 4.0, 0.5);
        assert_eq!(j, Matrix2::new(0.5, 0.0, 0.0, 0.25));
    }

    #[test]
    fn encoder_offset_speeds_up_the_centre_in_left_turns() {
        // Left turn (α > 0) with the encoder on the left rear wheel (inside of the turn).
        let v = rear_axle_speed_from_wheel_encoder(2.0, 0.1, 2.83, 0.76).unwrap();
        let expected = 2.0 / (1.0 - 0.76 / 2.83 * 0.1f64.tan());
        assert!((v - expected).abs() < 1e-15 && v > 2.0);
        assert_eq!(rear_axle_speed_from_wheel_encoder(2.0, 0.0, 2.83, 0.76), Some(2.0));
        assert!(rear_axle_speed_from_wheel_encoder(2.0, 1.5, 2.83, 0.76).is_none());
        let s = synchro_motion(0.5, -0.2, 2.0);
        assert_eq!((s.forward, s.rotation), (1.0, -0.4));
    }
}
