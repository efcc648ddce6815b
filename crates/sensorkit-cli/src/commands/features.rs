//! `sensorkit features IMAGE --detector harris|shi-tomasi|fast|orb|sift [...]`: keypoints as JSON.

use super::{emit_json, CliError, CliResult};
use clap::{Args, ValueEnum};
use sensorkit::io::image_file::{encode_rgb_png, read_gray_image};
use sensorkit::vision::{
    fast, good_features_to_track, orb, refine_corners, sift, CornerMeasure, CornerResponseParams, FastParams,
    GoodFeaturesParams, GrayImage, Keypoint, OrbFeatures, OrbParams, SiftFeatures, SiftParams, SubPixParams,
};
use serde_json::{json, Value};
use std::path::{Path, PathBuf};

/// The detector on the command line.
#[derive(Clone, Copy, Debug, ValueEnum, PartialEq, Eq)]
pub enum DetectorArg {
    /// OpenCV's goodFeaturesToTrack with the Harris measure.
    Harris,
    /// OpenCV's goodFeaturesToTrack (minimum eigenvalue).
    ShiTomasi,
    /// FAST-9 (or --arc 12) with non-maximum suppression.
    Fast,
    /// Oriented FAST and rotated BRIEF, on a pyramid.
    Orb,
    /// SIFT: DoG extrema with 128-D descriptors.
    Sift,
}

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
    #[arg(long, value_enum)]
    detector: DetectorArg,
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

/// Keypoints and, for ORB and SIFT, descriptors as JSON arrays.
pub struct Detected {
    /// The keypoints, strongest first.
    pub keypoints: Vec<Keypoint>,
    /// One JSON array per keypoint, when the detector has descriptors.
    pub descriptors: Option<Vec<Value>>,
}

fn usage(msg: String) -> CliError {
    CliError::Usage(msg)
}

/// Checks the options that every detector shares; out-of-range values are usage errors.
fn check(args: &FeaturesArgs) -> Result<(), CliError> {
    if let Some(q) = args.quality {
        if !(q > 0.0 && q <= 1.0) {
            return Err(usage(format!("--quality {q} must be in (0, 1]")));
        }
    }
    if let Some(d) = args.min_distance {
        if !(d >= 0.0 && d.is_finite()) {
            return Err(usage(format!("--min-distance {d} must be ≥ 0")));
        }
    }
    if let Some(b) = args.block_size {
        if b % 2 == 0 || b > 31 {
            return Err(usage(format!("--block-size {b} must be odd, 1…31")));
        }
    }
    if let Some(k) = args.k {
        if !k.is_finite() {
            return Err(usage(format!("--k {k} must be finite")));
        }
    }
    if let Some(t) = args.threshold {
        let ok = match args.detector {
            DetectorArg::Sift => t >= 0.0 && t.is_finite(),
            _ => (0.0..=255.0).contains(&t) && t.fract() == 0.0,
        };
        if !ok {
            return Err(usage(format!("--threshold {t} is out of range (FAST/ORB: an integer 0…255, SIFT: ≥ 0)")));
        }
    }
    if let Some(a) = args.arc {
        if !(9..=12).contains(&a) {
            return Err(usage(format!("--arc {a} must be 9…12")));
        }
    }
    if args.subpix == Some(0) {
        return Err(usage("--subpix must be at least 1".into()));
    }
    Ok(())
}

/// Loads an image as gray; a missing, corrupt or truncated file is a bad-input error naming it.
pub fn load_gray(path: &Path) -> Result<GrayImage, CliError> {
    read_gray_image(path).map_err(|e| CliError::Input(format!("cannot read image {}: {e}", path.display())))
}

fn detect(args: &FeaturesArgs, img: &GrayImage) -> Result<Detected, CliError> {
    let v = img.view();
    let keypoints = match args.detector {
        DetectorArg::Harris | DetectorArg::ShiTomasi => {
            let measure = if args.detector == DetectorArg::Harris {
                CornerMeasure::Harris { k: args.k.unwrap_or(0.04) }
            } else {
                CornerMeasure::MinEigenvalue
            };
            let d = GoodFeaturesParams::default();
            let response = CornerResponseParams {
                block_size: args.block_size.unwrap_or(3),
                measure,
                ..CornerResponseParams::default()
            };
            let params = GoodFeaturesParams {
                max_corners: args.max.unwrap_or(d.max_corners),
                quality_level: args.quality.unwrap_or(d.quality_level),
                min_distance: args.min_distance.unwrap_or(d.min_distance),
                response,
            };
            let mut kps = good_features_to_track(v, &params)?;
            if let Some(half_window) = args.subpix {
                let xy: Vec<[f32; 2]> = kps.iter().map(|k| [k.x, k.y]).collect();
                let refined = refine_corners(v, &xy, &SubPixParams { half_window, ..SubPixParams::default() })?;
                for (k, r) in kps.iter_mut().zip(refined) {
                    (k.x, k.y) = (r[0], r[1]);
                }
            }
            kps
        }
        DetectorArg::Fast => {
            let d = FastParams::default();
            let params = FastParams {
                threshold: args.threshold.map_or(d.threshold, |t| t as i32),
                arc_length: args.arc.unwrap_or(d.arc_length),
                nonmax_suppression: true,
            };
            let mut kps = fast(v, &params)?;
            if let Some(m) = args.max.filter(|&m| m > 0) {
                kps.truncate(m);
            }
            kps
        }
        DetectorArg::Orb | DetectorArg::Sift => return detect_with_descriptors(&args_view(args), img),
    };
    Ok(Detected { keypoints, descriptors: None })
}

/// The options the descriptor detectors read.
pub struct DescriptorOptions {
    /// ORB or SIFT.
    pub detector: DetectorArg,
    /// At most this many keypoints.
    pub max: Option<usize>,
    /// FAST threshold (ORB) or contrast threshold (SIFT).
    pub threshold: Option<f64>,
}

fn args_view(args: &FeaturesArgs) -> DescriptorOptions {
    DescriptorOptions { detector: args.detector, max: args.max, threshold: args.threshold }
}

/// A keypoint as the Keypoints JSON of INTERFACES.md.
pub fn keypoint_json(k: &Keypoint) -> Value {
    json!({ "x": k.x, "y": k.y, "score": k.score, "size": k.size, "angle": k.angle, "octave": k.octave })
}

/// Draws keypoints as circles (radius ≥ 3 px, or half the size) over the gray image.
pub fn write_overlay(path: &Path, img: &GrayImage, keypoints: &[Keypoint]) -> CliResult {
    let (w, h) = (img.width(), img.height());
    let mut rgb: Vec<u8> = img.as_slice().iter().flat_map(|&g| [g, g, g]).collect();
    let mut put = |x: i64, y: i64| {
        if x >= 0 && y >= 0 && (x as usize) < w && (y as usize) < h {
            let i = 3 * (y as usize * w + x as usize);
            rgb[i..i + 3].copy_from_slice(&[255, 40, 40]);
        }
    };
    for k in keypoints {
        let r = f64::from((k.size / 2.0).max(3.0));
        let steps = (8.0 * r).ceil() as usize;
        for s in 0..steps {
            let a = s as f64 / steps as f64 * std::f64::consts::TAU;
            put((f64::from(k.x) + r * a.cos()).round() as i64, (f64::from(k.y) + r * a.sin()).round() as i64);
        }
        put(k.x.round() as i64, k.y.round() as i64);
    }
    let png = encode_rgb_png(w, h, rgb)?;
    std::fs::write(path, png).map_err(|e| CliError::Input(format!("{}: {e}", path.display())))
}

/// Runs the detector and prints the keypoints.
pub fn run(args: FeaturesArgs) -> CliResult {
    check(&args)?;
    if args.descriptors && !matches!(args.detector, DetectorArg::Orb | DetectorArg::Sift) {
        return Err(usage("--descriptors needs --detector orb or sift".into()));
    }
    let img = load_gray(&args.image)?;
    let found = detect(&args, &img)?;
    let mut out = json!({
        "width": img.width(),
        "height": img.height(),
        "detector": format!("{:?}", args.detector).to_lowercase(),
        "keypoints": found.keypoints.iter().map(keypoint_json).collect::<Vec<_>>(),
    });
    if args.descriptors {
        out["descriptors"] = Value::Array(found.descriptors.unwrap_or_default());
    }
    if let Some(path) = &args.overlay {
        write_overlay(path, &img, &found.keypoints)?;
    }
    emit_json(&out, args.out.as_deref())
}

/// Keypoints with their descriptors, as the library gives them.
pub enum WithDescriptors {
    /// ORB: 256-bit descriptors.
    Orb(OrbFeatures),
    /// SIFT: 128 floats.
    Sift(SiftFeatures),
}

/// Runs ORB or SIFT with OpenCV's defaults, `--max` and `--threshold` applied.
pub fn run_descriptor_detector(opts: &DescriptorOptions, img: &GrayImage) -> Result<WithDescriptors, CliError> {
    match opts.detector {
        DetectorArg::Orb => {
            let d = OrbParams::default();
            let params = OrbParams {
                max_features: opts.max.unwrap_or(d.max_features),
                fast_threshold: opts.threshold.map_or(d.fast_threshold, |t| t as i32),
                ..d
            };
            Ok(WithDescriptors::Orb(orb(img.view(), &params)?))
        }
        DetectorArg::Sift => {
            let d = SiftParams::default();
            let params = SiftParams {
                max_features: opts.max.unwrap_or(d.max_features),
                contrast_threshold: opts.threshold.unwrap_or(d.contrast_threshold),
                ..d
            };
            Ok(WithDescriptors::Sift(sift(img.view(), &params)?))
        }
        other => Err(CliError::Usage(format!(
            "--detector {} has no descriptors; use orb or sift",
            format!("{other:?}").to_lowercase()
        ))),
    }
}

/// ORB or SIFT keypoints with descriptors as JSON arrays.
pub fn detect_with_descriptors(opts: &DescriptorOptions, img: &GrayImage) -> Result<Detected, CliError> {
    Ok(match run_descriptor_detector(opts, img)? {
        WithDescriptors::Orb(f) => Detected {
            descriptors: Some(f.descriptors.iter().map(|d| json!(d.to_vec())).collect()),
            keypoints: f.keypoints,
        },
        WithDescriptors::Sift(f) => Detected {
            descriptors: Some(f.descriptors.iter().map(|d| json!(d.to_vec())).collect()),
            keypoints: f.keypoints,
        },
    })
}
