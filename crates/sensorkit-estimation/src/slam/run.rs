//! A whole EKF-SLAM run over a sequence of steps, with the poses and the association per step.
//!
//! The input is plain data (a motion and the observations of each step), so that any front end
//! feeds it: dead reckoning from a log, a pose graph's odometry and sightings, or a simulator.

use super::state::{FeatureKind, SlamObservation, SlamState};
use super::step::{slam_step, SlamParams, StepMotion, StepReport};
use nalgebra::Matrix3;
use sensorkit_core::error::Result;
use sensorkit_core::geometry::Pose2;
use sensorkit_core::map::{Landmark, LandmarkKind, LandmarkMap};

/// One step of a run.
#[derive(Debug, Clone, PartialEq)]
pub struct SlamInput {
    /// How the robot moved since the previous step.
    pub motion: StepMotion,
    /// What it saw.
    pub observations: Vec<SlamObservation>,
}

/// The result of [`slam_run`].
#[derive(Debug, Clone, PartialEq)]
pub struct SlamRun {
    /// The final state (map and robot).
    pub state: SlamState,
    /// The filtered robot pose after each step.
    pub poses: Vec<Pose2>,
    /// Its covariance after each step.
    pub pose_covs: Vec<Matrix3<f64>>,
    /// What each step did.
    pub reports: Vec<StepReport>,
}

/// Runs EKF-SLAM from `start` (with covariance `start_cov`) over `inputs`. `landmark_capacity`
/// reserves room in the covariance buffer (it grows beyond it when needed).
pub fn slam_run(
    start: &Pose2,
    start_cov: &Matrix3<f64>,
    inputs: &[SlamInput],
    params: &SlamParams,
    landmark_capacity: usize,
) -> Result<SlamRun> {
    let mut state = SlamState::new(start, start_cov, landmark_capacity)?;
    let mut poses = Vec::with_capacity(inputs.len());
    let mut pose_covs = Vec::with_capacity(inputs.len());
    let mut reports = Vec::with_capacity(inputs.len());
    for input in inputs {
        reports.push(slam_step(&mut state, &input.motion, &input.observations, params)?);
        poses.push(state.robot());
        pose_covs.push(state.robot_cov());
    }
    Ok(SlamRun { state, poses, pose_covs, reports })
}

impl SlamState {
    /// The map as a [`LandmarkMap`] (the `map.json` of the SLAM output folder): every confirmed
    /// landmark (and the tentative ones with `include_tentative`) with its id, mean and 2×2
    /// covariance, points as `point` and lines as `line`.
    pub fn landmark_map(&self, include_tentative: bool) -> Result<LandmarkMap> {
        let landmarks = (0..self.landmarks.len())
            .filter(|&k| include_tentative || self.landmarks[k].confirmed)
            .map(|k| {
                let lm = &self.landmarks[k];
                let kind = match lm.kind {
                    FeatureKind::Point => LandmarkKind::Point,
                    FeatureKind::Line => LandmarkKind::Line,
                };
                let c = self.landmark_cov(k);
                Landmark::from_mean(lm.id, kind, self.landmark_mean(k), 0.5 * (c + c.transpose()))
            })
            .collect();
        LandmarkMap::new(landmarks)
    }
}
