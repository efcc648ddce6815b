//! `sensorkit run [--log LOG] [--scenario NAME] [--seed N] [--out DIR] [--mcap] [--quiet]`: the main job.
//!
//! The library's `run::main_job` on one log (by default the simulated office with encoders, a
//! laser, beacons, a sonar ring and a camera); this command parses, shows progress, stops on
//! Ctrl-C, and writes `report.html`, `summary.json` and the optional MCAP and localization.

use super::run_extras::{localize_against, write_run_mcap};
use super::{emit_json, CliError, CliResult};
use clap::Args;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use sensorkit::io::{read_any_log, ReadOptions};
use sensorkit::log::Stamped;
use sensorkit::run::{main_job, run_scenario, MainJobInput};
use sensorkit::sim::{simulate, SimParams};
use serde_json::json;
use std::io::IsTerminal;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Instant;

/// Arguments of `sensorkit run`.
#[derive(Args, Debug)]
#[command(
    after_help = "Examples:\n  sensorkit run\n  sensorkit run --out office-run --seed 7 --mcap\n  sensorkit run --log ../shared/data/intel-lab-mrpt/intel_odom_scans.txt.gz --out intel-run\n\nWithout --log, simulates --scenario (default office: encoders, laser, beacons and a Pioneer 16-sonar\nring) with --seed; with --log, --scenario names the world a simulated log comes from, to score against\nit. Runs EKF-SLAM (split-and-merge lines and their corners, JCBB association), votes the\nsonar returns for corners and walls, and renders camera frames for vertical edges as bearings. Writes,\nas it goes, DIR/trajectory.{jsonl,tum} (flushed every step), DIR/map.json, DIR/map.svg and a partial\nDIR/summary.json; at the end DIR/graph.g2o, DIR/odometry.{jsonl,tum}, DIR/truth.tum (when the log has\nindependent truth), DIR/report.html and DIR/summary.json (ate_rmse, dead_reckoning_ate_rmse, nees, nis\nand their verdicts, association precision and recall, features per scan, sonar and camera scores, stages\nin seconds; without independent truth ate_rmse is null and ate_note says why); with --mcap also\nDIR/run.mcap for Foxglove. Ctrl-C stops the run and keeps what was written. A progress bar shows on\nstderr when it is a terminal (not with --quiet)."
)]
pub struct RunArgs {
    /// A log in any supported format; default: the simulated scenario.
    #[arg(long)]
    log: Option<PathBuf>,
    /// Also localize against this map (INTERFACES.md map format), as `sensorkit localize` does:
    /// DIR/localization.{jsonl,tum} and "localization" in the summary.
    #[arg(long)]
    map: Option<PathBuf>,
    /// The simulated scenario (office, corridor, park; default office); with --log, the world the
    /// log was simulated in, to score its features, sonar and camera against.
    #[arg(long)]
    scenario: Option<String>,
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

/// Runs the main job.
pub fn run(args: RunArgs) -> CliResult {
    let stop = Arc::new(AtomicBool::new(false));
    let flag = stop.clone();
    // A second handler cannot be installed (tests call run once per process); Ctrl-C then kills.
    let _ = ctrlc::set_handler(move || flag.store(true, Ordering::Relaxed));
    let t = Instant::now();
    let name = args.scenario.as_deref().unwrap_or("office");
    let unknown = || CliError::Usage(format!("no scenario \"{name}\" (try office, corridor or park)"));
    let sc =
        (args.log.is_none() || args.scenario.is_some()).then(|| run_scenario(name).ok_or_else(unknown)).transpose()?;
    let records: Vec<Stamped> = match (&args.log, &sc) {
        (Some(path), _) => read_any_log(path, &ReadOptions::default())?.records,
        (None, Some(sc)) => simulate(sc, args.seed, &SimParams::default())?,
        (None, None) => Vec::new(),
    };
    let simulated = || format!("the simulated {name} scenario, seed {}", args.seed);
    let source = args.log.as_ref().map_or_else(simulated, |p| p.display().to_string());
    let first = if args.log.is_some() { "reading the log" } else { "simulation" };
    let stages = vec![(first.to_string(), t.elapsed().as_secs_f64())];
    let bar = progress(super::quiet(), records.len());
    bar.set_message("EKF-SLAM");
    let input =
        MainJobInput { source: &source, records: &records, world: sc.as_ref().map(|s| &s.world), seed: args.seed };
    let mut on_step = |step: &sensorkit::slam::SlamLogStep<'_>| {
        if stop.load(Ordering::Relaxed) {
            return Err(sensorkit::Error::invalid("interrupted by Ctrl-C"));
        }
        bar.set_position(step.records.end as u64);
        Ok(())
    };
    let job = match main_job(&input, &args.out, stages, &mut on_step) {
        Ok(job) => job,
        Err(_) if stop.load(Ordering::Relaxed) => {
            bar.abandon_with_message("interrupted");
            return Err(CliError::Input(format!(
                "interrupted by Ctrl-C: {} keeps trajectory.jsonl, trajectory.tum and the last map.json and summary.json",
                args.out.display()
            )));
        }
        Err(e) => return Err(CliError::Input(format!("{source}: {e}"))),
    };
    bar.set_message("report");
    job.report.write(&args.out.join("report.html"))?;
    let (mut summary, mut stages) = (job.summary.clone(), job.stages.clone());
    if args.mcap {
        let t = Instant::now();
        summary["mcap"] = write_run_mcap(&args.out, &records, &job)?;
        stages.push(("MCAP".into(), t.elapsed().as_secs_f64()));
    }
    if let Some(path) = &args.map {
        let t = Instant::now();
        summary["localization"] = localize_against(path, &records, &args.out)?;
        stages.push(("localization against --map".into(), t.elapsed().as_secs_f64()));
    }
    summary["stages"] = json!(stages.iter().map(|(k, v)| (k.clone(), json!(v))).collect::<serde_json::Map<_, _>>());
    bar.finish_and_clear();
    super::print_warnings(&job.warnings);
    emit_json(&summary, Some(&args.out.join("summary.json")))?;
    emit_json(&summary, None)
}
