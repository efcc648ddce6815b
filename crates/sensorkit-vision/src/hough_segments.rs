//! Progressive probabilistic Hough transform (Matas, Galambos and Kittler 2000), OpenCV's
//! `HoughLinesP`: line segments from a binary edge image.
//!
//! Edge pixels are drawn at random without replacement. Each drawn pixel votes in every angle
//! row (the vote of [`super::hough_lines()`]); when its best cell reaches `threshold`, the line
//! through the pixel along that cell's direction is walked both ways in 16.16 fixed point, over
//! gaps of at most `max_gap` pixels. If the walk spans at least `min_length` pixels in x or y,
//! it is a segment, and its pixels withdraw their votes. Either way the walked pixels leave the
//! pool, so each pixel belongs to at most one segment.
//!
//! The random order comes from OpenCV's multiply-with-carry generator
//! (`x ← (x mod 2³²)·4164903690 + ⌊x / 2³²⌋`), seeded by [`HoughSegmentsParams::seed`]; the
//! default seed is OpenCV's (`2⁶⁴ − 1`), which makes the segments those of `cv::HoughLinesP`.
//! The same seed gives the same segments.

use super::hough_lines::{check_resolution, num_rho};
use super::hough_segment_grid::SegmentGrid;
use super::hough_vote::round_even;
use super::image::ImageView;
use sensorkit_core::error::{Error, Result};

/// Parameters of [`hough_segments`] (`HoughLinesP(edges, rho, theta, threshold, minLineLength,
/// maxLineGap)`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HoughSegmentsParams {
    /// ρ resolution in pixels (> 0). Default 1.
    pub rho: f64,
    /// θ resolution in radians (> 0). Default π/180.
    pub theta: f64,
    /// Votes a line needs before it is walked (≥ 1). Default 50.
    pub threshold: usize,
    /// Shortest segment, in pixels along x or y (≥ 0). Default 30.
    pub min_length: f64,
    /// Longest gap between edge pixels of one segment, in pixels (≥ 0). Default 5.
    pub max_gap: f64,
    /// At most this many segments. Default `usize::MAX`.
    pub max_segments: usize,
    /// Seed of the pixel order; the default `u64::MAX` is OpenCV's.
    pub seed: u64,
}

impl Default for HoughSegmentsParams {
    fn default() -> Self {
        HoughSegmentsParams {
            rho: 1.0,
            theta: std::f64::consts::PI / 180.0,
            threshold: 50,
            min_length: 30.0,
            max_gap: 5.0,
            max_segments: usize::MAX,
            seed: u64::MAX,
        }
    }
}

/// A line segment between two edge pixels.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ImageSegment {
    /// One end (x, y).
    pub start: [i32; 2],
    /// The other end (x, y).
    pub end: [i32; 2],
}

impl ImageSegment {
    /// Euclidean length in pixels.
    pub fn length(&self) -> f64 {
        f64::from(self.end[0] - self.start[0]).hypot(f64::from(self.end[1] - self.start[1]))
    }
}

/// The output of [`hough_segments`].
#[derive(Debug, Clone, PartialEq)]
pub struct HoughSegmentsResult {
    /// Segments in the order they were found.
    pub segments: Vec<ImageSegment>,
}

/// OpenCV's `cv::RNG`: multiply-with-carry on 64 bits.
struct MwcRng(u64);

impl MwcRng {
    fn new(seed: u64) -> Self {
        MwcRng(if seed == 0 { 0xffff_ffff } else { seed })
    }
    fn next_u32(&mut self) -> u32 {
        self.0 = (self.0 & 0xffff_ffff).wrapping_mul(4_164_903_690).wrapping_add(self.0 >> 32);
        self.0 as u32
    }
    /// Uniform in `0..n` (n > 0), as `cv::RNG::uniform(0, n)`.
    fn below(&mut self, n: usize) -> usize {
        (self.next_u32() as usize) % n
    }
}

/// Probabilistic Hough segments of a binary edge image (non-zero = edge).
///
/// An empty image or one without edges gives no segments; out-of-range parameters and images
/// of 2³¹ pixels or more (rounded up to powers of two per side) are [`Error::InvalidInput`].
pub fn hough_segments(edges: ImageView<'_, u8>, params: &HoughSegmentsParams) -> Result<HoughSegmentsResult> {
    let HoughSegmentsParams { rho, theta, threshold, min_length, max_gap, max_segments, seed } = *params;
    let numangle = check_resolution(rho, theta, 0.0, std::f64::consts::PI)?;
    if threshold == 0 {
        return Err(Error::invalid("HoughLinesP threshold must be ≥ 1"));
    }
    if !(min_length.is_finite() && min_length >= 0.0 && max_gap.is_finite() && max_gap >= 0.0) {
        return Err(Error::invalid(format!("HoughLinesP min length {min_length} and max gap {max_gap} must be ≥ 0")));
    }
    let (w, h) = (edges.width(), edges.height());
    let mut segments = Vec::new();
    if edges.is_empty() || max_segments == 0 {
        return Ok(HoughSegmentsResult { segments });
    }
    // OpenCV's HoughLinesP uses numangle = round(π/Δθ) and no f32 angle accumulation.
    let numangle = ((std::f64::consts::PI / theta).round() as usize).clamp(1, numangle.max(1));
    let numrho = num_rho(w, h, rho)?;
    let grid = SegmentGrid::new(w, h, theta, 1.0 / rho, numangle, numrho)?;
    // The pool holds pixels as `y · 2^xbits + x` in 32 bits: it is read at random, and half the
    // size of an (x, y) pair leaves more of the cache to the vote grid. Below 2³¹ pixels the
    // walk's i32 pixel indices cannot overflow either.
    let bits = |n: usize| usize::BITS - (n - 1).leading_zeros();
    let xbits = bits(w);
    if xbits + bits(h) > 31 {
        return Err(Error::invalid(format!("HoughLinesP image of {w} × {h} pixels is too large")));
    }
    let mut mask = EdgeMask(vec![0u64; (w * h).div_ceil(64)]);
    let mut pool: Vec<u32> = Vec::new();
    for y in 0..h {
        for (x, &v) in edges.row(y).iter().enumerate() {
            if v != 0 {
                mask.set(y * w + x);
                pool.push(((y << xbits) | x) as u32);
            }
        }
    }
    let threshold = i32::try_from(threshold).unwrap_or(i32::MAX);
    let walk = Walk { threshold, max_gap, min_length, max_segments, seed, w, h, xbits };
    // A cell's count stays within ± the number of edge pixels: below 2¹⁵ pixels i16 counts are
    // exact and halve the grid's footprint (each drawn pixel touches a cell in every angle row).
    if pool.len() < i16::MAX as usize {
        progressive(&grid, &walk, vec![0i16; grid.len()], &mut mask, pool, &mut segments);
    } else {
        progressive(&grid, &walk, vec![0i32; grid.len()], &mut mask, pool, &mut segments);
    }
    Ok(HoughSegmentsResult { segments })
}

/// The edge pixels still in the pool, one bit per pixel (row-major): the draws read it at
/// random, and at 1/8 of a byte mask it leaves the cache to the vote grid.
struct EdgeMask(Vec<u64>);

impl EdgeMask {
    #[inline(always)]
    fn get(&self, i: usize) -> bool {
        self.0[i / 64] >> (i % 64) & 1 != 0
    }
    #[inline(always)]
    fn set(&mut self, i: usize) {
        self.0[i / 64] |= 1 << (i % 64);
    }
    #[inline(always)]
    fn clear(&mut self, i: usize) {
        self.0[i / 64] &= !(1 << (i % 64));
    }
}

/// A signed vote counter, i16 or i32: a segment's pixels withdraw votes they may never have
/// cast (pixels not drawn yet), so counts go negative, by at most the number of edge pixels.
trait Count: Copy + Ord + Default {
    /// Adds one vote and gives the new count.
    fn inc(&mut self) -> Self;
    fn dec(&mut self);
    fn get(self) -> i32;
}

impl Count for i16 {
    #[inline(always)]
    fn get(self) -> i32 {
        i32::from(self)
    }
    #[inline(always)]
    fn inc(&mut self) -> i16 {
        *self = self.wrapping_add(1);
        *self
    }
    #[inline(always)]
    fn dec(&mut self) {
        *self = self.wrapping_sub(1);
    }
}

impl Count for i32 {
    #[inline(always)]
    fn get(self) -> i32 {
        self
    }
    #[inline(always)]
    fn inc(&mut self) -> i32 {
        *self = self.wrapping_add(1);
        *self
    }
    #[inline(always)]
    fn dec(&mut self) {
        *self = self.wrapping_sub(1);
    }
}

/// Adds a vote to each cell `acc[r]` of `rs` (distinct cells) and gives the largest count
/// (at least 0); eight running maxima keep the increments independent of each other.
#[inline(always)]
fn vote<C: Count>(acc: &mut [C], rs: &[u32]) -> C {
    let mut max = [C::default(); 8];
    let chunks = rs.chunks_exact(8);
    let rest = chunks.remainder();
    for r in chunks {
        for (m, &r) in max.iter_mut().zip(r) {
            *m = (*m).max(acc[r as usize].inc());
        }
    }
    for (m, &r) in max.iter_mut().zip(rest) {
        *m = (*m).max(acc[r as usize].inc());
    }
    max.into_iter().fold(C::default(), C::max)
}

/// The walk's parameters.
struct Walk {
    threshold: i32,
    max_gap: f64,
    min_length: f64,
    max_segments: usize,
    seed: u64,
    w: usize,
    h: usize,
    /// Bits of x in a pool entry.
    xbits: u32,
}

/// The progressive probabilistic Hough loop (module docs), on a counter type `C`.
fn progressive<C: Count>(
    grid: &SegmentGrid,
    walk: &Walk,
    mut acc: Vec<C>,
    mask: &mut EdgeMask,
    mut pool: Vec<u32>,
    segments: &mut Vec<ImageSegment>,
) {
    let Walk { threshold, max_gap, min_length, max_segments, seed, w, h, xbits } = *walk;
    let xmask = (1u32 << xbits) - 1;
    let numangle = grid.numangle();
    let mut rs = vec![0u32; numangle];
    let line_gap = max_gap.round().min(1e9) as i32;
    let line_length = min_length.round().min(1e9) as i32;
    let (wi, hi) = (w as i32, h as i32);
    let mut rng = MwcRng::new(seed);
    const SHIFT: i32 = 16;
    let mut count = pool.len();
    while count > 0 {
        let idx = rng.below(count);
        let (j, i) = ((pool[idx] & xmask) as i32, (pool[idx] >> xbits) as i32);
        pool[idx] = pool[count - 1];
        count -= 1;
        if !mask.get((i * wi + j) as usize) {
            continue;
        }
        grid.cells(j, i, &mut rs);
        let max_val = vote(&mut acc, &rs);
        if max_val.get() < threshold {
            continue;
        }
        // The first angle of the most votes (each row has one of the pixel's cells).
        let max_n = rs.iter().position(|&r| acc[r as usize] == max_val).unwrap_or(0);
        // Direction of the line (along it), and the fixed-point walk set-up.
        let (cos, sin) = grid.direction(max_n);
        let (a, b) = (-sin, cos);
        let (mut x0, mut y0) = (j, i);
        let (dx0, dy0, xflag) = if a.abs() > b.abs() {
            let dy0 = round_even(b * (1 << SHIFT) as f32 / a.abs());
            y0 = (y0 << SHIFT) + (1 << (SHIFT - 1));
            (if a > 0.0 { 1 } else { -1 }, dy0, true)
        } else {
            let dx0 = round_even(a * (1 << SHIFT) as f32 / b.abs());
            x0 = (x0 << SHIFT) + (1 << (SHIFT - 1));
            (dx0, if b > 0.0 { 1 } else { -1 }, false)
        };
        let pixel = |x: i32, y: i32| if xflag { (x, y >> SHIFT) } else { (x >> SHIFT, y) };
        let mut ends = [(j, i); 2];
        for (k, end) in ends.iter_mut().enumerate() {
            let (dx, dy) = if k == 0 { (dx0, dy0) } else { (-dx0, -dy0) };
            let (mut x, mut y, mut gap) = (x0, y0, 0);
            loop {
                let (j1, i1) = pixel(x, y);
                if j1 < 0 || j1 >= wi || i1 < 0 || i1 >= hi {
                    break;
                }
                if mask.get((i1 * wi + j1) as usize) {
                    gap = 0;
                    *end = (j1, i1);
                } else {
                    gap += 1;
                    if gap > line_gap {
                        break;
                    }
                }
                x += dx;
                y += dy;
            }
        }
        let good = (ends[1].0 - ends[0].0).abs() >= line_length || (ends[1].1 - ends[0].1).abs() >= line_length;
        for (k, end) in ends.iter().enumerate() {
            let (dx, dy) = if k == 0 { (dx0, dy0) } else { (-dx0, -dy0) };
            let (mut x, mut y) = (x0, y0);
            loop {
                let (j1, i1) = pixel(x, y);
                // The walk stops at `end`, which the first walk reached inside the image.
                if j1 < 0 || j1 >= wi || i1 < 0 || i1 >= hi {
                    break;
                }
                let m = (i1 * wi + j1) as usize;
                if mask.get(m) {
                    if good {
                        grid.cells(j1, i1, &mut rs);
                        for &r in &rs {
                            acc[r as usize].dec();
                        }
                    }
                    mask.clear(m);
                }
                if (j1, i1) == *end {
                    break;
                }
                x += dx;
                y += dy;
            }
        }
        if good {
            segments.push(ImageSegment { start: [ends[0].0, ends[0].1], end: [ends[1].0, ends[1].1] });
            if segments.len() >= max_segments {
                return;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::GrayImage;

    #[test]
    fn a_dashed_line_is_one_segment_when_the_gaps_are_short() {
        let mut img = GrayImage::new(80, 40);
        for x in 10..70 {
            if x % 5 != 0 {
                img.set(x, 20, 255);
            }
        }
        let r = hough_segments(img.view(), &HoughSegmentsParams { threshold: 10, ..Default::default() }).unwrap();
        assert_eq!(r.segments.len(), 1, "{:?}", r.segments);
        let s = r.segments[0];
        let (lo, hi) = (s.start[0].min(s.end[0]), s.start[0].max(s.end[0]));
        assert_eq!((lo, hi, s.start[1], s.end[1]), (11, 69, 20, 20));
        assert!((s.length() - 58.0).abs() < 1e-9);
        // With no gap allowed the 4-pixel dashes are shorter than min_length: nothing.
        let p = HoughSegmentsParams { threshold: 3, max_gap: 0.0, min_length: 10.0, ..Default::default() };
        assert!(hough_segments(img.view(), &p).unwrap().segments.is_empty());
    }

    #[test]
    fn the_same_seed_gives_the_same_segments_and_bad_parameters_are_errors() {
        let mut img = GrayImage::new(50, 50);
        for t in 0..45 {
            img.set(2 + t, 3 + t, 255);
            img.set(40, t, 255);
        }
        let p = HoughSegmentsParams { threshold: 15, min_length: 20.0, ..Default::default() };
        let a = hough_segments(img.view(), &p).unwrap();
        assert_eq!(a, hough_segments(img.view(), &p).unwrap());
        assert_eq!(a.segments.len(), 2, "{:?}", a.segments);
        assert!(hough_segments(img.view(), &HoughSegmentsParams { threshold: 0, ..p }).is_err());
        assert!(hough_segments(img.view(), &HoughSegmentsParams { min_length: -1.0, ..p }).is_err());
        assert!(hough_segments(img.view(), &HoughSegmentsParams { theta: 0.0, ..p }).is_err());
        assert!(hough_segments(GrayImage::new(0, 0).view(), &p).unwrap().segments.is_empty());
    }
}
