//! Sonar positions from a log: each `sonar` record at its dead-reckoned pose, and the windows
//! of consecutive records that [`vote_window`](super::vote_window) turns into local maps.

use super::params::SonarParams;
use super::window::{vote_window, SonarPosition, SonarVotingParams, SonarWindow};
use nalgebra::Matrix3;
use sensorkit_core::error::{Error, Result};
use sensorkit_core::geometry::Pose2;
use sensorkit_core::log::{Record, Stamped};
use sensorkit_sensors::odometry::{dead_reckon_log, default_source, DeadReckoningParams};

/// The sonar records of a log with their robot poses.
#[derive(Debug, Clone, PartialEq)]
pub struct SonarLog {
    /// One position per `sonar` record, in file order.
    pub positions: Vec<SonarPosition>,
    /// Whether the poses come from odometry (false: every position is at the start pose).
    pub has_odometry: bool,
    /// What was assumed, for the user.
    pub warnings: Vec<String>,
}

/// Collects the `sonar` records of a log and places each at its dead-reckoned pose: the
/// trajectory interpolated at the record's time (held at its ends), with the covariance of
/// the nearest pose. Without `range_min` a record uses the Polaroid default (0.15 m, capped
/// below `range_max`), without `range_sigma` the default 0.01 m.
///
/// A log without odometry gives every position the `start` pose (identity when absent) with
/// `has_odometry = false`; voting such positions together is only right for a robot that
/// stood still.
///
/// # Errors
/// `InvalidInput` when dead reckoning fails (bad robot parameters, …).
pub fn sonar_log(records: &[Stamped], dead_reckoning: &DeadReckoningParams) -> Result<SonarLog> {
    let mut warnings = Vec::new();
    let trajectory = if dead_reckoning.source.is_some() || default_source(records).is_some() {
        let dr = dead_reckon_log(records, dead_reckoning)?;
        warnings.extend(dr.warnings);
        Some(dr.trajectory)
    } else {
        None
    };
    let start = records
        .iter()
        .find_map(|s| match &s.record {
            Record::Start { pose, cov } => Some((*pose, cov.unwrap_or_else(Matrix3::zeros))),
            _ => None,
        })
        .unwrap_or((Pose2::identity(), Matrix3::zeros()));
    let mut positions = Vec::new();
    for s in records {
        if !matches!(s.record, Record::Sonar { .. }) {
            continue;
        }
        let (pose, cov) = match &trajectory {
            Some(tr) => pose_and_cov(tr, s.t).unwrap_or(start),
            None => start,
        };
        positions.extend(position_at(s, pose, cov));
    }
    if trajectory.is_none() && positions.len() > 1 {
        warnings.push("the log has no odometry: every sonar record is placed at the start pose".into());
    }
    Ok(SonarLog { positions, has_odometry: trajectory.is_some(), warnings })
}

/// The position of a `sonar` record at `pose` with covariance `cov` (`None` for other records):
/// without `range_min` it takes the Polaroid default (0.15 m, capped below half of
/// `range_max`), without `range_sigma` the default 0.01 m.
pub(crate) fn position_at(s: &Stamped, pose: Pose2, cov: Matrix3<f64>) -> Option<SonarPosition> {
    let Record::Sonar { beam_width, range_max, readings, range_min, range_sigma } = &s.record else {
        return None;
    };
    let defaults = SonarParams::default();
    Some(SonarPosition {
        t: s.t,
        world_from_robot: pose,
        cov,
        beam_width: *beam_width,
        range_min: range_min.unwrap_or(defaults.range_min.min(0.5 * range_max.max(0.0))),
        range_max: *range_max,
        range_sigma: range_sigma.unwrap_or(defaults.range_sigma),
        readings: readings.clone(),
    })
}

fn pose_and_cov(tr: &sensorkit_core::trajectory::Trajectory, t: f64) -> Option<(Pose2, Matrix3<f64>)> {
    let (first, last) = (tr.points.first()?, tr.points.last()?);
    let pose = if t <= first.t {
        first.pose
    } else if t >= last.t {
        last.pose
    } else {
        tr.pose_at(t)?
    };
    let i = tr.nearest_index(t, f64::INFINITY)?;
    Some((pose, tr.points[i].cov.unwrap_or_else(Matrix3::zeros)))
}

/// Votes consecutive windows of `window` positions (the last one may be shorter); `None` is
/// one window over every position.
///
/// # Errors
/// `InvalidInput` for a window of 0 or larger than the number of positions, and the errors of
/// [`vote_window`].
pub fn vote_windows(
    positions: &[SonarPosition],
    window: Option<usize>,
    params: &SonarVotingParams,
) -> Result<Vec<SonarWindow>> {
    let n = match window {
        None => positions.len().max(1),
        Some(0) => return Err(Error::invalid("a sonar window of 0 positions")),
        Some(w) if w > positions.len() => {
            return Err(Error::invalid(format!(
                "a sonar window of {w} positions, but the log has {} sonar records",
                positions.len()
            )))
        }
        Some(w) => w,
    };
    if positions.is_empty() {
        return Ok(vec![vote_window(&[], params)?]);
    }
    positions
        .chunks(n)
        .enumerate()
        .map(|(k, chunk)| {
            let mut w = vote_window(chunk, params)?;
            // Return ids index the whole log, not the chunk.
            for id in w
                .points
                .iter_mut()
                .flat_map(|p| p.returns.iter_mut())
                .chain(w.lines.iter_mut().flat_map(|l| l.returns.iter_mut()))
            {
                id.position += k * n;
            }
            Ok(w)
        })
        .collect()
}

/// A log's sonar positions and the windows voted from them ([`vote_log`]).
#[derive(Debug, Clone)]
pub struct SonarLogWindows {
    /// The positions, from [`sonar_log`].
    pub log: SonarLog,
    /// The windows, from [`vote_windows`].
    pub windows: Vec<SonarWindow>,
}

/// [`sonar_log`] then [`vote_windows`]: what `sensorkit sonar` computes.
///
/// # Errors
/// `InvalidInput` for a log without `sonar` records, or one without odometry whose records
/// would be voted together (more than one record and a window other than 1: its positions
/// are unknown), and the errors of [`sonar_log`] and [`vote_windows`].
pub fn vote_log(
    records: &[Stamped],
    window: Option<usize>,
    dead_reckoning: &DeadReckoningParams,
    params: &SonarVotingParams,
) -> Result<SonarLogWindows> {
    let log = sonar_log(records, dead_reckoning)?;
    if log.positions.is_empty() {
        return Err(Error::invalid("the log has no sonar records"));
    }
    if !log.has_odometry && log.positions.len() > 1 && window != Some(1) {
        return Err(Error::invalid(
            "the log has no odometry, so its sonar records cannot be voted together; use a window of 1",
        ));
    }
    let windows = vote_windows(&log.positions, window, params)?;
    Ok(SonarLogWindows { log, windows })
}
