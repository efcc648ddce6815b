//! A symmetric matrix stored as its packed lower triangle, row by row, in one growable buffer.
//!
//! ```text
//! index(i, j) = i (i + 1) / 2 + j      for j ≤ i      (row i holds P[i][0..=i], contiguous)
//! ```
//!
//! Why this layout for EKF-SLAM:
//! - symmetry is structural: an update writes one triangle, so `P` cannot drift asymmetric;
//! - the rank-k update `P ← P − W Wᵀ` of a batch of observations touches `n²/2` numbers, half
//!   the memory traffic and half the multiply-adds of a full square matrix;
//! - a new landmark appends rows at the end of the buffer: nothing moves, and the buffer's
//!   reserved capacity makes growth amortized (no reallocation at every landmark);
//! - the robot block and the robot–landmark cross-covariances are the first three entries of
//!   every row, so a prediction touches `3n` contiguous-ish numbers.

/// A symmetric `n × n` matrix as its packed lower triangle.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PackedSymmetric {
    n: usize,
    data: Vec<f64>,
}

/// The offset of row `i` in the packed buffer.
#[inline(always)]
pub(crate) fn row_start(i: usize) -> usize {
    i * (i + 1) / 2
}

/// The number of stored entries of an `n × n` symmetric matrix.
#[inline(always)]
fn packed_len(n: usize) -> usize {
    n * (n + 1) / 2
}

impl PackedSymmetric {
    /// The `n × n` zero matrix, with room for `capacity` rows and columns before reallocating.
    pub fn zeros(n: usize, capacity: usize) -> Self {
        let mut data = Vec::with_capacity(packed_len(capacity.max(n)));
        data.resize(packed_len(n), 0.0);
        PackedSymmetric { n, data }
    }

    /// The dimension n.
    #[inline]
    pub fn dim(&self) -> usize {
        self.n
    }

    /// Rows that fit before the buffer reallocates.
    pub fn capacity(&self) -> usize {
        // Largest c with c (c + 1) / 2 ≤ capacity of the buffer.
        let cap = self.data.capacity();
        let mut c = ((2.0 * cap as f64).sqrt()) as usize;
        while packed_len(c + 1) <= cap {
            c += 1;
        }
        while c > 0 && packed_len(c) > cap {
            c -= 1;
        }
        c
    }

    /// Reserves room for `additional` more rows (amortized: at least doubling the capacity).
    pub fn reserve(&mut self, additional: usize) {
        let want = self.n + additional;
        if want > self.capacity() {
            let target = want.max(2 * self.capacity()).max(8);
            self.data.reserve_exact(packed_len(target) - self.data.len());
        }
    }

    /// `P[i][j]` for any i, j.
    #[inline(always)]
    pub fn get(&self, i: usize, j: usize) -> f64 {
        if j <= i {
            self.data[row_start(i) + j]
        } else {
            self.data[row_start(j) + i]
        }
    }

    /// Sets `P[i][j]` and `P[j][i]`.
    #[inline(always)]
    pub fn set(&mut self, i: usize, j: usize, v: f64) {
        if j <= i {
            self.data[row_start(i) + j] = v;
        } else {
            self.data[row_start(j) + i] = v;
        }
    }

    /// Row `i` up to and including the diagonal: `P[i][0..=i]`.
    #[inline(always)]
    pub fn lower_row(&self, i: usize) -> &[f64] {
        &self.data[row_start(i)..row_start(i) + i + 1]
    }

    /// Mutable `P[i][0..=i]`.
    #[inline(always)]
    pub fn lower_row_mut(&mut self, i: usize) -> &mut [f64] {
        &mut self.data[row_start(i)..row_start(i) + i + 1]
    }

    /// The whole packed buffer (rows of the lower triangle one after the other).
    pub fn packed(&self) -> &[f64] {
        &self.data
    }

    /// Appends `k` rows and columns, filled by `value(i, j)` for the new rows `i ≥ n` and
    /// `j ≤ i`. Amortized: grows the buffer through [`PackedSymmetric::reserve`].
    pub fn grow(&mut self, k: usize, mut value: impl FnMut(usize, usize) -> f64) {
        self.reserve(k);
        for i in self.n..self.n + k {
            for j in 0..=i {
                self.data.push(value(i, j));
            }
        }
        self.n += k;
    }

    /// Removes the rows and columns whose indices are listed in `remove` (sorted or not).
    /// O(n²), in place.
    pub fn remove(&mut self, remove: &[usize]) {
        let mut keep = vec![true; self.n];
        for &r in remove {
            if r < self.n {
                keep[r] = false;
            }
        }
        let kept: Vec<usize> = (0..self.n).filter(|&i| keep[i]).collect();
        let mut w = 0;
        for &i in &kept {
            let start = row_start(i);
            for &j in kept.iter().take_while(|&&j| j <= i) {
                self.data[w] = self.data[start + j];
                w += 1;
            }
        }
        self.data.truncate(w);
        self.n = kept.len();
    }

    /// The dense square matrix (for tests, exports and small problems).
    pub fn to_dense(&self) -> nalgebra::DMatrix<f64> {
        nalgebra::DMatrix::from_fn(self.n, self.n, |i, j| self.get(i, j))
    }

    /// `P ← P − Σₖ wₖ wₖᵀ` over the lower triangle, with `w` holding the k vectors one after the
    /// other (`w[k·n .. (k + 1)·n]`): the one pass over P of a batch update (a symmetric
    /// rank-k update, SYRK).
    ///
    /// ```text
    /// P[i][j] −= Σₐ w[a][i] w[a][j]        for j ≤ i
    /// ```
    ///
    /// Blocked for registers and memory: the indices are cut into blocks of 4, and `w` is first
    /// repacked so that a block's k × 4 entries are contiguous (`panel[b][a][t] = w[a][4b + t]`).
    /// Each 4 × 4 tile of P then takes its 16 sums over a in 16 independent accumulators (two
    /// loads of w per 16 multiply-adds, a loop that LLVM vectorizes), and is read and written
    /// exactly once: P streams through memory a single time per batch. The tiles on the
    /// diagonal and the last `n mod 4` rows take the same sums one entry at a time.
    ///
    /// # Panics
    /// When `w.len() != count · n` (a caller bug).
    pub fn subtract_outer_products(&mut self, w: &[f64], count: usize) {
        #[cfg(target_arch = "x86_64")]
        if let Some(v3) = pulp::x86::V3::try_new() {
            return v3.vectorize(|| self.subtract_outer_products_with(w, count, Kernel::Avx(v3)));
        }
        self.subtract_outer_products_with(w, count, Kernel::Portable);
    }

    /// [`PackedSymmetric::subtract_outer_products`] with the off-diagonal tiles of `kernel`
    /// (the portable one, or AVX on x86-64: same sums in the same order, the same bits).
    /// Inlined, so that inside `vectorize` the whole pass is compiled for AVX and the
    /// intrinsics' wrappers inline.
    #[inline(always)]
    fn subtract_outer_products_with(&mut self, w: &[f64], count: usize, kernel: Kernel) {
        let n = self.n;
        assert_eq!(w.len(), count * n, "w must hold count vectors of length n");
        if count == 0 {
            return;
        }
        let blocks = n / B;
        let stride = count * B;
        let mut panel = vec![0.0; blocks * stride];
        for (b, dst) in panel.chunks_exact_mut(stride).enumerate() {
            for (a, d) in dst.chunks_exact_mut(B).enumerate() {
                d.copy_from_slice(&w[a * n + b * B..a * n + b * B + B]);
            }
        }
        // One entry's sum over the vectors (diagonal tiles and the remainder rows).
        let dot = |i: usize, j: usize| -> f64 { (0..count).map(|a| w[a * n + i] * w[a * n + j]).sum() };
        for (ib, pi) in panel.chunks_exact(stride).enumerate() {
            let i0 = ib * B;
            let tile_rows = &mut self.data[row_start(i0)..row_start(i0 + B)];
            let (r0, rest) = tile_rows.split_at_mut(i0 + 1);
            let (r1, rest) = rest.split_at_mut(i0 + 2);
            let (r2, r3) = rest.split_at_mut(i0 + 3);
            let mut rows = [r0, r1, r2, r3];
            let mut jb = 0;
            // Two tiles side by side share the loads of the rows' vectors.
            while jb + 2 <= ib {
                let (pj0, pj1) = (&panel[jb * stride..(jb + 1) * stride], &panel[(jb + 1) * stride..(jb + 2) * stride]);
                let (a0, a1) = match kernel {
                    Kernel::Portable => (tile(pi, pj0), tile(pi, pj1)),
                    #[cfg(target_arch = "x86_64")]
                    Kernel::Avx(v3) => tile_pair_avx(v3, pi, pj0, pj1),
                };
                subtract_tile(&mut rows, jb * B, &a0);
                subtract_tile(&mut rows, (jb + 1) * B, &a1);
                jb += 2;
            }
            if jb < ib {
                let a0 = tile(pi, &panel[jb * stride..(jb + 1) * stride]);
                subtract_tile(&mut rows, jb * B, &a0);
            }
            for (r, row) in rows.iter_mut().enumerate() {
                for (j, p) in row[i0..].iter_mut().enumerate() {
                    *p -= dot(i0 + r, i0 + j);
                }
            }
        }
        for i in blocks * B..n {
            let row = &mut self.data[row_start(i)..row_start(i) + i + 1];
            for (j, p) in row.iter_mut().enumerate() {
                *p -= dot(i, j);
            }
        }
    }
}

/// The tile width of [`PackedSymmetric::subtract_outer_products`].
const B: usize = 4;

/// Which code takes the off-diagonal tiles.
#[derive(Clone, Copy)]
enum Kernel {
    /// Plain Rust (LLVM vectorizes it for the default target, SSE2 on x86-64).
    Portable,
    /// 256-bit AVX lanes (run-time detected): separate multiplies and adds, no FMA, so that the
    /// sums are those of the portable kernel bit for bit.
    #[cfg(target_arch = "x86_64")]
    Avx(pulp::x86::V3),
}

/// The 16 sums `Σₐ panel_i[a][r] panel_j[a][t]` of one 4 × 4 tile, a in order.
#[inline(always)]
fn tile(pi: &[f64], pj: &[f64]) -> [[f64; B]; B] {
    let mut acc = [[0.0f64; B]; B];
    for (ci, cj) in pi.chunks_exact(B).zip(pj.chunks_exact(B)) {
        for (acc_r, &wi) in acc.iter_mut().zip(ci) {
            for (s, &wj) in acc_r.iter_mut().zip(cj) {
                *s += wi * wj;
            }
        }
    }
    acc
}

/// Two tiles of the same rows (`tile(pi, pj0)`, `tile(pi, pj1)`) in AVX registers: per vector
/// a, four broadcasts of row entries and two loads give 8 multiplies and 8 adds, each lane
/// summing over a in the order of [`tile`].
#[cfg(target_arch = "x86_64")]
#[inline(always)]
fn tile_pair_avx(v3: pulp::x86::V3, pi: &[f64], pj0: &[f64], pj1: &[f64]) -> ([[f64; B]; B], [[f64; B]; B]) {
    use core::arch::x86_64::__m256d;
    let avx = v3.avx;
    let zero = avx._mm256_setzero_pd();
    let (mut acc0, mut acc1) = ([zero; B], [zero; B]);
    let (ci, _) = pulp::as_arrays::<B, f64>(pi);
    let (cj0, _) = pulp::as_arrays::<B, f64>(pj0);
    let (cj1, _) = pulp::as_arrays::<B, f64>(pj1);
    for ((wi, wj0), wj1) in ci.iter().zip(cj0).zip(cj1) {
        let (b0, b1): (__m256d, __m256d) = (pulp::cast(*wj0), pulp::cast(*wj1));
        for r in 0..B {
            let a = avx._mm256_set1_pd(wi[r]);
            acc0[r] = avx._mm256_add_pd(acc0[r], avx._mm256_mul_pd(a, b0));
            acc1[r] = avx._mm256_add_pd(acc1[r], avx._mm256_mul_pd(a, b1));
        }
    }
    (acc0.map(pulp::cast), acc1.map(pulp::cast))
}

/// `P[i0 + r][j0 + t] −= acc[r][t]` over the rows of a tile.
#[inline(always)]
fn subtract_tile(rows: &mut [&mut [f64]; B], j0: usize, acc: &[[f64; B]; B]) {
    for (row, acc_r) in rows.iter_mut().zip(acc) {
        for (p, s) in row[j0..j0 + B].iter_mut().zip(acc_r) {
            *p -= s;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(n: usize) -> PackedSymmetric {
        let mut p = PackedSymmetric::zeros(0, 2);
        p.grow(n, |i, j| if i == j { 10.0 + i as f64 } else { 0.1 * (i + 2 * j) as f64 });
        p
    }

    #[test]
    fn entries_read_the_same_from_either_triangle() {
        let mut p = sample(5);
        assert_eq!(p.get(3, 1), p.get(1, 3));
        p.set(1, 4, 7.5);
        assert_eq!(p.get(4, 1), 7.5);
        assert_eq!(p.lower_row(4)[1], 7.5);
        assert_eq!(p.dim(), 5);
        let d = p.to_dense();
        assert_eq!(d, d.transpose());
    }

    #[test]
    fn growing_within_capacity_does_not_move_the_buffer() {
        let mut p = PackedSymmetric::zeros(3, 3);
        p.reserve(40);
        let cap = p.capacity();
        assert!(cap >= 43, "{cap}");
        let before = p.packed().as_ptr();
        for _ in 0..20 {
            p.grow(2, |i, j| (i * 100 + j) as f64);
        }
        assert_eq!(p.dim(), 43);
        assert_eq!(p.packed().as_ptr(), before);
        assert_eq!(p.get(42, 7), 4207.0);
    }

    #[test]
    fn removing_rows_keeps_the_other_entries() {
        let p0 = sample(6);
        let mut p = p0.clone();
        p.remove(&[4, 1]);
        let kept = [0, 2, 3, 5];
        assert_eq!(p.dim(), 4);
        for (a, &i) in kept.iter().enumerate() {
            for (b, &j) in kept.iter().enumerate() {
                assert_eq!(p.get(a, b), p0.get(i, j));
            }
        }
    }

    #[test]
    fn the_portable_and_the_dispatched_kernels_give_the_same_bits() {
        for n in [4, 9, 23, 41, 130] {
            for count in [1, 7, 20] {
                let w: Vec<f64> = (0..count * n).map(|k| ((k * 7919 % 1013) as f64 - 506.0) * 1.37e-3).collect();
                let (mut a, mut b) = (sample(n), sample(n));
                a.subtract_outer_products(&w, count);
                b.subtract_outer_products_with(&w, count, Kernel::Portable);
                assert!(a.packed().iter().zip(b.packed()).all(|(x, y)| x.to_bits() == y.to_bits()), "n {n}");
            }
        }
    }

    #[test]
    fn subtracting_outer_products_matches_the_dense_product() {
        // Sizes below, at and between the 4 × 4 tiles (diagonal tiles, remainder rows), and
        // batches of 0 to 20 vectors.
        for n in [1, 2, 3, 4, 5, 8, 9, 23, 41] {
            for count in [0, 1, 3, 4, 7, 20] {
                let mut p = sample(n);
                let dense = p.to_dense();
                let w: Vec<f64> = (0..count * n).map(|k| ((k * 37 % 11) as f64 - 5.0) * 0.1).collect();
                let wm = nalgebra::DMatrix::from_column_slice(n, count, &w);
                let expected = dense - &wm * wm.transpose();
                p.subtract_outer_products(&w, count);
                // Entries are O(10) and sums of ≤ 20 products: a few ulps of 10.
                assert!((p.to_dense() - expected).abs().max() < 1e-12, "n {n}, count {count}");
            }
        }
    }
}
