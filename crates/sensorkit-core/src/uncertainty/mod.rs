//! Uncertainty on top of geometry: Gaussians, χ² gates, confidence ellipses, the unscented
//! transform and uncertain poses.
//!
//! [`covariance`] holds the checks every estimator uses (finite, symmetric, positive
//! definite), [`Gaussian`] the density and sampling, [`UncertainPose2`] the first-order
//! propagation through ⊕ and ⊖, and [`unscented`] the sigma points shared with the UKF.

pub mod chi2;
pub mod covariance;
mod gaussian;
mod uncertain_pose;
pub mod unscented;

pub use chi2::{chi2_quantile, probability_within_sigma};
pub use gaussian::{correlation_coefficient, ConfidenceEllipse, Gaussian};
pub use uncertain_pose::UncertainPose2;
