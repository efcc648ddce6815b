//! `sensorkit odometry LOG`: dead reckoning with covariance, as a trajectory.

use super::{named, CliError, CliResult};
use clap::Args;
use sensorkit::io::trajectory::{write_trajectory, write_trajectory_to, TrajectoryFormat};
use sensorkit::io::{read_any_log, ReadOptions};
use sensorkit::odometry::{dead_reckon_log, DeadReckoningParams, OdometrySource, PoseUpdateForm};
use sensorkit::plot::plot_dead_reckoning;
use sensorkit::trajectory::Trajectory;
use std::io::Write;
use std::path::PathBuf;

/// Arguments of `sensorkit odometry`.
#[derive(Args, Debug)]
#[command(
    after_help = "Examples:\n  sensorkit odometry ../shared/data/mines-paristech-breezyslam/exp1.dat.gz --out exp1.jsonl --plot exp1.svg --ellipse-every 50\n  sensorkit odometry ../shared/data/intel-lab-mrpt/intel_odom_scans.txt.gz --format tum --out intel.tum\n  sensorkit odometry office.jsonl --model slide --source odometry --out office-odometry.tum\n\n(office.jsonl from `sensorkit simulate --scenario office --seed 1 --out office.jsonl`.)\n\nLOG is a JSON Lines log or any supported real log (BreezySLAM .dat, MRPT text, Victoria Park,\nCMU Plaza <log>_DR.txt.gz).\nBy default the source is encoders, else odometry, else control, whichever the log has.\nWheel noise comes from the robot record's odometry_noise (default k = 1e-4 m²/m); odometry\nincrements without cov use the rotate-translate-rotate model. Prints the trajectory as JSON Lines\n{\"t\", \"pose\": [x, y, theta], \"cov\": 3×3} unless --out names a file. Exit 3 on bad input."
)]
pub struct OdometryArgs {
    /// The log.
    log: PathBuf,
    /// Pose-update form for encoders: slide (the course's, ΔU along the new heading), midpoint
    /// (along the mean heading) or arc (exact).
    #[arg(long, value_parser = named(&PoseUpdateForm::NAMES, PoseUpdateForm::from_name), default_value = "arc")]
    model: PoseUpdateForm,
    /// Records to integrate (default: encoders, else odometry, else control).
    #[arg(long, value_parser = named(&OdometrySource::NAMES, OdometrySource::from_name))]
    source: Option<OdometrySource>,
    /// Output format, jsonl or tum (default: from the --out name, JSON Lines on stdout).
    #[arg(long, value_parser = named(&TrajectoryFormat::NAMES, TrajectoryFormat::from_name))]
    format: Option<TrajectoryFormat>,
    /// Output file (default stdout).
    #[arg(long)]
    out: Option<PathBuf>,
    /// SVG plot of the path with 95 % confidence ellipses.
    #[arg(long)]
    plot: Option<PathBuf>,
    /// Draw an ellipse every N poses (default: about 20 ellipses).
    #[arg(long)]
    ellipse_every: Option<usize>,
    /// Stop at a decreasing time stamp instead of warning.
    #[arg(long)]
    strict: bool,
    /// Skip malformed lines of real logs (counted) instead of stopping.
    #[arg(long)]
    lenient: bool,
}

/// Runs dead reckoning.
pub fn run(args: OdometryArgs) -> CliResult {
    if let Some(out) = &args.out {
        super::require_ending(out, &super::TRAJECTORY_ENDINGS, "--out")?;
    }
    if let Some(plot) = &args.plot {
        super::require_ending(plot, &[".svg"], "--plot")?;
    }
    let log = read_any_log(&args.log, &ReadOptions { strict: args.strict, lenient: args.lenient })?;
    super::require_records(&log.records, &args.log)?;
    super::print_warnings(&log.warnings);
    let params = DeadReckoningParams { form: args.model, source: args.source, ..Default::default() };
    let dr =
        dead_reckon_log(&log.records, &params).map_err(|e| CliError::Input(format!("{}: {e}", args.log.display())))?;
    super::print_warnings(&dr.warnings);
    if args.ellipse_every == Some(0) {
        return Err(CliError::Usage("--ellipse-every must be at least 1".into()));
    }
    let format = match (args.format, &args.out) {
        (Some(f), _) => f,
        (None, Some(out)) => TrajectoryFormat::from_path(out),
        (None, None) => TrajectoryFormat::JsonLines,
    };
    match &args.out {
        Some(out) => write_trajectory(out, &dr.trajectory, format)?,
        None => print_trajectory(&dr.trajectory, format)?,
    }
    if let Some(plot) = &args.plot {
        let every = args.ellipse_every.unwrap_or((dr.trajectory.len() / 20).max(1));
        let name = args.log.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
        plot_dead_reckoning(&name, &dr.trajectory, every).write(plot)?;
    }
    if let Some(last) = dr.trajectory.points.last() {
        let sd = last.cov.map(|c| [c[(0, 0)].sqrt(), c[(1, 1)].sqrt(), c[(2, 2)].sqrt()]).unwrap_or_default();
        super::note(&format!(
            "{} {} steps; final pose [{:.3}, {:.3}, {:.4}], σ = [{:.3} m, {:.3} m, {:.4} rad]",
            dr.steps,
            dr.source.name(),
            last.pose.x,
            last.pose.y,
            last.pose.theta,
            sd[0],
            sd[1],
            sd[2]
        ));
    }
    Ok(())
}

fn print_trajectory(trajectory: &Trajectory, format: TrajectoryFormat) -> CliResult {
    let mut w = super::output_writer(None)?;
    write_trajectory_to(&mut w, trajectory, format)
        .and_then(|_| w.flush())
        .map_err(|e| CliError::Input(format!("stdout: {e}")))
}
