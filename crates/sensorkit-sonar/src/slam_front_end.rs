//! Sonar corners and walls as SLAM observations: the local map of a window of positions, seen
//! from the robot at the window's last position.
//!
//! Each window of `window` consecutive `sonar` records is voted ([`vote_window`]) in the frame
//! of its first position, with the robot poses from dead reckoning *within the window*: the
//! increments of the motion front-end composed from the first position, whose covariance
//! therefore starts at zero. A feature in the window frame (point p with covariance C_p, or
//! line ℓ with C_ℓ) is then moved to the robot frame of the window's last position, whose pose
//! in the window frame is L with covariance P_L:
//!
//! ```text
//! point:  q = L⁻¹ p,   C_q = J_p C_p J_pᵀ + J_L P_L J_Lᵀ        (Pose2::inverse_transform_point_jacobians)
//!         z = (|q|, atan2(q_y, q_x)),   R = J_z C_q J_zᵀ,   J_z = [[x/r, y/r], [−y/r², x/r²]]
//! line:   ℓ_L = ℓ.transform(L⁻¹),  R = J_ℓ C_ℓ J_ℓᵀ + J_L P_L J_Lᵀ,   J_L = ∂ℓ_L/∂(L⁻¹) · ∂L⁻¹/∂L
//! ```
//!
//! C_p and C_ℓ already hold the propagated covariances of the window's poses, which are
//! correlated with P_L; adding both over-estimates R, which is the safe side for a filter.
//! The observations are emitted with the window's last `sonar` record, so an estimator that
//! reads the log in order updates with them at that record's time, from the pose it has there.

use super::from_log::position_at;
use super::window::{vote_window, SonarPosition, SonarVotingParams, SonarWindow};
use nalgebra::{Matrix2, Matrix2x3};
use sensorkit_core::error::{Error, Result};
use sensorkit_core::geometry::{Point2, Pose2};
use sensorkit_core::log::{Record, Stamped};
use sensorkit_core::observation::{FeatureFrontEnd, Observation};
use sensorkit_core::uncertainty::UncertainPose2;
use sensorkit_sensors::odometry::{default_source, DeadReckoningParams, MotionFrontEnd};

/// Options of [`SonarFrontEnd`].
#[derive(Debug, Clone, PartialEq)]
pub struct SonarFrontEndParams {
    /// Sonar records (robot positions) per window. Default 10.
    pub window: usize,
    /// The voting and the features' acceptance. Default [`SonarVotingParams::default`] with a
    /// peak needing returns from 3 positions.
    pub voting: SonarVotingParams,
    /// The motion front-end of the window poses (default, as every command).
    pub motion: DeadReckoningParams,
}

impl Default for SonarFrontEndParams {
    fn default() -> Self {
        SonarFrontEndParams {
            window: 10,
            voting: SonarVotingParams { min_positions: 3, ..SonarVotingParams::default() },
            motion: DeadReckoningParams::default(),
        }
    }
}

/// The observations of one window's features from `window_from_robot`, the robot at the
/// window's last position in the window frame (see the module doc): corners as range-bearing
/// points, walls as lines, both in the robot frame, without ids. Features whose observation is
/// not finite (a corner at the robot's origin) are left out.
pub fn window_observations(window: &SonarWindow, window_from_robot: &UncertainPose2) -> Vec<Observation> {
    let l = window_from_robot.mean;
    let robot_from_window = l.inverse();
    let mut out = Vec::new();
    for p in &window.points {
        let in_window = window.world_from_window.inverse_transform_point(&p.position);
        let rot = window.world_from_window.inverse_transform_point_jacobians(&p.position).wrt_point;
        let c_window = rot * p.cov * rot.transpose();
        let j = l.inverse_transform_point_jacobians(&in_window);
        let q = l.inverse_transform_point(&in_window);
        let c = j.wrt_point * c_window * j.wrt_point.transpose()
            + j.wrt_pose * window_from_robot.cov * j.wrt_pose.transpose();
        if let Some(o) = range_bearing(&q, &c) {
            out.push(o);
        }
    }
    for w in &window.lines {
        let to_window = window.world_from_window.inverse();
        let jw = w.line.transform_jacobians(&to_window).wrt_line;
        let in_window = w.line.transform(&to_window);
        let c_window = jw * w.cov * jw.transpose();
        let j = in_window.transform_jacobians(&robot_from_window);
        let wrt_l: Matrix2x3<f64> = j.wrt_pose * l.inverse_jacobian();
        let c = j.wrt_line * c_window * j.wrt_line.transpose() + wrt_l * window_from_robot.cov * wrt_l.transpose();
        let line = in_window.transform(&robot_from_window);
        let c = 0.5 * (c + c.transpose());
        if line.rho.is_finite() && line.alpha.is_finite() && c.iter().all(|v| v.is_finite()) {
            out.push(Observation::Line { line, cov: c });
        }
    }
    out
}

/// The range-bearing observation of a point `q` in the robot frame with covariance `c`;
/// `None` at the origin or when not finite.
fn range_bearing(q: &Point2, c: &Matrix2<f64>) -> Option<Observation> {
    let r2 = q.x * q.x + q.y * q.y;
    let r = r2.sqrt();
    if !(r > 0.0) {
        return None;
    }
    let j = Matrix2::new(q.x / r, q.y / r, -q.y / r2, q.x / r2);
    let cov = j * c * j.transpose();
    let cov = 0.5 * (cov + cov.transpose());
    let bearing = q.y.atan2(q.x);
    (r.is_finite() && bearing.is_finite() && cov.iter().all(|v| v.is_finite())).then_some(Observation::RangeBearing {
        range: r,
        bearing,
        cov,
        id: None,
    })
}

/// The sonar's [`FeatureFrontEnd`]: the corners and walls of each window of `sonar` records,
/// as observations at the window's last record (see the module doc).
///
/// Built once from the whole log (the windows are voted up front); [`FeatureFrontEnd::observe`]
/// must then see the log's records in order, and hands out a window's observations at its last
/// `sonar` record.
#[derive(Debug, Clone, PartialEq)]
pub struct SonarFrontEnd {
    /// For each window, the ordinal of its last `sonar` record and its observations.
    windows: Vec<(usize, Vec<Observation>)>,
    next_window: usize,
    sonar_seen: usize,
    /// The windows voted and the features they gave, for the user.
    pub counts: SonarFrontEndCounts,
}

/// What [`SonarFrontEnd`] found.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct SonarFrontEndCounts {
    /// Windows voted.
    pub windows: usize,
    /// Corner observations.
    pub points: usize,
    /// Wall observations.
    pub lines: usize,
}

impl SonarFrontEnd {
    /// Votes the windows of `records` (the last one may be shorter; one of a single position is
    /// not voted, since a feature needs several).
    ///
    /// # Errors
    /// `InvalidInput` for a window of 0, a log without motion records (the positions of a window
    /// could not be placed), and the errors of dead reckoning and [`vote_window`].
    pub fn new(records: &[Stamped], params: &SonarFrontEndParams) -> Result<Self> {
        if params.window == 0 {
            return Err(Error::invalid("a sonar window of 0 positions"));
        }
        let source = params.motion.source.or_else(|| default_source(records)).ok_or_else(|| {
            Error::invalid(
                "sonar features need odometry (encoders, odometry or control records) to place a window's positions",
            )
        })?;
        let mut motion = MotionFrontEnd::with_source(source, &params.motion);
        let mut relative = UncertainPose2::certain(Pose2::identity());
        let mut positions: Vec<SonarPosition> = Vec::new();
        let mut out = SonarFrontEnd { windows: Vec::new(), next_window: 0, sonar_seen: 0, counts: Default::default() };
        let mut ordinal = 0;
        for (i, s) in records.iter().enumerate() {
            if let Some(inc) = motion.step(i, s)? {
                relative = relative.compose_unchecked(&inc.increment);
            }
            if positions.is_empty() {
                relative = UncertainPose2::certain(Pose2::identity());
            }
            if let Some(p) = position_at(s, relative.mean, relative.cov) {
                positions.push(p);
                if positions.len() == params.window {
                    out.add_window(&positions, ordinal, &params.voting)?;
                    positions.clear();
                }
                ordinal += 1;
            }
        }
        if positions.len() > 1 {
            out.add_window(&positions, ordinal - 1, &params.voting)?;
        }
        Ok(out)
    }

    /// Votes one window; `ordinal` counts its last sonar record among the log's.
    fn add_window(&mut self, positions: &[SonarPosition], ordinal: usize, voting: &SonarVotingParams) -> Result<()> {
        let w = vote_window(positions, voting)?;
        let Some(last) = positions.last() else { return Ok(()) };
        let obs = window_observations(&w, &UncertainPose2 { mean: last.world_from_robot, cov: last.cov });
        self.counts.windows += 1;
        self.counts.points += obs.iter().filter(|o| matches!(o, Observation::RangeBearing { .. })).count();
        self.counts.lines += obs.iter().filter(|o| matches!(o, Observation::Line { .. })).count();
        self.windows.push((ordinal, obs));
        Ok(())
    }
}

impl FeatureFrontEnd for SonarFrontEnd {
    fn observe(&mut self, record: &Stamped, out: &mut Vec<Observation>) -> Result<()> {
        if !matches!(record.record, Record::Sonar { .. }) {
            return Ok(());
        }
        if let Some((last, obs)) = self.windows.get(self.next_window) {
            if *last == self.sonar_seen {
                out.extend_from_slice(obs);
                self.next_window += 1;
            }
        }
        self.sonar_seen += 1;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::window::{SonarLine, SonarPoint};
    use nalgebra::{Matrix3, Vector2, Vector5};
    use sensorkit_core::geometry::Line2;
    use sensorkit_core::numdiff::{jacobians_agree, numerical_jacobian};

    fn window(world_from_window: Pose2, point: Point2, line: Line2) -> SonarWindow {
        SonarWindow {
            t_start: 0.0,
            t_end: 1.0,
            points: vec![SonarPoint {
                position: point,
                votes: 5.0,
                positions: 3,
                cov: Matrix2::new(0.004, 0.001, 0.001, 0.002),
                returns: vec![],
            }],
            lines: vec![SonarLine {
                line,
                votes: 5.0,
                positions: 3,
                cov: Matrix2::new(0.003, 0.0004, 0.0004, 0.001),
                returns: vec![],
            }],
            returns: 10,
            world_from_window,
            point_votes: None,
            line_votes: None,
        }
    }

    #[test]
    fn a_corner_seen_from_the_last_position_has_range_bearing_and_the_covariance_of_central_differences() {
        // Hand value: window frame = world, robot at (1, 0, 0): the corner (4, 4) is at range 5,
        // bearing atan2(4, 3).
        let w = window(Pose2::identity(), Point2::new(4.0, 4.0), Line2::new(3.0, 0.0));
        let obs = window_observations(&w, &UncertainPose2::certain(Pose2::new(1.0, 0.0, 0.0)));
        let Observation::RangeBearing { range, bearing, .. } = obs[0] else { panic!("{obs:?}") };
        assert!((range - 5.0).abs() < 1e-12 && (bearing - 4f64.atan2(3.0)).abs() < 1e-12);
        // A rotated window frame and an uncertain last pose: R = J C Jᵀ over (point, pose).
        let wfw = Pose2::new(0.5, -1.0, 0.7);
        let p = Point2::new(3.0, 2.5);
        let w = window(wfw, p, Line2::new(2.0, 1.0));
        let last = UncertainPose2 {
            mean: Pose2::new(0.8, -0.4, 0.5),
            cov: Matrix3::new(0.01, 0.002, 0.001, 0.002, 0.02, -0.001, 0.001, -0.001, 0.005),
        };
        let Observation::RangeBearing { range, bearing, cov, .. } = window_observations(&w, &last)[0] else { panic!() };
        let f = |v: &Vector5<f64>| {
            let in_window = wfw.inverse_transform_point(&Point2::new(v[0], v[1]));
            let q = Pose2::new(v[2], v[3], v[4]).inverse_transform_point(&in_window);
            Vector2::new(q.coords.norm(), q.y.atan2(q.x))
        };
        let x = Vector5::new(p.x, p.y, last.mean.x, last.mean.y, last.mean.theta);
        assert!((f(&x) - Vector2::new(range, bearing)).norm() < 1e-12);
        let j = numerical_jacobian(f, &x, 1e-6, &[1]);
        let mut c = nalgebra::Matrix5::zeros();
        c.fixed_view_mut::<2, 2>(0, 0).copy_from(&w.points[0].cov);
        c.fixed_view_mut::<3, 3>(2, 2).copy_from(&last.cov);
        let expected = j * c * j.transpose();
        // Central differences of a smooth map with h = 1e-6: errors ~1e-10 relative.
        assert!(jacobians_agree(&cov, &expected, 1e-9, 1e-6), "{cov}\n{expected}");
    }

    #[test]
    fn a_wall_seen_from_the_last_position_has_the_covariance_of_central_differences_also_when_flipped() {
        // Hand value: the wall x = 3 seen from (1, 0, π/2) is ρ = 2 at α = −π/2.
        let w = window(Pose2::identity(), Point2::new(4.0, 4.0), Line2::new(3.0, 0.0));
        let obs = window_observations(&w, &UncertainPose2::certain(Pose2::new(1.0, 0.0, std::f64::consts::FRAC_PI_2)));
        let Observation::Line { line, .. } = obs[1] else { panic!("{obs:?}") };
        assert!((line.rho - 2.0).abs() < 1e-12 && (line.alpha + std::f64::consts::FRAC_PI_2).abs() < 1e-12);
        // The robot beyond the wall (ρ flips) and a rotated window frame.
        for (robot, l) in
            [(Pose2::new(0.8, -0.4, 0.5), Line2::new(2.0, 1.0)), (Pose2::new(4.0, 3.0, -2.0), Line2::new(1.0, 0.4))]
        {
            let wfw = Pose2::new(0.5, -1.0, 0.7);
            let w = window(wfw, Point2::new(3.0, 2.5), l);
            let last = UncertainPose2 {
                mean: robot,
                cov: Matrix3::new(0.01, 0.002, 0.001, 0.002, 0.02, -0.001, 0.001, -0.001, 0.005),
            };
            let Observation::Line { line, cov } = window_observations(&w, &last)[1] else { panic!() };
            let f = |v: &Vector5<f64>| {
                let in_window = Line2::new(v[0], v[1]).transform(&wfw.inverse());
                let z = in_window.transform(&Pose2::new(v[2], v[3], v[4]).inverse());
                Vector2::new(z.rho, z.alpha)
            };
            let x = Vector5::new(l.rho, l.alpha, robot.x, robot.y, robot.theta);
            let z = f(&x);
            assert!(
                (z[0] - line.rho).abs() < 1e-12 && sensorkit_core::angle::angle_diff(z[1], line.alpha).abs() < 1e-12
            );
            let j = numerical_jacobian(f, &x, 1e-6, &[1]);
            let mut c = nalgebra::Matrix5::zeros();
            c.fixed_view_mut::<2, 2>(0, 0).copy_from(&w.lines[0].cov);
            c.fixed_view_mut::<3, 3>(2, 2).copy_from(&last.cov);
            let expected = j * c * j.transpose();
            assert!(jacobians_agree(&cov, &expected, 1e-9, 1e-6), "{robot:?}: {cov}\n{expected}");
        }
    }

    #[test]
    fn a_window_of_zero_or_a_log_without_motion_is_an_error_and_a_log_without_sonar_gives_nothing() {
        let start = Stamped::new(0.0, Record::Start { pose: Pose2::identity(), cov: None });
        let log = vec![start.clone()];
        assert!(SonarFrontEnd::new(&log, &SonarFrontEndParams { window: 0, ..Default::default() }).is_err());
        let err = SonarFrontEnd::new(&log, &SonarFrontEndParams::default()).unwrap_err();
        assert!(err.to_string().contains("odometry"), "{err}");
        let odo = Stamped::new(1.0, Record::Odometry { delta: Pose2::new(0.1, 0.0, 0.0), cov: None });
        let mut front = SonarFrontEnd::new(&[start.clone(), odo.clone()], &SonarFrontEndParams::default()).unwrap();
        assert_eq!(front.counts, SonarFrontEndCounts::default());
        let mut out = Vec::new();
        front.observe(&odo, &mut out).unwrap();
        assert!(out.is_empty());
    }
}
