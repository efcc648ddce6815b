//! The per-pixel kernels of the matchers over a contiguous disparity axis, in two
//! implementations with bit-identical results: [`Portable`] (plain loops that the compiler
//! vectorizes for the baseline target) and, on x86-64 CPUs with AVX2, [`Avx2`] (explicit
//! 256-bit lanes of 16 × i16 through `pulp`'s safe intrinsics, chosen at run time).
//!
//! A matcher is written once, generic over [`Lanes`]. Its row loops are `#[inline(always)]` and
//! run inside [`Lanes::run`], so that with [`Avx2`] the whole row is compiled in one AVX2 frame
//! and the kernels below inline into it. The AVX2 kernels do not rely on auto-vectorization
//! (which loses the no-alias facts of separate `&mut` arguments once inlined), and all i16
//! arithmetic wraps in both versions, so the two give the same bits.

use super::cost::{absdiff_row, hamming_row};
use super::select::{argmin, second_minimum};
use super::sgm::{path_step, path_step4};

/// The kernels of the dense matchers (module docs).
pub(super) trait Lanes: Copy + Send + Sync {
    /// Runs a row loop in the frame these kernels need (AVX2 enabled, or plain).
    fn run<R>(self, f: impl FnOnce() -> R) -> R;
    /// One SGM path update over all disparities (see `sgm::path_step`).
    #[allow(clippy::too_many_arguments)]
    fn path_step(self, c: &[i16], prev: &[i16], m: i16, p1: i16, p2: i16, out: &mut [i16], s: &mut [i16]) -> i16;
    /// Four SGM path updates whose sum is written to `s` (see `sgm::path_step4`).
    #[allow(clippy::too_many_arguments)]
    fn path_step4(
        self,
        c: &[i16],
        prev: [&[i16]; 4],
        m: [i16; 4],
        p1: i16,
        p2: i16,
        out: [&mut [i16]; 4],
        s: &mut [i16],
    ) -> [i16; 4];
    /// The first index of the minimum of a non-empty slice, and the minimum.
    fn argmin(self, c: &[i16]) -> (usize, i16);
    /// The minimum outside `best − 1 ..= best + 1` (`i16::MAX` when there is none).
    fn second_minimum(self, c: &[i16], best: usize) -> i16;
    /// Census Hamming cost row `out[x·dp + d]` (see `cost::hamming_row`).
    fn hamming_row(self, left: &[u32], right_rev: &[u32], dp: usize, out: &mut [i16]);
    /// Absolute-difference cost row `out[x·dp + d]` (see `cost::absdiff_row`).
    fn absdiff_row(self, left: &[u8], right_rev: &[u8], dp: usize, out: &mut [i16]);
    /// The absolute-difference cost row replaces `slot` (the row leaving a window), and `colsum`
    /// takes the difference: `colsum += new − slot; slot = new`, wrapping.
    fn absdiff_replace_row(self, left: &[u8], right_rev: &[u8], dp: usize, slot: &mut [i16], colsum: &mut [i16]);
    /// `a[i] = a[i] + add[i] − sub[i]`, wrapping, over the common length.
    fn add_sub(self, a: &mut [i16], add: &[i16], sub: &[i16]);
    /// `a[i] = a[i] + b[i]`, wrapping, over the common length.
    fn add(self, a: &mut [i16], b: &[i16]);
}

/// The plain loops, for every target.
#[derive(Clone, Copy, Debug)]
pub(super) struct Portable;

impl Lanes for Portable {
    #[inline(always)]
    fn run<R>(self, f: impl FnOnce() -> R) -> R {
        f()
    }
    #[inline(always)]
    fn path_step(self, c: &[i16], prev: &[i16], m: i16, p1: i16, p2: i16, out: &mut [i16], s: &mut [i16]) -> i16 {
        path_step(c, prev, m, p1, p2, out, s)
    }
    #[inline(always)]
    fn path_step4(
        self,
        c: &[i16],
        prev: [&[i16]; 4],
        m: [i16; 4],
        p1: i16,
        p2: i16,
        out: [&mut [i16]; 4],
        s: &mut [i16],
    ) -> [i16; 4] {
        path_step4(c, prev, m, p1, p2, out, s)
    }
    #[inline(always)]
    fn argmin(self, c: &[i16]) -> (usize, i16) {
        argmin(c)
    }
    #[inline(always)]
    fn second_minimum(self, c: &[i16], best: usize) -> i16 {
        second_minimum(c, best)
    }
    #[inline(always)]
    fn hamming_row(self, left: &[u32], right_rev: &[u32], dp: usize, out: &mut [i16]) {
        hamming_row(left, right_rev, dp, out);
    }
    #[inline(always)]
    fn absdiff_row(self, left: &[u8], right_rev: &[u8], dp: usize, out: &mut [i16]) {
        absdiff_row(left, right_rev, dp, out);
    }
    #[inline(always)]
    fn absdiff_replace_row(self, left: &[u8], right_rev: &[u8], dp: usize, slot: &mut [i16], colsum: &mut [i16]) {
        let w = left.len();
        for (x, ((&l, o), s)) in left.iter().zip(slot.chunks_exact_mut(dp)).zip(colsum.chunks_exact_mut(dp)).enumerate()
        {
            let r = &right_rev[w - 1 - x..w - 1 - x + dp];
            for ((c, s), &rv) in o.iter_mut().zip(s.iter_mut()).zip(r) {
                let new = i16::from(l.abs_diff(rv));
                *s = s.wrapping_add(new).wrapping_sub(*c);
                *c = new;
            }
        }
    }
    #[inline(always)]
    fn add_sub(self, a: &mut [i16], add: &[i16], sub: &[i16]) {
        for ((a, &p), &m) in a.iter_mut().zip(add).zip(sub) {
            *a = a.wrapping_add(p).wrapping_sub(m);
        }
    }
    #[inline(always)]
    fn add(self, a: &mut [i16], b: &[i16]) {
        for (a, &b) in a.iter_mut().zip(b) {
            *a = a.wrapping_add(b);
        }
    }
}

#[cfg(target_arch = "x86_64")]
pub(super) use avx2::Avx2;

#[cfg(target_arch = "x86_64")]
mod avx2 {
    use super::Lanes;
    use pulp::bytemuck::cast;
    use pulp::x86::V3;
    use std::arch::x86_64::{__m128i, __m256i};

    /// Explicit 16 × i16 AVX2 lanes; only constructed when the CPU has AVX2 (and FMA, BMI, …).
    #[derive(Clone, Copy, Debug)]
    pub(in crate::stereo) struct Avx2(V3);

    impl Avx2 {
        /// The AVX2 kernels when this CPU runs them.
        pub(in crate::stereo) fn detect() -> Option<Self> {
            V3::try_new().map(Avx2)
        }
    }

    /// Lanes per vector.
    const N: usize = 16;

    #[inline(always)]
    fn set(a: Avx2, v: i16) -> __m256i {
        a.0.avx._mm256_set1_epi16(v)
    }

    #[inline(always)]
    fn load(s: &[i16]) -> __m256i {
        let a: [i16; N] = s[..N].try_into().unwrap_or_default(); // a slice of length N: never the default
        cast(a)
    }

    #[inline(always)]
    fn store(s: &mut [i16], v: __m256i) {
        s[..N].copy_from_slice(&cast::<__m256i, [i16; N]>(v));
    }

    #[inline(always)]
    fn load_u32x8(s: &[u32]) -> __m256i {
        let a: [u32; 8] = s[..8].try_into().unwrap_or_default(); // a slice of length 8
        cast(a)
    }

    #[inline(always)]
    fn load_u8x16(s: &[u8]) -> __m128i {
        let a: [u8; 16] = s[..16].try_into().unwrap_or_default(); // a slice of length 16
        cast(a)
    }

    impl Avx2 {
        /// The smallest of the 16 signed lanes.
        #[inline(always)]
        fn hmin(self, v: __m256i) -> i16 {
            let (avx, avx2, sse2) = (self.0.avx, self.0.avx2, self.0.sse2);
            let m = sse2._mm_min_epi16(avx._mm256_castsi256_si128(v), avx2._mm256_extracti128_si256::<1>(v));
            let m = sse2._mm_min_epi16(m, sse2._mm_srli_si128::<8>(m));
            let m = sse2._mm_min_epi16(m, sse2._mm_srli_si128::<4>(m));
            let m = sse2._mm_min_epi16(m, sse2._mm_srli_si128::<2>(m));
            sse2._mm_cvtsi128_si32(m) as i16
        }

        /// `c + min(mid, min(lo, hi) + P1, m + P2) − m` on 16 disparities, with lo, mid, hi the
        /// padded predecessor `prev` at offsets 0, 1, 2.
        #[inline(always)]
        fn step(self, c: __m256i, prev: &[i16], p1: __m256i, jump: __m256i, m: __m256i) -> __m256i {
            let a = self.0.avx2;
            let (lo, mid, hi) = (load(prev), load(&prev[1..]), load(&prev[2..]));
            let best =
                a._mm256_min_epi16(a._mm256_min_epi16(mid, a._mm256_add_epi16(a._mm256_min_epi16(lo, hi), p1)), jump);
            a._mm256_add_epi16(c, a._mm256_sub_epi16(best, m))
        }

        /// Popcounts of 8 u32 lanes as i32: the bytes' by table lookup, then summed in pairs twice.
        #[inline(always)]
        fn popcount32(self, v: __m256i, lut: __m256i, nibble: __m256i, ones8: __m256i, ones16: __m256i) -> __m256i {
            let a = self.0.avx2;
            let lo = a._mm256_shuffle_epi8(lut, a._mm256_and_si256(v, nibble));
            let hi = a._mm256_shuffle_epi8(lut, a._mm256_and_si256(a._mm256_srli_epi16::<4>(v), nibble));
            a._mm256_madd_epi16(a._mm256_maddubs_epi16(a._mm256_add_epi8(lo, hi), ones8), ones16)
        }

        /// The minimum of `c` over 16-lane chunks and a scalar tail.
        #[inline(always)]
        fn min_all(self, c: &[i16]) -> i16 {
            let a = self.0.avx2;
            let chunks = c.chunks_exact(N);
            let tail = chunks.remainder().iter().copied().min().unwrap_or(i16::MAX);
            let mut acc = self.0.avx._mm256_set1_epi16(i16::MAX);
            for ch in chunks {
                acc = a._mm256_min_epi16(acc, load(ch));
            }
            self.hmin(acc).min(tail)
        }
    }

    impl Lanes for Avx2 {
        #[inline(always)]
        fn run<R>(self, f: impl FnOnce() -> R) -> R {
            self.0.vectorize(f)
        }

        #[inline(always)]
        fn path_step(self, c: &[i16], prev: &[i16], m: i16, p1: i16, p2: i16, out: &mut [i16], s: &mut [i16]) -> i16 {
            let (avx, a) = (self.0.avx, self.0.avx2);
            let dp = c.len();
            let (p1v, jv, mv) = (avx._mm256_set1_epi16(p1), avx._mm256_set1_epi16(m + p2), avx._mm256_set1_epi16(m));
            let mut nm = avx._mm256_set1_epi16(i16::MAX);
            for i in (0..dp).step_by(N) {
                let v = self.step(load(&c[i..]), &prev[i..], p1v, jv, mv);
                store(&mut out[i + 1..], v);
                let sum = a._mm256_add_epi16(load(&s[i..]), v);
                store(&mut s[i..], sum);
                nm = a._mm256_min_epi16(nm, v);
            }
            self.hmin(nm)
        }

        #[inline(always)]
        fn path_step4(
            self,
            c: &[i16],
            prev: [&[i16]; 4],
            m: [i16; 4],
            p1: i16,
            p2: i16,
            out: [&mut [i16]; 4],
            s: &mut [i16],
        ) -> [i16; 4] {
            let (avx, a) = (self.0.avx, self.0.avx2);
            let dp = c.len();
            // No closures or array adaptors here: each would be a separate function outside the
            // AVX2 frame, and the intrinsics inside it would not inline.
            let p1v = avx._mm256_set1_epi16(p1);
            let (m0, m1, m2, m3) = (set(self, m[0]), set(self, m[1]), set(self, m[2]), set(self, m[3]));
            let (j0, j1, j2, j3) =
                (set(self, m[0] + p2), set(self, m[1] + p2), set(self, m[2] + p2), set(self, m[3] + p2));
            let max = avx._mm256_set1_epi16(i16::MAX);
            let (mut n0, mut n1, mut n2, mut n3) = (max, max, max, max);
            let [q0, q1, q2, q3] = prev;
            let [o0, o1, o2, o3] = out;
            for i in (0..dp).step_by(N) {
                let ci = load(&c[i..]);
                let v0 = self.step(ci, &q0[i..], p1v, j0, m0);
                let v1 = self.step(ci, &q1[i..], p1v, j1, m1);
                let v2 = self.step(ci, &q2[i..], p1v, j2, m2);
                let v3 = self.step(ci, &q3[i..], p1v, j3, m3);
                store(&mut o0[i + 1..], v0);
                store(&mut o1[i + 1..], v1);
                store(&mut o2[i + 1..], v2);
                store(&mut o3[i + 1..], v3);
                let sum = a._mm256_add_epi16(a._mm256_add_epi16(v0, v1), a._mm256_add_epi16(v2, v3));
                store(&mut s[i..], sum);
                n0 = a._mm256_min_epi16(n0, v0);
                n1 = a._mm256_min_epi16(n1, v1);
                n2 = a._mm256_min_epi16(n2, v2);
                n3 = a._mm256_min_epi16(n3, v3);
            }
            [self.hmin(n0), self.hmin(n1), self.hmin(n2), self.hmin(n3)]
        }

        #[inline(always)]
        fn argmin(self, c: &[i16]) -> (usize, i16) {
            let a = self.0.avx2;
            let best = self.min_all(c);
            let target = self.0.avx._mm256_set1_epi16(best);
            let chunks = c.chunks_exact(N);
            let base = c.len() - chunks.remainder().len();
            // The first chunk holding the minimum, found without an early exit (where the
            // minimum falls is random, and the branch mispredicted).
            let mut first = usize::MAX;
            for (k, ch) in chunks.enumerate() {
                let mask = a._mm256_movemask_epi8(a._mm256_cmpeq_epi16(load(ch), target)) as u32;
                let here = k * N + mask.trailing_zeros() as usize / 2;
                first = if first == usize::MAX && mask != 0 { here } else { first };
            }
            if first != usize::MAX {
                return (first, best);
            }
            let i = c[base..].iter().position(|&v| v == best).unwrap_or(0);
            (base + i, best)
        }

        #[inline(always)]
        fn second_minimum(self, c: &[i16], best: usize) -> i16 {
            let (avx, a) = (self.0.avx, self.0.avx2);
            let chunks = c.chunks_exact(N);
            let base = c.len() - chunks.remainder().len();
            let tail = c[base..]
                .iter()
                .enumerate()
                .filter(|&(i, _)| (base + i).abs_diff(best) > 1)
                .map(|(_, &v)| v)
                .min()
                .unwrap_or(i16::MAX);
            // Lane indices relative to best − 1: a lane is excluded when that is 0, 1 or 2
            // (unsigned comparison through the offset of i16::MIN).
            let lanes = avx._mm256_setr_epi16(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
            let max = avx._mm256_set1_epi16(i16::MAX);
            let three = avx._mm256_set1_epi16(i16::MIN + 3);
            // rel + i16::MIN < i16::MIN + 3 (signed) ⇔ rel < 3 (unsigned); indices are < 2^15.
            let first = avx._mm256_set1_epi16(((1 - best as i32) as i16).wrapping_add(i16::MIN));
            let step = avx._mm256_set1_epi16(N as i16);
            let mut rel = a._mm256_add_epi16(lanes, first);
            let mut acc = max;
            for ch in chunks {
                let near = a._mm256_cmpgt_epi16(three, rel);
                acc = a._mm256_min_epi16(acc, a._mm256_blendv_epi8(load(ch), max, near));
                rel = a._mm256_add_epi16(rel, step);
            }
            self.hmin(acc).min(tail)
        }

        #[inline(always)]
        fn hamming_row(self, left: &[u32], right_rev: &[u32], dp: usize, out: &mut [i16]) {
            if dp % N != 0 {
                return super::hamming_row(left, right_rev, dp, out);
            }
            let (avx, a) = (self.0.avx, self.0.avx2);
            let w = left.len();
            #[rustfmt::skip]
            let lut = avx._mm256_setr_epi8(
                0, 1, 1, 2, 1, 2, 2, 3, 1, 2, 2, 3, 2, 3, 3, 4,
                0, 1, 1, 2, 1, 2, 2, 3, 1, 2, 2, 3, 2, 3, 3, 4,
            );
            let nibble = avx._mm256_set1_epi8(0x0f);
            let ones8 = avx._mm256_set1_epi8(1);
            let ones16 = avx._mm256_set1_epi16(1);
            for (x, (&l, o)) in left.iter().zip(out.chunks_exact_mut(dp)).enumerate() {
                let r = &right_rev[w - 1 - x..w - 1 - x + dp];
                let lv = avx._mm256_set1_epi32(l as i32);
                for (rc, oc) in r.chunks_exact(N).zip(o.chunks_exact_mut(N)) {
                    let c0 = self.popcount32(a._mm256_xor_si256(lv, load_u32x8(rc)), lut, nibble, ones8, ones16);
                    let c1 = self.popcount32(a._mm256_xor_si256(lv, load_u32x8(&rc[8..])), lut, nibble, ones8, ones16);
                    // packs interleaves the 128-bit halves: (c0 lo, c1 lo, c0 hi, c1 hi).
                    let packed = a._mm256_permute4x64_epi64::<0b11_01_10_00>(a._mm256_packs_epi32(c0, c1));
                    store(oc, packed);
                }
            }
        }

        #[inline(always)]
        fn absdiff_row(self, left: &[u8], right_rev: &[u8], dp: usize, out: &mut [i16]) {
            if dp % N != 0 {
                return super::absdiff_row(left, right_rev, dp, out);
            }
            let (avx, a) = (self.0.avx, self.0.avx2);
            let w = left.len();
            for (x, (&l, o)) in left.iter().zip(out.chunks_exact_mut(dp)).enumerate() {
                let r = &right_rev[w - 1 - x..w - 1 - x + dp];
                let lv = avx._mm256_set1_epi16(i16::from(l));
                for (rc, oc) in r.chunks_exact(N).zip(o.chunks_exact_mut(N)) {
                    let rv = a._mm256_cvtepu8_epi16(load_u8x16(rc));
                    store(oc, a._mm256_abs_epi16(a._mm256_sub_epi16(lv, rv)));
                }
            }
        }

        #[inline(always)]
        fn absdiff_replace_row(self, left: &[u8], right_rev: &[u8], dp: usize, slot: &mut [i16], colsum: &mut [i16]) {
            if dp % N != 0 {
                return Portable.absdiff_replace_row(left, right_rev, dp, slot, colsum);
            }
            let (avx, a) = (self.0.avx, self.0.avx2);
            let w = left.len();
            for (x, ((&l, o), s)) in
                left.iter().zip(slot.chunks_exact_mut(dp)).zip(colsum.chunks_exact_mut(dp)).enumerate()
            {
                let r = &right_rev[w - 1 - x..w - 1 - x + dp];
                let lv = avx._mm256_set1_epi16(i16::from(l));
                for ((rc, oc), sc) in r.chunks_exact(N).zip(o.chunks_exact_mut(N)).zip(s.chunks_exact_mut(N)) {
                    let new = a._mm256_abs_epi16(a._mm256_sub_epi16(lv, a._mm256_cvtepu8_epi16(load_u8x16(rc))));
                    let sum = a._mm256_sub_epi16(a._mm256_add_epi16(load(sc), new), load(oc));
                    store(sc, sum);
                    store(oc, new);
                }
            }
        }

        #[inline(always)]
        fn add_sub(self, acc: &mut [i16], add: &[i16], sub: &[i16]) {
            let a = self.0.avx2;
            let n = acc.len().min(add.len()).min(sub.len());
            let full = n - n % N;
            for i in (0..full).step_by(N) {
                let v = a._mm256_sub_epi16(a._mm256_add_epi16(load(&acc[i..]), load(&add[i..])), load(&sub[i..]));
                store(&mut acc[i..], v);
            }
            Portable.add_sub(&mut acc[full..n], &add[full..n], &sub[full..n]);
        }

        #[inline(always)]
        fn add(self, acc: &mut [i16], b: &[i16]) {
            let a = self.0.avx2;
            let n = acc.len().min(b.len());
            let full = n - n % N;
            for i in (0..full).step_by(N) {
                let v = a._mm256_add_epi16(load(&acc[i..]), load(&b[i..]));
                store(&mut acc[i..], v);
            }
            Portable.add(&mut acc[full..n], &b[full..n]);
        }
    }

    use super::Portable;
}

#[cfg(all(test, target_arch = "x86_64"))]
mod tests {
    use super::*;
    use crate::stereo::bm::{bm_with, BlockMatchingParams};
    use crate::stereo::disparity::MatchingCost;
    use crate::stereo::sgm::{sgm_with, SgmParams, SgmPaths};
    use crate::stereo::test_pairs::shifted_pair;
    use crate::Image;
    use rand::{Rng, SeedableRng};

    /// A four-path update with everything but the predecessors, outputs and sum bound.
    type Step4<'a> = dyn Fn([&[i16]; 4], [&mut [i16]; 4], &mut [i16]) -> [i16; 4] + 'a;

    fn avx2() -> Option<Avx2> {
        let a = Avx2::detect();
        if a.is_none() {
            eprintln!("no AVX2 on this CPU: only the portable kernels run");
        }
        a
    }

    #[test]
    fn avx2_kernels_equal_the_portable_ones_on_random_rows() {
        let Some(a) = avx2() else { return };
        let seed = 16;
        println!("seed {seed}");
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        for n in [1usize, 2, 3, 15, 16, 17, 31, 32, 33, 48, 64, 65, 100, 128] {
            for _ in 0..200 {
                // Few distinct values, so that ties and second valleys are common.
                let c: Vec<i16> = (0..n).map(|_| rng.random_range(0..8) * 37 - 100).collect();
                let best = a.run(|| a.argmin(&c));
                assert_eq!(best, Portable.argmin(&c), "{c:?}");
                for b in [0, best.0, n - 1, n / 2] {
                    assert_eq!(a.run(|| a.second_minimum(&c, b)), Portable.second_minimum(&c, b), "{c:?} {b}");
                }
            }
        }
        for dp in [16usize, 32, 64] {
            let (p1, p2) = (rng.random_range(0..10), rng.random_range(10..200));
            let c: Vec<i16> = (0..dp).map(|_| rng.random_range(0..25)).collect();
            let prev: [Vec<i16>; 4] = std::array::from_fn(|_| {
                let mut p: Vec<i16> = (0..dp + 2).map(|_| rng.random_range(0..400)).collect();
                (p[0], p[dp + 1]) = (0x3fff, 0x3fff);
                p
            });
            let m: [i16; 4] = std::array::from_fn(|k| prev[k][1..=dp].iter().copied().min().unwrap_or(0));
            let run4 = |l: &Step4<'_>| {
                let (mut o, mut s) =
                    ([vec![0; dp + 2], vec![0; dp + 2], vec![0; dp + 2], vec![0; dp + 2]], vec![0; dp]);
                let [o0, o1, o2, o3] = &mut o;
                let mins = l([&prev[0], &prev[1], &prev[2], &prev[3]], [o0, o1, o2, o3], &mut s);
                (mins, o, s)
            };
            let fast = run4(&|p, o, s| a.run(|| a.path_step4(&c, p, m, p1, p2, o, s)));
            let slow = run4(&|p, o, s| Portable.path_step4(&c, p, m, p1, p2, o, s));
            assert_eq!(fast, slow, "dp {dp}");
            let one = |l: &dyn Fn(&mut [i16], &mut [i16]) -> i16| {
                let (mut o, mut s) = (vec![0; dp + 2], vec![5; dp]);
                (l(&mut o, &mut s), o, s)
            };
            let fast = one(&|o, s| a.run(|| a.path_step(&c, &prev[0], m[0], p1, p2, o, s)));
            let slow = one(&|o, s| Portable.path_step(&c, &prev[0], m[0], p1, p2, o, s));
            assert_eq!(fast, slow, "dp {dp}");
            // Cost rows of a 40-pixel row: census codes and pre-filtered values.
            let w = 40;
            let (l32, r32): (Vec<u32>, Vec<u32>) =
                (0..w + dp).map(|_| (rng.random::<u32>() & 0xff_ffff, rng.random::<u32>() & 0xff_ffff)).unzip();
            let (l8, r8): (Vec<u8>, Vec<u8>) = (0..w + dp).map(|_| (rng.random::<u8>(), rng.random::<u8>())).unzip();
            let (mut f, mut s) = (vec![0i16; w * dp], vec![0i16; w * dp]);
            a.run(|| a.hamming_row(&l32[..w], &r32, dp, &mut f));
            Portable.hamming_row(&l32[..w], &r32, dp, &mut s);
            assert_eq!(f, s, "hamming, dp {dp}");
            a.run(|| a.absdiff_row(&l8[..w], &r8, dp, &mut f));
            Portable.absdiff_row(&l8[..w], &r8, dp, &mut s);
            assert_eq!(f, s, "absdiff, dp {dp}");
            let mut fs: Vec<i16> = (0..w * dp).map(|_| rng.random_range(0..256)).collect();
            let mut ss = fs.clone();
            let mut fc: Vec<i16> = (0..w * dp).map(|_| rng.random()).collect();
            let mut sc = fc.clone();
            a.run(|| a.absdiff_replace_row(&l8[..w], &r8, dp, &mut fs, &mut fc));
            Portable.absdiff_replace_row(&l8[..w], &r8, dp, &mut ss, &mut sc);
            assert_eq!((fs, fc), (ss, sc), "absdiff replace, dp {dp}");
            let x: Vec<i16> = (0..w * dp + 7).map(|_| rng.random()).collect();
            let y: Vec<i16> = (0..w * dp + 7).map(|_| rng.random()).collect();
            let (mut f, mut s) = (x.clone(), x.clone());
            a.run(|| a.add_sub(&mut f, &y, &x[3..]));
            Portable.add_sub(&mut s, &y, &x[3..]);
            assert_eq!(f, s, "add_sub, dp {dp}");
            a.run(|| a.add(&mut f, &y));
            Portable.add(&mut s, &y);
            assert_eq!(f, s, "add, dp {dp}");
        }
    }

    /// Both kernels on one pair: SGM with 5 and 8 paths, block matching with SAD and census.
    fn assert_same_maps(a: Avx2, l: &Image<u8>, r: &Image<u8>, max_disparity: usize, label: &str) {
        for paths in [SgmPaths::Five, SgmPaths::Eight] {
            let p = SgmParams { max_disparity, paths, ..Default::default() };
            let fast = sgm_with(a, l.view(), r.view(), &p);
            assert_eq!(fast, sgm_with(Portable, l.view(), r.view(), &p), "{label}: SGM {paths:?}");
            assert!(fast.density() > 0.3, "{label}: SGM {paths:?} density {}", fast.density());
        }
        for cost in [MatchingCost::Sad, MatchingCost::Census] {
            let p = BlockMatchingParams { max_disparity, block_size: 9, cost, ..Default::default() };
            let fast = bm_with(a, l.view(), r.view(), &p);
            assert_eq!(fast, bm_with(Portable, l.view(), r.view(), &p), "{label}: BM {cost:?}");
        }
    }

    #[test]
    fn avx2_and_portable_matchers_give_the_same_maps_on_random_pairs() {
        let Some(a) = avx2() else { return };
        for (w, h, d, max_disparity, seed) in
            [(37, 23, 4, 20, 5), (90, 40, 9, 24, 1), (120, 50, 30, 64, 2), (71, 33, 12, 33, 3)]
        {
            let (l, r) = shifted_pair(w, h, d, seed);
            assert_same_maps(a, &l, &r, max_disparity, &format!("{w}x{h} D {max_disparity} seed {seed}"));
        }
    }

    #[test]
    fn avx2_and_portable_matchers_give_the_same_maps_on_middlebury() {
        let Some(a) = avx2() else { return };
        let Some(mb) = sensorkit_core::testdata::dataset("middlebury-stereo") else { return };
        for (name, l, r, max_disparity) in [("tsukuba", "im3.png", "im4.png", 16), ("teddy", "im2.png", "im6.png", 64)]
        {
            let read = |f: &str| {
                let img = sensorkit::io::image_file::read_gray_image(&mb.join(name).join(f)).ok()?;
                Some(Image::from_fn(img.width(), img.height(), |x, y| img.get(x, y).unwrap_or(0)))
            };
            let (Some(l), Some(r)) = (read(l), read(r)) else { panic!("{name}: unreadable pair") };
            assert_same_maps(a, &l, &r, max_disparity, name);
        }
    }
}
