//! The Canny edge detector, OpenCV's `Canny(img, low, high, 3, L2gradient)` pixel for pixel.
//!
//! 1. Gradients: 3×3 Sobel `dx`, `dy` (exact integers) with `BORDER_REPLICATE` — the border
//!    OpenCV's Canny uses, unlike the `BORDER_REFLECT_101` of `cv::Sobel`'s default.
//! 2. Magnitude `m = |dx| + |dy|` (L1) or `m = dx² + dy²` (L2, compared against squared
//!    thresholds, so no square root is taken).
//! 3. Non-maximum suppression along the gradient direction quantised to 0°, 45°, 90°, 135°,
//!    with OpenCV's integer tests: with `tan 22.5° ≈ 13573 / 2¹⁵`, the direction is horizontal
//!    when `|dy|·2¹⁵ < |dx|·13573`, vertical when `|dy|·2¹⁵ > |dx|·(13573 + 2¹⁶)`, diagonal
//!    otherwise; a pixel survives when `m` beats its two neighbours across the edge (strictly
//!    on the left/top side, `≥` on the right/bottom side, strictly on both for diagonals).
//!    Neighbours outside the image have magnitude 0.
//! 4. Hysteresis: survivors with `m > low` are candidates, those with `m > high` seeds; the
//!    edges are the candidates 8-connected to a seed.
//!
//! The kernel runs one row ahead: the gradients of row `y + 1` are computed while row `y` is
//! suppressed, so three magnitude rows stay in L1 cache and no full-size gradient image is
//! stored. The candidate map has a one-pixel frame so that the hysteresis flood fill needs
//! no bounds checks.

use super::filter::{gaussian_blur, GaussianParams};
use super::image::{GrayImage, Image, ImageView};
use sensorkit_core::error::{Error, Result};

/// Parameters of [`canny`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CannyParams {
    /// Hysteresis low threshold on the gradient magnitude (≥ 0). Default 50.
    pub low: f64,
    /// Hysteresis high threshold (≥ 0; swapped with `low` when smaller, as OpenCV). Default 150.
    pub high: f64,
    /// Use `√(dx² + dy²)` instead of `|dx| + |dy|`. Default false (OpenCV's default).
    pub l2_gradient: bool,
    /// Gaussian pre-blur σ in pixels; 0 means none (then the result is OpenCV's `Canny`).
    /// Default 0.
    pub blur_sigma: f64,
}

impl Default for CannyParams {
    fn default() -> Self {
        CannyParams { low: 50.0, high: 150.0, l2_gradient: false, blur_sigma: 0.0 }
    }
}

/// The output of [`canny`]: a binary edge image (255 on edges, 0 elsewhere).
#[derive(Debug, Clone, PartialEq)]
pub struct CannyResult {
    /// Edge map of the input's size: 255 on an edge pixel, 0 elsewhere.
    pub edges: GrayImage,
    /// Number of edge pixels.
    pub n_edges: usize,
}

impl CannyResult {
    /// The edge pixels as `(x, y)`, row by row.
    pub fn edge_pixels(&self) -> Vec<(usize, usize)> {
        let w = self.edges.width();
        let mut out = Vec::with_capacity(self.n_edges);
        for (i, &v) in self.edges.as_slice().iter().enumerate() {
            if v != 0 {
                out.push((i % w, i / w));
            }
        }
        out
    }
}

/// `tan 22.5°` in Q15, OpenCV's `TG22`.
const TG22: i64 = 13573;
/// Map states: a candidate not (yet) reached from a seed, not an edge, an edge.
const CANDIDATE: u8 = 0;
const NONE: u8 = 1;
const EDGE: u8 = 2;

/// Canny edges of an 8-bit image (see the module docs for the algorithm).
///
/// An empty image gives an empty edge map; a negative or non-finite threshold or blur σ is
/// [`Error::InvalidInput`].
///
/// ```
/// use sensorkit::vision::{canny, CannyParams, GrayImage, Image};
/// // A vertical step from 0 to 200 between columns 4 and 5.
/// let img: GrayImage = Image::from_fn(10, 6, |x, _| if x < 5 { 0 } else { 200 });
/// let edges = canny(img.view(), &CannyParams::default())?;
/// assert!(edges.n_edges > 0);
/// assert!(edges.edge_pixels().iter().all(|&(x, _)| x == 4 || x == 5));
/// # Ok::<(), sensorkit::Error>(())
/// ```
pub fn canny(img: ImageView<'_, u8>, params: &CannyParams) -> Result<CannyResult> {
    let CannyParams { low, high, l2_gradient, blur_sigma } = *params;
    for (name, v) in [("low", low), ("high", high), ("blur sigma", blur_sigma)] {
        if !(v.is_finite() && v >= 0.0) {
            return Err(Error::invalid(format!("Canny {name} threshold {v} must be finite and ≥ 0")));
        }
    }
    if blur_sigma > 0.0 {
        let blurred = gaussian_blur(img, &GaussianParams { sigma: blur_sigma, ksize: 0 })?;
        return canny(blurred.view(), &CannyParams { blur_sigma: 0.0, ..*params });
    }
    let (low, high) = if low > high { (high, low) } else { (low, high) };
    let (low, high) = if l2_gradient {
        let (l, h) = (low.min(32767.0), high.min(32767.0));
        ((l * l).floor() as i32, (h * h).floor() as i32)
    } else {
        (low.floor().min(1e9) as i32, high.floor().min(1e9) as i32)
    };
    let (w, h) = (img.width(), img.height());
    if img.is_empty() {
        return Ok(CannyResult { edges: Image::new(w, h), n_edges: 0 });
    }
    let mut map = vec![NONE; (w + 2) * (h + 2)];
    let seeds = suppress(img, low, high, l2_gradient, &mut map);
    hysteresis(&mut map, w + 2, seeds);
    let mut edges = Vec::with_capacity(w * h);
    for y in 0..h {
        let row = &map[(y + 1) * (w + 2) + 1..(y + 1) * (w + 2) + 1 + w];
        edges.extend(row.iter().map(|&m| u8::from(m == EDGE).wrapping_neg()));
    }
    let n_edges = edges.iter().filter(|&&v| v != 0).count();
    Ok(CannyResult { edges: Image::from_vec(w, h, edges)?, n_edges })
}

/// Gradients of row `y` with `BORDER_REPLICATE`: `dx`, `dy` and the magnitude into `mag[1..=w]`
/// (`mag[0]` and `mag[w + 1]` stay 0).
fn gradient_row(
    img: ImageView<'_, u8>,
    y: usize,
    l2: bool,
    scratch: &mut (Vec<i16>, Vec<i16>),
    dx: &mut [i16],
    dy: &mut [i16],
    mag: &mut [i32],
) {
    let (w, h) = (img.width(), img.height());
    let up = img.row(y.saturating_sub(1));
    let mid = img.row(y);
    let down = img.row((y + 1).min(h - 1));
    let (smooth, diff) = scratch;
    // Vertical pass into columns 1..=w; columns 0 and w + 1 replicate the ends.
    for (((s, d), (&u, &m)), &dn) in
        smooth[1..=w].iter_mut().zip(diff[1..=w].iter_mut()).zip(up.iter().zip(mid)).zip(down)
    {
        let (u, m, dn) = (i16::from(u), i16::from(m), i16::from(dn));
        *s = u + 2 * m + dn;
        *d = dn - u;
    }
    smooth[0] = smooth[1];
    smooth[w + 1] = smooth[w];
    diff[0] = diff[1];
    diff[w + 1] = diff[w];
    for ((o, &a), &b) in dx.iter_mut().zip(&smooth[2..]).zip(&smooth[..w]) {
        *o = a - b;
    }
    for (((o, &a), &b), &c) in dy.iter_mut().zip(&diff[..w]).zip(&diff[1..=w]).zip(&diff[2..]) {
        *o = a + 2 * b + c;
    }
    let mag = &mut mag[1..=w];
    if l2 {
        for ((m, &gx), &gy) in mag.iter_mut().zip(dx.iter()).zip(dy.iter()) {
            let (gx, gy) = (i32::from(gx), i32::from(gy));
            *m = gx * gx + gy * gy;
        }
    } else {
        for ((m, &gx), &gy) in mag.iter_mut().zip(dx.iter()).zip(dy.iter()) {
            *m = i32::from(gx).abs() + i32::from(gy).abs();
        }
    }
}

/// Gradient, magnitude and non-maximum suppression of every row into the framed `map`
/// (stride `w + 2`); returns the seeds (map indices of the pixels above `high`), already
/// marked [`EDGE`].
fn suppress(img: ImageView<'_, u8>, low: i32, high: i32, l2: bool, map: &mut [u8]) -> Vec<u32> {
    let (w, h) = (img.width(), img.height());
    let stride = w + 2;
    let mut scratch = (vec![0i16; w + 2], vec![0i16; w + 2]);
    // Rolling rows: magnitude of rows y − 1, y, y + 1 (framed by zeros), gradients of y, y + 1.
    let mut mag_prev = vec![0i32; w + 2];
    let mut mag_cur = vec![0i32; w + 2];
    let mut mag_next = vec![0i32; w + 2];
    let (mut dx_cur, mut dy_cur) = (vec![0i16; w], vec![0i16; w]);
    let (mut dx_next, mut dy_next) = (vec![0i16; w], vec![0i16; w]);
    gradient_row(img, 0, l2, &mut scratch, &mut dx_cur, &mut dy_cur, &mut mag_cur);
    let mut seeds = Vec::new();
    for y in 0..h {
        if y + 1 < h {
            gradient_row(img, y + 1, l2, &mut scratch, &mut dx_next, &mut dy_next, &mut mag_next);
        } else {
            mag_next.iter_mut().for_each(|m| *m = 0);
        }
        let base = (y + 1) * stride + 1;
        let row_map = &mut map[base..base + w];
        // Most pixels are below `low`: skip blocks of 16 whose largest magnitude is (a
        // vectorised max), and test the pixels of the other blocks one by one.
        let mut block = 0;
        while block < w {
            let end = (block + 16).min(w);
            let peak = mag_cur[block + 1..end + 1].iter().fold(i32::MIN, |a, &b| a.max(b));
            let start = block;
            block = end;
            if peak <= low {
                continue;
            }
            for x in start..end {
                let m = mag_cur[x + 1];
                if m <= low {
                    continue; // already NONE
                }
                let (gx, gy) = (dx_cur[x], dy_cur[x]);
                let ax = i64::from(gx).abs();
                let ay = i64::from(gy).abs() << 15;
                let tg22x = ax * TG22;
                let is_max = if ay < tg22x {
                    m > mag_cur[x] && m >= mag_cur[x + 2]
                } else {
                    let tg67x = tg22x + (ax << 16);
                    if ay > tg67x {
                        m > mag_prev[x + 1] && m >= mag_next[x + 1]
                    } else if (gx ^ gy) < 0 {
                        m > mag_prev[x + 2] && m > mag_next[x]
                    } else {
                        m > mag_prev[x] && m > mag_next[x + 2]
                    }
                };
                if is_max {
                    if m > high {
                        row_map[x] = EDGE;
                        seeds.push((base + x) as u32);
                    } else {
                        row_map[x] = CANDIDATE;
                    }
                }
            }
        }
        std::mem::swap(&mut mag_prev, &mut mag_cur);
        std::mem::swap(&mut mag_cur, &mut mag_next);
        std::mem::swap(&mut dx_cur, &mut dx_next);
        std::mem::swap(&mut dy_cur, &mut dy_next);
    }
    seeds
}

/// Flood fill from the seeds through 8-connected candidates. The map's frame is [`NONE`], so
/// the eight neighbours of an interior pixel are always in range.
fn hysteresis(map: &mut [u8], stride: usize, mut stack: Vec<u32>) {
    let offsets = [stride + 1, stride, stride - 1, 1];
    while let Some(i) = stack.pop() {
        let i = i as usize;
        for &o in &offsets {
            for j in [i - o, i + o] {
                if map[j] == CANDIDATE {
                    map[j] = EDGE;
                    stack.push(j as u32);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_step_edge_is_one_pixel_wide_and_continuous() {
        let img: GrayImage = Image::from_fn(20, 12, |x, _| if x < 10 { 10 } else { 200 });
        let r = canny(img.view(), &CannyParams::default()).unwrap();
        // The step's gradient is equal at columns 9 and 10; the `>` / `≥` asymmetry keeps 9... or 10,
        // one column per row, all rows.
        for y in 0..12 {
            let cols: Vec<usize> = (0..20).filter(|&x| r.edges.get(x, y) == Some(255)).collect();
            assert_eq!(cols.len(), 1, "row {y}: {cols:?}");
        }
        assert_eq!(r.n_edges, 12);
        assert_eq!(r.edge_pixels().len(), 12);
    }

    #[test]
    fn hysteresis_keeps_weak_edges_only_when_connected_to_strong_ones() {
        // A vertical step whose contrast fades along y: strong at the top, weak below.
        let img: GrayImage =
            Image::from_fn(16, 30, |x, y| if x < 8 { 100 } else { 100 + (60 - 2 * y as i32).max(8) as u8 });
        let p = CannyParams { low: 20.0, high: 150.0, ..Default::default() };
        let r = canny(img.view(), &p).unwrap();
        let with_hyst = r.n_edges;
        // Without a strong seed (high above every magnitude) nothing survives.
        let none = canny(img.view(), &CannyParams { low: 20.0, high: 5000.0, ..Default::default() }).unwrap();
        assert_eq!(none.n_edges, 0);
        // With high = low every candidate is a seed: at least as many pixels.
        let all = canny(img.view(), &CannyParams { low: 20.0, high: 20.0, ..Default::default() }).unwrap();
        assert!(with_hyst > 0 && all.n_edges >= with_hyst, "{with_hyst} vs {}", all.n_edges);
    }

    #[test]
    fn constant_and_empty_images_have_no_edges_and_bad_thresholds_are_errors() {
        for (w, h) in [(0, 0), (0, 5), (1, 1), (3, 1), (7, 7)] {
            let img = GrayImage::filled(w, h, 77);
            let r = canny(img.view(), &CannyParams::default()).unwrap();
            assert_eq!(r.n_edges, 0);
            assert_eq!((r.edges.width(), r.edges.height()), (w, h));
        }
        let img = GrayImage::filled(4, 4, 0);
        assert!(canny(img.view(), &CannyParams { low: -1.0, ..Default::default() }).is_err());
        assert!(canny(img.view(), &CannyParams { high: f64::NAN, ..Default::default() }).is_err());
        assert!(canny(img.view(), &CannyParams { blur_sigma: -0.5, ..Default::default() }).is_err());
    }

    #[test]
    fn l2_and_swapped_thresholds_behave_like_opencv() {
        let img: GrayImage =
            Image::from_fn(24, 24, |x, y| if (x as i32 - 12).pow(2) + (y as i32 - 12).pow(2) < 49 { 220 } else { 30 });
        let a = canny(img.view(), &CannyParams { low: 150.0, high: 50.0, ..Default::default() }).unwrap();
        let b = canny(img.view(), &CannyParams::default()).unwrap();
        assert_eq!(a, b);
        let l2 = canny(img.view(), &CannyParams { l2_gradient: true, ..Default::default() }).unwrap();
        assert!(l2.n_edges > 0);
        let blurred = canny(img.view(), &CannyParams { blur_sigma: 1.0, ..Default::default() }).unwrap();
        assert!(blurred.n_edges > 0);
    }
}
