//! `sensorkit run [--log LOG] [--out DIR]`: the main job.
//!
//! Odometry, feature extraction and localization on one log, with an HTML report and a
//! `summary.json`. Without `--log` it simulates the built-in `office` scenario (laser and
//! beacons) and localizes against that world's ground-truth map.

use super::{emit_json, CliError, CliResult};
use clap::Args;
use sensorkit::angle::angle_diff;
use sensorkit::eval::{ate, AteParams};
use sensorkit::geometry::{Point2, Pose2, Segment2};
use sensorkit::io::map::{read_map, write_map};
use sensorkit::io::trajectory::{write_trajectory, TrajectoryFormat};
use sensorkit::io::{create_text, read_any_log, ReadOptions};
use sensorkit::laser::lines::{extract_lines, LineExtractionParams};
use sensorkit::localization::{localize_log, LogLocalizationParams};
use sensorkit::log::{Record, Stamped};
use sensorkit::map::LandmarkMap;
use sensorkit::odometry::{dead_reckon_log, DeadReckoningParams};
use sensorkit::plot::plot_world;
use sensorkit::plot::{Color, Style, SvgPlot};
use sensorkit::report::HtmlReport;
use sensorkit::sim::{ground_truth_map, scenario_with_sensors, simulate, SimParams, World};
use sensorkit::trajectory::{truth_trajectory, Trajectory};
use serde_json::{json, Value};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Arguments of `sensorkit run`.
#[derive(Args, Debug)]
#[command(
    after_help = "Examples:\n  sensorkit run\n  sensorkit run --out office-run --seed 7\n  sensorkit run --log ../shared/data/intel-lab-mrpt/intel_odom_scans.txt.gz --out intel-run\n\nWithout --log, simulates the built-in office scenario (seed --seed) and localizes against its\nground-truth map. Writes DIR/report.html, DIR/summary.json, DIR/odometry.{jsonl,tum},\nDIR/lines.jsonl and, when a map is known (simulated, or --map), DIR/localization.{jsonl,tum}."
)]
pub struct RunArgs {
    /// A log in any supported format; default: the simulated office scenario.
    #[arg(long)]
    log: Option<PathBuf>,
    /// A landmark map to localize against (INTERFACES.md map format).
    #[arg(long)]
    map: Option<PathBuf>,
    /// Output folder.
    #[arg(long, default_value = "sensorkit-run")]
    out: PathBuf,
    /// Seed of the built-in simulation.
    #[arg(long, default_value_t = 1)]
    seed: u64,
}

/// ATE RMSE (no alignment) of a trajectory against the truth, with the matching rule of `eval`.
fn ate_against_truth(trajectory: &Trajectory, truth: &Trajectory) -> Option<(f64, usize)> {
    if truth.is_empty() {
        return None;
    }
    let params = AteParams { max_dt: 1e-6, align: false };
    ate(truth, trajectory, &params).ok().filter(|a| a.matched > 0).map(|a| (a.translation.rmse, a.matched))
}

/// Final heading error against the last truth record (rad).
fn final_heading_error(trajectory: &Trajectory, records: &[Stamped]) -> Option<f64> {
    let (t, truth) = records.iter().rev().find_map(|s| match &s.record {
        Record::Truth { pose } => Some((s.t, *pose)),
        _ => None,
    })?;
    let p = trajectory.pose_at(t)?;
    Some(angle_diff(p.theta, truth.theta))
}

struct LineStats {
    scans: usize,
    segments: usize,
    seconds: f64,
    /// (robot pose at the scan, scan points and segments in the sensor frame, mounting pose) of one scan.
    example: Option<(Vec<Point2>, Vec<Segment2>)>,
    /// Segments of every 10th scan, in the world frame through the given trajectory.
    world_segments: Vec<Segment2>,
}

fn extract_all_lines(records: &[Stamped], trajectory: &Trajectory, out: &Path) -> Result<LineStats, CliError> {
    let params = LineExtractionParams::default();
    let path = out.join("lines.jsonl");
    let mut w = create_text(&path)?;
    let io = |e: std::io::Error| CliError::Input(format!("{}: {e}", path.display()));
    let mut stats = LineStats { scans: 0, segments: 0, seconds: 0.0, example: None, world_segments: Vec::new() };
    let scans: Vec<_> = records
        .iter()
        .filter_map(|s| match &s.record {
            Record::Scan(scan) => Some((s.t, scan)),
            _ => None,
        })
        .collect();
    let example_index = scans.len() / 3;
    for (k, (t, scan)) in scans.iter().enumerate() {
        let started = Instant::now();
        let lines = extract_lines(scan, &params);
        stats.seconds += started.elapsed().as_secs_f64();
        stats.scans += 1;
        stats.segments += lines.segments.len();
        let json_lines: Vec<Value> = lines
            .segments
            .iter()
            .map(|s| {
                json!({"rho": s.line.rho, "alpha": s.line.alpha, "cov": sensorkit::io::jsonl::matrix_json(&s.cov),
                       "start": [s.start.x, s.start.y], "end": [s.end.x, s.end.y], "points": s.indices.len()})
            })
            .collect();
        writeln!(w, "{}", json!({"t": t, "lines": json_lines})).map_err(io)?;
        let segments: Vec<Segment2> = lines.segments.iter().map(|s| Segment2::new(s.start, s.end)).collect();
        if k == example_index {
            let points = scan.points_in_sensor().points.iter().map(|p| p.point).collect();
            stats.example = Some((points, segments.clone()));
        }
        if k % 10 == 0 {
            if let Some(world_from_robot) = trajectory.pose_at(*t) {
                let world_from_laser = world_from_robot.compose(&scan.sensor_pose);
                stats.world_segments.extend(segments.iter().map(|s| {
                    Segment2::new(world_from_laser.transform_point(&s.start), world_from_laser.transform_point(&s.end))
                }));
            }
        }
    }
    w.flush().map_err(io)?;
    Ok(stats)
}

fn trajectory_plot(world: Option<&World>, records: &[Stamped], odo: &Trajectory, loc: Option<&Trajectory>) -> SvgPlot {
    let mut plot = SvgPlot::new(900.0, 650.0);
    plot.set_title("Trajectories: truth, dead reckoning (95% ellipses), localization");
    if let Some(w) = world {
        plot_world(&mut plot, w);
    }
    let truth: Vec<Pose2> = truth_trajectory(records).points.iter().map(|p| p.pose).collect();
    if !truth.is_empty() {
        plot.add_path(&truth, Style::stroke(Color::BLUE).with_width(1.5)).add_legend("truth", Color::BLUE);
    }
    let every = (odo.len() / 15).max(1);
    plot.add_trajectory(odo, every, 0.95, Style::stroke(Color::ORANGE).with_width(1.5).dashed())
        .add_legend("dead reckoning", Color::ORANGE);
    if let Some(l) = loc {
        plot.add_trajectory(l, every, 0.95, Style::stroke(Color::GREEN).with_width(1.5))
            .add_legend("EKF localization", Color::GREEN);
    }
    plot
}

fn fmt(v: Option<f64>, unit: &str) -> String {
    v.map_or_else(|| "—".to_string(), |x| format!("{x:.3} {unit}"))
}

/// Runs the main job.
pub fn run(args: RunArgs) -> CliResult {
    let started = Instant::now();
    let (source, records, world) = match &args.log {
        Some(path) => (path.display().to_string(), read_any_log(path, &ReadOptions::default())?.records, None),
        None => {
            let sc = scenario_with_sensors("office").ok_or_else(|| CliError::Input("no office scenario".into()))?;
            let records = simulate(&sc, args.seed, &SimParams::default())?;
            (format!("simulated office scenario, seed {}", args.seed), records, Some(sc.world))
        }
    };
    let map: Option<LandmarkMap> = match (&args.map, &world) {
        (Some(p), _) => Some(read_map(p)?),
        (None, Some(w)) => Some(ground_truth_map(w)?),
        (None, None) => None,
    };
    std::fs::create_dir_all(&args.out).map_err(|e| CliError::Input(format!("{}: {e}", args.out.display())))?;

    let t_odo = Instant::now();
    let odo = dead_reckon_log(&records, &DeadReckoningParams::default())?;
    let odo_s = t_odo.elapsed().as_secs_f64();
    write_trajectory(&args.out.join("odometry.jsonl"), &odo.trajectory, TrajectoryFormat::JsonLines)?;
    write_trajectory(&args.out.join("odometry.tum"), &odo.trajectory, TrajectoryFormat::Tum)?;

    let loc = match &map {
        Some(m) => {
            let t = Instant::now();
            // The pipeline of `sensorkit localize`: the same range model, the same answer.
            let result = localize_log(&records, m, &LogLocalizationParams::default())?;
            super::print_warnings(&result.warnings);
            let l = result.localization;
            write_trajectory(&args.out.join("localization.jsonl"), &l.trajectory, TrajectoryFormat::JsonLines)?;
            write_trajectory(&args.out.join("localization.tum"), &l.trajectory, TrajectoryFormat::Tum)?;
            if args.map.is_none() {
                write_map(&args.out.join("map.json"), m)?;
            }
            Some((l, t.elapsed().as_secs_f64()))
        }
        None => None,
    };
    let best = loc.as_ref().map_or(&odo.trajectory, |(l, _)| &l.trajectory);
    let lines = extract_all_lines(&records, best, &args.out)?;

    let truth = truth_trajectory(&records);
    let odo_ate = ate_against_truth(&odo.trajectory, &truth);
    let loc_ate = loc.as_ref().and_then(|(l, _)| ate_against_truth(&l.trajectory, &truth));
    let mut summary = json!({
        "command": "run",
        "source": source,
        "records": records.len(),
        "odometry": {
            "source": odo.source.name(), "steps": odo.steps, "poses": odo.trajectory.len(),
            "ate_rmse": odo_ate.map(|a| a.0), "final_heading_error": final_heading_error(&odo.trajectory, &records),
            "seconds": odo_s,
        },
        "lines": {
            "scans": lines.scans, "segments": lines.segments,
            "segments_per_scan": lines.segments as f64 / lines.scans.max(1) as f64,
            "scans_per_second": if lines.seconds > 0.0 { lines.scans as f64 / lines.seconds } else { 0.0 },
        },
        "slam": "not part of this release: localization runs against the known map instead",
    });
    if let Some((l, secs)) = &loc {
        summary["localization"] = json!({
            "filter": "ekf", "poses": l.trajectory.len(), "updates_applied": l.stats.applied,
            "updates_rejected_by_gate": l.stats.rejected, "ate_rmse": loc_ate.map(|a| a.0), "seconds": secs,
        });
        summary["ate_rmse"] = json!(loc_ate.map(|a| a.0));
    } else {
        summary["ate_rmse"] = json!(odo_ate.map(|a| a.0));
    }
    summary["seconds"] = json!(started.elapsed().as_secs_f64());

    let mut report = HtmlReport::new("sensorkit run");
    report.paragraph(&format!("Input: {source}; {} records.", records.len()));
    report.heading("Summary").table(&[
        ("dead-reckoning steps", odo.steps.to_string()),
        ("dead-reckoning ATE RMSE", fmt(odo_ate.map(|a| a.0), "m")),
        ("localization ATE RMSE", fmt(loc_ate.map(|a| a.0), "m")),
        ("laser scans", lines.scans.to_string()),
        ("line segments per scan", format!("{:.2}", lines.segments as f64 / lines.scans.max(1) as f64)),
        ("line extraction", format!("{:.0} scans/s", lines.scans as f64 / lines.seconds.max(1e-9))),
    ]);
    report.heading("Trajectory").figure(
        &trajectory_plot(world.as_ref(), &records, &odo.trajectory, loc.as_ref().map(|(l, _)| &l.trajectory)),
        "Truth (blue), dead reckoning with its 95% ellipses (orange) and EKF localization (green).",
    );
    if let Some((points, segments)) = &lines.example {
        let mut plot = SvgPlot::new(700.0, 500.0);
        plot.set_title("One scan and its split-and-merge lines (sensor frame)")
            .add_points(points, 1.5, Style::fill(Color::GREY))
            .add_segments(segments, Style::stroke(Color::RED).with_width(2.0))
            .add_pose(&Pose2::identity(), 0.5, Style::stroke(Color::BLACK));
        report.heading("Features").figure(&plot, "Scan points (grey) and the extracted segments (red).");
    }
    if !lines.world_segments.is_empty() {
        let mut plot = SvgPlot::new(900.0, 650.0);
        plot.set_title("Lines of every 10th scan placed with the best trajectory (world frame)");
        if let Some(w) = &world {
            plot_world(&mut plot, w);
        }
        plot.add_segments(&lines.world_segments, Style::stroke(Color::RED).with_width(1.0).with_opacity(0.5));
        report.figure(&plot, "Extracted segments in the world frame: a line map.");
    }
    report.write(&args.out.join("report.html"))?;
    emit_json(&summary, Some(&args.out.join("summary.json")))?;
    println!("{}", serde_json::to_string_pretty(&summary).map_err(|e| CliError::Input(e.to_string()))?);
    Ok(())
}
