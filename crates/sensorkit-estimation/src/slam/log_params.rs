//! The options and the result of EKF-SLAM over a sensor log ([`super::slam_log`]).

use super::association_stats::AssociationStats;
use super::run::{SlamInput, SlamRun};
use super::state::SlamState;
use super::step::{Association, SlamParams, StepReport};
use crate::localization::TruthError;
use nalgebra::Matrix3;
use sensorkit_core::error::{Error, Result};
use sensorkit_core::geometry::Pose2;
use sensorkit_core::trajectory::Trajectory;
use sensorkit_sensors::laser::corners::CornerParams;
use sensorkit_sensors::laser::lines::LineExtractionParams;
use sensorkit_sensors::odometry::DeadReckoningParams;

/// Which observations SLAM uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SlamFeatures {
    /// Range-bearing points of `landmarks` records.
    Points,
    /// Lines of `scan` records, and the corners between them as points.
    Lines,
    /// Both (default).
    #[default]
    Both,
    /// Neither `landmarks` nor `scan` records: only the observations of the extra front-end given
    /// to [`super::slam_log_with`] (the sonar's corners and walls, `sensorkit::sonar::SonarFrontEnd`).
    Sonar,
}

impl SlamFeatures {
    /// The command-line names.
    pub const NAMES: [&'static str; 4] = ["points", "lines", "both", "sonar"];

    /// `points`, `lines`, `both` or `sonar`.
    pub fn name(&self) -> &'static str {
        match self {
            SlamFeatures::Points => "points",
            SlamFeatures::Lines => "lines",
            SlamFeatures::Both => "both",
            SlamFeatures::Sonar => "sonar",
        }
    }

    /// The choice named `name` (see [`SlamFeatures::NAMES`]).
    pub fn from_name(name: &str) -> Result<Self> {
        match name {
            "points" => Ok(SlamFeatures::Points),
            "lines" => Ok(SlamFeatures::Lines),
            "both" => Ok(SlamFeatures::Both),
            "sonar" => Ok(SlamFeatures::Sonar),
            _ => Err(Error::invalid(format!("features must be points, lines, both or sonar, got \"{name}\""))),
        }
    }

    /// True when `landmarks` records are read.
    pub fn points(&self) -> bool {
        matches!(self, SlamFeatures::Points | SlamFeatures::Both)
    }

    /// True when `scan` records are read.
    pub fn scans(&self) -> bool {
        matches!(self, SlamFeatures::Lines | SlamFeatures::Both)
    }
}

impl Association {
    /// The command-line names.
    pub const NAMES: [&'static str; 3] = ["nn", "jcbb", "known"];

    /// `nn`, `jcbb` or `known`.
    pub fn name(&self) -> &'static str {
        match self {
            Association::NearestNeighbour => "nn",
            Association::Jcbb => "jcbb",
            Association::Known => "known",
        }
    }

    /// The method named `name` (see [`Association::NAMES`]).
    pub fn from_name(name: &str) -> Result<Self> {
        match name {
            "nn" => Ok(Association::NearestNeighbour),
            "jcbb" => Ok(Association::Jcbb),
            "known" => Ok(Association::Known),
            _ => Err(Error::invalid(format!("association must be nn, jcbb or known, got \"{name}\""))),
        }
    }
}

/// Options of [`super::slam_log`]. The defaults serve every log; nothing is tuned to one.
#[derive(Debug, Clone, PartialEq)]
pub struct SlamLogParams {
    /// Which observations to use (default both).
    pub features: SlamFeatures,
    /// The filter, its association (default JCBB) and map management.
    pub slam: SlamParams,
    /// The motion front-end (default [`DeadReckoningParams::default`], as every command).
    pub motion: DeadReckoningParams,
    /// The laser line extractor (default split-and-merge with its defaults).
    pub lines: LineExtractionParams,
    /// Corners between adjacent lines as point landmarks; `None` leaves them out (default on).
    pub corners: Option<CornerParams>,
    /// Range σ (m) of `landmarks` records that give none (default 0.1).
    pub range_sigma: f64,
    /// Bearing σ (rad) of `landmarks` records that give none (default 0.01).
    pub bearing_sigma: f64,
    /// Landmarks the covariance buffer holds before it grows (default 256).
    pub landmark_capacity: usize,
    /// A robot position σ (m) above which the run warns once that the covariance has blown up
    /// (default 1000 m).
    pub blow_up_sigma: f64,
}

impl Default for SlamLogParams {
    fn default() -> Self {
        SlamLogParams {
            features: SlamFeatures::Both,
            slam: SlamParams::default(),
            motion: DeadReckoningParams::default(),
            lines: LineExtractionParams::default(),
            corners: Some(CornerParams::default()),
            range_sigma: 0.1,
            bearing_sigma: 0.01,
            landmark_capacity: 256,
            blow_up_sigma: 1000.0,
        }
    }
}

/// What a sink sees after each time step of the log.
#[derive(Debug, Clone)]
pub struct SlamLogStep<'a> {
    /// The time of the step (s).
    pub t: f64,
    /// The records of the step (indices into the log).
    pub records: std::ops::Range<usize>,
    /// The filtered robot pose.
    pub pose: Pose2,
    /// Its covariance.
    pub cov: Matrix3<f64>,
    /// The SLAM update of the step, when it had observations (else it was a prediction only).
    pub report: Option<&'a StepReport>,
    /// The whole state (map included) after the step.
    pub state: &'a SlamState,
}

/// Receives every time step of a run as it happens, so that writers can write as the run goes.
pub trait SlamSink {
    /// Called after each time step; an error stops the run.
    fn on_step(&mut self, step: &SlamLogStep<'_>) -> Result<()>;
}

impl<F: FnMut(&SlamLogStep<'_>) -> Result<()>> SlamSink for F {
    fn on_step(&mut self, step: &SlamLogStep<'_>) -> Result<()> {
        self(step)
    }
}

/// Observation counts of a run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct SlamLogCounts {
    /// Records read.
    pub records: usize,
    /// Time steps (trajectory poses).
    pub steps: usize,
    /// SLAM updates (steps with observations).
    pub updates: usize,
    /// Point observations from `landmarks` records and from the extra front-end.
    pub point_observations: usize,
    /// Line observations from scans and from the extra front-end.
    pub line_observations: usize,
    /// Corner observations from scans.
    pub corner_observations: usize,
    /// Scans read.
    pub scans: usize,
    /// Scans that gave no feature.
    pub scans_without_features: usize,
    /// Observations left out as invalid (NaN, range ≤ 0, bad covariance).
    pub invalid_observations: usize,
    /// Observations dropped as ambiguous or too close to a landmark.
    pub dropped_observations: usize,
    /// Observations paired with a map landmark.
    pub paired_observations: usize,
    /// Landmarks created (including removed ones).
    pub landmarks_created: usize,
    /// Landmarks removed (tentative or missed).
    pub landmarks_removed: usize,
    /// SLAM updates that failed numerically and were skipped (with a warning).
    pub failed_updates: usize,
}

/// Wall-clock time of the parts of a run (s).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SlamTimings {
    /// Motion front-end and feature extraction.
    pub front_end: f64,
    /// SLAM steps (predict, association, update, map management).
    pub slam: f64,
    /// The sink's writing.
    pub sink: f64,
    /// The whole run.
    pub total: f64,
}

/// The result of [`super::slam_log`].
#[derive(Debug, Clone, PartialEq)]
pub struct SlamLogRun {
    /// The filtered robot trajectory with covariance, one pose per time step of the log.
    pub trajectory: Trajectory,
    /// Dead reckoning from the same motion front-end, at the same times.
    pub dead_reckoning: Trajectory,
    /// The SLAM steps (the steps with observations): final state, poses, reports. With
    /// [`SlamLogRun::inputs`] it is what `io::g2o::G2oGraph::from_slam_run` exports.
    pub run: SlamRun,
    /// The input of each SLAM step (motion since the previous one, observations; ids only with
    /// `known` association).
    pub inputs: Vec<SlamInput>,
    /// The time of each SLAM step (s).
    pub step_times: Vec<f64>,
    /// Errors of SLAM against the log's `truth` records.
    pub truth_errors: Vec<TruthError>,
    /// Errors of dead reckoning against the same records.
    pub dead_reckoning_errors: Vec<TruthError>,
    /// Association against the observations' true ids (`landmarks` records with ids, `nn` and
    /// `jcbb` only).
    pub association: Option<AssociationStats>,
    /// Counts.
    pub counts: SlamLogCounts,
    /// Timings.
    pub timings: SlamTimings,
    /// What was assumed or skipped, for the user.
    pub warnings: Vec<String>,
}

/// The position RMSE `√(mean ‖t_true − t_est‖²)` of truth errors, or `None` without any.
pub fn position_rmse(errors: &[TruthError]) -> Option<f64> {
    if errors.is_empty() {
        return None;
    }
    let s: f64 = errors.iter().map(|e| e.error[0].powi(2) + e.error[1].powi(2)).sum();
    Some((s / errors.len() as f64).sqrt())
}

impl SlamLogRun {
    /// SLAM's ATE RMSE against the log's truth (no alignment), if it has truth.
    pub fn ate_rmse(&self) -> Option<f64> {
        position_rmse(&self.truth_errors)
    }

    /// Dead reckoning's ATE RMSE against the same truth.
    pub fn dead_reckoning_ate_rmse(&self) -> Option<f64> {
        position_rmse(&self.dead_reckoning_errors)
    }

    /// The final map.
    pub fn state(&self) -> &SlamState {
        &self.run.state
    }
}
