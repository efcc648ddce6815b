//! sensorkit-estimation: filters, consistency checks, map-based localization and trajectory
//! metrics.
//!
//! - [`filters`]: KF, EKF and UKF over fixed-size states, with Joseph-form updates, χ² gates
//!   and NEES/NIS tooling.
//! - [`localization`]: the robot pose against a known map, from the motion front-end and
//!   observations of any sensor (`sensorkit_core::observation::Observation`).
//! - [`slam`]: EKF-SLAM with point and line landmarks, ICNN and JCBB association, map
//!   management, mapping with known poses.
//! - [`eval`]: ATE and RPE as `evo` computes them.
//!
//! Sensors reach the estimators only through observations, never through a feature extractor
//! they call themselves.

// Library code never unwraps data-dependent values (tests, benches and examples may).
#![warn(clippy::unwrap_used)]

pub mod eval;
pub mod filters;
pub mod localization;
pub mod slam;
