//! `sensorkit slam LOG [--features points|lines|both|sonar] [--sonar-window N] [--association nn|jcbb|known] --out DIR`.

use super::{emit_json, named, CliError, CliResult};
use clap::Args;
use sensorkit::io::{read_any_log, ReadOptions};
use sensorkit::observation::FeatureFrontEnd;
use sensorkit::run::SlamOutput;
use sensorkit::slam::{slam_log_with, Association, SlamFeatures, SlamLogParams};
use sensorkit::sonar::{SonarFrontEnd, SonarFrontEndParams};
use serde_json::json;
use std::path::PathBuf;
use std::time::Instant;

/// Arguments of `sensorkit slam`.
#[derive(Args, Debug)]
#[command(
    after_help = "Examples:\n  sensorkit simulate --scenario park --seed 1 --out park.jsonl\n  sensorkit slam park.jsonl --out park-slam\n  sensorkit simulate --scenario office --seed 1 --out office.jsonl\n  sensorkit slam office.jsonl --features lines --association nn --out office-slam\n  sensorkit simulate --scenario office --seed 1 --duration 120 --sonar pioneer16 --out office-sonar.jsonl\n  sensorkit slam office-sonar.jsonl --features sonar --out office-sonar-slam\n  sensorkit slam ../shared/data/victoria-park/victoria_park_gtsam_graph.txt.gz --association known --out vp\n\nLOG is any log that `sensorkit convert` reads (JSON Lines, MRPT, CARMEN, BreezySLAM, the GTSAM\nVictoria Park graph). Motion comes from the log's encoders, odometry or control records (the motion\nfront-end of `sensorkit odometry`); points from landmarks records, lines and corners from scan records\n(split-and-merge lines); with --features sonar only the corners and walls that `sensorkit sonar` finds\nin windows of --sonar-window sonar records, seen from each window's last position. With nn or jcbb the observations' ids are never read; known needs them, and\nuses no scan features. Writes, as the run goes, DIR/trajectory.jsonl and DIR/trajectory.tum (flushed\nevery step), DIR/map.json, DIR/map.svg (2σ ellipses over the laser points) and DIR/summary.json\n(rewritten every few seconds, \"complete\": false until the end), and at the end DIR/graph.g2o\n(VERTEX_SE2, VERTEX_XY, EDGE_SE2, EDGE_SE2_XY for g2o or GTSAM). The summary is also printed:\nate_rmse and dead_reckoning_ate_rmse when the log has truth records, NEES, landmarks, association\ncounts (precision and recall against the log's ids, for nn and jcbb), timings."
)]
pub struct SlamArgs {
    /// The log.
    log: PathBuf,
    /// Which observations to use: points (range-bearing points of `landmarks` records), lines (lines of
    /// `scan` records and the corners between them, as points), both, or sonar (the Hough corners and
    /// walls of windows of `sonar` records, alone).
    #[arg(long, value_parser = named(&SlamFeatures::NAMES, |n| SlamFeatures::from_name(n).ok()), default_value = "both")]
    features: SlamFeatures,
    /// Data association: nn (individual compatibility and nearest neighbour), jcbb (joint
    /// compatibility branch and bound) or known (the observations' `id` fields).
    #[arg(long, value_parser = named(&Association::NAMES, |n| Association::from_name(n).ok()), default_value = "jcbb")]
    association: Association,
    /// Sonar records (robot positions) per window of sonar features.
    #[arg(long, default_value_t = 10)]
    sonar_window: usize,
    /// Output folder.
    #[arg(long)]
    out: PathBuf,
    /// First-estimates Jacobians (FEJ).
    #[arg(long)]
    fej: bool,
    /// Stop at a decreasing time stamp instead of warning.
    #[arg(long)]
    strict: bool,
}

/// Runs EKF-SLAM on a log.
pub fn run(args: SlamArgs) -> CliResult {
    let started = Instant::now();
    let log = read_any_log(&args.log, &ReadOptions { strict: args.strict, ..Default::default() })?;
    let read_s = started.elapsed().as_secs_f64();
    super::print_warnings(&log.warnings);
    let mut params = SlamLogParams { features: args.features, ..Default::default() };
    params.slam.association = args.association;
    params.slam.fej = args.fej;
    let name = args.log.display().to_string();
    let at = |e: sensorkit::Error| CliError::Input(format!("{name}: {e}"));
    let mut sonar = match params.features {
        SlamFeatures::Sonar => {
            let p = SonarFrontEndParams { window: args.sonar_window, ..Default::default() };
            Some(SonarFrontEnd::new(&log.records, &p).map_err(at)?)
        }
        _ => None,
    };
    let mut out = SlamOutput::create(&args.out, &log.records)?;
    let extra = sonar.as_mut().map(|f| f as &mut dyn FeatureFrontEnd);
    let run = slam_log_with(&log.records, &params, extra, &mut out).map_err(at)?;
    let named: Vec<String> = run.warnings.iter().map(|w| format!("{name}: {w}")).collect();
    super::print_warnings(&named);
    let summary = json!({
        "command": "slam",
        "log": name,
        "records": log.records.len(),
        "features": params.features.name(),
        "association": params.slam.association.name(),
        "fej": params.slam.fej,
        "read_s": read_s,
        "log_warnings": log.warnings.len(),
    });
    let summary = out.finish(&run, summary)?;
    emit_json(&summary, None)
}
