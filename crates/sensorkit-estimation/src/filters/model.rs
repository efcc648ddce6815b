//! The plug points of the filters: motion models (f, F, Q) and measurement models (h, H, R).
//!
//! The hooks (`state_angles`, `measurement_angles`, and the residual, mean and normalize
//! methods built on them) make angle components behave: a residual of two headings goes
//! through [`sensorkit_core::angle::angle_diff`], a mean of headings is circular, and a state after an
//! update has its headings wrapped. Override the methods for other manifolds.

use nalgebra::{SMatrix, SVector};
use sensorkit_core::angle::wrap_angle;
use sensorkit_core::uncertainty::unscented::{residual, weighted_mean};

/// A motion model `x' = f(x, u) + v`, `v ~ N(0, Q)`, over an `N`-dimensional state.
pub trait MotionModel<const N: usize> {
    /// The input (odometry increment, control, time step…).
    type Input;

    /// `f(x, u)`.
    fn predict(&self, x: &SVector<f64, N>, u: &Self::Input) -> SVector<f64, N>;

    /// `F = ∂f/∂x` at `(x, u)` (used by the EKF).
    fn jacobian(&self, x: &SVector<f64, N>, u: &Self::Input) -> SMatrix<f64, N, N>;

    /// The process noise `Q` in state space at `(x, u)` (e.g. `J_u Σ_u J_uᵀ`).
    fn noise(&self, x: &SVector<f64, N>, u: &Self::Input) -> SMatrix<f64, N, N>;

    /// Indices of the state components that are angles (default none).
    fn state_angles(&self) -> &[usize] {
        &[]
    }

    /// `a − b` in state space (angles on the circle).
    fn state_residual(&self, a: &SVector<f64, N>, b: &SVector<f64, N>) -> SVector<f64, N> {
        residual(a, b, self.state_angles())
    }

    /// The weighted mean of states (angles circular), for the UKF.
    fn state_mean(&self, xs: &[SVector<f64, N>], weights: &[f64]) -> SVector<f64, N> {
        weighted_mean(xs, weights, self.state_angles())
    }

    /// Brings a state back to its canonical form (angles wrapped).
    fn normalize_state(&self, x: &SVector<f64, N>) -> SVector<f64, N> {
        wrap_components(x, self.state_angles())
    }
}

/// A measurement model `z = h(x) + w`, `w ~ N(0, R)`, of an `M`-vector from an `N`-state.
pub trait MeasurementModel<const N: usize, const M: usize> {
    /// `h(x)`.
    fn predict(&self, x: &SVector<f64, N>) -> SVector<f64, M>;

    /// `H = ∂h/∂x` at `x` (used by the EKF).
    fn jacobian(&self, x: &SVector<f64, N>) -> SMatrix<f64, M, N>;

    /// The measurement noise `R`.
    fn noise(&self) -> SMatrix<f64, M, M>;

    /// Indices of the measurement components that are angles (default none).
    fn measurement_angles(&self) -> &[usize] {
        &[]
    }

    /// Indices of the state components that are angles (default none).
    fn state_angles(&self) -> &[usize] {
        &[]
    }

    /// The innovation `z − ẑ` (angles on the circle).
    fn residual(&self, z: &SVector<f64, M>, z_hat: &SVector<f64, M>) -> SVector<f64, M> {
        residual(z, z_hat, self.measurement_angles())
    }

    /// The weighted mean of predicted measurements (angles circular), for the UKF.
    fn measurement_mean(&self, zs: &[SVector<f64, M>], weights: &[f64]) -> SVector<f64, M> {
        weighted_mean(zs, weights, self.measurement_angles())
    }

    /// `a − b` in state space (angles on the circle), for the UKF's cross-covariance.
    fn state_residual(&self, a: &SVector<f64, N>, b: &SVector<f64, N>) -> SVector<f64, N> {
        residual(a, b, self.state_angles())
    }

    /// Brings an updated state back to its canonical form (angles wrapped).
    fn normalize_state(&self, x: &SVector<f64, N>) -> SVector<f64, N> {
        wrap_components(x, self.state_angles())
    }
}

/// `x` with the listed components wrapped to (−π, π].
pub fn wrap_components<const N: usize>(x: &SVector<f64, N>, angles: &[usize]) -> SVector<f64, N> {
    let mut y = *x;
    for &k in angles {
        y[k] = wrap_angle(y[k]);
    }
    y
}
