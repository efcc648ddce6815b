//! A local map from a window of robot positions: the course's Hough voting loop, the peaks,
//! and for each peak its support, estimate and covariance.
//!
//! ```text
//! for each position i, for each sensor j with an echo:
//!     x_Sj^W = x_Bi^W ⊕ x_Sj^B                   (dead-reckoned robot pose ⊕ mounting pose)
//!     for θ in −β/2 .. β/2 step δ:  vote for the point on the arc / the line tangent to it
//! peaks = local maxima with ≥ min_votes
//! support(peak) = the returns with an arc sample within support_radius cells of the peak
//! ```
//!
//! Then winner takes all: the strongest peak (of either grid) whose support spans
//! `min_positions` becomes a feature, its returns are taken out of both grids, since an echo
//! comes from one reflector, and the peaks are searched again. This is the local data
//! association: each return belongs to at most one feature, and the arcs of a wall's returns
//! no longer add up to phantom corners where they cross.
//!
//! The grids are laid in the frame of the window's first robot pose (so that ρ stays below the
//! window's travel plus the maximum range); features are published in the world frame.
//!
//! Each supporting return gives one estimate, its arc sample nearest the peak. The feature is
//! their mean, and its covariance is the scatter of the estimates over their number, plus the
//! mean of their propagated covariances (robot pose P_i through the Jacobian of the point or
//! line, and the range noise along the beam; the poses of a window are strongly correlated,
//! so the propagated part is not divided by n), plus a resolution floor w²/12 / n for the arc
//! sampling.

use super::arc_vote::{vote_line_arc, vote_point_arc, ArcReturn, LineArcVote, PointArcVote};
use super::params::{is_echo, validate_beam};
use super::peak_features::{line_feature, point_feature};
use super::ring::validate_mounts;
use nalgebra::{Matrix2, Matrix3, Vector2};
use sensorkit_core::error::{Error, Result};
use sensorkit_core::geometry::{Line2, Point2, Pose2};
use sensorkit_core::log::SonarReading;
use sensorkit_robust::{HoughAccumulator, HoughAxis, HoughPeakParams};

/// One firing of a ring from a robot position (dead-reckoned pose with its covariance).
#[derive(Debug, Clone, PartialEq)]
pub struct SonarPosition {
    /// Time of the firing (s).
    pub t: f64,
    /// `world_from_robot`, from dead reckoning.
    pub world_from_robot: Pose2,
    /// Its covariance over (x, y, θ).
    pub cov: Matrix3<f64>,
    /// Beam width β (rad).
    pub beam_width: f64,
    /// Minimum range (m).
    pub range_min: f64,
    /// Maximum range (m); readings at or beyond are no echo.
    pub range_max: f64,
    /// Range noise σ (m).
    pub range_sigma: f64,
    /// The readings, with their mounting poses.
    pub readings: Vec<SonarReading>,
}

/// Which features to vote for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SonarFeatureKind {
    /// Corners and edges (the point model).
    Points,
    /// Walls (the line model).
    Lines,
    /// Both.
    Both,
}

impl SonarFeatureKind {
    /// The names [`SonarFeatureKind::from_name`] accepts: `points`, `lines`, `both`.
    pub const NAMES: [&'static str; 3] = ["points", "lines", "both"];

    /// The kind of a name of [`SonarFeatureKind::NAMES`].
    pub fn from_name(name: &str) -> Option<Self> {
        match name {
            "points" => Some(SonarFeatureKind::Points),
            "lines" => Some(SonarFeatureKind::Lines),
            "both" => Some(SonarFeatureKind::Both),
            _ => None,
        }
    }
}

/// Parameters of [`vote_window`].
#[derive(Debug, Clone, PartialEq)]
pub struct SonarVotingParams {
    /// Which features. Default both.
    pub kind: SonarFeatureKind,
    /// Step δ between arc samples (rad). Default 1°.
    pub arc_step: f64,
    /// Cell size of the point grid (m). Default 0.1 (the 10 cm of the corner tolerance).
    pub point_cell: f64,
    /// ρ cell of the line grid (m). Default 0.05.
    pub rho_cell: f64,
    /// α cells over a full turn. Default 180 (2°).
    pub alpha_bins: usize,
    /// A peak needs at least this many returns through its cell. Default 3.
    pub min_votes: f64,
    /// And returns from at least this many distinct robot positions. Default 2.
    pub min_positions: usize,
    /// Non-maximum suppression half-window (cells). Default 2.
    pub suppression_radius: usize,
    /// A return supports a peak when one of its arc samples is within this many cells. Default 1.
    pub support_radius: usize,
    /// At most this many points and this many lines per window. Default 50.
    pub max_features: usize,
    /// A grid may have at most this many cells. Default 16 million (128 MB of votes).
    pub max_cells: usize,
}

impl Default for SonarVotingParams {
    fn default() -> Self {
        SonarVotingParams {
            kind: SonarFeatureKind::Both,
            arc_step: 1f64.to_radians(),
            point_cell: 0.1,
            rho_cell: 0.05,
            alpha_bins: 180,
            min_votes: 3.0,
            min_positions: 2,
            suppression_radius: 2,
            support_radius: 1,
            max_features: 50,
            max_cells: 16_000_000,
        }
    }
}

impl SonarVotingParams {
    /// Checks that steps and cells are finite and > 0 and counts are > 0.
    pub fn validate(&self) -> Result<()> {
        for (v, name) in [(self.arc_step, "arc_step"), (self.point_cell, "point_cell"), (self.rho_cell, "rho_cell")] {
            if !(v > 0.0 && v.is_finite()) {
                return Err(Error::invalid(format!("sonar voting {name} is {v}, expected a finite value > 0")));
            }
        }
        if self.alpha_bins == 0 || self.max_features == 0 || !(self.min_votes.is_finite()) {
            return Err(Error::invalid("sonar voting needs alpha_bins > 0, max_features > 0, finite min_votes"));
        }
        Ok(())
    }
}

/// Which return: the index of its position in the window's input and of its reading.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct ReturnId {
    /// Index of the position (the sonar record) in the slice given to [`vote_window`].
    pub position: usize,
    /// Index of the reading in that record.
    pub sensor: usize,
}

/// A corner or edge found by the point model, world frame.
#[derive(Debug, Clone, PartialEq)]
pub struct SonarPoint {
    /// Position (m).
    pub position: Point2,
    /// Returns through the peak cell.
    pub votes: f64,
    /// Distinct robot positions among the supporting returns.
    pub positions: usize,
    /// Covariance of `position`.
    pub cov: Matrix2<f64>,
    /// The supporting returns (the local data association), in input order.
    pub returns: Vec<ReturnId>,
}

/// A wall found by the line model, world frame.
#[derive(Debug, Clone, PartialEq)]
pub struct SonarLine {
    /// The line, Hessian normal form.
    pub line: Line2,
    /// Returns through the peak cell.
    pub votes: f64,
    /// Distinct robot positions among the supporting returns.
    pub positions: usize,
    /// Covariance over (ρ, α).
    pub cov: Matrix2<f64>,
    /// The supporting returns, in input order.
    pub returns: Vec<ReturnId>,
}

/// The result of [`vote_window`].
#[derive(Debug, Clone)]
pub struct SonarWindow {
    /// Time of the first and last positions (s); 0 for an empty window.
    pub t_start: f64,
    /// See `t_start`.
    pub t_end: f64,
    /// Corners, strongest first.
    pub points: Vec<SonarPoint>,
    /// Walls, strongest first.
    pub lines: Vec<SonarLine>,
    /// Number of valid echoes that voted.
    pub returns: usize,
    /// The frame of the grids: the window's first robot pose.
    pub world_from_window: Pose2,
    /// The point votes (x, y in the window frame) before any return was explained, when points
    /// were asked for and echoes exist.
    pub point_votes: Option<HoughAccumulator>,
    /// The line votes (ρ, α in the window frame).
    pub line_votes: Option<HoughAccumulator>,
}

/// A valid echo of the window.
#[derive(Debug, Clone, Copy)]
pub(super) struct Echo {
    pub(super) id: ReturnId,
    pub(super) arc: ArcReturn,
    /// `world_from_robot` and its covariance, the mounting pose, the range σ.
    pub(super) world_from_robot: Pose2,
    pub(super) cov: Matrix3<f64>,
    pub(super) mount: Pose2,
    pub(super) sigma: f64,
}

/// Checks the positions and gathers their valid echoes in the window frame.
fn echoes(positions: &[SonarPosition], window_from_world: &Pose2) -> Result<Vec<Echo>> {
    let mut out = Vec::new();
    for (i, p) in positions.iter().enumerate() {
        let at = |what: String| Error::invalid(format!("sonar position {i} (t = {}): {what}", p.t));
        validate_beam(p.beam_width, p.range_min, p.range_max).map_err(|e| at(e.to_string()))?;
        if !p.world_from_robot.is_finite() || p.cov.iter().any(|v| !v.is_finite()) || !p.t.is_finite() {
            return Err(at("non-finite time, pose or covariance".into()));
        }
        if !(p.range_sigma >= 0.0 && p.range_sigma.is_finite()) {
            return Err(at(format!("range_sigma {}", p.range_sigma)));
        }
        let mounts: Vec<Pose2> = p.readings.iter().map(|r| r.sensor_pose).collect();
        validate_mounts(&mounts).map_err(|e| at(e.to_string()))?;
        let window_from_robot = window_from_world.compose(&p.world_from_robot);
        for (j, r) in p.readings.iter().enumerate() {
            if is_echo(r.range, p.range_min, p.range_max) {
                out.push(Echo {
                    id: ReturnId { position: i, sensor: j },
                    arc: ArcReturn {
                        frame_from_sonar: window_from_robot.compose(&r.sensor_pose),
                        range: r.range,
                        beam_width: p.beam_width,
                    },
                    world_from_robot: p.world_from_robot,
                    cov: p.cov,
                    mount: r.sensor_pose,
                    sigma: p.range_sigma,
                });
            }
        }
    }
    Ok(out)
}

/// Votes a window of positions for corners and walls and returns its features.
///
/// An empty window, or one without a valid echo, gives no features. Readings that are NaN,
/// ≤ 0, below `range_min` or at/above `range_max` are no echo and do not vote.
///
/// ```
/// use nalgebra::Matrix3;
/// use sensorkit::geometry::Pose2;
/// use sensorkit::log::SonarReading;
/// use sensorkit::sonar::{vote_window, SonarPosition, SonarVotingParams};
///
/// // Five positions along x, a 3-sonar fan at each, all seeing a corner at (3, 2).
/// let positions: Vec<SonarPosition> = (0..5)
///     .map(|i| {
///         let robot = Pose2::new(0.3 * i as f64, 0.0, 0.0);
///         let readings = [0.2, 0.6, 1.0]
///             .iter()
///             .map(|&a| {
///                 let mount = Pose2::new(0.0, 0.0, a);
///                 let to = nalgebra::Vector2::new(3.0 - robot.x, 2.0);
///                 SonarReading { sensor_pose: mount, range: if (to.y.atan2(to.x) - a).abs() < 0.2 { to.norm() } else { f64::NAN } }
///             })
///             .collect();
///         SonarPosition { t: i as f64, world_from_robot: robot, cov: Matrix3::zeros(), beam_width: 0.44,
///             range_min: 0.1, range_max: 8.0, range_sigma: 0.01, readings }
///     })
///     .collect();
/// let window = vote_window(&positions, &SonarVotingParams::default())?;
/// let best = &window.points[0];
/// assert!((best.position - sensorkit::geometry::Point2::new(3.0, 2.0)).norm() < 0.1);
/// assert_eq!(best.positions, 5);
/// # Ok::<(), sensorkit::Error>(())
/// ```
///
/// # Errors
/// `InvalidInput` for invalid parameters, a position with a beam width outside (0, π], bad
/// range limits, a non-finite pose or covariance, no readings (an empty ring) or two readings
/// with the same mounting pose, or a grid of more than `max_cells` cells.
pub fn vote_window(positions: &[SonarPosition], params: &SonarVotingParams) -> Result<SonarWindow> {
    params.validate()?;
    let world_from_window = positions.first().map_or(Pose2::identity(), |p| p.world_from_robot);
    let window_from_world = world_from_window.inverse();
    let echoes = echoes(positions, &window_from_world)?;
    let mut out = SonarWindow {
        t_start: positions.first().map_or(0.0, |p| p.t),
        t_end: positions.last().map_or(0.0, |p| p.t),
        points: Vec::new(),
        lines: Vec::new(),
        returns: echoes.len(),
        world_from_window,
        point_votes: None,
        line_votes: None,
    };
    if echoes.is_empty() {
        return Ok(out);
    }
    let arcs: Vec<ArcReturn> = echoes.iter().map(|e| e.arc).collect();
    let mut point_acc = match params.kind {
        SonarFeatureKind::Lines => None,
        _ => Some(point_grid(&arcs, params)?),
    };
    let mut line_acc = match params.kind {
        SonarFeatureKind::Points => None,
        _ => Some(line_grid(&arcs, params)?),
    };
    if let Some(acc) = point_acc.as_mut() {
        acc.vote_all(&arcs, &PointArcVote { arc_step: params.arc_step });
    }
    if let Some(acc) = line_acc.as_mut() {
        acc.vote_all(&arcs, &LineArcVote { arc_step: params.arc_step });
    }
    out.point_votes = point_acc.clone();
    out.line_votes = line_acc.clone();
    explain(&echoes, point_acc, line_acc, params, &mut out);
    Ok(out)
}

/// How many peaks of each grid are tried per round before giving up.
const CANDIDATES_PER_ROUND: usize = 16;

/// The winner-takes-all loop: the strongest peak of either grid whose support spans
/// `min_positions` becomes a feature, its supporting returns are taken out of both grids (an
/// echo comes from one reflector), and the next round starts on what is left.
fn explain(
    echoes: &[Echo],
    mut point_acc: Option<HoughAccumulator>,
    mut line_acc: Option<HoughAccumulator>,
    params: &SonarVotingParams,
    out: &mut SonarWindow,
) {
    let peak_params = HoughPeakParams {
        min_votes: params.min_votes,
        suppression_radius: [params.suppression_radius; 2],
        max_peaks: CANDIDATES_PER_ROUND,
    };
    let mut free = vec![true; echoes.len()];
    loop {
        let points_full = out.points.len() >= params.max_features;
        let lines_full = out.lines.len() >= params.max_features;
        // (votes, is_line, cell), strongest first; walls before corners on a tie.
        let mut candidates: Vec<(f64, bool, [usize; 2])> = Vec::new();
        if let (Some(acc), false) = (&point_acc, points_full) {
            candidates.extend(acc.peaks(&peak_params).iter().map(|p| (p.votes, false, p.index)));
        }
        if let (Some(acc), false) = (&line_acc, lines_full) {
            candidates.extend(acc.peaks(&peak_params).iter().map(|p| (p.votes, true, p.index)));
        }
        candidates.sort_by(|a, b| b.0.total_cmp(&a.0).then(b.1.cmp(&a.1)).then(a.2.cmp(&b.2)));
        let mut accepted: Option<Vec<usize>> = None;
        for &(votes, is_line, index) in &candidates {
            if is_line {
                let Some(acc) = &line_acc else { continue };
                if let Some((l, used)) = line_feature(echoes, &free, acc, index, votes, params) {
                    out.lines.push(l);
                    accepted = Some(used);
                    break;
                }
            } else {
                let Some(acc) = &point_acc else { continue };
                if let Some((p, used)) = point_feature(echoes, &free, acc, index, votes, params) {
                    out.points.push(p);
                    accepted = Some(used);
                    break;
                }
            }
        }
        let Some(used) = accepted else { break };
        for k in used {
            free[k] = false;
            if let Some(acc) = point_acc.as_mut() {
                vote_point_arc(acc, &echoes[k].arc, params.arc_step, -1.0);
            }
            if let Some(acc) = line_acc.as_mut() {
                vote_line_arc(acc, &echoes[k].arc, params.arc_step, -1.0);
            }
        }
    }
}

fn check_cells(b0: usize, b1: usize, params: &SonarVotingParams, what: &str) -> Result<()> {
    if b0.saturating_mul(b1) > params.max_cells {
        return Err(Error::invalid(format!(
            "the sonar {what} grid would have {b0} × {b1} cells, more than max_cells = {}; use larger cells or a shorter window",
            params.max_cells
        )));
    }
    Ok(())
}

/// An (x, y) grid over every arc, one cell of margin.
fn point_grid(arcs: &[ArcReturn], params: &SonarVotingParams) -> Result<HoughAccumulator> {
    let (mut lo, mut hi) = (Vector2::repeat(f64::INFINITY), Vector2::repeat(f64::NEG_INFINITY));
    for a in arcs {
        let s = a.frame_from_sonar.translation();
        lo = lo.inf(&(s - Vector2::repeat(a.range)));
        hi = hi.sup(&(s + Vector2::repeat(a.range)));
    }
    let w = params.point_cell;
    let bins = |l: f64, h: f64| ((h - l) / w).ceil() as usize + 2;
    let (bx, by) = (bins(lo.x, hi.x), bins(lo.y, hi.y));
    check_cells(bx, by, params, "point")?;
    let ax = HoughAxis::linear(lo.x - w, lo.x - w + bx as f64 * w, bx)?;
    let ay = HoughAxis::linear(lo.y - w, lo.y - w + by as f64 * w, by)?;
    Ok(HoughAccumulator::new(ax, ay))
}

/// A (ρ, α) grid with ρ up to the farthest arc.
fn line_grid(arcs: &[ArcReturn], params: &SonarVotingParams) -> Result<HoughAccumulator> {
    let rho_max = arcs.iter().map(|a| a.frame_from_sonar.translation().norm() + a.range).fold(0.0, f64::max);
    let w = params.rho_cell;
    let bins = (rho_max / w).ceil() as usize + 1;
    check_cells(bins, params.alpha_bins, params, "line")?;
    Ok(HoughAccumulator::new(HoughAxis::linear(0.0, bins as f64 * w, bins)?, HoughAxis::angle(params.alpha_bins)?))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{SonarModel, SonarParams, SonarRing};
    use sensorkit_core::angle::angle_diff;
    use sensorkit_sim::{Polygon, World};

    /// Positions along y = 1 in a 12 × 4 m room, each firing the 24-ring, noise-free.
    fn corridor_positions(n: usize, cov: Matrix3<f64>) -> (World, Vec<SonarPosition>) {
        let room = Polygon::room(
            vec![Point2::new(0.0, 0.0), Point2::new(12.0, 0.0), Point2::new(12.0, 4.0), Point2::new(0.0, 4.0)],
            None,
        );
        let world = World { polygons: vec![room], landmarks: vec![], ceiling_height: None };
        let params = SonarParams::default();
        let model = SonarModel::new(&world, params).unwrap();
        let ring = SonarRing::ring24(0.2);
        let positions = (0..n)
            .map(|i| {
                let pose = Pose2::new(8.0 + 0.3 * i as f64, 1.0, 0.02 * i as f64);
                let readings = ring
                    .robot_from_sonar
                    .iter()
                    .map(|m| SonarReading {
                        sensor_pose: *m,
                        range: model.echo(&pose.compose(m)).map_or(f64::NAN, |e| e.range),
                    })
                    .collect();
                SonarPosition {
                    t: i as f64,
                    world_from_robot: pose,
                    cov,
                    beam_width: params.beam_width,
                    range_min: params.range_min,
                    range_max: params.range_max,
                    range_sigma: params.range_sigma,
                    readings,
                }
            })
            .collect();
        (world, positions)
    }

    #[test]
    fn walls_and_corners_of_a_room_are_found_from_a_few_positions() {
        let (_, positions) = corridor_positions(10, Matrix3::zeros());
        let w = vote_window(&positions, &SonarVotingParams::default()).unwrap();
        let near = |rho: f64, alpha: f64| {
            w.lines.iter().any(|l| (l.line.rho - rho).abs() < 0.05 && angle_diff(l.line.alpha, alpha).abs() < 0.05)
        };
        assert!(near(0.0, -std::f64::consts::FRAC_PI_2) || near(0.0, std::f64::consts::FRAC_PI_2), "y = 0");
        assert!(near(4.0, std::f64::consts::FRAC_PI_2), "the north wall y = 4");
        // The east wall x = 12 is not asserted: the robot drives along its normal, so all its
        // echoes come from one point, (12, 1), which the point model claims first.
        assert!(w.points.iter().any(|p| (p.position - Point2::new(12.0, 4.0)).norm() < 0.05));
    }
}
