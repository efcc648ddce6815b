//! `sensorkit inspect FILE`: what a file holds, as JSON.

use super::{emit_json, CliResult};
use clap::Args;
use sensorkit::io::inspect::inspect_file;
use std::path::PathBuf;

/// Arguments of `sensorkit inspect`.
#[derive(Args, Debug)]
#[command(
    after_help = "Examples:\n  sensorkit simulate --scenario office --seed 1 --duration 5 --out office-short.jsonl\n  sensorkit inspect office-short.jsonl\n  sensorkit inspect ../shared/data/intel-lab-mrpt/intel_odom_scans.txt.gz\n\nPrints {\"kind\", \"file\", \"bytes\", ...}. A log (JSON Lines, CARMEN, MRPT text, BreezySLAM, Victoria Park,\nPlaza) gives its format, record types and counts, the time span, each scan angle grid with its beam\ncount and the reading classes; a cloud (PCD, PLY, KITTI .bin) its points, fields and bounds; an image\n(PNG, JPEG, PGM) its size, channels and bit depth; also PFM, MCAP (topics and counts), maps and\ntrajectories. Other text files are reported as text."
)]
pub struct InspectArgs {
    /// The file to summarize.
    file: PathBuf,
}

/// Runs the command.
pub fn run(args: InspectArgs) -> CliResult {
    emit_json(&inspect_file(&args.file)?.to_json(), None)
}
