//! 2D poses and the compounding operators ⊕ and ⊖.
//!
//! Jacobians follow the course's Euclidean (x, y, θ) convention, as in Smith, Self and
//! Cheeseman and in MRPT: each is the plain partial derivative of the operator's output
//! (x, y, θ) with respect to its input (x, y, θ). This is **not** the Lie-algebra (tangent
//! space) perturbation of GTSAM or Sophus.

use crate::angle::{angle_diff, wrap_angle};
use crate::error::{Error, Result};
use nalgebra::{Matrix2, Matrix2x3, Matrix3, Vector2, Vector3};

use super::Point2;

/// A rigid 2D transform `a_from_b`: the pose of frame b in frame a.
///
/// `theta` is kept wrapped to (−π, π] by every operation.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Pose2 {
    /// x of b's origin in a (m).
    pub x: f64,
    /// y of b's origin in a (m).
    pub y: f64,
    /// Heading of b in a (rad), in (−π, π].
    pub theta: f64,
}

/// The Jacobians of a binary pose operation `c = f(a, b)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ComposeJacobians {
    /// ∂c/∂a.
    pub wrt_a: Matrix3<f64>,
    /// ∂c/∂b.
    pub wrt_b: Matrix3<f64>,
}

/// The Jacobians of transforming a point `q = f(pose, p)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointTransformJacobians {
    /// ∂q/∂(x, y, θ).
    pub wrt_pose: Matrix2x3<f64>,
    /// ∂q/∂p.
    pub wrt_point: Matrix2<f64>,
}

impl Pose2 {
    /// A pose; `theta` is wrapped to (−π, π].
    pub fn new(x: f64, y: f64, theta: f64) -> Self {
        Pose2 { x, y, theta: wrap_angle(theta) }
    }

    /// The identity transform.
    pub fn identity() -> Self {
        Pose2::default()
    }

    /// From a vector `[x, y, θ]`.
    pub fn from_vector(v: &Vector3<f64>) -> Self {
        Pose2::new(v[0], v[1], v[2])
    }

    /// As a vector `[x, y, θ]`.
    pub fn to_vector(&self) -> Vector3<f64> {
        Vector3::new(self.x, self.y, self.theta)
    }

    /// The translation part.
    pub fn translation(&self) -> Vector2<f64> {
        Vector2::new(self.x, self.y)
    }

    /// True when all three components are finite.
    pub fn is_finite(&self) -> bool {
        self.x.is_finite() && self.y.is_finite() && self.theta.is_finite()
    }

    /// `Ok(self)` when finite, the library's error otherwise.
    pub fn checked(self, name: &str) -> Result<Self> {
        if self.is_finite() {
            Ok(self)
        } else {
            Err(Error::invalid(format!("pose {name} = [{}, {}, {}] is not finite", self.x, self.y, self.theta)))
        }
    }

    /// Compounding `a ⊕ b` (`a_from_c = a_from_b ⊕ b_from_c`):
    ///
    /// ```text
    /// [x₁ + x₂ cos φ₁ − y₂ sin φ₁,  y₁ + x₂ sin φ₁ + y₂ cos φ₁,  φ₁ + φ₂]
    /// ```
    pub fn compose(&self, b: &Pose2) -> Pose2 {
        let (s, c) = self.theta.sin_cos();
        Pose2::new(self.x + b.x * c - b.y * s, self.y + b.x * s + b.y * c, self.theta + b.theta)
    }

    /// Inversion `⊖a` (`b_from_a` from `a_from_b`):
    ///
    /// ```text
    /// [−x cos φ − y sin φ,  x sin φ − y cos φ,  −φ]
    /// ```
    pub fn inverse(&self) -> Pose2 {
        let (s, c) = self.theta.sin_cos();
        Pose2::new(-self.x * c - self.y * s, self.x * s - self.y * c, -self.theta)
    }

    /// The relative pose `⊖a ⊕ b`: `b` seen from `a` (both in the same frame).
    pub fn between(&self, b: &Pose2) -> Pose2 {
        let (s, c) = self.theta.sin_cos();
        let (dx, dy) = (b.x - self.x, b.y - self.y);
        Pose2::new(c * dx + s * dy, -s * dx + c * dy, angle_diff(b.theta, self.theta))
    }

    /// Transforms a point from frame b to frame a: `p_a = R(θ) p_b + t`.
    pub fn transform_point(&self, point_in_b: &Point2) -> Point2 {
        let (s, c) = self.theta.sin_cos();
        Point2::new(self.x + c * point_in_b.x - s * point_in_b.y, self.y + s * point_in_b.x + c * point_in_b.y)
    }

    /// Transforms a point from frame a to frame b: `p_b = R(θ)ᵀ (p_a − t)`.
    pub fn inverse_transform_point(&self, point_in_a: &Point2) -> Point2 {
        let (s, c) = self.theta.sin_cos();
        let (dx, dy) = (point_in_a.x - self.x, point_in_a.y - self.y);
        Point2::new(c * dx + s * dy, -s * dx + c * dy)
    }

    /// Interpolates from `self` (s = 0) to `other` (s = 1): linear in translation, along the
    /// shorter arc in heading. `s` outside [0, 1] extrapolates.
    pub fn interpolate(&self, other: &Pose2, s: f64) -> Pose2 {
        Pose2::new(
            self.x + s * (other.x - self.x),
            self.y + s * (other.y - self.y),
            self.theta + s * angle_diff(other.theta, self.theta),
        )
    }

    /// Jacobians of `a ⊕ b`:
    ///
    /// ```text
    /// J1⊕ = ∂(a⊕b)/∂a = [[1, 0, −x₂ sin φ₁ − y₂ cos φ₁],
    ///                    [0, 1,  x₂ cos φ₁ − y₂ sin φ₁],
    ///                    [0, 0,  1]]
    /// J2⊕ = ∂(a⊕b)/∂b = [[cos φ₁, −sin φ₁, 0],
    ///                    [sin φ₁,  cos φ₁, 0],
    ///                    [0,       0,      1]]
    /// ```
    pub fn compose_jacobians(&self, b: &Pose2) -> ComposeJacobians {
        let (s, c) = self.theta.sin_cos();
        #[rustfmt::skip]
        let wrt_a = Matrix3::new(
            1.0, 0.0, -b.x * s - b.y * c,
            0.0, 1.0, b.x * c - b.y * s,
            0.0, 0.0, 1.0,
        );
        #[rustfmt::skip]
        let wrt_b = Matrix3::new(
            c, -s, 0.0,
            s, c, 0.0,
            0.0, 0.0, 1.0,
        );
        ComposeJacobians { wrt_a, wrt_b }
    }

    /// Jacobian of `⊖a` with respect to `a`:
    ///
    /// ```text
    /// J⊖ = [[−cos φ, −sin φ,  x sin φ − y cos φ],
    ///       [ sin φ, −cos φ,  x cos φ + y sin φ],
    ///       [ 0,      0,     −1]]
    /// ```
    ///
    /// The course slides print element (1,3) as `−x sin φ − y cos φ`; that is a sign error
    /// (differentiate `−x cos φ − y sin φ` by φ), and this is the correct form.
    pub fn inverse_jacobian(&self) -> Matrix3<f64> {
        let (s, c) = self.theta.sin_cos();
        #[rustfmt::skip]
        let j = Matrix3::new(
            -c, -s, self.x * s - self.y * c,
            s, -c, self.x * c + self.y * s,
            0.0, 0.0, -1.0,
        );
        j
    }

    /// Jacobians of `between(a, b) = ⊖a ⊕ b`, by the chain rule:
    /// `∂/∂a = J1⊕(⊖a, b) J⊖(a)` and `∂/∂b = J2⊕(⊖a, b)`.
    pub fn between_jacobians(&self, b: &Pose2) -> ComposeJacobians {
        let inv = self.inverse();
        let j = inv.compose_jacobians(b);
        ComposeJacobians { wrt_a: j.wrt_a * self.inverse_jacobian(), wrt_b: j.wrt_b }
    }

    /// Jacobians of [`Pose2::transform_point`]:
    ///
    /// ```text
    /// ∂q/∂pose  = [[1, 0, −x_b sin θ − y_b cos θ], [0, 1, x_b cos θ − y_b sin θ]]
    /// ∂q/∂point = R(θ)
    /// ```
    pub fn transform_point_jacobians(&self, point_in_b: &Point2) -> PointTransformJacobians {
        let (s, c) = self.theta.sin_cos();
        let (px, py) = (point_in_b.x, point_in_b.y);
        PointTransformJacobians {
            wrt_pose: Matrix2x3::new(1.0, 0.0, -px * s - py * c, 0.0, 1.0, px * c - py * s),
            wrt_point: Matrix2::new(c, -s, s, c),
        }
    }

    /// Jacobians of [`Pose2::inverse_transform_point`], with `d = p_a − t`:
    ///
    /// ```text
    /// ∂q/∂pose  = [[−cos θ, −sin θ, −dx sin θ + dy cos θ], [sin θ, −cos θ, −dx cos θ − dy sin θ]]
    /// ∂q/∂point = R(θ)ᵀ
    /// ```
    pub fn inverse_transform_point_jacobians(&self, point_in_a: &Point2) -> PointTransformJacobians {
        let (s, c) = self.theta.sin_cos();
        let (dx, dy) = (point_in_a.x - self.x, point_in_a.y - self.y);
        PointTransformJacobians {
            wrt_pose: Matrix2x3::new(-c, -s, -dx * s + dy * c, s, -c, -dx * c - dy * s),
            wrt_point: Matrix2::new(c, s, -s, c),
        }
    }
}

impl std::ops::Mul for Pose2 {
    type Output = Pose2;
    /// `a * b` is `a ⊕ b`.
    fn mul(self, rhs: Pose2) -> Pose2 {
        self.compose(&rhs)
    }
}

#[cfg(test)]
mod tests;
