//! Odometry error models, each named for what it assumes.
//!
//! - [`wheel_variance_proportional_to_distance`] (Siegwart): each wheel's distance error is
//!   independent with variance proportional to the distance it rolled, `σ_L² = k_L |ΔU_L|`,
//!   `σ_R² = k_R |ΔU_R|` (the `odometry_noise` of a `robot` record). The increment's 3×3
//!   covariance is `J Σ_wheels Jᵀ` with `J = ∂increment/∂(ΔU_L, ΔU_R)`
//!   ([`increment_covariance_from_wheels`]). It has rank 2: a differential drive cannot slip
//!   sideways.
//! - [`sigma_proportional_to_distance_1d`] (the course's 1D model): the standard deviation is
//!   proportional to the distance, `σ = 0.1 d`; independent moves add their variances.
//! - [`RotateTranslateRotate`] with [`ThrunAlphas`] (Thrun, Burgard and Fox): the increment is
//!   `(0,0,φ₁) ⊕ (d,0,0) ⊕ (0,0,φ₂)` and the three parts have independent errors with
//!   variances that grow with the squares of the motion. Both linearized
//!   ([`increment_covariance_rtr`]) and sampled ([`sample_increment_rtr`]).
//! - [`ControlNoise`]: white noise on the speed and steering (or turn rate) of each control
//!   sample, for Ackermann and synchro-drive logs.

use super::differential::{increment_jacobian_wrt_wheels, PoseUpdateForm, WheelDistances};
use super::velocity::{ackermann_motion_jacobian, PlanarMotion};
use nalgebra::{Matrix2, Matrix3, Vector3};
use rand::Rng;
use rand_distr::{Distribution, StandardNormal};
use sensorkit_core::angle::angle_diff;
use sensorkit_core::geometry::Pose2;
use sensorkit_core::log::OdometryNoise;

/// `Σ_wheels = diag(k_L |ΔU_L|, k_R |ΔU_R|)`: per-wheel variances proportional to distance.
pub fn wheel_variance_proportional_to_distance(wheels: &WheelDistances, noise: &OdometryNoise) -> Matrix2<f64> {
    Matrix2::new(noise.k_left * wheels.left.abs(), 0.0, 0.0, noise.k_right * wheels.right.abs())
}

/// The increment's covariance `Q = J Σ_wheels Jᵀ` under the per-wheel model.
///
/// ```
/// use sensorkit::log::OdometryNoise;
/// use sensorkit::odometry::{increment_covariance_from_wheels, PoseUpdateForm, WheelDistances};
/// // A straight 1 m step, k = 1e-4 m²/m on both wheels, b = 0.5 m:
/// // var(ΔU) = (σ_L² + σ_R²)/4 = 5e-5, var(Δθ) = (σ_L² + σ_R²)/b² = 8e-4.
/// let w = WheelDistances { left: 1.0, right: 1.0 };
/// let q = increment_covariance_from_wheels(&w, 0.5, PoseUpdateForm::Arc, &OdometryNoise { k_left: 1e-4, k_right: 1e-4 });
/// assert!((q[(0, 0)] - 5e-5).abs() < 1e-18 && (q[(2, 2)] - 8e-4).abs() < 1e-17);
/// ```
pub fn increment_covariance_from_wheels(
    wheels: &WheelDistances,
    wheelbase: f64,
    form: PoseUpdateForm,
    noise: &OdometryNoise,
) -> Matrix3<f64> {
    let j = increment_jacobian_wrt_wheels(wheels, wheelbase, form);
    let s = wheel_variance_proportional_to_distance(wheels, noise);
    j * s * j.transpose()
}

/// The course's 1D model: `σ = fraction · |d|` (the course uses `fraction = 0.1`).
pub fn sigma_proportional_to_distance_1d(distance: f64, fraction: f64) -> f64 {
    fraction * distance.abs()
}

/// 1D dead reckoning under [`sigma_proportional_to_distance_1d`] with independent moves:
/// `x_k = Σ d_i`, `σ_k² = Σ (fraction · d_i)²`. Returns `(x_k, σ_k)` after each move.
///
/// ```
/// use sensorkit::odometry::dead_reckon_1d;
/// // The course: 0.9 m then 0.85 m → 1.75 m with σ = 0.1·√(0.9² + 0.85²) ≈ 0.1238 m.
/// let path = dead_reckon_1d(&[0.9, 0.85], 0.1);
/// assert!((path[0].1 - 0.09).abs() < 1e-15);
/// assert!((path[1].0 - 1.75).abs() < 1e-15 && (path[1].1 - 0.123_794).abs() < 1e-6);
/// ```
pub fn dead_reckon_1d(distances: &[f64], fraction: f64) -> Vec<(f64, f64)> {
    let (mut x, mut var) = (0.0, 0.0);
    distances
        .iter()
        .map(|&d| {
            x += d;
            var += sigma_proportional_to_distance_1d(d, fraction).powi(2);
            (x, var.sqrt())
        })
        .collect()
}

/// Thrun's α₁…α₄ of the rotate-translate-rotate model, in the variance form:
///
/// ```text
/// σ²_φ₁ = α₁ φ₁² + α₂ d²,   σ²_d = α₃ d² + α₄ (φ₁² + φ₂²),   σ²_φ₂ = α₁ φ₂² + α₂ d²
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ThrunAlphas {
    /// Rotation variance per squared rotation (rad²/rad²). Default 0.0025 (σ = 5 % of a turn).
    pub alpha1: f64,
    /// Rotation variance per squared translation (rad²/m²). Default 1e-4 (0.01 rad per m).
    pub alpha2: f64,
    /// Translation variance per squared translation (m²/m²). Default 1e-3 (σ ≈ 3.2 % of d).
    pub alpha3: f64,
    /// Translation variance per squared rotation (m²/rad²). Default 1e-4.
    pub alpha4: f64,
}

impl Default for ThrunAlphas {
    fn default() -> Self {
        ThrunAlphas { alpha1: 0.0025, alpha2: 1e-4, alpha3: 1e-3, alpha4: 1e-4 }
    }
}

/// An increment split into a rotation, a translation along the new heading, and a rotation:
/// `(0,0,φ₁) ⊕ (d,0,0) ⊕ (0,0,φ₂) = [d cos φ₁, d sin φ₁, φ₁ + φ₂]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RotateTranslateRotate {
    /// φ₁ (rad).
    pub rot1: f64,
    /// d (m), negative for a backward move.
    pub trans: f64,
    /// φ₂ (rad).
    pub rot2: f64,
}

impl RotateTranslateRotate {
    /// Splits an increment. A backward move (dx < 0) keeps a negative `d` so that it is not
    /// read as two half turns; a pure rotation has `φ₁ = 0`.
    pub fn from_increment(increment: &Pose2) -> Self {
        let d = increment.x.hypot(increment.y);
        if d < 1e-12 {
            return RotateTranslateRotate { rot1: 0.0, trans: 0.0, rot2: increment.theta };
        }
        let (trans, rot1) = if increment.x >= 0.0 {
            (d, increment.y.atan2(increment.x))
        } else {
            (-d, (-increment.y).atan2(-increment.x))
        };
        RotateTranslateRotate { rot1, trans, rot2: angle_diff(increment.theta, rot1) }
    }

    /// The increment `[d cos φ₁, d sin φ₁, φ₁ + φ₂]`.
    pub fn to_increment(&self) -> Pose2 {
        let (s, c) = self.rot1.sin_cos();
        Pose2::new(self.trans * c, self.trans * s, self.rot1 + self.rot2)
    }

    /// `∂increment/∂(φ₁, d, φ₂) = [[−d sin φ₁, cos φ₁, 0], [d cos φ₁, sin φ₁, 0], [1, 0, 1]]`.
    pub fn jacobian(&self) -> Matrix3<f64> {
        let (s, c) = self.rot1.sin_cos();
        Matrix3::new(-self.trans * s, c, 0.0, self.trans * c, s, 0.0, 1.0, 0.0, 1.0)
    }

    /// The variances of (φ₁, d, φ₂) under Thrun's model.
    pub fn variances(&self, alphas: &ThrunAlphas) -> Vector3<f64> {
        let (r1, t, r2) = (self.rot1 * self.rot1, self.trans * self.trans, self.rot2 * self.rot2);
        Vector3::new(
            alphas.alpha1 * r1 + alphas.alpha2 * t,
            alphas.alpha3 * t + alphas.alpha4 * (r1 + r2),
            alphas.alpha1 * r2 + alphas.alpha2 * t,
        )
    }
}

/// The linearized covariance of an increment under the rotate-translate-rotate model:
/// `Q = J diag(σ²_φ₁, σ²_d, σ²_φ₂) Jᵀ`.
pub fn increment_covariance_rtr(increment: &Pose2, alphas: &ThrunAlphas) -> Matrix3<f64> {
    let rtr = RotateTranslateRotate::from_increment(increment);
    let j = rtr.jacobian();
    j * Matrix3::from_diagonal(&rtr.variances(alphas)) * j.transpose()
}

/// One sample of the true increment given the measured one, under the rotate-translate-rotate
/// model: each part is perturbed by its own Gaussian and the parts are composed exactly.
pub fn sample_increment_rtr<R: Rng + ?Sized>(increment: &Pose2, alphas: &ThrunAlphas, rng: &mut R) -> Pose2 {
    let rtr = RotateTranslateRotate::from_increment(increment);
    let sd = rtr.variances(alphas).map(f64::sqrt);
    let mut n = || -> f64 { StandardNormal.sample(rng) };
    RotateTranslateRotate { rot1: rtr.rot1 + sd[0] * n(), trans: rtr.trans + sd[1] * n(), rot2: rtr.rot2 + sd[2] * n() }
        .to_increment()
}

/// Noise of an odometry increment that grows with the distance driven and the angle turned:
/// `Σ_u = diag(k_d d + ε, k_lat d + ε, k_θd d + k_θ |φ| + ε)` with `d = √(dx² + dy²)`, `φ = dθ`.
///
/// Variances proportional to the distance (not to its square, as in the rotate-translate-rotate
/// α model) make dead reckoning independent of how finely the path is sampled: n steps of d/n
/// give the same covariance as one step of d. This is the default for `odometry` records that
/// carry no `cov`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IncrementNoise {
    /// `k_d`, forward variance per metre (m²/m). Default 0.005.
    pub forward_variance_per_m: f64,
    /// `k_lat`, lateral variance per metre (m²/m). Default 0.001.
    pub lateral_variance_per_m: f64,
    /// `k_θd`, heading variance per metre travelled (rad²/m). Default 0.001.
    pub heading_variance_per_m: f64,
    /// `k_θ`, heading variance per radian turned (rad²/rad). Default 0.005.
    pub heading_variance_per_rad: f64,
    /// `ε`, a small variance added to every component so that a standing robot stays uncertain
    /// (and `Σ_u` positive definite). Default 1e-8.
    pub floor: f64,
}

impl Default for IncrementNoise {
    /// σ ≈ 7 cm forward and 1.8° of heading per 1 m; 4° per full turn.
    fn default() -> Self {
        IncrementNoise {
            forward_variance_per_m: 0.005,
            lateral_variance_per_m: 0.001,
            heading_variance_per_m: 0.001,
            heading_variance_per_rad: 0.005,
            floor: 1e-8,
        }
    }
}

impl IncrementNoise {
    /// `Σ_u` of an increment.
    pub fn covariance(&self, delta: &Pose2) -> Matrix3<f64> {
        let d = delta.x.hypot(delta.y);
        let phi = delta.theta.abs();
        Matrix3::from_diagonal(&nalgebra::Vector3::new(
            self.forward_variance_per_m * d + self.floor,
            self.lateral_variance_per_m * d + self.floor,
            self.heading_variance_per_m * d + self.heading_variance_per_rad * phi + self.floor,
        ))
    }
}

/// White noise on each control sample (Ackermann or synchro drive).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ControlNoise {
    /// σ of the speed (m/s). Default 0.1.
    pub speed_sigma: f64,
    /// σ of the steering angle (rad). Default 0.02 (≈ 1.1°).
    pub steering_sigma: f64,
    /// σ of the turn rate (rad/s), for synchro drive. Default 0.02.
    pub omega_sigma: f64,
}

impl Default for ControlNoise {
    fn default() -> Self {
        ControlNoise { speed_sigma: 0.1, steering_sigma: 0.02, omega_sigma: 0.02 }
    }
}

/// The covariance of an Ackermann step's exact-arc increment:
/// `Q = J_arc J_bicycle diag(σ_v², σ_α²) J_bicycleᵀ J_arcᵀ`.
pub fn increment_covariance_ackermann(
    speed: f64,
    steering: f64,
    wheelbase: f64,
    dt: f64,
    motion: &PlanarMotion,
    noise: &ControlNoise,
) -> Matrix3<f64> {
    let j = motion.increment_jacobian() * ackermann_motion_jacobian(speed, steering, wheelbase, dt);
    let s = Matrix2::new(noise.speed_sigma.powi(2), 0.0, 0.0, noise.steering_sigma.powi(2));
    j * s * j.transpose()
}

/// The covariance of a synchro-drive step's exact-arc increment:
/// `Q = J_arc diag(σ_v² Δt², σ_ω² Δt²) J_arcᵀ`.
pub fn increment_covariance_synchro(dt: f64, motion: &PlanarMotion, noise: &ControlNoise) -> Matrix3<f64> {
    let j = motion.increment_jacobian();
    let s = Matrix2::new((noise.speed_sigma * dt).powi(2), 0.0, 0.0, (noise.omega_sigma * dt).powi(2));
    j * s * j.transpose()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::odometry::increment_from_wheels;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;
    use sensorkit_core::numdiff::{jacobians_agree, numerical_jacobian};

    #[test]
    fn course_one_dimensional_numbers() {
        assert!((sigma_proportional_to_distance_1d(0.9, 0.1) - 0.09).abs() < 1e-15);
        let path = dead_reckon_1d(&[0.9, 0.85], 0.1);
        assert!((path[1].0 - 1.75).abs() < 1e-15);
        // 0.1·√1.5325 = 0.12379418...; the course rounds it to 0.12.
        assert!((path[1].1 - 0.123_794_184_5).abs() < 1e-9, "{}", path[1].1);
        // Its 95 % interval: ±2σ = ±0.18 m after the first move.
        assert!((2.0 * path[0].1 - 0.18).abs() < 1e-15);
    }

    #[test]
    fn per_wheel_covariance_matches_monte_carlo_of_the_wheels() {
        let seed = 7;
        println!("seed {seed}");
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let (w, b, noise) =
            (WheelDistances { left: 0.3, right: 0.36 }, 0.4, OdometryNoise { k_left: 1e-3, k_right: 2e-3 });
        let q = increment_covariance_from_wheels(&w, b, PoseUpdateForm::Arc, &noise);
        let mean = increment_from_wheels(&w, b, PoseUpdateForm::Arc).to_vector();
        let n = 200_000;
        let mut mc = Matrix3::zeros();
        for _ in 0..n {
            let l: f64 = StandardNormal.sample(&mut rng);
            let r: f64 = StandardNormal.sample(&mut rng);
            let s = WheelDistances {
                left: w.left + (noise.k_left * w.left).sqrt() * l,
                right: w.right + (noise.k_right * w.right).sqrt() * r,
            };
            let d = increment_from_wheels(&s, b, PoseUpdateForm::Arc).to_vector() - mean;
            mc += d * d.transpose();
        }
        mc /= n as f64;
        let rel = (mc - q).norm() / q.norm();
        // Sampling error ~√(2/n) ≈ 0.3 %; linearization error ~σθ² ≈ 0.04 %.
        assert!(rel < 0.015, "relative error {rel}");
        // Rank 2: no sideways slip, so the determinant vanishes.
        assert!(q.determinant().abs() < 1e-20);
    }

    #[test]
    fn rtr_round_trip_and_jacobian() {
        for inc in [
            Pose2::new(1.0, 0.2, 0.3),
            Pose2::new(-0.5, 0.1, -0.2),
            Pose2::new(0.0, 0.0, 1.0),
            Pose2::new(0.3, -0.3, 3.0),
        ] {
            let rtr = RotateTranslateRotate::from_increment(&inc);
            let back = rtr.to_increment();
            assert!((back.to_vector() - inc.to_vector()).norm() < 1e-14, "{inc:?} {back:?}");
            let f = |v: &Vector3<f64>| {
                RotateTranslateRotate { rot1: v[0], trans: v[1], rot2: v[2] }.to_increment().to_vector()
            };
            let numeric = numerical_jacobian(f, &Vector3::new(rtr.rot1, rtr.trans, rtr.rot2), 1e-6, &[2]);
            // Central differences: truncation ~h² ≈ 1e-12.
            assert!(jacobians_agree(&rtr.jacobian(), &numeric, 1e-9, 1e-7));
        }
        // Backward motion is a negative translation, not two half turns.
        let back = RotateTranslateRotate::from_increment(&Pose2::new(-1.0, 0.0, 0.0));
        assert_eq!((back.rot1, back.trans, back.rot2), (0.0, -1.0, 0.0));
        // Hand value: straight 2 m, α₃ = 1e-3 → var(x) = 4e-3, var(y) = d²·var(φ₁) = 4·4e-4.
        let q = increment_covariance_rtr(&Pose2::new(2.0, 0.0, 0.0), &ThrunAlphas::default());
        assert!(
            (q[(0, 0)] - 4e-3).abs() < 1e-15 && (q[(1, 1)] - 1.6e-3).abs() < 1e-15 && (q[(2, 2)] - 8e-4).abs() < 1e-15
        );
    }

    #[test]
    fn rtr_samples_match_the_linearized_covariance_for_small_noise() {
        let seed = 11;
        println!("seed {seed}");
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let inc = Pose2::new(0.5, 0.05, 0.1);
        let alphas = ThrunAlphas { alpha1: 0.001, alpha2: 1e-5, alpha3: 1e-3, alpha4: 1e-5 };
        let q = increment_covariance_rtr(&inc, &alphas);
        let n = 200_000;
        let mut mc = Matrix3::zeros();
        for _ in 0..n {
            let s = sample_increment_rtr(&inc, &alphas, &mut rng);
            let d = Vector3::new(s.x - inc.x, s.y - inc.y, angle_diff(s.theta, inc.theta));
            mc += d * d.transpose();
        }
        mc /= n as f64;
        let rel = (mc - q).norm() / q.norm();
        // Sampling ~0.3 %, linearization ~σ_φ² ≈ 1e-4.
        assert!(rel < 0.015, "relative error {rel}");
    }

    #[test]
    fn control_covariances_are_symmetric_and_grow_with_noise() {
        use super::super::velocity::{ackermann_motion, synchro_motion};
        let m = ackermann_motion(3.0, 0.1, 2.83, 0.025);
        let q = increment_covariance_ackermann(3.0, 0.1, 2.83, 0.025, &m, &ControlNoise::default());
        assert!((q - q.transpose()).norm() < 1e-20 && q[(0, 0)] > 0.0);
        // var(ΔU) ≈ (σ_v Δt)² = (0.1·0.025)².
        assert!((q[(0, 0)] / (0.0025f64).powi(2) - 1.0).abs() < 1e-3);
        let s = synchro_motion(1.0, 0.5, 0.1);
        let qs = increment_covariance_synchro(0.1, &s, &ControlNoise::default());
        assert!((qs[(2, 2)] - (0.02f64 * 0.1).powi(2)).abs() < 1e-18);
    }
}
