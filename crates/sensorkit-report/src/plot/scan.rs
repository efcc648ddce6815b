//! Drawing one laser scan with the lines and corners found in it, in the sensor frame.

use crate::plot::{Color, Style, SvgPlot};
use sensorkit_core::geometry::{Point2, Pose2, Segment2};
use sensorkit_core::scan::LaserScan;

/// A figure of `scan` in its sensor frame: the valid readings as grey dots, the sensor at the
/// origin, each segment in its own colour and the corners as black dots, under `title`.
///
/// ```
/// use sensorkit::geometry::{Point2, Pose2, Segment2};
/// use sensorkit::laser::LaserScan;
/// let scan = LaserScan {
///     angle_min: -0.5, angle_increment: 0.01, range_min: 0.1, range_max: 8.0, ranges: vec![2.0; 101],
///     sensor_pose: Pose2::identity(), range_sigma: None, bearing_sigma: None,
/// };
/// let wall = Segment2::new(Point2::new(1.8, -1.0), Point2::new(1.8, 1.0));
/// let svg = sensorkit::plot::plot_scan_lines("scan 0", &scan, &[wall], &[]).to_svg();
/// assert!(svg.contains("scan 0"));
/// ```
pub fn plot_scan_lines(title: &str, scan: &LaserScan, segments: &[Segment2], corners: &[Point2]) -> SvgPlot {
    let pts: Vec<Point2> = scan.points_in_sensor().points.iter().map(|p| p.point).collect();
    let mut plot = SvgPlot::new(640.0, 480.0);
    plot.set_title(title).add_points(&pts, 1.5, Style::fill(Color::GREY)).add_pose(
        &Pose2::identity(),
        0.3,
        Style::stroke(Color::BLACK),
    );
    for (i, s) in segments.iter().enumerate() {
        plot.add_segment(s, Style::stroke(Color::palette(i)).with_width(2.0));
    }
    plot.add_points(corners, 4.0, Style::fill(Color::BLACK));
    plot
}
