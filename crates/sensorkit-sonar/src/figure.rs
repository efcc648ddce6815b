//! What a figure of a window's votes and features shows, as plain geometry in the world frame
//! (the drawing itself is the report crate's `SvgPlot`).

use super::window::SonarWindow;
use nalgebra::Vector2;
use sensorkit_core::geometry::{Point2, Segment2};

/// The layers of a window's figure, in the world frame.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SonarFigure {
    /// Centres of the point-grid cells with at least 2 returns, in 4 shades of votes (the last
    /// holds the strongest quarter of the range 2 … max).
    pub vote_shades: [Vec<Point2>; 4],
    /// Each wall as a 3 m segment centred on the foot of the perpendicular from the middle of
    /// the robot's path.
    pub walls: Vec<Segment2>,
    /// The corners.
    pub corners: Vec<Point2>,
}

/// The figure of `window`, whose robot positions were `robot` (world frame).
pub fn window_figure(window: &SonarWindow, robot: &[Point2]) -> SonarFigure {
    let mut fig = SonarFigure::default();
    if let Some(acc) = &window.point_votes {
        let [ax, ay] = acc.axes;
        let max = acc.votes().iter().copied().fold(0.0, f64::max).max(2.0);
        for (flat, &v) in acc.votes().iter().enumerate() {
            if v >= 2.0 {
                let level = if max > 2.0 { ((v - 2.0) / (max - 2.0) * 4.0) as usize } else { 3 };
                let (i, j) = (flat / ay.bins, flat % ay.bins);
                let centre = Point2::new(ax.center(i), ay.center(j));
                fig.vote_shades[level.min(3)].push(window.world_from_window.transform_point(&centre));
            }
        }
    }
    let centre = robot.iter().fold(Vector2::zeros(), |a, p| a + p.coords) / robot.len().max(1) as f64;
    let centre = Point2::from(centre);
    fig.walls = window
        .lines
        .iter()
        .map(|l| {
            let foot = l.line.project(&centre);
            let d = Vector2::new(-l.line.alpha.sin(), l.line.alpha.cos()) * 1.5;
            Segment2::new(foot - d, foot + d)
        })
        .collect();
    fig.corners = window.points.iter().map(|p| p.position).collect();
    fig
}
