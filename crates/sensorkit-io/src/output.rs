//! The JSON outputs of `INTERFACES.md` for library results: line extractions (with corners),
//! line-evaluation summaries and keypoints, each a serde derive built from the library type.
//!
//! Commands and the report use these, so each result has one JSON form. Write them with
//! [`crate::json::to_sorted_string`] (one line) or its pretty twin.

use crate::json::{matrix_json, to_sorted_string};
use sensorkit_core::geometry::Point2;
use sensorkit_core::log::Stamped;
use sensorkit_core::trajectory::truth_trajectory;
use sensorkit_estimation::filters::consistency_summary::ConsistencySummary;
use sensorkit_sensors::cloud::DetectedPlane;
use sensorkit_sensors::laser::corners::Corner;
use sensorkit_sensors::laser::evaluate::EvaluationSummary;
use sensorkit_sensors::laser::lines::LineSegment;
use sensorkit_sonar::{ReturnId, SonarWindow};
use sensorkit_vision::{Descriptors, HoughFound, ImageLine, ImageLines, ImageSegment, Keypoint, VerticalEdge};
use serde::{Serialize, Serializer};

fn xy(p: &Point2) -> [f64; 2] {
    [p.x, p.y]
}

/// A NEES or NIS summary: `{"count", "mean", "time_averaged" (the mean again), "median",
/// "expected_mean", "fraction_inside_P", "band_P": [lo, hi], "inside_band", "verdict",
/// "non_finite", "rank_deficient_covariances", "skipped", "singular_covariances"}`, with P the
/// band's probability in percent (95) and the last a note on how rank-deficient covariances
/// are handled.
pub struct ConsistencyJson<'a>(pub &'a ConsistencySummary);

impl Serialize for ConsistencyJson<'_> {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        let s = self.0;
        let pct = (100.0 * s.probability).round();
        let mut m = serializer.serialize_map(Some(13))?;
        m.serialize_entry("count", &s.count)?;
        m.serialize_entry("mean", &s.mean)?;
        m.serialize_entry("time_averaged", &s.mean)?;
        m.serialize_entry("median", &s.median)?;
        m.serialize_entry("expected_mean", &s.expected_mean)?;
        m.serialize_entry(&format!("fraction_inside_{pct}"), &s.fraction_inside)?;
        m.serialize_entry(&format!("band_{pct}"), &[s.mean_band.0, s.mean_band.1])?;
        m.serialize_entry("inside_band", &!s.flagged())?;
        m.serialize_entry("verdict", s.verdict.name())?;
        m.serialize_entry("non_finite", &s.non_finite)?;
        m.serialize_entry("rank_deficient_covariances", &s.rank_deficient)?;
        m.serialize_entry("skipped", &s.skipped)?;
        m.serialize_entry(
            "singular_covariances",
            "rank-deficient covariances: NEES on the supported subspace, dof = rank",
        )?;
        m.end()
    }
}

/// One segment: `{"rho", "alpha", "cov": 2×2, "start": [x, y], "end": [x, y], "points": n}`.
#[derive(Serialize)]
pub struct SegmentJson {
    rho: f64,
    alpha: f64,
    cov: Vec<Vec<f64>>,
    start: [f64; 2],
    end: [f64; 2],
    points: usize,
}

impl From<&LineSegment> for SegmentJson {
    fn from(s: &LineSegment) -> Self {
        SegmentJson {
            rho: s.line.rho,
            alpha: s.line.alpha,
            cov: matrix_json(&s.cov),
            start: xy(&s.start),
            end: xy(&s.end),
            points: s.indices.len(),
        }
    }
}

/// One corner: `{"x", "y", "cov": 2×2, "lines": [i, k]}`, `i`, `k` indices into the lines.
#[derive(Serialize)]
pub struct CornerJson {
    x: f64,
    y: f64,
    cov: Vec<Vec<f64>>,
    lines: [usize; 2],
}

impl From<&Corner> for CornerJson {
    fn from(c: &Corner) -> Self {
        CornerJson { x: c.point.x, y: c.point.y, cov: matrix_json(&c.cov), lines: [c.segments.0, c.segments.1] }
    }
}

/// The line of one scan: `{"t", "lines": [...]}`, plus `"corners"` when given.
pub fn scan_lines_json(t: f64, segments: &[LineSegment], corners: Option<&[Corner]>) -> String {
    #[derive(Serialize)]
    struct ScanLines {
        t: f64,
        lines: Vec<SegmentJson>,
        #[serde(skip_serializing_if = "Option::is_none")]
        corners: Option<Vec<CornerJson>>,
    }
    to_sorted_string(&ScanLines {
        t,
        lines: segments.iter().map(SegmentJson::from).collect(),
        corners: corners.map(|c| c.iter().map(CornerJson::from).collect()),
    })
}

/// One method's row of a line evaluation.
#[derive(Serialize)]
pub struct EvaluationJson {
    method: String,
    scans: usize,
    scans_per_second: f64,
    true_positives: usize,
    false_positives: usize,
    false_positive_rate: f64,
    sigma_drho: f64,
    sigma_dalpha: f64,
    eligible_walls: usize,
    missed_walls: usize,
    missed_rate: f64,
}

impl EvaluationJson {
    /// The row of `method`.
    pub fn new(method: &str, s: &EvaluationSummary) -> Self {
        EvaluationJson {
            method: method.into(),
            scans: s.scans,
            scans_per_second: s.scans_per_second(),
            true_positives: s.true_positives,
            false_positives: s.false_positives,
            false_positive_rate: s.false_positive_rate(),
            sigma_drho: s.sigma_drho,
            sigma_dalpha: s.sigma_dalpha,
            eligible_walls: s.eligible_walls,
            missed_walls: s.missed_walls,
            missed_rate: s.missed_rate(),
        }
    }
}

/// A keypoint: `{"x", "y", "score", "size", "angle", "octave"}`.
#[derive(Serialize)]
pub struct KeypointJson {
    x: f32,
    y: f32,
    score: f32,
    size: f32,
    angle: f32,
    octave: i32,
}

impl From<&Keypoint> for KeypointJson {
    fn from(k: &Keypoint) -> Self {
        KeypointJson { x: k.x, y: k.y, score: k.score, size: k.size, angle: k.angle, octave: k.octave }
    }
}

/// Descriptors as one JSON array per keypoint (u8 for ORB, f32 for SIFT).
pub struct DescriptorsJson<'a>(pub &'a Descriptors);

impl Serialize for DescriptorsJson<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self.0 {
            Descriptors::Binary(d) => s.collect_seq(d.iter().map(|d| d.as_slice())),
            Descriptors::Float(d) => s.collect_seq(d.iter().map(|d| d.as_slice())),
        }
    }
}

/// The Keypoints output: `{"width", "height", "detector", "keypoints": [...]}`, plus
/// `"descriptors"` when given.
#[derive(Serialize)]
pub struct KeypointsJson<'a> {
    width: usize,
    height: usize,
    detector: &'a str,
    keypoints: Vec<KeypointJson>,
    #[serde(skip_serializing_if = "Option::is_none")]
    descriptors: Option<DescriptorsJson<'a>>,
}

impl<'a> KeypointsJson<'a> {
    /// The output for an image of `width` × `height` pixels.
    pub fn new(
        width: usize,
        height: usize,
        detector: &'a str,
        keypoints: &[Keypoint],
        descriptors: Option<&'a Descriptors>,
    ) -> Self {
        KeypointsJson {
            width,
            height,
            detector,
            keypoints: keypoints.iter().map(KeypointJson::from).collect(),
            descriptors: descriptors.map(DescriptorsJson),
        }
    }
}

/// An image segment of `image-lines --probabilistic`: `{"start": [x, y], "end": [x, y]}`.
#[derive(Serialize)]
pub struct ImageSegmentJson {
    start: [i32; 2],
    end: [i32; 2],
}

impl From<&ImageSegment> for ImageSegmentJson {
    fn from(s: &ImageSegment) -> Self {
        ImageSegmentJson { start: s.start, end: s.end }
    }
}

/// An image line in OpenCV's `HoughLines` convention: `{"rho", "theta", "votes"}`.
#[derive(Serialize)]
pub struct ImageLineJson {
    rho: f64,
    theta: f64,
    votes: u32,
}

impl From<&ImageLine> for ImageLineJson {
    fn from(l: &ImageLine) -> Self {
        ImageLineJson { rho: l.rho, theta: l.theta, votes: l.votes }
    }
}

/// A vertical edge as a bearing: `{"u", "bearing", "sigma", "votes", "polyline"}`.
#[derive(Serialize)]
pub struct BearingJson {
    u: f64,
    bearing: f64,
    sigma: f64,
    votes: u32,
    polyline: Vec<[f64; 2]>,
}

impl From<&VerticalEdge> for BearingJson {
    fn from(e: &VerticalEdge) -> Self {
        BearingJson { u: e.u, bearing: e.bearing, sigma: e.sigma, votes: e.votes, polyline: e.polyline.clone() }
    }
}

/// The output of `sensorkit image-lines`: `{"image", "width", "height", "edge_pixels"}` with
/// `"lines"` ([`ImageLineJson`]) or `"segments"` ([`ImageSegmentJson`]), and `"bearings"`
/// ([`BearingJson`]) when vertical lines were looked for.
#[derive(Serialize)]
pub struct ImageLinesJson {
    image: String,
    width: usize,
    height: usize,
    edge_pixels: usize,
    #[serde(skip_serializing_if = "Option::is_none")]
    lines: Option<Vec<ImageLineJson>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    segments: Option<Vec<ImageSegmentJson>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    bearings: Option<Vec<BearingJson>>,
}

impl ImageLinesJson {
    /// The output for `found` in the image `image` of `width` × `height` pixels with
    /// `edge_pixels` edge pixels.
    pub fn new(image: &str, (width, height): (usize, usize), edge_pixels: usize, found: &ImageLines) -> Self {
        let (lines, segments) = match &found.hough {
            HoughFound::Lines(l) => (Some(l.iter().map(ImageLineJson::from).collect()), None),
            HoughFound::Segments(s) => (None, Some(s.iter().map(ImageSegmentJson::from).collect())),
        };
        let bearings = found.bearings.as_ref().map(|b| b.iter().map(BearingJson::from).collect());
        ImageLinesJson { image: image.to_string(), width, height, edge_pixels, lines, segments, bearings }
    }
}

/// One plane of the Planes output: `{"normal": [nx, ny, nz], "d", "inliers", "centroid", "rms",
/// "trials"}`, with `"cov"` (3×3 over tilt₁, tilt₂, d) and `"tangents"` when the plane has a
/// covariance.
#[derive(Serialize)]
pub struct PlaneJson {
    normal: [f64; 3],
    d: f64,
    inliers: usize,
    centroid: [f64; 3],
    rms: f64,
    trials: usize,
    #[serde(skip_serializing_if = "Option::is_none")]
    cov: Option<Vec<Vec<f64>>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    tangents: Option<Vec<[f64; 3]>>,
}

impl From<&DetectedPlane> for PlaneJson {
    fn from(p: &DetectedPlane) -> Self {
        let n = p.plane.normal;
        PlaneJson {
            normal: [n.x, n.y, n.z],
            d: p.plane.d,
            inliers: p.inliers.len(),
            centroid: [p.centroid.x, p.centroid.y, p.centroid.z],
            rms: p.rms,
            trials: p.trials,
            cov: p.covariance.as_ref().map(|c| matrix_json(&c.cov)),
            tangents: p.covariance.as_ref().map(|c| c.tangents.iter().map(|t| [t.x, t.y, t.z]).collect()),
        }
    }
}

/// One window of sonar features (the Sonar features output): `{"t_start", "t_end", "points": [{"x",
/// "y", "votes", "positions", "cov", "returns"}], "lines": [{"rho", "alpha", "votes", "positions",
/// "cov", "returns"}]}`, `returns` as `[sonar record, reading]` pairs.
pub fn sonar_window_json(w: &SonarWindow) -> String {
    #[derive(Serialize)]
    struct Window {
        t_start: f64,
        t_end: f64,
        points: Vec<Point>,
        lines: Vec<Line>,
    }
    #[derive(Serialize)]
    struct Point {
        x: f64,
        y: f64,
        votes: f64,
        positions: usize,
        cov: Vec<Vec<f64>>,
        returns: Vec<[usize; 2]>,
    }
    #[derive(Serialize)]
    struct Line {
        rho: f64,
        alpha: f64,
        votes: f64,
        positions: usize,
        cov: Vec<Vec<f64>>,
        returns: Vec<[usize; 2]>,
    }
    let returns = |ids: &[ReturnId]| ids.iter().map(|i| [i.position, i.sensor]).collect();
    to_sorted_string(&Window {
        t_start: w.t_start,
        t_end: w.t_end,
        points: w
            .points
            .iter()
            .map(|p| Point {
                x: p.position.x,
                y: p.position.y,
                votes: p.votes,
                positions: p.positions,
                cov: matrix_json(&p.cov),
                returns: returns(&p.returns),
            })
            .collect(),
        lines: w
            .lines
            .iter()
            .map(|l| Line {
                rho: l.line.rho,
                alpha: l.line.alpha,
                votes: l.votes,
                positions: l.positions,
                cov: matrix_json(&l.cov),
                returns: returns(&l.returns),
            })
            .collect(),
    })
}

/// The summary of a written simulated log: `{"scenario", "seed", "records", "duration" (the
/// last record's time, s), "distance" (the length of the true path, m), "out"}`.
#[derive(Serialize)]
pub struct SimulationJson {
    scenario: String,
    seed: u64,
    records: usize,
    duration: f64,
    distance: f64,
    out: String,
}

impl SimulationJson {
    /// The summary of `log`, simulated from `scenario` with `seed` and written to `out`.
    pub fn new(scenario: &str, seed: u64, log: &[Stamped], out: &std::path::Path) -> Self {
        SimulationJson {
            scenario: scenario.to_string(),
            seed,
            records: log.len(),
            duration: log.last().map_or(0.0, |s| s.t),
            distance: truth_trajectory(log).path_length(),
            out: out.display().to_string(),
        }
    }
}

/// The JSON of a NEES or NIS summary, as a value ([`ConsistencyJson`] gives its fields).
pub fn consistency_json(
    s: &sensorkit_estimation::filters::consistency_summary::ConsistencySummary,
) -> serde_json::Value {
    serde_json::json!(ConsistencyJson(s))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keypoints_and_descriptors_have_the_interfaces_fields() {
        let k = Keypoint::new(1.5, 2.0, 10.0, 7.0);
        let d = Descriptors::Binary(vec![[3; 32]]);
        let text = to_sorted_string(&KeypointsJson::new(4, 3, "orb", &[k], Some(&d)));
        let v: serde_json::Value = serde_json::from_str(&text).unwrap();
        assert_eq!(v["keypoints"][0]["x"], 1.5);
        assert_eq!(v["keypoints"][0]["angle"], -1.0);
        assert_eq!(v["descriptors"][0].as_array().unwrap().len(), 32);
        assert_eq!((v["width"].as_u64(), v["detector"].as_str()), (Some(4), Some("orb")));
        let none = to_sorted_string(&KeypointsJson::new(4, 3, "fast", &[k], None));
        assert!(!none.contains("descriptors"), "{none}");
    }

    #[test]
    fn a_simulation_summary_has_the_duration_and_the_true_distance() {
        use sensorkit_core::{geometry::Pose2, log::Record};
        let truth = |t, x| Stamped::new(t, Record::Truth { pose: Pose2::new(x, 0.0, 0.0) });
        let log = [truth(0.0, 0.0), truth(1.5, 3.0), truth(2.0, 7.0)];
        let v = serde_json::to_value(SimulationJson::new("office", 7, &log, std::path::Path::new("a.jsonl"))).unwrap();
        let want = serde_json::json!({
            "scenario": "office", "seed": 7, "records": 3, "duration": 2.0, "distance": 7.0, "out": "a.jsonl",
        });
        assert_eq!(v, want);
        let empty = serde_json::to_value(SimulationJson::new("park", 0, &[], std::path::Path::new("b"))).unwrap();
        assert_eq!((empty["duration"].as_f64(), empty["distance"].as_f64()), (Some(0.0), Some(0.0)));
    }
}
