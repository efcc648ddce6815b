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
        Ok(self.compose_unchecked(b))
    }

    /// [`UncertainPose2::compose`] without the finiteness checks, for hot loops over data that
    /// was validated on entry.
    pub fn compose_unchecked(&self, b: &UncertainPose2) -> UncertainPose2 {
        let j = self.mean.compose_jacobians(&b.mean);
        UncertainPose2 {
            mean: self.mean.compose(&b.mean),
            cov: symmetrize(&(j.wrt_a * self.cov * j.wrt_a.transpose() + j.wrt_b * b.cov * j.wrt_b.transpose())),
        }
    }

    /// `⊖a`, with `P = J⊖ P J⊖ᵀ`.
    pub fn inverse(&self) -> Result<UncertainPose2> {
        self.mean.checked("a")?;
        let j = self.mean.inverse_jacobian();
        Ok(UncertainPose2 { mean: self.mean.inverse(), cov: symmetrize(&(j * self.cov * j.transpose())) })
    }

    /// `⊖a ⊕ b` for independent `a` (self) and `b`.
    pub fn between(&self, b: &UncertainPose2) -> Result<UncertainPose2> {
        self.mean.checked("a")?;
        b.mean.checked("b")?;
        let j = self.mean.between_jacobians(&b.mean);
        Ok(UncertainPose2 {
            mean: self.mean.between(&b.mean),
            cov: symmetrize(&(j.wrt_a * self.cov * j.wrt_a.transpose() + j.wrt_b * b.cov * j.wrt_b.transpose())),
        })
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
}
