//! Per-pixel matching costs along one row: the transforms of the two images and the
//! (x, d) cost rows, stored with the disparity axis contiguous so that the loops vectorize.
//!
//! The right row is stored reversed and padded, so that `R(x − d)` for `d = 0, 1, …` is one
//! increasing slice: `rev[k] = R(W − 1 − k)` for `k < W` and `R(0)` beyond, hence
//! `R(x − d) = rev[W − 1 − x + d]`. Costs for `d > x` (the right pixel falls off the image)
//! see the replicated border; the matchers mask them.

use crate::{Image, ImageView};

/// The 5×5 census transform: bit k is set when neighbour k is darker than the centre
/// (24 bits, rows top to bottom, the centre skipped). Borders replicate the edge pixels.
///
/// The Hamming distance of two census codes counts the local orderings that disagree, which
/// does not change under any monotone change of brightness between the two cameras.
pub(super) fn census_5x5(img: ImageView<'_, u8>) -> Image<u32> {
    let (w, h) = (img.width(), img.height());
    let mut out = Image::<u32>::new(w, h);
    if w == 0 || h == 0 {
        return out;
    }
    // Padded copy with a 2-pixel replicated border.
    let pw = w + 4;
    let mut pad = vec![0u8; pw * (h + 4)];
    for py in 0..h + 4 {
        let src = img.row(py.saturating_sub(2).min(h - 1));
        let dst = &mut pad[py * pw..(py + 1) * pw];
        for (px, v) in dst.iter_mut().enumerate() {
            *v = src[px.saturating_sub(2).min(w - 1)];
        }
    }
    for y in 0..h {
        let row = out.row_mut(y);
        let centre = &pad[(y + 2) * pw + 2..(y + 2) * pw + 2 + w];
        for v in row.iter_mut() {
            *v = 0;
        }
        for dy in 0..5 {
            for dx in 0..5 {
                if dy == 2 && dx == 2 {
                    continue;
                }
                let nb = &pad[(y + dy) * pw + dx..(y + dy) * pw + dx + w];
                for ((code, &c), &n) in row.iter_mut().zip(centre).zip(nb) {
                    *code = (*code << 1) | u32::from(n < c);
                }
            }
        }
    }
    out
}

/// OpenCV's x-Sobel pre-filter of block matching: `clamp(Sobel_x, −cap, cap) + cap`, in 0…2·cap.
///
/// Matching gradients instead of intensities removes a brightness offset between the cameras,
/// and the cap bounds one pixel's influence on a window sum.
pub(super) fn sobel_prefilter(img: ImageView<'_, u8>, cap: u8) -> Image<u8> {
    let (w, h) = (img.width(), img.height());
    let mut out = Image::<u8>::new(w, h);
    if w == 0 || h == 0 {
        return out;
    }
    let cap = i16::from(cap);
    // Column sums up + 2·mid + down, with one replicated column on each side.
    let mut col = vec![0i16; w + 2];
    for y in 0..h {
        let up = img.row(y.saturating_sub(1));
        let mid = img.row(y);
        let down = img.row((y + 1).min(h - 1));
        for (((c, &u), &m), &d) in col[1..w + 1].iter_mut().zip(up).zip(mid).zip(down) {
            *c = i16::from(u) + 2 * i16::from(m) + i16::from(d);
        }
        col[0] = col[1];
        col[w + 1] = col[w];
        for ((o, &l), &r) in out.row_mut(y).iter_mut().zip(&col[..w]).zip(&col[2..]) {
            *o = ((r - l).clamp(-cap, cap) + cap) as u8;
        }
    }
    out
}

/// Row `y` of `img` reversed and padded to `W + pad` with the left edge pixel (module docs).
pub(super) fn reversed_row<T: Copy + Default>(row: &[T], pad: usize, out: &mut Vec<T>) {
    out.clear();
    out.extend(row.iter().rev().copied());
    let edge = row.first().copied().unwrap_or_default();
    out.extend(std::iter::repeat_n(edge, pad));
}

/// Absolute differences `|L(x) − R(x − d)|` for the whole row: `out[x·dp + d]`, `d < dp`.
pub(super) fn absdiff_row(left: &[u8], right_rev: &[u8], dp: usize, out: &mut [i16]) {
    let w = left.len();
    for (x, (&l, o)) in left.iter().zip(out.chunks_exact_mut(dp)).enumerate() {
        let r = &right_rev[w - 1 - x..w - 1 - x + dp];
        for (c, &rv) in o.iter_mut().zip(r) {
            *c = i16::from(l.abs_diff(rv));
        }
    }
}

/// Hamming distances `popcount(L(x) ⊕ R(x − d))` of census codes: `out[x·dp + d]`.
pub(super) fn hamming_row(left: &[u32], right_rev: &[u32], dp: usize, out: &mut [i16]) {
    let w = left.len();
    for (x, (&l, o)) in left.iter().zip(out.chunks_exact_mut(dp)).enumerate() {
        let r = &right_rev[w - 1 - x..w - 1 - x + dp];
        for (c, &rv) in o.iter_mut().zip(r) {
            *c = popcount_swar(l ^ rv) as i16;
        }
    }
}

/// Population count by bit slicing, so that it vectorizes on the baseline target (no POPCNT).
#[inline(always)]
fn popcount_swar(v: u32) -> u32 {
    let v = v - ((v >> 1) & 0x5555_5555);
    let v = (v & 0x3333_3333) + ((v >> 2) & 0x3333_3333);
    let v = (v + (v >> 4)) & 0x0f0f_0f0f;
    let v = v + (v >> 8);
    (v + (v >> 16)) & 0x3f
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn swar_popcount_matches_count_ones() {
        for v in [0u32, 1, 0xffff_ffff, 0x8000_0001, 0x00ff_ff00, 0x1234_5678, 0xdead_beef] {
            assert_eq!(popcount_swar(v), v.count_ones());
        }
    }

    #[test]
    fn census_codes_count_darker_neighbours() {
        // A single bright pixel: all 24 neighbours are darker at its centre, none elsewhere
        // compare darker than the dark centre except the bright one.
        let img = Image::from_fn(7, 7, |x, y| if (x, y) == (3, 3) { 200u8 } else { 10 });
        let c = census_5x5(img.view());
        assert_eq!(c.get(3, 3).unwrap().count_ones(), 24);
        assert_eq!(c.get(2, 3).unwrap().count_ones(), 0);
        assert_eq!(c.get(0, 0).unwrap(), 0);
    }

    #[test]
    fn reversed_right_row_lines_up_disparities() {
        let left = [5u8, 6, 7, 8];
        let right = [1u8, 2, 3, 4];
        let mut rev = Vec::new();
        reversed_row(&right, 3, &mut rev);
        let mut out = vec![0i16; 4 * 3];
        absdiff_row(&left, &rev, 3, &mut out);
        // x = 3: R(3), R(2), R(1) = 4, 3, 2.
        assert_eq!(&out[9..12], &[4, 5, 6]);
        // x = 0: R(0) then the replicated edge R(0).
        assert_eq!(&out[0..3], &[4, 4, 4]);
    }
}
