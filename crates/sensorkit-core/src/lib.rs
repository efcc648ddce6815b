//! sensorkit-core: the foundation every other sensorkit crate builds on.
//!
//! Angles and their one wrap, the one error type, numerical Jacobians for checking analytic
//! ones, rigid geometry with Jacobians ([`geometry::Pose2`] ⊕ and ⊖ in the Euclidean
//! (x, y, θ) convention of Smith, Self and Cheeseman), Gaussians and χ² ([`uncertainty`]), the
//! in-memory sensor log ([`log::Record`]), trajectories, landmark maps, and the helper that
//! finds the shared real data sets for tests. It depends on no I/O crate.
//!
//! Most users reach these through the `sensorkit` facade (`sensorkit::geometry::Pose2`).

// Library code never unwraps data-dependent values (tests, benches and examples may).
#![warn(clippy::unwrap_used)]

pub mod angle;
pub mod camera;
pub mod error;
pub mod geometry;
pub mod log;
pub mod map;
pub mod numdiff;
pub mod observation;
pub mod scan;
pub mod testdata;
pub mod trajectory;
pub mod uncertainty;

pub use error::{Error, Result};
