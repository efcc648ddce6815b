//! Kalman filters that are numerically safe and checkable: linear KF, EKF and UKF.
//!
//! The course fuses odometry (prediction) with measurements of a known map (update). This
//! module holds the filter algebra, independent of what the state means:
//!
//! - [`model`]: the two plug points, [`MotionModel`] (f, F, Q) and [`MeasurementModel`]
//!   (h, H, R), with hooks for residuals, averaging and normalization so that angles are
//!   differenced and averaged on the circle.
//! - [`kf`], [`ekf`], [`ukf`]: predict and update as free functions over a [`Gaussian`] state.
//! - [`update`]: what every update returns ([`Update`]: ν, S, NIS, gate decision) and the
//!   covariance forms (Joseph form, short form) behind it.
//! - [`consistency`]: NEES, NIS, ANEES bands, time-averaged NIS and innovation whiteness, so
//!   that users can check their own filters; [`consistency_summary`]: one run's NEES or NIS
//!   as mean, median, fraction inside the band and a verdict, with rank-deficient covariances
//!   taken on their supported subspace.
//!
//! Every update path validates R, checks S by Cholesky, uses the Joseph form (or its
//! general-gain expansion for the UKF), symmetrizes P and checks it; a failure is an
//! [`sensorkit_core::Error`], never a panic and never a NaN state.
//!
//! [`Gaussian`]: sensorkit_core::uncertainty::Gaussian

mod chol;
pub mod consistency;
pub mod consistency_summary;
pub mod ekf;
pub mod kf;
pub mod model;
mod small;
pub mod ukf;
pub mod update;

pub use ekf::{ekf_predict, ekf_update};
pub use kf::{kf_predict, kf_update, LinearMeasurement, LinearMotion};
pub use model::{MeasurementModel, MotionModel};
pub use ukf::{ukf_predict, ukf_update};
pub use update::{joseph_covariance, short_form_covariance, Update, UpdateParams};

#[cfg(test)]
mod tests;
