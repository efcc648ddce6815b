//! Vertical edges as bearings: near-vertical image lines (door frames, wall corners, pillars)
//! become bearing-only landmarks for localization and SLAM.
//!
//! A vertical world edge seen by a camera whose image plane is vertical (no roll or pitch)
//! is a vertical image line after undistortion, at column `u`, and its bearing in the camera's
//! horizontal plane is `β = atan2(cx − u, fx)` (positive to the left, REP 103 yaw for a camera
//! looking along x). The edge pixels are first undistorted to the ideal pixels of the same
//! intrinsics (so that lines curved by the lens become straight), then voted in a Hough grid
//! limited to θ ∈ [−tilt, tilt] around vertical. Each line's column is taken at the principal
//! row, `u = (ρ − cy sin θ)/cos θ`, and its σ is the column σ mapped through the bearing:
//! `σ_β = fx/(fx² + (cx − u)²) · σ_u`.

use super::camera::PinholeCamera;
use super::hough_lines::{hough_lines_points, HoughLinesParams};
use super::image::ImageView;
use sensorkit_core::error::{Error, Result};

/// Parameters of [`vertical_edges`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VerticalEdgeParams {
    /// Largest tilt of a line from vertical (radians, in (0, π/4]). Default 3°.
    pub max_tilt: f64,
    /// Angle resolution of the vote (radians, > 0). Default 0.5°.
    pub theta: f64,
    /// Column resolution of the vote (pixels, > 0). Default 1.
    pub rho: f64,
    /// A vertical edge needs more than this many edge pixels on its line. Default 60 (a
    /// 480-row image; [`VerticalEdgeParams::for_image_height`] scales it).
    pub threshold: usize,
    /// σ of a line's column in pixels, for the bearing σ (> 0). Default 1.
    pub pixel_sigma: f64,
    /// Two edges closer than this many pixels (at the principal row) are one: the weaker is
    /// dropped. Default 6.
    pub min_separation: f64,
    /// At most this many edges, strongest first. Default 40.
    pub max_edges: usize,
    /// Shortest vertical extent of an edge's longest run of pixels (pixels, ≥ 0). Default 40.
    pub min_length: f64,
    /// Largest gap in rows inside a run (pixels, ≥ 0). Default 8.
    pub max_gap: f64,
}

impl Default for VerticalEdgeParams {
    /// The parameters of a 480-row (VGA) image: [`VerticalEdgeParams::for_image_height`]`(480)`.
    fn default() -> Self {
        VerticalEdgeParams::for_image_height(480)
    }
}

impl VerticalEdgeParams {
    /// The parameters for an image of `height` rows: the lengths scale with the height, so that an
    /// edge must span the same fraction of the frame whatever its resolution (a vertical world
    /// edge of height `H` at depth `z` spans `fy H / z` rows, and `fy` grows with the height for
    /// one field of view):
    ///
    /// ```text
    /// threshold = round(height / 8)   (votes: 60 at 480 rows, 30 at 240)
    /// min_length = height / 12        (40 px at 480 rows)
    /// max_gap = height / 60           (8 px at 480 rows)
    /// ```
    ///
    /// The angles, the 1-px column resolution and σ, and the 6-px separation do not depend on it.
    pub fn for_image_height(height: usize) -> Self {
        let h = height as f64;
        VerticalEdgeParams {
            max_tilt: 3f64.to_radians(),
            theta: 0.5f64.to_radians(),
            rho: 1.0,
            threshold: (h / 8.0).round() as usize,
            pixel_sigma: 1.0,
            min_separation: 6.0,
            max_edges: 40,
            min_length: h / 12.0,
            max_gap: h / 60.0,
        }
    }

    /// Errors when a parameter is out of range.
    pub fn validate(&self) -> Result<()> {
        let ok = self.max_tilt.is_finite()
            && self.max_tilt > 0.0
            && self.max_tilt <= std::f64::consts::FRAC_PI_4
            && self.theta.is_finite()
            && self.theta > 0.0
            && self.rho.is_finite()
            && self.rho > 0.0
            && self.pixel_sigma.is_finite()
            && self.pixel_sigma > 0.0
            && self.min_separation.is_finite()
            && self.min_separation >= 0.0
            && self.min_length.is_finite()
            && self.min_length >= 0.0
            && self.max_gap.is_finite()
            && self.max_gap >= 0.0;
        if ok {
            Ok(())
        } else {
            Err(Error::invalid(format!("vertical edge parameters out of range: {self:?}")))
        }
    }
}

/// One vertical edge.
#[derive(Debug, Clone, PartialEq)]
pub struct VerticalEdge {
    /// Column of the undistorted line at the principal row (pixels).
    pub u: f64,
    /// `atan2(cx − u, fx)` (radians, positive to the left).
    pub bearing: f64,
    /// σ of the bearing (radians).
    pub sigma: f64,
    /// Edge pixels in the edge's run (its longest stretch of pixels on the line with gaps of at
    /// most `max_gap` rows).
    pub votes: u32,
    /// The undistorted line `x cos θ + y sin θ = ρ`: θ (radians, near 0).
    pub theta: f64,
    /// ρ of the undistorted line (pixels).
    pub rho: f64,
    /// The supporting extent of the line in the original (distorted) image, as a polyline.
    pub polyline: Vec<[f64; 2]>,
}

/// The output of [`vertical_edges`].
#[derive(Debug, Clone, PartialEq, Default)]
pub struct VerticalEdgesResult {
    /// Edges, in the order of their Hough votes (most first).
    pub edges: Vec<VerticalEdge>,
}

/// Near-vertical lines of a binary edge image (non-zero = edge) as bearings (module docs).
///
/// An empty image gives no edges; out-of-range parameters are [`Error::InvalidInput`].
pub fn vertical_edges(
    edges: ImageView<'_, u8>,
    camera: &PinholeCamera,
    params: &VerticalEdgeParams,
) -> Result<VerticalEdgesResult> {
    params.validate()?;
    let (w, h) = (edges.width(), edges.height());
    let (mut xs, mut ys) = (Vec::new(), Vec::new());
    let distorted = !camera.distortion.is_zero();
    for y in 0..h {
        for (x, &v) in edges.row(y).iter().enumerate() {
            if v == 0 {
                continue;
            }
            let p = if distorted { camera.undistort_pixel(x as f64, y as f64) } else { Some([x as f64, y as f64]) };
            if let Some([u, v]) = p {
                xs.push(u as f32);
                ys.push(v as f32);
            }
        }
    }
    if xs.is_empty() {
        return Ok(VerticalEdgesResult::default());
    }
    let hough = HoughLinesParams {
        rho: params.rho,
        theta: params.theta,
        threshold: params.threshold,
        min_theta: -params.max_tilt,
        max_theta: params.max_tilt + 0.5 * params.theta,
        max_lines: usize::MAX,
    };
    let found = hough_lines_points(&xs, &ys, w, h, &hough)?;
    let k = camera.intrinsics;
    let mut out: Vec<VerticalEdge> = Vec::new();
    // Strongest lines first; each candidate's run decides whether it is an edge.
    for line in found.lines {
        let (c, s) = (line.theta.cos(), line.theta.sin());
        let u = (line.rho - k.cy * s) / c;
        if out.iter().any(|e| (e.u - u).abs() < params.min_separation) {
            continue;
        }
        // The supporting run: rows of the points within 1.5 px of the line, and the longest
        // stretch of them without a gap of more than `max_gap` rows.
        let mut rows: Vec<f64> = xs
            .iter()
            .zip(&ys)
            .map(|(&x, &y)| (f64::from(x), f64::from(y)))
            .filter(|(x, y)| (x * c + y * s - line.rho).abs() <= 1.5)
            .map(|(_, y)| y)
            .collect();
        rows.sort_by(f64::total_cmp);
        let (mut best, mut start) = ((0usize, 0usize), 0usize);
        for i in 0..rows.len() {
            if i > 0 && rows[i] - rows[i - 1] > params.max_gap {
                start = i;
            }
            if i + 1 - start > best.1 + 1 - best.0 {
                best = (start, i);
            }
        }
        if rows.is_empty() || rows[best.1] - rows[best.0] < params.min_length {
            continue;
        }
        let (y_min, y_max) = (rows[best.0], rows[best.1]);
        let support = (best.1 + 1 - best.0) as u32;
        let (bearing, sigma) = camera.column_bearing(u, params.pixel_sigma);
        let mut polyline = Vec::new();
        let steps = 16;
        for i in 0..=steps {
            let y = y_min + (y_max - y_min) * i as f64 / steps as f64;
            let x = (line.rho - y * s) / c;
            polyline.push(camera.normalized_to_pixel((x - k.cx) / k.fx, (y - k.cy) / k.fy));
        }
        out.push(VerticalEdge { u, bearing, sigma, votes: support, theta: line.theta, rho: line.rho, polyline });
        if out.len() >= params.max_edges {
            break;
        }
    }
    Ok(VerticalEdgesResult { edges: out })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{canny, CannyParams, GrayImage, Image};

    #[test]
    fn a_door_frame_gives_two_bearings_on_either_side_of_the_axis() {
        // Two vertical steps at columns 100 and 220 in a 320 × 240 image, cx = 160.
        let img: GrayImage = Image::from_fn(320, 240, |x, _| if (100..220).contains(&x) { 200 } else { 40 });
        let e = canny(img.view(), &CannyParams::default()).unwrap();
        let cam = PinholeCamera::new(300.0, 300.0, 160.0, 120.0, [0.0; 5]).unwrap();
        let r = vertical_edges(e.edges.view(), &cam, &VerticalEdgeParams::default()).unwrap();
        assert_eq!(r.edges.len(), 2, "{:?}", r.edges.iter().map(|e| e.u).collect::<Vec<_>>());
        let mut us: Vec<f64> = r.edges.iter().map(|e| e.u).collect();
        us.sort_by(f64::total_cmp);
        // Canny puts the step's edge on one of the two columns around it.
        assert!((us[0] - 99.5).abs() <= 1.0 && (us[1] - 219.5).abs() <= 1.0, "{us:?}");
        for e in &r.edges {
            let want = (160.0 - e.u).atan2(300.0);
            assert!((e.bearing - want).abs() < 1e-12);
            assert!(e.sigma > 0.0 && e.sigma <= 1.0 / 300.0 + 1e-12);
            assert!(e.votes >= 200);
        }
        let left = r.edges.iter().find(|e| e.u < 160.0).unwrap();
        assert!(left.bearing > 0.0, "left of the axis is a positive bearing");
    }

    #[test]
    fn a_distorted_vertical_line_is_found_after_undistortion() {
        // Draw the distorted image of the ideal vertical line u = 500 of the EuRoC camera.
        let cam = PinholeCamera::euroc_cam0();
        let k = cam.intrinsics;
        let mut img = GrayImage::new(752, 480);
        for i in 0..4000 {
            let y = -50.0 + 580.0 * f64::from(i) / 4000.0;
            let [u, v] = cam.normalized_to_pixel((500.0 - k.cx) / k.fx, (y - k.cy) / k.fy);
            if u >= 0.0 && v >= 0.0 && u < 751.5 && v < 479.5 {
                img.set(u.round() as usize, v.round() as usize, 255);
            }
        }
        let r = vertical_edges(img.view(), &cam, &VerticalEdgeParams::default()).unwrap();
        assert!(!r.edges.is_empty());
        assert!((r.edges[0].u - 500.0).abs() < 1.0, "{}", r.edges[0].u);
        // Without undistortion the curved line is weaker (spread over several cells).
        let ideal = PinholeCamera { distortion: Default::default(), ..cam };
        let plain = vertical_edges(img.view(), &ideal, &VerticalEdgeParams::default()).unwrap();
        assert!(plain.edges.first().is_none_or(|e| e.votes < r.edges[0].votes));
    }

    #[test]
    fn empty_input_gives_nothing_and_bad_parameters_are_errors() {
        let cam = PinholeCamera::new(300.0, 300.0, 160.0, 120.0, [0.0; 5]).unwrap();
        let r = vertical_edges(GrayImage::new(0, 0).view(), &cam, &VerticalEdgeParams::default()).unwrap();
        assert!(r.edges.is_empty());
        let img = GrayImage::new(4, 4);
        for p in [
            VerticalEdgeParams { max_tilt: 0.0, ..Default::default() },
            VerticalEdgeParams { pixel_sigma: -1.0, ..Default::default() },
            VerticalEdgeParams { theta: f64::NAN, ..Default::default() },
        ] {
            assert!(vertical_edges(img.view(), &cam, &p).is_err());
        }
    }
}
