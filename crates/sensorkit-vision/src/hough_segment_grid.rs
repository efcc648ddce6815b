//! The vote grid of the probabilistic Hough transform ([`super::hough_segments()`]): one row
//! of ρ cells per angle, each row only as long as the pixels of the image can reach, and the
//! cells of one pixel in every row, eight angles at a time in AVX2 lanes when the CPU has them
//! (run-time detection) or by the portable loop; both give the same cells (a test compares them
//! with the definition).
//!
//! For pixel (x, y) and angle cell n the ρ cell is OpenCV's
//! `c = clamp(round_half_even(x · cos θ_n/Δρ + y · sin θ_n/Δρ) + offset, 0, numrho − 1)` in f32
//! (two products, then one sum, no fused multiply-add), with `offset = (numrho − 1)/2`.
//!
//! Why the rows are short: each drawn pixel touches one cell in every row, and pixels come in
//! a random order, so the whole grid is the working set. A full row has `numrho ≈ 2(w + h)`
//! cells, but the pixels of a `w × h` image reach only about `w |cos θ| + h |sin θ|` of them
//! (`2(w + h)/π` on average over θ, a third). Row n keeps the cells `lo_n ..= hi_n` only: for a
//! VGA image the i16 grid shrinks from 807 KB to 257 KB and fits a 512 KB L2 cache. The
//! extremes are exact: the f32 expression is monotone in x and in y (products by a fixed
//! factor and a sum, each rounded monotonically), and so are the rounding and the clamp, so
//! over the image they are reached at its corners.

use sensorkit_core::error::{Error, Result};

/// The rows' tables and extents (see the module doc).
pub(crate) struct SegmentGrid {
    /// `cos θ_n / Δρ`.
    cos: Vec<f32>,
    /// `sin θ_n / Δρ`.
    sin: Vec<f32>,
    /// `start_n − lo_n`: the grid index of ρ cell c of row n is `base[n] + c`.
    base: Vec<i32>,
    /// Added to the rounded ρ (the cell of ρ = 0).
    offset: i32,
    /// ρ cells are clamped into `0..=last`.
    last: i32,
    /// Cells in all rows.
    len: usize,
    #[cfg(target_arch = "x86_64")]
    v3: Option<pulp::x86::V3>,
}

impl SegmentGrid {
    /// The grid of `numangle` angles `n · theta` and `numrho` ρ cells of `1/irho` pixels, for
    /// pixels of a `w × h` image (w, h ≥ 1).
    pub(crate) fn new(w: usize, h: usize, theta: f64, irho: f64, numangle: usize, numrho: usize) -> Result<Self> {
        let cos: Vec<f32> = (0..numangle).map(|n| ((n as f64 * theta).cos() * irho) as f32).collect();
        let sin: Vec<f32> = (0..numangle).map(|n| ((n as f64 * theta).sin() * irho) as f32).collect();
        let too_big = || Error::invalid(format!("HoughLinesP grid of {numangle} × {numrho} cells is too large"));
        let offset = i32::try_from((numrho - 1) / 2).map_err(|_| too_big())?;
        let last = i32::try_from(numrho - 1).map_err(|_| too_big())?;
        let (xm, ym) = ((w - 1) as f32, (h - 1) as f32);
        let mut base = Vec::with_capacity(numangle);
        let mut len = 0i64;
        for (&c, &s) in cos.iter().zip(&sin) {
            let corners = [(0.0, 0.0), (xm, 0.0), (0.0, ym), (xm, ym)].map(|(x, y)| cell(x, y, c, s, offset, last));
            let (lo, hi) = (corners.iter().min().copied(), corners.iter().max().copied());
            let (Some(lo), Some(hi)) = (lo, hi) else { return Err(too_big()) };
            base.push(i32::try_from(len - i64::from(lo)).map_err(|_| too_big())?);
            len += i64::from(hi - lo) + 1;
        }
        if len > i64::from(i32::MAX) {
            return Err(too_big());
        }
        Ok(SegmentGrid {
            cos,
            sin,
            base,
            offset,
            last,
            len: len as usize,
            #[cfg(target_arch = "x86_64")]
            v3: pulp::x86::V3::try_new(),
        })
    }

    /// Cells in all rows.
    pub(crate) fn len(&self) -> usize {
        self.len
    }

    /// Angle rows.
    pub(crate) fn numangle(&self) -> usize {
        self.cos.len()
    }

    /// `(cos θ_n / Δρ, sin θ_n / Δρ)`.
    pub(crate) fn direction(&self, n: usize) -> (f32, f32) {
        (self.cos[n], self.sin[n])
    }

    /// The grid index of pixel (x, y)'s cell in every angle row, into `out` (`numangle` long).
    ///
    /// # Panics
    /// If `out` is shorter than `numangle` (a caller bug).
    #[inline]
    pub(crate) fn cells(&self, x: i32, y: i32, out: &mut [u32]) {
        #[cfg(target_arch = "x86_64")]
        if let Some(v3) = self.v3 {
            return v3.vectorize(|| avx2::cells(v3, self, x, y, out));
        }
        self.cells_portable(x, y, out, 0);
    }

    /// The portable [`Self::cells`] for angle rows `first..`.
    #[inline(always)]
    fn cells_portable(&self, x: i32, y: i32, out: &mut [u32], first: usize) {
        let (xf, yf) = (x as f32, y as f32);
        let rows = self.cos[first..].iter().zip(&self.sin[first..]).zip(&self.base[first..]);
        for (o, ((&c, &s), &b)) in out[first..].iter_mut().zip(rows) {
            *o = (b + cell(xf, yf, c, s, self.offset, self.last)) as u32;
        }
    }
}

/// The ρ cell of (x, y) in the row of `(c, s)` (the module doc's formula).
#[inline(always)]
fn cell(x: f32, y: f32, c: f32, s: f32, offset: i32, last: i32) -> i32 {
    (super::hough_vote::round_even(x * c + y * s) + offset).clamp(0, last)
}

#[cfg(target_arch = "x86_64")]
mod avx2 {
    use super::SegmentGrid;
    use pulp::x86::V3;
    use pulp::{as_arrays, as_arrays_mut, cast, f32x8, i32x8};

    /// Eight angle rows at a time in AVX2 lanes, the last `numangle mod 8` by the portable loop.
    #[inline(always)]
    pub(super) fn cells(v3: V3, g: &SegmentGrid, x: i32, y: i32, out: &mut [u32]) {
        let (avx, avx2) = (v3.avx, v3.avx2);
        let (vx, vy) = (avx._mm256_set1_ps(x as f32), avx._mm256_set1_ps(y as f32));
        let magic = avx._mm256_set1_ps(12_582_912.0); // 1.5 · 2²³, as `round_even`
        let bias = avx._mm256_set1_epi32(0x4B40_0000 - g.offset);
        let zero = avx._mm256_setzero_si256();
        let last = avx._mm256_set1_epi32(g.last);
        let (cos, _) = as_arrays::<8, f32>(&g.cos);
        let (sin, _) = as_arrays::<8, f32>(&g.sin);
        let (base, _) = as_arrays::<8, i32>(&g.base);
        let numangle = g.cos.len();
        let (lanes, _) = as_arrays_mut::<8, u32>(&mut out[..numangle]);
        for (o, ((&c, &s), &b)) in lanes.iter_mut().zip(cos.iter().zip(sin).zip(base)) {
            let (c, s, b): (f32x8, f32x8, i32x8) = (cast(c), cast(s), cast(b));
            let v = avx._mm256_add_ps(avx._mm256_mul_ps(vx, cast(c)), avx._mm256_mul_ps(vy, cast(s)));
            let r = avx2._mm256_sub_epi32(avx._mm256_castps_si256(avx._mm256_add_ps(v, magic)), bias);
            let r = avx2._mm256_min_epi32(avx2._mm256_max_epi32(r, zero), last);
            *o = cast(avx2._mm256_add_epi32(r, cast(b)));
        }
        let done = numangle / 8 * 8;
        if done < numangle {
            g.cells_portable(x, y, out, done);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_dispatched_and_the_portable_cells_are_the_definitions_and_fill_the_grid() {
        // 13 angles over π (one AVX2 step and a remainder of 5), ρ steps 1 and 0.7.
        for (w, h, irho) in [(40usize, 30usize, 1.0), (17, 50, 1.0 / 0.7), (1, 1, 1.0)] {
            let numangle = 13;
            let theta = std::f64::consts::PI / numangle as f64;
            let numrho = ((2.0 * (w + h) as f64 + 1.0) * irho).round() as usize;
            let g = SegmentGrid::new(w, h, theta, irho, numangle, numrho).unwrap();
            let offset = ((numrho - 1) / 2) as i32;
            let (mut lo, mut hi) = (vec![u32::MAX; numangle], vec![0u32; numangle]);
            let (mut got, mut portable) = (vec![0u32; numangle], vec![0u32; numangle]);
            for y in 0..h as i32 {
                for x in 0..w as i32 {
                    g.cells(x, y, &mut got);
                    g.cells_portable(x, y, &mut portable, 0);
                    assert_eq!(got, portable);
                    for n in 0..numangle {
                        let (c, s) = g.direction(n);
                        let v = x as f32 * c + y as f32 * s;
                        let r = (v.round_ties_even() as i32 + offset).clamp(0, numrho as i32 - 1);
                        assert_eq!(got[n] as i32, g.base[n] + r);
                        (lo[n], hi[n]) = (lo[n].min(got[n]), hi[n].max(got[n]));
                    }
                }
            }
            // Rows follow one another with no cell that no pixel reaches at either end.
            assert_eq!(lo[0], 0);
            for n in 1..numangle {
                assert_eq!(lo[n], hi[n - 1] + 1, "{w}×{h}, row {n}");
            }
            assert_eq!(hi[numangle - 1] as usize + 1, g.len());
            if w > 1 {
                assert!(g.len() * 2 < numangle * numrho, "{} of {}", g.len(), numangle * numrho);
            }
        }
    }
}
