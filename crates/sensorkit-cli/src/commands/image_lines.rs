//! `sensorkit image-lines IMAGE [--rho 1 --theta-deg 1 --threshold N] [--probabilistic --min-length L
//! --max-gap G] [--vertical --intrinsics fx,fy,cx,cy] [--overlay FILE.png]`.

use super::edges::{load_and_detect, write_canvas, CannyArgs};
use super::{emit_json, parse_numbers, CliError, CliResult};
use clap::Args;
use sensorkit::io::output::{BearingJson, ImageLineJson, ImageSegmentJson};
use sensorkit::vision::{
    hough_lines, hough_segments, vertical_edges, HoughLinesParams, HoughSegmentsParams, PinholeCamera, RgbCanvas,
    VerticalEdgeParams,
};
use serde_json::json;
use std::path::PathBuf;

/// Arguments of `sensorkit image-lines`.
#[derive(Args, Debug)]
#[command(
    after_help = "Examples:\n  sensorkit image-lines ../shared/data/opencv-samples/building.jpg --threshold 150\n  sensorkit image-lines ../shared/data/opencv-samples/building.jpg --probabilistic --threshold 60 --min-length 30 --max-gap 5\n  sensorkit image-lines ../shared/data/euroc-mh01-frames/mh01_frame1.png --vertical --intrinsics 458.654,457.296,367.215,248.375 --distortion=-0.28340811,0.07395907,0.00019359,1.76187114e-05,0 --overlay vertical.png\n\nCanny edges (the `edges` options apply), then Hough lines in OpenCV's HoughLines convention\n(x cos(theta) + y sin(theta) = rho, theta in [0, pi), pixels): {\"lines\": [{\"rho\", \"theta\", \"votes\"}]},\nstrongest first. --probabilistic gives {\"segments\": [{\"start\": [x,y], \"end\": [x,y]}]} (HoughLinesP).\n--vertical adds {\"bearings\": [{\"u\", \"bearing\", \"sigma\", \"votes\"}]}: near-vertical lines (found on\nundistorted edge pixels when --distortion is given), bearing = atan2(cx - u, fx) in radians,\npositive to the left, with u the line's column at the principal row."
)]
pub struct ImageLinesArgs {
    /// The image: PNG, JPEG or PGM.
    image: PathBuf,
    #[command(flatten)]
    canny: CannyArgs,
    /// ρ resolution in pixels (default 1).
    #[arg(long, default_value_t = 1.0)]
    rho: f64,
    /// θ resolution in degrees (default 1).
    #[arg(long, default_value_t = 1.0)]
    theta_deg: f64,
    /// Votes a line needs: more than N for lines (default 100), at least N for segments (default 50).
    #[arg(long)]
    threshold: Option<usize>,
    /// Segments (HoughLinesP) instead of infinite lines.
    #[arg(long)]
    probabilistic: bool,
    /// Shortest segment in pixels (default 30), with --probabilistic.
    #[arg(long)]
    min_length: Option<f64>,
    /// Longest gap inside a segment in pixels (default 5), with --probabilistic.
    #[arg(long)]
    max_gap: Option<f64>,
    /// Report at most this many lines or segments (default all).
    #[arg(long)]
    max: Option<usize>,
    /// Also report near-vertical lines as bearings (needs --intrinsics).
    #[arg(long)]
    vertical: bool,
    /// Camera intrinsics fx,fy,cx,cy in pixels, for --vertical.
    #[arg(long)]
    intrinsics: Option<String>,
    /// OpenCV distortion k1,k2,p1,p2,k3 (default none), for --vertical.
    #[arg(long, allow_hyphen_values = true)]
    distortion: Option<String>,
    /// Largest tilt from vertical in degrees for --vertical (default 3).
    #[arg(long, default_value_t = 3.0)]
    max_tilt_deg: f64,
    /// Pixel σ of an edge line's position, for the bearing σ (default 1).
    #[arg(long, default_value_t = 1.0)]
    pixel_sigma: f64,
    /// Draw the result over the (dimmed) image.
    #[arg(long)]
    overlay: Option<PathBuf>,
    /// Write the JSON here instead of stdout.
    #[arg(long)]
    out: Option<PathBuf>,
}

fn usage(e: sensorkit::Error) -> CliError {
    CliError::Usage(e.to_string())
}

/// Runs Canny and the Hough transforms.
pub fn run(args: ImageLinesArgs) -> CliResult {
    if !(args.rho.is_finite() && args.rho > 0.0) {
        return Err(CliError::Usage(format!("--rho {} must be > 0", args.rho)));
    }
    if !(args.theta_deg.is_finite() && args.theta_deg > 0.0 && args.theta_deg <= 90.0) {
        return Err(CliError::Usage(format!("--theta-deg {} must be in (0, 90]", args.theta_deg)));
    }
    if !args.probabilistic && (args.min_length.is_some() || args.max_gap.is_some()) {
        return Err(CliError::Usage("--min-length and --max-gap need --probabilistic".into()));
    }
    let camera = match (&args.intrinsics, args.vertical) {
        (Some(text), _) => {
            let k = parse_numbers(text, 4, "--intrinsics").map_err(|e| CliError::Usage(e.to_string()))?;
            let d = match &args.distortion {
                Some(t) => parse_numbers(t, 5, "--distortion").map_err(|e| CliError::Usage(e.to_string()))?,
                None => vec![0.0; 5],
            };
            Some(PinholeCamera::new(k[0], k[1], k[2], k[3], [d[0], d[1], d[2], d[3], d[4]]).map_err(usage)?)
        }
        (None, true) => return Err(CliError::Usage("--vertical needs --intrinsics fx,fy,cx,cy".into())),
        (None, false) => None,
    };
    let theta = args.theta_deg.to_radians();
    let max = args.max.unwrap_or(usize::MAX);
    let (img, edges) = load_and_detect(&args.image, &args.canny)?;
    let vd = VerticalEdgeParams::for_image_height(img.height());
    let vertical_params = VerticalEdgeParams {
        max_tilt: args.max_tilt_deg.to_radians(),
        pixel_sigma: args.pixel_sigma,
        threshold: args.threshold.unwrap_or(vd.threshold),
        ..vd
    };
    vertical_params.validate().map_err(usage)?;
    let mut canvas = args.overlay.as_ref().map(|_| RgbCanvas::from_gray(img.view(), 0.6));
    let mut output = json!({
        "image": args.image.display().to_string(),
        "width": img.width(),
        "height": img.height(),
        "edge_pixels": edges.n_edges,
    });
    if args.probabilistic {
        let d = HoughSegmentsParams::default();
        let params = HoughSegmentsParams {
            rho: args.rho,
            theta,
            threshold: args.threshold.unwrap_or(d.threshold),
            min_length: args.min_length.unwrap_or(d.min_length),
            max_gap: args.max_gap.unwrap_or(d.max_gap),
            max_segments: max,
            ..d
        };
        let found = hough_segments(edges.edges.view(), &params).map_err(usage)?;
        if let Some(c) = canvas.as_mut() {
            c.mark_segments(&found.segments, [40, 255, 40], 2);
        }
        output["segments"] = json!(found.segments.iter().map(ImageSegmentJson::from).collect::<Vec<_>>());
    } else {
        let params = HoughLinesParams {
            rho: args.rho,
            theta,
            threshold: args.threshold.unwrap_or(100),
            max_lines: max,
            ..Default::default()
        };
        let found = hough_lines(edges.edges.view(), &params).map_err(usage)?;
        if let Some(c) = canvas.as_mut() {
            c.mark_lines(&found.lines, [40, 255, 40], 1);
        }
        output["lines"] = json!(found.lines.iter().map(ImageLineJson::from).collect::<Vec<_>>());
    }
    if args.vertical {
        let Some(cam) = camera.as_ref() else {
            return Err(CliError::Usage("--vertical needs --intrinsics fx,fy,cx,cy".into()));
        };
        let found = vertical_edges(edges.edges.view(), cam, &vertical_params)?;
        if let Some(c) = canvas.as_mut() {
            c.mark_vertical_edges(&found.edges, [255, 60, 200], 2);
        }
        output["bearings"] = json!(found.edges.iter().map(BearingJson::from).collect::<Vec<_>>());
    }
    if let (Some(path), Some(c)) = (&args.overlay, canvas) {
        write_canvas(path, c)?;
    }
    emit_json(&output, args.out.as_deref())
}
