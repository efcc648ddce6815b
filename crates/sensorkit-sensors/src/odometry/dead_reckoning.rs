//! Dead reckoning: compounding odometry increments with their covariance.
//!
//! ```text
//! x_k = x_{k−1} ⊕ u_k
//! P_k = J1⊕ P_{k−1} J1⊕ᵀ + J2⊕ Q_k J2⊕ᵀ
//! ```
//!
//! The covariance grows without bound: nothing but an external observation can shrink it.
//! [`dead_reckon`] takes increments that already carry their covariance;
//! [`crate::odometry::dead_reckon_log`] builds them from the records of a log.

use super::differential::{increment_with_jacobian_wrt_motion, PoseUpdateForm, WheelDistances};
use nalgebra::Matrix3;
use sensorkit_core::error::{ensure_finite, Result};
use sensorkit_core::log::OdometryNoise;
use sensorkit_core::trajectory::{Trajectory, TrajectoryPoint};
use sensorkit_core::uncertainty::covariance::validate_covariance;
use sensorkit_core::uncertainty::UncertainPose2;

/// One odometry increment `prev_from_next` with its covariance, at the time it ends.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TimedIncrement {
    /// Time at the end of the increment (s).
    pub t: f64,
    /// The increment and its covariance Q.
    pub increment: UncertainPose2,
}

/// Compounds increments from `start` at time `t0`: one trajectory point at `t0` and one after
/// each increment.
///
/// Increments must be finite with valid covariances and non-decreasing times; they are checked
/// once here, and the loop then uses [`UncertainPose2::compose_unchecked`].
///
/// ```
/// use sensorkit::geometry::Pose2;
/// use sensorkit::odometry::{dead_reckon, TimedIncrement};
/// use sensorkit::uncertainty::UncertainPose2;
/// use nalgebra::Matrix3;
/// let step = UncertainPose2::new(Pose2::new(1.0, 0.0, 0.0), Matrix3::from_diagonal_element(1e-4))?;
/// let steps: Vec<_> = (1..=4).map(|k| TimedIncrement { t: k as f64, increment: step }).collect();
/// let traj = dead_reckon(&UncertainPose2::certain(Pose2::identity()), 0.0, &steps)?;
/// assert_eq!(traj.len(), 5);
/// assert!((traj.points[4].pose.x - 4.0).abs() < 1e-15);
/// # Ok::<(), sensorkit::Error>(())
/// ```
pub fn dead_reckon(start: &UncertainPose2, t0: f64, increments: &[TimedIncrement]) -> Result<Trajectory> {
    let start = UncertainPose2::new(start.mean, start.cov)?;
    ensure_finite(t0, "start time")?;
    for (i, inc) in increments.iter().enumerate() {
        inc.increment.mean.checked(&format!("increment {i}"))?;
        validate_covariance(&inc.increment.cov, &format!("increment {i}"))?;
        ensure_finite(inc.t, "increment time")?;
    }
    let mut points = Vec::with_capacity(increments.len() + 1);
    points.push(TrajectoryPoint { t: t0, pose: start.mean, cov: Some(start.cov) });
    let mut pose = start;
    for inc in increments {
        pose = pose.compose_unchecked(&inc.increment);
        points.push(TrajectoryPoint { t: inc.t, pose: pose.mean, cov: Some(pose.cov) });
    }
    Trajectory::new(points)
}

/// One dead-reckoning step from wheel distances under the per-wheel noise model: the
/// increment, its covariance `Q = Jw Σ_wheels Jwᵀ`, and `pose ⊕ increment` with
/// `P = J1 P J1ᵀ + J2 Q J2ᵀ`. No checks: for hot loops over validated data. The products are
/// expanded by hand (one `sin_cos` for the increment, one for the pose); a test checks it
/// against the dense form.
pub fn wheel_odometry_step(
    pose: &UncertainPose2,
    wheels: &WheelDistances,
    wheelbase: f64,
    form: PoseUpdateForm,
    noise: &OdometryNoise,
) -> UncertainPose2 {
    let (mean, ju) = increment_with_jacobian_wrt_motion(wheels.forward(), wheels.rotation(wheelbase), form);
    // Q = σ_L² j_L j_Lᵀ + σ_R² j_R j_Rᵀ with the columns of Jw = J_u [[1/2, 1/2], [−1/b, 1/b]]
    // (the third row of J_u is [0, 1], so the third entries are ∓1/b).
    let inv_b = 1.0 / wheelbase;
    let (a0, a1) = (0.5 * ju[(0, 0)], inv_b * ju[(0, 1)]);
    let (b0, b1) = (0.5 * ju[(1, 0)], inv_b * ju[(1, 1)]);
    let (l0, l1, l2) = (a0 - a1, b0 - b1, -inv_b);
    let (r0, r1, r2) = (a0 + a1, b0 + b1, inv_b);
    let (sl, sr) = (noise.k_left * wheels.left.abs(), noise.k_right * wheels.right.abs());
    let q00 = sl * l0 * l0 + sr * r0 * r0;
    let q01 = sl * l0 * l1 + sr * r0 * r1;
    let q02 = sl * l0 * l2 + sr * r0 * r2;
    let q11 = sl * l1 * l1 + sr * r1 * r1;
    let q12 = sl * l1 * l2 + sr * r1 * r2;
    let q22 = sl * l2 * l2 + sr * r2 * r2;
    #[rustfmt::skip]
    let cov = Matrix3::new(
        q00, q01, q02,
        q01, q11, q12,
        q02, q12, q22,
    );
    pose.compose_unchecked(&UncertainPose2 { mean, cov })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::odometry::{increment_covariance_from_wheels, increment_from_wheels};
    use sensorkit_core::geometry::Pose2;

    #[test]
    fn fused_wheel_step_matches_the_dense_products() {
        let noise = OdometryNoise { k_left: 1e-3, k_right: 3e-3 };
        let pose = UncertainPose2 {
            mean: Pose2::new(1.0, -2.0, 2.5),
            cov: Matrix3::new(1e-2, 1e-3, 2e-3, 1e-3, 2e-2, -1e-3, 2e-3, -1e-3, 5e-3),
        };
        for form in [PoseUpdateForm::Slide, PoseUpdateForm::Midpoint, PoseUpdateForm::Arc] {
            for w in [WheelDistances { left: 0.1, right: 0.13 }, WheelDistances { left: -0.2, right: 0.05 }] {
                let fused = wheel_odometry_step(&pose, &w, 0.45, form, &noise);
                let inc = UncertainPose2 {
                    mean: increment_from_wheels(&w, 0.45, form),
                    cov: increment_covariance_from_wheels(&w, 0.45, form, &noise),
                };
                let dense = pose.compose_unchecked(&inc);
                assert!((fused.mean.to_vector() - dense.mean.to_vector()).norm() < 1e-15);
                assert!((fused.cov - dense.cov).norm() < 1e-16, "{}", fused.cov - dense.cov);
            }
        }
    }
}
