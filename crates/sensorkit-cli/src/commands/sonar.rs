//! `sensorkit sonar LOG [--features points|lines|both] [--window N] [--out FILE] [--plot FILE.svg]`:
//! Hough voting of sonar rings for corners and walls.

use super::{named, CliError, CliResult};
use clap::Args;
use sensorkit::geometry::{Point2, Segment2};
use sensorkit::io::output::sonar_window_json;
use sensorkit::io::{read_any_log, ReadOptions};
use sensorkit::odometry::DeadReckoningParams;
use sensorkit::plot::plot_world;
use sensorkit::plot::{Color, Style, SvgPlot};
use sensorkit::sim::{scenario, SCENARIO_NAMES};
use sensorkit::sonar::{sonar_log, vote_windows, SonarFeatureKind, SonarVotingParams, SonarWindow};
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
        Some(n) => Some(
            scenario(n)
                .ok_or_else(|| {
                    CliError::Usage(format!(
                        "unknown scenario \"{n}\"; the scenarios are: {}",
                        SCENARIO_NAMES.join(", ")
                    ))
                })?
                .world,
        ),
        None => None,
    };
    let log = read_any_log(&args.log, &ReadOptions { strict: args.strict, lenient: false })?;
    super::require_records(&log.records, &args.log)?;
    super::print_warnings(&log.warnings);
    let at = |e: sensorkit::Error| CliError::Input(format!("{}: {e}", args.log.display()));
    let sonar = sonar_log(&log.records, &DeadReckoningParams::default()).map_err(at)?;
    super::print_warnings(&sonar.warnings);
    if sonar.positions.is_empty() {
        return Err(CliError::Input(format!("{}: the log has no sonar records", args.log.display())));
    }
    if !sonar.has_odometry && sonar.positions.len() > 1 && args.window != Some(1) {
        return Err(CliError::Input(format!(
            "{}: the log has no odometry, so its sonar records cannot be voted together; use --window 1",
            args.log.display()
        )));
    }
    let params = SonarVotingParams {
        kind: args.features,
        point_cell: args.point_cell,
        min_votes: args.min_votes,
        ..SonarVotingParams::default()
    };
    let windows = vote_windows(&sonar.positions, args.window, &params).map_err(at)?;
    write_windows(&windows, args.out.as_deref())?;
    if let (Some(path), Some(first)) = (&args.plot, windows.first()) {
        let n = args.window.unwrap_or(sonar.positions.len()).min(sonar.positions.len());
        let path_pts: Vec<Point2> =
            sonar.positions[..n].iter().map(|p| Point2::new(p.world_from_robot.x, p.world_from_robot.y)).collect();
        plot_window(path, first, &path_pts, world.as_ref())?;
    }
    let (np, nl): (usize, usize) = windows.iter().fold((0, 0), |a, w| (a.0 + w.points.len(), a.1 + w.lines.len()));
    super::note(&format!(
        "{} windows of {} sonar records: {np} corners, {nl} walls",
        windows.len(),
        sonar.positions.len()
    ));
    Ok(())
}

/// The votes (point grid, darker = more returns) and the features of one window.
fn plot_window(path: &Path, w: &SonarWindow, robot: &[Point2], world: Option<&sensorkit::sim::World>) -> CliResult {
    let mut plot = SvgPlot::new(900.0, 700.0);
    plot.set_title(&format!("sonar votes and features, t = {:.1} … {:.1} s", w.t_start, w.t_end));
    if let Some(world) = world {
        plot_world(&mut plot, world);
    }
    if let Some(acc) = &w.point_votes {
        let [ax, ay] = acc.axes;
        let max = acc.votes().iter().copied().fold(0.0, f64::max).max(1.0);
        // Cells with at least 2 returns, in 4 shades (one SVG group each keeps the file small).
        for level in 1..=4 {
            let lo = 2.0 + (max - 2.0) * (level - 1) as f64 / 4.0;
            let hi = 2.0 + (max - 2.0) * level as f64 / 4.0;
            let mut cells = Vec::new();
            for i in 0..ax.bins {
                for j in 0..ay.bins {
                    let v = acc.get(i, j);
                    if v >= lo && (v < hi || level == 4) && v >= 2.0 {
                        cells.push(w.world_from_window.transform_point(&Point2::new(ax.center(i), ay.center(j))));
                    }
                }
            }
            plot.add_points(&cells, 1.5, Style::fill(Color::ORANGE).with_opacity(0.15 + 0.2 * level as f64));
        }
    }
    plot.add_polyline(robot, Style::stroke(Color::BLUE).with_width(1.5));
    let centre = robot.iter().fold(nalgebra::Vector2::zeros(), |a, p| a + p.coords) / robot.len().max(1) as f64;
    let centre = Point2::from(centre);
    let segs: Vec<Segment2> = w
        .lines
        .iter()
        .map(|l| {
            let foot = l.line.project(&centre);
            let d = nalgebra::Vector2::new(-l.line.alpha.sin(), l.line.alpha.cos()) * 1.5;
            Segment2::new(foot - d, foot + d)
        })
        .collect();
    plot.add_segments(&segs, Style::stroke(Color::GREEN).with_width(2.5));
    let pts: Vec<Point2> = w.points.iter().map(|p| p.position).collect();
    plot.add_points(&pts, 4.0, Style::fill(Color::RED));
    plot.add_legend("votes for corners", Color::ORANGE)
        .add_legend("corners", Color::RED)
        .add_legend("walls", Color::GREEN)
        .add_legend("robot (dead reckoning)", Color::BLUE);
    plot.write(path)?;
    Ok(())
}
