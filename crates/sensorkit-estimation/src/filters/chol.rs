//! A small fixed-size Cholesky factorization for the filters' hot path.
//!
//! For the 1–4 dimensional matrices of a filter step, a plain loop is several times faster
//! than the general factorization, and the filters factor S and check Q, R and P every step.
//! It is the square-root-free form `A = L D Lᵀ` (L unit lower triangular, D diagonal): `A` is
//! positive definite exactly when every pivot `dⱼ > 0`, the pivots are the squares of the
//! diagonal of the usual Cholesky factor `L D^½`, and the factorization needs one division per
//! column and no square root.

use nalgebra::{SMatrix, SVector};

/// The factors of `A = L D Lᵀ`: `L` unit lower triangular (its diagonal is not stored and reads
/// as anything) and the reciprocals of the pivots `1/dⱼ`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct SmallCholesky<const N: usize> {
    l: SMatrix<f64, N, N>,
    d_inv: SVector<f64, N>,
}

impl<const N: usize> SmallCholesky<N> {
    /// Factors a symmetric matrix (only the lower triangle is read); `None` unless it is
    /// finite and positive definite.
    #[inline]
    pub(crate) fn new(a: &SMatrix<f64, N, N>) -> Option<Self> {
        // Column j of `w` holds L[i][j]·dⱼ for i > j (the unscaled column), of `l` holds L[i][j].
        let mut l = SMatrix::<f64, N, N>::zeros();
        let mut w = SMatrix::<f64, N, N>::zeros();
        let mut d_inv = SVector::<f64, N>::zeros();
        for j in 0..N {
            let mut d = a[(j, j)];
            for k in 0..j {
                d -= l[(j, k)] * w[(j, k)];
            }
            // Written so that NaN fails. Every entry below the diagonal feeds a later pivot, so a
            // non-finite entry (or an overflow) makes that pivot NaN or −∞ and fails there.
            if !(d > 0.0 && d.is_finite()) {
                return None;
            }
            let r = 1.0 / d;
            d_inv[j] = r;
            for i in j + 1..N {
                let mut s = a[(i, j)];
                for k in 0..j {
                    s -= l[(i, k)] * w[(j, k)];
                }
                w[(i, j)] = s;
                l[(i, j)] = s * r;
            }
        }
        Some(SmallCholesky { l, d_inv })
    }

    /// `L⁻¹ B` (forward substitution with the unit diagonal).
    #[inline]
    fn forward<const C: usize>(&self, b: &SMatrix<f64, N, C>) -> SMatrix<f64, N, C> {
        let l = &self.l;
        let mut x = *b;
        for c in 0..C {
            for i in 0..N {
                let mut s = x[(i, c)];
                for k in 0..i {
                    s -= l[(i, k)] * x[(k, c)];
                }
                x[(i, c)] = s;
            }
        }
        x
    }

    /// `A⁻¹ B = L⁻ᵀ D⁻¹ L⁻¹ B` by forward and back substitution.
    #[inline]
    pub(crate) fn solve<const C: usize>(&self, b: &SMatrix<f64, N, C>) -> SMatrix<f64, N, C> {
        let l = &self.l;
        let mut x = self.forward(b);
        for c in 0..C {
            for i in (0..N).rev() {
                let mut s = x[(i, c)] * self.d_inv[i];
                for k in i + 1..N {
                    s -= l[(k, i)] * x[(k, c)];
                }
                x[(i, c)] = s;
            }
        }
        x
    }

    /// `vᵀ A⁻¹ v = Σ yⱼ² / dⱼ` with `y = L⁻¹ v`.
    #[inline]
    pub(crate) fn quadratic_form(&self, v: &SVector<f64, N>) -> f64 {
        let y = self.forward(v);
        (0..N).map(|j| y[j] * y[j] * self.d_inv[j]).sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Matrix3, Matrix4, Vector3};

    #[test]
    fn small_cholesky_solves_and_rejects_indefinite_matrices() {
        let a = Matrix3::new(4.0, 1.0, 0.5, 1.0, 3.0, 0.2, 0.5, 0.2, 2.0);
        let c = SmallCholesky::new(&a).unwrap();
        let b = Vector3::new(1.0, -2.0, 0.5);
        assert!((a * c.solve(&b) - b).norm() < 1e-14);
        assert!((c.quadratic_form(&b) - b.dot(&(a.try_inverse().unwrap() * b))).abs() < 1e-13);
        // The pivots are the squared diagonal of nalgebra's Cholesky factor.
        let g = a.cholesky().unwrap().l();
        for j in 0..3 {
            assert!((1.0 / c.d_inv[j] - g[(j, j)].powi(2)).abs() < 1e-13);
        }
        assert!(SmallCholesky::new(&Matrix3::new(1.0, 2.0, 0.0, 2.0, 1.0, 0.0, 0.0, 0.0, 1.0)).is_none());
        assert!(SmallCholesky::new(&Matrix3::zeros()).is_none());
        // Positive semidefinite but singular: rejected.
        assert!(SmallCholesky::new(&Matrix3::new(1.0, 1.0, 0.0, 1.0, 1.0, 0.0, 0.0, 0.0, 1.0)).is_none());
        let mut nan = a;
        nan[(2, 1)] = f64::NAN;
        assert!(SmallCholesky::new(&nan).is_none());
        let mut inf = Matrix4::<f64>::identity();
        inf[(3, 0)] = f64::INFINITY;
        assert!(SmallCholesky::new(&inf).is_none());
    }
}
