//! A pinhole camera with OpenCV's 5-parameter radial-tangential distortion.
//!
//! A point `P = (X, Y, Z)` in the camera's optical frame (x right, y down, z forward) projects
//! through normalised coordinates `x = X/Z`, `y = Y/Z`, `r² = x² + y²`, the distortion
//!
//! ```text
//! x_d = x (1 + k1 r² + k2 r⁴ + k3 r⁶) + 2 p1 x y + p2 (r² + 2 x²)
//! y_d = y (1 + k1 r² + k2 r⁴ + k3 r⁶) + p1 (r² + 2 y²) + 2 p2 x y
//! ```
//!
//! and the intrinsics `u = fx x_d + cx`, `v = fy y_d + cy` (OpenCV's `projectPoints`, and the
//! `plumb_bob` model of ROS, KITTI and EuRoC). The intrinsics are the
//! [`sensorkit_core::camera::PinholeIntrinsics`] of the depth-image code, reused rather than duplicated:
//! this type adds the distortion on top.
//!
//! Undistortion inverts the distortion by Newton's method on the 2×2 Jacobian, started at
//! the distorted point (OpenCV's `undistortPoints` uses a fixed-point iteration that stops
//! after 5 steps; Newton converges to 1e-12 in a few steps for real lenses).

use nalgebra::{Matrix2, Matrix2x3, Vector2};
use sensorkit_core::camera::PinholeIntrinsics;
use sensorkit_core::error::{Error, Result};

/// OpenCV's distortion `(k1, k2, p1, p2, k3)`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Distortion {
    /// Radial r² coefficient.
    pub k1: f64,
    /// Radial r⁴ coefficient.
    pub k2: f64,
    /// First tangential coefficient.
    pub p1: f64,
    /// Second tangential coefficient.
    pub p2: f64,
    /// Radial r⁶ coefficient.
    pub k3: f64,
}

impl Distortion {
    /// From OpenCV's order `[k1, k2, p1, p2, k3]`.
    pub fn from_array(d: [f64; 5]) -> Self {
        Distortion { k1: d[0], k2: d[1], p1: d[2], p2: d[3], k3: d[4] }
    }

    /// True when every coefficient is 0.
    pub fn is_zero(&self) -> bool {
        [self.k1, self.k2, self.p1, self.p2, self.k3].iter().all(|&v| v == 0.0)
    }

    /// Distorts normalised coordinates; returns `(x_d, y_d)` and `∂(x_d, y_d)/∂(x, y)`.
    pub fn apply(&self, x: f64, y: f64) -> ([f64; 2], Matrix2<f64>) {
        let Distortion { k1, k2, p1, p2, k3 } = *self;
        let r2 = x * x + y * y;
        let radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3));
        // d radial / d r².
        let dradial = k1 + r2 * (2.0 * k2 + 3.0 * k3 * r2);
        let xd = x * radial + 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x);
        let yd = y * radial + p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y;
        let j = Matrix2::new(
            radial + 2.0 * x * x * dradial + 2.0 * p1 * y + 6.0 * p2 * x,
            2.0 * x * y * dradial + 2.0 * p1 * x + 2.0 * p2 * y,
            2.0 * x * y * dradial + 2.0 * p1 * x + 2.0 * p2 * y,
            radial + 2.0 * y * y * dradial + 6.0 * p1 * y + 2.0 * p2 * x,
        );
        ([xd, yd], j)
    }

    /// Inverts [`Distortion::apply`]: the normalised `(x, y)` whose distortion is `(xd, yd)`, or
    /// `None` when Newton's method does not converge (far outside the lens's valid field).
    pub fn remove(&self, xd: f64, yd: f64) -> Option<[f64; 2]> {
        if !(xd.is_finite() && yd.is_finite()) {
            return None;
        }
        if self.is_zero() {
            return Some([xd, yd]);
        }
        let (mut x, mut y) = (xd, yd);
        for _ in 0..50 {
            let ([fx, fy], j) = self.apply(x, y);
            let (ex, ey) = (fx - xd, fy - yd);
            if ex.abs() < 1e-14 && ey.abs() < 1e-14 {
                return Some([x, y]);
            }
            let step = j.try_inverse()? * Vector2::new(ex, ey);
            // Damp steps that would jump far: keeps Newton inside the basin for strong lenses.
            let n = step.norm();
            let scale = if n > 0.5 { 0.5 / n } else { 1.0 };
            x -= scale * step.x;
            y -= scale * step.y;
            if !(x.is_finite() && y.is_finite()) {
                return None;
            }
        }
        let ([fx, fy], _) = self.apply(x, y);
        ((fx - xd).abs() < 1e-9 && (fy - yd).abs() < 1e-9).then_some([x, y])
    }
}

/// A pinhole camera: intrinsics, distortion and (optionally) the image size.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PinholeCamera {
    /// fx, fy, cx, cy in pixels.
    pub intrinsics: PinholeIntrinsics,
    /// OpenCV's 5-parameter distortion.
    pub distortion: Distortion,
    /// Image width and height in pixels, when known (0 × 0 otherwise).
    pub size: [usize; 2],
}

/// A projection and its Jacobian.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Projection {
    /// Pixel (u, v).
    pub pixel: [f64; 2],
    /// `∂(u, v)/∂(X, Y, Z)`.
    pub jacobian: Matrix2x3<f64>,
}

impl PinholeCamera {
    /// A camera from fx, fy, cx, cy and `[k1, k2, p1, p2, k3]`; errors unless the focal lengths
    /// are positive and everything is finite.
    pub fn new(fx: f64, fy: f64, cx: f64, cy: f64, distortion: [f64; 5]) -> Result<Self> {
        let intrinsics = PinholeIntrinsics::new(fx, fy, cx, cy)?;
        if let Some(d) = distortion.iter().find(|d| !d.is_finite()) {
            return Err(Error::invalid(format!("distortion coefficient {d} is not finite")));
        }
        Ok(PinholeCamera { intrinsics, distortion: Distortion::from_array(distortion), size: [0, 0] })
    }

    /// The camera with the image size set.
    pub fn with_size(mut self, width: usize, height: usize) -> Self {
        self.size = [width, height];
        self
    }

    /// EuRoC MAV cam0 (MT9V034, 752 × 480): `fx, fy, cx, cy = 458.654, 457.296, 367.215,
    /// 248.375` (the values in `shared/data/euroc-mh01-frames/SOURCE.md`) and the
    /// radial-tangential distortion of EuRoC's `cam0/sensor.yaml`,
    /// `(−0.28340811, 0.07395907, 0.00019359, 1.76187114e−05, 0)`.
    pub fn euroc_cam0() -> Self {
        PinholeCamera {
            intrinsics: PinholeIntrinsics { fx: 458.654, fy: 457.296, cx: 367.215, cy: 248.375 },
            distortion: Distortion::from_array([-0.283_408_11, 0.073_959_07, 0.000_193_59, 1.761_871_14e-5, 0.0]),
            size: [752, 480],
        }
    }

    /// Normalised image coordinates to pixels, through the distortion.
    pub fn normalized_to_pixel(&self, x: f64, y: f64) -> [f64; 2] {
        let ([xd, yd], _) = self.distortion.apply(x, y);
        let k = &self.intrinsics;
        [k.fx * xd + k.cx, k.fy * yd + k.cy]
    }

    /// Projects a point of the optical frame; `None` when `Z ≤ 0` or not finite.
    pub fn project(&self, p: [f64; 3]) -> Option<[f64; 2]> {
        self.project_with_jacobian(p).map(|pr| pr.pixel)
    }

    /// Projects a point and returns `∂(u, v)/∂(X, Y, Z)`:
    /// `diag(fx, fy) · D · [[1/Z, 0, −X/Z²], [0, 1/Z, −Y/Z²]]` with D the distortion Jacobian.
    pub fn project_with_jacobian(&self, p: [f64; 3]) -> Option<Projection> {
        let [px, py, pz] = p;
        if !(px.is_finite() && py.is_finite() && pz.is_finite() && pz > 0.0) {
            return None;
        }
        let (x, y) = (px / pz, py / pz);
        let ([xd, yd], d) = self.distortion.apply(x, y);
        let k = &self.intrinsics;
        let dn = Matrix2x3::new(1.0 / pz, 0.0, -x / pz, 0.0, 1.0 / pz, -y / pz);
        let jacobian = Matrix2::new(k.fx, 0.0, 0.0, k.fy) * d * dn;
        Some(Projection { pixel: [k.fx * xd + k.cx, k.fy * yd + k.cy], jacobian })
    }

    /// The undistorted normalised coordinates `(x, y)` of a pixel (the ray is `(x, y, 1)`), or
    /// `None` when the pixel cannot be undistorted.
    pub fn pixel_to_normalized(&self, u: f64, v: f64) -> Option<[f64; 2]> {
        let k = &self.intrinsics;
        self.distortion.remove((u - k.cx) / k.fx, (v - k.cy) / k.fy)
    }

    /// The unit ray through pixel (u, v) in the optical frame.
    pub fn unproject(&self, u: f64, v: f64) -> Option<[f64; 3]> {
        let [x, y] = self.pixel_to_normalized(u, v)?;
        let n = (x * x + y * y + 1.0).sqrt();
        Some([x / n, y / n, 1.0 / n])
    }

    /// OpenCV's `undistortPoints(…, P = K)`: the pixel an ideal (distortion-free) camera with
    /// the same intrinsics would see.
    pub fn undistort_pixel(&self, u: f64, v: f64) -> Option<[f64; 2]> {
        let [x, y] = self.pixel_to_normalized(u, v)?;
        let k = &self.intrinsics;
        Some([k.fx * x + k.cx, k.fy * y + k.cy])
    }

    /// The bearing of image column `u` of the undistorted image, `atan2(cx − u, fx)` (positive to
    /// the left of the optical axis), and its σ for a column σ of `sigma_u` pixels:
    /// `σ_β = |∂β/∂u| σ_u = fx / (fx² + (cx − u)²) · σ_u`.
    pub fn column_bearing(&self, u: f64, sigma_u: f64) -> (f64, f64) {
        let k = &self.intrinsics;
        let du = k.cx - u;
        (du.atan2(k.fx), k.fx / (k.fx * k.fx + du * du) * sigma_u)
    }

    /// Camera `index` (0–3) of a KITTI raw `calib_cam_to_cam.txt`: `K_0i` (3×3), `D_0i`
    /// (k1 k2 p1 p2 k3) and `S_0i` (size). With `rectified`, the rectified camera instead:
    /// `P_rect_0i`'s focal length and principal point, `S_rect_0i`, no distortion.
    pub fn from_kitti_calib(text: &str, index: usize, rectified: bool) -> Result<Self> {
        let field = |name: &str| -> Result<Vec<f64>> {
            let line = text
                .lines()
                .find_map(|l| l.strip_prefix(name).and_then(|r| r.strip_prefix(':')))
                .ok_or_else(|| Error::invalid(format!("KITTI calibration has no {name}")))?;
            line.split_whitespace()
                .map(|t| t.parse::<f64>().map_err(|_| Error::invalid(format!("KITTI {name}: bad number {t}"))))
                .collect()
        };
        let need = |v: Vec<f64>, n: usize, name: &str| -> Result<Vec<f64>> {
            if v.len() == n {
                Ok(v)
            } else {
                Err(Error::invalid(format!("KITTI {name} has {} numbers, expected {n}", v.len())))
            }
        };
        if index > 3 {
            return Err(Error::invalid(format!("KITTI camera index {index} must be 0–3")));
        }
        let (k, d, s) = if rectified {
            let p = need(field(&format!("P_rect_0{index}"))?, 12, "P_rect")?;
            (vec![p[0], p[5], p[2], p[6]], vec![0.0; 5], need(field(&format!("S_rect_0{index}"))?, 2, "S_rect")?)
        } else {
            let k = need(field(&format!("K_0{index}"))?, 9, "K")?;
            (
                vec![k[0], k[4], k[2], k[5]],
                need(field(&format!("D_0{index}"))?, 5, "D")?,
                need(field(&format!("S_0{index}"))?, 2, "S")?,
            )
        };
        let cam = PinholeCamera::new(k[0], k[1], k[2], k[3], [d[0], d[1], d[2], d[3], d[4]])?;
        Ok(cam.with_size(s[0].max(0.0) as usize, s[1].max(0.0) as usize))
    }

    /// A camera of a Kalibr / EuRoC `sensor.yaml` (`camera_model: pinhole`, `intrinsics: [fu, fv,
    /// cu, cv]`, `distortion_model: radial-tangential`, `distortion_coefficients: [k1, k2, p1,
    /// p2]`, `resolution: [w, h]`).
    pub fn from_euroc_yaml(text: &str) -> Result<Self> {
        let list = |key: &str| -> Result<Vec<f64>> {
            let line = text
                .lines()
                .map(str::trim)
                .find_map(|l| l.strip_prefix(key).and_then(|r| r.trim_start().strip_prefix(':')))
                .ok_or_else(|| Error::invalid(format!("camera YAML has no {key}")))?;
            let inner = line.trim().trim_start_matches('[').split(']').next().unwrap_or("");
            inner
                .split(',')
                .map(|t| {
                    t.trim().parse::<f64>().map_err(|_| Error::invalid(format!("camera YAML {key}: bad number {t}")))
                })
                .collect()
        };
        let k = list("intrinsics")?;
        let d = list("distortion_coefficients")?;
        if k.len() != 4 || !(4..=5).contains(&d.len()) {
            return Err(Error::invalid("camera YAML needs 4 intrinsics and 4 or 5 distortion coefficients"));
        }
        let k3 = d.get(4).copied().unwrap_or(0.0);
        let cam = PinholeCamera::new(k[0], k[1], k[2], k[3], [d[0], d[1], d[2], d[3], k3])?;
        Ok(match list("resolution") {
            Ok(r) if r.len() == 2 => cam.with_size(r[0].max(0.0) as usize, r[1].max(0.0) as usize),
            _ => cam,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Vector2, Vector3};
    use sensorkit_core::numdiff::{jacobians_agree, numerical_jacobian};

    fn kitti_like() -> PinholeCamera {
        PinholeCamera::new(
            984.2439,
            980.8141,
            690.0,
            233.1966,
            [-0.3728755, 0.2037299, 0.002219027, 0.001383707, -0.07233722],
        )
        .unwrap()
    }

    #[test]
    fn projection_jacobian_matches_central_differences_and_a_hand_value() {
        let cam = kitti_like();
        for p in [[0.3, -0.2, 2.0], [-1.0, 0.4, 3.5], [0.05, 0.02, 0.8]] {
            let pr = cam.project_with_jacobian(p).unwrap();
            let f = |v: &Vector3<f64>| Vector2::from(cam.project([v[0], v[1], v[2]]).unwrap());
            let num = numerical_jacobian(f, &Vector3::from(p), 1e-6, &[]);
            assert!(jacobians_agree(&pr.jacobian, &num, 1e-5, 1e-6), "{p:?}: {} vs {num}", pr.jacobian);
        }
        // Hand value without distortion: ∂u/∂X = fx/Z, ∂u/∂Z = −fx X/Z².
        let ideal = PinholeCamera::new(500.0, 400.0, 320.0, 240.0, [0.0; 5]).unwrap();
        let pr = ideal.project_with_jacobian([1.0, 2.0, 4.0]).unwrap();
        assert_eq!(pr.pixel, [320.0 + 125.0, 240.0 + 200.0]);
        assert!((pr.jacobian[(0, 0)] - 125.0).abs() < 1e-12);
        assert!((pr.jacobian[(0, 2)] + 31.25).abs() < 1e-12);
        assert!((pr.jacobian[(1, 2)] + 50.0).abs() < 1e-12);
        assert!(ideal.project([0.0, 0.0, -1.0]).is_none());
    }

    #[test]
    fn distortion_jacobian_matches_central_differences() {
        let d = kitti_like().distortion;
        let x0 = Vector2::new(0.31, -0.17);
        let (_, j) = d.apply(x0[0], x0[1]);
        let num = numerical_jacobian(|v: &Vector2<f64>| Vector2::from(d.apply(v[0], v[1]).0), &x0, 1e-6, &[]);
        assert!(jacobians_agree(&j, &num, 1e-8, 1e-7), "{j} vs {num}");
        // Hand value: with only k1, ∂x_d/∂x = 1 + k1 (3x² + y²).
        let k1 = Distortion { k1: 0.1, ..Default::default() };
        let (_, j) = k1.apply(0.5, 0.2);
        assert!((j[(0, 0)] - (1.0 + 0.1 * (0.75 + 0.04))).abs() < 1e-15);
    }

    #[test]
    fn undistort_inverts_distort_across_the_kitti_image() {
        let cam = kitti_like();
        for v in (0..512).step_by(64) {
            for u in (0..1392).step_by(99) {
                let [x, y] = cam.pixel_to_normalized(f64::from(u), f64::from(v)).unwrap();
                let back = cam.normalized_to_pixel(x, y);
                assert!((back[0] - f64::from(u)).abs() < 1e-8 && (back[1] - f64::from(v)).abs() < 1e-8, "({u}, {v})");
                let ray = cam.unproject(f64::from(u), f64::from(v)).unwrap();
                let px = cam.project(ray).unwrap();
                assert!((px[0] - f64::from(u)).abs() < 1e-8);
            }
        }
        assert!(cam.pixel_to_normalized(f64::NAN, 0.0).is_none());
        // The principal point is its own undistortion.
        let c = cam.undistort_pixel(690.0, 233.1966).unwrap();
        assert!((c[0] - 690.0).abs() < 1e-12 && (c[1] - 233.1966).abs() < 1e-12);
    }

    #[test]
    fn column_bearing_is_positive_to_the_left_with_the_derivative_as_sigma() {
        let cam = PinholeCamera::new(500.0, 500.0, 320.0, 240.0, [0.0; 5]).unwrap();
        let (b, s) = cam.column_bearing(320.0 - 500.0, 1.0);
        assert!((b - std::f64::consts::FRAC_PI_4).abs() < 1e-12);
        // ∂β/∂u = −fx/(fx² + du²) = −1/1000 at du = fx.
        assert!((s - 1e-3).abs() < 1e-15);
        let h = 1e-4;
        let num = (cam.column_bearing(-180.0 + h, 1.0).0 - cam.column_bearing(-180.0 - h, 1.0).0) / (2.0 * h);
        assert!((num.abs() - s).abs() < 1e-9);
    }

    #[test]
    fn bad_intrinsics_and_calibration_text_are_errors() {
        assert!(PinholeCamera::new(0.0, 1.0, 0.0, 0.0, [0.0; 5]).is_err());
        assert!(PinholeCamera::new(1.0, 1.0, 0.0, 0.0, [f64::NAN, 0.0, 0.0, 0.0, 0.0]).is_err());
        assert!(PinholeCamera::from_kitti_calib("K_00: 1 2 3\n", 0, false).is_err());
        assert!(PinholeCamera::from_kitti_calib("", 7, false).is_err());
        assert!(PinholeCamera::from_euroc_yaml("intrinsics: [1, 2]\n").is_err());
        let yaml = "camera_model: pinhole\nintrinsics: [458.654, 457.296, 367.215, 248.375] #fu, fv, cu, cv\n\
                    distortion_model: radial-tangential\ndistortion_coefficients: [-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05]\n\
                    resolution: [752, 480]\n";
        assert_eq!(PinholeCamera::from_euroc_yaml(yaml).unwrap(), PinholeCamera::euroc_cam0());
    }
}
