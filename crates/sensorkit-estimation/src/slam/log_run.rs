//! EKF-SLAM over a sensor log: motion from the motion front-end, points from `landmarks`
//! records, lines and corners from `scan` records, streamed to a sink step by step.
//!
//! Records are processed in file order; the records with one time stamp form a time step.
//! Motion increments ([`MotionFrontEnd`], the one front-end of every command) are composed
//! until a step has observations, `u = u₁ ⊕ u₂ ⊕ …` with `Q = J1 Q₁₂ J1ᵀ + J2 Q₃ J2ᵀ` (the
//! same first-order result as one prediction per increment, at O(1) instead of O(n) each);
//! then one [`slam_step`] predicts with `u` and updates with all the observations of the step.
//! A step without observations gets the predicted pose `x_r ⊕ u` in the trajectory, so there
//! is a pose at every time step. `truth` records are compared with the pose of their step and
//! are never read otherwise; with `nn` and `jcbb` the observations' ids are never given to the
//! filter (they are kept apart, to score the association).
//!
//! Bad input, per the brief: records before the first motion record are processed at the
//! start pose (a warning); a scan without features is counted; an invalid observation (NaN,
//! range ≤ 0, bad σ) is left out and counted by the step; a landmark behind the robot is a
//! valid range-bearing observation; an update whose covariance fails its checks is skipped
//! with a warning; a non-finite time, or a state that is no longer finite, stops the run with
//! an [`Error`] naming the record.

use super::association_stats::AssociationScorer;
use super::log_params::{SlamLogCounts, SlamLogParams, SlamLogRun, SlamLogStep, SlamSink, SlamTimings};
use super::run::{SlamInput, SlamRun};
use super::scan_features::scan_features;
use super::state::{SlamObservation, SlamState};
use super::step::{slam_step, Association, StepMotion, StepReport};
use crate::filters::consistency_summary::nees_on_support;
use crate::localization::TruthError;
use nalgebra::Vector3;
use sensorkit_core::angle::angle_diff;
use sensorkit_core::error::{Error, Result};
use sensorkit_core::geometry::Pose2;
use sensorkit_core::log::{Record, Stamped};
use sensorkit_core::observation::{FeatureFrontEnd, LandmarkFrontEnd, Observation};
use sensorkit_core::trajectory::{Trajectory, TrajectoryPoint};
use sensorkit_core::uncertainty::UncertainPose2;
use sensorkit_sensors::odometry::{default_source, initial_pose, MotionFrontEnd, OdometrySource};
use std::time::Instant;

/// Runs EKF-SLAM over `records` (see the module doc). [`slam_log_streaming`] also hands every
/// step to a sink as it happens.
///
/// ```
/// use sensorkit::log::{LandmarkObservation, Record, Stamped};
/// use sensorkit::geometry::Pose2;
/// use sensorkit::slam::{slam_log, SlamLogParams};
///
/// let mut log = vec![Stamped::new(0.0, Record::Start { pose: Pose2::identity(), cov: None })];
/// for k in 1..=20 {
///     let t = k as f64;
///     log.push(Stamped::new(t, Record::Odometry { delta: Pose2::new(0.5, 0.0, 0.0), cov: None }));
///     // A tree at (12, 3), seen by range and bearing (its id is never read by JCBB).
///     let (dx, dy) = (12.0 - 0.5 * t, 3.0);
///     let obs = LandmarkObservation { range: dx.hypot(dy), bearing: dy.atan2(dx), id: Some(4) };
///     log.push(Stamped::new(t, Record::Landmarks { observations: vec![obs], range_sigma: Some(0.05), bearing_sigma: Some(0.01) }));
/// }
/// let out = slam_log(&log, &SlamLogParams::default())?;
/// assert_eq!(out.trajectory.len(), 21);
/// assert_eq!(out.run.state.landmarks.len(), 1);
/// let tree = out.run.state.landmark_mean(0);
/// assert!((tree[0] - 12.0).abs() < 0.1 && (tree[1] - 3.0).abs() < 0.1);
/// assert_eq!(out.association.unwrap().precision(), Some(1.0));
/// # Ok::<(), sensorkit::Error>(())
/// ```
pub fn slam_log(records: &[Stamped], params: &SlamLogParams) -> Result<SlamLogRun> {
    slam_log_streaming(records, params, &mut |_: &SlamLogStep<'_>| Ok(()))
}

/// The motion since the last SLAM step, composed.
struct Pending {
    delta: UncertainPose2,
    moved: bool,
}

impl Pending {
    fn new() -> Self {
        Pending { delta: UncertainPose2::certain(Pose2::identity()), moved: false }
    }
}

/// One time step being gathered.
struct StepBuffer {
    t: f64,
    first_record: usize,
    observations: Vec<SlamObservation>,
    /// For scoring: `Some(true id or None)` for a `landmarks` observation, `None` for a scan's.
    truth_ids: Vec<Option<Option<u64>>>,
    truth: Option<Pose2>,
}

impl StepBuffer {
    fn new(t: f64, first_record: usize) -> Self {
        StepBuffer { t, first_record, observations: Vec::new(), truth_ids: Vec::new(), truth: None }
    }
}

/// The run's state between records.
struct Driver<'a> {
    params: &'a SlamLogParams,
    known: bool,
    state: SlamState,
    pending: Pending,
    dr: UncertainPose2,
    run: SlamRun,
    inputs: Vec<SlamInput>,
    step_times: Vec<f64>,
    points: Vec<TrajectoryPoint>,
    dr_points: Vec<TrajectoryPoint>,
    truth_errors: Vec<TruthError>,
    dr_errors: Vec<TruthError>,
    scorer: AssociationScorer,
    scored: bool,
    counts: SlamLogCounts,
    timings: SlamTimings,
    warnings: Vec<String>,
    warned_blow_up: bool,
}

impl Driver<'_> {
    /// Ends the time step `buf` (its last record is `end − 1`): the SLAM step when it has
    /// observations, the trajectory pose, truth errors, the sink.
    fn finish(&mut self, buf: StepBuffer, end: usize, sink: &mut dyn SlamSink) -> Result<()> {
        let place = format!("record {} (t = {})", end, buf.t);
        let mut report: Option<StepReport> = None;
        if !buf.observations.is_empty() {
            let m = if self.pending.moved {
                StepMotion::Increment { delta: self.pending.delta.mean, cov: self.pending.delta.cov }
            } else {
                StepMotion::None
            };
            let t0 = Instant::now();
            match slam_step(&mut self.state, &m, &buf.observations, &self.params.slam) {
                Ok(r) => report = Some(r),
                Err(e @ Error::NotPositiveDefinite { .. }) => {
                    self.counts.failed_updates += 1;
                    if self.counts.failed_updates <= 5 {
                        self.warnings.push(format!("{place}: update skipped: {e}"));
                    }
                    // The prediction stands when the update failed its checks.
                    self.state.check().map_err(|e| e.at(&place))?;
                }
                Err(e) => return Err(e.at(&place)),
            }
            self.timings.slam += t0.elapsed().as_secs_f64();
            self.pending = Pending::new();
            if let Some(r) = &report {
                self.count(r, &buf);
                self.run.poses.push(self.state.robot());
                self.run.pose_covs.push(self.state.robot_cov());
                self.run.reports.push(r.clone());
                self.inputs.push(SlamInput { motion: m, observations: buf.observations });
                self.step_times.push(buf.t);
            }
        }
        // The pose of the step: the state's, or the prediction x_r ⊕ u when motion is pending.
        let robot = UncertainPose2 { mean: self.state.robot(), cov: self.state.robot_cov() };
        let pose = if self.pending.moved { robot.compose_unchecked(&self.pending.delta) } else { robot };
        if !(pose.mean.is_finite() && pose.cov.iter().all(|v| v.is_finite())) {
            return Err(Error::not_pd("the robot pose or its covariance is no longer finite").at(&place));
        }
        let sigma = pose.cov[(0, 0)].max(pose.cov[(1, 1)]).max(0.0).sqrt();
        if sigma > self.params.blow_up_sigma && !self.warned_blow_up {
            self.warned_blow_up = true;
            self.warnings
                .push(format!("{place}: the robot's position σ is {sigma:.3e} m: the covariance has blown up"));
        }
        self.points.push(TrajectoryPoint { t: buf.t, pose: pose.mean, cov: Some(pose.cov) });
        self.dr_points.push(TrajectoryPoint { t: buf.t, pose: self.dr.mean, cov: Some(self.dr.cov) });
        if let Some(tp) = buf.truth {
            self.truth_errors.push(truth_error(buf.t, &tp, &pose));
            self.dr_errors.push(truth_error(buf.t, &tp, &self.dr));
        }
        self.counts.steps += 1;
        let t0 = Instant::now();
        let step = SlamLogStep {
            t: buf.t,
            records: buf.first_record..end,
            pose: pose.mean,
            cov: pose.cov,
            report: report.as_ref(),
            state: &self.state,
        };
        sink.on_step(&step)?;
        self.timings.sink += t0.elapsed().as_secs_f64();
        Ok(())
    }

    fn count(&mut self, r: &StepReport, buf: &StepBuffer) {
        let c = &mut self.counts;
        c.updates += 1;
        c.invalid_observations += r.invalid;
        c.dropped_observations += r.dropped;
        c.landmarks_created += r.created.iter().filter(|c| **c).count();
        c.paired_observations += r.pairing.iter().zip(&r.created).filter(|(p, c)| p.is_some() && !**c).count();
        c.landmarks_removed += r.removed.len();
        if !self.known && buf.truth_ids.iter().any(|t| t.is_some()) {
            self.scorer.score(r, &buf.truth_ids);
            self.scored = true;
        }
    }
}

/// [`slam_log`] with `sink` called after every time step (pose, covariance, the step's report
/// and the whole state), so that outputs can be written as the run goes. An error of the sink
/// stops the run.
pub fn slam_log_streaming(records: &[Stamped], params: &SlamLogParams, sink: &mut dyn SlamSink) -> Result<SlamLogRun> {
    slam_log_with(records, params, None, sink)
}

/// [`slam_log_streaming`] with one more sensor: every record also goes, in order, to `extra`,
/// whose range-bearing observations join the step as points (ids only with `known`
/// association) and whose lines join as lines; other kinds are not used by SLAM. With
/// [`SlamFeatures::Sonar`](super::SlamFeatures::Sonar) they are the only observations.
pub fn slam_log_with(
    records: &[Stamped],
    params: &SlamLogParams,
    mut extra: Option<&mut dyn FeatureFrontEnd>,
    sink: &mut dyn SlamSink,
) -> Result<SlamLogRun> {
    let started = Instant::now();
    let mut warnings = Vec::new();
    let known = params.slam.association == Association::Known;
    let mut motion = params
        .motion
        .source
        .or_else(|| default_source(records))
        .map(|source| MotionFrontEnd::with_source(source, &params.motion));
    if motion.is_none() {
        warnings
            .push("the log has no encoders, odometry or control records: the robot is not predicted to move".into());
    }
    let source = motion.as_ref().map(|m| m.source()).unwrap_or(OdometrySource::Odometry);
    let (start, late_start) = initial_pose(records, source)?;
    if let Some(i) = late_start {
        warnings.push(format!("record {}: a start record after the first motion record is ignored", i + 1));
    }
    let state = SlamState::new(&start.mean, &start.cov, params.landmark_capacity)?;
    let mut d = Driver {
        params,
        known,
        run: SlamRun {
            state: SlamState::new(&start.mean, &start.cov, 0)?,
            poses: vec![],
            pose_covs: vec![],
            reports: vec![],
        },
        state,
        pending: Pending::new(),
        dr: start,
        inputs: Vec::new(),
        step_times: Vec::new(),
        points: Vec::new(),
        dr_points: Vec::new(),
        truth_errors: Vec::new(),
        dr_errors: Vec::new(),
        scorer: AssociationScorer::default(),
        scored: false,
        counts: SlamLogCounts { records: records.len(), ..Default::default() },
        timings: SlamTimings::default(),
        warnings,
        warned_blow_up: false,
    };
    let mut landmarks_front = LandmarkFrontEnd { range_sigma: params.range_sigma, bearing_sigma: params.bearing_sigma };
    let mut front_obs = Vec::new();
    let mut buf: Option<StepBuffer> = None;
    let mut seen_motion = motion.is_none();
    let (mut warned_before_motion, mut warned_known_scans) = (false, false);
    for (i, s) in records.iter().enumerate() {
        let place = || format!("record {} (t = {})", i + 1, s.t);
        if !s.t.is_finite() {
            return Err(Error::invalid(format!("{}: the time is not finite", place())));
        }
        if let Some(b) = buf.take() {
            if s.t > b.t {
                d.finish(b, i, sink)?;
            } else {
                buf = Some(b);
            }
        }
        let b = buf.get_or_insert_with(|| StepBuffer::new(s.t, i));
        let t0 = Instant::now();
        if let Some(front) = motion.as_mut() {
            if let Some(inc) = front.step(i, s).map_err(|e| e.at(&place()))? {
                d.pending.delta = d.pending.delta.compose_unchecked(&inc.increment);
                d.pending.moved = true;
                d.dr = d.dr.compose(&inc.increment).map_err(|e| e.at(&place()))?;
            }
            seen_motion |= source.drives(&s.record);
        }
        let before = b.observations.len();
        match &s.record {
            Record::Truth { pose } => b.truth = Some(*pose),
            Record::Landmarks { .. } if params.features.points() => {
                front_obs.clear();
                landmarks_front.observe(s, &mut front_obs).map_err(|e| e.at(&place()))?;
                for o in &front_obs {
                    if let Observation::RangeBearing { range, bearing, cov, id } = *o {
                        // The id reaches the filter only with known association.
                        b.observations.push(SlamObservation::point(range, bearing, cov, id.filter(|_| known)));
                        b.truth_ids.push(Some(id));
                        d.counts.point_observations += 1;
                    }
                }
            }
            Record::Scan(scan) if params.features.scans() => {
                d.counts.scans += 1;
                if known {
                    if !warned_known_scans {
                        warned_known_scans = true;
                        d.warnings.push(format!(
                            "{}: known association needs ids, which scan features have not: scans are not used",
                            place()
                        ));
                    }
                } else {
                    let f = scan_features(scan, &params.lines, params.corners.as_ref());
                    if f.lines.is_empty() && f.corners.is_empty() {
                        d.counts.scans_without_features += 1;
                    }
                    d.counts.line_observations += f.lines.len();
                    d.counts.corner_observations += f.corners.len();
                    for o in f.lines.into_iter().chain(f.corners) {
                        b.observations.push(o);
                        b.truth_ids.push(None);
                    }
                }
            }
            _ => {}
        }
        if let Some(front) = extra.as_deref_mut() {
            front_obs.clear();
            front.observe(s, &mut front_obs).map_err(|e| e.at(&place()))?;
            for o in &front_obs {
                let (obs, lines) = match *o {
                    Observation::RangeBearing { range, bearing, cov, id } => {
                        (SlamObservation::point(range, bearing, cov, id.filter(|_| known)), 0)
                    }
                    Observation::Line { line, cov } => (SlamObservation::line(line.rho, line.alpha, cov, None), 1),
                    _ => continue,
                };
                b.observations.push(obs);
                b.truth_ids.push(None);
                d.counts.line_observations += lines;
                d.counts.point_observations += 1 - lines;
            }
        }
        if b.observations.len() > before && !seen_motion && !warned_before_motion {
            warned_before_motion = true;
            d.warnings
                .push(format!("{}: observations before the first motion record are taken at the start pose", place()));
        }
        d.timings.front_end += t0.elapsed().as_secs_f64();
    }
    if let Some(b) = buf.take() {
        d.finish(b, records.len(), sink)?;
    }
    // Motion after the last observations: the final state is at the last pose.
    if d.pending.moved {
        d.state.predict(&d.pending.delta.mean, &d.pending.delta.cov, params.slam.fej)?;
    }
    if let Some(m) = motion.as_ref() {
        d.warnings.extend(m.warnings().iter().cloned());
    }
    let c = d.counts;
    if c.scans_without_features > 0 {
        d.warnings.push(format!("{} of {} scans gave no line or corner", c.scans_without_features, c.scans));
    }
    if c.invalid_observations > 0 {
        d.warnings.push(format!(
            "{} observations were invalid (non-finite, range ≤ 0 or a bad covariance) and left out",
            c.invalid_observations
        ));
    }
    if c.failed_updates > 0 {
        d.warnings.push(format!("{} updates failed their covariance checks and were skipped", c.failed_updates));
    }
    d.run.state = d.state;
    d.timings.total = started.elapsed().as_secs_f64();
    Ok(SlamLogRun {
        trajectory: Trajectory::new(d.points)?,
        dead_reckoning: Trajectory::new(d.dr_points)?,
        run: d.run,
        inputs: d.inputs,
        step_times: d.step_times,
        truth_errors: d.truth_errors,
        dead_reckoning_errors: d.dr_errors,
        association: d.scored.then_some(d.scorer.stats),
        counts: c,
        timings: d.timings,
        warnings: d.warnings,
    })
}

fn truth_error(t: f64, truth: &Pose2, est: &UncertainPose2) -> TruthError {
    let error = Vector3::new(truth.x - est.mean.x, truth.y - est.mean.y, angle_diff(truth.theta, est.mean.theta));
    let (nees, nees_dof) = match nees_on_support(&error, &est.cov) {
        Some((v, d)) => (Some(v), d),
        None => (None, 0),
    };
    TruthError { t, error, nees, nees_dof }
}
