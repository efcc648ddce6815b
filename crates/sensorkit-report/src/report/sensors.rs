//! The report's sonar and camera figures, from plain data: the sonar vote space with the
//! features found, and one camera frame with its vertical edges and their bearing rays.

use super::run::RunFigures;
use crate::plot::{plot_world, Color, ImagePlot, LegendMark, Style, SvgPlot};
use nalgebra::Vector2;
use sensorkit_core::geometry::{Point2, Pose2, Segment2};

/// A grid of vote counts laid in a frame: cell `(i, j)` is centred at `first + (i, j) · cell`
/// in the frame `world_from_grid`, and holds `values[j · nx + i]`.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct VoteGrid {
    /// The frame of the grid.
    pub world_from_grid: Pose2,
    /// Centre of cell (0, 0) in the grid frame (m).
    pub first: [f64; 2],
    /// Cell size along x and y (m).
    pub cell: [f64; 2],
    /// Cells along x.
    pub nx: usize,
    /// Cells along y.
    pub ny: usize,
    /// Votes, row `j` after row `j − 1`.
    pub values: Vec<f64>,
}

/// One window of sonar returns: its point votes and the corners and walls found.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SonarFigure {
    /// Time span of the window (s).
    pub t: (f64, f64),
    /// The point votes (returns through each cell).
    pub votes: VoteGrid,
    /// Corners found (world frame).
    pub corners: Vec<Point2>,
    /// Walls found, drawn as segments near the robot (world frame).
    pub walls: Vec<Segment2>,
    /// The robot's positions in the window, at the poses the returns were voted from.
    pub path: Vec<Point2>,
    /// Where those poses come from, for the legend ("EKF-SLAM estimate", "dead reckoning").
    pub poses: String,
    /// The sonar ring's name, e.g. "Pioneer 16-sonar ring".
    pub ring: String,
}

/// One camera frame, its vertical edges and the true corners in view.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct CameraFigure {
    /// Time of the frame (s).
    pub t: f64,
    /// Image width and height (px).
    pub size: [usize; 2],
    /// Gray levels, row by row from the top.
    pub pixels: Vec<u8>,
    /// Each vertical edge: its polyline in the image (px), bearing and σ (rad).
    pub edges: Vec<(Vec<[f64; 2]>, f64, f64)>,
    /// The true camera pose.
    pub world_from_camera: Pose2,
    /// The true corners in view (world frame).
    pub corners: Vec<Point2>,
    /// Bearings of the left and right image borders (rad).
    pub field_of_view: (f64, f64),
}

const VOTE_LEVELS: [Color; 5] = [
    Color::rgb(255, 237, 160),
    Color::rgb(254, 178, 76),
    Color::rgb(253, 141, 60),
    Color::rgb(227, 26, 28),
    Color::rgb(128, 0, 38),
];

/// The sonar vote space over the true world, with the corners and walls found.
pub(super) fn sonar_plot(f: &RunFigures) -> Option<(SvgPlot, String)> {
    let s = f.sonar.as_ref()?;
    let g = &s.votes;
    let mut plot = SvgPlot::new(1100.0, 700.0);
    plot.set_title(&format!("Sonar votes for corners, t = {:.0} … {:.0} s", s.t.0, s.t.1));
    if let Some(w) = f.world {
        plot.set_autofit(false);
        plot_world(&mut plot, w);
        plot.set_autofit(true);
    }
    let max = g.values.iter().copied().fold(0.0, f64::max);
    let (lo, n) = (2.0, VOTE_LEVELS.len() as f64);
    let step = ((max - lo) / n).max(1.0);
    let (hx, hy) = (0.5 * g.cell[0], 0.5 * g.cell[1]);
    let at = |x: f64, y: f64| g.world_from_grid.transform_point(&Point2::new(x, y));
    for (k, colour) in VOTE_LEVELS.iter().enumerate() {
        let (a, b) = (lo + step * k as f64, lo + step * (k + 1) as f64);
        let last = k + 1 == VOTE_LEVELS.len();
        let mut quads = Vec::new();
        for j in 0..g.ny {
            for i in 0..g.nx {
                let v = g.values.get(j * g.nx + i).copied().unwrap_or(0.0);
                if v >= a && (v < b || last) {
                    let (x, y) = (g.first[0] + i as f64 * g.cell[0], g.first[1] + j as f64 * g.cell[1]);
                    quads.push([at(x - hx, y - hy), at(x + hx, y - hy), at(x + hx, y + hy), at(x - hx, y + hy)]);
                }
            }
        }
        let style = Style::fill(*colour).with_opacity(0.85);
        plot.add_quads(&quads, style);
        let label = if last { format!("≥ {a:.0} returns") } else { format!("{a:.0}–{:.0} returns", b - 1.0) };
        plot.add_legend_entry(&format!("votes: {label}"), style, LegendMark::Patch);
    }
    plot.add_polyline(&s.path, Style::stroke(Color::BLUE).with_width(2.0))
        .add_segments(&s.walls, Style::stroke(Color::GREEN).with_width(3.0))
        .add_points(&s.corners, 4.5, Style::fill(Color::PURPLE))
        .add_legend(&format!("robot ({})", s.poses), Color::BLUE)
        .add_legend("walls found", Color::GREEN)
        .add_legend_entry("corners found", Style::fill(Color::PURPLE), LegendMark::Dot)
        .add_legend("true walls", Color::rgb(64, 64, 64));
    let caption = format!(
        "Every echo of the {} votes for all points on its 25° arc, from the robot's {} pose; look for the \
         dark cells where arcs from many positions cross: the true corners. Purple dots are the corners found, \
         green lines the walls (each tangent to the arcs of its returns).",
        s.ring, s.poses
    );
    Some((plot, caption))
}

/// One camera frame with its vertical edges, and a top view of their bearing rays.
pub(super) fn camera_plots(f: &RunFigures) -> Option<(Vec<String>, String)> {
    let c = f.camera.as_ref()?;
    let mut image = ImagePlot::new(c.size[0], c.size[1], &c.pixels).ok()?;
    image.set_title(&format!("Camera frame at t = {:.0} s with its vertical edges", c.t));
    let edge = Style::stroke(Color::RED).with_width(2.0);
    for (polyline, _, _) in &c.edges {
        image.add_polyline(polyline, edge);
    }
    image.add_legend_entry("vertical edge", edge, LegendMark::Line);

    let mut top = SvgPlot::new(620.0, 560.0);
    top.set_title("Top view: edge bearings against the true corners");
    let origin = Point2::new(c.world_from_camera.x, c.world_from_camera.y);
    let reach = c.corners.iter().map(|p| (p - origin).norm()).fold(4.0, f64::max) + 1.0;
    let ray = |b: f64| {
        let a = c.world_from_camera.theta + b;
        Segment2::new(origin, origin + Vector2::new(a.cos(), a.sin()) * reach)
    };
    top.set_bounds(origin - Vector2::new(reach, reach), origin + Vector2::new(reach, reach));
    if let Some(w) = f.world {
        plot_world(&mut top, w);
    }
    let fov = Style::stroke(Color::GREY).with_width(1.0).dashed();
    top.add_segments(&[ray(c.field_of_view.0), ray(c.field_of_view.1)], fov);
    let rays: Vec<Segment2> = c.edges.iter().map(|e| ray(e.1)).collect();
    top.add_segments(&rays, Style::stroke(Color::RED).with_width(1.2))
        .add_points(&c.corners, 4.5, Style::fill(Color::BLUE))
        .add_pose(&c.world_from_camera, 0.6, Style::stroke(Color::BLACK).with_width(2.0))
        .add_legend_entry("field of view", fov, LegendMark::Line)
        .add_legend("edge bearing", Color::RED)
        .add_legend_entry("true corner in view", Style::fill(Color::BLUE), LegendMark::Dot)
        .add_legend("camera (true pose)", Color::BLACK);
    let caption = "Canny edges voted by a Hough transform near vertical give one bearing per image column \
                   (red); on the top view each bearing ray should pass through a true corner (blue dot).";
    Some((vec![image.to_svg(2.0), top.to_svg()], caption.to_string()))
}
