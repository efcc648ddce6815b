//! `sensorkit lines LOG --method M [--evaluate --scenario NAME] [--out FILE] [--plot DIR]`.

use super::{named, CliError, CliResult};
use clap::Args;
use sensorkit::geometry::{Point2, Pose2, Segment2};
use sensorkit::io::output::{scan_lines_json, EvaluationJson};
use sensorkit::io::{read_any_log, ReadOptions};
use sensorkit::laser::corners::{corners, Corner, CornerParams};
use sensorkit::laser::evaluate::{evaluate_logged, markdown_table, scans_with_truth, ScanWithTruth, ScoreParams};
use sensorkit::laser::lines::{extract_lines, LineExtraction, LineExtractionParams, LineMethod};
use sensorkit::laser::LaserScan;
use sensorkit::plot::{Color, Style, SvgPlot};
use serde_json::json;
use std::io::Write;
use std::path::{Path, PathBuf};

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
    if name == "office-room" {
        return Ok(sensorkit::sim::office_room().segments());
    }
    match sensorkit::sim::scenario(name) {
        Some(sc) => Ok(sc.world.segments()),
        None => Err(CliError::Usage(format!(
            "unknown --scenario \"{name}\" (known: office-room, {})",
            sensorkit::sim::SCENARIO_NAMES.join(", ")
        ))),
    }
}

/// The corners of one scan's extraction (across the seam of a 360° scan too), in the sensor frame.
fn scan_corners(scan: &LaserScan, r: &LineExtraction) -> Vec<Corner> {
    corners(&r.segments, scan.is_full_circle(), &CornerParams::default())
}

fn plot_scan(dir: &Path, k: usize, scan: &LaserScan, r: &LineExtraction, corners: &[Corner]) -> CliResult {
    let pts: Vec<Point2> = scan.points_in_sensor().points.iter().map(|p| p.point).collect();
    let mut plot = SvgPlot::new(640.0, 480.0);
    plot.set_title(&format!("scan {k}: {} lines, {} corners", r.segments.len(), corners.len()))
        .add_points(&pts, 1.5, Style::fill(Color::GREY))
        .add_pose(&Pose2::identity(), 0.3, Style::stroke(Color::BLACK));
    for (i, s) in r.segments.iter().enumerate() {
        plot.add_segment(&Segment2::new(s.start, s.end), Style::stroke(Color::palette(i)).with_width(2.0));
    }
    let corner_points: Vec<Point2> = corners.iter().map(|c| c.point).collect();
    plot.add_points(&corner_points, 4.0, Style::fill(Color::BLACK));
    plot.write(&dir.join(format!("scan_{k:05}.svg"))).map_err(CliError::from)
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
    let all = scans_with_truth(&log.records);
    let scans: Vec<(usize, ScanWithTruth)> = all.into_iter().enumerate().step_by(args.every).collect();
    if let Some(dir) = &args.plot {
        std::fs::create_dir_all(dir).map_err(|e| CliError::Input(format!("{}: {e}", dir.display())))?;
    }
    let methods: Vec<LineMethod> = match args.method {
        Some(m) => vec![m],
        None if args.evaluate => LineMethod::all().to_vec(),
        None => LineMethod::all().into_iter().take(1).collect(),
    };
    if let Some(walls) = walls {
        return evaluate(&args, &methods, &walls, &scans);
    }
    let params = LineExtractionParams { method: methods[0], ..Default::default() };
    let mut out: Box<dyn Write> = match &args.out {
        Some(p) => Box::new(std::io::BufWriter::new(
            std::fs::File::create(p).map_err(|e| CliError::Input(format!("{}: {e}", p.display())))?,
        )),
        None => Box::new(std::io::BufWriter::new(std::io::stdout().lock())),
    };
    let io = |e: std::io::Error| CliError::Input(format!("output: {e}"));
    for (n, (i, s)) in scans.iter().enumerate() {
        let r = extract_lines(s.scan, &params);
        let found = scan_corners(s.scan, &r);
        writeln!(out, "{}", scan_lines_json(s.t, &r.segments, Some(&found))).map_err(io)?;
        if let (Some(dir), true) = (&args.plot, n < args.plot_scans) {
            plot_scan(dir, *i, s.scan, &r, &found)?;
        }
    }
    out.flush().map_err(io)
}

fn evaluate(
    args: &LinesArgs,
    methods: &[LineMethod],
    walls: &[Segment2],
    scans: &[(usize, ScanWithTruth)],
) -> CliResult {
    let usable: Vec<(usize, ScanWithTruth)> = scans.iter().copied().filter(|(_, s)| s.truth.is_some()).collect();
    if usable.is_empty() {
        return Err(CliError::Input(format!("{}: no scan has a truth pose to evaluate against", args.log.display())));
    }
    let logged: Vec<ScanWithTruth> = usable.iter().map(|(_, s)| *s).collect();
    let mut rows = Vec::new();
    for &m in methods {
        let params = LineExtractionParams { method: m, ..Default::default() };
        rows.push((m.name(), evaluate_logged(walls, &logged, &params, &ScoreParams::default())));
        if let (Some(dir), true) = (&args.plot, methods.len() == 1) {
            for (i, s) in usable.iter().take(args.plot_scans) {
                let r = extract_lines(s.scan, &params);
                plot_scan(dir, *i, s.scan, &r, &scan_corners(s.scan, &r))?;
            }
        }
        if let Some((_, s)) = rows.last() {
            if s.false_positives > 0 && s.false_positive_rate() > 0.9 {
                super::note(&format!(
                    "warning: {}: {:.0}% of the {} lines match no wall of --scenario {}: is the log from another world?",
                    m.name(),
                    100.0 * s.false_positive_rate(),
                    s.true_positives + s.false_positives,
                    args.scenario.as_deref().unwrap_or_default()
                ));
            }
        }
    }
    print!("{}", markdown_table(&rows));
    if let Some(p) = &args.out {
        let rows: Vec<EvaluationJson> = rows.iter().map(|(m, s)| EvaluationJson::new(m, s)).collect();
        super::emit_json(&json!({ "log": args.log.display().to_string(), "methods": rows }), Some(p))?;
    }
    Ok(())
}
