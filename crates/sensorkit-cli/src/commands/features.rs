//! `sensorkit features IMAGE --detector harris|shi-tomasi|fast|orb|sift [...]`: keypoints as JSON.

use super::{emit_json, named, CliError, CliResult};
use clap::Args;
use sensorkit::io::image_file::read_gray_image;
use sensorkit::io::output::KeypointsJson;
use sensorkit::vision::{detect_keypoints, Detector, DetectorKind, DetectorOptions, GrayImage, RgbCanvas};
use std::path::{Path, PathBuf};

/// Arguments of `sensorkit features`.
#[derive(Args, Debug)]
#[command(after_help = "Examples:
  sensorkit features ../shared/data/opencv-samples/blox.jpg --detector shi-tomasi --max 200 --min-distance 8
  sensorkit features ../shared/data/opencv-samples/blox.jpg --detector fast --threshold 30 --overlay fast.png
  sensorkit features ../shared/data/opencv-samples/graf1.png --detector sift --max 500 --descriptors

Prints {\"width\", \"height\", \"keypoints\": [{\"x\", \"y\", \"score\", \"size\", \"angle\", \"octave\"}]}, strongest
first; x is the column and y the row, pixel centres at integers. harris and shi-tomasi are OpenCV's
goodFeaturesToTrack (defaults --max 1000 --quality 0.01 --min-distance 10 --block-size 3 --k 0.04; --subpix W
refines each corner on a (2W+1)² window as cornerSubPix does). fast is FastFeatureDetector TYPE_9_16 with
non-maximum suppression (--threshold 20). orb and sift use OpenCV's defaults (ORB: 500 features, 8 levels at
1.2; SIFT: all features, 3 layers per octave, contrast 0.04, edge 10); --max limits their count.
--descriptors adds \"descriptors\", one array per keypoint (u8 for ORB, f32 for SIFT). --overlay draws the
keypoints over the image as a PNG.

Exit status: 0 on success, 2 for bad arguments (negative threshold, quality outside (0, 1], even block size),
3 when the image cannot be read or decoded.")]
pub struct FeaturesArgs {
    /// The image: PNG (8 or 16 bit), JPEG or PGM; colour is converted to gray.
    image: PathBuf,
    /// The detector.
    #[arg(long, value_parser = named(&DetectorKind::NAMES, DetectorKind::from_name))]
    detector: DetectorKind,
    /// Keep at most this many keypoints (goodFeaturesToTrack default 1000, ORB 500, FAST and SIFT all; 0 = all).
    #[arg(long)]
    max: Option<usize>,
    /// goodFeaturesToTrack quality level in (0, 1] (default 0.01).
    #[arg(long)]
    quality: Option<f64>,
    /// goodFeaturesToTrack minimum distance in pixels (default 10).
    #[arg(long)]
    min_distance: Option<f64>,
    /// Corner window, odd (default 3).
    #[arg(long)]
    block_size: Option<usize>,
    /// Harris k (default 0.04).
    #[arg(long)]
    k: Option<f64>,
    /// FAST / ORB intensity threshold 0…255 (default 20); SIFT contrast threshold (default 0.04).
    #[arg(long, allow_negative_numbers = true)]
    threshold: Option<f64>,
    /// FAST arc length, 9…12 (default 9).
    #[arg(long)]
    arc: Option<usize>,
    /// Refine harris / shi-tomasi corners to sub-pixel on a (2W+1)² window.
    #[arg(long)]
    subpix: Option<usize>,
    /// Add the descriptors (orb and sift).
    #[arg(long)]
    descriptors: bool,
    /// Draw the keypoints over the image into this PNG.
    #[arg(long)]
    overlay: Option<PathBuf>,
    /// Write the JSON here instead of stdout.
    #[arg(long)]
    out: Option<PathBuf>,
}

fn usage(msg: String) -> CliError {
    CliError::Usage(msg)
}

/// The detector the options ask for; out-of-range values are usage errors.
fn detector(args: &FeaturesArgs) -> Result<Detector, CliError> {
    let bad = |ok: bool, msg: String| if ok { Ok(()) } else { Err(usage(msg)) };
    if let Some(q) = args.quality {
        bad(q > 0.0 && q <= 1.0, format!("--quality {q} must be in (0, 1]"))?;
    }
    if let Some(d) = args.min_distance {
        bad(d >= 0.0 && d.is_finite(), format!("--min-distance {d} must be ≥ 0"))?;
    }
    if let Some(b) = args.block_size {
        bad(b % 2 == 1 && b <= 31, format!("--block-size {b} must be odd, 1…31"))?;
    }
    if let Some(k) = args.k {
        bad(k.is_finite(), format!("--k {k} must be finite"))?;
    }
    if let Some(t) = args.threshold {
        let ok = match args.detector {
            DetectorKind::Sift => t >= 0.0 && t.is_finite(),
            _ => (0.0..=255.0).contains(&t) && t.fract() == 0.0,
        };
        bad(ok, format!("--threshold {t} is out of range (FAST/ORB: an integer 0…255, SIFT: ≥ 0)"))?;
    }
    if let Some(a) = args.arc {
        bad((9..=12).contains(&a), format!("--arc {a} must be 9…12"))?;
    }
    bad(args.subpix != Some(0), "--subpix must be at least 1".into())?;
    bad(!args.descriptors || args.detector.has_descriptors(), "--descriptors needs --detector orb or sift".into())?;
    let options = DetectorOptions {
        max: args.max,
        quality: args.quality,
        min_distance: args.min_distance,
        block_size: args.block_size,
        k: args.k,
        threshold: args.threshold,
        arc: args.arc,
        subpix: args.subpix,
    };
    Ok(Detector::with_options(args.detector, &options))
}

/// Loads an image as gray; a missing, corrupt or truncated file is a bad-input error naming it.
pub fn load_gray(path: &Path) -> Result<GrayImage, CliError> {
    read_gray_image(path).map_err(|e| CliError::Input(format!("cannot read image {}: {e}", path.display())))
}

/// Runs the detector and prints the keypoints.
pub fn run(args: FeaturesArgs) -> CliResult {
    let detector = detector(&args)?;
    let img = load_gray(&args.image)?;
    let found = detect_keypoints(img.view(), &detector)?;
    // The output names the detector without its hyphen (`shitomasi`), as it always has.
    let name = args.detector.name().replace('-', "");
    let descriptors = found.descriptors.as_ref().filter(|_| args.descriptors);
    let out = KeypointsJson::new(img.width(), img.height(), &name, &found.keypoints, descriptors);
    if let Some(path) = &args.overlay {
        let mut canvas = RgbCanvas::from_gray(img.view(), 1.0);
        canvas.mark_keypoints(&found.keypoints, [255, 40, 40]);
        super::edges::write_canvas(path, canvas)?;
    }
    emit_json(&out, args.out.as_deref())
}
