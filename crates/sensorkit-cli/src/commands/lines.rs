//! `sensorkit lines LOG --method M [--evaluate --scenario NAME] [--out FILE] [--plot DIR]`.

use super::{CliError, CliResult};
use clap::Args;
use sensorkit::geometry::{Point2, Pose2, Segment2};
use sensorkit::io::jsonl::matrix_json;
use sensorkit::io::{read_any_log, ReadOptions};
use sensorkit::laser::corners::{corners, Corner, CornerParams};
use sensorkit::laser::evaluate::{score_scan, visible_walls, EvaluationSummary, ScanScore, ScoreParams};
use sensorkit::laser::lines::{extract_lines, LineExtraction, LineExtractionParams, LineMethod};
use sensorkit::laser::{LaserPreset, LaserScan};
use sensorkit::log::{Record, Stamped};
use sensorkit::plot::{Color, Style, SvgPlot};
use serde_json::{json, Value};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// `--method`: a [`LineMethod`] by name, with the method's default parameters.
fn method_parser() -> impl clap::builder::TypedValueParser<Value = LineMethod> {
    use clap::builder::TypedValueParser;
    clap::builder::PossibleValuesParser::new(LineMethod::NAMES)
        .try_map(|name: String| LineMethod::from_name(&name).ok_or_else(|| format!("unknown method {name}")))
}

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
    #[arg(long, value_parser = method_parser())]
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

/// Reads a log of any format of [`sensorkit::io::read_any_log`] (CARMEN included).
fn load(path: &Path) -> Result<Vec<Stamped>, CliError> {
    let log = read_any_log(path, &ReadOptions::default())?;
    super::require_records(&log.records, path)?;
    super::print_warnings(&log.warnings);
    Ok(log.records)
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

fn point_json(p: &Point2) -> Value {
    json!([p.x, p.y])
}

/// The corners of one scan's extraction: intersections of adjacent lines (across the seam of a
/// 360° scan too), with their covariance, in the sensor frame.
fn scan_corners(scan: &LaserScan, r: &LineExtraction) -> Vec<Corner> {
    corners(&r.segments, scan.is_full_circle(), &CornerParams::default())
}

/// The JSON line of one scan's extraction: the INTERFACES line format plus `corners`,
/// `[{"x", "y", "cov": 2×2, "lines": [i, k]}]` with `i`, `k` indices into `lines`.
pub fn lines_json(t: f64, r: &LineExtraction, corners: &[Corner]) -> Value {
    let lines: Vec<Value> = r
        .segments
        .iter()
        .map(|s| {
            json!({
                "rho": s.line.rho, "alpha": s.line.alpha, "cov": matrix_json(&s.cov),
                "start": point_json(&s.start), "end": point_json(&s.end), "points": s.indices.len(),
            })
        })
        .collect();
    let corners: Vec<Value> = corners
        .iter()
        .map(|c| {
            json!({
                "x": c.point.x, "y": c.point.y, "cov": matrix_json(&c.cov), "lines": [c.segments.0, c.segments.1],
            })
        })
        .collect();
    json!({ "t": t, "lines": lines, "corners": corners })
}

/// The preset that describes a scan's geometry, for the noise-free ray cast of the evaluation.
fn geometry_of(scan: &LaserScan) -> LaserPreset {
    LaserPreset {
        name: "log",
        beams: scan.ranges.len(),
        angle_min: scan.angle_min,
        angle_increment: scan.angle_increment,
        range_min: scan.range_min,
        range_max: scan.range_max,
        range_sigma: 0.0,
        bearing_sigma: 0.0,
        range_resolution: 0.0,
        scan_rate_hz: 0.0,
    }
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
    let records = load(&args.log)?;
    // Scans with the latest truth pose at or before them.
    let mut scans: Vec<(f64, &LaserScan, Option<Pose2>)> = Vec::new();
    let mut truth: Option<Pose2> = None;
    for s in &records {
        match &s.record {
            Record::Truth { pose } => truth = Some(*pose),
            Record::Scan(scan) => scans.push((s.t, scan, truth)),
            _ => {}
        }
    }
    // A truth record written right after its scan, at the same time, belongs to it.
    let mut truth_at: Vec<Option<Pose2>> = scans.iter().map(|s| s.2).collect();
    let mut next_truth: Option<(f64, Pose2)> = None;
    let mut k = scans.len();
    for s in records.iter().rev() {
        match &s.record {
            Record::Truth { pose } => next_truth = Some((s.t, *pose)),
            Record::Scan(_) => {
                k -= 1;
                if let Some((_, p)) = next_truth.filter(|(t, _)| *t == s.t) {
                    truth_at[k] = Some(p);
                }
            }
            _ => {}
        }
    }
    let selected: Vec<usize> = (0..scans.len()).step_by(args.every).collect();
    if let Some(dir) = &args.plot {
        std::fs::create_dir_all(dir).map_err(|e| CliError::Input(format!("{}: {e}", dir.display())))?;
    }
    let methods: Vec<LineMethod> = match args.method {
        Some(m) => vec![m],
        None if args.evaluate => LineMethod::all().to_vec(),
        None => LineMethod::all().into_iter().take(1).collect(),
    };
    if let Some(walls) = walls {
        return evaluate(&args, &methods, &walls, &scans, &truth_at, &selected);
    }
    let params = LineExtractionParams { method: methods[0], ..Default::default() };
    let mut out: Box<dyn Write> = match &args.out {
        Some(p) => Box::new(std::io::BufWriter::new(
            std::fs::File::create(p).map_err(|e| CliError::Input(format!("{}: {e}", p.display())))?,
        )),
        None => Box::new(std::io::BufWriter::new(std::io::stdout().lock())),
    };
    for (n, &i) in selected.iter().enumerate() {
        let (t, scan, _) = scans[i];
        let r = extract_lines(scan, &params);
        let found = scan_corners(scan, &r);
        writeln!(out, "{}", lines_json(t, &r, &found)).map_err(|e| CliError::Input(format!("output: {e}")))?;
        if let (Some(dir), true) = (&args.plot, n < args.plot_scans) {
            plot_scan(dir, i, scan, &r, &found)?;
        }
    }
    out.flush().map_err(|e| CliError::Input(format!("output: {e}")))
}

fn evaluate(
    args: &LinesArgs,
    methods: &[LineMethod],
    walls: &[Segment2],
    scans: &[(f64, &LaserScan, Option<Pose2>)],
    truth_at: &[Option<Pose2>],
    selected: &[usize],
) -> CliResult {
    let usable: Vec<usize> = selected.iter().copied().filter(|&i| truth_at[i].is_some()).collect();
    if usable.is_empty() {
        return Err(CliError::Input(format!("{}: no scan has a truth pose to evaluate against", args.log.display())));
    }
    let score_params = ScoreParams::default();
    let visible: Vec<_> = usable
        .iter()
        .map(|&i| {
            let (_, scan, _) = scans[i];
            let pose = truth_at[i].unwrap_or_else(Pose2::identity).compose(&scan.sensor_pose);
            visible_walls(walls, &geometry_of(scan), &pose)
        })
        .collect();
    let mut table = String::from(
        "| method | scans | scans/s | TP | FP | FP rate | σΔρ (mm) | σΔα (°) | missed walls |\n|---|---|---|---|---|---|---|---|---|\n",
    );
    let mut rows = Vec::new();
    for &m in methods {
        let params = LineExtractionParams { method: m, ..Default::default() };
        let mut scores: Vec<ScanScore> = Vec::with_capacity(usable.len());
        let mut seconds = 0.0;
        for (n, &i) in usable.iter().enumerate() {
            let scan = scans[i].1;
            let t0 = Instant::now();
            let r = extract_lines(scan, &params);
            seconds += t0.elapsed().as_secs_f64();
            scores.push(score_scan(&r.segments, &visible[n], &score_params));
            if let (Some(dir), true) = (&args.plot, n < args.plot_scans && methods.len() == 1) {
                plot_scan(dir, i, scan, &r, &scan_corners(scan, &r))?;
            }
        }
        let s = EvaluationSummary::from_scores(&scores, seconds);
        if s.false_positives > 0 && s.false_positive_rate() > 0.9 {
            eprintln!(
                "warning: {}: {:.0}% of the {} lines match no wall of --scenario {}: is the log from another world?",
                m.name(),
                100.0 * s.false_positive_rate(),
                s.true_positives + s.false_positives,
                args.scenario.as_deref().unwrap_or_default()
            );
        }
        table += &format!(
            "| {} | {} | {:.0} | {} | {} | {:.2}% | {:.1} | {:.3} | {:.2}% ({} of {}) |\n",
            m.name(),
            s.scans,
            s.scans_per_second(),
            s.true_positives,
            s.false_positives,
            100.0 * s.false_positive_rate(),
            1000.0 * s.sigma_drho,
            s.sigma_dalpha.to_degrees(),
            100.0 * s.missed_rate(),
            s.missed_walls,
            s.eligible_walls
        );
        rows.push(json!({
            "method": m.name(), "scans": s.scans, "scans_per_second": s.scans_per_second(),
            "true_positives": s.true_positives, "false_positives": s.false_positives,
            "false_positive_rate": s.false_positive_rate(), "sigma_drho": s.sigma_drho,
            "sigma_dalpha": s.sigma_dalpha, "eligible_walls": s.eligible_walls,
            "missed_walls": s.missed_walls, "missed_rate": s.missed_rate(),
        }));
    }
    print!("{table}");
    if let Some(p) = &args.out {
        super::emit_json(&json!({ "log": args.log.display().to_string(), "methods": rows }), Some(p))?;
    }
    Ok(())
}
