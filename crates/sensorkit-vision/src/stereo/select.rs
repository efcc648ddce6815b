//! Winner-takes-all disparity selection on one row of aggregated costs, shared by block matching
//! and SGM: arg-min, uniqueness ratio, parabola sub-pixel refinement and the left-right check.
//!
//! ```text
//! d* = argmin_d C(d)                         (the first minimum)
//! unique ⇔ 100·min_{|d−d*|>1} C(d) > (100 + u)·C(d*)
//! d̂ = d* + (C(d*−1) − C(d*+1)) / (2·(C(d*−1) + C(d*+1) − 2·C(d*)))
//! ```
//!
//! Left-right check (OpenCV's `disp12MaxDiff`): each right column x_r takes the disparity of the
//! lowest-cost left pixel that lands on it; a left pixel whose right column (either neighbour
//! of x − d̂) disagrees by more than `max_diff` is an occlusion or a mismatch.

use super::lanes::Lanes;

/// Lanes of the vectorized arg-min: 8 i16 fill one SSE2 register (measured faster than 16).
const LANES: usize = 8;

/// The first index of the minimum of `costs` (non-empty), and the minimum.
///
/// Each of 8 lanes keeps its own best value and index (compare and blend, no branches); the
/// lanes are then reduced to the smallest index among those holding the minimum (indices are
/// below 2^15: at most 1024 disparities).
#[inline]
pub(super) fn argmin(costs: &[i16]) -> (usize, i16) {
    let mut best_v = [i16::MAX; LANES];
    let mut best_i = [0i16; LANES];
    let chunks = costs.chunks_exact(LANES);
    let rest = chunks.remainder();
    for (k, chunk) in chunks.enumerate() {
        let base = (k * LANES) as i16;
        for l in 0..LANES {
            let better = chunk[l] < best_v[l];
            best_v[l] = if better { chunk[l] } else { best_v[l] };
            best_i[l] = if better { base + l as i16 } else { best_i[l] };
        }
    }
    // One key per lane, (value, index) in the high and low halves of an i32: the smallest key
    // is the minimum with its smallest index, found without a branch per lane.
    let key = (0..LANES).map(|l| (i32::from(best_v[l]) << 16) | i32::from(best_i[l])).fold(i32::MAX, i32::min);
    let (mut bv, mut bi) = ((key >> 16) as i16, (key & 0xffff) as i16);
    let base = costs.len() - rest.len();
    for (k, &v) in rest.iter().enumerate() {
        if v < bv {
            bv = v;
            bi = (base + k) as i16;
        }
    }
    ((bi.max(0) as usize).min(costs.len().saturating_sub(1)), bv)
}

/// The minimum of `costs` outside `d* − 1 ..= d* + 1` (i16::MAX when there is none).
#[inline]
pub(super) fn second_minimum(costs: &[i16], best: usize) -> i16 {
    let lo = costs[..best.saturating_sub(1)].iter().copied().min().unwrap_or(i16::MAX);
    let hi = costs.get(best + 2..).and_then(|s| s.iter().copied().min()).unwrap_or(i16::MAX);
    lo.min(hi)
}

/// How a row of costs becomes disparities.
#[derive(Clone, Copy, Debug)]
pub(super) struct Selection {
    /// Uniqueness margin in percent (0 still rejects exact ties); `None` keeps every winner.
    pub uniqueness_ratio: Option<u32>,
    /// Parabola refinement.
    pub subpixel: bool,
}

/// Why a pixel has no disparity.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Reject {
    Ambiguous,
}

/// Picks the disparity of one pixel from its costs `c[0..n]` (n ≥ 1 valid disparities).
/// Returns (disparity, cost of the winner).
#[inline(always)]
pub(super) fn pick<L: Lanes>(lanes: L, c: &[i16], sel: &Selection) -> Result<(f32, i16), Reject> {
    let (best, bv) = lanes.argmin(c);
    if let Some(u) = sel.uniqueness_ratio {
        let second = lanes.second_minimum(c, best);
        if second != i16::MAX && 100 * i64::from(second) <= (100 + i64::from(u)) * i64::from(bv) {
            return Err(Reject::Ambiguous);
        }
    }
    let mut d = best as f32;
    if sel.subpixel && best > 0 && best + 1 < c.len() {
        let (c0, c1, c2) = (i32::from(c[best - 1]), i32::from(bv), i32::from(c[best + 1]));
        let denom = c0 + c2 - 2 * c1;
        if denom > 0 {
            d += (c0 - c2) as f32 / (2 * denom) as f32;
        }
    }
    Ok((d, bv))
}

/// Floor of a finite `v ≥ −1` without a libm call (the baseline target has no `roundss`).
#[inline]
fn floor_small(v: f32) -> i64 {
    let t = v as i64; // truncation toward zero
    t - i64::from((t as f32) > v)
}

/// The left-right check of one row, in place: `disp[x]` (+inf = invalid) with winner costs
/// `cost[x]`; returns how many pixels it invalidated.
///
/// Written without data-dependent branches (they mispredicted on every other pixel): `right`
/// holds the right row at `1..=w`, an entry at 0 that is never claimed (the "no right pixel"
/// answer of reads outside the row) and one at `w + 1` that takes the claims from outside it.
pub(super) fn left_right_check(disp: &mut [f32], cost: &[i16], max_diff: f32, right: &mut Vec<(i16, f32)>) -> usize {
    let w = disp.len();
    right.clear();
    right.resize(w + 2, (i16::MAX, f32::INFINITY));
    // Slot of right column p in `right`: p + 1 inside the row, `outside` elsewhere.
    let slot = |p: i64, outside: usize| if p >= 0 && (p as usize) < w { p as usize + 1 } else { outside };
    for (x, (&d, &c)) in disp.iter().zip(cost).enumerate() {
        let xr = if d.is_finite() { floor_small(x as f32 - d + 0.5) } else { -1 };
        let i = slot(xr, w + 1);
        let (c0, d0) = right[i];
        let better = c < c0;
        right[i] = (if better { c } else { c0 }, if better { d } else { d0 });
    }
    let mut removed = 0;
    for (x, v) in disp.iter_mut().enumerate() {
        let d = *v;
        let finite = d.is_finite();
        let pos = x as f32 - if finite { d } else { 0.0 };
        let a = floor_small(pos);
        let b = a + i64::from((a as f32) < pos);
        let (da, db) = (right[slot(a, 0)].1, right[slot(b, 0)].1);
        // Some(agrees) for a claimed right pixel, None otherwise: a pixel goes when one of its
        // right neighbours disagrees and none agrees.
        let (ta, tb) = (da.is_finite() && (da - d).abs() <= max_diff, db.is_finite() && (db - d).abs() <= max_diff);
        let (fa, fb) = (da.is_finite() && !ta, db.is_finite() && !tb);
        let remove = finite && (fa || fb) && !(ta || tb);
        *v = if remove { f32::INFINITY } else { d };
        removed += usize::from(remove);
    }
    removed
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stereo::lanes::Portable;

    #[test]
    fn argmin_finds_the_first_minimum_in_every_lane_position() {
        for n in [1usize, 5, 16, 17, 40, 64, 100] {
            for target in 0..n {
                let mut c: Vec<i16> = (0..n).map(|i| 100 + (i % 7) as i16).collect();
                c[target] = 3;
                if target + 3 < n {
                    c[target + 3] = 3; // a later tie must not win
                }
                assert_eq!(argmin(&c), (target, 3), "n = {n}");
            }
        }
    }

    #[test]
    fn parabola_recovers_a_quadratic_minimum() {
        // C(d) = (d − 3.3)² · 10, sampled: the vertex is at 3.3.
        let c: Vec<i16> = (0..8).map(|d| (10.0 * (d as f64 - 3.3).powi(2)).round() as i16 + 5).collect();
        let (d, _) = pick(Portable, &c, &Selection { uniqueness_ratio: Some(10), subpixel: true }).unwrap();
        assert!((d - 3.3).abs() < 0.05, "{d}");
    }

    #[test]
    fn uniqueness_rejects_a_second_valley() {
        let c = [50i16, 10, 50, 50, 11, 50];
        assert_eq!(
            pick(Portable, &c, &Selection { uniqueness_ratio: Some(15), subpixel: false }),
            Err(Reject::Ambiguous)
        );
        let c = [50i16, 10, 50, 50, 40, 50];
        assert_eq!(pick(Portable, &c, &Selection { uniqueness_ratio: Some(15), subpixel: false }), Ok((1.0, 10)));
        // A neighbour of the winner does not count as a second valley.
        let c = [50i16, 10, 10, 50, 50, 50];
        assert!(pick(Portable, &c, &Selection { uniqueness_ratio: Some(15), subpixel: false }).is_ok());
    }

    /// The check with plain branches, as the reference of the branch-free one.
    #[allow(clippy::needless_range_loop)] // x indexes the disparity, the cost and the right row
    fn reference_left_right_check(disp: &mut [f32], cost: &[i16], max_diff: f32) -> usize {
        let w = disp.len() as i64;
        let mut right = vec![(i16::MAX, f32::INFINITY); disp.len()];
        for x in 0..disp.len() {
            if disp[x].is_finite() {
                let xr = (x as f32 - disp[x] + 0.5).floor() as i64;
                if (0..w).contains(&xr) && cost[x] < right[xr as usize].0 {
                    right[xr as usize] = (cost[x], disp[x]);
                }
            }
        }
        let mut removed = 0;
        for x in 0..disp.len() {
            let d = disp[x];
            if !d.is_finite() {
                continue;
            }
            let pos = x as f32 - d;
            let agrees = |p: i64| {
                let dr = if (0..w).contains(&p) { right[p as usize].1 } else { f32::INFINITY };
                dr.is_finite().then_some((dr - d).abs() <= max_diff)
            };
            match (agrees(pos.floor() as i64), agrees(pos.ceil() as i64)) {
                (Some(false), Some(false)) | (Some(false), None) | (None, Some(false)) => {
                    disp[x] = f32::INFINITY;
                    removed += 1;
                }
                _ => {}
            }
        }
        removed
    }

    #[test]
    fn branch_free_left_right_check_equals_the_plain_one() {
        use rand::{Rng, SeedableRng};
        let seed = 7;
        println!("seed {seed}");
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        for w in [0usize, 1, 2, 5, 17, 64, 200] {
            for _ in 0..50 {
                let disp: Vec<f32> = (0..w)
                    .map(|x| match rng.random_range(0..10) {
                        0 => f32::INFINITY,
                        // Integer and half-pixel disparities hit the rounding ties.
                        1..=3 => rng.random_range(0..=x.min(12)) as f32 + 0.5 * rng.random_range(0..2) as f32,
                        _ => rng.random_range(0.0..=x.min(12) as f32 + 0.5),
                    })
                    .collect();
                let cost: Vec<i16> = (0..w).map(|_| rng.random_range(0..6)).collect();
                for tol in [0.0, 0.5, 1.0] {
                    let (mut fast, mut slow) = (disp.clone(), disp.clone());
                    let n = left_right_check(&mut fast, &cost, tol, &mut Vec::new());
                    assert_eq!(n, reference_left_right_check(&mut slow, &cost, tol), "{disp:?} {cost:?}");
                    assert_eq!(
                        fast.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
                        slow.iter().map(|v| v.to_bits()).collect::<Vec<_>>()
                    );
                }
            }
        }
    }

    #[test]
    fn left_right_check_removes_the_costlier_of_two_claims() {
        // x = 4 (d = 2) and x = 6 (d = 4) both land on x_r = 2; x = 6 is cheaper.
        let mut disp = vec![f32::INFINITY; 8];
        let mut cost = vec![0i16; 8];
        disp[4] = 2.0;
        cost[4] = 9;
        disp[6] = 4.0;
        cost[6] = 3;
        disp[7] = 4.0;
        cost[7] = 3;
        let removed = left_right_check(&mut disp, &cost, 1.0, &mut Vec::new());
        assert_eq!(removed, 1);
        assert!(disp[4].is_infinite());
        assert_eq!(disp[6], 4.0);
        assert_eq!(disp[7], 4.0);
    }
}
