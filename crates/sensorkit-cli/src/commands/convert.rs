//! `sensorkit convert IN OUT.jsonl`: any supported log as JSON Lines.

use super::{CliError, CliResult};
use clap::Args;
use sensorkit::io::jsonl::write_log;
use sensorkit::io::{read_any_log, ReadOptions};
use std::path::PathBuf;

/// Arguments of `sensorkit convert`.
#[derive(Args, Debug)]
#[command(
    after_help = "Examples:\n  sensorkit convert ../shared/data/mines-paristech-breezyslam/exp1.dat.gz exp1.jsonl\n  sensorkit convert ../shared/data/intel-lab-mrpt/intel_odom_scans.txt.gz intel.jsonl.gz --lenient\n\nIN is a JSON Lines log, a BreezySLAM .dat, an MRPT text log, Victoria Park dead reckoning, a CARMEN\nlog (.clf, .log) or a CMU Plaza <log>_DR.txt.gz (.gz accepted). OUT must end in .jsonl or .jsonl.gz. Prints {\"records\", \"warnings\", \"skipped_lines\"}."
)]
pub struct ConvertArgs {
    /// Input log.
    input: PathBuf,
    /// Output JSON Lines log.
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
    if !(name.ends_with(".jsonl") || name.ends_with(".jsonl.gz")) {
        return Err(CliError::Usage(format!("OUT \"{name}\" must end in .jsonl or .jsonl.gz")));
    }
    let log = read_any_log(&args.input, &ReadOptions { strict: args.strict, lenient: args.lenient })?;
    super::require_records(&log.records, &args.input)?;
    super::print_warnings(&log.warnings);
    write_log(&args.output, &log.records)?;
    super::emit_json(
        &serde_json::json!({"records": log.records.len(), "warnings": log.warnings.len(), "skipped_lines": log.skipped_lines}),
        None,
    )
}
