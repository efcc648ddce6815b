//! sensorkit-sensors: sensor models and the feature extractors that turn raw readings into
//! features an estimator can use.
//!
//! - [`odometry`]: wheel encoders, Ackermann and synchro drive to pose increments with
//!   covariance, their error models, dead reckoning, and the one motion front-end
//!   ([`odometry::MotionFrontEnd`]) that every command and estimator uses.
//! - [`laser`]: the scan model, presets, line extraction (five methods, one result type) and
//!   corners.
//! - [`cloud`]: point clouds, depth images, the Kinect noise model and plane extraction.
//!
//! They build on `sensorkit-core` and the engines of `sensorkit-robust`, and know nothing of
//! estimators, the simulator or files.

// Library code never unwraps data-dependent values (tests, benches and examples may).
#![warn(clippy::unwrap_used)]

pub mod cloud;
pub mod laser;
pub mod odometry;
