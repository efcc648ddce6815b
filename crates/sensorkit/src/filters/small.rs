//! Fixed-size matrix products for the filters' hot path, written as plain loops.
//!
//! nalgebra's products are correct but, at the sizes of a filter step (1–6), are often not
//! inlined; these loops are fully unrolled and vectorized by the compiler inside the step,
//! which keeps the intermediate matrices in registers.

use nalgebra::SMatrix;

/// `A B`.
#[inline(always)]
pub(crate) fn mul<const R: usize, const K: usize, const C: usize>(
    a: &SMatrix<f64, R, K>,
    b: &SMatrix<f64, K, C>,
) -> SMatrix<f64, R, C> {
    let mut c = SMatrix::<f64, R, C>::zeros();
    for j in 0..C {
        for k in 0..K {
            let bkj = b[(k, j)];
            for i in 0..R {
                c[(i, j)] += a[(i, k)] * bkj;
            }
        }
    }
    c
}

/// `A Bᵀ`.
#[inline(always)]
pub(crate) fn mul_t<const R: usize, const K: usize, const C: usize>(
    a: &SMatrix<f64, R, K>,
    b: &SMatrix<f64, C, K>,
) -> SMatrix<f64, R, C> {
    let mut c = SMatrix::<f64, R, C>::zeros();
    for j in 0..C {
        for k in 0..K {
            let bjk = b[(j, k)];
            for i in 0..R {
                c[(i, j)] += a[(i, k)] * bjk;
            }
        }
    }
    c
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Matrix2x4, Matrix4, Matrix4x2};

    #[test]
    fn products_match_nalgebra() {
        let a = Matrix4::from_fn(|i, j| (i as f64 + 1.0) * 0.3 - j as f64 * 0.7 + (i * j) as f64);
        let b = Matrix4x2::from_fn(|i, j| i as f64 - 2.0 * j as f64 + 0.25);
        let h = Matrix2x4::from_fn(|i, j| 1.5 * i as f64 - j as f64);
        assert_eq!(mul(&a, &b), a * b);
        assert_eq!(mul_t(&a, &h), a * h.transpose());
        assert_eq!(mul_t(&b, &b), b * b.transpose());
    }
}
