//! sensorkit: sensor models with their uncertainty, feature extraction, localization and SLAM
//! for mobile robots.
//!
//! The crate is organised by domain, and dependencies point one way (see `ARCHITECTURE.md`):
//! `geometry` ← `uncertainty` ← estimators, and `geometry` ← robust estimation ← sensors.
//!
//! Conventions: SI units and radians, right-handed frames (x forward, y left, z up), angles
//! wrapped to (−π, π] by [`angle::wrap_angle`], transforms named `a_from_b`. Pose Jacobians use
//! the Euclidean (x, y, θ) convention of Smith, Self and Cheeseman (not the Lie-algebra one).
//!
//! # Quick start
//! ```
//! use sensorkit::geometry::Pose2;
//! use sensorkit::uncertainty::UncertainPose2;
//! use nalgebra::Matrix3;
//!
//! // The robot at (1, 0) facing +y, then a 1 m move forward.
//! let world_from_robot = UncertainPose2::new(
//!     Pose2::new(1.0, 0.0, std::f64::consts::FRAC_PI_2),
//!     Matrix3::from_diagonal(&nalgebra::Vector3::new(0.01, 0.01, 0.001)),
//! )?;
//! let step = UncertainPose2::new(Pose2::new(1.0, 0.0, 0.0), Matrix3::identity() * 1e-4)?;
//! let next = world_from_robot.compose(&step)?;
//! assert!((next.mean.y - 1.0).abs() < 1e-12);
//! // The heading uncertainty becomes lateral uncertainty in x.
//! assert!(next.cov[(0, 0)] > world_from_robot.cov[(0, 0)]);
//! # Ok::<(), sensorkit::Error>(())
//! ```

// Library code never unwraps data-dependent values (tests, benches and examples may).
#![warn(clippy::unwrap_used)]

pub mod angle;
pub mod cloud;
pub mod error;
pub mod eval;
pub mod filters;
pub mod geometry;
pub mod laser;
pub mod localization;
pub mod log;
pub mod numdiff;
pub mod odometry;
pub mod plot;
pub mod report;
pub mod robust;
pub mod sim;
pub mod sonar;
pub mod testdata;
pub mod trajectory;
pub mod uncertainty;
pub mod vision;

#[cfg(feature = "io")]
pub mod io;

pub use error::{Error, Result};

#[doc = include_str!("../../../README.md")]
#[cfg(doctest)]
pub struct ReadmeDoctests;
