//! The Kinect depth-noise model and its propagation to 3D points.

use nalgebra::{Matrix3, Vector3};
use sensorkit_core::camera::PinholeIntrinsics;

/// The Kinect v1 noise model: depth noise that grows with the square of the depth, plus an
/// optional pixel-position noise.
///
/// ```text
/// σ_z = coefficient · z²        (Khoshelham and Elberink 2012: 1.425e-3 m⁻¹)
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KinectNoise {
    /// Depth noise coefficient (1/m): `σ_z = coefficient · z²`. Default 1.425e-3.
    pub coefficient: f64,
    /// Standard deviation of the pixel position (px), for the lateral error. Default 0.5 px
    /// (the quantization of the pixel grid), so that the covariance has full rank.
    pub pixel_sigma: f64,
}

impl Default for KinectNoise {
    fn default() -> Self {
        KinectNoise { coefficient: 1.425e-3, pixel_sigma: 0.5 }
    }
}

impl KinectNoise {
    /// Standard deviation of the depth at depth `z` (m).
    pub fn depth_sigma(&self, z: f64) -> f64 {
        self.coefficient * z * z
    }

    /// Covariance (m²) of a point `p` of the optical frame measured by a pinhole depth camera.
    ///
    /// With `a = x/z = (u − cx)/fx` and `b = y/z = (v − cy)/fy` the point is `z (a, b, 1)`, and
    /// to first order in the pixel `(u, v)` and the depth `z`:
    ///
    /// ```text
    /// J = ∂(x, y, z)/∂(u, v, z) = [[z/fx, 0, a], [0, z/fy, b], [0, 0, 1]]
    /// Σ = J diag(σ_px², σ_px², σ_z²) Jᵀ
    ///   = σ_z² (a, b, 1)(a, b, 1)ᵀ + σ_px² z² diag(1/fx², 1/fy², 0)
    /// ```
    ///
    /// `None` when `z` is not a finite positive depth.
    pub fn point_covariance(&self, p: [f64; 3], intrinsics: &PinholeIntrinsics) -> Option<Matrix3<f64>> {
        let z = p[2];
        if !(z > 0.0 && z.is_finite() && p[0].is_finite() && p[1].is_finite()) {
            return None;
        }
        let ray = Vector3::new(p[0] / z, p[1] / z, 1.0);
        let sz = self.depth_sigma(z);
        let lateral = self.pixel_sigma * self.pixel_sigma * z * z;
        let mut cov = ray * ray.transpose() * (sz * sz);
        cov[(0, 0)] += lateral / (intrinsics.fx * intrinsics.fx);
        cov[(1, 1)] += lateral / (intrinsics.fy * intrinsics.fy);
        Some(cov)
    }

    /// The covariance of every point of a cloud in the optical frame of a camera with
    /// `intrinsics` ([`KinectNoise::point_covariance`]); `None` for invalid points.
    pub fn cloud_covariances(
        &self,
        cloud: &super::PointCloud,
        intrinsics: &PinholeIntrinsics,
    ) -> Vec<Option<Matrix3<f64>>> {
        cloud
            .points
            .iter()
            .map(|p| self.point_covariance([f64::from(p[0]), f64::from(p[1]), f64::from(p[2])], intrinsics))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3 as V3;
    use sensorkit_core::numdiff::numerical_jacobian;

    #[test]
    fn covariance_at_the_principal_point_is_diagonal_with_the_model_sigmas() {
        // At (u, v) = (cx, cy), z = 2: σ_z = 1.425e-3 · 4 = 5.7 mm, lateral σ = 0.5 · 2 / 525 m.
        let k = PinholeIntrinsics::KINECT_V1;
        let cov = KinectNoise::default().point_covariance([0.0, 0.0, 2.0], &k).unwrap();
        let expected =
            Matrix3::from_diagonal(&V3::new((1.0 / 525.0f64).powi(2), (1.0 / 525.0f64).powi(2), 0.0057f64.powi(2)));
        assert!((cov - expected).norm() < 1e-15, "{cov}");
        assert!(KinectNoise::default().point_covariance([0.0, 0.0, 0.0], &k).is_none());
        let cloud = super::super::PointCloud::from_points(vec![[0.0, 0.0, 2.0], [f32::NAN; 3]]);
        let all = KinectNoise::default().cloud_covariances(&cloud, &k);
        assert!((all[0].unwrap() - expected).norm() < 1e-15 && all[1].is_none());
    }

    #[test]
    fn covariance_matches_the_numerical_jacobian_of_back_projection() {
        let k = PinholeIntrinsics::KINECT_V1;
        let noise = KinectNoise::default();
        let (u, v, z) = (100.0, 400.0, 3.0);
        let f = |x: &V3<f64>| V3::from(k.back_project(x[0], x[1], x[2]));
        let j = numerical_jacobian(f, &V3::new(u, v, z), 1e-4, &[]);
        let sz = noise.depth_sigma(z);
        let input = Matrix3::from_diagonal(&V3::new(0.25, 0.25, sz * sz));
        let expected = j * input * j.transpose();
        let cov = noise.point_covariance(k.back_project(u, v, z), &k).unwrap();
        // Back-projection is bilinear in (u, z): central differences are exact up to rounding.
        assert!((cov - expected).norm() < 1e-12, "{cov} vs {expected}");
    }
}
