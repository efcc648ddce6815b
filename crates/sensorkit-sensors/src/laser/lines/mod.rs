//! Line extraction from 2D laser scans by five methods, with one result type.
//!
//! Lines are the main landmarks of indoor SLAM. Every method here returns the same
//! [`LineExtraction`]: segments in Hessian normal form with the 2×2 covariance of (ρ, α)
//! propagated from the point noise ([`fit::fit_line`]), endpoints projected onto the line, the
//! beam indices of the supporting points, and a count of why the other readings were dropped.
//!
//! All methods share one pipeline:
//! 1. [`prepare`]: valid points in beam order; single spurious points between two neighbours
//!    that agree are dropped; breakpoints at range jumps (adaptive, after Borges & Aldon 2004)
//!    cut the scan into clusters; a 360° scan is rotated to start at a breakpoint, or marked as
//!    a closed loop when it has none.
//! 2. The method proposes sets of supporting points: [`split_merge`], [`incremental`],
//!    [`regression`], [`ransac`], [`hough`].
//! 3. [`build`]: total-least-squares fit with covariance, pruning of short segments, and the
//!    merge of the two segments that meet at the seam of a closed 360° loop.
//!
//! Thresholds are in metres and radians and scale with the scan's range noise and beam
//! spacing, so that the defaults work for a SICK LMS200 at 1° as for a Hokuyo UTM-30LX.
//!
//! ```
//! use sensorkit::laser::{LaserPreset, LmsStep};
//! use sensorkit::laser::lines::{extract_lines, LineExtractionParams, LineMethod};
//! use sensorkit::geometry::Pose2;
//!
//! // A wall 2 m ahead, x = 2, seen by an LMS200 over ±45°.
//! let preset = LaserPreset::sick_lms200(LmsStep::HalfDegree);
//! let ranges = (0..preset.beams)
//!     .map(|i| {
//!         let phi = preset.angle_min + i as f64 * preset.angle_increment;
//!         if phi.abs() < 0.785 { 2.0 / phi.cos() } else { f64::NAN }
//!     })
//!     .collect();
//! let scan = preset.scan(ranges, Pose2::identity());
//! let params = LineExtractionParams { method: LineMethod::SplitAndMerge(Default::default()), ..Default::default() };
//! let result = extract_lines(&scan, &params);
//! assert_eq!(result.segments.len(), 1);
//! assert!((result.segments[0].line.rho - 2.0).abs() < 1e-9);
//! ```

pub mod build;
pub mod fit;
pub mod hough;
pub mod incremental;
pub mod prepare;
pub mod ransac;
pub mod regression;
pub mod split_merge;

use nalgebra::Matrix2;
use sensorkit_core::geometry::{Line2, Point2};
use sensorkit_core::scan::{LaserScan, ScanPoints};

/// One extracted line segment.
#[derive(Debug, Clone, PartialEq)]
pub struct LineSegment {
    /// The line `x cos α + y sin α = ρ`, ρ ≥ 0, in the frame of the points.
    pub line: Line2,
    /// Covariance over (ρ, α), from the point covariances.
    pub cov: Matrix2<f64>,
    /// The first supporting point (in scan order) projected onto the line.
    pub start: Point2,
    /// The last supporting point projected onto the line.
    pub end: Point2,
    /// Beam indices of the supporting points, in scan order (across the seam of a 360° scan
    /// they continue from the last beam to the first).
    pub indices: Vec<usize>,
    /// Root-mean-square distance of the supporting points to the line (m).
    pub rms_residual: f64,
}

impl LineSegment {
    /// Length of the segment (m).
    pub fn length(&self) -> f64 {
        (self.end - self.start).norm()
    }
}

/// Why readings did not become part of a segment. Every reading is counted once:
/// `ranges.len() = invalid + no_return + too_close + isolated + unsupported + pruned + Σ segment points`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct DropDiagnostics {
    /// Invalid readings (NaN, zero, negative, below `range_min`).
    pub invalid: usize,
    /// Readings without a return (above `range_max`, +∞).
    pub no_return: usize,
    /// Too-close readings (−∞).
    pub too_close: usize,
    /// Single points far from both neighbours, which agree with each other (spurious returns).
    pub isolated: usize,
    /// Points that the method assigned to no candidate line (clutter, outliers, tiny clusters).
    pub unsupported: usize,
    /// Points of candidate segments that were too short or had too few points.
    pub pruned: usize,
}

/// The result of a line extraction.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct LineExtraction {
    /// The segments, in scan order of their first point.
    pub segments: Vec<LineSegment>,
    /// Where the other readings went.
    pub dropped: DropDiagnostics,
}

pub use hough::HoughLineParams;
pub use incremental::IncrementalParams;
pub use ransac::RansacLineParams;
pub use regression::RegressionParams;
pub use split_merge::SplitMergeParams;

/// The line extraction method, with its own parameters (the shared ones are in
/// [`LineExtractionParams`]). Default: split-and-merge with [`SplitMergeParams::default`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LineMethod {
    /// Recursive split at the farthest point, then merge (the course's method).
    SplitAndMerge(SplitMergeParams),
    /// Line tracking: grow a line point by point while the next point fits.
    Incremental(IncrementalParams),
    /// Sliding-window line fits clustered in (ρ, α).
    Regression(RegressionParams),
    /// Sequential RANSAC with least-squares refit.
    Ransac(RansacLineParams),
    /// Hough transform on the points with segment recovery.
    Hough(HoughLineParams),
}

impl Default for LineMethod {
    fn default() -> Self {
        LineMethod::SplitAndMerge(SplitMergeParams::default())
    }
}

impl LineMethod {
    /// The command-line names of the methods, in the order of the course.
    pub const NAMES: [&'static str; 5] = ["split-merge", "incremental", "regression", "ransac", "hough"];

    /// All methods with their default parameters, in the order of the course.
    pub fn all() -> [LineMethod; 5] {
        [
            LineMethod::SplitAndMerge(Default::default()),
            LineMethod::Incremental(Default::default()),
            LineMethod::Regression(Default::default()),
            LineMethod::Ransac(Default::default()),
            LineMethod::Hough(Default::default()),
        ]
    }

    /// The command-line name: `split-merge`, `incremental`, `regression`, `ransac`, `hough`.
    pub fn name(&self) -> &'static str {
        let k = match self {
            LineMethod::SplitAndMerge(_) => 0,
            LineMethod::Incremental(_) => 1,
            LineMethod::Regression(_) => 2,
            LineMethod::Ransac(_) => 3,
            LineMethod::Hough(_) => 4,
        };
        LineMethod::NAMES[k]
    }

    /// The method of a command-line name, with its default parameters.
    pub fn from_name(name: &str) -> Option<Self> {
        LineMethod::all().into_iter().find(|m| m.name() == name)
    }
}

/// Parameters of a line extraction: the method with its own parameters, and the ones all
/// methods share (the preparation of the points and the pruning of the segments).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LineExtractionParams {
    /// The method and its parameters. Default split-and-merge with its defaults.
    pub method: LineMethod,
    /// Largest distance of a point from its line (m): the course's error_max. The threshold used is
    /// `max(error_max, error_sigmas · σ_range)`. Default 0.05 m.
    pub error_max: f64,
    /// See `error_max`. Default 4.
    pub error_sigmas: f64,
    /// Grazing angle λ of the adaptive breakpoint rule (rad): consecutive points further apart
    /// than `r sin Δφ / sin(λ − Δφ) + breakpoint_sigmas · σ_range` start a new cluster. Default 10°.
    pub breakpoint_lambda: f64,
    /// See `breakpoint_lambda`. Default 3.
    pub breakpoint_sigmas: f64,
    /// Gaps between consecutive points up to this (m) never break, so that walls seen at a
    /// grazing angle stay whole. Default 0.1 m.
    pub breakpoint_min_gap: f64,
    /// Drop single points that jump away from both neighbours while the neighbours agree.
    /// Default true.
    pub remove_isolated: bool,
    /// At most this many points of other surfaces (spurious returns) may interrupt a segment:
    /// split-and-merge merges across them, and the runs of RANSAC and Hough inliers bridge them.
    /// Default 2.
    pub max_skipped: usize,
    /// Fewest supporting points of a segment. Default 6.
    pub min_points: usize,
    /// Shortest segment (m). Default 0.15 m.
    pub min_length: f64,
    /// Largest standard deviation of α (rad) of a kept segment: a segment whose orientation the
    /// points do not fix to better than this (short, far, few points) is pruned. Default 1.25°.
    pub max_alpha_sigma: f64,
    /// Largest standard deviation of ρ (m) of a kept segment, for the same reason: short
    /// segments far from the foot of the perpendicular have a poorly known ρ. Default 0.035 m.
    pub max_rho_sigma: f64,
    /// End points of a segment farther than `trim_fraction · threshold` from its fitted line are
    /// trimmed (counted as unsupported). Default 0.6 (3σ at the default 4σ threshold).
    pub trim_fraction: f64,
}

impl Default for LineExtractionParams {
    fn default() -> Self {
        LineExtractionParams {
            method: LineMethod::default(),
            error_max: 0.05,
            error_sigmas: 4.0,
            breakpoint_lambda: 10f64.to_radians(),
            breakpoint_sigmas: 3.0,
            breakpoint_min_gap: 0.1,
            remove_isolated: true,
            max_skipped: 2,
            min_points: 6,
            min_length: 0.15,
            max_alpha_sigma: 1.25f64.to_radians(),
            max_rho_sigma: 0.035,
            trim_fraction: 0.6,
        }
    }
}

impl LineExtractionParams {
    /// The distance threshold `max(error_max, error_sigmas · σ)` for range noise σ (m).
    pub fn distance_threshold(&self, range_sigma: f64) -> f64 {
        self.error_max.max(self.error_sigmas * range_sigma)
    }
}

/// Extracts line segments from a scan, in the sensor frame, with `params.method`.
pub fn extract_lines(scan: &LaserScan, params: &LineExtractionParams) -> LineExtraction {
    extract_lines_from_points(&scan.points_in_sensor(), params)
}

/// Extracts line segments from points already converted (in any frame; the lines are in it),
/// as [`extract_lines`] does after converting the scan's ranges in the sensor frame.
pub fn extract_lines_from_points(points: &ScanPoints, params: &LineExtractionParams) -> LineExtraction {
    let prep = prepare::prepare(points, params);
    let candidates = match &params.method {
        LineMethod::SplitAndMerge(m) => split_merge::candidates(&prep, params, m),
        LineMethod::Incremental(m) => incremental::candidates(&prep, m),
        LineMethod::Regression(m) => regression::candidates(&prep, m),
        LineMethod::Ransac(m) => ransac::candidates(&prep, params, m),
        LineMethod::Hough(m) => hough::candidates(&prep, params, m),
    };
    build::build(points, &prep, candidates, params)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::laser::{LaserPreset, LmsStep};
    use sensorkit_core::geometry::Pose2;

    #[test]
    fn each_method_carries_its_own_parameters_and_round_trips_by_name() {
        for m in LineMethod::all() {
            assert_eq!(LineMethod::from_name(m.name()), Some(m));
        }
        assert_eq!(LineMethod::from_name("nope"), None);
        assert_eq!(LineExtractionParams::default().method, LineMethod::SplitAndMerge(SplitMergeParams::default()));
        // Three walls (x = 2 ahead, y = ±1.5 on the sides): the method's own parameters reach
        // it; Hough allowed no peak finds no line.
        let preset = LaserPreset::sick_lms200(LmsStep::HalfDegree);
        let ranges = (0..preset.beams)
            .map(|i| {
                let phi = preset.angle_min + i as f64 * preset.angle_increment;
                (2.0 / phi.cos().abs()).min(1.5 / phi.sin().abs())
            })
            .collect();
        let scan = preset.scan(ranges, Pose2::identity());
        let run = |method| extract_lines(&scan, &LineExtractionParams { method, ..Default::default() }).segments.len();
        assert_eq!(run(LineMethod::Ransac(RansacLineParams { seed: 5, ..Default::default() })), 3);
        assert_eq!(run(LineMethod::Hough(HoughLineParams { max_peaks: 0, ..Default::default() })), 0);
        assert_eq!(run(LineMethod::Hough(HoughLineParams::default())), 3);
    }

    /// Found by the `laser_lines` fuzz target: ranges near f32::MAX under a range_max of
    /// f64::MAX overflowed the Hough grid size (`usize::MAX + 1`).
    #[test]
    fn every_method_survives_ranges_near_the_largest_float() {
        let ranges: Vec<f64> = (0..40).map(|i| 3.0e38 * (1.0 + 0.001 * f64::from(i))).collect();
        let scan = LaserScan {
            angle_min: -0.2,
            angle_increment: 0.01,
            range_min: 0.0,
            range_max: f64::MAX,
            ranges,
            sensor_pose: Pose2::identity(),
            range_sigma: None,
            bearing_sigma: None,
        };
        for method in LineMethod::all() {
            let out = extract_lines(&scan, &LineExtractionParams { method, ..Default::default() });
            assert!(out.segments.iter().all(|s| s.line.rho.is_finite()), "{}", method.name());
        }
    }

    /// Found by the fuzz replay: returns at up to 1e35 m made the Hough grid 10⁶ ρ cells × 400 α
    /// cells (3.4 GB of votes), and the peak search over it took seconds. The grid now has a
    /// budget of cells; the far points do not vote.
    #[test]
    fn hough_on_absurdly_far_returns_stays_small_and_fast() {
        let ranges: Vec<f64> = (0..180).map(|i| if i % 3 == 0 { 2.0 } else { 1e30 * (1.0 + f64::from(i)) }).collect();
        let scan = LaserScan {
            angle_min: 0.3,
            angle_increment: 1e-307,
            range_min: 0.0,
            range_max: 1e300,
            ranges,
            sensor_pose: Pose2::identity(),
            range_sigma: None,
            bearing_sigma: None,
        };
        let start = std::time::Instant::now();
        let params =
            LineExtractionParams { method: LineMethod::Hough(HoughLineParams::default()), ..Default::default() };
        let out = extract_lines(&scan, &params);
        assert!(start.elapsed() < std::time::Duration::from_secs(1), "took {:?}", start.elapsed());
        assert!(out.segments.iter().all(|s| s.line.rho.is_finite()));
    }
}
