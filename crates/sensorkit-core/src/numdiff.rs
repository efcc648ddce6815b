//! Numerical Jacobians by central differences, for checking analytic ones.
//!
//! ```text
//! J[:, j] ≈ (f(x + h eⱼ) − f(x − h eⱼ)) / 2h
//! ```
//!
//! Outputs that are angles are differenced with [`crate::angle::angle_diff`], so that a
//! result near ±π does not produce a 2π jump.

use crate::angle::angle_diff;
use nalgebra::{SMatrix, SVector};

/// The central-difference Jacobian of `f` at `x` with step `step`.
///
/// `angle_outputs` lists the output components that are angles.
///
/// ```
/// use sensorkit::numdiff::numerical_jacobian;
/// use nalgebra::Vector2;
/// let j = numerical_jacobian(|v: &Vector2<f64>| Vector2::new(v[0] * v[1], v[0].sin()), &Vector2::new(2.0, 3.0), 1e-5, &[]);
/// assert!((j[(0, 0)] - 3.0).abs() < 1e-8 && (j[(0, 1)] - 2.0).abs() < 1e-8);
/// ```
pub fn numerical_jacobian<const M: usize, const N: usize>(
    f: impl Fn(&SVector<f64, N>) -> SVector<f64, M>,
    x: &SVector<f64, N>,
    step: f64,
    angle_outputs: &[usize],
) -> SMatrix<f64, M, N> {
    let mut j = SMatrix::<f64, M, N>::zeros();
    for col in 0..N {
        let mut xp = *x;
        let mut xm = *x;
        xp[col] += step;
        xm[col] -= step;
        let (fp, fm) = (f(&xp), f(&xm));
        for row in 0..M {
            let d = if angle_outputs.contains(&row) { angle_diff(fp[row], fm[row]) } else { fp[row] - fm[row] };
            j[(row, col)] = d / (2.0 * step);
        }
    }
    j
}

/// True when `analytic` and `numeric` agree element-wise within `abs + rel·|numeric|`.
pub fn jacobians_agree<const M: usize, const N: usize>(
    analytic: &SMatrix<f64, M, N>,
    numeric: &SMatrix<f64, M, N>,
    abs: f64,
    rel: f64,
) -> bool {
    analytic.iter().zip(numeric.iter()).all(|(a, n)| (a - n).abs() <= abs + rel * n.abs())
}
