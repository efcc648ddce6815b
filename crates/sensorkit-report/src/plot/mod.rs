//! Figures as SVG, without dependencies: paths, points, segments, poses, covariance ellipses.
//!
//! Commands write `--plot FILE.svg` figures with it, and the README's figures come from it. The
//! canvas is in world coordinates (metres, y up) with equal scale on both axes; its bounds are
//! the extent of what was added, unless [`SvgPlot::set_bounds`] fixes them. Widths and marker
//! sizes are in pixels ([`Style`]), positions in metres.
//!
//! [`SvgPlot`] is a builder: every `add_*` method returns `&mut Self`, and [`SvgPlot::write`]
//! (or [`SvgPlot::to_svg`]) renders. Non-finite points are dropped, so a plot never holds NaN.
//!
//! ```
//! use sensorkit::geometry::Point2;
//! use sensorkit::plot::{Color, Style, SvgPlot};
//! use nalgebra::Matrix2;
//!
//! let mut plot = SvgPlot::new(600.0, 400.0);
//! plot.set_title("Dead reckoning")
//!     .add_polyline(&[Point2::new(0.0, 0.0), Point2::new(2.0, 1.0)], Style::stroke(Color::BLUE))
//!     .add_covariance_ellipse(Point2::new(2.0, 1.0), &Matrix2::new(0.04, 0.01, 0.01, 0.02), 0.95, Style::stroke(Color::RED))?
//!     .add_legend("odometry", Color::BLUE);
//! let svg = plot.to_svg();
//! assert!(svg.starts_with("<svg") && svg.contains("Dead reckoning"));
//! # Ok::<(), sensorkit::Error>(())
//! ```

mod dead_reckoning;
mod image;
mod landmark_map;
mod render;
mod scan;
mod series;
mod style;
mod ticks;
mod world;

pub use dead_reckoning::{plot_dead_reckoning, plot_simulated_run};
pub use image::ImagePlot;
pub use landmark_map::{plot_landmark_map, MapLayers, TWO_SIGMA_2D};
pub use scan::plot_scan_lines;
pub use series::SeriesPlot;
pub use style::{Color, LegendMark, Style};
pub use world::plot_world;

use nalgebra::{Matrix2, Vector2};
use sensorkit_core::error::{Error, Result};
use sensorkit_core::geometry::{Point2, Pose2, Segment2};
use sensorkit_core::trajectory::Trajectory;
use sensorkit_core::uncertainty::{ConfidenceEllipse, Gaussian};
use std::path::Path;

/// Number of vertices of a drawn ellipse.
const ELLIPSE_VERTICES: usize = 72;

#[derive(Debug, Clone)]
pub(super) enum Shape {
    Polyline {
        points: Vec<Point2>,
        closed: bool,
    },
    Markers {
        points: Vec<Point2>,
        radius_px: f64,
    },
    Text {
        at: Point2,
        text: String,
        size_px: f64,
    },
    /// Many filled quadrilaterals in one style (the cells of a heat map), one SVG path.
    Quads {
        quads: Vec<[Point2; 4]>,
    },
}

#[derive(Debug, Clone)]
pub(super) struct Element {
    pub(super) shape: Shape,
    pub(super) style: Style,
    /// Counts toward the automatic bounds (ellipses and context drawn with
    /// [`SvgPlot::set_autofit`]`(false)` do not; they are clipped to the frame instead).
    pub(super) fit: bool,
}

/// An SVG figure in world coordinates; see the module documentation.
#[derive(Debug, Clone)]
pub struct SvgPlot {
    width_px: f64,
    height_px: f64,
    title: Option<String>,
    bounds: Option<(Point2, Point2)>,
    axes: bool,
    elements: Vec<Element>,
    legend: Vec<(String, Style, LegendMark)>,
    autofit: bool,
}

fn finite(p: &Point2) -> bool {
    p.x.is_finite() && p.y.is_finite()
}

impl SvgPlot {
    /// An empty figure of `width_px` × `height_px` pixels, with axes.
    pub fn new(width_px: f64, height_px: f64) -> Self {
        let w = if width_px.is_finite() && width_px >= 50.0 { width_px } else { 640.0 };
        let h = if height_px.is_finite() && height_px >= 50.0 { height_px } else { 480.0 };
        SvgPlot {
            width_px: w,
            height_px: h,
            title: None,
            bounds: None,
            axes: true,
            elements: Vec::new(),
            legend: Vec::new(),
            autofit: true,
        }
    }

    /// Sets the title written above the figure.
    pub fn set_title(&mut self, title: &str) -> &mut Self {
        self.title = Some(title.to_string());
        self
    }

    /// Fixes the world rectangle shown (corners in metres) instead of the automatic extent.
    /// Ignored when a corner is not finite or the rectangle is empty.
    pub fn set_bounds(&mut self, min: Point2, max: Point2) -> &mut Self {
        if finite(&min) && finite(&max) && max.x > min.x && max.y > min.y {
            self.bounds = Some((min, max));
        }
        self
    }

    /// Draws or hides the axes, ticks and grid (drawn by default).
    pub fn set_axes(&mut self, show: bool) -> &mut Self {
        self.axes = show;
        self
    }

    /// Whether what is added next counts toward the automatic bounds (default `true`). With
    /// `false`, large context (a 200 m ellipse, a far landmark) is drawn but clipped to the
    /// frame, and the frame fits what matters (the paths).
    pub fn set_autofit(&mut self, fit: bool) -> &mut Self {
        self.autofit = fit;
        self
    }

    fn push(&mut self, shape: Shape, style: Style) -> &mut Self {
        self.elements.push(Element { shape, style, fit: self.autofit });
        self
    }

    /// An open path through `points` (a trajectory). Non-finite points are dropped.
    pub fn add_polyline(&mut self, points: &[Point2], style: Style) -> &mut Self {
        let points: Vec<Point2> = points.iter().copied().filter(finite).collect();
        if points.len() < 2 {
            return self;
        }
        self.push(Shape::Polyline { points, closed: false }, style)
    }

    /// A closed polygon through `points`; give the style a fill to shade it.
    pub fn add_polygon(&mut self, points: &[Point2], style: Style) -> &mut Self {
        let points: Vec<Point2> = points.iter().copied().filter(finite).collect();
        if points.len() < 2 {
            return self;
        }
        self.push(Shape::Polyline { points, closed: true }, style)
    }

    /// The path through the positions of `poses`.
    pub fn add_path(&mut self, poses: &[Pose2], style: Style) -> &mut Self {
        let points: Vec<Point2> = poses.iter().map(|p| Point2::new(p.x, p.y)).collect();
        self.add_polyline(&points, style)
    }

    /// Round markers of radius `radius_px` at `points` (filled with the stroke colour unless the
    /// style has a fill).
    pub fn add_points(&mut self, points: &[Point2], radius_px: f64, style: Style) -> &mut Self {
        let points: Vec<Point2> = points.iter().copied().filter(finite).collect();
        if points.is_empty() {
            return self;
        }
        let style = Style { fill: style.fill.or(style.stroke), ..style };
        self.push(Shape::Markers { points, radius_px: radius_px.max(0.1) }, style)
    }

    /// Filled quadrilaterals (the cells of a heat map, corners in order) in one style, written
    /// as one SVG path; quadrilaterals with a non-finite corner are dropped.
    pub fn add_quads(&mut self, quads: &[[Point2; 4]], style: Style) -> &mut Self {
        let quads: Vec<[Point2; 4]> = quads.iter().copied().filter(|q| q.iter().all(finite)).collect();
        if quads.is_empty() {
            return self;
        }
        self.push(Shape::Quads { quads }, style)
    }

    /// One segment.
    pub fn add_segment(&mut self, segment: &Segment2, style: Style) -> &mut Self {
        self.add_polyline(&[segment.start, segment.end], style)
    }

    /// Several segments in the same style (walls, extracted lines).
    pub fn add_segments(&mut self, segments: &[Segment2], style: Style) -> &mut Self {
        for s in segments {
            self.add_segment(s, style);
        }
        self
    }

    /// A pose as a dot and a heading tick `length` metres long.
    pub fn add_pose(&mut self, pose: &Pose2, length: f64, style: Style) -> &mut Self {
        let p = Point2::new(pose.x, pose.y);
        let tip = p + Vector2::new(pose.theta.cos(), pose.theta.sin()) * length;
        self.add_polyline(&[p, tip], style);
        self.add_points(&[p], 1.5 * style.width_px.max(1.0), style)
    }

    /// A confidence ellipse, as returned by [`Gaussian::confidence_ellipse`].
    pub fn add_ellipse(&mut self, ellipse: &ConfidenceEllipse, style: Style) -> &mut Self {
        let points: Vec<Point2> = ellipse.boundary(ELLIPSE_VERTICES).into_iter().map(Point2::from).collect();
        self.add_polygon(&points, style)
    }

    /// The ellipse that holds probability `p` of `N(center, cov)` (for example `p = 0.95`; its
    /// scale is √χ²₂(p) = 2.448σ, not 2σ).
    ///
    /// # Errors
    /// `InvalidInput` or `NotPositiveDefinite` when `cov` is not a finite symmetric positive
    /// semidefinite matrix or `p` is not in (0, 1).
    pub fn add_covariance_ellipse(
        &mut self,
        center: Point2,
        cov: &Matrix2<f64>,
        p: f64,
        style: Style,
    ) -> Result<&mut Self> {
        let ellipse = Gaussian::new(center.coords, *cov)?.confidence_ellipse(p)?;
        Ok(self.add_ellipse(&ellipse, style))
    }

    /// A trajectory: its path, and the confidence ellipse of probability `p` of the x, y
    /// marginal of every `ellipse_every`-th pose that has a covariance (0 for none). For "2σ"
    /// ellipses in 2D pass `p = 1 − e^{−2} = 0.8647` (`uncertainty::chi2::chi2_cdf(4.0, 2.0)`).
    /// Poses whose covariance is not a valid covariance get no ellipse. The ellipses are drawn
    /// in `style` thinned to 0.75 of its width; [`SvgPlot::add_trajectory_styled`] takes their
    /// own style.
    pub fn add_trajectory(&mut self, trajectory: &Trajectory, ellipse_every: usize, p: f64, style: Style) -> &mut Self {
        let ellipse_style = Style { fill: None, width_px: 0.75 * style.width_px, ..style };
        self.add_trajectory_styled(trajectory, ellipse_every, p, style, ellipse_style)
    }

    /// [`SvgPlot::add_trajectory`] with the ellipses in `ellipse_style`. The ellipses do not
    /// count toward the automatic bounds (they are clipped to the frame), so that a run whose
    /// uncertainty grows to hundreds of metres still shows its path at a readable scale.
    pub fn add_trajectory_styled(
        &mut self,
        trajectory: &Trajectory,
        ellipse_every: usize,
        p: f64,
        style: Style,
        ellipse_style: Style,
    ) -> &mut Self {
        let poses: Vec<Pose2> = trajectory.points.iter().map(|q| q.pose).collect();
        self.add_path(&poses, style);
        if ellipse_every == 0 {
            return self;
        }
        let fit = self.autofit;
        self.autofit = false;
        for q in trajectory.points.iter().step_by(ellipse_every) {
            if let Some(c) = q.cov {
                let marginal = Matrix2::new(c[(0, 0)], c[(0, 1)], c[(1, 0)], c[(1, 1)]);
                let _ = self.add_covariance_ellipse(Point2::new(q.pose.x, q.pose.y), &marginal, p, ellipse_style);
            }
        }
        self.autofit = fit;
        self
    }

    /// Text whose lower-left corner is at `at` (metres), `size_px` pixels high; the style's
    /// fill (or stroke) colour is the text colour.
    pub fn add_text(&mut self, at: Point2, text: &str, size_px: f64, style: Style) -> &mut Self {
        if !finite(&at) {
            return self;
        }
        let colour = style.fill.or(style.stroke).unwrap_or(Color::BLACK);
        let style = Style { stroke: None, fill: Some(colour), ..style };
        self.push(Shape::Text { at, text: text.to_string(), size_px: size_px.max(1.0) }, style)
    }

    /// An entry of the legend, a solid line of `colour`. The legend sits right of the frame,
    /// so that it never covers what is drawn.
    pub fn add_legend(&mut self, label: &str, colour: Color) -> &mut Self {
        self.add_legend_entry(label, Style::stroke(colour).with_width(2.0), LegendMark::Line)
    }

    /// An entry of the legend drawn as `mark` in `style` (a dashed line, a dot, an ellipse).
    pub fn add_legend_entry(&mut self, label: &str, style: Style, mark: LegendMark) -> &mut Self {
        self.legend.push((label.to_string(), style, mark));
        self
    }

    /// Appends what `other` draws, except its first `skip` elements, with its legend; the
    /// appended elements count toward the automatic bounds as [`SvgPlot::set_autofit`] says now.
    pub fn merge_from(&mut self, other: &SvgPlot, skip: usize) -> &mut Self {
        let fit = self.autofit;
        self.elements.extend(other.elements.iter().skip(skip).cloned().map(|e| Element { fit, ..e }));
        self.legend.extend(other.legend.iter().cloned());
        self
    }

    /// The world rectangle the figure shows: the fixed bounds, or the extent of every element
    /// padded by 5% (1 m around a single point; the unit square when empty).
    pub fn bounds(&self) -> (Point2, Point2) {
        if let Some(b) = self.bounds {
            return b;
        }
        let mut min = Point2::new(f64::INFINITY, f64::INFINITY);
        let mut max = Point2::new(f64::NEG_INFINITY, f64::NEG_INFINITY);
        let mut grow = |p: &Point2| {
            min = Point2::new(min.x.min(p.x), min.y.min(p.y));
            max = Point2::new(max.x.max(p.x), max.y.max(p.y));
        };
        for e in self.elements.iter().filter(|e| e.fit) {
            match &e.shape {
                Shape::Polyline { points, .. } | Shape::Markers { points, .. } => points.iter().for_each(&mut grow),
                Shape::Text { at, .. } => grow(at),
                Shape::Quads { quads } => quads.iter().flatten().for_each(&mut grow),
            }
        }
        if !(min.x <= max.x) {
            return (Point2::new(-1.0, -1.0), Point2::new(1.0, 1.0));
        }
        let pad = 0.05 * (max.x - min.x).max(max.y - min.y);
        let pad = if pad > 0.0 { pad } else { 1.0 };
        (Point2::new(min.x - pad, min.y - pad), Point2::new(max.x + pad, max.y + pad))
    }

    /// Writes the figure to `path`.
    ///
    /// # Errors
    /// `Io` when the file cannot be written.
    pub fn write(&self, path: &Path) -> Result<()> {
        std::fs::write(path, self.to_svg()).map_err(|source| Error::Io { path: path.into(), source })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn automatic_bounds_hold_every_element_with_padding() {
        let mut plot = SvgPlot::new(300.0, 300.0);
        plot.add_polyline(&[Point2::new(-2.0, 1.0), Point2::new(4.0, 3.0)], Style::default()).add_points(
            &[Point2::new(0.0, -5.0), Point2::new(f64::NAN, 0.0)],
            2.0,
            Style::default(),
        );
        let (min, max) = plot.bounds();
        // Extent x −2..4, y −5..3 (the NaN point is dropped); padding 5% of the larger span 8.
        assert!((min.x + 2.4).abs() < 1e-12 && (min.y + 5.4).abs() < 1e-12);
        assert!((max.x - 4.4).abs() < 1e-12 && (max.y - 3.4).abs() < 1e-12);
        assert!(!plot.to_svg().contains("NaN"));
    }

    #[test]
    fn a_95_percent_ellipse_has_semi_axes_of_2_448_sigma() {
        let mut plot = SvgPlot::new(300.0, 300.0);
        plot.add_covariance_ellipse(Point2::new(1.0, 2.0), &Matrix2::new(4.0, 0.0, 0.0, 1.0), 0.95, Style::default())
            .unwrap();
        let (min, max) = plot.bounds();
        // Semi-axes √5.991·2 = 4.895 along x and √5.991 = 2.448 along y, then 5% padding.
        let pad = 0.05 * 2.0 * 4.895_2;
        assert!((max.x - (1.0 + 4.895_2 + pad)).abs() < 1e-3, "{max:?}");
        assert!((min.y - (2.0 - 2.447_6 - pad)).abs() < 1e-3, "{min:?}");
        let bad =
            plot.add_covariance_ellipse(Point2::origin(), &Matrix2::new(-1.0, 0.0, 0.0, 1.0), 0.95, Style::default());
        assert!(bad.is_err());
    }

    #[test]
    fn a_trajectory_gets_an_ellipse_every_n_poses_with_a_covariance() {
        use nalgebra::Matrix3;
        use sensorkit_core::trajectory::TrajectoryPoint;
        let points = (0..10)
            .map(|i| TrajectoryPoint {
                t: i as f64,
                pose: Pose2::new(i as f64, 0.0, 0.0),
                cov: (i != 6).then(|| Matrix3::identity() * 0.01 * (i + 1) as f64),
            })
            .collect();
        let trajectory = Trajectory::new(points).unwrap();
        let mut plot = SvgPlot::new(300.0, 300.0);
        plot.add_trajectory(&trajectory, 3, 0.95, Style::stroke(Color::BLUE));
        // The path, then ellipses at poses 0, 3 and 9 (pose 6 has no covariance).
        assert_eq!(plot.elements.len(), 1 + 3);
        // The ellipses are clipped, not fitted: the bounds are the path's, x 0..9 padded by 5%.
        let (min, max) = plot.bounds();
        assert!((max.x - 9.45).abs() < 1e-9 && (min.x + 0.45).abs() < 1e-9, "{min:?} {max:?}");
    }

    #[test]
    fn writing_to_a_missing_folder_is_an_io_error() {
        let plot = SvgPlot::new(100.0, 100.0);
        assert!(matches!(plot.write(Path::new("/nonexistent-folder/x.svg")), Err(Error::Io { .. })));
    }
}
