//! The main job's camera: frames of the simulated world rendered at a few true poses, their
//! vertical edges (Canny, then a Hough vote near vertical) as bearings with σ, and the error of
//! each bearing against the nearest true corner in view.
//!
//! An edge is matched to the true corner of nearest bearing when they differ by less than
//! [`MATCH_DEG`]; the summary gives the matched edges' bearing errors (RMS, median, and the
//! median in units of each edge's σ) and the fraction of the corners in view that were found,
//! over all frames and per frame. The edge detector's lengths scale with the frame's height
//! (`VerticalEdgeParams::for_image_height`).

use crate::angle::angle_diff;
use crate::report::CameraFigure;
use crate::sim::{render_camera_frame, visible_corners, CameraRenderParams, World};
use crate::trajectory::Trajectory;
use crate::vision::{canny, vertical_edges, CannyParams, GrayImage, Image, PinholeCamera, VerticalEdgeParams};
use crate::Result;
use serde_json::{json, Value};

/// Frames rendered along the run.
pub const CAMERA_FRAMES: usize = 4;
/// An edge within this many degrees of a true corner's bearing is matched to it.
pub const MATCH_DEG: f64 = 1.0;

/// The camera's results over the frames.
#[derive(Debug, Clone, Default)]
pub struct CameraPart {
    /// Frames rendered.
    pub frames: usize,
    /// Vertical edges found in all frames.
    pub edges: usize,
    /// True corners in view, over all frames.
    pub corners_in_view: usize,
    /// Corners in view with a matched edge.
    pub corners_found: usize,
    /// `(bearing error, error / σ)` of each matched edge (rad).
    pub errors: Vec<(f64, f64)>,
    /// The frame with the most edges, for the report.
    pub figure: Option<CameraFigure>,
    /// Image size (px).
    pub size: [usize; 2],
    /// Per frame: (time, vertical edges, corners in view, corners found).
    pub per_frame: Vec<(f64, usize, usize, usize)>,
}

fn median(mut v: Vec<f64>) -> Option<f64> {
    v.sort_by(f64::total_cmp);
    (!v.is_empty()).then(|| v[v.len() / 2])
}

impl CameraPart {
    /// The `camera` object of `summary.json`.
    pub fn summary(&self) -> Value {
        let abs: Vec<f64> = self.errors.iter().map(|e| e.0.abs()).collect();
        let rms = (!abs.is_empty()).then(|| (abs.iter().map(|e| e * e).sum::<f64>() / abs.len() as f64).sqrt());
        json!({
            "frames": self.frames, "width": self.size[0], "height": self.size[1],
            "vertical_edges": self.edges, "edges_matched": self.errors.len(),
            "corners_in_view": self.corners_in_view, "corners_found": self.corners_found,
            "match_within_deg": MATCH_DEG,
            "corners_found_fraction": (self.corners_in_view > 0)
                .then(|| self.corners_found as f64 / self.corners_in_view as f64),
            "per_frame": self.per_frame.iter().map(|f| json!({
                "t": f.0, "vertical_edges": f.1, "corners_in_view": f.2, "corners_found": f.3,
            })).collect::<Vec<_>>(),
            "bearing_error_rms_deg": rms.map(f64::to_degrees),
            "bearing_error_median_deg": median(abs).map(f64::to_degrees),
            "bearing_error_median_sigmas": median(self.errors.iter().map(|e| e.1.abs()).collect()),
        })
    }

    /// Rows of the report's table.
    pub fn rows(&self) -> Vec<(String, String)> {
        let s = self.summary();
        let deg = |k: &str| s[k].as_f64().map_or("—".to_string(), |v| format!("{v:.2}°"));
        vec![
            (
                "camera: vertical edges matched to true corners".into(),
                format!(
                    "{} of {} ({} of {} corners in view)",
                    self.errors.len(),
                    self.edges,
                    self.corners_found,
                    self.corners_in_view
                ),
            ),
            (
                "camera: corners found / in view, per frame".into(),
                self.per_frame
                    .iter()
                    .map(|f| format!("{}/{} at {:.0} s", f.3, f.2, f.0))
                    .collect::<Vec<_>>()
                    .join(", "),
            ),
            (
                "camera: bearing error RMS / median".into(),
                format!("{} / {}", deg("bearing_error_rms_deg"), deg("bearing_error_median_deg")),
            ),
        ]
    }
}

/// Renders [`CAMERA_FRAMES`] frames at true poses spread over the middle of `truth` (the camera
/// at the robot's origin, looking forward), finds their vertical edges and scores them.
///
/// # Errors
/// The errors of the renderer and the edge detectors (bad parameters only).
pub fn camera_part(world: &World, truth: &Trajectory) -> Result<Option<CameraPart>> {
    let (Some(first), Some(last)) = (truth.points.first(), truth.points.last()) else { return Ok(None) };
    let params = CameraRenderParams::default();
    let k = params.intrinsics;
    let camera = PinholeCamera::new(k.fx, k.fy, k.cx, k.cy, [0.0; 5])?.with_size(params.width, params.height);
    let mut part = CameraPart { size: [params.width, params.height], ..Default::default() };
    let mut best = 0;
    for f in 0..CAMERA_FRAMES {
        let t = first.t + (last.t - first.t) * (f as f64 + 0.5) / CAMERA_FRAMES as f64;
        let Some(pose) = truth.pose_at(t) else { continue };
        let frame = render_camera_frame(world, &pose, &params)?;
        let image: GrayImage = Image::from_vec(frame.width, frame.height, frame.pixels.clone())?;
        let edges = canny(image.view(), &CannyParams::default())?;
        let vertical = VerticalEdgeParams::for_image_height(frame.height);
        let found = vertical_edges(edges.edges.view(), &camera, &vertical)?.edges;
        let corners = visible_corners(world, &pose, &params);
        part.frames += 1;
        part.edges += found.len();
        part.corners_in_view += corners.len();
        // Each edge is matched to the corner of nearest bearing; a corner is found once.
        let mut found_corners = vec![false; corners.len()];
        for e in &found {
            let nearest = corners
                .iter()
                .enumerate()
                .map(|(i, c)| (i, angle_diff(e.bearing, c.1)))
                .min_by(|x, y| x.1.abs().total_cmp(&y.1.abs()));
            if let Some((i, d)) = nearest.filter(|n| n.1.abs() < MATCH_DEG.to_radians()) {
                part.errors.push((d, d / e.sigma));
                found_corners[i] = true;
            }
        }
        let n_found = found_corners.iter().filter(|&&f| f).count();
        part.corners_found += n_found;
        part.per_frame.push((t, found.len(), corners.len(), n_found));
        if part.figure.is_none() || found.len() > best {
            best = found.len();
            part.figure = Some(CameraFigure {
                t,
                size: [frame.width, frame.height],
                pixels: frame.pixels,
                edges: found.iter().map(|e| (e.polyline.clone(), e.bearing, e.sigma)).collect(),
                world_from_camera: pose,
                corners: corners.iter().map(|c| c.0).collect(),
                field_of_view: (params.column_bearing(-0.5), params.column_bearing(params.width as f64 - 0.5)),
            });
        }
    }
    Ok(Some(part))
}
