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
//! Speed: 32 pixels of a row at a time in AVX2 `u8` lanes where the CPU has them, else 16
//! ([`super::fast_lanes`]; both give the same scores). With the saturating
//! differences `dark_k = (v − I_k)⁺` and `bright_k = (I_k − v)⁺`, the arc test and the score
//! are one computation: `S = max_arcs max(min_arc dark, min_arc bright)` (sliding minima over
//! the circle by doubling windows 2, 4, 8, then the last `n − 8` pixels); the pixel is a corner
//! exactly when `S > t`, and then its score is `S − 1` (`t ≥ 0` absorbs the clamping at 0).
//! Before that, a block is skipped when no pixel has two neighbouring compass pixels
//! (0, 4, 8, 12) on the same side (an arc of 9 or more always holds two of them). Keypoints
//! are sorted by a stable counting sort on the integer score.

use super::fast_lanes::U8Lanes;
use super::keypoint::Keypoint;
use super::ImageView;
use sensorkit_core::error::{Error, Result};
use wide::u8x16;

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
    #[cfg(target_arch = "x86_64")]
    if let Some(simd) = pulp::x86::V3::try_new() {
        return Ok(simd.vectorize(DetectAvx2 { simd, image, params }));
    }
    Ok(detect::<u8x16>((), image, params))
}

/// [`detect`] in AVX2 lanes, as a call that `pulp` inlines into its AVX2 frame (a closure
/// would not be inlined, and the intrinsics then run as calls).
#[cfg(target_arch = "x86_64")]
struct DetectAvx2<'a> {
    simd: pulp::x86::V3,
    image: ImageView<'a, u8>,
    params: &'a FastParams,
}

#[cfg(target_arch = "x86_64")]
impl pulp::NullaryFnOnce for DetectAvx2<'_> {
    type Output = Vec<Keypoint>;
    #[inline(always)]
    fn call(self) -> Vec<Keypoint> {
        detect::<super::fast_lanes::Avx2U8>(self.simd, self.image, self.params)
    }
}

/// [`fast`] on images of at least 7 × 7 pixels and valid parameters, in lanes `L`.
#[inline(always)]
fn detect<L: U8Lanes>(token: L::Token, image: ImageView<'_, u8>, params: &FastParams) -> Vec<Keypoint> {
    let (w, h) = (image.width(), image.height());
    let t = params.threshold as u8;
    let n = params.arc_length;
    // Three rows of `S` (score + 1 at corners, 0 elsewhere) and each row's corner columns: row
    // y is suppressed once row y + 1 is known, so nothing image-sized is allocated.
    let mut ring = [vec![0u8; w], vec![0u8; w], vec![0u8; w]];
    let mut ring_xs: [Vec<usize>; 3] = [Vec::new(), Vec::new(), Vec::new()];
    let mut corners: Vec<(usize, usize, u8)> = Vec::new();
    for y in 3..=h - 3 {
        let slot = y % 3;
        ring[slot].fill(0);
        ring_xs[slot].clear();
        if y < h - 3 {
            let rows: [&[u8]; 7] = std::array::from_fn(|i| image.row(y + i - 3));
            let (scores, xs) = (&mut ring[slot], &mut ring_xs[slot]);
            match n {
                9 => score_row::<L, 9>(token, &rows, t, scores, xs),
                10 => score_row::<L, 10>(token, &rows, t, scores, xs),
                11 => score_row::<L, 11>(token, &rows, t, scores, xs),
                _ => score_row::<L, 12>(token, &rows, t, scores, xs),
            }
        }
        // Emit row y − 1 (rows before 3 have no corners, and their ring rows are still 0).
        if y > 3 {
            let prev = (y - 1) % 3;
            let (above, here, below) = (&ring[(y - 2) % 3], &ring[prev], &ring[slot]);
            for &x in &ring_xs[prev] {
                let s = here[x];
                if params.nonmax_suppression {
                    let beaten = here[x - 1] >= s
                        || here[x + 1] >= s
                        || above[x - 1..=x + 1].iter().any(|&o| o >= s)
                        || below[x - 1..=x + 1].iter().any(|&o| o >= s);
                    if beaten {
                        continue;
                    }
                }
                corners.push((x, y - 1, s));
            }
        }
    }
    strongest_first(&corners)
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

/// `S` of every pixel of the middle row of `rows` (columns 3 … w − 4) into `scores` (0 where
/// there is no corner), and the corner columns, in order, into `xs`.
#[inline(always)]
fn score_row<L: U8Lanes, const N: usize>(
    token: L::Token,
    rows: &[&[u8]; 7],
    t: u8,
    scores: &mut [u8],
    xs: &mut Vec<usize>,
) {
    let end = rows[3].len() - 3;
    if end - 3 < L::LANES {
        for (x, score) in scores.iter_mut().enumerate().take(end).skip(3) {
            let s = pixel_score(rows, x, t, N);
            if s > 0 {
                *score = s;
                xs.push(x);
            }
        }
        return;
    }
    let mut x0 = 3;
    while x0 < end {
        // The last block is moved left to end at the row's end; its first lanes were done.
        let start = x0.min(end - L::LANES);
        if let Some(s) = block_scores::<L, N>(token, rows, start, t) {
            s.store(&mut scores[start..start + L::LANES]);
            let mut mask = s.nonzero_mask() >> (x0 - start) << (x0 - start);
            while mask != 0 {
                xs.push(start + mask.trailing_zeros() as usize);
                mask &= mask - 1;
            }
        }
        x0 += L::LANES;
    }
}

/// The `L::LANES` pixels at offset `(dx, dy)` from the block's centres; `win` holds columns
/// `x0 − 3 … x0 + LANES + 2` of the seven rows.
#[inline(always)]
fn at<L: U8Lanes>(token: L::Token, win: &[&[u8]; 7], dx: isize, dy: isize) -> L {
    L::load(token, &win[(3 + dy) as usize][(3 + dx) as usize..])
}

/// `S` of the `L::LANES` pixels from column `x0` of the middle row of `rows`, 0 where there
/// is no corner; `None` when none of them is a corner.
#[inline(always)]
fn block_scores<L: U8Lanes, const N: usize>(token: L::Token, rows: &[&[u8]; 7], x0: usize, t: u8) -> Option<L> {
    let mut win: [&[u8]; 7] = [&[]; 7];
    for (w, row) in win.iter_mut().zip(rows) {
        *w = row.get(x0.checked_sub(3)?..x0 + L::LANES + 3)?;
    }
    let at = |dx, dy| at::<L>(token, &win, dx, dy);
    let tv = L::splat(token, t);
    let c = at(0, 0);
    let (hi, lo) = (c.saturating_add(tv), c.saturating_sub(tv));
    // Compass test: a lane stays when two neighbouring compass pixels are both brighter than
    // v + t (the largest of the pairs' minima exceeds v + t) or both darker than v − t.
    let [a, b, c2, d] = [at(0, 3), at(3, 0), at(0, -3), at(-3, 0)];
    let pair_min = a.min(b).max(b.min(c2)).max(c2.min(d)).max(d.min(a));
    let pair_max = a.max(b).min(b.max(c2)).min(c2.max(d)).min(d.max(a));
    if (pair_min.saturating_sub(hi).max(lo.saturating_sub(pair_max))).nonzero_mask() == 0 {
        return None;
    }
    let (mut dark, mut bright) = ([c; 16], [c; 16]);
    for k in 0..16 {
        let p = at(CIRCLE[k].0, CIRCLE[k].1);
        dark[k] = c.saturating_sub(p);
        bright[k] = p.saturating_sub(c);
    }
    let s = best_arc::<L, N>(&dark).max(best_arc::<L, N>(&bright));
    // A corner has S > t: S − t is non-zero exactly there; elsewhere S becomes 0.
    let corner = s.saturating_sub(tv);
    if corner.nonzero_mask() == 0 {
        return None;
    }
    Some(s.zero_where_zero(corner))
}

/// Lane-wise `max_k min(x_k, …, x_{k+N−1})` over the 16 cyclic arcs of `N` (9…12) pixels:
/// windows of 2, 4 and 8 by doubling, then the last `N − 8` pixels.
#[inline(always)]
fn best_arc<L: U8Lanes, const N: usize>(x: &[L; 16]) -> L {
    let (mut w2, mut w4, mut w8) = ([x[0]; 16], [x[0]; 16], [x[0]; 16]);
    for k in 0..16 {
        w2[k] = x[k].min(x[(k + 1) % 16]);
    }
    for k in 0..16 {
        w4[k] = w2[k].min(w2[(k + 2) % 16]);
    }
    for k in 0..16 {
        w8[k] = w4[k].min(w4[(k + 4) % 16]);
    }
    // The minimum over pixels j … j + N − 9.
    let tail = |j: usize| match N {
        9 => x[j % 16],
        10 => w2[j % 16],
        11 => w2[j % 16].min(x[(j + 2) % 16]),
        _ => w4[j % 16],
    };
    let mut best = w8[0].min(tail(8));
    for (k, w) in w8.iter().enumerate().skip(1) {
        best = best.max(w.min(tail(k + 8)));
    }
    best
}

/// `S` of one pixel (0 when it is no corner), the same computation one lane at a time.
fn pixel_score(rows: &[&[u8]; 7], x: usize, t: u8, n: usize) -> u8 {
    let v = rows[3][x];
    let mut dark = [0u8; 16];
    let mut bright = [0u8; 16];
    for (k, &(dx, dy)) in CIRCLE.iter().enumerate() {
        let p = rows[(3 + dy) as usize].get((x as isize + dx) as usize).copied().unwrap_or(v);
        dark[k] = v.saturating_sub(p);
        bright[k] = p.saturating_sub(v);
    }
    let arc_min = |d: &[u8; 16], k: usize| (k..k + n).map(|j| d[j % 16]).min().unwrap_or(0);
    let s = (0..16).map(|k| arc_min(&dark, k).max(arc_min(&bright, k))).max().unwrap_or(0);
    if s > t {
        s
    } else {
        0
    }
}

/// Keypoints from `(x, y, S)` in raster order, strongest first with ties in raster order
/// (a stable counting sort on `S`, the same order as `sort_strongest_first`).
fn strongest_first(corners: &[(usize, usize, u8)]) -> Vec<Keypoint> {
    let mut next = [0usize; 256];
    for &(_, _, s) in corners {
        next[usize::from(s)] += 1;
    }
    let mut first = 0;
    for slot in next.iter_mut().rev() {
        let count = *slot;
        *slot = first;
        first += count;
    }
    let mut out = vec![Keypoint::new(0.0, 0.0, 0.0, 7.0); corners.len()];
    for &(x, y, s) in corners {
        let i = &mut next[usize::from(s)];
        out[*i] = Keypoint::new(x as f32, y as f32, f32::from(s.saturating_sub(1)), 7.0);
        *i += 1;
    }
    out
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
    crate::keypoint::sort_strongest_first(&mut out);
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
    fn every_width_and_threshold_matches_the_naive_definition() {
        // Widths below 22 (38 in AVX2 lanes) take the one-pixel path; wider rows end on an
        // overlapping block.
        for w in (7..=45).chain([54, 55, 56, 70, 71, 100]) {
            let img = noise(w, 13, w as u64);
            for &(n, t) in &[(9, 20), (9, 0), (11, 35), (12, 5), (10, 255)] {
                let p = FastParams { threshold: t, arc_length: n, nonmax_suppression: true };
                assert_eq!(fast(img.view(), &p).unwrap(), fast_naive(img.view(), &p), "w {w} n {n} t {t}");
            }
        }
    }

    #[test]
    fn the_portable_lanes_give_the_dispatched_keypoints() {
        // On a CPU with AVX2 `fast` runs 32 lanes; the portable 16 lanes must agree bit for bit.
        for w in [7, 21, 22, 37, 38, 39, 64, 100, 131] {
            let img = noise(w, 17, 100 + w as u64);
            for &(n, t, nms) in &[(9, 20, true), (9, 3, false), (12, 10, true), (10, 0, false)] {
                let p = FastParams { threshold: t, arc_length: n, nonmax_suppression: nms };
                assert_eq!(detect::<u8x16>((), img.view(), &p), fast(img.view(), &p).unwrap(), "w {w} n {n} t {t}");
            }
        }
    }

    #[test]
    fn saturated_pixels_score_like_the_definition() {
        // Centres near 0 and 255 saturate v ± t; the lane arithmetic must not wrap.
        let img = GrayImage::from_fn(48, 20, |x, y| match (x * 7 + y * 13) % 5 {
            0 => 0,
            1 => 255,
            2 => 250,
            3 => 3,
            _ => 128,
        });
        for t in [0, 1, 20, 254, 255] {
            for nms in [true, false] {
                let p = FastParams { threshold: t, arc_length: 9, nonmax_suppression: nms };
                assert_eq!(fast(img.view(), &p).unwrap(), fast_naive(img.view(), &p), "t {t} nms {nms}");
            }
        }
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
