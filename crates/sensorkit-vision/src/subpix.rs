//! Sub-pixel corner refinement, OpenCV's `cornerSubPix`.
//!
//! At a true corner `q`, every image gradient `g_i` at a nearby point `p_i` is orthogonal to
//! `p_i − q` (inside a flat region g = 0; on an edge through q, g ⊥ the edge). Minimizing
//! `Σ w_i (g_iᵀ (p_i − q))²` over `q` gives the 2×2 system
//! ```text
//! (Σ w_i g_i g_iᵀ) q = Σ w_i g_i g_iᵀ p_i
//! ```
//! solved repeatedly on a `(2·half_window + 1)²` patch resampled bilinearly around the current
//! estimate (border replicated), with Gaussian weights `w = exp(−(dx/half)² − (dy/half)²)` and
//! central-difference gradients, until the step is below `epsilon` or `max_iterations` is
//! reached. A corner that moves farther than the half window keeps its start position.

use super::ImageView;
use sensorkit_core::error::{Error, Result};

/// Parameters of [`refine_corners`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SubPixParams {
    /// Half the side of the search window, pixels (default 5: an 11×11 window).
    pub half_window: usize,
    /// Half the side of the dead zone in the middle of the window that is left out of the sums,
    /// or `None` for no dead zone (the default; OpenCV's `(−1, −1)`).
    pub zero_zone: Option<usize>,
    /// Maximum iterations per corner, 1…100 (default 30).
    pub max_iterations: usize,
    /// Stop when the update is shorter than this, pixels (default 0.01).
    pub epsilon: f64,
}

impl Default for SubPixParams {
    fn default() -> Self {
        Self { half_window: 5, zero_zone: None, max_iterations: 30, epsilon: 0.01 }
    }
}

/// Refines corner positions `(x, y)` to sub-pixel accuracy; returns one position per input.
///
/// # Errors
/// `InvalidInput` for a zero half window, a dead zone not smaller than the window, zero
/// iterations, a negative or non-finite epsilon, or a non-finite start position.
pub fn refine_corners(image: ImageView<'_, u8>, corners: &[[f32; 2]], params: &SubPixParams) -> Result<Vec<[f32; 2]>> {
    let half = params.half_window;
    if half == 0 || half > 100 {
        return Err(Error::invalid(format!("sub-pixel half window {half} must be 1…100")));
    }
    if params.zero_zone.is_some_and(|z| z >= half) {
        return Err(Error::invalid("sub-pixel dead zone must be smaller than the half window"));
    }
    if params.max_iterations == 0 {
        return Err(Error::invalid("sub-pixel refinement needs at least one iteration"));
    }
    if !(params.epsilon >= 0.0 && params.epsilon.is_finite()) {
        return Err(Error::invalid(format!("sub-pixel epsilon {} must be finite and ≥ 0", params.epsilon)));
    }
    if let Some(c) = corners.iter().find(|c| !(c[0].is_finite() && c[1].is_finite())) {
        return Err(Error::invalid(format!("corner ({}, {}) is not finite", c[0], c[1])));
    }
    if image.is_empty() {
        return Ok(corners.to_vec());
    }
    let n = 2 * half + 1;
    let weights: Vec<f32> = (0..n * n)
        .map(|k| {
            let (i, j) = ((k / n) as f32 - half as f32, (k % n) as f32 - half as f32);
            let (y, x) = (i / half as f32, j / half as f32);
            let zero = params.zero_zone.is_some_and(|z| (i.abs() as usize) <= z && (j.abs() as usize) <= z);
            if zero {
                0.0
            } else {
                (-y * y).exp() * (-x * x).exp()
            }
        })
        .collect();
    let eps2 = params.epsilon * params.epsilon;
    let iterations = params.max_iterations.min(100);
    let mut patch = vec![0.0f32; (n + 2) * (n + 2)];
    let (w, h) = (image.width() as f32, image.height() as f32);
    Ok(corners
        .iter()
        .map(|&start| {
            let mut c = [f64::from(start[0]), f64::from(start[1])];
            for _ in 0..iterations {
                sample_patch(image, c, n + 2, &mut patch);
                let (mut a, mut b, mut cc, mut b1, mut b2) = (0.0f64, 0.0, 0.0, 0.0, 0.0);
                for i in 0..n {
                    let py = i as f64 - half as f64;
                    for j in 0..n {
                        let m = f64::from(weights[i * n + j]);
                        let at = |di: usize, dj: usize| f64::from(patch[(i + di) * (n + 2) + j + dj]);
                        let gx = at(1, 2) - at(1, 0);
                        let gy = at(2, 1) - at(0, 1);
                        let (gxx, gxy, gyy) = (gx * gx * m, gx * gy * m, gy * gy * m);
                        let px = j as f64 - half as f64;
                        a += gxx;
                        b += gxy;
                        cc += gyy;
                        b1 += gxx * px + gxy * py;
                        b2 += gxy * px + gyy * py;
                    }
                }
                let det = a * cc - b * b;
                if det.abs() <= f64::EPSILON * f64::EPSILON {
                    break;
                }
                let next = [c[0] + (cc * b1 - b * b2) / det, c[1] + (a * b2 - b * b1) / det];
                let step2 = (next[0] - c[0]).powi(2) + (next[1] - c[1]).powi(2);
                c = next;
                if c[0] < 0.0 || c[0] >= f64::from(w) || c[1] < 0.0 || c[1] >= f64::from(h) || step2 <= eps2 {
                    break;
                }
            }
            let moved =
                (c[0] - f64::from(start[0])).abs() > half as f64 || (c[1] - f64::from(start[1])).abs() > half as f64;
            if moved || !(c[0].is_finite() && c[1].is_finite()) {
                start
            } else {
                [c[0] as f32, c[1] as f32]
            }
        })
        .collect())
}

/// The `size × size` patch centred on `c`, bilinear, with the border replicated
/// (OpenCV's `getRectSubPix`).
fn sample_patch(image: ImageView<'_, u8>, c: [f64; 2], size: usize, patch: &mut [f32]) {
    let (w, h) = (image.width() as isize, image.height() as isize);
    let half = (size as f64 - 1.0) / 2.0;
    let (ox, oy) = (c[0] - half, c[1] - half);
    let (fx, fy) = (ox.floor(), oy.floor());
    let (ax, ay) = ((ox - fx) as f32, (oy - fy) as f32);
    let (ix, iy) = (fx as isize, fy as isize);
    let px = |x: isize, y: isize| f32::from(image.row(y.clamp(0, h - 1) as usize)[x.clamp(0, w - 1) as usize]);
    for i in 0..size {
        let y = iy + i as isize;
        for j in 0..size {
            let x = ix + j as isize;
            let top = px(x, y) * (1.0 - ax) + px(x + 1, y) * ax;
            let bottom = px(x, y + 1) * (1.0 - ax) + px(x + 1, y + 1) * ax;
            patch[i * size + j] = top * (1.0 - ay) + bottom * ay;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::GrayImage;

    /// A chessboard corner at (cx, cy), antialiased by 8×8 supersampling.
    fn saddle(cx: f64, cy: f64) -> GrayImage {
        GrayImage::from_fn(41, 41, |x, y| {
            let mut s = 0.0f64;
            for k in 0..64 {
                let (sx, sy) =
                    (x as f64 + ((k % 8) as f64 + 0.5) / 8.0 - 0.5, y as f64 + ((k / 8) as f64 + 0.5) / 8.0 - 0.5);
                s += if (sx < cx) == (sy < cy) { 230.0 } else { 20.0 };
            }
            (s / 64.0).round() as u8
        })
    }

    #[test]
    fn a_chessboard_saddle_is_found_as_opencv_finds_it() {
        // (true corner, what cv2.cornerSubPix 5.1.0 gives on the same image from the same start
        // with window (5, 5), no dead zone, 100 iterations, ε = 1e-4).
        let cases = [
            ((20.3, 19.6), (20.32797, 19.5733)),
            ((20.0, 20.0), (20.000023, 19.999977)),
            ((19.75, 20.4), (19.67203, 20.4267)),
        ];
        for ((cx, cy), (ox, oy)) in cases {
            let img = saddle(cx, cy);
            let start = [[cx.round() as f32 + 1.0, cy.round() as f32 - 1.0]];
            let p = SubPixParams { epsilon: 1e-4, max_iterations: 100, ..Default::default() };
            let got = refine_corners(img.view(), &start, &p).unwrap()[0];
            let (gx, gy) = (f64::from(got[0]), f64::from(got[1]));
            // The method itself is off by up to 0.08 px on this supersampled, u8-rounded corner.
            assert!((gx - cx).abs() < 0.1 && (gy - cy).abs() < 0.1, "{got:?} vs ({cx}, {cy})");
            // OpenCV's bilinear patch is in fixed point and its sums in f32: 0.005 px covers it.
            assert!((gx - ox).abs() < 5e-3 && (gy - oy).abs() < 5e-3, "{got:?} vs OpenCV ({ox}, {oy})");
        }
    }

    #[test]
    fn a_flat_image_leaves_corners_where_they_were() {
        let img = GrayImage::filled(20, 20, 100);
        let start = [[5.5f32, 7.0]];
        assert_eq!(refine_corners(img.view(), &start, &SubPixParams::default()).unwrap(), start.to_vec());
    }

    #[test]
    fn bad_refinement_parameters_are_errors() {
        let img = GrayImage::filled(20, 20, 100);
        let c = [[5.0f32, 5.0]];
        for p in [
            SubPixParams { half_window: 0, ..Default::default() },
            SubPixParams { zero_zone: Some(5), ..Default::default() },
            SubPixParams { max_iterations: 0, ..Default::default() },
            SubPixParams { epsilon: -1.0, ..Default::default() },
        ] {
            assert!(refine_corners(img.view(), &c, &p).is_err(), "{p:?}");
        }
        assert!(refine_corners(img.view(), &[[f32::NAN, 1.0]], &SubPixParams::default()).is_err());
    }
}
