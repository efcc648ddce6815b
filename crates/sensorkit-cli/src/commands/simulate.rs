//! `sensorkit simulate --scenario NAME --seed N --out LOG [--duration S]`.

use super::{emit_json, named, CliError, CliResult};
use clap::Args;
use sensorkit::io::jsonl::{write_log, write_log_to};
use sensorkit::io::output::SimulationJson;
use sensorkit::odometry::{dead_reckon_log, DeadReckoningParams};
use sensorkit::plot::plot_simulated_run;
use sensorkit::sim::{
    ground_truth_map, scenario, scenario_with_sensors, simulate, RobotSimParams, SimParams, MAX_STEPS, SCENARIO_NAMES,
};
use sensorkit::sonar::{add_imaging_scans, ImagingSonarParams, SonarParams, SonarRing, SonarSensor};
use sensorkit::trajectory::truth_trajectory;
use serde_json::json;
use std::io::Write;
use std::path::PathBuf;

/// Arguments of `sensorkit simulate`.
#[derive(Args, Debug)]
#[command(
    after_help = "Examples:\n  sensorkit simulate --scenario office --seed 1 --out office.jsonl --map office-map.json\n  sensorkit simulate --scenario park --seed 42 --out park.jsonl.gz\n  sensorkit simulate --scenario corridor --seed 1 --duration 60 --encoder-bits 16 --out corridor.jsonl --plot corridor.svg\n  sensorkit simulate --list\n  sensorkit simulate --scenario office --seed 1 --duration 60 --sonar pioneer16 --out office-sonar.jsonl\n  sensorkit simulate --scenario office --seed 1 --duration 60 --sonar-image --out scans.jsonl\n\nWrites a JSON Lines sensor log (gzipped when LOG ends in .gz; stdout without --out): robot, start,\nthen truth, encoders and odometry at --rate Hz, plus the records of the scenario's sensors.\nWithout --duration the robot drives its route once. The same seed gives the same bytes.\nWith --out, prints a JSON summary {\"scenario\", \"seed\", \"records\", \"duration\", \"distance\", \"out\"}."
)]
pub struct SimulateArgs {
    /// Built-in scenario: office, corridor or park.
    #[arg(long, required_unless_present = "list")]
    scenario: Option<String>,
    /// Seed of every random draw.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Output log (.jsonl or .jsonl.gz); stdout when absent.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Simulated time (s); the route is driven again when it ends early.
    #[arg(long)]
    duration: Option<f64>,
    /// Rate of truth, encoders and odometry (Hz).
    #[arg(long, default_value_t = 10.0)]
    rate: f64,
    /// Width of wrapping unsigned encoder counters (e.g. 16 or 32).
    #[arg(long)]
    encoder_bits: Option<u32>,
    /// Per-wheel slip variance per metre, k_left = k_right (m²/m); default 1e-5.
    #[arg(long)]
    slip: Option<f64>,
    /// No systematic error (nominal diameters and wheelbase): the only noise is the slip that
    /// the robot record's odometry_noise declares.
    #[arg(long)]
    no_systematic: bool,
    /// Also draw the world, the true path and dead-reckoned odometry as an SVG file.
    #[arg(long)]
    plot: Option<PathBuf>,
    /// Also write the scenario's ground-truth map (JSON, the map format of localize and slam).
    #[arg(long)]
    map: Option<PathBuf>,
    /// Simulate only the robot (truth, encoders, odometry), without the scenario's default
    /// sensors (office: laser + beacons; corridor: laser; park: range-bearing trees + beacons).
    #[arg(long)]
    no_sensors: bool,
    /// Also fire a sonar ring every 0.5 s (Polaroid cone model): `pioneer16` or `ring24`.
    /// Without it the log has no sonar records (and the same bytes as before the option).
    #[arg(long, value_parser = named(&SonarRing::NAMES, SonarRing::from_name))]
    sonar: Option<SonarRing>,
    /// Also turn a mechanically scanned imaging sonar (200 beams × 200 bins of 10 cm, one 360°
    /// turn every 20 s, speckle) along the true path and write a `sonar_image` record after each
    /// full turn. Without it the log has no scans (and the same bytes as before the option).
    #[arg(long)]
    sonar_image: bool,
    /// List the scenarios and exit.
    #[arg(long)]
    list: bool,
}

/// The usage error of an unknown scenario name, listing the known ones.
pub fn unknown(name: &str) -> CliError {
    CliError::Usage(format!("unknown scenario \"{name}\"; the scenarios are: {}", SCENARIO_NAMES.join(", ")))
}

/// Runs the simulator.
pub fn run(args: SimulateArgs) -> CliResult {
    for (path, endings, option) in [
        (&args.out, &[".jsonl", ".jsonl.gz"][..], "--out"),
        (&args.plot, &[".svg"][..], "--plot"),
        (&args.map, &[".json"][..], "--map"),
    ] {
        if let Some(p) = path {
            super::require_ending(p, endings, option)?;
        }
    }
    if args.list {
        let list: Vec<_> = SCENARIO_NAMES
            .iter()
            .filter_map(|n| scenario(n))
            .map(|s| json!({"name": s.name, "description": s.description}))
            .collect();
        return emit_json(&json!({ "scenarios": list }), None);
    }
    let name = args.scenario.as_deref().ok_or_else(|| CliError::Usage("--scenario NAME is needed".into()))?;
    let mut sc =
        if args.no_sensors { scenario(name) } else { scenario_with_sensors(name) }.ok_or_else(|| unknown(name))?;
    if let Some(ring) = args.sonar.clone() {
        sc.sensors.push(Box::new(SonarSensor::new(ring, SonarParams::default())));
    }
    let robot = RobotSimParams::configured(!args.no_systematic, args.slip, args.rate, args.encoder_bits)
        .map_err(|e| CliError::Usage(e.to_string()))?;
    let params = SimParams { robot, duration: args.duration, ..SimParams::default() };
    if let Some(d) = args.duration {
        if !(d > 0.0 && d.is_finite()) {
            return Err(CliError::Usage(format!("--duration is {d}, expected a number of seconds > 0")));
        }
        if d * args.rate > MAX_STEPS {
            return Err(CliError::Usage(format!(
                "--duration {d} at --rate {} is more than {MAX_STEPS} steps",
                args.rate
            )));
        }
    }
    let mut log = simulate(&sc, args.seed, &params)?;
    if args.sonar_image {
        // Its own random stream, so that the other records keep their bytes.
        log = add_imaging_scans(&sc.world, &log, &ImagingSonarParams::default(), args.seed ^ 0x5ca1_1ab1e)?;
    }
    if let Some(p) = &args.plot {
        // The world, the true path and the dead reckoning of `sensorkit odometry`.
        let odometry = dead_reckon_log(&log, &DeadReckoningParams::default()).ok().map(|dr| dr.trajectory);
        plot_simulated_run(name, &sc.world, &truth_trajectory(&log), odometry.as_ref()).write(p)?;
    }
    if let Some(p) = &args.map {
        sensorkit::io::map::write_map(p, &ground_truth_map(&sc.world)?)?;
    }
    match &args.out {
        Some(path) => {
            write_log(path, &log)?;
            emit_json(&SimulationJson::new(name, args.seed, &log, path), None)
        }
        None => {
            let mut w = super::output_writer(None)?;
            write_log_to(&mut w, &log).and_then(|_| w.flush()).map_err(|e| CliError::Input(format!("stdout: {e}")))
        }
    }
}
