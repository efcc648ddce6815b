//! A small fixed-size Cholesky factorization for the filters' hot path.
//!
//! For the 1–4 dimensional matrices of a filter step, a plain loop is several times faster
//! than the general factorization, and the filters factor S and check Q, R and P every step.

use nalgebra::{SMatrix, SVector};

/// The lower-triangular factor `L` with `L Lᵀ = A`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct SmallCholesky<const N: usize> {
    l: SMatrix<f64, N, N>,
}

impl<const N: usize> SmallCholesky<N> {
    /// Factors a symmetric matrix (only the lower triangle is read); `None` unless it is
    /// finite and positive definite.
    #[inline]
    pub(crate) fn new(a: &SMatrix<f64, N, N>) -> Option<Self> {
        let mut l = SMatrix::<f64, N, N>::zeros();
        for j in 0..N {
            let mut d = a[(j, j)];
            for k in 0..j {
                d -= l[(j, k)] * l[(j, k)];
            }
            // Written so that NaN fails.
            if !(d > 0.0 && d.is_finite()) {
                return None;
            }
            let djj = d.sqrt();
            l[(j, j)] = djj;
            for i in j + 1..N {
                let mut s = a[(i, j)];
                for k in 0..j {
                    s -= l[(i, k)] * l[(j, k)];
                }
                l[(i, j)] = s / djj;
            }
        }
        Some(SmallCholesky { l })
    }

    /// `A⁻¹ B` by forward and back substitution.
    #[inline]
    pub(crate) fn solve<const C: usize>(&self, b: &SMatrix<f64, N, C>) -> SMatrix<f64, N, C> {
        let l = &self.l;
        let mut x = *b;
        for c in 0..C {
            for i in 0..N {
                let mut s = x[(i, c)];
                for k in 0..i {
                    s -= l[(i, k)] * x[(k, c)];
                }
                x[(i, c)] = s / l[(i, i)];
            }
            for i in (0..N).rev() {
                let mut s = x[(i, c)];
                for k in i + 1..N {
                    s -= l[(k, i)] * x[(k, c)];
                }
                x[(i, c)] = s / l[(i, i)];
            }
        }
        x
    }

    /// `vᵀ A⁻¹ v`.
    #[inline]
    pub(crate) fn quadratic_form(&self, v: &SVector<f64, N>) -> f64 {
        v.dot(&self.solve(v))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Matrix3, Vector3};

    #[test]
    fn small_cholesky_solves_and_rejects_indefinite_matrices() {
        let a = Matrix3::new(4.0, 1.0, 0.5, 1.0, 3.0, 0.2, 0.5, 0.2, 2.0);
        let c = SmallCholesky::new(&a).unwrap();
        let b = Vector3::new(1.0, -2.0, 0.5);
        assert!((a * c.solve(&b) - b).norm() < 1e-14);
        assert!((c.quadratic_form(&b) - b.dot(&(a.try_inverse().unwrap() * b))).abs() < 1e-13);
        assert!(SmallCholesky::new(&Matrix3::new(1.0, 2.0, 0.0, 2.0, 1.0, 0.0, 0.0, 0.0, 1.0)).is_none());
        assert!(SmallCholesky::new(&Matrix3::zeros()).is_none());
        let mut nan = a;
        nan[(2, 1)] = f64::NAN;
        assert!(SmallCholesky::new(&nan).is_none());
    }
}
