//! `sensorkit run [--log LOG] [--scenario NAME] [--seed N] [--out DIR] [--mcap] [--quiet]`: the main job.
//!
//! Dead reckoning, line and corner extraction and EKF-SLAM on one log (by default a simulated
//! office), written as the run goes (the SLAM output folder), then `report.html` and
//! `summary.json`. The report's figures and captions are built by `report::run_report`.

use super::run_data::{banana, laser_points, scan_figure, scan_segments, truth_is_the_odometry};
use super::slam_output::SlamOutput;
use super::{emit_json, CliError, CliResult};
use clap::Args;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use sensorkit::io::map::read_map;
use sensorkit::io::mcap::{write_mcap, McapContent};
use sensorkit::io::trajectory::{write_trajectory, TrajectoryFormat};
use sensorkit::io::{read_any_log, ReadOptions};
use sensorkit::localization::{localize_log, LogLocalizationParams};
use sensorkit::log::Stamped;
use sensorkit::report::{run_report, RunFigures};
use sensorkit::sim::{scenario_with_sensors, simulate, SimParams};
use sensorkit::slam::{slam_log_streaming, SlamLogParams, SlamLogStep, SlamSink};
use sensorkit::trajectory::truth_trajectory;
use serde_json::json;
use std::io::IsTerminal;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Instant;

/// Arguments of `sensorkit run`.
#[derive(Args, Debug)]
#[command(
    after_help = "Examples:\n  sensorkit run\n  sensorkit run --out office-run --seed 7 --mcap\n  sensorkit run --log ../shared/data/intel-lab-mrpt/intel_odom_scans.txt.gz --out intel-run\n\nWithout --log, simulates --scenario (default office: laser and beacons) with --seed. Runs EKF-SLAM\n(split-and-merge lines and their corners, JCBB association) and writes, as it goes, DIR/trajectory.{jsonl,tum}\n(flushed every step), DIR/map.json, DIR/map.svg and a partial DIR/summary.json; at the end DIR/graph.g2o,\nDIR/odometry.{jsonl,tum}, DIR/truth.tum (when the log has independent truth), DIR/report.html and\nDIR/summary.json (ate_rmse, dead_reckoning_ate_rmse, nees, association precision and recall, features per\nscan, stages in seconds); with --mcap also DIR/run.mcap for Foxglove. Ctrl-C stops the run and keeps\nwhat was written. A progress bar shows on stderr when it is a terminal (not with --quiet)."
)]
pub struct RunArgs {
    /// A log in any supported format; default: the simulated scenario.
    #[arg(long)]
    log: Option<PathBuf>,
    /// Also localize against this map (INTERFACES.md map format), as `sensorkit localize` does:
    /// DIR/localization.{jsonl,tum} and "localization" in the summary.
    #[arg(long)]
    map: Option<PathBuf>,
    /// The simulated scenario (office, corridor, park) when there is no --log.
    #[arg(long, default_value = "office")]
    scenario: String,
    /// Output folder.
    #[arg(long, default_value = "sensorkit-run")]
    out: PathBuf,
    /// Seed of the simulation.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Also write the whole run (log, estimate, features, map) as DIR/run.mcap.
    #[arg(long)]
    mcap: bool,
}

/// The output folder's sink, the progress bar, the Ctrl-C flag and the NIS of every update.
struct RunSink<'a> {
    out: SlamOutput<'a>,
    bar: ProgressBar,
    stop: Arc<AtomicBool>,
    nis: Vec<(f64, f64, usize)>,
}

impl SlamSink for RunSink<'_> {
    fn on_step(&mut self, step: &SlamLogStep<'_>) -> sensorkit::Result<()> {
        if self.stop.load(Ordering::Relaxed) {
            return Err(sensorkit::Error::invalid("interrupted by Ctrl-C"));
        }
        self.out.on_step(step)?;
        if let Some(r) = step.report.filter(|r| r.dof > 0) {
            self.nis.push((step.t, r.nis, r.dof));
        }
        self.bar.set_position(step.records.end as u64);
        Ok(())
    }
}

fn progress(quiet: bool, len: usize) -> ProgressBar {
    let bar = ProgressBar::new(len as u64);
    if quiet || !std::io::stderr().is_terminal() {
        bar.set_draw_target(ProgressDrawTarget::hidden());
    }
    if let Ok(style) = ProgressStyle::with_template("{msg:>14} [{bar:40}] {pos}/{len} records ({elapsed})") {
        bar.set_style(style.progress_chars("=> "));
    }
    bar
}

fn io_err(what: &std::path::Path) -> impl Fn(std::io::Error) -> CliError + '_ {
    move |e| CliError::Input(format!("{}: {e}", what.display()))
}

/// Runs the main job.
pub fn run(args: RunArgs) -> CliResult {
    let stop = Arc::new(AtomicBool::new(false));
    let flag = stop.clone();
    // A second handler cannot be installed (tests call run once per process); Ctrl-C then kills.
    let _ = ctrlc::set_handler(move || flag.store(true, Ordering::Relaxed));
    let mut stages: Vec<(String, f64)> = Vec::new();
    let t = Instant::now();
    let (source, records, world): (String, Vec<Stamped>, _) = match &args.log {
        Some(path) => (path.display().to_string(), read_any_log(path, &ReadOptions::default())?.records, None),
        None => {
            let sc = scenario_with_sensors(&args.scenario).ok_or_else(|| {
                CliError::Usage(format!("no scenario \"{}\" (try office, corridor or park)", args.scenario))
            })?;
            let records = simulate(&sc, args.seed, &SimParams::default())?;
            (format!("the simulated {} scenario, seed {}", args.scenario, args.seed), records, Some(sc.world))
        }
    };
    stages.push((if args.log.is_some() { "reading the log" } else { "simulation" }.into(), t.elapsed().as_secs_f64()));
    std::fs::create_dir_all(&args.out).map_err(io_err(&args.out))?;

    let bar = progress(super::quiet(), records.len());
    bar.set_message("EKF-SLAM");
    let params = SlamLogParams::default();
    let mut sink = RunSink { out: SlamOutput::create(&args.out, &records)?, bar, stop: stop.clone(), nis: Vec::new() };
    let result = slam_log_streaming(&records, &params, &mut sink);
    let RunSink { out, bar, nis, .. } = sink;
    let run = match result {
        Ok(run) => run,
        Err(_) if stop.load(Ordering::Relaxed) => {
            bar.abandon_with_message("interrupted");
            return Err(CliError::Input(format!(
                "interrupted by Ctrl-C: {} keeps trajectory.jsonl, trajectory.tum and the last map.json and summary.json",
                args.out.display()
            )));
        }
        Err(e) => return Err(CliError::Input(format!("{source}: {e}"))),
    };
    stages.push(("feature extraction and motion".into(), run.timings.front_end));
    stages.push(("EKF-SLAM".into(), run.timings.slam));
    stages.push(("writing as the run goes".into(), run.timings.sink));
    bar.set_message("report");

    let t = Instant::now();
    let dr = &run.dead_reckoning;
    write_trajectory(&args.out.join("odometry.jsonl"), dr, TrajectoryFormat::JsonLines)?;
    write_trajectory(&args.out.join("odometry.tum"), dr, TrajectoryFormat::Tum)?;
    let truth = truth_trajectory(&records);
    let own_truth = truth_is_the_odometry(run.dead_reckoning_ate_rmse(), 1e-3);
    let independent = (!truth.is_empty() && !own_truth).then_some(&truth);
    if let Some(tr) = independent {
        write_trajectory(&args.out.join("truth.tum"), tr, TrajectoryFormat::Tum)?;
    }
    let map = run.run.state.landmark_map(false)?;
    let mut summary = json!({"command": "run", "source": source, "records": records.len()});
    let c = &run.counts;
    let scans = c.scans.max(1) as f64;
    summary["features_per_scan"] =
        json!({"lines": c.line_observations as f64 / scans, "corners": c.corner_observations as f64 / scans});
    if let Some(a) = &run.association {
        summary["association"] = json!({"precision": a.precision(), "recall": a.recall()});
    }
    let mut summary = out.finish(&run, summary)?;
    let ate = run.ate_rmse().zip(run.dead_reckoning_ate_rmse()).filter(|_| independent.is_some());
    let nees: Vec<(f64, f64)> = if independent.is_some() {
        run.truth_errors.iter().filter_map(|e| Some((e.t, e.nees?))).collect()
    } else {
        vec![]
    };
    if let Some(o) = summary.as_object_mut() {
        if independent.is_none() {
            for k in ["ate_rmse", "dead_reckoning_ate_rmse", "nees", "truth_poses"] {
                o.remove(k);
            }
        }
    }
    if !nees.is_empty() {
        let mut v: Vec<f64> = nees.iter().map(|p| p.1).collect();
        v.sort_by(f64::total_cmp);
        summary["nees"]["median"] = json!(v[v.len() / 2]);
    }
    stages.push(("trajectories and map files".into(), t.elapsed().as_secs_f64()));

    let t = Instant::now();
    let mut figures = vec![
        ("poses".to_string(), run.trajectory.len().to_string()),
        ("landmarks in the map".to_string(), map.len().to_string()),
        ("lines per scan".to_string(), format!("{:.2}", c.line_observations as f64 / scans)),
        ("corners per scan".to_string(), format!("{:.2}", c.corner_observations as f64 / scans)),
    ];
    if let Some((a, d)) = ate {
        figures.insert(0, ("dead-reckoning ATE RMSE".into(), format!("{d:.3} m")));
        figures.insert(0, ("EKF-SLAM ATE RMSE".into(), format!("{a:.3} m")));
    }
    if let Some(a) = &run.association {
        let pct = |x: Option<f64>| x.map_or("—".to_string(), |v| format!("{:.1} %", 100.0 * v));
        figures
            .push(("association precision / recall".into(), format!("{} / {}", pct(a.precision()), pct(a.recall()))));
    }
    let laser = laser_points(&records, &run.trajectory);
    let report = RunFigures {
        source: summary["source"].as_str().unwrap_or_default().to_string(),
        world: world.as_ref(),
        truth: independent,
        truth_note: (own_truth && !truth.is_empty()).then(|| {
            "The log's reference poses are its own odometry (a corrected log: dead reckoning matches them to under 1 mm), \
             so they are not independent ground truth and no ATE is reported."
                .to_string()
        }),
        dead_reckoning: Some(dr),
        estimate: Some((&run.trajectory, "EKF-SLAM".to_string())),
        map: Some(&map),
        laser_points: &laser,
        scan: scan_figure(&records),
        nees,
        nis,
        banana: banana(&records, 20.0, args.seed),
        stages: stages.clone(),
        figures,
        ate,
        warnings: run.warnings.iter().take(3).cloned().collect(),
    };
    run_report(&report).write(&args.out.join("report.html"))?;
    stages.push(("report".into(), t.elapsed().as_secs_f64()));
    if args.mcap {
        let t = Instant::now();
        let features = scan_segments(&records);
        let content = McapContent {
            records: &records,
            odometry: Some(dr),
            estimate: Some(&run.trajectory),
            features: &features,
            map: Some(&map),
        };
        let m = write_mcap(&args.out.join("run.mcap"), &content)?;
        summary["mcap"] = json!({"file": "run.mcap", "topics": m.topics});
        stages.push(("MCAP".into(), t.elapsed().as_secs_f64()));
    }
    if let Some(path) = &args.map {
        let t = Instant::now();
        let result = localize_log(&records, &read_map(path)?, &LogLocalizationParams::default())?;
        super::print_warnings(&result.warnings);
        let l = &result.localization;
        write_trajectory(&args.out.join("localization.jsonl"), &l.trajectory, TrajectoryFormat::JsonLines)?;
        write_trajectory(&args.out.join("localization.tum"), &l.trajectory, TrajectoryFormat::Tum)?;
        summary["localization"] = json!({
            "filter": "ekf", "map": path.display().to_string(), "poses": l.trajectory.len(),
            "updates_applied": l.stats.applied, "updates_rejected_by_gate": l.stats.rejected, "ate_rmse": l.ate_rmse(),
        });
        stages.push(("localization against --map".into(), t.elapsed().as_secs_f64()));
    }
    summary["stages"] = json!(stages.iter().map(|(k, v)| (k.clone(), json!(v))).collect::<serde_json::Map<_, _>>());
    bar.finish_and_clear();
    emit_json(&summary, Some(&args.out.join("summary.json")))?;
    emit_json(&summary, None)
}
