//! A grayscale camera frame of the 2D world: walls of their height, a floor and a ceiling.
//!
//! The camera looks along the x axis of `world_from_camera` with its image plane vertical (no
//! roll or pitch) at `camera_height` above the floor. Each image column `u` is a ray at the
//! bearing of the pinhole model, the same as `vision::PinholeCamera::column_bearing`:
//!
//! ```text
//! β(u) = atan2(cx − u, fx)                       (positive to the left)
//! z = r cos β                                    (depth of a hit at range r along the ray)
//! rows of an object of height H:  cy − fy (H − h_cam)/z  ≤ v ≤  cy + fy h_cam/z
//! ```
//!
//! Every wall and trunk the ray crosses is painted from far to near (so that the wall behind a
//! desk shows above it), in a shade of its own: a Lambert term of the face toward the camera
//! under a fixed horizontal light, `shade = 145 + 75 n·l`, so that two walls meeting at a corner
//! differ. Floor and ceiling are darker and flat. A column is the mean of `supersample` rays
//! across its width, so a corner between two columns falls on the nearer one. No noise: the same
//! world and pose give the same bytes.

use super::world::World;
use nalgebra::Vector2;
use sensorkit_core::camera::PinholeIntrinsics;
use sensorkit_core::error::{Error, Result};
use sensorkit_core::geometry::{ray_circle_intersection, Point2, Pose2};

/// Parameters of [`render_camera_frame`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CameraRenderParams {
    /// Intrinsics (px). Default fx = fy = 200, principal point at the image centre (a 77° view).
    pub intrinsics: PinholeIntrinsics,
    /// Image width (px). Default 320.
    pub width: usize,
    /// Image height (px). Default 240.
    pub height: usize,
    /// Height of the optical centre above the floor (m). Default 1.0.
    pub camera_height: f64,
    /// Height of walls without one, and of tree trunks (m). Default 3.0.
    pub default_height: f64,
    /// Rays per column (≥ 1). Default 4.
    pub supersample: usize,
    /// Gray level of the floor. Default 40.
    pub floor_shade: u8,
    /// Gray level of the ceiling (or the sky). Default 60.
    pub ceiling_shade: u8,
}

impl Default for CameraRenderParams {
    fn default() -> Self {
        CameraRenderParams {
            intrinsics: PinholeIntrinsics { fx: 200.0, fy: 200.0, cx: 159.5, cy: 119.5 },
            width: 320,
            height: 240,
            camera_height: 1.0,
            default_height: 3.0,
            supersample: 4,
            floor_shade: 40,
            ceiling_shade: 60,
        }
    }
}

impl CameraRenderParams {
    /// The bearing of column `u`: `atan2(cx − u, fx)` (radians, positive to the left).
    pub fn column_bearing(&self, u: f64) -> f64 {
        (self.intrinsics.cx - u).atan2(self.intrinsics.fx)
    }

    /// The column of bearing `beta` (|β| < π/2): `cx − fx tan β`.
    pub fn bearing_column(&self, beta: f64) -> f64 {
        self.intrinsics.cx - self.intrinsics.fx * beta.tan()
    }
}

/// A rendered frame: row-major gray levels, `width × height`.
#[derive(Debug, Clone, PartialEq)]
pub struct CameraFrame {
    /// Image width (px).
    pub width: usize,
    /// Image height (px).
    pub height: usize,
    /// Gray levels, row by row from the top.
    pub pixels: Vec<u8>,
    /// The camera's pose (x along the optical axis).
    pub world_from_camera: Pose2,
}

/// The direction of the light in the Lambert term (unit, horizontal).
const LIGHT_ANGLE_DEG: f64 = 20.0;

/// Everything a ray crosses: (range, height, shade).
fn hits(world: &World, origin: &Point2, dir: &Vector2<f64>, default_height: f64) -> Vec<(f64, f64, f64)> {
    let light = Vector2::new(LIGHT_ANGLE_DEG.to_radians().cos(), LIGHT_ANGLE_DEG.to_radians().sin());
    let shade = |normal: Vector2<f64>| {
        let n = if normal.dot(dir) > 0.0 { -normal } else { normal };
        145.0 + 75.0 * n.dot(&light) / n.norm().max(1e-300)
    };
    let mut out = Vec::new();
    for p in &world.polygons {
        let h = p.height.or(world.ceiling_height).unwrap_or(default_height);
        for e in p.edge_iter() {
            if let Some(r) = e.ray_intersection(origin, dir) {
                let d = e.end - e.start;
                out.push((r, h, shade(Vector2::new(-d.y, d.x))));
            }
        }
    }
    for l in world.landmarks.iter().filter(|l| l.radius > 0.0) {
        if let Some(r) = ray_circle_intersection(origin, dir, &l.position, l.radius) {
            out.push((r, default_height, shade(origin + dir * r - l.position)));
        }
    }
    out.retain(|h| h.0 > 0.0 && h.0.is_finite());
    out.sort_by(|a, b| b.0.total_cmp(&a.0));
    out
}

/// Renders the camera at `world_from_camera` (module docs).
///
/// # Errors
/// `InvalidInput` for an empty image, non-finite intrinsics or pose, a camera height outside
/// (0, default height), or `supersample` of 0.
pub fn render_camera_frame(
    world: &World,
    world_from_camera: &Pose2,
    params: &CameraRenderParams,
) -> Result<CameraFrame> {
    let k = params.intrinsics;
    let ok = params.width > 0
        && params.height > 0
        && params.supersample > 0
        && k.fx > 0.0
        && k.fy > 0.0
        && [k.fx, k.fy, k.cx, k.cy].iter().all(|v| v.is_finite())
        && world_from_camera.is_finite()
        && params.camera_height > 0.0
        && params.camera_height < params.default_height;
    if !ok {
        return Err(Error::invalid(format!("camera rendering parameters out of range: {params:?}")));
    }
    let (w, h, s) = (params.width, params.height, params.supersample);
    let origin = Point2::new(world_from_camera.x, world_from_camera.y);
    let mut sums = vec![0.0f64; w * h];
    let mut column = vec![0.0f64; h];
    for u in 0..w {
        for sub in 0..s {
            let uu = u as f64 + (sub as f64 + 0.5) / s as f64 - 0.5;
            let beta = params.column_bearing(uu);
            let a = world_from_camera.theta + beta;
            let dir = Vector2::new(a.cos(), a.sin());
            for (v, c) in column.iter_mut().enumerate() {
                *c = if (v as f64) < k.cy { f64::from(params.ceiling_shade) } else { f64::from(params.floor_shade) };
            }
            for (r, height, shade) in hits(world, &origin, &dir, params.default_height) {
                let z = r * beta.cos();
                let top = k.cy - k.fy * (height - params.camera_height) / z;
                let bottom = k.cy + k.fy * params.camera_height / z;
                let (first, last) = (top.ceil().max(0.0), bottom.floor().min((h - 1) as f64));
                if first <= last {
                    column[first as usize..=last as usize].iter_mut().for_each(|c| *c = shade);
                }
            }
            for (v, c) in column.iter().enumerate() {
                sums[v * w + u] += c;
            }
        }
    }
    let pixels = sums.iter().map(|v| (v / s as f64).round().clamp(0.0, 255.0) as u8).collect();
    Ok(CameraFrame { width: w, height: h, pixels, world_from_camera: *world_from_camera })
}

/// The true corners of `world` that the camera sees: `(corner, bearing)` for each corner inside
/// the image's columns and in line of sight: nothing at least as high as the camera stands
/// between (within 1 cm of the corner), so that a corner behind a desk, whose edge shows above
/// it, is in view. A place is one corner, even where [`World::corners`] lists two (the two sides
/// of a T-junction).
pub fn visible_corners(world: &World, world_from_camera: &Pose2, params: &CameraRenderParams) -> Vec<(Point2, f64)> {
    let origin = Point2::new(world_from_camera.x, world_from_camera.y);
    let mut places: Vec<Point2> = Vec::new();
    for c in world.corners() {
        if !places.iter().any(|p| (p - c.position).norm() < 1e-9) {
            places.push(c.position);
        }
    }
    places
        .into_iter()
        .filter_map(|position| {
            let d = position - origin;
            let dist = d.norm();
            let beta = sensorkit_core::angle::angle_diff(d.y.atan2(d.x), world_from_camera.theta);
            let u = params.bearing_column(beta);
            let in_view = beta.abs() < std::f64::consts::FRAC_PI_2 && u >= -0.5 && u <= params.width as f64 - 0.5;
            let dir = d / dist;
            let blocks = |&(r, height, _): &(f64, f64, f64)| r < dist - 0.01 && height >= params.camera_height;
            let seen = !hits(world, &origin, &dir, params.default_height).iter().any(blocks);
            (dist > 0.0 && in_view && seen).then_some((position, beta))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Polygon;

    fn room() -> World {
        let corners = vec![Point2::new(0.0, 0.0), Point2::new(6.0, 0.0), Point2::new(6.0, 4.0), Point2::new(0.0, 4.0)];
        World { polygons: vec![Polygon::room(corners, Some(2.5))], landmarks: vec![], ceiling_height: Some(2.5) }
    }

    #[test]
    fn a_wall_straight_ahead_spans_the_rows_of_its_height_and_depth() {
        // Facing the east wall 4 m away from (2, 2): rows cy − 200·1.5/4 = 44.5 … cy + 200/4 = 169.5.
        let f = render_camera_frame(&room(), &Pose2::new(2.0, 2.0, 0.0), &CameraRenderParams::default()).unwrap();
        let at = |u: usize, v: usize| f.pixels[v * f.width + u];
        // The east wall's face toward the camera has its normal along −x: shade 145 − 75 cos 20°.
        let wall = (145.0 - 75.0 * 20f64.to_radians().cos()).round() as u8;
        assert_eq!(at(160, 120), wall);
        assert_eq!(at(160, 45), wall);
        assert_eq!(at(160, 44), 60, "ceiling above the wall's top");
        assert_eq!(at(160, 169), wall);
        assert_eq!(at(160, 170), 40, "floor below its foot");
    }

    #[test]
    fn the_same_pose_gives_the_same_frame_and_bad_parameters_are_errors() {
        let p = CameraRenderParams::default();
        let a = render_camera_frame(&room(), &Pose2::new(1.0, 1.0, 0.5), &p).unwrap();
        let b = render_camera_frame(&room(), &Pose2::new(1.0, 1.0, 0.5), &p).unwrap();
        assert_eq!(a, b);
        assert_eq!(a.pixels.len(), 320 * 240);
        for bad in [
            CameraRenderParams { width: 0, ..p },
            CameraRenderParams { supersample: 0, ..p },
            CameraRenderParams { camera_height: -1.0, ..p },
        ] {
            assert!(render_camera_frame(&room(), &Pose2::identity(), &bad).is_err());
        }
        assert!(render_camera_frame(&room(), &Pose2::new(f64::NAN, 0.0, 0.0), &p).is_err());
    }

    #[test]
    fn columns_and_bearings_are_inverse_and_corners_behind_the_camera_are_not_visible() {
        let p = CameraRenderParams::default();
        for u in [0.0, 37.25, 159.5, 319.0] {
            assert!((p.bearing_column(p.column_bearing(u)) - u).abs() < 1e-9);
        }
        // From (2, 2) facing east the two east corners are in view, at ±atan(2/4).
        let seen = visible_corners(&room(), &Pose2::new(2.0, 2.0, 0.0), &p);
        assert_eq!(seen.len(), 2, "{seen:?}");
        for (c, beta) in seen {
            assert!((c.x - 6.0).abs() < 1e-12);
            assert!((beta.abs() - 0.5f64.atan()).abs() < 1e-12);
        }
    }
}
