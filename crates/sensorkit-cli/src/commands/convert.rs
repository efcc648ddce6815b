//! `sensorkit convert IN OUT`: any supported log as JSON Lines, or as MCAP for Foxglove.

use super::{CliError, CliResult};
use clap::Args;
use sensorkit::io::jsonl::write_log;
use sensorkit::io::mcap::{write_mcap, McapContent};
use sensorkit::io::{read_any_log, ReadOptions};
use sensorkit::odometry::{dead_reckon_log, DeadReckoningParams};
use std::path::PathBuf;

/// Arguments of `sensorkit convert`.
#[derive(Args, Debug)]
#[command(
    after_help = "Examples:\n  sensorkit simulate --scenario office --seed 1 --duration 5 --out office-short.jsonl\n  sensorkit convert office-short.jsonl office-short.mcap\n  sensorkit convert ../shared/data/mines-paristech-breezyslam/exp1.dat.gz exp1.jsonl\n  sensorkit convert ../shared/data/intel-lab-mrpt/intel_odom_scans.txt.gz intel.jsonl.gz --lenient\n\nIN is a JSON Lines log, a BreezySLAM .dat, an MRPT text log, Victoria Park dead reckoning, a CARMEN\nlog (.clf, .log) or a CMU Plaza <log>_DR.txt.gz (.gz accepted). OUT must end in .jsonl, .jsonl.gz or .mcap. An .mcap file holds protobuf Foxglove messages: /scan\n(LaserScan), /tf (map -> odom -> base_link -> laser), /odometry (dead reckoning) and /truth (PosesInFrame),\n/features (SceneUpdate of landmark observations). Prints {\"records\", \"warnings\", \"skipped_lines\"} (and\n\"topics\" with the message count of each topic for MCAP)."
)]
pub struct ConvertArgs {
    /// Input log.
    input: PathBuf,
    /// Output: a JSON Lines log (.jsonl, .jsonl.gz) or an MCAP file (.mcap).
    output: PathBuf,
    /// Stop at a decreasing time stamp instead of warning.
    #[arg(long)]
    strict: bool,
    /// Skip malformed lines (counted) instead of stopping.
    #[arg(long)]
    lenient: bool,
}

/// Runs the conversion.
pub fn run(args: ConvertArgs) -> CliResult {
    let name = args.output.to_string_lossy();
    let mcap = name.ends_with(".mcap");
    if !(name.ends_with(".jsonl") || name.ends_with(".jsonl.gz") || mcap) {
        return Err(CliError::Usage(format!("OUT \"{name}\" must end in .jsonl, .jsonl.gz or .mcap")));
    }
    let log = read_any_log(&args.input, &ReadOptions { strict: args.strict, lenient: args.lenient })?;
    super::require_records(&log.records, &args.input)?;
    super::print_warnings(&log.warnings);
    let mut out = serde_json::json!({"records": log.records.len(), "warnings": log.warnings.len(), "skipped_lines": log.skipped_lines});
    if mcap {
        // A log without motion records still converts, without /odometry.
        let odometry = dead_reckon_log(&log.records, &DeadReckoningParams::default()).ok();
        let content = McapContent {
            records: &log.records,
            odometry: odometry.as_ref().map(|o| &o.trajectory),
            estimate: None,
            features: &[],
            map: None,
        };
        let summary = write_mcap(&args.output, &content)?;
        out["topics"] = serde_json::json!(summary.topics);
        out["messages"] = serde_json::json!(summary.messages());
    } else {
        write_log(&args.output, &log.records)?;
    }
    super::emit_json(&out, None)
}
