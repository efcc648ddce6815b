//! Fixed-size matrix products for the filters' hot path.
//!
//! nalgebra's products by reference are not inlined at the sizes of a filter step (1–6), and
//! its products of owned matrices need explicit copies at every call; these always-inlined
//! wrappers take references and multiply copies, which the compiler keeps in registers.
//! (Hand-written loops were measured too: the same time, about 10% more instructions.)

use nalgebra::SMatrix;

/// `A B`.
#[inline(always)]
pub(crate) fn mul<const R: usize, const K: usize, const C: usize>(
    a: &SMatrix<f64, R, K>,
    b: &SMatrix<f64, K, C>,
) -> SMatrix<f64, R, C> {
    *a * *b
}

/// `A Bᵀ`.
#[inline(always)]
pub(crate) fn mul_t<const R: usize, const K: usize, const C: usize>(
    a: &SMatrix<f64, R, K>,
    b: &SMatrix<f64, C, K>,
) -> SMatrix<f64, R, C> {
    *a * b.transpose()
}
