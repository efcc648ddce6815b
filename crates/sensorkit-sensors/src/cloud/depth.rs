//! Depth images to organized point clouds, through the pinhole intrinsics of
//! `sensorkit_core::camera`.

use super::PointCloud;
use sensorkit_core::camera::PinholeIntrinsics;
use sensorkit_core::error::{Error, Result};

/// A 16-bit depth image, row-major: `data[row · width + col]`; 0 means no measurement.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct DepthImage {
    /// Columns.
    pub width: usize,
    /// Rows.
    pub height: usize,
    /// Raw depth values, in units of `1 / DepthParams::scale` metres.
    pub data: Vec<u16>,
}

/// Parameters of [`depth_to_cloud`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DepthParams {
    /// Camera intrinsics. Default [`PinholeIntrinsics::KINECT_V1`].
    pub intrinsics: PinholeIntrinsics,
    /// Raw units per metre: 5000 for TUM RGB-D, 1000 for raw Kinect / OpenNI millimetres.
    /// Default 1000.
    pub scale: f64,
    /// Depths below this (m) are invalid. Default 0 (only raw 0 is invalid).
    pub min_depth: f64,
    /// Depths above this (m) are invalid. Default infinity.
    pub max_depth: f64,
}

impl Default for DepthParams {
    fn default() -> Self {
        DepthParams {
            intrinsics: PinholeIntrinsics::KINECT_V1,
            scale: 1000.0,
            min_depth: 0.0,
            max_depth: f64::INFINITY,
        }
    }
}

/// The organized cloud of a depth image, in the camera's optical frame (x right, y down,
/// z forward).
///
/// ```text
/// z = raw / scale,  x = z (u − cx) / fx,  y = z (v − cy) / fy
/// ```
///
/// A pixel with raw value 0, or a depth outside `[min_depth, max_depth]`, gives a NaN point,
/// so that point `v · width + u` is pixel `(u, v)`. A 0×0 image gives an empty cloud.
/// Errors when `data.len() ≠ width · height` or the scale is not a finite positive number.
///
/// ```
/// use sensorkit::cloud::{depth_to_cloud, DepthImage, DepthParams};
/// let depth = DepthImage { width: 640, height: 480, data: vec![2000; 640 * 480] };
/// let cloud = depth_to_cloud(&depth, &DepthParams::default())?; // millimetres
/// let centre = cloud.points[240 * 640 + 320];
/// assert!((centre[2] - 2.0).abs() < 1e-6 && (centre[0] - 2.0 * 0.5 / 525.0).abs() < 1e-6);
/// # Ok::<(), sensorkit::Error>(())
/// ```
pub fn depth_to_cloud(depth: &DepthImage, params: &DepthParams) -> Result<PointCloud> {
    sensorkit_core::error::ensure_positive(params.scale, "depth scale")?;
    if depth.width.checked_mul(depth.height) != Some(depth.data.len()) {
        return Err(Error::invalid(format!(
            "depth image of {}×{} has {} values",
            depth.width,
            depth.height,
            depth.data.len()
        )));
    }
    let k = params.intrinsics;
    let mut points = Vec::with_capacity(depth.data.len());
    for v in 0..depth.height {
        let ry = (v as f64 - k.cy) / k.fy;
        for u in 0..depth.width {
            let raw = depth.data[v * depth.width + u];
            let z = f64::from(raw) / params.scale;
            if raw == 0 || !(z >= params.min_depth && z <= params.max_depth) {
                points.push([f32::NAN; 3]);
                continue;
            }
            let rx = (u as f64 - k.cx) / k.fx;
            points.push([(z * rx) as f32, (z * ry) as f32, z as f32]);
        }
    }
    Ok(PointCloud { points, width: depth.width, height: depth.height, ..Default::default() })
}
