//! `sensorkit match IMAGE1 IMAGE2 --detector sift|orb [--ratio 0.75]`: descriptor matches as JSON.

use super::features::load_gray;
use super::{emit_json, named, CliError, CliResult};
use clap::Args;
use sensorkit::vision::{
    detect_keypoints_with, match_descriptors, Detector, DetectorKind, DetectorWorkspace, GrayImage, Keypoint,
};
use serde_json::json;
use std::path::PathBuf;

/// Arguments of `sensorkit match`.
#[derive(Args, Debug)]
#[command(after_help = "Examples:
  sensorkit match ../shared/data/opencv-samples/graf1.png ../shared/data/opencv-samples/graf3.png --detector sift --max 500
  sensorkit match ../shared/data/opencv-samples/box.png ../shared/data/opencv-samples/box_in_scene.png --detector orb --ratio 0.8 --max 1000

Prints {\"matches\": [{\"a\": [x, y], \"b\": [x, y], \"distance\"}], \"keypoints_a\", \"keypoints_b\"}, best
first: for every keypoint of IMAGE1 the two nearest descriptors of IMAGE2 (L2 for SIFT, Hamming for ORB),
kept when the nearest is closer than --ratio times the second (Lowe's ratio test, default 0.75).
Exit status: 0 on success, 2 for bad arguments (ratio outside (0, 1]), 3 when an image cannot be read.")]
pub struct MatchArgs {
    /// The first image.
    image1: PathBuf,
    /// The second image.
    image2: PathBuf,
    /// The detector and descriptor.
    #[arg(long, value_parser = named(&["sift", "orb"], DetectorKind::from_name))]
    detector: DetectorKind,
    /// Lowe's ratio, in (0, 1] (default 0.75).
    #[arg(long, default_value_t = 0.75, allow_negative_numbers = true)]
    ratio: f64,
    /// At most this many keypoints per image (ORB default 500, SIFT all).
    #[arg(long)]
    max: Option<usize>,
    /// Write the JSON here instead of stdout.
    #[arg(long)]
    out: Option<PathBuf>,
}

/// Runs detection on both images and matches their descriptors.
pub fn run(args: MatchArgs) -> CliResult {
    if !(args.ratio > 0.0 && args.ratio <= 1.0) {
        return Err(CliError::Usage(format!("--ratio {} must be in (0, 1]", args.ratio)));
    }
    let mut detector = Detector::with_defaults(args.detector);
    match &mut detector {
        Detector::Orb(p) => p.max_features = args.max.unwrap_or(p.max_features),
        Detector::Sift(p) => p.max_features = args.max.unwrap_or(p.max_features),
        _ => {}
    }
    // One workspace for both images: SIFT allocates its pyramid once.
    let mut workspace = DetectorWorkspace::default();
    let mut detect = |img: &GrayImage| -> Result<(Vec<Keypoint>, _), CliError> {
        let found = detect_keypoints_with(img.view(), &detector, &mut workspace)?;
        let d = found.descriptors.ok_or_else(|| CliError::Usage("the detector has no descriptors".into()))?;
        Ok((found.keypoints, d))
    };
    let (ka, da) = detect(&load_gray(&args.image1)?)?;
    let (kb, db) = detect(&load_gray(&args.image2)?)?;
    let matches = match_descriptors(&da, &db, args.ratio)?;
    let list: Vec<_> = matches
        .iter()
        .map(|m| {
            let (p, q) = (ka[m.query], kb[m.train]);
            json!({ "a": [p.x, p.y], "b": [q.x, q.y], "distance": m.distance, "query": m.query, "train": m.train })
        })
        .collect();
    let out = json!({ "matches": list, "keypoints_a": ka.len(), "keypoints_b": kb.len(), "ratio": args.ratio });
    emit_json(&out, args.out.as_deref())
}
