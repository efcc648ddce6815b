//! The main job's report: what it shows is decided by the data it gets.
//!
//! Every figure has axes with units, a legend beside the frame and a one-line caption that
//! names only the series actually drawn. Warnings come first: an estimate worse than dead
//! reckoning, a NEES far above its band, a log whose only reference is its own odometry.

use super::figures::{banana_plot, map_plot, nees_plot, nis_plot, scan_plots, trajectory_plot};
use super::sensors::{camera_plots, sonar_plot, CameraFigure, SonarFigure};
use super::HtmlReport;
use sensorkit_core::geometry::{Point2, Pose2, Segment2};
use sensorkit_core::map::LandmarkMap;
use sensorkit_core::trajectory::Trajectory;
use sensorkit_core::uncertainty::UncertainPose2;
use sensorkit_sim::World;

/// One scan and each line-extraction method's segments, in the sensor frame.
#[derive(Debug, Clone, Default)]
pub struct ScanFigure {
    /// Time of the scan (s).
    pub t: f64,
    /// The scan's valid points.
    pub points: Vec<Point2>,
    /// (method name, its segments).
    pub methods: Vec<(String, Vec<Segment2>)>,
}

/// Sampled poses against the linearized ellipse, for one long stretch of motion.
#[derive(Debug, Clone)]
pub struct BananaFigure {
    /// Where the stretch starts (the mean; samples start there too).
    pub start: Pose2,
    /// Sampled end poses (each increment drawn and composed exactly).
    pub samples: Vec<Pose2>,
    /// The first-order end pose and covariance.
    pub linearized: UncertainPose2,
    /// Fraction of the samples inside the linearized 95% ellipse.
    pub fraction_inside: f64,
    /// What the stretch is, e.g. "the first 12.0 m (40 increments) of the run's encoders".
    pub description: String,
}

/// Everything [`run_report`] draws; leave out what a run does not have.
#[derive(Debug, Clone, Default)]
pub struct RunFigures<'a> {
    /// Where the log came from.
    pub source: String,
    /// The simulated world, if any.
    pub world: Option<&'a World>,
    /// Independent ground truth, if any.
    pub truth: Option<&'a Trajectory>,
    /// Why there is no ATE when the log has reference poses that are not independent.
    pub truth_note: Option<String>,
    /// Dead reckoning with covariance.
    pub dead_reckoning: Option<&'a Trajectory>,
    /// The estimate with covariance, and the estimator's name (e.g. "EKF-SLAM").
    pub estimate: Option<(&'a Trajectory, String)>,
    /// The estimated map (world frame).
    pub map: Option<&'a LandmarkMap>,
    /// Laser points placed with the estimate (context for logs without a world).
    pub laser_points: &'a [Point2],
    /// One scan with each method's lines.
    pub scan: Option<ScanFigure>,
    /// NEES of the estimate against truth over time (t, NEES), 3 degrees of freedom.
    pub nees: Vec<(f64, f64)>,
    /// NIS of each update over time (t, NIS, degrees of freedom).
    pub nis: Vec<(f64, f64, usize)>,
    /// The banana of one long stretch of the run's motion.
    pub banana: Option<BananaFigure>,
    /// One window of sonar votes and its features.
    pub sonar: Option<SonarFigure>,
    /// One camera frame with its vertical edges.
    pub camera: Option<CameraFigure>,
    /// Seconds per stage.
    pub stages: Vec<(String, f64)>,
    /// Accuracy and count rows of the summary table.
    pub figures: Vec<(String, String)>,
    /// The estimate's ATE RMSE and dead reckoning's (m), for the divergence warning.
    pub ate: Option<(f64, f64)>,
    /// Warnings of the run, shown first.
    pub warnings: Vec<String>,
}

/// Warnings that a reader must see before the figures.
fn warnings(f: &RunFigures) -> Vec<String> {
    let mut w = f.warnings.clone();
    if let (Some((ate, dr)), Some((_, name))) = (f.ate, &f.estimate) {
        if ate > dr {
            w.push(format!(
                "{name} has diverged: its ATE ({ate:.3} m) is worse than dead reckoning's ({dr:.3} m), \
                 most likely from wrong data associations. Its path and map below are not to be trusted."
            ));
        }
    }
    if !f.nees.is_empty() {
        // The median: a few poses with an almost zero covariance (the start) give huge NEES.
        let mut v: Vec<f64> = f.nees.iter().map(|p| p.1).collect();
        v.sort_by(f64::total_cmp);
        let median = v[v.len() / 2];
        if median > 30.0 {
            w.push(format!(
                "The estimate is inconsistent: its median NEES is {median:.1} where a consistent filter's is 2.4; \
                 its covariance is far too small for its real error."
            ));
        }
    }
    if let Some(note) = &f.truth_note {
        w.push(note.clone());
    }
    w
}

/// The main job's report: warnings, the summary table, then the figures that the data allows.
pub fn run_report(f: &RunFigures) -> HtmlReport {
    let mut r = HtmlReport::new("sensorkit run");
    r.paragraph(&format!("Input: {}.", f.source));
    for w in warnings(f) {
        r.warning(&w);
    }
    if !f.figures.is_empty() {
        let rows: Vec<(&str, String)> = f.figures.iter().map(|(k, v)| (k.as_str(), v.clone())).collect();
        r.heading("Accuracy and counts").table(&rows);
    }
    if let Some((plot, caption)) = trajectory_plot(f) {
        r.heading("Trajectory").figure(&plot, &caption);
    }
    if let Some((plot, caption)) = map_plot(f) {
        r.heading("Map").figure(&plot, &caption);
    }
    if let Some((svgs, caption)) = scan_plots(f) {
        r.heading("Line extraction on one scan").figure_row(&svgs, &caption);
    }
    if let Some((plot, caption)) = sonar_plot(f) {
        r.heading("Sonar: corners and walls from votes").figure(&plot, &caption);
    }
    if let Some((svgs, caption)) = camera_plots(f) {
        r.heading("Camera: vertical edges as bearings").figure_row(&svgs, &caption);
    }
    if let Some((svg, caption)) = nees_plot(f) {
        r.heading("Consistency").figure_svg(&svg, &caption);
    }
    if let Some((svg, caption)) = nis_plot(f) {
        if f.nees.is_empty() {
            r.heading("Consistency");
        }
        r.figure_svg(&svg, &caption);
    }
    if let Some((plot, caption)) = banana_plot(f) {
        r.heading("Why the ellipse is only an approximation").figure(&plot, &caption);
    }
    if !f.stages.is_empty() {
        let total: f64 = f.stages.iter().map(|s| s.1).sum();
        let mut rows: Vec<(&str, String)> = f.stages.iter().map(|(k, v)| (k.as_str(), format!("{v:.3} s"))).collect();
        rows.push(("total", format!("{total:.3} s")));
        r.heading("Time per stage").table(&rows);
    }
    r
}
