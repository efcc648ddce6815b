//! `sensorkit stereo LEFT RIGHT --max-disparity D [--method bm|sgm] [--block B] --out DISP.pfm
//! [--focal F --baseline B --depth-out Z.pfm --sigma-out S.pfm] [--plot FILE.png]`.

use super::{emit_json, named, CliError, CliResult};
use clap::Args;
use sensorkit::io::image_file::read_gray_image;
use sensorkit::io::pfm::write_pfm;
use sensorkit::io::stereo_files::write_disparity_plot;
use sensorkit::vision::stereo::{depth_from_disparity, DenseMatcher, MatchingCost, StereoMethod, StereoRig};
use serde_json::json;
use std::path::PathBuf;
use std::time::Instant;

/// Arguments of `sensorkit stereo`.
#[derive(Args, Debug)]
#[command(
    after_help = "Examples:\n  sensorkit stereo ../shared/data/middlebury-stereo/tsukuba/im3.png ../shared/data/middlebury-stereo/tsukuba/im4.png --max-disparity 16 --out tsukuba.pfm --plot tsukuba.png\n  sensorkit stereo ../shared/data/middlebury-stereo/motorcycle-2014/motorcycle_left.png ../shared/data/middlebury-stereo/motorcycle-2014/motorcycle_right.png --max-disparity 64 --out moto.pfm --focal 994.978 --baseline 0.193001 --doffs 31.086 --depth-out moto_z.pfm --sigma-out moto_sigma.pfm\n\nThe pair must be rectified (rows aligned, the right camera to the right). Disparities\n0 <= d < D are searched. Disparity, depth (z = f b / (d + doffs), metres) and sigma\n(sigma_z = z^2 sigma_d / (f b)) are PFM files of the left image with +inf where invalid.\nPrints {\"width\", \"height\", \"valid_pixels\", \"density\", ..., \"time_ms\"}."
)]
pub struct StereoArgs {
    /// The left image (PNG, JPEG or PGM; colour is converted to gray).
    left: PathBuf,
    /// The right image, the same size.
    right: PathBuf,
    /// Number of disparities searched, 0 <= d < D (OpenCV's numDisparities).
    #[arg(long)]
    max_disparity: usize,
    /// The matcher: bm (window sums, like OpenCV StereoBM) or sgm (semi-global matching on
    /// census costs, the default).
    #[arg(long, value_parser = named(&StereoMethod::NAMES, StereoMethod::from_name), default_value = "sgm")]
    method: StereoMethod,
    /// Block side for bm, odd 3..21 (default 15).
    #[arg(long)]
    block: Option<usize>,
    /// Block-matching cost: sad (absolute differences of the x-Sobel pre-filter, the default) or
    /// census (Hamming distance of 5x5 census codes).
    #[arg(long, value_parser = named(&MatchingCost::NAMES, MatchingCost::from_name))]
    cost: Option<MatchingCost>,
    /// SGM paths: 5 (one sweep, default) or 8.
    #[arg(long)]
    paths: Option<usize>,
    /// The disparity PFM to write.
    #[arg(long)]
    out: PathBuf,
    /// Focal length in pixels (with --baseline: depth and sigma).
    #[arg(long)]
    focal: Option<f64>,
    /// Baseline in metres.
    #[arg(long)]
    baseline: Option<f64>,
    /// cx_right − cx_left in pixels (Middlebury's doffs; default 0).
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    doffs: f64,
    /// Disparity standard deviation for sigma_z, pixels (default 0.5).
    #[arg(long, default_value_t = 0.5)]
    disparity_sigma: f64,
    /// Write the depth PFM (metres) here; needs --focal and --baseline.
    #[arg(long)]
    depth_out: Option<PathBuf>,
    /// Write the depth sigma PFM (metres) here; needs --focal and --baseline.
    #[arg(long)]
    sigma_out: Option<PathBuf>,
    /// Write a colour-mapped disparity PNG here.
    #[arg(long)]
    plot: Option<PathBuf>,
}

/// Runs dense stereo.
pub fn run(args: StereoArgs) -> CliResult {
    let rig = match (args.focal, args.baseline) {
        (Some(f), Some(b)) => Some(
            StereoRig::new(f, 0.0, 0.0, b)
                .and_then(|r| r.with_doffs(args.doffs))
                .map_err(|e| CliError::Input(e.to_string()))?,
        ),
        (None, None) => None,
        _ => return Err(CliError::Usage("--focal and --baseline go together".into())),
    };
    if rig.is_none() && (args.depth_out.is_some() || args.sigma_out.is_some()) {
        return Err(CliError::Usage("--depth-out and --sigma-out need --focal and --baseline".into()));
    }
    let matcher = DenseMatcher::new(args.method, args.max_disparity, args.block, args.cost, args.paths)
        .map_err(|e| CliError::Usage(e.to_string()))?;
    let left = read_gray_image(&args.left)?;
    let right = read_gray_image(&args.right)?;
    let start = Instant::now();
    let map = matcher
        .compute(left.view(), right.view())
        .map_err(|e| CliError::Input(format!("{} / {}: {e}", args.left.display(), args.right.display())))?;
    let time_ms = start.elapsed().as_secs_f64() * 1e3;
    write_pfm(&args.out, &map.disparity)?;
    if let Some(path) = &args.plot {
        write_disparity_plot(path, &map.disparity, args.max_disparity as f32)?;
    }
    if let Some(rig) = rig {
        let depth = depth_from_disparity(&map.disparity, &rig, args.disparity_sigma)?;
        if let Some(path) = &args.depth_out {
            write_pfm(path, &depth.depth)?;
        }
        if let Some(path) = &args.sigma_out {
            write_pfm(path, &depth.sigma)?;
        }
    }
    let output = json!({
        "width": left.width(),
        "height": left.height(),
        "method": args.method.name(),
        "max_disparity": args.max_disparity,
        "valid_pixels": map.valid_pixels,
        "density": map.density(),
        "border_pixels": map.border_pixels,
        "ambiguous_pixels": map.ambiguous_pixels,
        "inconsistent_pixels": map.inconsistent_pixels,
        "speckle_pixels": map.speckle_pixels,
        "time_ms": time_ms,
        "out": args.out.display().to_string(),
    });
    emit_json(&output, None)
}
