//! Lines in Hessian normal form: `x cos α + y sin α = ρ`, with ρ ≥ 0 and α wrapped.

use super::{Point2, Pose2};
use crate::angle::wrap_angle;
use nalgebra::{Matrix2, Matrix2x3, Vector2};

/// An infinite line `x cos α + y sin α = ρ` (ρ ≥ 0, α in (−π, π]).
///
/// The normal `(cos α, sin α)` points from the origin toward the line.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Line2 {
    /// Distance from the origin (m), ≥ 0.
    pub rho: f64,
    /// Direction of the normal (rad).
    pub alpha: f64,
}

/// The Jacobians of [`Line2::transform`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LineTransformJacobians {
    /// ∂(ρ_a, α_a)/∂(x, y, θ) of the pose `a_from_b`.
    pub wrt_pose: Matrix2x3<f64>,
    /// ∂(ρ_a, α_a)/∂(ρ_b, α_b).
    pub wrt_line: Matrix2<f64>,
}

impl Line2 {
    /// A line; a negative `rho` is made positive by turning the normal by π.
    pub fn new(rho: f64, alpha: f64) -> Self {
        if rho < 0.0 {
            Line2 { rho: -rho, alpha: wrap_angle(alpha + std::f64::consts::PI) }
        } else {
            Line2 { rho, alpha: wrap_angle(alpha) }
        }
    }

    /// The line through two points, or `None` when they coincide.
    pub fn from_points(p1: &Point2, p2: &Point2) -> Option<Self> {
        Line2::from_point_direction(p1, &(p2 - p1))
    }

    /// The line through `point` along `direction`, or `None` for a zero or non-finite direction.
    pub fn from_point_direction(point: &Point2, direction: &Vector2<f64>) -> Option<Self> {
        let len = direction.norm();
        if !(len > 0.0 && len.is_finite() && point.coords.iter().all(|v| v.is_finite())) {
            return None;
        }
        let n = Vector2::new(-direction.y, direction.x) / len;
        Some(Line2::new(n.dot(&point.coords), n.y.atan2(n.x)))
    }

    /// The unit normal `(cos α, sin α)`.
    pub fn normal(&self) -> Vector2<f64> {
        Vector2::new(self.alpha.cos(), self.alpha.sin())
    }

    /// Signed distance `p·n − ρ`: positive on the far side from the origin.
    pub fn signed_distance(&self, p: &Point2) -> f64 {
        self.normal().dot(&p.coords) - self.rho
    }

    /// The orthogonal projection of `p` onto the line.
    pub fn project(&self, p: &Point2) -> Point2 {
        p - self.normal() * self.signed_distance(p)
    }

    /// The intersection with another line, or `None` when they are parallel (|sin Δα| < 1e-12).
    pub fn intersection(&self, other: &Line2) -> Option<Point2> {
        let (n1, n2) = (self.normal(), other.normal());
        let det = n1.x * n2.y - n1.y * n2.x;
        if det.abs() < 1e-12 {
            return None;
        }
        Some(Point2::new((self.rho * n2.y - other.rho * n1.y) / det, (n1.x * other.rho - n2.x * self.rho) / det))
    }

    /// The line seen in frame a, given the line in frame b and the pose `a_from_b`:
    ///
    /// ```text
    /// α_a = α_b + θ,   ρ_a = ρ_b + x cos α_a + y sin α_a
    /// ```
    ///
    /// (then ρ_a < 0 is flipped to −ρ_a, α_a + π).
    pub fn transform(&self, a_from_b: &Pose2) -> Line2 {
        let alpha = self.alpha + a_from_b.theta;
        Line2::new(self.rho + a_from_b.x * alpha.cos() + a_from_b.y * alpha.sin(), alpha)
    }

    /// Jacobians of [`Line2::transform`]. With `s = −1` when the result was flipped, else 1:
    ///
    /// ```text
    /// ∂ρ_a/∂(x, y, θ) = s [cos α_a, sin α_a, −x sin α_a + y cos α_a],  ∂α_a/∂(x, y, θ) = [0, 0, 1]
    /// ∂ρ_a/∂(ρ_b, α_b) = s [1, −x sin α_a + y cos α_a],               ∂α_a/∂(ρ_b, α_b) = [0, 1]
    /// ```
    pub fn transform_jacobians(&self, a_from_b: &Pose2) -> LineTransformJacobians {
        let alpha = self.alpha + a_from_b.theta;
        let (s, c) = alpha.sin_cos();
        let (x, y) = (a_from_b.x, a_from_b.y);
        let rho = self.rho + x * c + y * s;
        let sign = if rho < 0.0 { -1.0 } else { 1.0 };
        let d_theta = -x * s + y * c;
        LineTransformJacobians {
            wrt_pose: Matrix2x3::new(sign * c, sign * s, sign * d_theta, 0.0, 0.0, 1.0),
            wrt_line: Matrix2::new(sign, sign * d_theta, 0.0, 1.0),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::numdiff::{jacobians_agree, numerical_jacobian};
    use nalgebra::Vector3;
    use std::f64::consts::PI;

    #[test]
    fn line_from_two_points_has_positive_rho() {
        // The horizontal line y = −2: normal points down, α = −π/2, ρ = 2.
        let l = Line2::from_points(&Point2::new(-1.0, -2.0), &Point2::new(5.0, -2.0)).unwrap();
        assert!((l.rho - 2.0).abs() < 1e-15 && (l.alpha + PI / 2.0).abs() < 1e-15);
        // The vertical line x = 3: α = 0.
        let l = Line2::from_point_direction(&Point2::new(3.0, 7.0), &Vector2::new(0.0, -1.0)).unwrap();
        assert!((l.rho - 3.0).abs() < 1e-15 && l.alpha.abs() < 1e-15);
        assert!(Line2::from_points(&Point2::new(1.0, 1.0), &Point2::new(1.0, 1.0)).is_none());
    }

    #[test]
    fn intersection_and_projection_are_exact_for_axis_lines() {
        let vertical = Line2::new(3.0, 0.0);
        let horizontal = Line2::new(2.0, PI / 2.0);
        let p = vertical.intersection(&horizontal).unwrap();
        assert!((p - Point2::new(3.0, 2.0)).norm() < 1e-12);
        assert!((vertical.project(&Point2::new(5.0, 1.0)) - Point2::new(3.0, 1.0)).norm() < 1e-12);
        assert!(vertical.intersection(&Line2::new(5.0, 0.0)).is_none());
    }

    #[test]
    fn transform_matches_transformed_points() {
        let line_in_b = Line2::new(2.0, 0.7);
        let a_from_b = Pose2::new(-4.0, 1.5, 2.9);
        let line_in_a = line_in_b.transform(&a_from_b);
        for t in [-3.0, 0.0, 5.0] {
            let p_b = line_in_b.project(&Point2::new(0.0, 0.0))
                + Vector2::new(-line_in_b.normal().y, line_in_b.normal().x) * t;
            let p_a = a_from_b.transform_point(&p_b);
            assert!(line_in_a.signed_distance(&p_a).abs() < 1e-12);
        }
        assert!(line_in_a.rho >= 0.0);
        // Back again through the inverse pose.
        let back = line_in_a.transform(&a_from_b.inverse());
        assert!((back.rho - line_in_b.rho).abs() < 1e-12 && (back.alpha - line_in_b.alpha).abs() < 1e-12);
    }

    #[test]
    fn transform_jacobians_match_central_differences_and_a_hand_value() {
        for &(rho, alpha, x, y, th) in &[
            (2.0, 0.7, -4.0, 1.5, 2.9),
            (1.0, -PI + 1e-9, 0.3, -0.2, 0.0),
            (5.0, PI, 1.0, 2.0, -PI + 1e-9),
            (0.5, 0.0, -3.0, 0.0, 0.0), // flipped: ρ_a = 0.5 − 3 < 0
        ] {
            let l = Line2::new(rho, alpha);
            let pose = Pose2::new(x, y, th);
            let j = l.transform_jacobians(&pose);
            let to_vec = |l: Line2| Vector2::new(l.rho, l.alpha);
            let np = numerical_jacobian(
                |v: &Vector3<f64>| to_vec(l.transform(&Pose2::from_vector(v))),
                &pose.to_vector(),
                1e-5,
                &[1],
            );
            let nl = numerical_jacobian(
                |v: &Vector2<f64>| to_vec(Line2 { rho: v[0], alpha: v[1] }.transform(&pose)),
                &to_vec(l),
                1e-5,
                &[1],
            );
            assert!(jacobians_agree(&j.wrt_pose, &np, 1e-6, 1e-6), "{}\n{}", j.wrt_pose, np);
            assert!(jacobians_agree(&j.wrt_line, &nl, 1e-6, 1e-6), "{}\n{}", j.wrt_line, nl);
        }
        // Hand value: line x = 1 (ρ=1, α=0) seen through a_from_b = (2, 3, 0): ρ_a = 3,
        // ∂ρ/∂θ = −x sin 0 + y cos 0 = 3.
        let j = Line2::new(1.0, 0.0).transform_jacobians(&Pose2::new(2.0, 3.0, 0.0));
        assert_eq!(j.wrt_pose, Matrix2x3::new(1.0, 0.0, 3.0, 0.0, 0.0, 1.0));
    }
}
