//! The `u8` lanes FAST scores pixels in: 16 portable lanes ([`wide::u8x16`]) or 32 AVX2 lanes
//! when the CPU has them (run-time detection through `pulp`). Both run the same lane-wise
//! saturating arithmetic, so they give the same scores (a test compares them).

use wide::u8x16;

/// Lane-wise `u8` operations of the FAST block test.
pub(crate) trait U8Lanes: Copy {
    /// The token that proves the instructions are available (`()` for the portable lanes).
    type Token: Copy;
    /// Pixels per vector.
    const LANES: usize;
    /// The first `LANES` bytes of `bytes` (which holds at least that many).
    fn load(token: Self::Token, bytes: &[u8]) -> Self;
    /// `v` in every lane.
    fn splat(token: Self::Token, v: u8) -> Self;
    fn min(self, o: Self) -> Self;
    fn max(self, o: Self) -> Self;
    fn saturating_add(self, o: Self) -> Self;
    fn saturating_sub(self, o: Self) -> Self;
    /// `self`, with 0 in the lanes where `other` is 0.
    fn zero_where_zero(self, other: Self) -> Self;
    /// Bit k set where lane k is not zero.
    fn nonzero_mask(self) -> u64;
    /// The lanes into `out[..LANES]`.
    fn store(self, out: &mut [u8]);
}

impl U8Lanes for u8x16 {
    type Token = ();
    const LANES: usize = 16;
    #[inline(always)]
    fn load((): (), bytes: &[u8]) -> Self {
        let mut a = [0u8; 16];
        a.copy_from_slice(&bytes[..16]);
        u8x16::new(a)
    }
    #[inline(always)]
    fn splat((): (), v: u8) -> Self {
        u8x16::splat(v)
    }
    #[inline(always)]
    fn min(self, o: Self) -> Self {
        u8x16::min(self, o)
    }
    #[inline(always)]
    fn max(self, o: Self) -> Self {
        u8x16::max(self, o)
    }
    #[inline(always)]
    fn saturating_add(self, o: Self) -> Self {
        u8x16::saturating_add(self, o)
    }
    #[inline(always)]
    fn saturating_sub(self, o: Self) -> Self {
        u8x16::saturating_sub(self, o)
    }
    #[inline(always)]
    fn zero_where_zero(self, other: Self) -> Self {
        self & !other.cmp_eq(u8x16::ZERO)
    }
    #[inline(always)]
    fn nonzero_mask(self) -> u64 {
        u64::from(!(self.cmp_eq(u8x16::ZERO).move_mask() as u32) & 0xffff)
    }
    #[inline(always)]
    fn store(self, out: &mut [u8]) {
        out[..16].copy_from_slice(&self.to_array());
    }
}

#[cfg(target_arch = "x86_64")]
pub(crate) use avx2::Avx2U8;

#[cfg(target_arch = "x86_64")]
mod avx2 {
    use super::U8Lanes;
    use pulp::cast;
    use pulp::x86::V3;
    use std::arch::x86_64::__m256i;

    /// 32 `u8` lanes in an AVX2 register, with the token of the CPU's features.
    #[derive(Clone, Copy)]
    pub(crate) struct Avx2U8 {
        simd: V3,
        v: __m256i,
    }

    impl Avx2U8 {
        #[inline(always)]
        fn with(self, v: __m256i) -> Self {
            Avx2U8 { simd: self.simd, v }
        }
    }

    impl U8Lanes for Avx2U8 {
        type Token = V3;
        const LANES: usize = 32;
        #[inline(always)]
        fn load(simd: V3, bytes: &[u8]) -> Self {
            let mut a = [0u8; 32];
            a.copy_from_slice(&bytes[..32]);
            Avx2U8 { simd, v: cast(a) }
        }
        #[inline(always)]
        fn splat(simd: V3, v: u8) -> Self {
            Avx2U8 { simd, v: simd.avx._mm256_set1_epi8(v as i8) }
        }
        #[inline(always)]
        fn min(self, o: Self) -> Self {
            self.with(self.simd.avx2._mm256_min_epu8(self.v, o.v))
        }
        #[inline(always)]
        fn max(self, o: Self) -> Self {
            self.with(self.simd.avx2._mm256_max_epu8(self.v, o.v))
        }
        #[inline(always)]
        fn saturating_add(self, o: Self) -> Self {
            self.with(self.simd.avx2._mm256_adds_epu8(self.v, o.v))
        }
        #[inline(always)]
        fn saturating_sub(self, o: Self) -> Self {
            self.with(self.simd.avx2._mm256_subs_epu8(self.v, o.v))
        }
        #[inline(always)]
        fn zero_where_zero(self, other: Self) -> Self {
            let zero = self.simd.avx2._mm256_cmpeq_epi8(other.v, self.simd.avx._mm256_setzero_si256());
            self.with(self.simd.avx2._mm256_andnot_si256(zero, self.v))
        }
        #[inline(always)]
        fn nonzero_mask(self) -> u64 {
            let avx2 = self.simd.avx2;
            let zero = avx2._mm256_cmpeq_epi8(self.v, self.simd.avx._mm256_setzero_si256());
            u64::from(!(avx2._mm256_movemask_epi8(zero) as u32))
        }
        #[inline(always)]
        fn store(self, out: &mut [u8]) {
            let a: [u8; 32] = cast(self.v);
            out[..32].copy_from_slice(&a);
        }
    }
}
