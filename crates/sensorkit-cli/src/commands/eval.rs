//! `sensorkit eval ate|rpe --reference A --estimate B [--max-dt S] [--align] [--delta N --delta-unit frames|m]`.

use super::{emit_json, CliError, CliResult};
use clap::{Args, ValueEnum};
use sensorkit::eval::{ate, rpe, AteParams, DeltaUnit, ErrorStats, RpeParams};
use sensorkit::io::jsonl::pose_json;
use sensorkit::io::trajectory::read_trajectory;
use serde_json::{json, Value};
use std::path::PathBuf;

/// The metric.
#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum Metric {
    /// Absolute trajectory error (positions).
    Ate,
    /// Relative pose error over a delta.
    Rpe,
}

/// The unit of `--delta`.
#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum Unit {
    /// Matched poses.
    Frames,
    /// Metres of travelled path (along the estimate).
    M,
}

/// Arguments of `sensorkit eval`.
#[derive(Args, Debug)]
#[command(
    after_help = "Examples:\n  sensorkit eval ate --reference office-loc/truth.tum --estimate office-loc/trajectory.tum --align\n  sensorkit eval rpe --reference office-loc/truth.tum --estimate office-loc/trajectory.jsonl --delta 2 --delta-unit m\n\n(office-loc/ from `sensorkit localize office.jsonl --map office-map.json --out office-loc/`.)\n\nTrajectories are TUM text or JSON Lines ({\"t\", \"pose\"}), told apart by the extension (.jsonl).\nEach reference pose is matched to the nearest estimate within --max-dt (no interpolation);\nunmatched reference poses are skipped. Prints {\"ate_rmse\", \"matched\", ...} or\n{\"rpe_rmse\", \"rpe_rotation_rmse\", \"matched\", \"pairs\", ...}."
)]
pub struct EvalArgs {
    /// ate or rpe.
    metric: Metric,
    /// The reference (ground-truth) trajectory.
    #[arg(long)]
    reference: PathBuf,
    /// The estimated trajectory.
    #[arg(long)]
    estimate: PathBuf,
    /// Largest time difference of a match (s).
    #[arg(long, default_value_t = 0.01)]
    max_dt: f64,
    /// Align the estimate to the reference first (SE(2), no scale; ate only).
    #[arg(long)]
    align: bool,
    /// RPE delta (rpe only).
    #[arg(long, default_value_t = 1.0)]
    delta: f64,
    /// Unit of the RPE delta.
    #[arg(long, value_enum, default_value_t = Unit::Frames)]
    delta_unit: Unit,
    /// Write the JSON here instead of stdout.
    #[arg(long)]
    out: Option<PathBuf>,
}

fn stats_json(prefix: &str, s: &ErrorStats, out: &mut Value) {
    for (k, v) in [("mean", s.mean), ("median", s.median), ("std", s.std), ("min", s.min), ("max", s.max)] {
        out[format!("{prefix}{k}")] = json!(v);
    }
}

/// Checks the numeric arguments: they are usage errors (exit 2), not bad input.
fn validate(args: &EvalArgs) -> Result<(), CliError> {
    if !(args.max_dt.is_finite() && args.max_dt >= 0.0) {
        return Err(CliError::Usage(format!("--max-dt must be finite and ≥ 0 s, got {}", args.max_dt)));
    }
    if matches!(args.metric, Metric::Rpe) {
        if !(args.delta.is_finite() && args.delta > 0.0) {
            return Err(CliError::Usage(format!("--delta must be finite and > 0, got {}", args.delta)));
        }
        if matches!(args.delta_unit, Unit::Frames) && args.delta.fract() != 0.0 {
            return Err(CliError::Usage(format!("--delta in frames must be a whole number, got {}", args.delta)));
        }
    }
    Ok(())
}

/// Runs the metric.
pub fn run(args: EvalArgs) -> CliResult {
    validate(&args)?;
    let reference = read_trajectory(&args.reference, None)?;
    let estimate = read_trajectory(&args.estimate, None)?;
    let output = match args.metric {
        Metric::Ate => {
            let r = ate(&reference, &estimate, &AteParams { max_dt: args.max_dt, align: args.align })?;
            let mut v = json!({
                "ate_rmse": r.translation.rmse, "matched": r.matched,
                "reference_poses": reference.len(), "estimate_poses": estimate.len(),
                "aligned": args.align, "alignment": pose_json(&r.alignment),
            });
            stats_json("ate_", &r.translation, &mut v);
            v
        }
        Metric::Rpe => {
            if args.align {
                return Err(CliError::Usage("--align applies to ate only (the RPE does not depend on it)".into()));
            }
            let unit = match args.delta_unit {
                Unit::Frames => DeltaUnit::Frames,
                Unit::M => DeltaUnit::Metres,
            };
            let r = rpe(&reference, &estimate, &RpeParams { max_dt: args.max_dt, delta: args.delta, unit })?;
            let mut v = json!({
                "rpe_rmse": r.translation.rmse, "rpe_rotation_rmse": r.rotation.rmse,
                "matched": r.matched, "pairs": r.pairs, "delta": args.delta,
                "delta_unit": match unit { DeltaUnit::Frames => "frames", DeltaUnit::Metres => "m" },
            });
            stats_json("rpe_", &r.translation, &mut v);
            v
        }
    };
    emit_json(&output, args.out.as_deref())
}
