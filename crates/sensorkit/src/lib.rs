//! sensorkit: sensor models with their uncertainty, feature extraction, localization and SLAM
//! for mobile robots.
//!
//! This crate is the facade: it re-exports the workspace's layers under one name, so that users
//! write `sensorkit::geometry::Pose2` whichever crate holds it. The layers (see
//! `ARCHITECTURE.md`), each a crate whose `Cargo.toml` allows only the arrows below:
//!
//! ```text
//! core ← robust ← sensors ← estimation
//!          ↖ vision        sim ← report        io (readers and writers)
//! ```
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

pub use sensorkit_core::{
    angle, camera, error, geometry, log, map, numdiff, observation, testdata, trajectory, uncertainty,
};
pub use sensorkit_core::{Error, Result};
pub use sensorkit_estimation::{eval, filters, localization, slam};
pub use sensorkit_report::{plot, report};
/// Robust estimation: the generic RANSAC engine and Hough accumulator (`sensorkit-robust`).
pub use sensorkit_robust as robust;
pub use sensorkit_sensors::{cloud, laser, odometry};
/// The seeded simulator (`sensorkit-sim`).
pub use sensorkit_sim as sim;
/// Sonar: the cone model, rings, Hough voting and imaging sonar (`sensorkit-sonar`).
pub use sensorkit_sonar as sonar;
/// Vision: images, cameras, edges, lines, keypoints and stereo (`sensorkit-vision`).
pub use sensorkit_vision as vision;

/// Readers and writers (`sensorkit-io`, feature `io`).
#[cfg(feature = "io")]
pub use sensorkit_io as io;

// The main job (`sensorkit run`), feature `io`; documented in its own module docs.
#[cfg(feature = "io")]
pub mod run;

#[doc = include_str!("../../../README.md")]
#[cfg(doctest)]
pub struct ReadmeDoctests;
