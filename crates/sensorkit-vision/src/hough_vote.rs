//! The vote of the standard Hough transform: every point in every angle row of a framed
//! accumulator, eight angle rows at a time.
//!
//! For a point (x, y) and angle cell n the ρ cell is
//! `r = clamp(round_half_even(x · cos θ_n/Δρ + y · sin θ_n/Δρ) + offset, 0, max_r)` in f32
//! (two products, then one sum, no fused multiply-add), and `acc[row_start[n] + r] += 1`.
//! The eight angles of a group run in AVX2 lanes when the CPU has them (run-time detection);
//! the portable loop computes the same f32 operations one angle at a time, so both give the
//! same votes (a test compares them with the definition).
//!
//! Why eight rows at a time, every point inside the group: the eight cells of one point lie in
//! eight different rows, so their increments never wait on each other and the cell indices stay
//! in registers, while the eight rows being voted (72 KB for a VGA image) stay in cache. All
//! angles per point would spread the increments over the whole 1.6 MB grid; all points per
//! angle would need every point's cell in memory, and neighbouring pixels then hit the same
//! cell one increment after the other.

/// The tables of one vote: per angle cell `cos θ_n/Δρ`, `sin θ_n/Δρ` (f32) and the index of
/// the row's first cell.
pub(crate) struct VoteTables<'a> {
    /// `cos θ_n / Δρ`.
    pub cos: &'a [f32],
    /// `sin θ_n / Δρ`.
    pub sin: &'a [f32],
    /// Index in the accumulator of cell 0 of angle row n.
    pub row_start: &'a [i32],
    /// Added to the rounded ρ (the cell of ρ = 0).
    pub offset: i32,
    /// ρ cells are clamped into `0..=max_r`.
    pub max_r: i32,
}

/// `round_half_even(v)` for |v| < 2²², exact and branch-free (adding 1.5·2²³ makes the f32
/// unit in the last place 1, so the hardware's round-to-nearest-even does the rounding).
#[inline(always)]
pub(crate) fn round_even(v: f32) -> i32 {
    const MAGIC: f32 = 12_582_912.0; // 1.5 · 2²³
    ((v + MAGIC).to_bits() as i32) - 0x4B40_0000
}

/// Adds one vote per point and angle cell to `acc` (see the module doc).
///
/// # Panics
/// If a cell index `row_start[n] + r` is outside `acc` or the tables differ in length
/// (caller bugs).
pub(crate) fn vote_points(xs: &[f32], ys: &[f32], t: &VoteTables<'_>, acc: &mut [u32]) {
    assert!(t.cos.len() == t.sin.len() && t.cos.len() == t.row_start.len());
    #[cfg(target_arch = "x86_64")]
    if let Some(v3) = pulp::x86::V3::try_new() {
        return v3.vectorize(|| avx2::vote_points(v3, xs, ys, t, acc));
    }
    vote_points_portable(xs, ys, t, acc, 0);
}

/// The portable vote for angle cells `first..`, one cell at a time, in groups of eight.
#[inline(always)]
fn vote_points_portable(xs: &[f32], ys: &[f32], t: &VoteTables<'_>, acc: &mut [u32], first: usize) {
    let (cos, sin, start) = (&t.cos[first..], &t.sin[first..], &t.row_start[first..]);
    for ((cos, sin), start) in cos.chunks(8).zip(sin.chunks(8)).zip(start.chunks(8)) {
        for (&x, &y) in xs.iter().zip(ys) {
            for ((&c, &s), &row) in cos.iter().zip(sin).zip(start) {
                let r = (round_even(x * c + y * s) + t.offset).clamp(0, t.max_r);
                acc[(row + r) as usize] += 1;
            }
        }
    }
}

#[cfg(target_arch = "x86_64")]
mod avx2 {
    use super::{vote_points_portable, VoteTables};
    use pulp::x86::V3;
    use pulp::{cast, f32x8, i32x8};

    /// Eight angle cells at a time in AVX2 lanes, the last `numangle mod 8` by the portable loop.
    #[inline(always)]
    pub(super) fn vote_points(v3: V3, xs: &[f32], ys: &[f32], t: &VoteTables<'_>, acc: &mut [u32]) {
        let (avx, avx2) = (v3.avx, v3.avx2);
        let lanes = t.cos.len() / 8 * 8;
        let cos: Vec<f32x8> = t.cos[..lanes].chunks_exact(8).map(f32s).collect();
        let sin: Vec<f32x8> = t.sin[..lanes].chunks_exact(8).map(f32s).collect();
        let start: Vec<i32x8> = t.row_start[..lanes]
            .chunks_exact(8)
            .map(|c| i32x8(c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7]))
            .collect();
        let magic = avx._mm256_set1_ps(12_582_912.0);
        let bias = avx._mm256_set1_epi32(0x4B40_0000 - t.offset);
        let zero = avx._mm256_setzero_si256();
        let max_r = avx._mm256_set1_epi32(t.max_r);
        for ((&c, &s), &row) in cos.iter().zip(&sin).zip(&start) {
            for (&x, &y) in xs.iter().zip(ys) {
                let (vx, vy) = (avx._mm256_set1_ps(x), avx._mm256_set1_ps(y));
                let v = avx._mm256_add_ps(avx._mm256_mul_ps(vx, cast(c)), avx._mm256_mul_ps(vy, cast(s)));
                let r = avx2._mm256_sub_epi32(avx._mm256_castps_si256(avx._mm256_add_ps(v, magic)), bias);
                let r = avx2._mm256_min_epi32(avx2._mm256_max_epi32(r, zero), max_r);
                let cell: [u32; 8] = cast(avx2._mm256_add_epi32(r, cast(row)));
                for i in cell {
                    acc[i as usize] += 1;
                }
            }
        }
        if lanes < t.cos.len() {
            vote_points_portable(xs, ys, t, acc, lanes);
        }
    }

    fn f32s(c: &[f32]) -> f32x8 {
        f32x8(c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_even_rounds_half_to_even() {
        for (v, want) in [(0.5f32, 0), (1.5, 2), (2.5, 2), (-0.5, 0), (-1.5, -2), (3.2, 3), (-3.7, -4), (1000.49, 1000)]
        {
            assert_eq!(round_even(v), want, "{v}");
        }
    }

    /// The votes by the definition, one `f32` expression per vote.
    fn naive(xs: &[f32], ys: &[f32], t: &VoteTables<'_>, len: usize) -> Vec<u32> {
        let mut acc = vec![0u32; len];
        for (&x, &y) in xs.iter().zip(ys) {
            for n in 0..t.cos.len() {
                let v = x * t.cos[n] + y * t.sin[n];
                let r = (v.round_ties_even() as i32 + t.offset).clamp(0, t.max_r);
                acc[t.row_start[n] as usize + r as usize] += 1;
            }
        }
        acc
    }

    #[test]
    fn the_dispatched_and_the_portable_vote_agree_with_the_definition() {
        // 13 angles (one AVX2 step and a remainder of 5), points on and far off the grid, halves.
        let numangle = 13;
        let (stride, offset, max_r) = (64usize, 31, 63);
        let (mut cos, mut sin) = (Vec::new(), Vec::new());
        for n in 0..numangle {
            let a = n as f32 * 0.25;
            cos.push(a.cos() * 0.7);
            sin.push(a.sin() * 0.7);
        }
        let row_start: Vec<i32> = (0..numangle).map(|n| ((n + 1) * stride) as i32).collect();
        let t = VoteTables { cos: &cos, sin: &sin, row_start: &row_start, offset, max_r };
        let mut xs = vec![0.0f32, 1.0, 2.5, 39.0, -3.0, 200.0, -200.0, 0.5 / 0.7];
        let mut ys = vec![0.0f32, 0.0, 7.0, 29.0, 4.0, 1.0, -5.0, 0.0];
        for k in 0..50 {
            xs.push((k * 7 % 40) as f32);
            ys.push((k * 11 % 30) as f32);
        }
        let len = (numangle + 2) * stride;
        let want = naive(&xs, &ys, &t, len);
        let mut got = vec![0u32; len];
        vote_points(&xs, &ys, &t, &mut got);
        assert_eq!(got, want);
        let mut portable = vec![0u32; len];
        vote_points_portable(&xs, &ys, &t, &mut portable, 0);
        assert_eq!(portable, want);
        assert_eq!(want.iter().sum::<u32>() as usize, xs.len() * numangle);
    }
}
