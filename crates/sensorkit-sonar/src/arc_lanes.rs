//! The flat cell indices of a chunk of arc samples, in two implementations with bit-identical
//! results: [`Portable`] (plain loops for every target) and, on x86-64 CPUs with AVX2,
//! [`Avx2`] (explicit lanes through `pulp`'s safe intrinsics, chosen at run time: two vectors
//! of 4 × f64 per step, whose 8 cells are one vector of 8 × i32).
//!
//! Both evaluate the same f64 expressions in the same order (multiplies and adds, no fused
//! multiply-add), and a truncating conversion of an offset in `[0, bins)` is exact in both, so
//! every sample lands in the same cell. The AVX2 lanes convert 4 offsets at once
//! (`vcvttpd2dq`) and do the index arithmetic, run de-duplication and left-pack on 8 × i32, where the plain loop converts one at a time with the saturation fix-ups of
//! Rust's `as`; offsets outside the grid or NaN are masked by the float comparisons before the
//! conversion matters. The AVX2 lanes need flat indices below 2³¹ (and, for lines, α offsets
//! below 3 turns, the "narrow" case); other grids take the plain loop.

/// The grid-frame coefficients of the point model for one return, in cells:
/// `x_k = ox + xc c_k + xs s_k`, `y_k = oy + yc c_k + ys s_k` with `(c_k, s_k) = (cos θ_k, sin θ_k)`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct PointArc {
    pub(crate) ox: f64,
    pub(crate) oy: f64,
    pub(crate) xc: f64,
    pub(crate) xs: f64,
    pub(crate) yc: f64,
    pub(crate) ys: f64,
    /// The bins of the two axes as float bounds.
    pub(crate) bx: f64,
    pub(crate) by: f64,
    /// The bins of axis 1 (the row stride).
    pub(crate) bins1: usize,
    /// Whether every flat index of the grid is below 2³¹ (the AVX2 lanes' condition).
    pub(crate) small_grid: bool,
}

/// The coefficients of the line model for one return: `ρ_k = a c_k + b s_k + r_c` in ρ cells,
/// `α_k = a0 + k a_step` in α cells from the axis start, half a turn on when `ρ_k < 0`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct LineArc {
    pub(crate) a: f64,
    pub(crate) b: f64,
    pub(crate) r_c: f64,
    /// The ρ axis start in cells.
    pub(crate) min_c: f64,
    pub(crate) a0: f64,
    pub(crate) a_step: f64,
    pub(crate) half_turn: f64,
    /// The ρ bins as a float bound.
    pub(crate) bins_rho: f64,
    /// The α bins (capped at `i32::MAX`), and the α axis stride.
    pub(crate) nb: u32,
    pub(crate) bins_alpha: usize,
    /// Whether α offsets stay in `[0, 3 nb)` with `3 nb ≤ i32::MAX` (two subtractions wrap them).
    pub(crate) narrow: bool,
    /// Whether every flat index of the grid is below 2³¹.
    pub(crate) small_grid: bool,
}

/// An invalid cell: a sample outside the grid (it breaks a run of repeats and is not voted).
pub(crate) const OUTSIDE: usize = usize::MAX;

/// The flat cell `i0 · bins1 + i1`, or [`OUTSIDE`]; `inside` comes from the float offsets, so
/// a NaN or out-of-range sample never reaches the integer conversion's saturation.
#[inline(always)]
fn flat_cell(inside: bool, i0: u32, i1: u32, bins1: usize) -> usize {
    // Wrapping: an outside sample's saturated indices must not overflow; it is discarded.
    let flat = (i0 as usize).wrapping_mul(bins1).wrapping_add(i1 as usize);
    if inside {
        flat
    } else {
        OUTSIDE
    }
}

/// The cell of the point sample `(c, s)`.
#[inline(always)]
fn point_cell(p: &PointArc, c: f64, s: f64) -> usize {
    let x = p.ox + p.xc * c + p.xs * s;
    let y = p.oy + p.yc * c + p.ys * s;
    let inside = (x >= 0.0) & (x < p.bx) & (y >= 0.0) & (y < p.by);
    flat_cell(inside, x as i32 as u32, y as i32 as u32, p.bins1)
}

/// The cell of the line sample `(c, s)` at index `k` (a float).
#[inline(always)]
fn line_cell(l: &LineArc, c: f64, s: f64, k: f64) -> usize {
    let rho = l.a * c + l.b * s + l.r_c;
    let alpha = l.a0 + k * l.a_step;
    // s·u + r < 0 (or NaN): the line is (−ρ, g + π).
    let flip = !(rho >= 0.0);
    let (rho, alpha) = if flip { (-rho, alpha + l.half_turn) } else { (rho, alpha) };
    let off = rho - l.min_c;
    let nb = l.nb;
    let ia = if l.narrow {
        // 0 ≤ alpha < 3 nb ≤ i32::MAX: the i32 conversion is exact.
        let mut ia = alpha as i32 as u32;
        ia -= if ia >= nb { nb } else { 0 };
        ia -= if ia >= nb { nb } else { 0 };
        ia
    } else {
        (alpha as u32) % nb
    };
    flat_cell((off >= 0.0) & (off < l.bins_rho), off as i32 as u32, ia, l.bins_alpha)
}

/// Samples per step of the vector kernels; table slices come in multiples of it.
pub(crate) const LANES: usize = 8;

/// Arc samples are voted in chunks of at most this many (a multiple of [`LANES`]).
pub(crate) const CHUNK: usize = 64;

/// Appends `cells` to `out[n..]` once per run of repeats, dropping outside samples (which still
/// break runs), and returns the new length. Branch-free: the write always happens, the cursor
/// moves only on a new cell. `out` needs `n + cells.len()` slots.
#[inline(always)]
pub(crate) fn append_runs(cells: &[usize], last: &mut usize, out: &mut [usize], mut n: usize) -> usize {
    let end = out.len() - 1;
    for &c in cells {
        out[n.min(end)] = c;
        n += usize::from((c != *last) & (c != OUTSIDE));
        *last = c;
    }
    n
}

/// The cell kernels. Each appends the cells of the first `len` samples of the table slices
/// (whose length is `len` rounded up to a multiple of [`LANES`], at most [`CHUNK`]) to
/// `out[n..]` as [`append_runs`] does, and returns the new length; `out` needs
/// `n + len + LANES` slots. `last` is the cell before the first sample, then the last one.
pub(crate) trait Lanes: Copy {
    /// Runs a loop in the frame these kernels need (AVX2 enabled, or plain). A job whose
    /// `call` is `#[inline(always)]` is compiled into that frame whatever its size.
    fn run<F: pulp::NullaryFnOnce>(self, f: F) -> F::Output;
    /// The cells of point samples.
    #[allow(clippy::too_many_arguments)]
    fn point_runs(
        self,
        p: &PointArc,
        cos: &[f64],
        sin: &[f64],
        len: usize,
        last: &mut usize,
        out: &mut [usize],
        n: usize,
    ) -> usize;
    /// The cells of line samples; `index` holds k as floats.
    #[allow(clippy::too_many_arguments)]
    fn line_runs(
        self,
        l: &LineArc,
        cos: &[f64],
        sin: &[f64],
        index: &[f64],
        len: usize,
        last: &mut usize,
        out: &mut [usize],
        n: usize,
    ) -> usize;
}

/// The plain loops, for every target.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Portable;

impl Lanes for Portable {
    #[inline(always)]
    fn run<F: pulp::NullaryFnOnce>(self, f: F) -> F::Output {
        f.call()
    }

    #[inline(always)]
    fn point_runs(
        self,
        p: &PointArc,
        cos: &[f64],
        sin: &[f64],
        len: usize,
        last: &mut usize,
        out: &mut [usize],
        n: usize,
    ) -> usize {
        let mut cells = [OUTSIDE; CHUNK];
        for ((cell, &c), &s) in cells.iter_mut().zip(&cos[..len]).zip(sin) {
            *cell = point_cell(p, c, s);
        }
        append_runs(&cells[..len], last, out, n)
    }

    #[inline(always)]
    fn line_runs(
        self,
        l: &LineArc,
        cos: &[f64],
        sin: &[f64],
        index: &[f64],
        len: usize,
        last: &mut usize,
        out: &mut [usize],
        n: usize,
    ) -> usize {
        let mut cells = [OUTSIDE; CHUNK];
        for (((cell, &c), &s), &k) in cells.iter_mut().zip(&cos[..len]).zip(sin).zip(index) {
            *cell = line_cell(l, c, s, k);
        }
        append_runs(&cells[..len], last, out, n)
    }
}

#[cfg(target_arch = "x86_64")]
pub(crate) use avx2::Avx2;

#[cfg(target_arch = "x86_64")]
mod avx2 {
    use super::{Lanes, LineArc, PointArc, Portable, LANES};
    use pulp::bytemuck::cast;
    use pulp::x86::V3;
    use std::arch::x86_64::{__m128i, __m256d, __m256i};

    /// f64 values per vector (half a step).
    const F64_LANES: usize = 4;

    /// Explicit AVX2 lanes; only constructed when the CPU has AVX2 (and FMA, BMI, …).
    #[derive(Debug, Clone, Copy)]
    pub(crate) struct Avx2(V3);

    impl Avx2 {
        /// The AVX2 kernels when this CPU runs them.
        pub(crate) fn detect() -> Option<Self> {
            V3::try_new().map(Avx2)
        }
    }

    /// `x ≥ y`, ordered (false on NaN).
    const GE_OQ: i32 = 0x1d;
    /// `x < y`, ordered (false on NaN).
    const LT_OQ: i32 = 0x11;
    /// `!(x ≥ y)`, unordered (true on NaN).
    const NGE_UQ: i32 = 0x19;

    /// For each 8-bit mask of kept 32-bit lanes, the lane permutation that moves the kept lanes,
    /// in order, to the front (a left-pack).
    static PACK: [[i32; 8]; 256] = {
        let mut table = [[0i32; 8]; 256];
        let mut mask = 0;
        while mask < 256 {
            let (mut lane, mut to) = (0usize, 0usize);
            while lane < 8 {
                if mask & (1 << lane) != 0 {
                    table[mask][to] = lane as i32;
                    to += 1;
                }
                lane += 1;
            }
            mask += 1;
        }
        table
    };

    /// The cell of the last of `len` samples in the final vector `v` (−1 is [`super::OUTSIDE`]).
    #[inline(always)]
    fn last_lane(v: __m256i, len: usize) -> usize {
        let lanes: [i32; LANES] = cast(v);
        lanes[(len + LANES - 1) % LANES] as isize as usize
    }

    #[inline(always)]
    fn load(s: &[f64]) -> __m256d {
        let a: [f64; F64_LANES] = s[..F64_LANES].try_into().unwrap_or_default(); // a slice of length 4
        cast(a)
    }

    impl Avx2 {
        /// The 4 lanes of a 64-bit comparison mask as 4 × 32-bit masks.
        #[inline(always)]
        fn narrow_mask(self, m: __m256d) -> __m128i {
            let v = self.0;
            let (lo, hi) = (v.avx._mm256_castpd256_pd128(m), v.avx._mm256_extractf128_pd::<1>(m));
            v.sse2._mm_castps_si128(v.sse._mm_shuffle_ps::<0x88>(v.sse2._mm_castpd_ps(lo), v.sse2._mm_castpd_ps(hi)))
        }

        /// Two halves of 4 × i32 as one vector of 8.
        #[inline(always)]
        fn join(self, lo: __m128i, hi: __m128i) -> __m256i {
            let a = self.0.avx2;
            a._mm256_inserti128_si256::<1>(self.0.avx._mm256_castsi128_si256(lo), hi)
        }

        /// `i0 · stride + i1` where `inside`, `OUTSIDE` (−1) elsewhere, as 8 × 32 bits (two
        /// halves of 4 for the indices, whole masks of 4 × 64 bits for each half).
        #[inline(always)]
        fn cells(self, inside: [__m256d; 2], i0: __m256i, i1: __m256i, stride: __m256i) -> __m256i {
            let a = self.0.avx2;
            let flat = a._mm256_add_epi32(a._mm256_mullo_epi32(i0, stride), i1);
            let inside = self.join(self.narrow_mask(inside[0]), self.narrow_mask(inside[1]));
            a._mm256_or_si256(flat, a._mm256_andnot_si256(inside, self.0.avx._mm256_set1_epi32(-1)))
        }

        /// Appends the lanes of `cells` that are not `OUTSIDE` and differ from the lane before
        /// (lane 7 of `prev` before lane 0) to `out[n..]`, the first `valid` lanes only, and
        /// returns the new length; writes 8 slots.
        #[inline(always)]
        fn append(self, cells: __m256i, prev: __m256i, valid: usize, out: &mut [usize], n: usize) -> usize {
            let (x, a) = (self.0.avx, self.0.avx2);
            // [prev₇, c₀, …, c₆]: the lane before each lane.
            let before = a._mm256_alignr_epi8::<12>(cells, a._mm256_permute2x128_si256::<0x21>(prev, cells));
            let drop = a._mm256_or_si256(
                a._mm256_cmpeq_epi32(cells, before),
                a._mm256_cmpeq_epi32(cells, self.0.avx._mm256_set1_epi32(-1)),
            );
            let keep = (!x._mm256_movemask_ps(x._mm256_castsi256_ps(drop)) & ((1 << valid) - 1)) as usize & 255;
            let packed = a._mm256_permutevar8x32_epi32(cells, cast(PACK[keep]));
            // Kept cells are below 2³¹: sign extension is their value.
            let lo: [u64; 4] = cast(a._mm256_cvtepi32_epi64(x._mm256_castsi256_si128(packed)));
            let hi: [u64; 4] = cast(a._mm256_cvtepi32_epi64(a._mm256_extracti128_si256::<1>(packed)));
            for (o, w) in out[n..n + LANES].iter_mut().zip(lo.into_iter().chain(hi)) {
                *o = w as usize;
            }
            n + keep.count_ones() as usize
        }
    }

    impl Lanes for Avx2 {
        #[inline(always)]
        fn run<F: pulp::NullaryFnOnce>(self, f: F) -> F::Output {
            self.0.vectorize(f)
        }

        #[inline(always)]
        fn point_runs(
            self,
            p: &PointArc,
            cos: &[f64],
            sin: &[f64],
            len: usize,
            last: &mut usize,
            out: &mut [usize],
            n: usize,
        ) -> usize {
            if !p.small_grid || len == 0 {
                return Portable.point_runs(p, cos, sin, len, last, out, n);
            }
            let x = self.0.avx;
            let (ox, oy, xc, xs, yc, ys) = (
                x._mm256_set1_pd(p.ox),
                x._mm256_set1_pd(p.oy),
                x._mm256_set1_pd(p.xc),
                x._mm256_set1_pd(p.xs),
                x._mm256_set1_pd(p.yc),
                x._mm256_set1_pd(p.ys),
            );
            let (zero, bx, by) = (x._mm256_set1_pd(0.0), x._mm256_set1_pd(p.bx), x._mm256_set1_pd(p.by));
            let stride = self.0.avx._mm256_set1_epi32(p.bins1 as i32);
            // One half of a step: the inside mask and the two truncated offsets.
            // A macro, not a closure: a closure's body would leave the AVX2 frame.
            macro_rules! half {
                ($k:expr) => {{
                    let k: usize = $k;
                    let (c, s) = (load(&cos[k..]), load(&sin[k..]));
                    // Same order as the plain loop: (o + xc c) + xs s.
                    let px = x._mm256_add_pd(x._mm256_add_pd(ox, x._mm256_mul_pd(xc, c)), x._mm256_mul_pd(xs, s));
                    let py = x._mm256_add_pd(x._mm256_add_pd(oy, x._mm256_mul_pd(yc, c)), x._mm256_mul_pd(ys, s));
                    let inside = x._mm256_and_pd(
                        x._mm256_and_pd(x._mm256_cmp_pd::<GE_OQ>(px, zero), x._mm256_cmp_pd::<LT_OQ>(px, bx)),
                        x._mm256_and_pd(x._mm256_cmp_pd::<GE_OQ>(py, zero), x._mm256_cmp_pd::<LT_OQ>(py, by)),
                    );
                    (inside, x._mm256_cvttpd_epi32(px), x._mm256_cvttpd_epi32(py))
                }};
            }
            // A plain loop: everything inlines into the AVX2 frame.
            let (mut prev, mut n) = (self.0.avx._mm256_set1_epi32(*last as i32), n);
            for i in 0..len.div_ceil(LANES) {
                let (m0, x0, y0) = half!(i * LANES);
                let (m1, x1, y1) = half!(i * LANES + F64_LANES);
                let cells = self.cells([m0, m1], self.join(x0, x1), self.join(y0, y1), stride);
                n = self.append(cells, prev, (len - i * LANES).min(LANES), out, n);
                prev = cells;
            }
            *last = last_lane(prev, len);
            n
        }

        #[inline(always)]
        fn line_runs(
            self,
            l: &LineArc,
            cos: &[f64],
            sin: &[f64],
            index: &[f64],
            len: usize,
            last: &mut usize,
            out: &mut [usize],
            n: usize,
        ) -> usize {
            if !(l.small_grid && l.narrow) || len == 0 {
                return Portable.line_runs(l, cos, sin, index, len, last, out, n);
            }
            let x = self.0.avx;
            let (ca, cb, r_c, min_c) =
                (x._mm256_set1_pd(l.a), x._mm256_set1_pd(l.b), x._mm256_set1_pd(l.r_c), x._mm256_set1_pd(l.min_c));
            let (a0, a_step, half) =
                (x._mm256_set1_pd(l.a0), x._mm256_set1_pd(l.a_step), x._mm256_set1_pd(l.half_turn));
            let (zero, bins_rho, sign) = (x._mm256_set1_pd(0.0), x._mm256_set1_pd(l.bins_rho), x._mm256_set1_pd(-0.0));
            let a2 = self.0.avx2;
            let (nb, nb_less) = (x._mm256_set1_epi32(l.nb as i32), x._mm256_set1_epi32(l.nb as i32 - 1));
            let stride = x._mm256_set1_epi32(l.bins_alpha as i32);
            // One half of a step: the inside mask and the truncated ρ and α offsets.
            // A macro, not a closure: a closure's body would leave the AVX2 frame.
            macro_rules! half {
                ($k:expr) => {{
                    let r: usize = $k;
                    let (c, s, k) = (load(&cos[r..]), load(&sin[r..]), load(&index[r..]));
                    let rho = x._mm256_add_pd(x._mm256_add_pd(x._mm256_mul_pd(ca, c), x._mm256_mul_pd(cb, s)), r_c);
                    let alpha = x._mm256_add_pd(a0, x._mm256_mul_pd(k, a_step));
                    let flip = x._mm256_cmp_pd::<NGE_UQ>(rho, zero);
                    let rho = x._mm256_blendv_pd(rho, x._mm256_xor_pd(rho, sign), flip);
                    let alpha = x._mm256_blendv_pd(alpha, x._mm256_add_pd(alpha, half), flip);
                    let off = x._mm256_sub_pd(rho, min_c);
                    let inside =
                        x._mm256_and_pd(x._mm256_cmp_pd::<GE_OQ>(off, zero), x._mm256_cmp_pd::<LT_OQ>(off, bins_rho));
                    // 0 ≤ alpha < 3 nb: exact conversion.
                    (inside, x._mm256_cvttpd_epi32(off), x._mm256_cvttpd_epi32(alpha))
                }};
            }
            // A plain loop: everything inlines into the AVX2 frame.
            let (mut prev, mut n) = (x._mm256_set1_epi32(*last as i32), n);
            for i in 0..len.div_ceil(LANES) {
                let (m0, r0, t0) = half!(i * LANES);
                let (m1, r1, t1) = half!(i * LANES + F64_LANES);
                // At most two turns off, on 8 lanes.
                let mut ia = self.join(t0, t1);
                ia = a2._mm256_sub_epi32(ia, a2._mm256_and_si256(a2._mm256_cmpgt_epi32(ia, nb_less), nb));
                ia = a2._mm256_sub_epi32(ia, a2._mm256_and_si256(a2._mm256_cmpgt_epi32(ia, nb_less), nb));
                let cells = self.cells([m0, m1], self.join(r0, r1), ia, stride);
                n = self.append(cells, prev, (len - i * LANES).min(LANES), out, n);
                prev = cells;
            }
            *last = last_lane(prev, len);
            n
        }
    }
}
