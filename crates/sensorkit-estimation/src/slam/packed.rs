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
    /// other (`w[k·n .. (k + 1)·n]`): the one pass over P of a batch update.
    ///
    /// Two rows of P at a time (they are adjacent in the buffer) and four vectors at a time, so
    /// that each loaded entry of w serves two rows and each loaded entry of P four vectors.
    pub fn subtract_outer_products(&mut self, w: &[f64], count: usize) {
        let n = self.n;
        debug_assert_eq!(w.len(), count * n);
        let mut i = 0;
        while i + 1 < n {
            let start = row_start(i);
            let (r0, r1) = self.data[start..start + 2 * i + 3].split_at_mut(i + 1);
            let (r1, r1_last) = r1.split_at_mut(i + 1);
            let mut k = 0;
            while k + 4 <= count {
                let v = |t: usize| &w[(k + t) * n..(k + t) * n + i + 1];
                let (w0, w1, w2, w3) = (v(0), v(1), v(2), v(3));
                let a = |t: usize| w[(k + t) * n + i];
                let b = |t: usize| w[(k + t) * n + i + 1];
                let (a0, a1, a2, a3) = (a(0), a(1), a(2), a(3));
                let (b0, b1, b2, b3) = (b(0), b(1), b(2), b(3));
                for (((((p, q), &x0), &x1), &x2), &x3) in
                    r0.iter_mut().zip(r1.iter_mut()).zip(w0).zip(w1).zip(w2).zip(w3)
                {
                    *p -= a0 * x0 + a1 * x1 + a2 * x2 + a3 * x3;
                    *q -= b0 * x0 + b1 * x1 + b2 * x2 + b3 * x3;
                }
                r1_last[0] -= b0 * b0 + b1 * b1 + b2 * b2 + b3 * b3;
                k += 4;
            }
            while k < count {
                let wk = &w[k * n..k * n + i + 1];
                let (a, b) = (w[k * n + i], w[k * n + i + 1]);
                for ((p, q), &x) in r0.iter_mut().zip(r1.iter_mut()).zip(wk) {
                    *p -= a * x;
                    *q -= b * x;
                }
                r1_last[0] -= b * b;
                k += 1;
            }
            i += 2;
        }
        if i < n {
            let row = &mut self.data[row_start(i)..row_start(i) + i + 1];
            for k in 0..count {
                let wk = &w[k * n..k * n + i + 1];
                let a = wk[i];
                for (p, &b) in row.iter_mut().zip(wk) {
                    *p -= a * b;
                }
            }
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
    fn subtracting_outer_products_matches_the_dense_product() {
        for count in [1, 3, 4, 7] {
            let n = 9;
            let mut p = sample(n);
            let dense = p.to_dense();
            let w: Vec<f64> = (0..count * n).map(|k| ((k * 37 % 11) as f64 - 5.0) * 0.1).collect();
            let wm = nalgebra::DMatrix::from_column_slice(n, count, &w);
            let expected = dense - &wm * wm.transpose();
            p.subtract_outer_products(&w, count);
            assert!((p.to_dense() - expected).abs().max() < 1e-12);
        }
    }
}
