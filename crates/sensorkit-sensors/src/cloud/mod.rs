//! 3D point clouds from depth cameras and laser scanners, and the planes in them.
//!
//! A depth image becomes an organized [`PointCloud`] in the camera's optical frame (x right,
//! y down, z forward) through [`PinholeIntrinsics`](sensorkit_core::camera::PinholeIntrinsics) and [`depth_to_cloud`]; each point can carry
//! the covariance of the Kinect depth-noise model ([`KinectNoise`]). Clouds read from files
//! (see `io`) are in their own frame; [`PointCloud::transformed`] moves them with an extrinsic
//! [`sensorkit_core::geometry::Transform3`].
//!
//! Planes come from the generic RANSAC engine of [`sensorkit_robust`]: [`CloudPlaneEstimator`]
//! is its plane model over f32 points, with a kernel that scores a batch of hypotheses in one
//! pass over the cloud. [`extract_planes`] finds several planes (largest first, normal toward
//! the sensor, each with the covariance of its parameters), and [`voxel_downsample`] thins a
//! cloud. Points are stored in f32, which resolves 0.5 µm at 8 m — far below any depth
//! sensor's noise; every plane estimate is accumulated in f64.

mod connected;
mod depth;
mod estimator;
mod extract;
mod merge;
mod noise;
mod plane_cov;
mod synthetic;
mod voxel;

pub use connected::largest_connected_subset;
pub use depth::{depth_to_cloud, DepthImage, DepthParams};
pub use estimator::CloudPlaneEstimator;
pub use extract::{extract_planes, DetectedPlane, PlaneExtraction, PlaneExtractionParams};
pub use merge::{coplanar_chi2, CoplanarMerge, PlaneSide};
pub use noise::KinectNoise;
pub use plane_cov::{plane_covariance, PlaneCovariance};
pub use synthetic::{synthetic_room_cloud, SyntheticCloud};
pub use voxel::voxel_downsample;

use sensorkit_core::geometry::{Point3, Transform3};

/// A point cloud: xyz in metres (f32), optionally organized as an image, with optional
/// per-point colour, intensity and label.
///
/// An organized cloud (`height > 1`) keeps its invalid points as NaN so that point
/// `row · width + col` stays pixel `(col, row)`. Algorithms skip non-finite points and count them.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PointCloud {
    /// The points, `[x, y, z]` (m). A point with a NaN coordinate is invalid.
    pub points: Vec<[f32; 3]>,
    /// Columns of an organized cloud; the number of points when unorganized.
    pub width: usize,
    /// Rows of an organized cloud; 1 when unorganized.
    pub height: usize,
    /// Packed colour `0x00RRGGBB` per point, when the source has one.
    pub rgb: Option<Vec<u32>>,
    /// Intensity or reflectance per point, when the source has one.
    pub intensity: Option<Vec<f32>>,
    /// Integer label per point (e.g. ground-truth segmentation), when the source has one.
    pub label: Option<Vec<i32>>,
}

impl PointCloud {
    /// An unorganized cloud of `points` (width = number of points, height = 1).
    pub fn from_points(points: Vec<[f32; 3]>) -> Self {
        let width = points.len();
        PointCloud { points, width, height: 1, ..Default::default() }
    }

    /// Number of points, valid or not.
    pub fn len(&self) -> usize {
        self.points.len()
    }

    /// True when the cloud has no points.
    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    /// True when the cloud is organized as an image (`height > 1`).
    pub fn is_organized(&self) -> bool {
        self.height > 1
    }

    /// Number of points with a non-finite coordinate.
    pub fn invalid_count(&self) -> usize {
        self.points.iter().filter(|p| !is_valid(p)).count()
    }

    /// Indices of the points whose three coordinates are finite.
    pub fn valid_indices(&self) -> Vec<usize> {
        (0..self.points.len()).filter(|&i| is_valid(&self.points[i])).collect()
    }

    /// The cloud moved into frame a: `p_a = a_from_b · p_b` for each point (computed in f64).
    /// Invalid points stay invalid; the other fields are kept.
    pub fn transformed(&self, a_from_b: &Transform3) -> PointCloud {
        let points = self
            .points
            .iter()
            .map(|p| {
                let q = a_from_b * Point3::new(f64::from(p[0]), f64::from(p[1]), f64::from(p[2]));
                [q.x as f32, q.y as f32, q.z as f32]
            })
            .collect();
        PointCloud { points, ..self.clone() }
    }
}

/// True when all three coordinates are finite.
pub(crate) fn is_valid(p: &[f32; 3]) -> bool {
    p[0].is_finite() && p[1].is_finite() && p[2].is_finite()
}

#[cfg(test)]
mod tests;
#[cfg(test)]
mod voxel_reference;
