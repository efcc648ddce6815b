//! The scale-space extremum scan of SIFT: the DoG samples of one row that pass the contrast
//! pre-threshold and are the maximum (or minimum) of their 26 neighbours.
//!
//! A sample `v = D(l, r, c)` is a candidate when
//! `v > t ∧ v ≥ D(l + δl, r + δr, c + δc)` for all 27 offsets `δ ∈ {−1, 0, 1}³`, or
//! `v < −t ∧ v ≤ D(…)` for all of them (OpenCV's `findScaleSpaceExtrema` test; `|v| > t` with
//! `t ≥ 0` splits exactly into these two cases). Where the CPU has AVX2, eight columns are tested
//! at once in lanes (the same comparisons, so the same candidates), first against the contrast,
//! then the eight neighbours in the sample's own layer, then the two other layers, each stage
//! skipped when no lane is left; otherwise one column at a time. The DoG layers themselves
//! ([`difference`]) are eight subtractions at a time in the same way.

/// Columns `c` of row `r` in `c_lo..c_hi` whose sample of `cd` is an extremum of its
/// neighbourhood in `pd`, `cd`, `nd` (DoG layers below, at and above, each `w` wide),
/// appended to `out` in increasing order.
///
/// # Panics
/// If a neighbour falls outside a layer (`r` must be an inner row, `1 ≤ c_lo` and `c_hi < w`).
pub(crate) fn row_extrema(
    layers: [&[f32]; 3],
    w: usize,
    r: usize,
    cols: std::ops::Range<usize>,
    threshold: f32,
    out: &mut Vec<usize>,
) {
    #[cfg(target_arch = "x86_64")]
    if let Some(simd) = pulp::x86::V3::try_new() {
        return simd.vectorize(RowAvx2 { simd, layers, w, r, cols, threshold, out });
    }
    row_extrema_portable(layers, w, r, cols, threshold, out);
}

/// [`row_extrema`] one column at a time.
fn row_extrema_portable(
    layers: [&[f32]; 3],
    w: usize,
    r: usize,
    cols: std::ops::Range<usize>,
    threshold: f32,
    out: &mut Vec<usize>,
) {
    for c in cols {
        if is_extremum(layers, r * w + c, w, threshold) {
            out.push(c);
        }
    }
}

/// The candidate test of the module doc at sample index `i` of the middle layer.
#[inline]
fn is_extremum([pd, cd, nd]: [&[f32]; 3], i: usize, w: usize, threshold: f32) -> bool {
    let v = cd[i];
    let offsets = [i - w - 1, i - w, i - w + 1, i - 1, i, i + 1, i + w - 1, i + w, i + w + 1];
    if v > threshold {
        offsets.iter().all(|&j| v >= pd[j] && v >= nd[j] && v >= cd[j])
    } else if v < -threshold {
        offsets.iter().all(|&j| v <= pd[j] && v <= nd[j] && v <= cd[j])
    } else {
        false
    }
}

/// [`row_extrema`] in AVX2 lanes, as a call that `pulp` inlines into its AVX2 frame.
#[cfg(target_arch = "x86_64")]
struct RowAvx2<'a> {
    simd: pulp::x86::V3,
    layers: [&'a [f32]; 3],
    w: usize,
    r: usize,
    cols: std::ops::Range<usize>,
    threshold: f32,
    out: &'a mut Vec<usize>,
}

#[cfg(target_arch = "x86_64")]
impl pulp::NullaryFnOnce for RowAvx2<'_> {
    type Output = ();
    #[inline(always)]
    fn call(self) {
        use std::arch::x86_64::{__m256, _CMP_GE_OQ, _CMP_GT_OQ, _CMP_LE_OQ, _CMP_LT_OQ};
        let RowAvx2 { simd, layers, w, r, cols, threshold, out } = self;
        let avx = simd.avx;
        let load = |s: &[f32], i: usize| -> __m256 {
            let mut a = [0f32; 8];
            a.copy_from_slice(&s[i..i + 8]);
            pulp::cast(a)
        };
        let (t_hi, t_lo) = (avx._mm256_set1_ps(threshold), avx._mm256_set1_ps(-threshold));
        let [pd, cd, nd] = layers;
        let mut c = cols.start;
        while c + 8 <= cols.end {
            let i = r * w + c;
            let v = load(cd, i);
            let mut hi = avx._mm256_cmp_ps::<_CMP_GT_OQ>(v, t_hi);
            let mut lo = avx._mm256_cmp_ps::<_CMP_LT_OQ>(v, t_lo);
            let alive = |hi: __m256, lo: __m256| avx._mm256_movemask_ps(avx._mm256_or_ps(hi, lo)) != 0;
            let mut live = alive(hi, lo);
            // The own layer first: most samples fail there.
            for (stage, layer) in [cd, pd, nd].into_iter().enumerate() {
                if !live {
                    break;
                }
                for j in [i - w - 1, i - w, i - w + 1, i - 1, i, i + 1, i + w - 1, i + w, i + w + 1] {
                    if stage == 0 && j == i {
                        continue;
                    }
                    let n = load(layer, j);
                    hi = avx._mm256_and_ps(hi, avx._mm256_cmp_ps::<_CMP_GE_OQ>(v, n));
                    lo = avx._mm256_and_ps(lo, avx._mm256_cmp_ps::<_CMP_LE_OQ>(v, n));
                }
                live = alive(hi, lo);
            }
            if live {
                let mut bits = avx._mm256_movemask_ps(avx._mm256_or_ps(hi, lo)) as u32;
                while bits != 0 {
                    out.push(c + bits.trailing_zeros() as usize);
                    bits &= bits - 1;
                }
            }
            c += 8;
        }
        row_extrema_portable(layers, w, r, c..cols.end, threshold, out);
    }
}

/// `out[k] = b[k] − a[k]` over the shortest of the three lengths (a DoG layer from two
/// Gaussian images), eight values at a time in AVX2 lanes where the CPU has them: the same
/// subtractions, so the same bits as one at a time.
pub(crate) fn difference(out: &mut [f32], b: &[f32], a: &[f32]) {
    #[cfg(target_arch = "x86_64")]
    if let Some(simd) = pulp::x86::V3::try_new() {
        return simd.vectorize(DiffAvx2 { simd, out, b, a });
    }
    difference_portable(out, b, a);
}

fn difference_portable(out: &mut [f32], b: &[f32], a: &[f32]) {
    for ((v, &q), &p) in out.iter_mut().zip(b).zip(a) {
        *v = q - p;
    }
}

/// [`difference`] in AVX2 lanes, as a call that `pulp` inlines into its AVX2 frame.
#[cfg(target_arch = "x86_64")]
struct DiffAvx2<'a> {
    simd: pulp::x86::V3,
    out: &'a mut [f32],
    b: &'a [f32],
    a: &'a [f32],
}

#[cfg(target_arch = "x86_64")]
impl pulp::NullaryFnOnce for DiffAvx2<'_> {
    type Output = ();
    #[inline(always)]
    fn call(self) {
        let DiffAvx2 { simd, out, b, a } = self;
        let n = out.len().min(b.len()).min(a.len());
        let (out, b, a) = (&mut out[..n], &b[..n], &a[..n]);
        let split = n - n % 8;
        let lanes = |s: &[f32]| -> [f32; 8] {
            let mut v = [0f32; 8];
            v.copy_from_slice(s);
            v
        };
        for ((o, q), p) in out[..split].chunks_exact_mut(8).zip(b.chunks_exact(8)).zip(a.chunks_exact(8)) {
            let d: [f32; 8] = pulp::cast(simd.avx._mm256_sub_ps(pulp::cast(lanes(q)), pulp::cast(lanes(p))));
            o.copy_from_slice(&d);
        }
        difference_portable(&mut out[split..], &b[split..], &a[split..]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    #[test]
    fn the_lane_scan_finds_the_same_extrema_as_the_definition() {
        let seed = 15;
        println!("seed {seed}");
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        for &(w, h) in &[(12usize, 5usize), (29, 7), (64, 9)] {
            // Small integers make ties (v equal to a neighbour) frequent; some NaNs too.
            let mut layer = |nan: bool| -> Vec<f32> {
                (0..w * h)
                    .map(
                        |_| if nan && rng.random_bool(0.02) { f32::NAN } else { f32::from(rng.random_range(-4i8..=4)) },
                    )
                    .collect()
            };
            let (pd, cd, nd) = (layer(false), layer(true), layer(false));
            for threshold in [0.0f32, 1.0, 2.5] {
                for r in 1..h - 1 {
                    let mut got = Vec::new();
                    row_extrema([&pd, &cd, &nd], w, r, 1..w - 1, threshold, &mut got);
                    let want: Vec<usize> =
                        (1..w - 1).filter(|&c| is_extremum([&pd, &cd, &nd], r * w + c, w, threshold)).collect();
                    assert_eq!(got, want, "w {w} row {r} threshold {threshold}");
                }
            }
        }
    }

    #[test]
    fn the_lane_difference_gives_the_bits_of_one_subtraction_at_a_time() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(16);
        for n in [0usize, 5, 8, 37, 64] {
            let b: Vec<f32> = (0..n).map(|_| rng.random_range(-300.0f32..300.0)).collect();
            let a: Vec<f32> = (0..n + 3).map(|_| rng.random_range(-300.0f32..300.0)).collect();
            let (mut got, mut want) = (vec![f32::NAN; n + 1], vec![f32::NAN; n + 1]);
            difference(&mut got, &b, &a);
            difference_portable(&mut want, &b, &a);
            assert_eq!(
                got.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
                want.iter().map(|v| v.to_bits()).collect::<Vec<_>>()
            );
            assert!(got[n].is_nan(), "only the common length is written");
            assert!(got[..n].iter().zip(&b).zip(&a).all(|((g, q), p)| *g == q - p));
        }
    }

    #[test]
    fn a_lone_peak_and_a_lone_pit_are_extrema_and_a_plateau_is_not_below_the_threshold() {
        let (w, h) = (20, 3);
        let mut cd = vec![0.5f32; w * h];
        cd[w + 4] = 3.0;
        cd[w + 13] = -3.0;
        let flat = vec![0.5f32; w * h];
        let mut got = Vec::new();
        row_extrema([&flat, &cd, &flat], w, 1, 1..w - 1, 1.0, &mut got);
        assert_eq!(got, vec![4, 13]);
        got.clear();
        row_extrema([&flat, &flat, &flat], w, 1, 1..w - 1, 0.0, &mut got);
        // A plateau above 0 ties with every neighbour: each sample counts as a maximum.
        assert_eq!(got, (1..w - 1).collect::<Vec<_>>());
    }
}
