//! `(sin x, cos x)` of a heading in a few dozen flops, inlined into the vote loops: the libm
//! call of `f64::sin_cos` costs as much as voting a quarter of an arc.
//!
//! ```text
//! x = q π/2 + r,  q = nearest integer to 2x/π,  |r| ≤ π/4   (Cody–Waite: π/2 in three parts, q π/2 exact)
//! sin r = r + r z (S1 + z S2 + … + z⁵ S6),   cos r = 1 − z/2 + z² (C1 + z C2 + … + z⁵ C6),   z = r²
//! (sin x, cos x) = (sin r, cos r), (cos r, −sin r), (−sin r, −cos r), (−cos r, sin r)   for q mod 4 = 0 … 3
//! ```
//!
//! The coefficients are the minimax fits of fdlibm's kernels (error below 2⁻⁵⁸ on |r| ≤ π/4);
//! the result is within about one ulp of the true value, as libm's. Beyond |x| = 2¹⁹ π/2, or
//! for non-finite x, it falls back to `f64::sin_cos`.

// The constants are written with the digits they were published with; each rounds to the
// intended double.
#![allow(clippy::excessive_precision)]

/// π/2 in three parts: the first two hold 33 bits each, so `q · part` is exact for |q| < 2²⁰.
const PIO2_1: f64 = 1.570_796_326_734_125_614_17;
const PIO2_2: f64 = 6.077_100_506_303_965_976_6e-11;
const PIO2_3: f64 = 2.022_266_248_711_166_455_8e-21;

/// Adding and subtracting 1.5 · 2⁵² rounds a float below 2⁵¹ to the nearest integer.
const ROUND: f64 = 6_755_399_441_055_744.0;

const S: [f64; 6] = [
    -1.666_666_666_666_663_243_48e-1,
    8.333_333_333_322_489_461_24e-3,
    -1.984_126_982_985_794_931_34e-4,
    2.755_731_370_707_006_767_89e-6,
    -2.505_076_025_340_686_341_95e-8,
    1.589_690_995_211_550_102_21e-10,
];
const C: [f64; 6] = [
    4.166_666_666_666_660_190_37e-2,
    -1.388_888_888_887_410_957_49e-3,
    2.480_158_728_947_672_941_78e-5,
    -2.755_731_435_139_066_330_35e-7,
    2.087_572_321_298_174_827_90e-9,
    -1.135_964_755_778_819_482_65e-11,
];

/// `(sin x, cos x)` (module docs).
#[inline(always)]
pub(crate) fn sin_cos(x: f64) -> (f64, f64) {
    let t = x * std::f64::consts::FRAC_2_PI;
    if !(t.abs() < (1 << 19) as f64) {
        return x.sin_cos();
    }
    // Nearest integer by the 1.5 · 2⁵² shift (plain adds: no libm call on any target).
    let q = (t + ROUND) - ROUND;
    let r = ((x - q * PIO2_1) - q * PIO2_2) - q * PIO2_3;
    let z = r * r;
    let sp = S[0] + z * (S[1] + z * (S[2] + z * (S[3] + z * (S[4] + z * S[5]))));
    let cp = C[0] + z * (C[1] + z * (C[2] + z * (C[3] + z * (C[4] + z * C[5]))));
    let sin = r + r * z * sp;
    // 1 − z/2 rounded to w, plus what the rounding lost, plus the tail.
    let (hz, w) = (0.5 * z, 1.0 - 0.5 * z);
    let cos = w + (((1.0 - w) - hz) + z * z * cp);
    // The quadrant q mod 4 selects without a branch (headings are random: a branch on it
    // mispredicts): odd quadrants swap the pair, quadrants 2 and 3 negate the sine's slot,
    // quadrants 1 and 2 the cosine's (a sign-bit flip is the exact negation).
    let qi = (q as i64 & 3) as u64;
    let swap = (qi & 1).wrapping_neg();
    let (sb, cb) = (sin.to_bits(), cos.to_bits());
    let first = (sb & !swap) | (cb & swap);
    let second = (cb & !swap) | (sb & swap);
    let (neg_first, neg_second) = ((qi >> 1) << 63, (((qi + 1) >> 1) & 1) << 63);
    (f64::from_bits(first ^ neg_first), f64::from_bits(second ^ neg_second))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Distance in units in the last place of the larger magnitude.
    fn ulps(a: f64, b: f64) -> f64 {
        (a - b).abs() / (f64::EPSILON * a.abs().max(b.abs()).max(f64::MIN_POSITIVE))
    }

    #[test]
    fn sin_cos_is_within_two_ulps_of_libm_and_exact_at_zero() {
        assert_eq!(sin_cos(0.0), (0.0, 1.0));
        assert_eq!(sin_cos(1e-300), (1e-300, 1.0));
        let mut worst: f64 = 0.0;
        for i in 0..200_001 {
            // Headings over ±40 rad, plus the quadrant edges and the values near ±π.
            let x = -40.0 + 80.0 * i as f64 / 200_000.0;
            for x in [x, std::f64::consts::FRAC_PI_4 * (i % 64) as f64 - 25.0, std::f64::consts::PI - 1e-9 * i as f64] {
                let ((s, c), (s0, c0)) = (sin_cos(x), x.sin_cos());
                // Absolute error against libm below 2.3e-16 (both are within about 1 ulp of the truth).
                let err = (s - s0).abs().max((c - c0).abs());
                worst = worst.max(err);
                assert!(err <= 2.3e-16 || ulps(s, s0).max(ulps(c, c0)) <= 2.0, "x = {x}: ({s}, {c}) vs ({s0}, {c0})");
            }
        }
        assert!(worst > 0.0 && worst <= 2.3e-16, "{worst}");
        // The quadrant selection without a branch: every quadrant, both signs of x.
        for q in -9..9 {
            let x = std::f64::consts::FRAC_PI_2 * q as f64 + 0.3;
            let (s, c) = sin_cos(x);
            assert!((s - x.sin()).abs() < 1e-15 && (c - x.cos()).abs() < 1e-15, "q = {q}");
        }
        let big = 1e7;
        assert_eq!(sin_cos(big), big.sin_cos());
        assert!(sin_cos(f64::NAN).0.is_nan() && sin_cos(f64::INFINITY).1.is_nan());
    }
}
