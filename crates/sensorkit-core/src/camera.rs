//! The pinhole camera's intrinsics, shared by depth images (clouds) and vision.
//!
//! Lens distortion, projection with Jacobians and undistortion build on these in
//! `sensorkit::vision::PinholeCamera`.

use crate::error::Result;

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
        crate::error::ensure_positive(fx, "fx")?;
        crate::error::ensure_positive(fy, "fy")?;
        crate::error::ensure_finite(cx, "cx")?;
        crate::error::ensure_finite(cy, "cy")?;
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
