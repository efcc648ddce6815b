//! Sonar: the Polaroid cone model, sonar rings, and Hough voting for corners and walls.
//!
//! A single ultrasonic return says only that something lies somewhere on an arc as wide as the
//! beam (about 25°). The answer of the course is redundancy: move, and let every return vote
//! for every corner (a point on its arc) or wall (a line tangent to its arc) that could have
//! caused it, over many robot positions and sensors; the maxima of the votes are the features,
//! and the returns that voted for a maximum are its local data association.
//!
//! - [`SonarParams`] and [`SonarModel`]: beam width, range limits, noise, and the specular
//!   reflection rule that decides which reflector answers (used by
//!   [`crate::SonarSensor`] to simulate rings).
//! - [`SonarRing`]: mounting poses, with the Pioneer 16-sonar and a 24-sonar preset.
//! - [`PointArcVote`] and [`LineArcVote`]: the voting rules of one return on the generic
//!   [`HoughAccumulator`](sensorkit_robust::HoughAccumulator).
//! - [`vote_window`]: a local map from a window of robot positions (features strongest first,
//!   with their votes, distinct positions, covariance and supporting returns);
//!   [`sonar_log`] and [`vote_windows`] do it for the `sonar` records of a log.
//! - [`simulate_scan`] and [`scan_walls`]: a mechanically scanned imaging sonar, its motion
//!   correction from odometry and its walls (Ribas et al., IROS 2006); [`add_imaging_scans`]
//!   adds scans along the truth of a simulated log.
//! - [`evaluate_windows`]: precision and recall against a simulated world.
//! - [`SonarFrontEnd`] and [`window_observations`]: a window's corners and walls as
//!   range-bearing and line observations from the robot at its last position, for SLAM.

// Library code never unwraps data-dependent values (tests, benches and examples may).
#![warn(clippy::unwrap_used)]

mod arc_lanes;
mod arc_table;
mod arc_vote;
mod evaluation;
mod figure;
mod from_log;
mod imaging;
mod imaging_log;
mod model;
mod params;
mod peak_features;
mod refine;
mod ring;
mod sin_cos;
mod slam_front_end;
mod window;

mod sim_sensor;
pub use arc_vote::{
    arc_sampling, vote_line_arc, vote_line_arc_with, vote_point_arc, vote_point_arc_with, ArcReturn, ArcSampling,
    ArcTable, LineArcVote, PointArcVote, MAX_ARC_SAMPLES,
};
pub use evaluation::{evaluate_windows, score_window, FeatureTolerances, PrecisionRecall, WindowScore};
pub use figure::{window_figure, SonarFigure};
pub use from_log::{sonar_log, vote_log, vote_windows, SonarLog, SonarLogWindows};
pub use imaging::{
    lines_agree, scan_walls, simulate_scan, ImagingSonarParams, ScanWall, ScanWallParams, ScanWalls, SonarImage,
    SonarImageBeam,
};
pub use imaging_log::add_imaging_scans;
pub use model::{Echo, Reflector, SonarModel};
pub use params::{is_echo, validate_beam, SonarParams};
pub use ring::{validate_mounts, SonarRing};
pub use sim_sensor::SonarSensor;
pub use slam_front_end::{window_observations, SonarFrontEnd, SonarFrontEndCounts, SonarFrontEndParams};
pub use window::{
    vote_window, ReturnId, SonarFeatureKind, SonarLine, SonarPoint, SonarPosition, SonarVotingParams, SonarWindow,
};

#[cfg(test)]
mod bad_input_tests;
