//! `sensorkit localize LOG --map MAP --out DIR [--filter ekf|ukf]`.

use super::{emit_json, CliError, CliResult};
use clap::{Args, ValueEnum};
use sensorkit::filters::consistency::{chi2_band, time_averaged_nis};
use sensorkit::io::jsonl::{read_log, LogReadOptions};
use sensorkit::io::map::{read_map, write_map};
use sensorkit::io::plaza::{read_plaza, PlazaOptions};
use sensorkit::io::trajectory::{write_trajectory, TrajectoryFormat};
use sensorkit::localization::{
    estimate_range_model, estimate_range_scale, estimate_range_sigma, has_only_range_observations, localize,
    scale_ranges, set_range_sigma, FilterKind, LocalizationParams, RangeModelParams, RangeScaleParams,
    RangeSigmaParams,
};
use sensorkit::trajectory::truth_trajectory;
use serde_json::json;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// The filter.
#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum Filter {
    /// Extended Kalman filter.
    Ekf,
    /// Unscented Kalman filter.
    Ukf,
}

/// Arguments of `sensorkit localize`.
#[derive(Args, Debug)]
#[command(
    after_help = "Examples:\n  sensorkit localize run.jsonl --map map.json --out out/\n  sensorkit localize ../shared/data/plaza-range-only-cmu/Plaza1 --out out/ --filter ukf\n\nLOG is a JSON Lines log (odometry, control, landmarks, ranges, truth records), or the prefix of a\nCMU Plaza data set (PREFIX_DR.txt.gz ... exist), whose beacons are the map when --map is not given.\nWrites DIR/trajectory.jsonl (pose and covariance), DIR/trajectory.tum and DIR/summary.json\n(counts, timings, NIS, and with truth records ate_rmse and NEES statistics, and DIR/truth.tum for\n`sensorkit eval ate --reference DIR/truth.tum --estimate DIR/trajectory.tum`).\n\n--range-scale (default auto): every range is divided by the scale. auto estimates it, for logs whose\nonly observations are ranges, as the scale in 0.90..1.10 (step 0.01, then 0.001) that minimizes the\nmean NIS of the range updates (capped at the gate): the innovations alone, no truth. Other logs keep\ntheir ranges. none keeps the raw ranges; a number is used as given. summary.json reports range_scale\nand range_scale_source (estimated, given, none).\n\n--range-sigma (default auto): the σ of every range. auto estimates it, for logs whose only\nobservations are ranges, by covariance matching: the σ at which the mean NIS of the range updates\ninside the gate is its expected value (0.988 for the default gate), found by bisection in\n0.01..10 m, together with an auto scale (the two searches alternate until the scale repeats).\nOther logs keep their records' σ. none keeps the records' σ; a number is used as given.\nsummary.json reports range_sigma (null: the records' own) and range_sigma_source."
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
    #[arg(long, value_enum, default_value_t = Filter::Ekf)]
    filter: Filter,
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

fn plaza_prefix(log: &Path) -> Option<(PathBuf, String)> {
    let name = log.file_name()?.to_str()?.to_string();
    let dir = log.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new(".")).to_path_buf();
    dir.join(format!("{name}_DR.txt.gz")).is_file().then_some((dir, name))
}

/// What `--range-scale` and `--range-sigma` ask for.
#[derive(Clone, Copy)]
enum RangeScale {
    Auto,
    None,
    Given(f64),
}

fn parse_range_scale(text: &str, option: &str) -> Result<RangeScale, CliError> {
    match text {
        "auto" => Ok(RangeScale::Auto),
        "none" => Ok(RangeScale::None),
        _ => match text.parse::<f64>() {
            Ok(v) if v.is_finite() && v > 0.0 => Ok(RangeScale::Given(v)),
            _ => Err(CliError::Usage(format!("--{option} must be auto, none or a number > 0, got \"{text}\""))),
        },
    }
}

/// Runs the localization.
pub fn run(args: LocalizeArgs) -> CliResult {
    let range_scale = parse_range_scale(&args.range_scale, "range-scale")?;
    let range_sigma = parse_range_scale(&args.range_sigma, "range-sigma")?;
    let started = Instant::now();
    let mut warnings = Vec::new();
    let (records, map) = match plaza_prefix(&args.log) {
        Some((dir, name)) => {
            let plaza = read_plaza(&dir, &name, &PlazaOptions::default())?;
            let map = match &args.map {
                Some(m) => read_map(m)?,
                None => plaza.map,
            };
            (plaza.records, map)
        }
        None => {
            let map_path = args
                .map
                .as_ref()
                .ok_or_else(|| CliError::Usage("--map MAP is required for a JSON Lines log".into()))?;
            let log = read_log(&args.log, &LogReadOptions { strict: args.strict })?;
            warnings = log.warnings;
            (log.records, read_map(map_path)?)
        }
    };
    let read_s = started.elapsed().as_secs_f64();
    let filter = match args.filter {
        Filter::Ekf => FilterKind::Ekf,
        Filter::Ukf => FilterKind::Ukf,
    };
    let params = LocalizationParams { filter, ..Default::default() };
    let t_scale = Instant::now();
    let range_only = has_only_range_observations(&records);
    let (mut sigma, mut sigma_source): (Option<f64>, &str) = match range_sigma {
        RangeScale::Given(v) => (Some(v), "given"),
        _ => (None, "none"),
    };
    let (scale, scale_source) = match range_scale {
        RangeScale::None => (1.0, "none"),
        RangeScale::Given(v) => (v, "given"),
        RangeScale::Auto if range_only && matches!(range_sigma, RangeScale::Auto) => {
            let search = RangeModelParams {
                scale: RangeScaleParams { localization: params, ..Default::default() },
                ..Default::default()
            };
            match estimate_range_model(&records, &map, &search)? {
                Some(e) => {
                    (sigma, sigma_source) = (Some(e.sigma.sigma), "estimated");
                    (e.scale.scale, "estimated")
                }
                None => (1.0, "none"),
            }
        }
        RangeScale::Auto if range_only => {
            let search = RangeScaleParams { localization: params, ..Default::default() };
            let input = match sigma {
                Some(v) => set_range_sigma(&records, v),
                None => records.clone(),
            };
            match estimate_range_scale(&input, &map, &search)? {
                Some(e) => (e.scale, "estimated"),
                None => (1.0, "none"),
            }
        }
        RangeScale::Auto => (1.0, "none"),
    };
    let mut used = if scale == 1.0 { records.clone() } else { scale_ranges(&records, scale) };
    if range_only && matches!(range_sigma, RangeScale::Auto) && sigma_source == "none" {
        let search = RangeSigmaParams { localization: params, ..Default::default() };
        if let Some(e) = estimate_range_sigma(&used, &map, &search)? {
            (sigma, sigma_source) = (Some(e.sigma), "estimated");
        }
    }
    if let Some(v) = sigma {
        used = set_range_sigma(&used, v);
    }
    let scale_s = t_scale.elapsed().as_secs_f64();
    let t0 = Instant::now();
    let out = localize(&used, &map, &params)?;
    let run_s = t0.elapsed().as_secs_f64();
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
    for w in &warnings {
        eprintln!("warning: {w}");
    }
    let s = &out.stats;
    let mut summary = json!({
        "command": "localize",
        "filter": match filter { FilterKind::Ekf => "ekf", FilterKind::Ukf => "ukf" },
        "records": records.len(),
        "landmarks_in_map": map.landmarks().len(),
        "poses": out.trajectory.len(),
        "predictions": s.predictions,
        "updates_applied": s.applied,
        "updates_rejected_by_gate": s.rejected,
        "observations_of_unknown_landmarks": s.unknown,
        "observations_unassociated": s.unassociated,
        "skipped_records": out.skipped_records,
        "warnings": warnings.len(),
        "gate_probability": params.gate_probability,
        "range_scale": scale,
        "range_scale_source": scale_source,
        "range_sigma": sigma,
        "range_sigma_source": sigma_source,
        "timing_s": { "read": read_s, "range_scale": scale_s, "localize": run_s, "per_record_us": 1e6 * run_s / records.len().max(1) as f64 },
    });
    if !s.nis.is_empty() {
        let band = time_averaged_nis(&s.nis, 0.95)?;
        summary["nis"] = json!({
            "count": s.nis.len(), "time_averaged": band.value, "band_95": [band.lower, band.upper], "inside_band": band.inside,
        });
    }
    if let Some(ate) = out.ate_rmse() {
        let nees: Vec<f64> = out.truth_errors.iter().filter_map(|e| e.nees).collect();
        summary["ate_rmse"] = json!(ate);
        summary["truth_poses"] = json!(out.truth_errors.len());
        if !nees.is_empty() {
            let mean = nees.iter().sum::<f64>() / nees.len() as f64;
            let (lo, hi) = chi2_band(3.0, 1, 0.95)?;
            let inside = nees.iter().filter(|&&v| lo <= v && v <= hi).count() as f64 / nees.len() as f64;
            summary["nees"] = json!({
                "count": nees.len(), "mean": mean, "expected_mean": 3.0,
                "fraction_inside_95": inside, "band_95_per_pose": [lo, hi],
            });
        }
    }
    emit_json(&summary, Some(&args.out.join("summary.json")))
}
