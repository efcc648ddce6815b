//! Time-stamped trajectories with covariance, and interpolation at any time.
//!
//! A [`Trajectory`] is what dead reckoning and the filters produce and what the trajectory
//! metrics consume. Its JSON Lines and TUM forms are in `sensorkit_io::trajectory`.

use crate::error::{Error, Result};
use crate::geometry::Pose2;
use crate::log::{Record, Stamped};
use nalgebra::Matrix3;

/// One pose of a trajectory.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrajectoryPoint {
    /// Time (s).
    pub t: f64,
    /// `world_from_robot`.
    pub pose: Pose2,
    /// Covariance over (x, y, θ), if known.
    pub cov: Option<Matrix3<f64>>,
}

/// A trajectory with non-decreasing time stamps.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Trajectory {
    /// The poses, in time order.
    pub points: Vec<TrajectoryPoint>,
}

impl Trajectory {
    /// The length of the path through the positions, `Σ ‖t_{k+1} − t_k‖` (m).
    pub fn path_length(&self) -> f64 {
        self.points.windows(2).map(|w| (w[1].pose.translation() - w[0].pose.translation()).norm()).sum()
    }

    /// A trajectory; times must not decrease and poses must be finite.
    pub fn new(points: Vec<TrajectoryPoint>) -> Result<Self> {
        for (i, w) in points.windows(2).enumerate() {
            if !(w[1].t >= w[0].t) {
                return Err(Error::invalid(format!(
                    "trajectory time decreases at pose {}: {} after {}",
                    i + 1,
                    w[1].t,
                    w[0].t
                )));
            }
        }
        if let Some(p) = points.iter().find(|p| !p.t.is_finite() || !p.pose.is_finite()) {
            return Err(Error::invalid(format!("trajectory pose at t = {} is not finite", p.t)));
        }
        Ok(Trajectory { points })
    }

    /// Number of poses.
    pub fn len(&self) -> usize {
        self.points.len()
    }

    /// True when there are no poses.
    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    /// The pose at time `t`, interpolated between the two neighbouring poses (linear in
    /// translation, shortest arc in heading). `None` outside the time span or when empty.
    pub fn pose_at(&self, t: f64) -> Option<Pose2> {
        let (first, last) = (self.points.first()?, self.points.last()?);
        if !(t >= first.t && t <= last.t) {
            return None;
        }
        // The first pose with time ≥ t.
        let i = self.points.partition_point(|p| p.t < t);
        let b = &self.points[i];
        if i == 0 || b.t == t {
            return Some(b.pose);
        }
        let a = &self.points[i - 1];
        let s = (t - a.t) / (b.t - a.t);
        Some(a.pose.interpolate(&b.pose, s))
    }

    /// The index of the pose nearest in time to `t` within `max_dt`, if any.
    pub fn nearest_index(&self, t: f64, max_dt: f64) -> Option<usize> {
        let i = self.points.partition_point(|p| p.t < t);
        let candidates = [i.checked_sub(1), (i < self.points.len()).then_some(i)];
        candidates
            .into_iter()
            .flatten()
            .map(|j| (j, (self.points[j].t - t).abs()))
            .filter(|&(_, dt)| dt <= max_dt)
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map(|(j, _)| j)
    }
}

/// The `truth` records of a log as a trajectory (without covariance), for scoring estimators.
///
/// The poses are sorted by time (stably, so records with the same stamp keep the file order):
/// real logs may carry a few stamps out of order, and a simulated log never does.
pub fn truth_trajectory(log: &[Stamped]) -> Trajectory {
    let mut points: Vec<TrajectoryPoint> = log
        .iter()
        .filter_map(|s| match s.record {
            Record::Truth { pose } if s.t.is_finite() && pose.is_finite() => {
                Some(TrajectoryPoint { t: s.t, pose, cov: None })
            }
            _ => None,
        })
        .collect();
    points.sort_by(|a, b| a.t.total_cmp(&b.t));
    Trajectory { points }
}

/// The true pose at each record of a log, for scoring a sensor's output against ground truth: the
/// latest `truth` record at or before it in file order, or, when the next `truth` record after it
/// has the same time stamp, that one (simulators write a step's truth right after its sensors).
/// `None` before the first `truth` record.
///
/// ```
/// use sensorkit::geometry::Pose2;
/// use sensorkit::log::{Record, Stamped};
/// use sensorkit::trajectory::truth_at_each_record;
/// let truth = |x: f64| Record::Truth { pose: Pose2::new(x, 0.0, 0.0) };
/// let log = vec![
///     Stamped::new(0.0, Record::Encoders { left: 0, right: 0 }),
///     Stamped::new(0.0, truth(1.0)),
///     Stamped::new(0.5, Record::Encoders { left: 1, right: 1 }),
///     Stamped::new(0.5, truth(2.0)),
/// ];
/// let at = truth_at_each_record(&log);
/// assert_eq!(at[0].map(|p| p.x), Some(1.0)); // written right after, same time
/// assert_eq!(at[2].map(|p| p.x), Some(2.0));
/// ```
pub fn truth_at_each_record(log: &[Stamped]) -> Vec<Option<Pose2>> {
    let mut at: Vec<Option<Pose2>> = Vec::with_capacity(log.len());
    let mut latest = None;
    for s in log {
        if let Record::Truth { pose } = s.record {
            latest = Some(pose);
        }
        at.push(latest);
    }
    let mut next: Option<(f64, Pose2)> = None;
    for (k, s) in log.iter().enumerate().rev() {
        if let Record::Truth { pose } = s.record {
            next = Some((s.t, pose));
        } else if let Some((_, pose)) = next.filter(|(t, _)| *t == s.t) {
            at[k] = Some(pose);
        }
    }
    at
}

#[cfg(test)]
mod tests {
    use super::*;

    fn traj() -> Trajectory {
        let p = |t, x, th| TrajectoryPoint { t, pose: Pose2::new(x, 0.0, th), cov: None };
        Trajectory::new(vec![p(0.0, 0.0, 3.0), p(1.0, 1.0, -3.0), p(3.0, 5.0, -3.0)]).unwrap()
    }

    #[test]
    fn interpolation_between_stamps_is_linear_and_wraps_heading() {
        let t = traj();
        let m = t.pose_at(0.5).unwrap();
        assert!((m.x - 0.5).abs() < 1e-15);
        // 3.0 → −3.0 the short way passes through π.
        assert!((m.theta.abs() - std::f64::consts::PI).abs() < 1e-12);
        assert!((t.pose_at(2.0).unwrap().x - 3.0).abs() < 1e-15);
        assert_eq!(t.pose_at(1.0).unwrap().x, 1.0);
        assert!(t.pose_at(-0.1).is_none() && t.pose_at(3.1).is_none() && t.pose_at(f64::NAN).is_none());
        assert!(Trajectory::default().pose_at(0.0).is_none());
    }

    #[test]
    fn nearest_pose_respects_max_dt() {
        let t = traj();
        assert_eq!(t.nearest_index(0.9, 0.2), Some(1));
        assert_eq!(t.nearest_index(2.0, 0.5), None);
        assert_eq!(t.nearest_index(3.005, 0.01), Some(2));
    }

    #[test]
    fn decreasing_or_non_finite_times_are_rejected() {
        let p = |t| TrajectoryPoint { t, pose: Pose2::identity(), cov: None };
        assert!(Trajectory::new(vec![p(1.0), p(0.5)]).is_err());
        assert!(Trajectory::new(vec![p(f64::NAN)]).is_err());
    }
}
