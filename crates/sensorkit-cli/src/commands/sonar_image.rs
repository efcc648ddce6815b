//! `sensorkit sonar-image LOG [--out FILE]`: walls from the `sonar_image` scans of a log.

use super::sonar::write_windows;
use super::{CliError, CliResult};
use clap::Args;
use sensorkit::geometry::Pose2;
use sensorkit::io::{read_any_log, ReadOptions};
use sensorkit::log::Record;
use sensorkit::odometry::{dead_reckon_log, default_source, DeadReckoningParams};
use sensorkit::sonar::{scan_walls, ScanWallParams, SonarLine, SonarWindow};
use std::path::PathBuf;

/// Arguments of `sensorkit sonar-image`.
#[derive(Args, Debug)]
#[command(
    after_help = "Example:\n  sensorkit simulate --scenario office --seed 1 --duration 60 --sonar-image --out scans.jsonl\n  sensorkit sonar-image scans.jsonl --out walls.jsonl\n\nFor each sonar_image record (one 360° scan of a mechanically scanned head), keeps the strongest\nbin of each beam above --threshold, corrects the vehicle's motion during the scan with the\ndead-reckoned pose at each beam's time (encoders, else odometry, else control; none: no\ncorrection), and extracts walls with the Hough engine (Ribas et al., IROS 2006). Writes one JSON\nline per scan in the sonar features format {\"t_start\", \"t_end\", \"points\": [], \"lines\": [{\"rho\",\n\"alpha\", \"votes\", \"positions\", \"cov\"}]}, in the world frame of the log's start pose. Exit 3 on bad input."
)]
pub struct SonarImageArgs {
    /// The log (JSON Lines with sonar_image records).
    log: PathBuf,
    /// Output file (default stdout).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Intensity threshold of a return (0–255).
    #[arg(long, default_value_t = 90)]
    threshold: u8,
    /// Minimum returns of a wall.
    #[arg(long, default_value_t = 8.0)]
    min_votes: f64,
}

/// Runs wall extraction on every scan.
pub fn run(args: SonarImageArgs) -> CliResult {
    if let Some(p) = &args.out {
        super::require_ending(p, &[".jsonl"], "--out")?;
    }
    let log = read_any_log(&args.log, &ReadOptions { strict: false, lenient: false })?;
    super::require_records(&log.records, &args.log)?;
    let at = |e: sensorkit::Error| CliError::Input(format!("{}: {e}", args.log.display()));
    let trajectory = match default_source(&log.records) {
        Some(_) => Some(dead_reckon_log(&log.records, &DeadReckoningParams::default()).map_err(at)?.trajectory),
        None => None,
    };
    let start = log
        .records
        .iter()
        .find_map(|s| if let Record::Start { pose, .. } = s.record { Some(pose) } else { None })
        .unwrap_or_else(Pose2::identity);
    let pose_at = |t: f64| -> Pose2 {
        let Some(tr) = &trajectory else { return start };
        match (tr.points.first(), tr.points.last()) {
            (Some(f), _) if t <= f.t => f.pose,
            (_, Some(l)) if t >= l.t => l.pose,
            _ => tr.pose_at(t).unwrap_or(start),
        }
    };
    let params = ScanWallParams { threshold: args.threshold, min_votes: args.min_votes, ..ScanWallParams::default() };
    let mut windows = Vec::new();
    for s in &log.records {
        let Record::SonarImage(scan) = &s.record else { continue };
        let walls = scan_walls(scan, &pose_at, &params).map_err(at)?;
        let (t0, t1) = (scan.beams.first().map_or(s.t, |b| b.t), scan.beams.last().map_or(s.t, |b| b.t));
        let world_from_end = pose_at(t1);
        let lines = walls
            .walls
            .iter()
            .map(|w| {
                let j = w.line.transform_jacobians(&world_from_end).wrt_line;
                SonarLine {
                    line: w.line.transform(&world_from_end),
                    votes: w.votes,
                    positions: 1,
                    cov: j * w.cov * j.transpose(),
                    returns: Vec::new(),
                }
            })
            .collect();
        windows.push(SonarWindow {
            t_start: t0,
            t_end: t1,
            points: Vec::new(),
            lines,
            returns: walls.points.len(),
            world_from_window: world_from_end,
            point_votes: None,
            line_votes: None,
        });
    }
    if windows.is_empty() {
        return Err(CliError::Input(format!("{}: the log has no sonar_image records", args.log.display())));
    }
    write_windows(&windows, args.out.as_deref())?;
    super::note(&format!("{} scans: {} walls", windows.len(), windows.iter().map(|w| w.lines.len()).sum::<usize>()));
    Ok(())
}
