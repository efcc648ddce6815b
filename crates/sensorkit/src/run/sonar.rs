//! The main job's sonar: the ring's records voted in windows of positions for corners and walls,
//! scored against the simulated world, and one window's vote space for the report.

use crate::geometry::{Point2, Pose2, Segment2};
use crate::log::Stamped;
use crate::odometry::DeadReckoningParams;
use crate::report::{SonarFigure, VoteGrid};
use crate::sim::World;
use crate::sonar::{
    evaluate_windows, sonar_log, vote_window, FeatureTolerances, PrecisionRecall, SonarVotingParams, WindowScore,
};
use crate::trajectory::Trajectory;
use crate::Result;
use nalgebra::Vector2;
use serde_json::{json, Value};

/// Sonar records (positions) per window: 15 s of a ring firing at 2 Hz.
pub const SONAR_WINDOW: usize = 30;
/// At most this many windows are scored, spread over the run.
const MAX_SCORED_WINDOWS: usize = 12;

/// What the run's sonar gives: the scores (with a world and truth), the figure, the summary.
#[derive(Debug, Clone)]
pub struct SonarPart {
    /// Precision and recall of corners and walls over the scored windows.
    pub score: Option<WindowScore>,
    /// One window's votes and features.
    pub figure: Option<SonarFigure>,
    /// Positions (sonar records) in the log.
    pub positions: usize,
    /// Where the positions' poses come from: "EKF-SLAM estimate" or "dead reckoning".
    pub poses: &'static str,
}

fn pr_json(p: &PrecisionRecall) -> Value {
    json!({"found": p.found, "correct": p.correct, "observable": p.observable, "recalled": p.recalled,
           "precision": p.precision(), "recall": p.recall()})
}

impl SonarPart {
    /// The `sonar` object of `summary.json`.
    pub fn summary(&self) -> Value {
        let mut s = json!({"positions": self.positions, "window_positions": SONAR_WINDOW, "poses": self.poses});
        if let Some(w) = &self.score {
            s["windows_scored"] = json!(w.windows);
            s["corners"] = pr_json(&w.corners);
            s["walls"] = pr_json(&w.walls);
            s["tolerances"] = json!({"corner_m": 0.1, "wall_rho_m": 0.1, "wall_alpha_deg": 5.0});
        }
        s
    }

    /// Rows of the report's table.
    pub fn rows(&self) -> Vec<(String, String)> {
        let pct = |v: f64| format!("{:.0} %", 100.0 * v);
        let Some(w) = &self.score else { return vec![] };
        vec![
            (
                "sonar corners: precision / recall".into(),
                format!("{} / {}", pct(w.corners.precision()), pct(w.corners.recall())),
            ),
            (
                "sonar walls: precision / recall".into(),
                format!("{} / {}", pct(w.walls.precision()), pct(w.walls.recall())),
            ),
        ]
    }
}

/// Votes the log's sonar records and, with `world` and `truth`, scores windows of
/// [`SONAR_WINDOW`] positions (`sonar::evaluate_windows`). `None` when the log has fewer sonar
/// records than a window.
///
/// The positions are the run's `estimate` (the SLAM poses and covariances at the records' times)
/// when it has them, else dead reckoning. A window's walls are only as straight as its poses: on
/// the office, dead reckoning bends 15 s of path enough that most walls, voted from true wall
/// echoes, land more than 10 cm or 5° off (wall precision 0.18–0.30); voted at the estimate they
/// are where the walls are (seeds 1–4: walls P 0.42–0.50, R 0.48–0.54; corners P 0.86–0.90,
/// R 0.58–0.61, from P 0.65–0.79, R 0.44–0.53).
///
/// The figure is the window a third into the run, moved by dead reckoning's error at its first
/// position when there is truth (as the scoring does), so that it lies over the true world.
///
/// # Errors
/// The errors of dead reckoning and of the sonar crate's voting and scoring.
pub fn sonar_part(
    records: &[Stamped],
    world: Option<&World>,
    truth: Option<&Trajectory>,
    estimate: Option<&Trajectory>,
    ring: &str,
) -> Result<Option<SonarPart>> {
    let mut log = sonar_log(records, &DeadReckoningParams::default())?;
    let mut at_estimate = 0;
    for p in log.positions.iter_mut() {
        if let Some(tp) = estimate.and_then(|e| e.nearest_index(p.t, 1e-6).map(|i| &e.points[i])) {
            p.world_from_robot = tp.pose;
            p.cov = tp.cov.unwrap_or(p.cov);
            at_estimate += 1;
        }
    }
    let poses = if at_estimate == log.positions.len() { "EKF-SLAM estimate" } else { "dead reckoning" };
    let n = log.positions.len();
    if n < SONAR_WINDOW || !log.has_odometry {
        return Ok(None);
    }
    let params = SonarVotingParams::default();
    let score = match (world, truth) {
        (Some(w), Some(t)) => evaluate_windows(
            &log.positions,
            t,
            w,
            &[SONAR_WINDOW],
            MAX_SCORED_WINDOWS,
            &params,
            &FeatureTolerances::default(),
        )?
        .pop(),
        _ => None,
    };
    let start = (n / 3).min(n - SONAR_WINDOW);
    let positions = &log.positions[start..start + SONAR_WINDOW];
    let window = vote_window(positions, &params)?;
    let first = &positions[0];
    let correction = truth
        .and_then(|t| t.pose_at(first.t))
        .map_or(Pose2::identity(), |tp| tp.compose(&first.world_from_robot.inverse()));
    let place = |p: &Point2| correction.transform_point(p);
    let path: Vec<Point2> =
        positions.iter().map(|p| place(&Point2::new(p.world_from_robot.x, p.world_from_robot.y))).collect();
    let centre = Point2::from(path.iter().fold(Vector2::zeros(), |a, p| a + p.coords) / path.len() as f64);
    let walls = window
        .lines
        .iter()
        .map(|l| {
            let line = l.line.transform(&correction);
            let (foot, d) = (line.project(&centre), Vector2::new(-line.alpha.sin(), line.alpha.cos()) * 2.0);
            Segment2::new(foot - d, foot + d)
        })
        .collect();
    let votes = window.point_votes.as_ref().map_or(VoteGrid::default(), |acc| {
        let [ax, ay] = acc.axes;
        let mut values = vec![0.0; ax.bins * ay.bins];
        for j in 0..ay.bins {
            for i in 0..ax.bins {
                values[j * ax.bins + i] = acc.get(i, j);
            }
        }
        VoteGrid {
            world_from_grid: correction.compose(&window.world_from_window),
            first: [ax.center(0), ay.center(0)],
            cell: [ax.width(), ay.width()],
            nx: ax.bins,
            ny: ay.bins,
            values,
        }
    });
    let figure = SonarFigure {
        t: (window.t_start, window.t_end),
        votes,
        corners: window.points.iter().map(|p| place(&p.position)).collect(),
        walls,
        path,
        ring: ring.to_string(),
        poses: poses.to_string(),
    };
    Ok(Some(SonarPart { score, figure: Some(figure), positions: n, poses }))
}
