//! Block matching: the winner of the window cost sums along each row, like OpenCV's `StereoBM`.
//!
//! ```text
//! C(x, y, d) = Σ_{|i|,|j| ≤ r} c(x + i, y + j, d),    c = |P_L(x) − P_R(x − d)|  or  Hamming(census)
//! ```
//! computed with running sums: a column sum over the 2r + 1 rows is updated once per row (one
//! row enters, one leaves), and the window sum slides along x in the same way, so the cost of a
//! pixel does not depend on the block size. All sums are `i16` over a contiguous disparity axis.

use super::cost::{census_5x5, reversed_row, sobel_prefilter};
use super::disparity::{check_pair, filter_speckles, DisparityMap, MatchingCost};
#[cfg(target_arch = "x86_64")]
use super::lanes::Avx2;
use super::lanes::{Lanes, Portable};
use super::select::{left_right_check, pick, Selection};
use crate::{Image, ImageView};
use sensorkit_core::error::{Error, Result};

/// Parameters of [`block_matching`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BlockMatchingParams {
    /// Disparities `0 ≤ d < max_disparity` are searched (OpenCV's `numDisparities`). Default 64.
    pub max_disparity: usize,
    /// Odd window side, 3…21 (the sums stay in `i16`). Default 15, as the OpenCV benchmark.
    pub block_size: usize,
    /// The per-pixel cost. Default [`MatchingCost::Sad`] on the x-Sobel pre-filter.
    pub cost: MatchingCost,
    /// Uniqueness margin in percent (OpenCV's default for BM: 15); `None` disables it.
    pub uniqueness_ratio: Option<u32>,
    /// Parabola sub-pixel refinement. Default true.
    pub subpixel: bool,
    /// Left-right check tolerance in pixels (OpenCV's `disp12MaxDiff`); default `Some(1.0)`.
    pub left_right_max_diff: Option<f32>,
    /// Speckle filter: regions smaller than this are removed (0 = off, the default as in BM).
    pub speckle_window: usize,
    /// Disparity step that separates two speckle regions, pixels. Default 1.
    pub speckle_range: f32,
    /// Split the rows over the rayon pool (feature `parallel`); the result is the same.
    pub parallel: bool,
}

impl Default for BlockMatchingParams {
    fn default() -> Self {
        Self {
            max_disparity: 64,
            block_size: 15,
            cost: MatchingCost::Sad,
            uniqueness_ratio: Some(15),
            subpixel: true,
            left_right_max_diff: Some(1.0),
            speckle_window: 0,
            speckle_range: 1.0,
            parallel: false,
        }
    }
}

/// Pre-filter cap of the SAD cost (OpenCV's `preFilterCap` default 31).
const PREFILTER_CAP: u8 = 31;

/// The transformed images a cost row is computed from.
enum Transformed {
    Sad { left: Image<u8>, right: Image<u8> },
    Census { left: Image<u32>, right: Image<u32> },
}

impl Transformed {
    fn new(left: ImageView<'_, u8>, right: ImageView<'_, u8>, cost: MatchingCost) -> Self {
        match cost {
            MatchingCost::Sad => Transformed::Sad {
                left: sobel_prefilter(left, PREFILTER_CAP),
                right: sobel_prefilter(right, PREFILTER_CAP),
            },
            MatchingCost::Census => Transformed::Census { left: census_5x5(left), right: census_5x5(right) },
        }
    }
}

/// Scratch for one cost row.
#[derive(Default)]
pub(super) struct RowScratch {
    rev_u8: Vec<u8>,
    rev_u32: Vec<u32>,
}

impl Transformed {
    #[inline(always)]
    fn cost_row<L: Lanes>(&self, lanes: L, y: usize, dp: usize, scratch: &mut RowScratch, out: &mut [i16]) {
        match self {
            Transformed::Sad { left, right } => {
                reversed_row(right.row(y), dp, &mut scratch.rev_u8);
                lanes.absdiff_row(left.row(y), &scratch.rev_u8, dp, out);
            }
            Transformed::Census { left, right } => {
                reversed_row(right.row(y), dp, &mut scratch.rev_u32);
                lanes.hamming_row(left.row(y), &scratch.rev_u32, dp, out);
            }
        }
    }
}

impl Transformed {
    /// Row `y` enters the window in place of the row in `slot`: `colsum += new − old`.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn replace_row<L: Lanes>(
        &self,
        lanes: L,
        y: usize,
        dp: usize,
        scratch: &mut RowScratch,
        slot: &mut Vec<i16>,
        colsum: &mut [i16],
        fresh: &mut Vec<i16>,
    ) {
        match self {
            Transformed::Sad { left, right } => {
                reversed_row(right.row(y), dp, &mut scratch.rev_u8);
                lanes.absdiff_replace_row(left.row(y), &scratch.rev_u8, dp, slot, colsum);
            }
            Transformed::Census { .. } => {
                self.cost_row(lanes, y, dp, scratch, fresh);
                lanes.add_sub(colsum, fresh, slot);
                std::mem::swap(slot, fresh);
            }
        }
    }
}

/// Dense disparity of a rectified pair by block matching.
///
/// Pixels closer than `block_size/2` to the border, and those whose window would leave the
/// right image at every disparity, are invalid (`+inf`).
///
/// ```
/// use sensorkit::vision::{Image, stereo::{block_matching, BlockMatchingParams}};
/// // A random texture shifted by 5 pixels.
/// let tex = |x: usize, y: usize| ((x * 7919 + y * 104729) % 251) as u8;
/// let left = Image::from_fn(64, 32, |x, y| tex(x + 100 - 5, y));
/// let right = Image::from_fn(64, 32, |x, y| tex(x + 100, y));
/// let params = BlockMatchingParams { max_disparity: 16, block_size: 7, ..Default::default() };
/// let d = block_matching(left.view(), right.view(), &params)?;
/// assert!((d.disparity.get(40, 16).unwrap() - 5.0).abs() < 0.5);
/// # Ok::<(), sensorkit::Error>(())
/// ```
pub fn block_matching(
    left: ImageView<'_, u8>,
    right: ImageView<'_, u8>,
    params: &BlockMatchingParams,
) -> Result<DisparityMap> {
    let b = params.block_size;
    if b % 2 == 0 || !(3..=21).contains(&b) {
        return Err(Error::invalid(format!("block size {b} must be odd and in 3…21")));
    }
    if !check_pair(&left, &right, params.max_disparity, params.speckle_range)? {
        return Ok(DisparityMap::empty(left.width(), left.height()));
    }
    let (w, h) = (left.width(), left.height());
    if w < b || h < b {
        return Ok(DisparityMap::empty(w, h));
    }
    #[cfg(target_arch = "x86_64")]
    if let Some(lanes) = Avx2::detect() {
        return Ok(bm_with(lanes, left, right, params));
    }
    Ok(bm_with(Portable, left, right, params))
}

/// Block matching of a checked pair of at least one block with the given kernels (every
/// [`Lanes`] gives the same map).
pub(super) fn bm_with<L: Lanes>(
    lanes: L,
    left: ImageView<'_, u8>,
    right: ImageView<'_, u8>,
    params: &BlockMatchingParams,
) -> DisparityMap {
    let (w, h) = (left.width(), left.height());
    let mut out = DisparityMap::empty(w, h);
    let r = params.block_size / 2;
    let t = Transformed::new(left, right, params.cost);
    let dp = params.max_disparity.div_ceil(16) * 16;
    let rows = r..h - r;
    let bands: Vec<(usize, usize)> = if params.parallel {
        let n = rows.len().div_ceil(32);
        (0..n).map(|k| (rows.start + 32 * k, (rows.start + 32 * (k + 1)).min(rows.end))).collect()
    } else {
        vec![(rows.start, rows.end)]
    };
    let run = |&(ya, yb): &(usize, usize)| band(lanes, &t, params, w, dp, ya, yb);
    #[cfg(feature = "parallel")]
    let results: Vec<Band> = if params.parallel {
        use rayon::prelude::*;
        bands.par_iter().map(run).collect()
    } else {
        bands.iter().map(run).collect()
    };
    #[cfg(not(feature = "parallel"))]
    let results: Vec<Band> = bands.iter().map(run).collect();
    for ((ya, _), res) in bands.iter().zip(results) {
        for (k, row) in res.disparity.chunks_exact(w).enumerate() {
            out.disparity.row_mut(ya + k).copy_from_slice(row);
        }
        out.ambiguous_pixels += res.ambiguous;
        out.inconsistent_pixels += res.inconsistent;
    }
    out.speckle_pixels = filter_speckles(&mut out.disparity, params.speckle_window, params.speckle_range);
    out.recount();
    out.border_pixels = w * h - (w - 2 * r) * (h - 2 * r);
    out
}

struct Band {
    disparity: Vec<f32>,
    ambiguous: usize,
    inconsistent: usize,
}

/// Rows `ya..yb` (all at least r from the top and bottom).
fn band<L: Lanes>(
    lanes: L,
    t: &Transformed,
    params: &BlockMatchingParams,
    w: usize,
    dp: usize,
    ya: usize,
    yb: usize,
) -> Band {
    let b = params.block_size;
    let r = b / 2;
    let cells = w * dp;
    let mut ring = vec![vec![0i16; cells]; b];
    let mut colsum = vec![0i16; cells];
    let mut fresh = vec![0i16; cells];
    let mut scratch = RowScratch::default();
    let mut acc = vec![0i16; dp];
    let mut disp = vec![f32::INFINITY; (yb - ya) * w];
    let mut win_cost = vec![i16::MAX; w];
    let mut right = Vec::new();
    let (mut ambiguous, mut inconsistent) = (0, 0);
    let sel = Selection { uniqueness_ratio: params.uniqueness_ratio, subpixel: params.subpixel };
    for yy in ya - r..=ya + r {
        let slot = &mut ring[yy % b];
        lanes.run(|| {
            t.cost_row(lanes, yy, dp, &mut scratch, slot);
            lanes.add(&mut colsum, slot);
        });
    }
    for y in ya..yb {
        let row = &mut disp[(y - ya) * w..(y - ya + 1) * w];
        ambiguous += lanes.run(|| {
            if y > ya {
                let yy = y + r;
                t.replace_row(lanes, yy, dp, &mut scratch, &mut ring[yy % b], &mut colsum, &mut fresh);
            }
            acc.fill(0);
            for col in colsum.chunks_exact(dp).take(b) {
                lanes.add(&mut acc, col);
            }
            win_cost.fill(i16::MAX);
            let mut ambiguous = 0;
            for x in r..w - r {
                if x > r {
                    let add = &colsum[(x + r) * dp..(x + r + 1) * dp];
                    let sub = &colsum[(x - r - 1) * dp..(x - r) * dp];
                    lanes.add_sub(&mut acc, add, sub);
                }
                // The right window [x − d − r, x − d + r] must start inside the image: d ≤ x − r.
                let n = params.max_disparity.min(x - r + 1);
                match pick(lanes, &acc[..n], &sel) {
                    Ok((d, c)) => {
                        row[x] = d;
                        win_cost[x] = c;
                    }
                    Err(_) => ambiguous += 1,
                }
            }
            ambiguous
        });
        if let Some(tol) = params.left_right_max_diff {
            inconsistent += left_right_check(row, &win_cost, tol, &mut right);
        }
    }
    Band { disparity: disp, ambiguous, inconsistent }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stereo::test_pairs::{naive_window_cost, shifted_pair};

    #[test]
    fn constant_shift_is_recovered_with_both_costs() {
        let (l, r) = shifted_pair(80, 40, 7, 3);
        for cost in [MatchingCost::Sad, MatchingCost::Census] {
            let p = BlockMatchingParams { max_disparity: 16, block_size: 7, cost, ..Default::default() };
            let d = block_matching(l.view(), r.view(), &p).unwrap();
            let inner: Vec<f32> = (5..35)
                .flat_map(|y| (30..75).map(move |x| (x, y)))
                .map(|(x, y)| d.disparity.get(x, y).unwrap())
                .collect();
            let good = inner.iter().filter(|v| (*v - 7.0).abs() < 0.25).count();
            assert!(good as f64 > 0.95 * inner.len() as f64, "{cost:?}: {good} of {}", inner.len());
        }
    }

    #[test]
    fn running_sums_equal_the_naive_window_sums() {
        let (l, r) = shifted_pair(40, 24, 3, 11);
        let p = BlockMatchingParams {
            max_disparity: 12,
            block_size: 5,
            uniqueness_ratio: None,
            subpixel: false,
            left_right_max_diff: None,
            cost: MatchingCost::Census,
            ..Default::default()
        };
        let d = block_matching(l.view(), r.view(), &p).unwrap();
        let codes = (census_5x5(l.view()), census_5x5(r.view()));
        for y in 2..22 {
            for x in 2..38 {
                let n = 12usize.min(x - 1);
                let costs: Vec<i64> = (0..n).map(|dd| naive_window_cost(&codes.0, &codes.1, x, y, dd, 2)).collect();
                let best = (0..n).min_by_key(|&k| (costs[k], k)).unwrap();
                assert_eq!(d.disparity.get(x, y).unwrap(), best as f32, "({x}, {y})");
            }
        }
    }

    #[cfg(feature = "parallel")]
    #[test]
    fn parallel_block_matching_gives_the_same_map() {
        let (l, r) = shifted_pair(70, 90, 6, 8);
        for cost in [MatchingCost::Sad, MatchingCost::Census] {
            let p = BlockMatchingParams { max_disparity: 20, block_size: 9, cost, ..Default::default() };
            let serial = block_matching(l.view(), r.view(), &p).unwrap();
            let parallel = block_matching(l.view(), r.view(), &BlockMatchingParams { parallel: true, ..p }).unwrap();
            assert_eq!(serial, parallel, "{cost:?}");
        }
    }

    #[test]
    fn bad_block_sizes_are_refused() {
        let img = Image::<u8>::new(30, 30);
        for b in [0, 1, 2, 4, 23] {
            let p = BlockMatchingParams { block_size: b, max_disparity: 8, ..Default::default() };
            assert!(block_matching(img.view(), img.view(), &p).is_err(), "{b}");
        }
    }
}
