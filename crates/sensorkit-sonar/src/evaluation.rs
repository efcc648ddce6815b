//! Scoring sonar features against a simulated world: precision and recall of corners and
//! walls as a function of the number of robot positions in the window.
//!
//! - A found corner is correct when a true corner of the world lies within `corner_m`; a found
//!   wall when a true wall line has |Δρ| < `rho_m` and |Δα| < `alpha_rad`.
//! - Recall counts the true features that the sonars could have seen in the window: those that
//!   gave at least one (noise-free) first echo from the true poses, by the cone model. A
//!   feature that never answered cannot be found, and is not held against the voting.
//! - Features are scored as a local map: each window's features are moved by the error of
//!   dead reckoning at the window's first position (true pose ∘ dead-reckoned pose⁻¹), so that
//!   the drift accumulated before the window, which is for SLAM to correct, is not counted;
//!   the drift within the window is.
//! - Counts are summed over the windows (micro-averages).

use super::model::{Reflector, SonarModel};
use super::params::SonarParams;
use super::window::{vote_window, SonarPosition, SonarVotingParams, SonarWindow};
use sensorkit_core::angle::angle_diff;
use sensorkit_core::error::{Error, Result};
use sensorkit_core::geometry::{Line2, Point2, Pose2};
use sensorkit_core::trajectory::Trajectory;
use sensorkit_sim::World;

/// Matching tolerances.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FeatureTolerances {
    /// Corner distance (m). Default 0.1.
    pub corner_m: f64,
    /// Wall |Δρ| (m). Default 0.1.
    pub rho_m: f64,
    /// Wall |Δα| (rad). Default 5°.
    pub alpha_rad: f64,
}

impl Default for FeatureTolerances {
    fn default() -> Self {
        FeatureTolerances { corner_m: 0.1, rho_m: 0.1, alpha_rad: 5f64.to_radians() }
    }
}

/// Counts for one kind of feature.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct PrecisionRecall {
    /// Features found.
    pub found: usize,
    /// Found features that match a true one.
    pub correct: usize,
    /// True features that echoed in the window.
    pub observable: usize,
    /// Observable features matched by a found one.
    pub recalled: usize,
}

impl PrecisionRecall {
    /// correct / found (1 when nothing was found: no false feature).
    pub fn precision(&self) -> f64 {
        if self.found == 0 {
            1.0
        } else {
            self.correct as f64 / self.found as f64
        }
    }

    /// recalled / observable (0 when nothing was observable).
    pub fn recall(&self) -> f64 {
        if self.observable == 0 {
            0.0
        } else {
            self.recalled as f64 / self.observable as f64
        }
    }

    fn add(&mut self, o: PrecisionRecall) {
        self.found += o.found;
        self.correct += o.correct;
        self.observable += o.observable;
        self.recalled += o.recalled;
    }
}

/// The scores of windows of one size.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WindowScore {
    /// Positions per window.
    pub positions: usize,
    /// Windows scored.
    pub windows: usize,
    /// Corners (point model).
    pub corners: PrecisionRecall,
    /// Walls (line model).
    pub walls: PrecisionRecall,
}

/// Lines closer than this (m, rad) are the same infinite line (collinear walls).
const SAME_LINE_TOL: f64 = 1e-6;

fn wall_line(world: &World, polygon: usize, edge: usize) -> Option<Line2> {
    world.polygons.get(polygon)?.edges().get(edge)?.line()
}

/// Scores one window against the world, with the true poses of its positions.
pub fn score_window(
    window: &SonarWindow,
    positions: &[SonarPosition],
    truth: &[Pose2],
    world: &World,
    tol: &FeatureTolerances,
) -> Result<(PrecisionRecall, PrecisionRecall)> {
    if truth.len() != positions.len() {
        return Err(Error::invalid(format!("{} true poses for {} positions", truth.len(), positions.len())));
    }
    let corners: Vec<Point2> = world.corners().iter().map(|c| c.position).collect();
    let lines: Vec<Line2> = world.walls().iter().map(|w| w.line).collect();
    let same_line = |a: &Line2, b: &Line2, rho: f64, alpha: f64| {
        (a.rho - b.rho).abs() < rho && angle_diff(a.alpha, b.alpha).abs() < alpha
    };
    let (mut seen_c, mut seen_l): (Vec<Point2>, Vec<Line2>) = (Vec::new(), Vec::new());
    for (p, pose) in positions.iter().zip(truth) {
        let params =
            SonarParams { beam_width: p.beam_width, range_min: p.range_min, range_max: p.range_max, range_sigma: 0.0 };
        let model = SonarModel::new(world, params)?;
        for r in &p.readings {
            match model.echo(&pose.compose(&r.sensor_pose)).map(|e| e.reflector) {
                Some(Reflector::Corner(i)) => {
                    if let Some(&c) = corners.get(i) {
                        if !seen_c.iter().any(|s| (s - c).norm() < SAME_LINE_TOL) {
                            seen_c.push(c);
                        }
                    }
                }
                Some(Reflector::Wall { polygon, edge }) => {
                    if let Some(l) = wall_line(world, polygon, edge) {
                        if !seen_l.iter().any(|s| same_line(s, &l, SAME_LINE_TOL, SAME_LINE_TOL)) {
                            seen_l.push(l);
                        }
                    }
                }
                _ => {}
            }
        }
    }
    let near_c = |p: &Point2, c: &Point2| (p - c).norm() < tol.corner_m;
    let pc = PrecisionRecall {
        found: window.points.len(),
        correct: window.points.iter().filter(|f| corners.iter().any(|c| near_c(&f.position, c))).count(),
        observable: seen_c.len(),
        recalled: seen_c.iter().filter(|c| window.points.iter().any(|f| near_c(&f.position, c))).count(),
    };
    let pl = PrecisionRecall {
        found: window.lines.len(),
        correct: window
            .lines
            .iter()
            .filter(|f| lines.iter().any(|l| same_line(&f.line, l, tol.rho_m, tol.alpha_rad)))
            .count(),
        observable: seen_l.len(),
        recalled: seen_l
            .iter()
            .filter(|l| window.lines.iter().any(|f| same_line(&f.line, l, tol.rho_m, tol.alpha_rad)))
            .count(),
    };
    Ok((pc, pl))
}

/// Precision and recall for windows of each size in `sizes`: at most `max_windows` windows
/// of consecutive positions per size, spread evenly over the log, each voted with `params`
/// and scored against `world` with the true poses of `truth`.
///
/// # Errors
/// `InvalidInput` when a size is 0 or larger than the number of positions, when `truth` does
/// not cover a position's time, and the errors of [`vote_window`].
pub fn evaluate_windows(
    positions: &[SonarPosition],
    truth: &Trajectory,
    world: &World,
    sizes: &[usize],
    max_windows: usize,
    params: &SonarVotingParams,
    tol: &FeatureTolerances,
) -> Result<Vec<WindowScore>> {
    let true_poses: Vec<Pose2> = positions
        .iter()
        .map(|p| truth.pose_at(p.t).ok_or_else(|| Error::invalid(format!("no true pose at t = {}", p.t))))
        .collect::<Result<_>>()?;
    let mut out = Vec::new();
    for &n in sizes {
        if n == 0 || n > positions.len() {
            return Err(Error::invalid(format!("window of {n} positions for {} positions", positions.len())));
        }
        let count = positions.len() / n;
        let take = count.min(max_windows.max(1));
        let mut score =
            WindowScore { positions: n, windows: take, corners: Default::default(), walls: Default::default() };
        for k in 0..take {
            let start = (k * count / take) * n;
            let (pos, tru) = (&positions[start..start + n], &true_poses[start..start + n]);
            let mut w = vote_window(pos, params)?;
            let correction = tru[0].compose(&pos[0].world_from_robot.inverse());
            for p in &mut w.points {
                p.position = correction.transform_point(&p.position);
            }
            for l in &mut w.lines {
                l.line = l.line.transform(&correction);
            }
            let (c, l) = score_window(&w, pos, tru, world, tol)?;
            score.corners.add(c);
            score.walls.add(l);
        }
        out.push(score);
    }
    Ok(out)
}
