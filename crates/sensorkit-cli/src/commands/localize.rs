//! `sensorkit localize LOG --map MAP --out DIR [--filter ekf|ukf]`.

use super::{consistency_json, emit_json, CliError, CliResult};
use clap::Args;
use sensorkit::io::map::{read_map, write_map};
use sensorkit::io::trajectory::{write_trajectory, TrajectoryFormat};
use sensorkit::io::{read_any_log_with_map, ReadOptions};
use sensorkit::localization::{localize_log, FilterKind, LocalizationParams, LogLocalizationParams, RangeSetting};
use sensorkit::trajectory::truth_trajectory;
use serde_json::json;
use std::path::PathBuf;
use std::time::Instant;

/// Arguments of `sensorkit localize`.
#[derive(Args, Debug)]
#[command(
    after_help = "Examples:\n  sensorkit localize office.jsonl --map office-map.json --out office-loc/\n  sensorkit localize ../shared/data/plaza-range-only-cmu/Plaza1 --out plaza1-ukf/ --filter ukf\n\n(office.jsonl and office-map.json from `sensorkit simulate --scenario office --seed 1 --out office.jsonl\n--map office-map.json`.) LOG is a log in any supported format (JSON Lines, BreezySLAM, MRPT, CARMEN,\nVictoria Park), or a CMU Plaza data set by its prefix or one of its files, whose beacons are the map\nwhen --map is not given. An empty log is bad input (exit 3).\nWrites DIR/trajectory.jsonl (pose and covariance), DIR/trajectory.tum and DIR/summary.json, also\nprinted (counts, timings, NIS, and with truth records ate_rmse and NEES: mean, median, fraction inside\nthe 95% band and a verdict, consistency_flagged when one is outside its band; a rank-deficient\ncovariance's NEES is taken on its supported subspace; divergence_warnings when most updates are gated\nor the NIS is far outside its band, and DIR/truth.tum for\n`sensorkit eval ate --reference DIR/truth.tum --estimate DIR/trajectory.tum`).\n\n--range-scale (default auto): every range is divided by the scale. auto estimates it, for logs whose\nonly observations are ranges (no landmarks, scan or sonar records), as the scale in 0.90..1.10 (grid step 0.02, then golden section to 5e-4) that minimizes the\nmean NIS of the range updates (capped at the gate): the innovations alone, no truth. Other logs keep\ntheir ranges. none keeps the raw ranges; a number is used as given. summary.json reports range_scale\nand range_scale_source (estimated, given, none).\n\n--range-sigma (default auto): the σ of every range. auto estimates it, for logs whose only\nobservations are ranges, by covariance matching: the σ at which the mean NIS of the range updates\ninside the gate is its expected value (0.988 for the default gate), found by false position in\n0.01..10 m, together with an auto scale (the two searches alternate until the scale repeats).\nOther logs keep their records' σ. none keeps the records' σ; a number is used as given.\nsummary.json reports range_sigma (null: the records' own) and range_sigma_source."
)]
pub struct LocalizeArgs {
    /// The log.
    log: PathBuf,
    /// The map (JSON, {"landmarks": [...]}).
    #[arg(long)]
    map: Option<PathBuf>,
    /// Output folder.
    #[arg(long)]
    out: PathBuf,
    /// The filter.
    #[arg(long, value_parser = super::named(&FilterKind::NAMES, FilterKind::from_name), default_value = "ekf")]
    filter: FilterKind,
    /// Range scale: auto (estimate from the innovations, range-only logs), none, or a number.
    #[arg(long, default_value = "auto")]
    range_scale: String,
    /// Range σ (m): auto (estimate from the innovations, range-only logs), none, or a number.
    #[arg(long, default_value = "auto")]
    range_sigma: String,
    /// Stop at a decreasing time stamp instead of warning.
    #[arg(long)]
    strict: bool,
}

/// `auto`, `none` or a number > 0.
fn parse_setting(text: &str, option: &str) -> Result<RangeSetting, CliError> {
    RangeSetting::parse(text)
        .ok_or_else(|| CliError::Usage(format!("--{option} must be auto, none or a number > 0, got \"{text}\"")))
}

/// Runs the localization.
pub fn run(args: LocalizeArgs) -> CliResult {
    let range_scale = parse_setting(&args.range_scale, "range-scale")?;
    let range_sigma = parse_setting(&args.range_sigma, "range-sigma")?;
    let started = Instant::now();
    let (log, own_map) = read_any_log_with_map(&args.log, &ReadOptions { strict: args.strict, ..Default::default() })?;
    super::require_records(&log.records, &args.log)?;
    let map = match (&args.map, own_map) {
        (Some(m), _) => read_map(m)?,
        (None, Some(own)) => own,
        (None, None) => {
            return Err(CliError::Usage(format!(
                "--map MAP is required for {} (only a Plaza log has its own map)",
                args.log.display()
            )))
        }
    };
    let (records, warnings) = (log.records, log.warnings);
    let read_s = started.elapsed().as_secs_f64();
    let filter = args.filter;
    let params = LogLocalizationParams {
        localization: LocalizationParams { filter, ..Default::default() },
        range_scale,
        range_sigma,
        ..Default::default()
    };
    let result = localize_log(&records, &map, &params)?;
    let out = &result.localization;
    std::fs::create_dir_all(&args.out).map_err(|e| CliError::Input(format!("{}: {e}", args.out.display())))?;
    write_trajectory(&args.out.join("trajectory.jsonl"), &out.trajectory, TrajectoryFormat::JsonLines)?;
    write_trajectory(&args.out.join("trajectory.tum"), &out.trajectory, TrajectoryFormat::Tum)?;
    if args.map.is_none() {
        write_map(&args.out.join("map.json"), &map)?;
    }
    let truth = truth_trajectory(&records);
    if !truth.is_empty() {
        write_trajectory(&args.out.join("truth.tum"), &truth, TrajectoryFormat::Tum)?;
    }
    super::print_warnings(&warnings);
    super::print_warnings(&result.warnings);
    let s = &out.stats;
    let mut summary = json!({
        "command": "localize",
        "filter": filter.name(),
        "records": records.len(),
        "landmarks_in_map": map.landmarks().len(),
        "poses": out.trajectory.len(),
        "predictions": s.predictions,
        "updates_applied": s.applied,
        "updates_rejected_by_gate": s.rejected,
        "observations_of_unknown_landmarks": s.unknown,
        "observations_unassociated": s.unassociated,
        "skipped_records": out.skipped_records,
        "warnings": warnings.len() + result.warnings.len(),
        "divergence_warnings": result.warnings,
        "gate_probability": params.localization.gate_probability,
        "range_scale": result.range_scale,
        "range_scale_source": result.range_scale_source.name(),
        "range_sigma": result.range_sigma,
        "range_sigma_source": result.range_sigma_source.name(),
        "consistency_flagged": result.flagged(),
        "timing_s": {
            "read": read_s, "range_scale": result.range_model_seconds, "localize": result.filter_seconds,
            "per_record_us": 1e6 * result.filter_seconds / records.len().max(1) as f64,
        },
    });
    if let Some(nis) = &result.nis {
        summary["nis"] = consistency_json(nis);
    }
    if let Some(ate) = out.ate_rmse() {
        summary["ate_rmse"] = json!(ate);
        summary["truth_poses"] = json!(out.truth_errors.len());
    }
    if let Some(nees) = &result.nees {
        summary["nees"] = consistency_json(nees);
    }
    emit_json(&summary, Some(&args.out.join("summary.json")))?;
    emit_json(&summary, None)
}
