//! Pinhole intrinsics and depth images to organized point clouds.

use super::PointCloud;
use sensorkit_core::error::{Error, Result};

/// Pinhole camera intrinsics (pixels): `u = fx · x/z + cx`, `v = fy · y/z + cy`.
///
/// Pixel centres are at integer coordinates, (0, 0) the top-left pixel.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PinholeIntrinsics {
    /// Focal length along x (px).
    pub fx: f64,
    /// Focal length along y (px).
    pub fy: f64,
    /// Principal point x (px).
    pub cx: f64,
    /// Principal point y (px).
    pub cy: f64,
}

impl PinholeIntrinsics {
    /// Kinect v1 / PrimeSense default (the ROS default for 640×480 depth): 525, 525, 319.5, 239.5.
    pub const KINECT_V1: PinholeIntrinsics = PinholeIntrinsics { fx: 525.0, fy: 525.0, cx: 319.5, cy: 239.5 };
    /// TUM RGB-D Freiburg 1 (calibrated RGB camera, to which TUM depth is registered).
    pub const TUM_FR1: PinholeIntrinsics = PinholeIntrinsics { fx: 517.3, fy: 516.5, cx: 318.6, cy: 255.3 };
    /// TUM RGB-D Freiburg 2.
    pub const TUM_FR2: PinholeIntrinsics = PinholeIntrinsics { fx: 520.9, fy: 521.0, cx: 325.1, cy: 249.7 };
    /// TUM RGB-D Freiburg 3.
    pub const TUM_FR3: PinholeIntrinsics = PinholeIntrinsics { fx: 535.4, fy: 539.2, cx: 320.1, cy: 247.6 };

    /// Intrinsics with validated values: focal lengths finite and > 0, principal point finite.
    pub fn new(fx: f64, fy: f64, cx: f64, cy: f64) -> Result<Self> {
        sensorkit_core::error::ensure_positive(fx, "fx")?;
        sensorkit_core::error::ensure_positive(fy, "fy")?;
        sensorkit_core::error::ensure_finite(cx, "cx")?;
        sensorkit_core::error::ensure_finite(cy, "cy")?;
        Ok(PinholeIntrinsics { fx, fy, cx, cy })
    }

    /// A preset by name: `kinect`, `tum1`/`fr1`, `tum2`/`fr2`, `tum3`/`fr3` (case-insensitive).
    pub fn preset(name: &str) -> Option<Self> {
        match name.to_ascii_lowercase().as_str() {
            "kinect" | "kinect_v1" | "primesense" => Some(Self::KINECT_V1),
            "tum1" | "fr1" | "tum_fr1" => Some(Self::TUM_FR1),
            "tum2" | "fr2" | "tum_fr2" => Some(Self::TUM_FR2),
            "tum3" | "fr3" | "tum_fr3" => Some(Self::TUM_FR3),
            _ => None,
        }
    }

    /// The point at depth `z` (m) seen at pixel `(u, v)`: `(z (u − cx)/fx, z (v − cy)/fy, z)`.
    pub fn back_project(&self, u: f64, v: f64, z: f64) -> [f64; 3] {
        [z * (u - self.cx) / self.fx, z * (v - self.cy) / self.fy, z]
    }

    /// The pixel `(u, v)` of a point in the optical frame, or `None` when `z ≤ 0`.
    pub fn project(&self, p: [f64; 3]) -> Option<[f64; 2]> {
        (p[2] > 0.0).then(|| [self.fx * p[0] / p[2] + self.cx, self.fy * p[1] / p[2] + self.cy])
    }
}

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
