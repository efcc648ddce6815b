//! `sensorkit sonar LOG [--features points|lines|both] [--window N] [--out FILE] [--plot FILE.svg]`:
//! Hough voting of sonar rings for corners and walls.

use super::{named, CliError, CliResult};
use clap::Args;
use sensorkit::geometry::Point2;
use sensorkit::io::output::sonar_window_json;
use sensorkit::io::{read_any_log, ReadOptions};
use sensorkit::odometry::DeadReckoningParams;
use sensorkit::plot::{plot_world, Color, Style, SvgPlot};
use sensorkit::sim::{scenario, World};
use sensorkit::sonar::{vote_log, window_figure, SonarFeatureKind, SonarVotingParams, SonarWindow};
use std::io::Write;
use std::path::{Path, PathBuf};

/// Arguments of `sensorkit sonar`.
#[derive(Args, Debug)]
#[command(
    after_help = "Examples:\n  sensorkit simulate --scenario office --seed 1 --duration 60 --sonar pioneer16 --out office-sonar.jsonl\n  sensorkit sonar office-sonar.jsonl --window 20 --out features.jsonl --plot features.svg --scenario office\n  sensorkit sonar office-sonar.jsonl --features lines\n\nReads the sonar records of LOG, places each at its dead-reckoned pose (encoders, else odometry,\nelse control) and votes every return for the corners on its arc (point model) and the walls\ntangent to it (line model). Writes JSON Lines, one object per window of --window sonar records\n(without --window the whole log is one window): {\"t_start\", \"t_end\", \"points\": [{\"x\", \"y\",\n\"votes\", \"positions\", \"cov\", \"returns\"}], \"lines\": [{\"rho\", \"alpha\", \"votes\", \"positions\",\n\"cov\", \"returns\"}]}, strongest first, in the world frame of the log's start pose. \"returns\" lists\nthe [sonar record, reading] pairs (0-based, sonar records counted in file order) that voted for\nthe feature. A log without odometry needs --window 1. --plot draws the vote space and the features,\nover the true map of --scenario when the log was simulated from it. Exit 3 on bad input."
)]
pub struct SonarArgs {
    /// The log (JSON Lines with sonar records).
    log: PathBuf,
    /// Which features: points (corners and edges), lines (walls) or both.
    #[arg(long, value_parser = named(&SonarFeatureKind::NAMES, SonarFeatureKind::from_name), default_value = "both")]
    features: SonarFeatureKind,
    /// Sonar records (robot positions) per window.
    #[arg(long)]
    window: Option<usize>,
    /// Output file (default stdout).
    #[arg(long)]
    out: Option<PathBuf>,
    /// SVG plot of the votes and features of the first window.
    #[arg(long)]
    plot: Option<PathBuf>,
    /// The built-in scenario the log was simulated from, to draw its true map in --plot.
    #[arg(long)]
    scenario: Option<String>,
    /// Point-grid cell (m).
    #[arg(long, default_value_t = 0.1)]
    point_cell: f64,
    /// Minimum returns through a peak cell.
    #[arg(long, default_value_t = 3.0)]
    min_votes: f64,
    /// Stop at a decreasing time stamp instead of warning.
    #[arg(long)]
    strict: bool,
}

/// Writes one JSON line per window to `out` (stdout when `None`).
pub fn write_windows(windows: &[SonarWindow], out: Option<&Path>) -> CliResult {
    let mut text = String::new();
    for w in windows {
        text.push_str(&sonar_window_json(w));
        text.push('\n');
    }
    match out {
        Some(p) => std::fs::write(p, text).map_err(|e| CliError::Input(format!("{}: {e}", p.display()))),
        None => {
            let mut o = std::io::stdout().lock();
            o.write_all(text.as_bytes()).map_err(|e| CliError::Input(format!("stdout: {e}")))
        }
    }
}

/// Runs sonar voting.
pub fn run(args: SonarArgs) -> CliResult {
    if let Some(p) = &args.out {
        super::require_ending(p, &[".jsonl"], "--out")?;
    }
    if let Some(p) = &args.plot {
        super::require_ending(p, &[".svg"], "--plot")?;
    }
    if args.window == Some(0) {
        return Err(CliError::Usage("--window must be at least 1".into()));
    }
    let world = match &args.scenario {
        Some(n) => Some(scenario(n).ok_or_else(|| super::simulate::unknown(n))?.world),
        None => None,
    };
    let log = read_any_log(&args.log, &ReadOptions { strict: args.strict, lenient: false })?;
    super::require_records(&log.records, &args.log)?;
    super::print_warnings(&log.warnings);
    let params = SonarVotingParams {
        kind: args.features,
        point_cell: args.point_cell,
        min_votes: args.min_votes,
        ..SonarVotingParams::default()
    };
    let voted = vote_log(&log.records, args.window, &DeadReckoningParams::default(), &params)
        .map_err(|e| CliError::Input(format!("{}: {e}", args.log.display())))?;
    super::print_warnings(&voted.log.warnings);
    let (positions, windows) = (&voted.log.positions, &voted.windows);
    write_windows(windows, args.out.as_deref())?;
    if let (Some(path), Some(first)) = (&args.plot, windows.first()) {
        let n = args.window.unwrap_or(positions.len()).min(positions.len());
        let robot: Vec<Point2> =
            positions[..n].iter().map(|p| Point2::new(p.world_from_robot.x, p.world_from_robot.y)).collect();
        plot_window(path, first, &robot, world.as_ref())?;
    }
    let (np, nl): (usize, usize) = windows.iter().fold((0, 0), |a, w| (a.0 + w.points.len(), a.1 + w.lines.len()));
    super::note(&format!("{} windows of {} sonar records: {np} corners, {nl} walls", windows.len(), positions.len()));
    Ok(())
}

/// The votes (point grid, darker = more returns) and the features of one window.
fn plot_window(path: &Path, w: &SonarWindow, robot: &[Point2], world: Option<&World>) -> CliResult {
    let mut plot = SvgPlot::new(900.0, 700.0);
    plot.set_title(&format!("sonar votes and features, t = {:.1} … {:.1} s", w.t_start, w.t_end));
    if let Some(world) = world {
        plot_world(&mut plot, world);
    }
    let fig = window_figure(w, robot);
    for (level, cells) in fig.vote_shades.iter().enumerate() {
        plot.add_points(cells, 1.5, Style::fill(Color::ORANGE).with_opacity(0.15 + 0.2 * (level + 1) as f64));
    }
    plot.add_polyline(robot, Style::stroke(Color::BLUE).with_width(1.5));
    plot.add_segments(&fig.walls, Style::stroke(Color::GREEN).with_width(2.5));
    plot.add_points(&fig.corners, 4.0, Style::fill(Color::RED));
    plot.add_legend("votes for corners", Color::ORANGE)
        .add_legend("corners", Color::RED)
        .add_legend("walls", Color::GREEN)
        .add_legend("robot (dead reckoning)", Color::BLUE);
    plot.write(path)?;
    Ok(())
}
