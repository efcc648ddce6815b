//! Overlays: an RGB canvas over a grayscale image, with pixels, line segments and circles,
//! for `--overlay FILE.png` and figures.

use super::hough_lines::ImageLine;
use super::hough_segments::ImageSegment;
use super::image::ImageView;
use super::keypoint::Keypoint;
use super::vertical::VerticalEdge;

/// An 8-bit RGB image, row-major, three bytes per pixel.
#[derive(Debug, Clone, PartialEq)]
pub struct RgbCanvas {
    /// Width in pixels.
    pub width: usize,
    /// Height in pixels.
    pub height: usize,
    /// `3 · width · height` bytes, RGB.
    pub data: Vec<u8>,
}

impl RgbCanvas {
    /// The gray image as RGB, darkened by `dim` ∈ [0, 1] (1 keeps it) so that overlays stand out.
    pub fn from_gray(img: ImageView<'_, u8>, dim: f64) -> Self {
        let dim = if dim.is_finite() { dim.clamp(0.0, 1.0) } else { 1.0 };
        let mut data = Vec::with_capacity(3 * img.width() * img.height());
        for y in 0..img.height() {
            for &v in img.row(y) {
                let g = (f64::from(v) * dim).round() as u8;
                data.extend_from_slice(&[g, g, g]);
            }
        }
        RgbCanvas { width: img.width(), height: img.height(), data }
    }

    /// Sets pixel (x, y) when it is inside the canvas.
    pub fn put(&mut self, x: i64, y: i64, rgb: [u8; 3]) {
        if x >= 0 && y >= 0 && (x as usize) < self.width && (y as usize) < self.height {
            let i = 3 * (y as usize * self.width + x as usize);
            self.data[i..i + 3].copy_from_slice(&rgb);
        }
    }

    /// A segment from `a` to `b` (pixel coordinates), `thickness` pixels wide, clipped to the
    /// canvas. Non-finite end points draw nothing.
    pub fn line(&mut self, a: [f64; 2], b: [f64; 2], rgb: [u8; 3], thickness: usize) {
        if !(a.iter().chain(&b).all(|v| v.is_finite())) {
            return;
        }
        let len = ((b[0] - a[0]).hypot(b[1] - a[1])).min(1e5);
        let steps = (len.ceil() as usize).max(1);
        let r = thickness.saturating_sub(1) as i64 / 2;
        for i in 0..=steps {
            let t = i as f64 / steps as f64;
            let x = (a[0] + t * (b[0] - a[0])).round() as i64;
            let y = (a[1] + t * (b[1] - a[1])).round() as i64;
            for dy in -r..=r {
                for dx in -r..=r {
                    self.put(x + dx, y + dy, rgb);
                }
            }
        }
    }

    /// Marks keypoints: a circle of radius max(3, size / 2) px traced with ⌈8r⌉ points, and the
    /// centre pixel (the `--overlay` of `sensorkit features`).
    pub fn mark_keypoints(&mut self, keypoints: &[Keypoint], rgb: [u8; 3]) {
        for k in keypoints {
            let r = f64::from((k.size / 2.0).max(3.0));
            if !(r.is_finite() && k.x.is_finite() && k.y.is_finite()) {
                continue;
            }
            let steps = ((8.0 * r).ceil() as usize).min(100_000);
            for s in 0..steps {
                let a = s as f64 / steps as f64 * std::f64::consts::TAU;
                self.put(
                    (f64::from(k.x) + r * a.cos()).round() as i64,
                    (f64::from(k.y) + r * a.sin()).round() as i64,
                    rgb,
                );
            }
            self.put(k.x.round() as i64, k.y.round() as i64, rgb);
        }
    }

    /// Draws each Hough line `x cos θ + y sin θ = ρ` across the whole canvas, `thickness` px wide
    /// (the `--overlay` of `sensorkit image-lines`).
    pub fn mark_lines(&mut self, lines: &[ImageLine], rgb: [u8; 3], thickness: usize) {
        let reach = 2.0 * (self.width + self.height) as f64;
        for l in lines {
            let (ct, st) = (l.theta.cos(), l.theta.sin());
            let (x0, y0) = (l.rho * ct, l.rho * st);
            self.line([x0 - reach * st, y0 + reach * ct], [x0 + reach * st, y0 - reach * ct], rgb, thickness);
        }
    }

    /// Draws each segment from its start to its end pixel, `thickness` px wide.
    pub fn mark_segments(&mut self, segments: &[ImageSegment], rgb: [u8; 3], thickness: usize) {
        for s in segments {
            let a = [f64::from(s.start[0]), f64::from(s.start[1])];
            let b = [f64::from(s.end[0]), f64::from(s.end[1])];
            self.line(a, b, rgb, thickness);
        }
    }

    /// Draws the polyline of each vertical edge (in the distorted image), `thickness` px wide.
    pub fn mark_vertical_edges(&mut self, edges: &[VerticalEdge], rgb: [u8; 3], thickness: usize) {
        for e in edges {
            for seg in e.polyline.windows(2) {
                self.line(seg[0], seg[1], rgb, thickness);
            }
        }
    }

    /// A circle outline of radius `r` around `c`.
    pub fn circle(&mut self, c: [f64; 2], r: f64, rgb: [u8; 3]) {
        if !(c[0].is_finite() && c[1].is_finite() && r.is_finite() && r >= 0.0) {
            return;
        }
        let n = ((2.0 * std::f64::consts::PI * r).ceil() as usize).clamp(8, 10_000);
        for i in 0..n {
            let a = 2.0 * std::f64::consts::PI * i as f64 / n as f64;
            self.put((c[0] + r * a.cos()).round() as i64, (c[1] + r * a.sin()).round() as i64, rgb);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::GrayImage;

    #[test]
    fn a_line_colours_its_pixels_and_clips_at_the_border() {
        let img = GrayImage::filled(10, 5, 100);
        let mut c = RgbCanvas::from_gray(img.view(), 0.5);
        assert_eq!(&c.data[0..3], &[50, 50, 50]);
        c.line([-5.0, 2.0], [20.0, 2.0], [255, 0, 0], 1);
        for x in 0..10 {
            assert_eq!(&c.data[3 * (2 * 10 + x)..3 * (2 * 10 + x) + 3], &[255, 0, 0]);
        }
        assert_eq!(&c.data[3 * 10..3 * 10 + 3], &[50, 50, 50]);
        c.line([f64::NAN, 0.0], [1.0, 1.0], [0, 255, 0], 3);
        c.circle([5.0, 2.0], 2.0, [0, 0, 255]);
        assert_eq!(&c.data[3 * (2 * 10 + 7)..3 * (2 * 10 + 7) + 3], &[0, 0, 255]);
    }

    #[test]
    fn hough_lines_cross_the_canvas_and_segments_stop_at_their_ends() {
        let img = GrayImage::filled(10, 6, 0);
        let mut c = RgbCanvas::from_gray(img.view(), 1.0);
        // x = 3 (θ = 0, ρ = 3): the whole column 3, top to bottom.
        c.mark_lines(&[ImageLine { rho: 3.0, theta: 0.0, votes: 1 }], [255, 0, 0], 1);
        assert!((0..6).all(|y| c.data[3 * (y * 10 + 3)] == 255));
        assert_eq!(c.data.iter().filter(|&&v| v == 255).count(), 6);
        let mut c = RgbCanvas::from_gray(img.view(), 1.0);
        c.mark_segments(&[ImageSegment { start: [1, 1], end: [4, 1] }], [0, 255, 0], 1);
        assert!((1..=4).all(|x| c.data[3 * (10 + x) + 1] == 255) && c.data[3 * (10 + 5) + 1] == 0);
    }

    #[test]
    fn keypoint_marks_trace_a_circle_of_at_least_three_pixels_and_the_centre() {
        let img = GrayImage::filled(20, 20, 0);
        let mut c = RgbCanvas::from_gray(img.view(), 1.0);
        let red = [255, 40, 40];
        c.mark_keypoints(&[Keypoint::new(10.0, 10.0, 1.0, 0.0), Keypoint::new(f32::NAN, 1.0, 1.0, 4.0)], red);
        let at = |x: usize, y: usize| &c.data[3 * (y * 20 + x)..3 * (y * 20 + x) + 3];
        assert_eq!(at(10, 10), &red, "centre");
        assert_eq!(at(13, 10), &red, "radius 3 for a size-0 keypoint");
        assert_eq!(at(10, 7), &red);
        assert_eq!(at(12, 10), &[0, 0, 0], "inside the circle stays");
    }
}
