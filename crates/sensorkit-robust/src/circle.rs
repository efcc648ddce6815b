//! The 2D circle estimator: three-point circumcircles, geometric least-squares refit.

use super::estimator::Estimator;
use nalgebra::{Matrix3, Vector2, Vector3};
use sensorkit_core::geometry::Point2;

/// A circle in the plane (a tree trunk or a pillar in a laser scan).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Circle2 {
    /// Centre (m).
    pub center: Point2,
    /// Radius (m), > 0.
    pub radius: f64,
}

impl Circle2 {
    /// The circle through three points, or `None` when they are (nearly) collinear.
    ///
    /// ```text
    /// with b' = b − a, c' = c − a:  D = 2 (b'x c'y − b'y c'x)
    /// centre = a + ( c'y |b'|² − b'y |c'|²,  b'x |c'|² − c'x |b'|² ) / D
    /// ```
    pub fn from_points(a: &Point2, b: &Point2, c: &Point2) -> Option<Self> {
        let (bp, cp) = (b - a, c - a);
        let det = 2.0 * (bp.x * cp.y - bp.y * cp.x);
        let scale = bp.norm_squared().max(cp.norm_squared());
        if !(det.abs() > 1e-12 * scale) {
            return None;
        }
        let (b2, c2) = (bp.norm_squared(), cp.norm_squared());
        let offset = Vector2::new(cp.y * b2 - bp.y * c2, bp.x * c2 - cp.x * b2) / det;
        let center = a + offset;
        let radius = offset.norm();
        (radius.is_finite() && radius > 0.0).then_some(Circle2 { center, radius })
    }

    /// Signed distance to the circle: `|p − c| − r` (positive outside).
    pub fn signed_distance(&self, p: &Point2) -> f64 {
        (p - self.center).norm() - self.radius
    }
}

/// The least-squares circle through `points[indices[i]]`, minimising `Σ (|p − c| − r)²`.
///
/// Starts from the algebraic (Kåsa) fit `u² + v² + D u + E v + F = 0` on centred coordinates,
/// then runs Gauss–Newton on the geometric distances. `None` with fewer than three points, or
/// collinear ones.
pub fn fit_circle(points: &[Point2], indices: &[usize]) -> Option<Circle2> {
    if indices.len() < 3 {
        return None;
    }
    let m = indices.len() as f64;
    let mean = indices.iter().fold(Vector2::zeros(), |acc, &i| acc + points[i].coords) / m;
    let mut ata = Matrix3::zeros();
    let mut atb = Vector3::zeros();
    for &i in indices {
        let q = points[i].coords - mean;
        let row = Vector3::new(q.x, q.y, 1.0);
        ata += row * row.transpose();
        atb -= row * q.norm_squared();
    }
    let sol = ata.cholesky()?.solve(&atb);
    let center = Vector2::new(-sol.x / 2.0, -sol.y / 2.0);
    let r2 = center.norm_squared() - sol.z;
    if !(r2 > 0.0) {
        return None;
    }
    let mut x = Vector3::new(center.x, center.y, r2.sqrt());
    // Gauss–Newton on r_i = |q_i − c| − r, J_i = [−(q − c)ᵀ/|q − c|, −1].
    for _ in 0..20 {
        let mut jtj = Matrix3::zeros();
        let mut jtr = Vector3::zeros();
        for &i in indices {
            let dq = points[i].coords - mean - x.xy();
            let dist = dq.norm();
            if !(dist > 0.0) {
                continue;
            }
            let j = Vector3::new(-dq.x / dist, -dq.y / dist, -1.0);
            jtj += j * j.transpose();
            jtr += j * (dist - x.z);
        }
        let Some(chol) = jtj.cholesky() else { break };
        let step = chol.solve(&jtr);
        x -= step;
        if step.norm() <= 1e-12 * x.z.abs().max(1.0) {
            break;
        }
    }
    let radius = x.z.abs();
    (radius.is_finite() && radius > 0.0).then(|| Circle2 { center: Point2::from(mean + x.xy()), radius })
}

/// RANSAC estimator of a [`Circle2`] from 2D points; the residual is `|p − c| − r`.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct CircleEstimator;

impl Estimator for CircleEstimator {
    type Point = Point2;
    type Model = Circle2;

    fn sample_size(&self) -> usize {
        3
    }

    fn fit_minimal(&self, points: &[Point2], sample: &[usize], models: &mut Vec<Circle2>) {
        models.extend(Circle2::from_points(&points[sample[0]], &points[sample[1]], &points[sample[2]]));
    }

    fn residual(&self, model: &Circle2, point: &Point2) -> f64 {
        model.signed_distance(point)
    }

    fn refit(&self, points: &[Point2], inliers: &[usize]) -> Option<Circle2> {
        fit_circle(points, inliers)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn circumcircle_of_three_points_on_a_known_circle() {
        // Centre (1, −2), radius 3: points at angles 0, π/2, π.
        let c =
            Circle2::from_points(&Point2::new(4.0, -2.0), &Point2::new(1.0, 1.0), &Point2::new(-2.0, -2.0)).unwrap();
        assert!((c.center - Point2::new(1.0, -2.0)).norm() < 1e-12 && (c.radius - 3.0).abs() < 1e-12);
        assert!(Circle2::from_points(&Point2::new(0.0, 0.0), &Point2::new(1.0, 1.0), &Point2::new(2.0, 2.0)).is_none());
    }

    #[test]
    fn least_squares_circle_of_exact_points_is_exact() {
        let pts: Vec<Point2> = (0..12)
            .map(|k| Point2::new(0.5 + 0.7 * (k as f64 * 0.4).cos(), -1.0 + 0.7 * (k as f64 * 0.4).sin()))
            .collect();
        let c = fit_circle(&pts, &(0..12).collect::<Vec<_>>()).unwrap();
        assert!((c.center - Point2::new(0.5, -1.0)).norm() < 1e-10 && (c.radius - 0.7).abs() < 1e-10, "{c:?}");
    }
}
