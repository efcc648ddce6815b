//! Semi-global matching (Hirschmüller 2008) on census costs.
//!
//! Along each path direction r the cost of disparity d at pixel p is smoothed by
//!
//! ```text
//! L_r(p, d) = C(p, d) + min( L_r(p−r, d),  L_r(p−r, d±1) + P1,  min_k L_r(p−r, k) + P2 ) − min_k L_r(p−r, k)
//! S(p, d)   = Σ_r L_r(p, d)
//! ```
//!
//! and the disparity is the winner of S. Five paths (left→right, right→left, and the three
//! from the row above) need only one top-to-bottom sweep and a few rows of memory; eight paths
//! add a bottom-to-top sweep over a stored `W·H·D` volume of the forward sums. Every cost and
//! sum is `i16` with a contiguous disparity axis, so each update is a handful of vector
//! instructions per 8 or 16 disparities. C is the 5×5 census Hamming distance (0…24).

use super::cost::{census_5x5, reversed_row};
use super::disparity::{check_pair, filter_speckles, DisparityMap};
#[cfg(target_arch = "x86_64")]
use super::lanes::Avx2;
use super::lanes::{Lanes, Portable};
use super::select::{left_right_check, pick, Selection};
use crate::{Image, ImageView};
use sensorkit_core::error::{Error, Result};

/// Which aggregation paths SGM sums.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SgmPaths {
    /// Left→right, right→left, top-left, top, top-right: one sweep (OpenCV's `MODE_SGBM`).
    Five,
    /// All eight neighbours' directions: two sweeps and a cost volume (OpenCV's `MODE_HH`).
    /// The volume (`W·H·D` i16) stays allocated on the calling thread for the next call.
    Eight,
}

/// Parameters of [`semi_global_matching`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SgmParams {
    /// Disparities `0 ≤ d < max_disparity` are searched (OpenCV's `numDisparities`). Default 64.
    pub max_disparity: usize,
    /// Aggregation paths. Default [`SgmPaths::Five`].
    pub paths: SgmPaths,
    /// Penalty of a ±1 disparity step between neighbours, in census bits. Default 3.
    pub p1: i16,
    /// Penalty of a larger jump (≥ P1). Default 40.
    pub p2: i16,
    /// Uniqueness margin in percent; default `Some(5)`.
    pub uniqueness_ratio: Option<u32>,
    /// Parabola sub-pixel refinement. Default true.
    pub subpixel: bool,
    /// Left-right check tolerance in pixels; default `Some(1.0)`.
    pub left_right_max_diff: Option<f32>,
    /// Speckle filter: regions smaller than this many pixels are removed. Default 100.
    pub speckle_window: usize,
    /// Disparity step that separates two speckle regions, pixels. Default 2.
    pub speckle_range: f32,
    /// Use the rayon pool (feature `parallel`); the result is the same.
    pub parallel: bool,
}

impl Default for SgmParams {
    fn default() -> Self {
        Self {
            max_disparity: 64,
            paths: SgmPaths::Five,
            p1: 3,
            p2: 40,
            uniqueness_ratio: Some(5),
            subpixel: true,
            left_right_max_diff: Some(1.0),
            speckle_window: 100,
            speckle_range: 2.0,
            parallel: false,
        }
    }
}

/// Cost of the disparities whose right pixel falls off the image: the middle of the census range.
const OFF_IMAGE_COST: i16 = 12;
/// Padding of the path vectors at d = −1 and d = D: never the minimum, and `+ P1` cannot overflow.
const PAD: i16 = 0x3fff;
/// Largest admissible P2: eight paths of (24 + P2) must fit in `i16`.
const MAX_P2: i16 = 3000;

/// Dense disparity of a rectified pair by semi-global matching.
///
/// ```
/// use sensorkit::vision::{Image, stereo::{semi_global_matching, SgmParams}};
/// let tex = |x: usize, y: usize| ((x * 7919 + y * 104729) % 251) as u8;
/// let left = Image::from_fn(64, 32, |x, y| tex(x + 100 - 5, y));
/// let right = Image::from_fn(64, 32, |x, y| tex(x + 100, y));
/// let d = semi_global_matching(left.view(), right.view(), &SgmParams { max_disparity: 16, ..Default::default() })?;
/// assert!((d.disparity.get(40, 16).unwrap() - 5.0).abs() < 0.5);
/// # Ok::<(), sensorkit::Error>(())
/// ```
pub fn semi_global_matching(
    left: ImageView<'_, u8>,
    right: ImageView<'_, u8>,
    params: &SgmParams,
) -> Result<DisparityMap> {
    if !(params.p1 >= 0 && params.p2 >= params.p1 && params.p2 <= MAX_P2) {
        return Err(Error::invalid(format!(
            "SGM penalties P1 = {}, P2 = {} must satisfy 0 ≤ P1 ≤ P2 ≤ {MAX_P2}",
            params.p1, params.p2
        )));
    }
    if !check_pair(&left, &right, params.max_disparity, params.speckle_range)? {
        return Ok(DisparityMap::empty(left.width(), left.height()));
    }
    #[cfg(target_arch = "x86_64")]
    if let Some(lanes) = Avx2::detect() {
        return Ok(sgm_with(lanes, left, right, params));
    }
    Ok(sgm_with(Portable, left, right, params))
}

/// SGM of a checked pair with the given kernels (every [`Lanes`] gives the same map).
pub(super) fn sgm_with<L: Lanes>(
    lanes: L,
    left: ImageView<'_, u8>,
    right: ImageView<'_, u8>,
    params: &SgmParams,
) -> DisparityMap {
    let (w, h) = (left.width(), left.height());
    let dp = params.max_disparity.div_ceil(16) * 16;
    let codes = census_pair(left, right, params.parallel);
    let ctx = Ctx { cl: &codes.0, cr: &codes.1, w, h, dp, params };
    let mut out = DisparityMap::empty(w, h);
    let (ambiguous, inconsistent) = match params.paths {
        SgmPaths::Five => five_paths(lanes, &ctx, &mut out.disparity),
        SgmPaths::Eight => eight_paths(lanes, &ctx, &mut out.disparity),
    };
    out.ambiguous_pixels = ambiguous;
    out.inconsistent_pixels = inconsistent;
    out.border_pixels = 0;
    out.speckle_pixels = filter_speckles(&mut out.disparity, params.speckle_window, params.speckle_range);
    out.recount();
    out
}

fn census_pair(left: ImageView<'_, u8>, right: ImageView<'_, u8>, parallel: bool) -> (Image<u32>, Image<u32>) {
    #[cfg(feature = "parallel")]
    if parallel {
        return rayon::join(|| census_5x5(left), || census_5x5(right));
    }
    let _ = parallel;
    (census_5x5(left), census_5x5(right))
}

struct Ctx<'a> {
    cl: &'a Image<u32>,
    cr: &'a Image<u32>,
    w: usize,
    h: usize,
    dp: usize,
    params: &'a SgmParams,
}

impl Ctx<'_> {
    /// The census cost row y: `out[x·dp + d]`, with d > x and d ≥ max_disparity set to a constant.
    #[inline(always)]
    fn cost_row<L: Lanes>(&self, lanes: L, y: usize, rev: &mut Vec<u32>, out: &mut [i16]) {
        reversed_row(self.cr.row(y), self.dp, rev);
        lanes.hamming_row(self.cl.row(y), rev, self.dp, out);
        let dmax = self.params.max_disparity;
        for (x, c) in out.chunks_exact_mut(self.dp).enumerate() {
            let first_bad = (x + 1).min(dmax);
            c[first_bad..].fill(OFF_IMAGE_COST);
        }
    }

    fn selection(&self) -> Selection {
        Selection { uniqueness_ratio: self.params.uniqueness_ratio, subpixel: self.params.subpixel }
    }

    /// Winner-takes-all on the summed costs of row y; returns (ambiguous, inconsistent).
    #[inline(always)]
    fn select_row<L: Lanes>(
        &self,
        lanes: L,
        s: &[i16],
        row: &mut [f32],
        win: &mut [i16],
        right: &mut Vec<(i16, f32)>,
    ) -> (usize, usize) {
        let sel = self.selection();
        let mut ambiguous = 0;
        win.fill(i16::MAX);
        for (x, (sx, (d, c))) in s.chunks_exact(self.dp).zip(row.iter_mut().zip(win.iter_mut())).enumerate() {
            let n = self.params.max_disparity.min(x + 1);
            match pick(lanes, &sx[..n], &sel) {
                Ok((dd, cc)) => {
                    *d = dd;
                    *c = cc;
                }
                Err(_) => {
                    *d = f32::INFINITY;
                    ambiguous += 1;
                }
            }
        }
        let inconsistent = match self.params.left_right_max_diff {
            Some(tol) => left_right_check(row, win, tol, right),
            None => 0,
        };
        (ambiguous, inconsistent)
    }
}

/// One path update over all disparities, `out[1..=dp]` from `prev[0..dp+2]` (padded) with
/// predecessor minimum `m`; adds into `s` and returns the new minimum.
#[inline(always)]
pub(super) fn path_step(c: &[i16], prev: &[i16], m: i16, p1: i16, p2: i16, out: &mut [i16], s: &mut [i16]) -> i16 {
    let dp = c.len();
    let (lo, mid, hi) = (&prev[..dp], &prev[1..dp + 1], &prev[2..dp + 2]);
    let out = &mut out[1..dp + 1];
    let s = &mut s[..dp];
    let jump = m + p2;
    let mut new_min = i16::MAX;
    for i in 0..dp {
        let v = c[i] + mid[i].min(lo[i].min(hi[i]) + p1).min(jump) - m;
        out[i] = v;
        s[i] += v;
        new_min = new_min.min(v);
    }
    new_min
}

/// The four path updates of a sweep step, fused so that `s` is written once.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(super) fn path_step4(
    c: &[i16],
    prev: [&[i16]; 4],
    m: [i16; 4],
    p1: i16,
    p2: i16,
    out: [&mut [i16]; 4],
    s: &mut [i16],
) -> [i16; 4] {
    let dp = c.len();
    let [a, b, cc, e] = prev;
    let (a0, a1, a2) = (&a[..dp], &a[1..dp + 1], &a[2..dp + 2]);
    let (b0, b1, b2) = (&b[..dp], &b[1..dp + 1], &b[2..dp + 2]);
    let (c0, c1, c2) = (&cc[..dp], &cc[1..dp + 1], &cc[2..dp + 2]);
    let (e0, e1, e2) = (&e[..dp], &e[1..dp + 1], &e[2..dp + 2]);
    let [oa, ob, oc, oe] = out;
    let (oa, ob, oc, oe) = (&mut oa[1..dp + 1], &mut ob[1..dp + 1], &mut oc[1..dp + 1], &mut oe[1..dp + 1]);
    let s = &mut s[..dp];
    let j = [m[0] + p2, m[1] + p2, m[2] + p2, m[3] + p2];
    let mut n = [i16::MAX; 4];
    for i in 0..dp {
        let ci = c[i];
        let va = ci + a1[i].min(a0[i].min(a2[i]) + p1).min(j[0]) - m[0];
        let vb = ci + b1[i].min(b0[i].min(b2[i]) + p1).min(j[1]) - m[1];
        let vc = ci + c1[i].min(c0[i].min(c2[i]) + p1).min(j[2]) - m[2];
        let ve = ci + e1[i].min(e0[i].min(e2[i]) + p1).min(j[3]) - m[3];
        oa[i] = va;
        ob[i] = vb;
        oc[i] = vc;
        oe[i] = ve;
        s[i] = va + vb + vc + ve;
        n[0] = n[0].min(va);
        n[1] = n[1].min(vb);
        n[2] = n[2].min(vc);
        n[3] = n[3].min(ve);
    }
    n
}

/// Rolling state of one sweep: the previous row of the three vertical/diagonal paths and the
/// previous pixel of the horizontal one, each vector padded to `q = dp + 2`.
struct Sweep {
    w: usize,
    q: usize,
    prev: [Vec<i16>; 3],
    cur: [Vec<i16>; 3],
    prev_min: [Vec<i16>; 3],
    cur_min: [Vec<i16>; 3],
    horiz: [Vec<i16>; 2],
    cur_min_h: i16,
    zero: Vec<i16>,
}

fn padded(n: usize, q: usize) -> Vec<i16> {
    let mut v = vec![0i16; n * q];
    for chunk in v.chunks_exact_mut(q) {
        chunk[0] = PAD;
        chunk[q - 1] = PAD;
    }
    v
}

impl Sweep {
    fn new(w: usize, dp: usize) -> Self {
        let q = dp + 2;
        let row = || padded(w, q);
        Self {
            w,
            q,
            prev: [row(), row(), row()],
            cur: [row(), row(), row()],
            prev_min: [vec![0; w], vec![0; w], vec![0; w]],
            cur_min: [vec![0; w], vec![0; w], vec![0; w]],
            horiz: [padded(1, q), padded(1, q)],
            cur_min_h: 0,
            zero: padded(1, q),
        }
    }

    /// One row: fills `s` with the sum of the four paths (vertical, the two diagonals, and the
    /// horizontal one along the sweep's x order: left→right, or right→left when `reverse`).
    #[inline(always)]
    fn row<L: Lanes>(&mut self, lanes: L, c: &[i16], reverse: bool, p1: i16, p2: i16, s: &mut [i16]) {
        let (w, q) = (self.w, self.q);
        let dp = q - 2;
        for k in 0..w {
            let x = if reverse { w - 1 - k } else { k };
            // Diagonal "behind" in x order and "ahead" in x order, from the previous row.
            let behind = if reverse { x + 1 } else { x.wrapping_sub(1) };
            let ahead = if reverse { x.wrapping_sub(1) } else { x + 1 };
            let pv = &self.prev[0][x * q..(x + 1) * q];
            let (pa, ma) = if behind < w {
                (&self.prev[1][behind * q..(behind + 1) * q], self.prev_min[1][behind])
            } else {
                (&self.zero[..], 0)
            };
            let (pb, mb) = if ahead < w {
                (&self.prev[2][ahead * q..(ahead + 1) * q], self.prev_min[2][ahead])
            } else {
                (&self.zero[..], 0)
            };
            let [h0, h1] = &mut self.horiz;
            let (ph, mh) = if k == 0 { (&self.zero[..], 0) } else { (&h0[..], self.cur_min_h) };
            let [c0, c1, c2] = &mut self.cur;
            let mins = lanes.path_step4(
                &c[x * dp..(x + 1) * dp],
                [pv, pa, pb, ph],
                [self.prev_min[0][x], ma, mb, mh],
                p1,
                p2,
                [&mut c0[x * q..(x + 1) * q], &mut c1[x * q..(x + 1) * q], &mut c2[x * q..(x + 1) * q], &mut h1[..]],
                &mut s[x * dp..(x + 1) * dp],
            );
            std::mem::swap(h0, h1);
            self.cur_min[0][x] = mins[0];
            self.cur_min[1][x] = mins[1];
            self.cur_min[2][x] = mins[2];
            self.cur_min_h = mins[3];
        }
        std::mem::swap(&mut self.prev, &mut self.cur);
        std::mem::swap(&mut self.prev_min, &mut self.cur_min);
    }
}

/// Costs of the rows `y0..y0 + n` into `buf` (in parallel when asked; same values).
fn cost_rows<L: Lanes>(lanes: L, ctx: &Ctx<'_>, y0: usize, n: usize, buf: &mut [i16], rev: &mut Vec<u32>) {
    let cells = ctx.w * ctx.dp;
    #[cfg(feature = "parallel")]
    if ctx.params.parallel {
        use rayon::prelude::*;
        buf.par_chunks_mut(cells)
            .take(n)
            .enumerate()
            .for_each(|(k, out)| lanes.run(|| ctx.cost_row(lanes, y0 + k, &mut Vec::new(), out)));
        return;
    }
    for (k, out) in buf.chunks_mut(cells).take(n).enumerate() {
        lanes.run(|| ctx.cost_row(lanes, y0 + k, rev, out));
    }
}

/// The one-sweep five-path SGM; returns (ambiguous, inconsistent) counts.
fn five_paths<L: Lanes>(lanes: L, ctx: &Ctx<'_>, disp: &mut Image<f32>) -> (usize, usize) {
    let (w, h, dp) = (ctx.w, ctx.h, ctx.dp);
    let (p1, p2) = (ctx.params.p1, ctx.params.p2);
    let q = dp + 2;
    let cells = w * dp;
    let block = if ctx.params.parallel { 16 } else { 1 };
    let mut costs = vec![0i16; block * cells];
    let mut s = vec![0i16; cells];
    let mut sweep = Sweep::new(w, dp);
    let zero = padded(1, q);
    let mut rl = [padded(1, q), padded(1, q)];
    let mut win = vec![0i16; w];
    let mut right = Vec::new();
    let mut rev = Vec::new();
    let (mut ambiguous, mut inconsistent) = (0, 0);
    for y0 in (0..h).step_by(block) {
        let n = block.min(h - y0);
        cost_rows(lanes, ctx, y0, n, &mut costs, &mut rev);
        for (k, c) in costs.chunks_exact(cells).take(n).enumerate() {
            let row = disp.row_mut(y0 + k);
            let (a, i) = lanes.run(|| {
                sweep.row(lanes, c, false, p1, p2, &mut s);
                let mut m = 0;
                for x in (0..w).rev() {
                    let [r0, r1] = &mut rl;
                    let prev = if x + 1 == w { &zero[..] } else { &r0[..] };
                    let sx = &mut s[x * dp..(x + 1) * dp];
                    m = lanes.path_step(&c[x * dp..(x + 1) * dp], prev, m, p1, p2, r1, sx);
                    std::mem::swap(r0, r1);
                }
                ctx.select_row(lanes, &s, row, &mut win, &mut right)
            });
            ambiguous += a;
            inconsistent += i;
        }
    }
    (ambiguous, inconsistent)
}

/// One sweep of four paths over all rows (top to bottom, or bottom to top with x reversed),
/// writing each row's sum into `vol`.
fn sweep_into<L: Lanes>(lanes: L, ctx: &Ctx<'_>, backward: bool, vol: &mut [i16]) {
    let cells = ctx.w * ctx.dp;
    let mut sweep = Sweep::new(ctx.w, ctx.dp);
    let mut c = vec![0i16; cells];
    let mut rev = Vec::new();
    for k in 0..ctx.h {
        let y = if backward { ctx.h - 1 - k } else { k };
        let s = &mut vol[y * cells..(y + 1) * cells];
        lanes.run(|| {
            ctx.cost_row(lanes, y, &mut rev, &mut c);
            sweep.row(lanes, &c, backward, ctx.params.p1, ctx.params.p2, s);
        });
    }
}

/// Eight-path SGM: a forward sweep into a volume, then the backward sweep; returns
/// (ambiguous, inconsistent) counts.
fn eight_paths<L: Lanes>(lanes: L, ctx: &Ctx<'_>, disp: &mut Image<f32>) -> (usize, usize) {
    let (w, h, dp) = (ctx.w, ctx.h, ctx.dp);
    let cells = w * dp;
    let mut forward = VOLUME.with_borrow_mut(std::mem::take);
    // Every cell is written by the forward sweep before it is read: no need to clear it.
    forward.resize(h * cells, 0);
    let counts = eight_paths_in(lanes, ctx, disp, &mut forward);
    VOLUME.set(forward);
    counts
}

thread_local! {
    /// The forward sums of eight-path SGM, kept between calls on a thread: a fresh `W·H·D`
    /// volume (39 MB at 640×480×64) costs more in page faults than the sweep that fills it.
    static VOLUME: std::cell::RefCell<Vec<i16>> = const { std::cell::RefCell::new(Vec::new()) };
}

fn eight_paths_in<L: Lanes>(lanes: L, ctx: &Ctx<'_>, disp: &mut Image<f32>, forward: &mut [i16]) -> (usize, usize) {
    let (w, h, dp) = (ctx.w, ctx.h, ctx.dp);
    let cells = w * dp;
    #[cfg(feature = "parallel")]
    if ctx.params.parallel {
        use rayon::prelude::*;
        let mut backward = vec![0i16; h * cells];
        rayon::join(|| sweep_into(lanes, ctx, false, forward), || sweep_into(lanes, ctx, true, &mut backward));
        let counts: Vec<(usize, usize)> = disp
            .as_mut_slice()
            .par_chunks_mut(w)
            .zip(forward.par_chunks(cells).zip(backward.par_chunks_mut(cells)))
            .map(|(row, (f, b))| {
                lanes.run(|| {
                    lanes.add(b, f);
                    ctx.select_row(lanes, b, row, &mut vec![0; w], &mut Vec::new())
                })
            })
            .collect();
        return counts.iter().fold((0, 0), |(a, i), &(da, di)| (a + da, i + di));
    }
    sweep_into(lanes, ctx, false, forward);
    let mut sweep = Sweep::new(w, dp);
    let mut c = vec![0i16; cells];
    let mut s = vec![0i16; cells];
    let mut rev = Vec::new();
    let mut win = vec![0i16; w];
    let mut right = Vec::new();
    let (mut ambiguous, mut inconsistent) = (0, 0);
    for y in (0..h).rev() {
        let (f, row) = (&forward[y * cells..(y + 1) * cells], disp.row_mut(y));
        let (a, i) = lanes.run(|| {
            ctx.cost_row(lanes, y, &mut rev, &mut c);
            sweep.row(lanes, &c, true, ctx.params.p1, ctx.params.p2, &mut s);
            lanes.add(&mut s, f);
            ctx.select_row(lanes, &s, row, &mut win, &mut right)
        });
        ambiguous += a;
        inconsistent += i;
    }
    (ambiguous, inconsistent)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stereo::test_pairs::shifted_pair;

    /// Direct SGM over one path direction (dx, dy) with plain loops, as the reference.
    fn naive_path(c: &[Vec<Vec<i32>>], dx: i64, dy: i64, p1: i32, p2: i32) -> Vec<Vec<Vec<i32>>> {
        let (h, w, d) = (c.len(), c[0].len(), c[0][0].len());
        let mut l = vec![vec![vec![0i32; d]; w]; h];
        let ys: Vec<usize> = if dy > 0 { (0..h).rev().collect() } else { (0..h).collect() };
        let xs: Vec<usize> = if dx > 0 { (0..w).rev().collect() } else { (0..w).collect() };
        // A pixel's predecessor is p + (dx, dy); iterate so that it is done first.
        for &y in &ys {
            for &x in &xs {
                let (px, py) = (x as i64 + dx, y as i64 + dy);
                let prev = (px >= 0 && py >= 0 && (px as usize) < w && (py as usize) < h)
                    .then(|| l[py as usize][px as usize].clone());
                for k in 0..d {
                    l[y][x][k] = c[y][x][k]
                        + match &prev {
                            None => 0,
                            Some(p) => {
                                let m = *p.iter().min().unwrap();
                                let mut best = p[k].min(m + p2);
                                if k > 0 {
                                    best = best.min(p[k - 1] + p1);
                                }
                                if k + 1 < d {
                                    best = best.min(p[k + 1] + p1);
                                }
                                best - m
                            }
                        };
                }
            }
        }
        l
    }

    fn naive_sgm(l: &Image<u8>, r: &Image<u8>, params: &SgmParams) -> Image<f32> {
        let dp = params.max_disparity.div_ceil(16) * 16;
        let (cl, cr) = (census_5x5(l.view()), census_5x5(r.view()));
        let ctx = Ctx { cl: &cl, cr: &cr, w: l.width(), h: l.height(), dp, params };
        let mut row = vec![0i16; l.width() * dp];
        let costs: Vec<Vec<Vec<i32>>> = (0..l.height())
            .map(|y| {
                ctx.cost_row(Portable, y, &mut Vec::new(), &mut row);
                row.chunks_exact(dp).map(|c| c.iter().map(|&v| i32::from(v)).collect()).collect()
            })
            .collect();
        let dirs: &[(i64, i64)] = match params.paths {
            SgmPaths::Five => &[(-1, 0), (1, 0), (-1, -1), (0, -1), (1, -1)],
            SgmPaths::Eight => &[(-1, 0), (1, 0), (-1, -1), (0, -1), (1, -1), (-1, 1), (0, 1), (1, 1)],
        };
        let paths: Vec<_> =
            dirs.iter().map(|&(dx, dy)| naive_path(&costs, dx, dy, params.p1.into(), params.p2.into())).collect();
        Image::from_fn(l.width(), l.height(), |x, y| {
            let n = params.max_disparity.min(x + 1);
            let s: Vec<i32> = (0..n).map(|k| paths.iter().map(|p| p[y][x][k]).sum()).collect();
            (0..n).min_by_key(|&k| (s[k], k)).unwrap() as f32
        })
    }

    #[test]
    fn fused_sweeps_equal_a_naive_sgm_on_every_path_set() {
        let (l, r) = shifted_pair(37, 23, 4, 5);
        for paths in [SgmPaths::Five, SgmPaths::Eight] {
            let params = SgmParams {
                max_disparity: 20,
                paths,
                uniqueness_ratio: None,
                subpixel: false,
                left_right_max_diff: None,
                speckle_window: 0,
                ..Default::default()
            };
            let fast = semi_global_matching(l.view(), r.view(), &params).unwrap();
            let slow = naive_sgm(&l, &r, &params);
            assert_eq!(fast.disparity, slow, "{paths:?}");
        }
    }

    #[test]
    fn constant_shift_is_recovered_by_both_path_sets() {
        let (l, r) = shifted_pair(90, 40, 9, 1);
        for paths in [SgmPaths::Five, SgmPaths::Eight] {
            let d =
                semi_global_matching(l.view(), r.view(), &SgmParams { max_disparity: 24, paths, ..Default::default() })
                    .unwrap();
            let inner: Vec<f32> = (2..38)
                .flat_map(|y| (30..88).map(move |x| (x, y)))
                .map(|(x, y)| d.disparity.get(x, y).unwrap())
                .collect();
            let good = inner.iter().filter(|v| (*v - 9.0).abs() < 0.5).count();
            assert!(good as f64 > 0.97 * inner.len() as f64, "{paths:?}: {good} of {}", inner.len());
        }
    }

    #[cfg(feature = "parallel")]
    #[test]
    fn parallel_sgm_gives_the_same_map() {
        let (l, r) = shifted_pair(70, 45, 6, 8);
        for paths in [SgmPaths::Five, SgmPaths::Eight] {
            let p = SgmParams { max_disparity: 20, paths, ..Default::default() };
            let serial = semi_global_matching(l.view(), r.view(), &p).unwrap();
            let parallel = semi_global_matching(l.view(), r.view(), &SgmParams { parallel: true, ..p }).unwrap();
            assert_eq!(serial, parallel, "{paths:?}");
        }
    }

    #[test]
    fn bad_penalties_are_refused() {
        let img = Image::<u8>::new(30, 30);
        for (p1, p2) in [(-1, 10), (10, 5), (1, 5000)] {
            let p = SgmParams { p1, p2, max_disparity: 8, ..Default::default() };
            assert!(semi_global_matching(img.view(), img.view(), &p).is_err(), "{p1} {p2}");
        }
    }
}
