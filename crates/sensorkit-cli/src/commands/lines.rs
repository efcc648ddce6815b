//! `sensorkit lines LOG --method M [--evaluate --scenario NAME] [--out FILE] [--plot DIR]`.

use super::{named, CliError, CliResult};
use clap::Args;
use sensorkit::geometry::Segment2;
use sensorkit::io::output::{scan_lines_json, EvaluationJson};
use sensorkit::io::{read_any_log, ReadOptions};
use sensorkit::laser::corners::{CornerParams, ScanLines};
use sensorkit::laser::evaluate::{evaluate_methods, markdown_table, scans_with_truth, ScanWithTruth, ScoreParams};
use sensorkit::laser::lines::{LineExtractionParams, LineMethod};
use sensorkit::plot::plot_scan_lines;
use sensorkit::sim::{world_by_name, SCENARIO_NAMES};
use serde_json::json;
use std::io::Write;
use std::path::PathBuf;

/// Arguments of `sensorkit lines`.
#[derive(Args, Debug)]
#[command(after_help = "Examples:
  sensorkit lines office.jsonl --out office-lines.jsonl
  sensorkit lines office.jsonl --method hough --plot office-figures/
  sensorkit lines office.jsonl --evaluate --scenario office
  sensorkit lines ../shared/data/carmen-radish-corrected/intel-corrected.log.gz --method ransac --every 50

(office.jsonl from `sensorkit simulate --scenario office --seed 1 --out office.jsonl`.)

LOG is any log sensorkit reads: JSON Lines, CARMEN (.log, .clf, .gz), MRPT text, BreezySLAM. Prints one JSON
line per scan, {\"t\", \"lines\": [{\"rho\", \"alpha\", \"cov\", \"start\", \"end\", \"points\"}], \"corners\":
[{\"x\", \"y\", \"cov\", \"lines\": [i, k]}]}, in the scan's sensor frame. Corners are the intersections of
adjacent lines that meet at 30° or more within 0.3 m of both segment ends (across the seam of a 360° scan too),
with their 2×2 covariance propagated from the two lines'.

--evaluate scores the lines against the ground-truth walls of a simulated log and prints a
Markdown table (scans/s, TP, FP, σΔρ, σΔα, missed walls) for the given method, or for all five
without --method. Logs do not name their world, so --scenario names it: office-room (the
peer-benchmark room) or a simulator scenario (office, corridor, park). The sensor pose is the log's `truth` pose
at the scan time composed with the scan's sensor_pose. With --out, the summary is written as JSON.")]
pub struct LinesArgs {
    /// The log.
    log: PathBuf,
    /// Extraction method (default split-merge; all five with --evaluate when omitted).
    #[arg(long, value_parser = named(&LineMethod::NAMES, LineMethod::from_name))]
    method: Option<LineMethod>,
    /// Score against ground truth (needs --scenario and `truth` records).
    #[arg(long)]
    evaluate: bool,
    /// The simulated world of the log, for --evaluate.
    #[arg(long)]
    scenario: Option<String>,
    /// Write the output to this file instead of stdout.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Write an SVG figure of each of the first --plot-scans scans with its lines into DIR.
    #[arg(long)]
    plot: Option<PathBuf>,
    /// Number of scans to plot with --plot.
    #[arg(long, default_value_t = 5)]
    plot_scans: usize,
    /// Use every k-th scan only.
    #[arg(long, default_value_t = 1)]
    every: usize,
}

/// The walls of a named world.
fn scenario_walls(name: &str) -> Result<Vec<Segment2>, CliError> {
    world_by_name(name).map(|w| w.segments()).ok_or_else(|| {
        CliError::Usage(format!("unknown --scenario \"{name}\" (known: office-room, {})", SCENARIO_NAMES.join(", ")))
    })
}

/// Runs the extraction (and the evaluation).
pub fn run(args: LinesArgs) -> CliResult {
    if let Some(p) = &args.out {
        // Lines are JSON Lines; the evaluation's table rows are one JSON object.
        super::require_ending(p, if args.evaluate { &[".json"] } else { &[".jsonl"] }, "--out")?;
    }
    if args.every == 0 {
        return Err(CliError::Usage("--every must be at least 1".into()));
    }
    let walls = match (args.evaluate, &args.scenario) {
        (true, Some(name)) => Some(scenario_walls(name)?),
        (true, None) => return Err(CliError::Usage("--evaluate needs --scenario NAME (e.g. office-room)".into())),
        (false, _) => None,
    };
    let log = read_any_log(&args.log, &ReadOptions::default())?;
    super::require_records(&log.records, &args.log)?;
    super::print_warnings(&log.warnings);
    let mut scans: Vec<(usize, ScanWithTruth)> =
        scans_with_truth(&log.records).into_iter().enumerate().step_by(args.every).collect();
    let methods: Vec<LineMethod> = match args.method {
        Some(m) => vec![m],
        None if args.evaluate => LineMethod::all().to_vec(),
        None => vec![LineMethod::default()],
    };
    if walls.is_some() {
        scans.retain(|(_, s)| s.truth.is_some());
        if scans.is_empty() {
            let log = args.log.display();
            return Err(CliError::Input(format!("{log}: no scan has a truth pose to evaluate against")));
        }
    }
    let lines_of = |scan, method| {
        ScanLines::of_scan(scan, &LineExtractionParams { method, ..Default::default() }, &CornerParams::default())
    };
    if let Some(dir) = &args.plot {
        std::fs::create_dir_all(dir).map_err(|e| CliError::Input(format!("{}: {e}", dir.display())))?;
        for (k, s) in scans.iter().take(args.plot_scans).filter(|_| methods.len() == 1) {
            let found = lines_of(s.scan, methods[0]);
            let title = format!("scan {k}: {} lines, {} corners", found.extraction.segments.len(), found.corners.len());
            let figure = plot_scan_lines(&title, s.scan, &found.segments(), &found.corner_points());
            figure.write(&dir.join(format!("scan_{k:05}.svg")))?;
        }
    }
    let Some(walls) = walls else {
        let mut out = super::output_writer(args.out.as_deref())?;
        let io = |e: std::io::Error| CliError::Input(format!("output: {e}"));
        for (_, s) in &scans {
            let found = lines_of(s.scan, methods[0]);
            writeln!(out, "{}", scan_lines_json(s.t, &found.extraction.segments, Some(&found.corners))).map_err(io)?;
        }
        return out.flush().map_err(io);
    };
    let logged: Vec<ScanWithTruth> = scans.iter().map(|(_, s)| *s).collect();
    let rows = evaluate_methods(&walls, &logged, &methods, &ScoreParams::default());
    let world = format!("--scenario {}", args.scenario.as_deref().unwrap_or_default());
    for (m, summary) in &rows {
        if let Some(w) = summary.other_world_warning(&world) {
            super::note(&format!("warning: {m}: {w}"));
        }
    }
    print!("{}", markdown_table(&rows));
    if let Some(p) = &args.out {
        let rows: Vec<EvaluationJson> = rows.iter().map(|(m, s)| EvaluationJson::new(m, s)).collect();
        super::emit_json(&json!({ "log": args.log.display().to_string(), "methods": rows }), Some(p))?;
    }
    Ok(())
}
