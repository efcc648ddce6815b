//! Uncertain 2D poses: a mean and a 3×3 covariance, propagated to first order through ⊕ and ⊖.

use super::covariance::{symmetrize, validate_covariance};
use super::Gaussian;
use crate::error::Result;
use crate::geometry::Pose2;
use nalgebra::Matrix3;

/// A pose with its covariance over (x, y, θ).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UncertainPose2 {
    /// The mean pose.
    pub mean: Pose2,
    /// Covariance over (x, y, θ).
    pub cov: Matrix3<f64>,
}

impl UncertainPose2 {
    /// An uncertain pose; the pose must be finite and the covariance finite, symmetric and
    /// positive semidefinite.
    pub fn new(mean: Pose2, cov: Matrix3<f64>) -> Result<Self> {
        Ok(UncertainPose2 { mean: mean.checked("mean")?, cov: validate_covariance(&cov, "pose covariance")? })
    }

    /// A perfectly known pose.
    pub fn certain(mean: Pose2) -> Self {
        UncertainPose2 { mean, cov: Matrix3::zeros() }
    }

    /// `a ⊕ b` for independent `a` (self) and `b`:
    ///
    /// ```text
    /// P = J1⊕ P_a J1⊕ᵀ + J2⊕ P_b J2⊕ᵀ
    /// ```
    pub fn compose(&self, b: &UncertainPose2) -> Result<UncertainPose2> {
        self.mean.checked("a")?;
        b.mean.checked("b")?;
        self.compose_unchecked(b).finite("a ⊕ b")
    }

    /// `Ok(self)` when the mean and the covariance are finite; an overflow (e.g. of poses near
    /// 1e308) is an error, never a result with infinities in it.
    fn finite(self, what: &str) -> Result<UncertainPose2> {
        self.mean.checked(what)?;
        if self.cov.iter().all(|v| v.is_finite()) {
            Ok(self)
        } else {
            Err(crate::error::Error::invalid(format!("the covariance of {what} overflows")))
        }
    }

    /// [`UncertainPose2::compose`] without the finiteness checks, for hot loops over data that
    /// was validated on entry.
    ///
    /// The products are expanded by hand using the structure of the Jacobians
    /// (`J1⊕ = I + [a, b, 0]ᵀ e₃ᵀ` and `J2⊕ = diag(R(φ₁), 1)`), which is about 30 flops instead
    /// of four dense 3×3 products; a test checks it against the dense form.
    pub fn compose_unchecked(&self, b: &UncertainPose2) -> UncertainPose2 {
        let (s, c) = self.mean.theta.sin_cos();
        let (x2, y2) = (b.mean.x, b.mean.y);
        // Column 3 of J1⊕: (−x₂ sin φ₁ − y₂ cos φ₁, x₂ cos φ₁ − y₂ sin φ₁).
        let (ja, jb) = (-x2 * s - y2 * c, x2 * c - y2 * s);
        let p = &self.cov;
        let (p00, p01, p02, p11, p12, p22) = (p[(0, 0)], p[(0, 1)], p[(0, 2)], p[(1, 1)], p[(1, 2)], p[(2, 2)]);
        // J1 P J1ᵀ.
        let a02 = p02 + ja * p22;
        let a12 = p12 + jb * p22;
        let m00 = p00 + ja * (p02 + a02);
        let m01 = p01 + ja * p12 + jb * a02;
        let m11 = p11 + jb * (p12 + a12);
        // J2 Q J2ᵀ: R Q_xy Rᵀ, R Q_xθ, Q_θθ.
        let q = &b.cov;
        let (q00, q01, q02, q11, q12, q22) = (q[(0, 0)], q[(0, 1)], q[(0, 2)], q[(1, 1)], q[(1, 2)], q[(2, 2)]);
        let (r00, r01) = (c * q00 - s * q01, c * q01 - s * q11); // row 0 of R Q_xy
        let (r10, r11) = (s * q00 + c * q01, s * q01 + c * q11); // row 1 of R Q_xy
        let n00 = r00 * c - r01 * s;
        let n01 = r00 * s + r01 * c;
        let n11 = r10 * s + r11 * c;
        let n02 = c * q02 - s * q12;
        let n12 = s * q02 + c * q12;
        let (c00, c01, c02, c11, c12, c22) = (m00 + n00, m01 + n01, a02 + n02, m11 + n11, a12 + n12, p22 + q22);
        #[rustfmt::skip]
        let cov = Matrix3::new(
            c00, c01, c02,
            c01, c11, c12,
            c02, c12, c22,
        );
        // The mean a ⊕ b, reusing sin φ₁ and cos φ₁.
        let a = &self.mean;
        let mean = Pose2::new(a.x + x2 * c - y2 * s, a.y + x2 * s + y2 * c, a.theta + b.mean.theta);
        UncertainPose2 { mean, cov }
    }

    /// `⊖a`, with `P = J⊖ P J⊖ᵀ`.
    pub fn inverse(&self) -> Result<UncertainPose2> {
        self.mean.checked("a")?;
        let j = self.mean.inverse_jacobian();
        UncertainPose2 { mean: self.mean.inverse(), cov: symmetrize(&(j * self.cov * j.transpose())) }.finite("⊖a")
    }

    /// `⊖a ⊕ b` for independent `a` (self) and `b`.
    pub fn between(&self, b: &UncertainPose2) -> Result<UncertainPose2> {
        self.mean.checked("a")?;
        b.mean.checked("b")?;
        let j = self.mean.between_jacobians(&b.mean);
        UncertainPose2 {
            mean: self.mean.between(&b.mean),
            cov: symmetrize(&(j.wrt_a * self.cov * j.wrt_a.transpose() + j.wrt_b * b.cov * j.wrt_b.transpose())),
        }
        .finite("⊖a ⊕ b")
    }

    /// As a Gaussian over (x, y, θ).
    pub fn to_gaussian(&self) -> Gaussian<3> {
        Gaussian { mean: self.mean.to_vector(), cov: self.cov }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::angle::angle_diff;
    use nalgebra::Vector3;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    /// Relative Frobenius distance between a Monte Carlo covariance and the linearized one.
    fn monte_carlo_compose(a: &UncertainPose2, b: &UncertainPose2, n: usize, seed: u64) -> Matrix3<f64> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let (ga, gb) = (a.to_gaussian(), b.to_gaussian());
        let mean = a.mean.compose(&b.mean);
        let mut cov = Matrix3::zeros();
        for _ in 0..n {
            let c = Pose2::from_vector(&ga.sample(&mut rng)).compose(&Pose2::from_vector(&gb.sample(&mut rng)));
            let d = Vector3::new(c.x - mean.x, c.y - mean.y, angle_diff(c.theta, mean.theta));
            cov += d * d.transpose();
        }
        cov / n as f64
    }

    #[test]
    fn composed_covariance_matches_a_million_samples() {
        let seed = 20261213;
        let deg = std::f64::consts::PI / 180.0;
        let a = UncertainPose2::new(
            Pose2::new(2.0, 1.0, 0.6),
            Matrix3::new(0.01, 0.002, 0.0, 0.002, 0.02, 0.0005, 0.0, 0.0005, (0.5 * deg).powi(2)),
        )
        .unwrap();
        let b = UncertainPose2::new(
            Pose2::new(1.5, -0.5, -0.3),
            Matrix3::from_diagonal(&Vector3::new(0.004, 0.003, (0.4 * deg).powi(2))),
        )
        .unwrap();
        let lin = a.compose(&b).unwrap().cov;
        let mc = monte_carlo_compose(&a, &b, 1_000_000, seed);
        let rel = (mc - lin).norm() / lin.norm();
        println!("seed {seed}: relative Frobenius error {rel:.5}");
        // Sampling error of a covariance from 10⁶ samples is ~√(2/10⁶) ≈ 0.14%; the
        // linearization error at σθ ≤ 0.5° is ~σθ² ≈ 1e-4. 1% is the issue's bound.
        assert!(rel < 0.01, "relative error {rel}");
    }

    #[test]
    fn expanded_compose_equals_the_dense_jacobian_products() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        for _ in 0..1000 {
            let mut random_cov = || {
                let l = Matrix3::from_fn(|_, _| rand::Rng::random_range(&mut rng, -1.0..1.0));
                l * l.transpose()
            };
            let (pa, pb) = (random_cov(), random_cov());
            let a = UncertainPose2 { mean: Pose2::new(3.0, -2.0, 2.9), cov: pa };
            let b = UncertainPose2 { mean: Pose2::new(-1.5, 4.0, -0.7), cov: pb };
            let j = a.mean.compose_jacobians(&b.mean);
            let dense = j.wrt_a * pa * j.wrt_a.transpose() + j.wrt_b * pb * j.wrt_b.transpose();
            let fast = a.compose_unchecked(&b).cov;
            assert_eq!(a.compose_unchecked(&b).mean, a.mean.compose(&b.mean));
            // Same arithmetic reordered: round-off is ~1e-15 of the entries (which are O(10)).
            assert!((fast - dense).abs().max() < 1e-12, "{fast}\n{dense}");
        }
    }

    #[test]
    fn inverse_and_between_propagate_through_their_jacobians() {
        let a = UncertainPose2::new(Pose2::new(1.0, 2.0, 0.3), Matrix3::from_diagonal(&Vector3::new(0.1, 0.2, 0.01)))
            .unwrap();
        let inv = a.inverse().unwrap();
        let j = a.mean.inverse_jacobian();
        assert!((inv.cov - j * a.cov * j.transpose()).norm() < 1e-15);
        // Inverting twice gives the same covariance back (J⊖(⊖a) J⊖(a) = I).
        assert!((inv.inverse().unwrap().cov - a.cov).norm() < 1e-12);
        let between = a.between(&a).unwrap();
        assert!(between.mean.to_vector().norm() < 1e-15);
    }

    #[test]
    fn bad_poses_and_covariances_are_errors() {
        let nan = Pose2 { x: f64::NAN, y: 0.0, theta: 0.0 };
        assert!(UncertainPose2::new(nan, Matrix3::zeros()).is_err());
        assert!(
            UncertainPose2::new(Pose2::identity(), Matrix3::new(1.0, 0.0, 0.0, 0.3, 1.0, 0.0, 0.0, 0.0, 1.0)).is_err()
        );
        assert!(UncertainPose2::new(Pose2::identity(), -Matrix3::identity()).is_err());
        assert!(UncertainPose2::certain(nan).compose(&UncertainPose2::certain(Pose2::identity())).is_err());
    }

    #[test]
    fn results_that_overflow_are_errors_not_infinities() {
        let huge = UncertainPose2::certain(Pose2::new(1e308, 1e308, 0.0));
        let far = UncertainPose2::certain(Pose2::new(1e308, 0.0, 0.0));
        assert!(huge.compose(&far).is_err());
        assert!(huge.between(&UncertainPose2::certain(Pose2::new(-1e308, 0.0, 0.0))).is_err());
        let wide = UncertainPose2::new(Pose2::identity(), Matrix3::identity() * 1e308).unwrap();
        let turn = UncertainPose2::new(Pose2::new(1e10, 0.0, 0.5), Matrix3::identity() * 1e308).unwrap();
        assert!(wide.compose(&turn).is_err());
        assert!(UncertainPose2::certain(Pose2::new(1.0, 2.0, 0.3)).compose(&far).is_ok());
    }
}
