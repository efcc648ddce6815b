//! The linear Kalman filter, as the EKF with linear models (their Jacobians are the matrices).
//!
//! ```text
//! x⁻ = F x,  P⁻ = F P Fᵀ + Q;   z = H x + c + w
//! ```
//!
//! # Example: the course's 1D map-based localization
//! The robot at x̂⁻ = 1.75 m (P⁻ = 0.0144 m²) measures the distance to a point at 3.0 m:
//! z = −x + 3.0, so H = −1, with z = 1.1 m and R = 0.000121 m².
//! ```
//! use nalgebra::{Matrix1, Vector1};
//! use sensorkit::filters::{kf_update, UpdateParams};
//! use sensorkit::uncertainty::Gaussian;
//!
//! let prior = Gaussian::new(Vector1::new(1.75), Matrix1::new(0.0144))?;
//! let up = kf_update(&prior, &Vector1::new(1.1), &Matrix1::new(-1.0), &Vector1::new(3.0),
//!                    &Matrix1::new(0.000121), &UpdateParams::default())?;
//! assert!((up.gain[0] + 0.9916672).abs() < 1e-7);        // the slide prints |K|
//! assert_eq!(format!("{:.3}", up.state.mean[0]), "1.899"); // m
//! assert_eq!(format!("{:.6}", up.state.cov[0]), "0.000120"); // m²
//! assert_eq!(format!("{:.3}", up.state.cov[0].sqrt()), "0.011"); // m
//! # Ok::<(), sensorkit::Error>(())
//! ```

use super::model::{MeasurementModel, MotionModel};
use super::update::{checked_noise, linear_prediction, linear_update, Update, UpdateParams};
use nalgebra::{SMatrix, SVector};
use sensorkit_core::error::Result;
use sensorkit_core::uncertainty::Gaussian;

/// The linear motion model `x' = F x + v`, `v ~ N(0, Q)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinearMotion<const N: usize> {
    /// Transition matrix F.
    pub f: SMatrix<f64, N, N>,
    /// Process noise Q.
    pub q: SMatrix<f64, N, N>,
}

impl<const N: usize> MotionModel<N> for LinearMotion<N> {
    type Input = ();
    fn predict(&self, x: &SVector<f64, N>, _: &()) -> SVector<f64, N> {
        self.f * *x
    }
    fn jacobian(&self, _: &SVector<f64, N>, _: &()) -> SMatrix<f64, N, N> {
        self.f
    }
    fn noise(&self, _: &SVector<f64, N>, _: &()) -> SMatrix<f64, N, N> {
        self.q
    }
}

/// The linear measurement model `z = H x + c + w`, `w ~ N(0, R)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinearMeasurement<const N: usize, const M: usize> {
    /// Measurement matrix H.
    pub h: SMatrix<f64, M, N>,
    /// Offset c (zero for the plain `z = H x`).
    pub offset: SVector<f64, M>,
    /// Measurement noise R.
    pub r: SMatrix<f64, M, M>,
}

impl<const N: usize, const M: usize> MeasurementModel<N, M> for LinearMeasurement<N, M> {
    fn predict(&self, x: &SVector<f64, N>) -> SVector<f64, M> {
        self.h * *x + self.offset
    }
    fn jacobian(&self, _: &SVector<f64, N>) -> SMatrix<f64, M, N> {
        self.h
    }
    fn noise(&self) -> SMatrix<f64, M, M> {
        self.r
    }
}

/// The KF prediction `x⁻ = F x`, `P⁻ = F P Fᵀ + Q`; see [`super::ekf_predict`].
#[inline]
pub fn kf_predict<const N: usize>(
    state: &Gaussian<N>,
    f: &SMatrix<f64, N, N>,
    q: &SMatrix<f64, N, N>,
) -> Result<Gaussian<N>> {
    // The EKF's steps with the matrices themselves (no model struct to copy them into).
    let q = checked_noise(q, "process noise Q")?;
    linear_prediction(*f * state.mean, &state.cov, f, &q)
}

/// The KF update with `z = H x + offset + w` (Joseph form); see [`super::ekf_update`].
#[inline]
pub fn kf_update<const N: usize, const M: usize>(
    state: &Gaussian<N>,
    z: &SVector<f64, M>,
    h: &SMatrix<f64, M, N>,
    offset: &SVector<f64, M>,
    r: &SMatrix<f64, M, M>,
    params: &UpdateParams,
) -> Result<Update<N, M>> {
    let r = checked_noise(r, "measurement noise R")?;
    let nu = z - (*h * state.mean + offset);
    linear_update(state, &nu, h, &r, params, |x| *x)
}
