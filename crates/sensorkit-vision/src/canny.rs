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
use wide::{i16x8, i32x8, CmpGt, CmpLt};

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
    // Two spare bytes after the frame let the hysteresis read 4 bytes at every neighbour row.
    let mut map = vec![NONE; (w + 2) * (h + 2) + 2];
    let seeds = suppress(img, low, high, l2_gradient, &mut map);
    let n_edges = hysteresis(&mut map, w + 2, seeds);
    // The edge image in the map's own buffer: row y moves from (y + 1)(w + 2) + 1 to y·w,
    // never past a row still to be moved.
    for y in 0..h {
        let from = (y + 1) * (w + 2) + 1;
        map.copy_within(from..from + w, y * w);
        for m in &mut map[y * w..(y + 1) * w] {
            *m = u8::from(*m == EDGE).wrapping_neg();
        }
    }
    map.truncate(w * h);
    Ok(CannyResult { edges: Image::from_vec(w, h, map)?, n_edges })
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
        let rows = MagRows { prev: &mag_prev, cur: &mag_cur, next: &mag_next };
        let mut x = 0;
        while x + NMS_LANES <= w {
            suppress_block(&rows, &dx_cur, &dy_cur, x, low, high, row_map, base, &mut seeds);
            x += NMS_LANES;
        }
        for x in x..w {
            suppress_pixel(&rows, dx_cur[x], dy_cur[x], x, low, high, row_map, base, &mut seeds);
        }
        std::mem::swap(&mut mag_prev, &mut mag_cur);
        std::mem::swap(&mut mag_cur, &mut mag_next);
        std::mem::swap(&mut dx_cur, &mut dx_next);
        std::mem::swap(&mut dy_cur, &mut dy_next);
    }
    seeds
}

/// The magnitudes of rows y − 1, y, y + 1, each framed by one 0 on both sides.
struct MagRows<'a> {
    prev: &'a [i32],
    cur: &'a [i32],
    next: &'a [i32],
}

/// Pixels suppressed together by [`suppress_block`].
const NMS_LANES: usize = 8;

/// The non-maximum suppression of pixels `x … x + 7` of the row, lane-parallel and branch-free
/// once one of them is above `low`: the direction tests of the module docs in `i32` lanes
/// (`|dx|·13573` widened from `i16`), the two neighbours across the edge chosen by blends, and
/// `m ≥ b` written as `m > b − 1` on the horizontal and vertical lanes.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn suppress_block(
    rows: &MagRows<'_>,
    dx: &[i16],
    dy: &[i16],
    x: usize,
    low: i32,
    high: i32,
    row_map: &mut [u8],
    base: usize,
    seeds: &mut Vec<u32>,
) {
    let lanes = |s: &[i32], i: usize| s.get(i..i + NMS_LANES).and_then(|s| <[i32; NMS_LANES]>::try_from(s).ok());
    let grads = |s: &[i16]| s.get(x..x + NMS_LANES).and_then(|s| <[i16; NMS_LANES]>::try_from(s).ok());
    let Some(m) = lanes(rows.cur, x + 1).map(i32x8::new) else { return };
    let above_low = m.cmp_gt(i32x8::splat(low));
    if above_low.none() {
        return; // already NONE
    }
    let (Some(gx), Some(gy)) = (grads(dx).map(i16x8::new), grads(dy).map(i16x8::new)) else { return };
    let n = |s: &[i32], i: usize| lanes(s, i).map_or(i32x8::ZERO, i32x8::new);
    let (ax, ay) = (gx.abs(), gy.abs());
    let tg22x = ax.mul_widen(i16x8::splat(TG22 as i16));
    // |dy|·2¹⁵ < |dx|·13573, and |dy|·2¹⁵ > |dx|·(13573 + 2¹⁶) as (|dy| − 2|dx|)·2¹⁵ > |dx|·13573.
    let horizontal = tg22x.cmp_gt(i32x8::from_i16x8(ay) << 15i32);
    let vertical: i32x8 = (i32x8::from_i16x8(ay - ax - ax) << 15i32).cmp_gt(tg22x);
    let anti = i32x8::from_i16x8((gx ^ gy).cmp_lt(i16x8::ZERO));
    let diag_a = anti.blend(n(rows.prev, x + 2), n(rows.prev, x));
    let diag_b = anti.blend(n(rows.next, x), n(rows.next, x + 2));
    let a = horizontal.blend(n(rows.cur, x), vertical.blend(n(rows.prev, x + 1), diag_a));
    let b = horizontal.blend(n(rows.cur, x + 2), vertical.blend(n(rows.next, x + 1), diag_b));
    // The masks are −1 on their lanes: b + mask is b − 1 there.
    let is_max = above_low & m.cmp_gt(a) & m.cmp_gt(b + (horizontal | vertical));
    let seed = is_max & m.cmp_gt(i32x8::splat(high));
    // NONE (1) + is_max (−1) − 2 · seed (−1): NONE, CANDIDATE (0) or EDGE (2).
    let state = (i32x8::splat(i32::from(NONE)) + is_max - (seed << 1i32)).to_array();
    for (o, &s) in row_map[x..x + NMS_LANES].iter_mut().zip(&state) {
        *o = s as u8;
    }
    let mut mask = seed.move_mask() as u32;
    while mask != 0 {
        seeds.push((base + x + mask.trailing_zeros() as usize) as u32);
        mask &= mask - 1;
    }
}

/// [`suppress_block`] for one pixel (the row's last `w mod 8`).
#[allow(clippy::too_many_arguments)]
fn suppress_pixel(
    rows: &MagRows<'_>,
    gx: i16,
    gy: i16,
    x: usize,
    low: i32,
    high: i32,
    row_map: &mut [u8],
    base: usize,
    seeds: &mut Vec<u32>,
) {
    let m = rows.cur[x + 1];
    if m <= low {
        return;
    }
    let ax = i64::from(gx).abs();
    let ay = i64::from(gy).abs() << 15;
    let tg22x = ax * TG22;
    let is_max = if ay < tg22x {
        m > rows.cur[x] && m >= rows.cur[x + 2]
    } else if ay > tg22x + (ax << 16) {
        m > rows.prev[x + 1] && m >= rows.next[x + 1]
    } else if (gx ^ gy) < 0 {
        m > rows.prev[x + 2] && m > rows.next[x]
    } else {
        m > rows.prev[x] && m > rows.next[x + 2]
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

/// Flood fill from the seeds through 8-connected candidates; returns the number of edge
/// pixels (each seed, and each candidate when it is reached). The map's frame is [`NONE`], so
/// the eight neighbours of an interior pixel are always in range.
///
/// Each of the three neighbour rows is read as one `u32` (columns −1 … 2; the last byte is
/// ignored): with states 0, 1, 2 a byte is [`CANDIDATE`] exactly when bits 0 and 1 are clear,
/// so `!(v | v >> 1) & 0x010101` marks the candidates without a branch per neighbour.
fn hysteresis(map: &mut [u8], stride: usize, mut stack: Vec<u32>) -> usize {
    let mut edges = stack.len();
    while let Some(i) = stack.pop() {
        let i = i as usize;
        for start in [i - stride - 1, i - 1, i + stride - 1] {
            let Some(bytes) = map.get(start..start + 4).and_then(|b| <[u8; 4]>::try_from(b).ok()) else {
                continue;
            };
            let v = u32::from_le_bytes(bytes);
            let mut candidates = !(v | v >> 1) & 0x0001_0101;
            while candidates != 0 {
                let j = start + (candidates.trailing_zeros() / 8) as usize;
                candidates &= candidates - 1;
                map[j] = EDGE;
                stack.push(j as u32);
                edges += 1;
            }
        }
    }
    edges
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    /// Canny straight from the module docs on whole images (`i64`, one pixel at a time, a
    /// breadth-first hysteresis): the reference for the row-wise, lane-parallel kernel.
    fn canny_naive(img: &GrayImage, low: i64, high: i64, l2: bool) -> Vec<u8> {
        let (w, h) = (img.width() as isize, img.height() as isize);
        let px =
            |x: isize, y: isize| i64::from(img.get(x.clamp(0, w - 1) as usize, y.clamp(0, h - 1) as usize).unwrap());
        let grad = |x: isize, y: isize| {
            let gx = px(x + 1, y - 1) + 2 * px(x + 1, y) + px(x + 1, y + 1)
                - px(x - 1, y - 1)
                - 2 * px(x - 1, y)
                - px(x - 1, y + 1);
            let gy = px(x - 1, y + 1) + 2 * px(x, y + 1) + px(x + 1, y + 1)
                - px(x - 1, y - 1)
                - 2 * px(x, y - 1)
                - px(x + 1, y - 1);
            (gx, gy)
        };
        let mag = |x: isize, y: isize| {
            if x < 0 || y < 0 || x >= w || y >= h {
                return 0;
            }
            let (gx, gy) = grad(x, y);
            if l2 {
                gx * gx + gy * gy
            } else {
                gx.abs() + gy.abs()
            }
        };
        let mut state = vec![NONE; (w * h) as usize];
        let mut queue = std::collections::VecDeque::new();
        for y in 0..h {
            for x in 0..w {
                let m = mag(x, y);
                if m <= low {
                    continue;
                }
                let (gx, gy) = grad(x, y);
                let (ax, ay) = (gx.abs(), gy.abs() << 15);
                let is_max = if ay < ax * TG22 {
                    m > mag(x - 1, y) && m >= mag(x + 1, y)
                } else if ay > ax * TG22 + (ax << 16) {
                    m > mag(x, y - 1) && m >= mag(x, y + 1)
                } else if (gx < 0) != (gy < 0) {
                    m > mag(x + 1, y - 1) && m > mag(x - 1, y + 1)
                } else {
                    m > mag(x - 1, y - 1) && m > mag(x + 1, y + 1)
                };
                if is_max {
                    let i = (y * w + x) as usize;
                    state[i] = if m > high { EDGE } else { CANDIDATE };
                    if m > high {
                        queue.push_back((x, y));
                    }
                }
            }
        }
        while let Some((x, y)) = queue.pop_front() {
            for (nx, ny) in (-1..=1).flat_map(|dy| (-1..=1).map(move |dx| (x + dx, y + dy))) {
                if nx >= 0 && ny >= 0 && nx < w && ny < h && state[(ny * w + nx) as usize] == CANDIDATE {
                    state[(ny * w + nx) as usize] = EDGE;
                    queue.push_back((nx, ny));
                }
            }
        }
        state.iter().map(|&s| if s == EDGE { 255 } else { 0 }).collect()
    }

    #[test]
    fn every_size_matches_the_definition_in_l1_and_l2() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        for (w, h) in [(1, 1), (2, 3), (3, 9), (7, 4), (8, 8), (9, 5), (15, 12), (16, 3), (17, 17), (31, 9), (45, 30)] {
            // Blocky noise: strong, weak and sub-threshold gradients in every direction.
            let cells: Vec<u8> = (0..(w / 2 + 1) * (h / 2 + 1)).map(|_| rng.random_range(0..120)).collect();
            let img = GrayImage::from_fn(w, h, |x, y| cells[(y / 2) * (w / 2 + 1) + x / 2]);
            for l2 in [false, true] {
                let p = CannyParams { low: 40.0, high: 160.0, l2_gradient: l2, ..Default::default() };
                let got = canny(img.view(), &p).unwrap();
                let (lo, hi) = if l2 { (1600, 25600) } else { (40, 160) };
                let want = canny_naive(&img, lo, hi, l2);
                assert_eq!(got.edges.as_slice(), &want[..], "{w}×{h} l2 {l2}");
                assert_eq!(got.n_edges, want.iter().filter(|&&v| v != 0).count());
                if w * h > 200 {
                    assert!(got.n_edges > 0 && got.n_edges < w * h / 2, "{w}×{h}: {} edges", got.n_edges);
                }
            }
        }
    }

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
