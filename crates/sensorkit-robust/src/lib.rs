//! Robust estimation: a generic RANSAC engine and a generic Hough accumulator.
//!
//! Laser scans, sonar rings, depth images and camera images all hold features buried in
//! outliers. Rather than one RANSAC or Hough per sensor, this module has one engine of each,
//! and the sensors plug into them:
//!
//! - [`Estimator`] is the RANSAC contract: the size of a minimal sample, a fit from it, the
//!   residual of a point, and a least-squares refit. [`LineEstimator`], [`PlaneEstimator`] and
//!   [`CircleEstimator`] implement it. [`ransac`] runs plain RANSAC or MSAC scoring, with
//!   adaptive stopping ([`ransac_trials`]) or the course's consensus threshold, from the seed
//!   in [`RansacParams`]. A minimal sample may give several models (7-point fundamental
//!   matrix, P3P). [`sequential_ransac`] is the one loop that extracts several models (laser
//!   lines and cloud planes run on it, with hooks to accept, refit or reject each model);
//!   [`ransac_sequential`] is its plain use.
//! - [`HoughAccumulator`] is a dense vote grid over two [`HoughAxis`] (one may be a wrapping
//!   angle); a [`VotingRule`] says where an item votes, and [`HoughAccumulator::peaks`] finds
//!   the maxima by non-maximum suppression that wraps around in angle.

// Library code never unwraps data-dependent values (tests, benches and examples may).
#![warn(clippy::unwrap_used)]

mod circle;
mod estimator;
mod hough;
mod line;
mod plane;
mod ransac;
mod sequential;

pub use circle::{fit_circle, Circle2, CircleEstimator};
pub use estimator::threshold32;
pub use estimator::{Estimator, Score};
pub use hough::{HoughAccumulator, HoughAxis, HoughPeak, HoughPeakParams, PointLineVote, VotingRule};
pub use line::{fit_line_tls, LineEstimator, LineMoments};
pub use line::{tls_from_central, CentralTls, TlsLine};
pub use plane::{fit_plane_pca, plane_from_scatter, PlaneEstimator, PlaneFit};
pub use ransac::{ransac, ransac_trials, RansacParams, RansacResult, Scoring, StopReason};
pub use sequential::{ransac_sequential, sequential_ransac, SequentialParams, SequentialRound, SequentialStep};

#[cfg(test)]
mod tests;
