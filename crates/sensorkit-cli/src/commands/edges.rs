//! `sensorkit edges IMAGE --out EDGES.png [--low 50 --high 150] [--blur SIGMA] [--l2] [--overlay FILE.png]`.

use super::{emit_json, CliError, CliResult};
use clap::Args;
use sensorkit::io::image_file::{encode_gray_png, encode_rgb_png, read_gray_image};
use sensorkit::vision::{canny, CannyParams, CannyResult, GrayImage, RgbCanvas};
use serde_json::json;
use std::path::{Path, PathBuf};

/// The Canny options shared by `edges` and `image-lines`.
#[derive(Args, Debug, Clone)]
pub struct CannyArgs {
    /// Hysteresis low threshold on the gradient magnitude (default 50).
    #[arg(long, default_value_t = 50.0)]
    pub low: f64,
    /// Hysteresis high threshold (default 150).
    #[arg(long, default_value_t = 150.0)]
    pub high: f64,
    /// Gaussian pre-blur σ in pixels; 0 (the default) is OpenCV's Canny without smoothing.
    #[arg(long, default_value_t = 0.0)]
    pub blur: f64,
    /// Use the L2 gradient norm √(dx² + dy²) instead of |dx| + |dy|.
    #[arg(long)]
    pub l2: bool,
}

impl CannyArgs {
    /// The validated parameters; a negative or non-finite value is a usage error.
    pub fn params(&self) -> Result<CannyParams, CliError> {
        for (name, v) in [("--low", self.low), ("--high", self.high), ("--blur", self.blur)] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(CliError::Usage(format!("{name} {v} must be a number ≥ 0")));
            }
        }
        if self.blur > 100.0 {
            return Err(CliError::Usage(format!("--blur {} must be at most 100 pixels", self.blur)));
        }
        Ok(CannyParams { low: self.low, high: self.high, l2_gradient: self.l2, blur_sigma: self.blur })
    }
}

/// Arguments of `sensorkit edges`.
#[derive(Args, Debug)]
#[command(
    after_help = "Examples:\n  sensorkit edges ../shared/data/opencv-samples/building.jpg --out building-edges.png\n  sensorkit edges ../shared/data/rgbd-frames/tum/color.png --out tum-edges.png --low 30 --high 90 --l2 --overlay tum-overlay.png\n\nReads PNG (8- or 16-bit), JPEG or PGM; colour is converted to gray with OpenCV's weights.\nWrites an 8-bit PNG, 255 on edge pixels and 0 elsewhere, and prints\n{\"width\", \"height\", \"edge_pixels\", ...}. With --blur 0 (the default) the edges are\nOpenCV's Canny(img, low, high, 3, L2gradient) pixel for pixel."
)]
pub struct EdgesArgs {
    /// The image: PNG, JPEG or PGM.
    image: PathBuf,
    /// The edge image to write (8-bit PNG).
    #[arg(long)]
    out: PathBuf,
    #[command(flatten)]
    canny: CannyArgs,
    /// Also write the edges in red over the (dimmed) image.
    #[arg(long)]
    overlay: Option<PathBuf>,
}

/// Reads the image and runs Canny with the validated options.
pub fn load_and_detect(image: &Path, canny_args: &CannyArgs) -> Result<(GrayImage, CannyResult), CliError> {
    let params = canny_args.params()?;
    let img = read_gray_image(image)?;
    let edges = canny(img.view(), &params)?;
    Ok((img, edges))
}

/// Writes bytes to a file, naming it on failure.
pub fn write_file(path: &Path, bytes: &[u8]) -> CliResult {
    if let Some(parent) = path.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(parent).map_err(|e| CliError::Input(format!("{}: {e}", parent.display())))?;
    }
    std::fs::write(path, bytes).map_err(|e| CliError::Input(format!("{}: {e}", path.display())))
}

/// Writes a canvas as PNG (an empty image cannot be a PNG: that is bad input).
pub fn write_canvas(path: &Path, canvas: RgbCanvas) -> CliResult {
    let png = encode_rgb_png(canvas.width, canvas.height, canvas.data)
        .map_err(|e| CliError::Input(format!("{}: {e}", path.display())))?;
    write_file(path, &png)
}

/// Runs Canny.
pub fn run(args: EdgesArgs) -> CliResult {
    let (img, edges) = load_and_detect(&args.image, &args.canny)?;
    let png =
        encode_gray_png(edges.edges.view()).map_err(|e| CliError::Input(format!("{}: {e}", args.image.display())))?;
    write_file(&args.out, &png)?;
    if let Some(path) = &args.overlay {
        let mut canvas = RgbCanvas::from_gray(img.view(), 0.6);
        for (x, y) in edges.edge_pixels() {
            canvas.put(x as i64, y as i64, [255, 40, 40]);
        }
        write_canvas(path, canvas)?;
    }
    let p = args.canny.params()?;
    emit_json(
        &json!({
            "image": args.image.display().to_string(),
            "width": img.width(),
            "height": img.height(),
            "edge_pixels": edges.n_edges,
            "low": p.low,
            "high": p.high,
            "l2": p.l2_gradient,
            "blur": p.blur_sigma,
            "out": args.out.display().to_string(),
        }),
        None,
    )
}
