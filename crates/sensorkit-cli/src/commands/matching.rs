//! `sensorkit match IMAGE1 IMAGE2 --detector sift|orb [--ratio 0.75]`: descriptor matches as JSON.

use super::features::{load_gray, run_descriptor_detector, DescriptorOptions, DetectorArg, WithDescriptors};
use super::{emit_json, CliError, CliResult};
use clap::{Args, ValueEnum};
use sensorkit::vision::{match_binary_descriptors, match_float_descriptors, Keypoint};
use serde_json::json;
use std::path::PathBuf;

/// The descriptor on the command line.
#[derive(Clone, Copy, Debug, ValueEnum, PartialEq, Eq)]
pub enum MatchDetectorArg {
    /// SIFT, Euclidean distance.
    Sift,
    /// ORB, Hamming distance.
    Orb,
}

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
    #[arg(long, value_enum)]
    detector: MatchDetectorArg,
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
    let detector = match args.detector {
        MatchDetectorArg::Sift => DetectorArg::Sift,
        MatchDetectorArg::Orb => DetectorArg::Orb,
    };
    let opts = DescriptorOptions { detector, max: args.max, threshold: None };
    let (a, b) = (load_gray(&args.image1)?, load_gray(&args.image2)?);
    let (fa, fb) = (run_descriptor_detector(&opts, &a)?, run_descriptor_detector(&opts, &b)?);
    let (ka, kb, matches): (Vec<Keypoint>, Vec<Keypoint>, _) = match (fa, fb) {
        (WithDescriptors::Sift(x), WithDescriptors::Sift(y)) => {
            let m = match_float_descriptors(&x.descriptors, &y.descriptors, args.ratio)?;
            (x.keypoints, y.keypoints, m)
        }
        (WithDescriptors::Orb(x), WithDescriptors::Orb(y)) => {
            let m = match_binary_descriptors(&x.descriptors, &y.descriptors, args.ratio)?;
            (x.keypoints, y.keypoints, m)
        }
        _ => return Err(CliError::Usage("both images must use the same detector".into())),
    };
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
