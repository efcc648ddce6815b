//! The 3D plane estimator: three-point hypotheses, PCA (total-least-squares) refit.

use super::estimator::Estimator;
use nalgebra::{Matrix3, SymmetricEigen, Vector3};
use sensorkit_core::geometry::{Plane3, Point3};

/// RANSAC estimator of a [`Plane3`] from 3D points; the residual is the signed distance.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PlaneEstimator;

/// The PCA fit of a plane to a set of points: centroid, scatter and its eigen-decomposition.
#[derive(Debug, Clone, PartialEq)]
pub struct PlaneFit {
    /// The plane through the centroid, normal along the smallest principal axis (d ≥ 0).
    pub plane: Plane3,
    /// The centroid of the points.
    pub centroid: Point3,
    /// Eigenvalues of the scatter matrix `Σ (p − c)(p − c)ᵀ`, increasing (m²).
    pub eigenvalues: [f64; 3],
    /// Unit principal axes along the two largest eigenvalues (middle, then largest), spanning
    /// the plane, with `tangents[0] × tangents[1] = normal`.
    pub tangents: [Vector3<f64>; 2],
    /// Number of points.
    pub count: usize,
}

/// The total-least-squares plane through `points[indices[i]]` (principal component analysis).
///
/// `None` with fewer than three points or when they are collinear or coincide (the second
/// eigenvalue of the scatter is ≤ 1e-12 of the largest).
pub fn fit_plane_pca(points: &[Point3], indices: &[usize]) -> Option<PlaneFit> {
    if indices.len() < 3 {
        return None;
    }
    let m = indices.len() as f64;
    let centroid = indices.iter().fold(Vector3::zeros(), |acc, &i| acc + points[i].coords) / m;
    let scatter = indices.iter().fold(Matrix3::zeros(), |acc, &i| {
        let q = points[i].coords - centroid;
        acc + q * q.transpose()
    });
    plane_from_scatter(centroid, scatter, indices.len())
}

/// The PCA plane from a centroid and the scatter matrix `Σ (p − c)(p − c)ᵀ` of `count` points.
///
/// `None` when the scatter is zero, not finite, or of rank one (collinear points).
pub fn plane_from_scatter(centroid: Vector3<f64>, scatter: Matrix3<f64>, count: usize) -> Option<PlaneFit> {
    if !(scatter.trace() > 0.0 && scatter.trace().is_finite()) {
        return None;
    }
    let eig = SymmetricEigen::new(scatter);
    let mut order = [0usize, 1, 2];
    order.sort_by(|&a, &b| eig.eigenvalues[a].total_cmp(&eig.eigenvalues[b]));
    let eigenvalues = order.map(|k| eig.eigenvalues[k]);
    // Collinear points: two vanishing eigenvalues, the normal is undetermined.
    if !(eigenvalues[1] > 1e-12 * eigenvalues[2]) {
        return None;
    }
    let normal: Vector3<f64> = eig.eigenvectors.column(order[0]).into_owned();
    let plane = Plane3::new(normal, -normal.dot(&centroid))?;
    let t0: Vector3<f64> = eig.eigenvectors.column(order[1]).normalize();
    let t1 = plane.normal.cross(&t0);
    Some(PlaneFit { plane, centroid: Point3::from(centroid), eigenvalues, tangents: [t0, t1], count })
}

impl Estimator for PlaneEstimator {
    type Point = Point3;
    type Model = Plane3;

    fn sample_size(&self) -> usize {
        3
    }

    fn fit_minimal(&self, points: &[Point3], sample: &[usize], models: &mut Vec<Plane3>) {
        models.extend(Plane3::from_points(&points[sample[0]], &points[sample[1]], &points[sample[2]]));
    }

    fn residual(&self, model: &Plane3, point: &Point3) -> f64 {
        model.signed_distance(point)
    }

    fn refit(&self, points: &[Point3], inliers: &[usize]) -> Option<Plane3> {
        fit_plane_pca(points, inliers).map(|f| f.plane)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pca_plane_of_a_tilted_grid_is_exact_and_collinear_points_have_none() {
        // z = 0.5 x − 2 → n ∝ (0.5, 0, −1), d: n·p + d = 0 at (0, 0, −2).
        let pts: Vec<Point3> =
            (0..25).map(|i| Point3::new((i % 5) as f64, (i / 5) as f64, 0.5 * (i % 5) as f64 - 2.0)).collect();
        let idx: Vec<usize> = (0..25).collect();
        let fit = fit_plane_pca(&pts, &idx).unwrap();
        let expected = Plane3::new(Vector3::new(0.5, 0.0, -1.0), -2.0).unwrap();
        assert!((fit.plane.normal.into_inner() - expected.normal.into_inner()).norm() < 1e-12);
        assert!((fit.plane.d - expected.d).abs() < 1e-12 && fit.plane.d >= 0.0);
        let line: Vec<Point3> = (0..10).map(|i| Point3::new(i as f64, 2.0 * i as f64, -(i as f64))).collect();
        assert!(fit_plane_pca(&line, &(0..10).collect::<Vec<_>>()).is_none());
    }
}
