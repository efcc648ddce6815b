//! FAST corners (Rosten & Drummond) with OpenCV's `FastFeatureDetector` semantics.
//!
//! A pixel `p` with intensity `v` is a corner when, on the 16-pixel Bresenham circle of radius 3
//! around it, `n` contiguous pixels are all brighter than `v + t` or all darker than `v − t`
//! (strict). `n = 9` is OpenCV's `TYPE_9_16`; `n = 12` is the original FAST-12 on the same circle.
//!
//! The score is OpenCV's `cornerScore`: with `d_k = v − I_k`,
//! ```text
//! score = max(t, max_arcs min_{k∈arc} d_k, max_arcs min_{k∈arc} −d_k) − 1
//! ```
//! over the 16 arcs of `n` contiguous circle pixels, i.e. the largest threshold at which the
//! pixel would still be a corner, minus one. Non-maximum suppression keeps a corner whose score
//! is strictly greater than each of its 8 neighbours' (0 for non-corners). Corners are searched
//! in rows and columns `3 … size − 4`, as OpenCV does; keypoints have `size` 7 and no angle.
//!
//! Speed: a row at a time, a branch-free pass over the four compass pixels (0, 4, 8, 12) marks
//! candidates (an arc of 9 or more always holds two neighbouring compass pixels on the same
//! side); the loop is written over plain slices so that it auto-vectorizes on 16 `u8` lanes.
//! Only candidates get the full circle test.

use super::keypoint::{sort_strongest_first, Keypoint};
use super::ImageView;
use sensorkit_core::error::{Error, Result};

/// Parameters of [`fast`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FastParams {
    /// Intensity threshold `t`, 0…255 (default 20, OpenCV's).
    pub threshold: i32,
    /// Contiguous arc length `n` on the 16-pixel circle: 9 (default, FAST-9) … 12 (FAST-12).
    pub arc_length: usize,
    /// Non-maximum suppression over the 3×3 neighbourhood (default true).
    pub nonmax_suppression: bool,
}

impl Default for FastParams {
    fn default() -> Self {
        Self { threshold: 20, arc_length: 9, nonmax_suppression: true }
    }
}

/// Offsets `(dx, dy)` of the 16-pixel circle of radius 3, in cyclic order (OpenCV's order).
pub(crate) const CIRCLE: [(isize, isize); 16] = [
    (0, 3),
    (1, 3),
    (2, 2),
    (3, 1),
    (3, 0),
    (3, -1),
    (2, -2),
    (1, -3),
    (0, -3),
    (-1, -3),
    (-2, -2),
    (-3, -1),
    (-3, 0),
    (-3, 1),
    (-2, 2),
    (-1, 3),
];

/// FAST corners of an 8-bit image, strongest first (ties in raster order).
///
/// # Errors
/// `InvalidInput` when the threshold is outside 0…255 or the arc length outside 9…12.
///
/// # Example
/// ```
/// use sensorkit::vision::{fast, FastParams, GrayImage};
/// // A bright square with brighter corner pixels on a dark background: four corners.
/// let img = GrayImage::from_fn(40, 40, |x, y| match (x, y) {
///     (10 | 29, 10 | 29) => 250,
///     (10..=29, 10..=29) => 200,
///     _ => 20,
/// });
/// let kps = fast(img.view(), &FastParams::default()).unwrap();
/// assert_eq!(kps.len(), 4);
/// ```
pub fn fast(image: ImageView<'_, u8>, params: &FastParams) -> Result<Vec<Keypoint>> {
    check_params(params)?;
    let (w, h) = (image.width(), image.height());
    if w < 7 || h < 7 {
        return Ok(Vec::new());
    }
    let t = params.threshold as u8;
    let n = params.arc_length;
    let inner = w - 6;
    let mut flags = vec![0u8; inner];
    // Three rows of scores (score + 1 at corners, 0 elsewhere) and each row's corner columns:
    // row y is suppressed once row y + 1 is known, so nothing image-sized is allocated.
    let mut ring = [vec![0u16; w], vec![0u16; w], vec![0u16; w]];
    let mut ring_xs: [Vec<usize>; 3] = [Vec::new(), Vec::new(), Vec::new()];
    let mut keypoints = Vec::new();
    for y in 3..=h - 3 {
        let slot = y % 3;
        ring[slot].fill(0);
        ring_xs[slot].clear();
        if y < h - 3 {
            let up = &image.row(y - 3)[3..w - 3];
            let down = &image.row(y + 3)[3..w - 3];
            let row = image.row(y);
            candidates(&row[3..w - 3], up, down, &row[..inner], &row[6..], t, &mut flags);
            let rows: [&[u8]; 7] = std::array::from_fn(|i| image.row(y + i - 3));
            for (chunk_index, chunk) in flags.chunks_mut(LANES).enumerate() {
                if lane_mask(chunk) == 0 {
                    continue;
                }
                let x0 = 3 + chunk_index * LANES;
                if chunk.len() == LANES {
                    opposite_pairs(&rows, x0, t, chunk);
                }
                // The surviving lanes, lowest first.
                let mut mask = lane_mask(chunk);
                while mask != 0 {
                    let x = x0 + mask.trailing_zeros() as usize;
                    mask &= mask - 1;
                    if let Some(score) = corner_score(&rows, x, t, n) {
                        ring[slot][x] = u16::from(score) + 1;
                        ring_xs[slot].push(x);
                    }
                }
            }
        }
        // Emit row y − 1 (rows before 3 have no corners).
        if y > 3 {
            let prev = (y - 1) % 3;
            let (above, here, below) = (&ring[(y - 2) % 3], &ring[prev], &ring[slot]);
            let top_valid = y - 2 >= 3;
            for &x in &ring_xs[prev] {
                let s = here[x];
                if params.nonmax_suppression {
                    let mut beaten = here[x - 1] >= s || here[x + 1] >= s;
                    beaten |= below[x - 1] >= s || below[x] >= s || below[x + 1] >= s;
                    if top_valid {
                        beaten |= above[x - 1] >= s || above[x] >= s || above[x + 1] >= s;
                    }
                    if beaten {
                        continue;
                    }
                }
                keypoints.push(Keypoint::new(x as f32, (y - 1) as f32, f32::from(s - 1), 7.0));
            }
        }
    }
    sort_strongest_first(&mut keypoints);
    Ok(keypoints)
}

fn check_params(params: &FastParams) -> Result<()> {
    if !(0..=255).contains(&params.threshold) {
        return Err(Error::invalid(format!("FAST threshold {} must be in 0…255", params.threshold)));
    }
    if !(9..=12).contains(&params.arc_length) {
        return Err(Error::invalid(format!("FAST arc length {} must be 9…12", params.arc_length)));
    }
    Ok(())
}

/// Marks pixels where two neighbouring compass pixels are both brighter than `v + t` or both
/// darker than `v − t`. Branch-free so that it vectorizes.
fn candidates(center: &[u8], up: &[u8], down: &[u8], left: &[u8], right: &[u8], t: u8, flags: &mut [u8]) {
    let n = flags.len();
    let (center, up, down, left, right) = (&center[..n], &up[..n], &down[..n], &left[..n], &right[..n]);
    for i in 0..n {
        let v = center[i];
        let hi = v.saturating_add(t);
        let lo = v.saturating_sub(t);
        let (bu, bd, bl, br) = (up[i] > hi, down[i] > hi, left[i] > hi, right[i] > hi);
        let (du, dd, dl, dr) = (up[i] < lo, down[i] < lo, left[i] < lo, right[i] < lo);
        let bright = (bu & br) | (br & bd) | (bd & bl) | (bl & bu);
        let dark = (du & dr) | (dr & dd) | (dd & dl) | (dl & du);
        flags[i] = u8::from(bright | dark);
    }
}

/// Bit j set when flag j of the chunk (at most `LANES` flags) is set; branch-free.
fn lane_mask(flags: &[u8]) -> u32 {
    flags.iter().take(LANES).enumerate().fold(0, |m, (j, &f)| m | (u32::from(f != 0) << j))
}

/// Pixels tested together by [`opposite_pairs`].
const LANES: usize = 16;

/// Clears the flags of the `LANES` pixels from column `x0` of the middle row of `rows` that
/// fail the opposite-pairs test: an arc of 9 or more circle pixels holds one pixel of each of
/// the 8 opposite pairs (k, k + 8), so a corner has, in every pair, a member brighter than
/// `v + t` (or, in every pair, a member darker than `v − t`). Lane-parallel and branch-free, so
/// that it compiles to 16-lane vector code; the exact test follows on the few survivors.
fn opposite_pairs(rows: &[&[u8]; 7], x0: usize, t: u8, flags: &mut [u8]) {
    let Some(center) = rows[3].get(x0..x0 + LANES) else { return };
    let mut hi = [0u8; LANES];
    let mut lo = [0u8; LANES];
    for i in 0..LANES {
        hi[i] = center[i].saturating_add(t);
        lo[i] = center[i].saturating_sub(t);
    }
    let mut bright = [true; LANES];
    let mut dark = [true; LANES];
    for (&(dxa, dya), &(dxb, dyb)) in CIRCLE[..8].iter().zip(&CIRCLE[8..]) {
        let (Some(a), Some(b)) = (
            rows[(3 + dya) as usize].get((x0 as isize + dxa) as usize..(x0 as isize + dxa) as usize + LANES),
            rows[(3 + dyb) as usize].get((x0 as isize + dxb) as usize..(x0 as isize + dxb) as usize + LANES),
        ) else {
            return;
        };
        for i in 0..LANES {
            bright[i] &= (a[i] > hi[i]) | (b[i] > hi[i]);
            dark[i] &= (a[i] < lo[i]) | (b[i] < lo[i]);
        }
    }
    for i in 0..LANES {
        flags[i] &= u8::from(bright[i] | dark[i]);
    }
}

/// The full test at column `x` of the middle row of `rows`: `Some(score)` for a corner.
fn corner_score(rows: &[&[u8]; 7], x: usize, t: u8, n: usize) -> Option<u8> {
    let v = i16::from(rows[3][x]);
    let ti = i16::from(t);
    let mut d = [0i16; 32];
    for (k, &(dx, dy)) in CIRCLE.iter().enumerate() {
        d[k] = v - i16::from(rows[(3 + dy) as usize][x - 3 + (3 + dx) as usize]);
    }
    // Opposite pixels k and k + 8: an arc of 9 or more holds one of each pair, so every pair
    // needs a bright (or every pair a dark) member. Cheap rejection before the arc masks.
    let (mut any_bright, mut any_dark) = (true, true);
    for k in 0..8 {
        any_bright &= d[k] < -ti || d[k + 8] < -ti;
        any_dark &= d[k] > ti || d[k + 8] > ti;
    }
    if !(any_bright || any_dark) {
        return None;
    }
    let (mut bright, mut dark) = (0u32, 0u32);
    for (k, &dk) in d[..16].iter().enumerate() {
        bright |= u32::from(dk < -ti) << k;
        dark |= u32::from(dk > ti) << k;
    }
    if !has_arc(bright, n) && !has_arc(dark, n) {
        return None;
    }
    let (lo, hi) = d.split_at_mut(16);
    hi.copy_from_slice(lo);
    // Sliding minima and maxima over windows of 2, 4, 8 and then n, on the doubled circle.
    let window = |d: &[i16; 32], f: fn(i16, i16) -> i16| {
        let mut w2 = [0i16; 31];
        for k in 0..31 {
            w2[k] = f(d[k], d[k + 1]);
        }
        let mut w4 = [0i16; 29];
        for k in 0..29 {
            w4[k] = f(w2[k], w2[k + 2]);
        }
        let mut w8 = [0i16; 25];
        for k in 0..25 {
            w8[k] = f(w4[k], w4[k + 4]);
        }
        // The last n − 8 ∈ 1…4 pixels of each arc: d, w2, w2 ∪ d, or w4 at offset 8.
        let mut out = [0i16; 16];
        for k in 0..16 {
            let tail = match n - 8 {
                1 => d[k + 8],
                2 => w2[k + 8],
                3 => f(w2[k + 8], d[k + 10]),
                _ => w4[k + 8],
            };
            out[k] = f(w8[k], tail);
        }
        out
    };
    let mins = window(&d, i16::min);
    let maxs = window(&d, i16::max);
    let mut best = ti;
    for k in 0..16 {
        best = best.max(mins[k]).max(-maxs[k]);
    }
    // best ≤ 255, so best − 1 fits a u8.
    Some((best - 1).clamp(0, 255) as u8)
}

/// True when the 16-bit cyclic mask has `n` contiguous set bits.
fn has_arc(mask: u32, n: usize) -> bool {
    if mask == 0 {
        return false;
    }
    let mut m = mask | (mask << 16);
    // After the loop, bit i is set when bits i … i+len−1 all were.
    let mut len = 1;
    while len < n {
        let step = (n - len).min(len);
        m &= m >> step;
        len += step;
    }
    m & 0xffff != 0
}

/// The naive FAST: every pixel, every arc, straight from the definition. For tests.
#[cfg(test)]
pub(crate) fn fast_naive(image: ImageView<'_, u8>, params: &FastParams) -> Vec<Keypoint> {
    let (w, h) = (image.width(), image.height());
    if w < 7 || h < 7 {
        return Vec::new();
    }
    let t = params.threshold;
    let n = params.arc_length;
    let mut score = vec![-1i32; w * h];
    for y in 3..h - 3 {
        for x in 3..w - 3 {
            let v = i32::from(image.get(x, y).unwrap());
            let d: Vec<i32> = CIRCLE
                .iter()
                .map(|&(dx, dy)| {
                    v - i32::from(image.get((x as isize + dx) as usize, (y as isize + dy) as usize).unwrap())
                })
                .collect();
            let mut corner = false;
            let mut best = t;
            for s in 0..16 {
                let arc: Vec<i32> = (s..s + n).map(|k| d[k % 16]).collect();
                let lo = *arc.iter().min().unwrap();
                let hi = *arc.iter().max().unwrap();
                corner |= lo > t || -hi > t;
                best = best.max(lo).max(-hi);
            }
            if corner {
                score[y * w + x] = best - 1;
            }
        }
    }
    let mut out = Vec::new();
    for y in 3..h - 3 {
        for x in 3..w - 3 {
            let s = score[y * w + x];
            if s < 0 {
                continue;
            }
            let mut keep = true;
            if params.nonmax_suppression {
                for (dx, dy) in [(-1, -1), (0, -1), (1, -1), (-1, 0), (1, 0), (-1, 1), (0, 1), (1, 1)] {
                    let o = score[((y as isize + dy) as usize) * w + (x as isize + dx) as usize];
                    keep &= s > o;
                }
            }
            if keep {
                out.push(Keypoint::new(x as f32, y as f32, s as f32, 7.0));
            }
        }
    }
    sort_strongest_first(&mut out);
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::GrayImage;
    use rand::{Rng, SeedableRng};

    fn noise(w: usize, h: usize, seed: u64) -> GrayImage {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        // Blocky noise gives plenty of corners of every score.
        let cells: Vec<u8> = (0..(w / 3 + 1) * (h / 3 + 1)).map(|_| rng.random()).collect();
        GrayImage::from_fn(w, h, |x, y| cells[(y / 3) * (w / 3 + 1) + x / 3])
    }

    #[test]
    fn has_arc_finds_wrapping_runs_of_exactly_n() {
        let nine_wrapping = 0b1111_0000_0001_1111u32;
        assert!(has_arc(nine_wrapping, 9));
        assert!(!has_arc(nine_wrapping, 10));
        assert!(has_arc(0xffff, 12));
        assert!(!has_arc(0b0101_0101_0101_0101, 2));
        assert!(has_arc(0b0000_0001_1111_1111, 9));
        assert!(!has_arc(0b0000_0000_1111_1111, 9));
    }

    #[test]
    fn fast_matches_the_naive_definition_on_noise() {
        for seed in 0..3 {
            let img = noise(61, 47, seed);
            for &(n, nms, t) in &[(9, true, 20), (9, false, 20), (12, true, 10), (10, true, 0)] {
                let p = FastParams { threshold: t, arc_length: n, nonmax_suppression: nms };
                let got = fast(img.view(), &p).unwrap();
                let want = fast_naive(img.view(), &p);
                assert!(!want.is_empty(), "seed {seed}: the test image must have corners");
                assert_eq!(got, want, "seed {seed} n {n} nms {nms} t {t}");
            }
        }
    }

    #[test]
    fn a_bright_square_has_four_corners_scored_by_their_contrast() {
        // Plain square corners tie with their inner neighbours (and strict suppression drops
        // ties, as OpenCV's does), so the corner pixels are brighter.
        let img = GrayImage::from_fn(40, 40, |x, y| match (x, y) {
            (10 | 29, 10 | 29) => 250,
            (10..=29, 10..=29) => 200,
            _ => 20,
        });
        let kps = fast(img.view(), &FastParams::default()).unwrap();
        assert_eq!(kps.len(), 4, "{kps:?}");
        // A corner pixel sees 11 contiguous circle pixels 230 darker: score 230 − 1.
        assert!(kps.iter().all(|k| k.score == 229.0), "{kps:?}");
        let mut xy: Vec<(f32, f32)> = kps.iter().map(|k| (k.x, k.y)).collect();
        xy.sort_by(|a, b| a.partial_cmp(b).unwrap());
        assert_eq!(xy, vec![(10.0, 10.0), (10.0, 29.0), (29.0, 10.0), (29.0, 29.0)]);
    }

    #[test]
    fn fast12_is_stricter_than_fast9() {
        let img = noise(80, 60, 7);
        let p9 = FastParams { nonmax_suppression: false, ..FastParams::default() };
        let n9 = fast(img.view(), &p9).unwrap().len();
        let n12 = fast(img.view(), &FastParams { arc_length: 12, ..p9 }).unwrap().len();
        assert!(n12 < n9, "{n12} ≥ {n9}");
    }

    #[test]
    fn out_of_range_parameters_are_errors() {
        let img = noise(20, 20, 1);
        for p in [
            FastParams { threshold: -1, ..FastParams::default() },
            FastParams { threshold: 256, ..FastParams::default() },
            FastParams { arc_length: 8, ..FastParams::default() },
            FastParams { arc_length: 13, ..FastParams::default() },
        ] {
            assert!(fast(img.view(), &p).is_err(), "{p:?}");
        }
    }
}
