//! The 2D line estimator: two-point hypotheses, total-least-squares refit.

use super::estimator::Estimator;
use nalgebra::{Matrix2, SymmetricEigen, Vector2};
use sensorkit_core::geometry::{Line2, Point2};

/// RANSAC estimator of a [`Line2`] from 2D points; the residual is the perpendicular distance.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct LineEstimator;

/// The total-least-squares line through `points[indices[i]]`: through the centroid, with the
/// normal along the eigenvector of the scatter matrix with the smallest eigenvalue.
///
/// `None` with fewer than two distinct points.
pub fn fit_line_tls(points: &[Point2], indices: &[usize]) -> Option<Line2> {
    if indices.len() < 2 {
        return None;
    }
    let m = indices.len() as f64;
    let centroid = indices.iter().fold(Vector2::zeros(), |acc, &i| acc + points[i].coords) / m;
    let scatter = indices.iter().fold(Matrix2::zeros(), |acc, &i| {
        let q = points[i].coords - centroid;
        acc + q * q.transpose()
    });
    if !(scatter.trace() > 0.0 && scatter.trace().is_finite()) {
        return None;
    }
    let eig = SymmetricEigen::new(scatter);
    let k = if eig.eigenvalues[0] <= eig.eigenvalues[1] { 0 } else { 1 };
    let normal: Vector2<f64> = eig.eigenvectors.column(k).into_owned();
    Some(Line2::new(normal.dot(&centroid), normal.y.atan2(normal.x)))
}

impl Estimator for LineEstimator {
    type Point = Point2;
    type Model = Line2;

    fn sample_size(&self) -> usize {
        2
    }

    fn fit_minimal(&self, points: &[Point2], sample: &[usize]) -> Option<Line2> {
        Line2::from_points(&points[sample[0]], &points[sample[1]])
    }

    fn residual(&self, model: &Line2, point: &Point2) -> f64 {
        model.signed_distance(point)
    }

    fn refit(&self, points: &[Point2], inliers: &[usize]) -> Option<Line2> {
        fit_line_tls(points, inliers)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tls_line_through_points_on_a_slanted_line_is_exact() {
        // x cos(0.3) + y sin(0.3) = 2, sampled along its direction.
        let (c, s) = (0.3f64.cos(), 0.3f64.sin());
        let pts: Vec<Point2> = (0..10).map(|i| Point2::new(2.0 * c - s * i as f64, 2.0 * s + c * i as f64)).collect();
        let idx: Vec<usize> = (0..10).collect();
        let line = fit_line_tls(&pts, &idx).unwrap();
        assert!((line.rho - 2.0).abs() < 1e-12 && (line.alpha - 0.3).abs() < 1e-12, "{line:?}");
        assert!(fit_line_tls(&[Point2::new(1.0, 1.0), Point2::new(1.0, 1.0)], &[0, 1]).is_none());
    }
}
