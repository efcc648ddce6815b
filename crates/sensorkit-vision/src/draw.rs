//! Overlays: an RGB canvas over a grayscale image, with pixels, line segments and circles,
//! for `--overlay FILE.png` and figures.

use super::image::ImageView;
use super::keypoint::Keypoint;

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
}
