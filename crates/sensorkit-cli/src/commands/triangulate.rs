//! `sensorkit triangulate --focal F --baseline B --cx CX --cy CY --left U,V --right U [--pixel-sigma S]`.

use super::{emit_json, parse_numbers, CliError, CliResult};
use clap::Args;
use sensorkit::io::jsonl::matrix_json;
use sensorkit::vision::stereo::{triangulate, StereoMatch, StereoRig};
use serde_json::json;
use std::path::PathBuf;

/// Arguments of `sensorkit triangulate`.
#[derive(Args, Debug)]
#[command(
    after_help = "Example:\n  sensorkit triangulate --focal 500 --baseline 0.12 --cx 320 --cy 240 --left 400,200 --right 380 --pixel-sigma 0.5\n\nPrints {\"point\": [X,Y,Z], \"cov\": 3x3, \"jacobian\": 3x3, \"disparity\", \"sigma_z\"} in the left\ncamera's optical frame (x right, y down, z forward, metres), from the match (u_L, v, u_R):\nd = u_L - u_R + doffs, X = (u_L - cx) b/d, Y = (v - cy) b/d, Z = f b/d, cov = J diag(s^2, s^2, s^2) J^T."
)]
pub struct TriangulateArgs {
    /// Focal length in pixels.
    #[arg(long)]
    focal: f64,
    /// Baseline in metres (> 0).
    #[arg(long)]
    baseline: f64,
    /// Principal point column of the left camera, pixels.
    #[arg(long)]
    cx: f64,
    /// Principal point row, pixels.
    #[arg(long)]
    cy: f64,
    /// The left pixel as u,v.
    #[arg(long, allow_hyphen_values = true)]
    left: String,
    /// The right column u.
    #[arg(long, allow_hyphen_values = true)]
    right: f64,
    /// Standard deviation of each pixel coordinate (default 0.5 px).
    #[arg(long, default_value_t = 0.5)]
    pixel_sigma: f64,
    /// cx_right − cx_left in pixels (Middlebury's doffs; default 0).
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    doffs: f64,
    /// Write the JSON here instead of stdout.
    #[arg(long)]
    out: Option<PathBuf>,
}

/// Runs the triangulation of one match.
pub fn run(args: TriangulateArgs) -> CliResult {
    let uv = parse_numbers(&args.left, 2, "--left")?;
    let rig = StereoRig::new(args.focal, args.cx, args.cy, args.baseline)
        .and_then(|r| r.with_doffs(args.doffs))
        .map_err(|e| CliError::Input(e.to_string()))?;
    let m = StereoMatch { u_left: uv[0], v: uv[1], u_right: args.right };
    let p = triangulate(&rig, &m, args.pixel_sigma)?;
    let output = json!({
        "point": [p.point.x, p.point.y, p.point.z],
        "cov": matrix_json(&p.cov),
        "jacobian": matrix_json(&p.jacobian),
        "disparity": m.u_left - m.u_right + rig.doffs_px,
        "sigma_z": p.cov[(2, 2)].sqrt(),
        "frame": "left optical (x right, y down, z forward)",
    });
    emit_json(&output, args.out.as_deref())
}
