//! Drawing an estimated landmark map: points with their 2σ ellipses, lines as the segments of
//! the laser points that lie on them, over the laser points and the robot's path.

use crate::plot::{Color, LegendMark, Style, SvgPlot};
use nalgebra::Vector2;
use sensorkit_core::geometry::{Point2, Segment2};
use sensorkit_core::map::{LandmarkGeometry, LandmarkKind, LandmarkMap};
use sensorkit_core::trajectory::Trajectory;

/// The probability inside a "2σ" ellipse in 2D: `1 − e^{−2}` (χ²₂ = 4).
pub const TWO_SIGMA_2D: f64 = 0.864_664_716_763_387_3;

/// Supporting points further apart than this (m) along a line split it into separate stretches;
/// the longest stretch is drawn, so that an infinite line through a building does not pick up
/// every point of the walls it crosses.
const MAX_GAP: f64 = 0.5;

/// The ends of the longest stretch of `s` (sorted here) without a gap above `gap`; (0, 0) when empty.
fn longest_run(s: &mut [f64], gap: f64) -> (f64, f64) {
    s.sort_by(f64::total_cmp);
    let (mut best, mut start) = ((0.0, 0.0), 0);
    for i in 0..s.len() {
        if i > 0 && s[i] - s[i - 1] > gap {
            start = i;
        }
        if s[i] - s[start] > best.1 - best.0 {
            best = (s[start], s[i]);
        }
    }
    best
}

/// What to draw in [`plot_landmark_map`].
#[derive(Debug, Clone, Copy, Default)]
pub struct MapLayers<'a> {
    /// Laser points in the world frame (drawn first, light grey).
    pub laser_points: &'a [Point2],
    /// The estimated path (blue).
    pub trajectory: Option<&'a Trajectory>,
    /// Dead reckoning for comparison (dashed orange).
    pub dead_reckoning: Option<&'a Trajectory>,
}

/// Draws `map` over `layers`: each point landmark as a red dot with its 2σ ellipse, each line
/// `(ρ, α)` as a blue segment spanned by the laser points within `line_tolerance` metres of it,
/// the longest stretch of them without a gap over 0.5 m (a line without such points is not
/// drawn: it has no extent). Covariances that are not
/// valid get no ellipse.
pub fn plot_landmark_map(plot: &mut SvgPlot, map: &LandmarkMap, layers: &MapLayers<'_>, line_tolerance: f64) {
    if !layers.laser_points.is_empty() {
        plot.add_points(layers.laser_points, 0.6, Style::fill(Color::rgb(170, 170, 170)));
    }
    if let Some(dr) = layers.dead_reckoning {
        let poses: Vec<_> = dr.points.iter().map(|p| p.pose).collect();
        plot.add_path(&poses, Style::stroke(Color::ORANGE).dashed());
        plot.add_legend("dead reckoning", Color::ORANGE);
    }
    if let Some(t) = layers.trajectory {
        plot.add_trajectory(t, 0, TWO_SIGMA_2D, Style::stroke(Color::BLUE));
        plot.add_legend("SLAM path", Color::BLUE);
    }
    for l in map.landmarks() {
        match l.geometry {
            LandmarkGeometry::Point(p) | LandmarkGeometry::Beacon(p) => {
                plot.add_points(&[p], 2.0, Style::fill(Color::RED));
                let _ = plot.add_covariance_ellipse(p, &l.cov, TWO_SIGMA_2D, Style::stroke(Color::RED).with_width(0.8));
            }
            LandmarkGeometry::Line(line) => {
                let n = Vector2::new(line.alpha.cos(), line.alpha.sin());
                let dir = Vector2::new(-n.y, n.x);
                let mut along: Vec<f64> = layers
                    .laser_points
                    .iter()
                    .filter(|p| (n.dot(&p.coords) - line.rho).abs() <= line_tolerance)
                    .map(|p| dir.dot(&p.coords))
                    .collect();
                let (lo, hi) = longest_run(&mut along, MAX_GAP);
                if lo < hi {
                    let foot = n * line.rho;
                    let seg = Segment2::new(Point2::from(foot + dir * lo), Point2::from(foot + dir * hi));
                    plot.add_segment(&seg, Style::stroke(Color::BLUE).with_width(2.0));
                }
            }
        }
    }
    if map.of_kind(LandmarkKind::Line).next().is_some() {
        plot.add_legend("estimated walls", Color::BLUE);
    }
    plot.add_legend_entry("estimated landmarks (2σ)", Style::stroke(Color::RED).with_width(0.8), LegendMark::Ellipse);
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Matrix2;
    use sensorkit_core::geometry::Line2;
    use sensorkit_core::map::Landmark;

    #[test]
    fn a_map_draws_ellipses_for_points_and_segments_for_lines_with_laser_support() {
        let map = LandmarkMap::new(vec![
            Landmark::point(1, Point2::new(2.0, 1.0), Matrix2::new(0.04, 0.0, 0.0, 0.01)),
            Landmark::line(2, Line2::new(3.0, 0.0), Matrix2::new(1e-4, 0.0, 0.0, 1e-5)),
            Landmark::line(3, Line2::new(9.0, 1.0), Matrix2::new(1e-4, 0.0, 0.0, 1e-5)),
        ])
        .unwrap();
        let laser: Vec<Point2> = (0..20).map(|i| Point2::new(3.01, -1.0 + 0.1 * i as f64)).collect();
        let mut plot = SvgPlot::new(300.0, 300.0);
        plot_landmark_map(&mut plot, &map, &MapLayers { laser_points: &laser, ..Default::default() }, 0.05);
        let svg = plot.to_svg();
        // One ellipse (a closed path) and one two-vertex segment: line 3 has no support.
        assert_eq!(svg.matches("Z\"").count(), 1, "{svg}");
        let segments = svg.lines().filter(|l| l.starts_with("<path d=\"M") && l.matches('L').count() == 1).count();
        assert_eq!(segments, 1, "{svg}");
        assert!(svg.contains("estimated landmarks (2σ)") && svg.contains("estimated walls"));
        let (min, max) = plot.bounds();
        assert!(min.y <= -1.0 + 1e-9 && max.y >= 0.9, "{min:?} {max:?}");
    }
}
