//! The optional parts of `sensorkit run`: the whole run as MCAP (`--mcap`) and localization
//! against a given map (`--map`), each returning its object of `summary.json`.

use super::CliError;
use sensorkit::io::map::read_map;
use sensorkit::io::mcap::{write_mcap, McapContent};
use sensorkit::io::trajectory::{write_trajectory, TrajectoryFormat};
use sensorkit::localization::{localize_log, LogLocalizationParams};
use sensorkit::log::Stamped;
use sensorkit::run::{scan_segments, MainJob};
use serde_json::{json, Value};
use std::path::Path;

/// Writes `out/run.mcap`: the log, dead reckoning, the estimate, the scans' segments and the map.
pub fn write_run_mcap(out: &Path, records: &[Stamped], job: &MainJob) -> Result<Value, CliError> {
    let features = scan_segments(records);
    let content = McapContent {
        records,
        odometry: Some(&job.run.dead_reckoning),
        estimate: Some(&job.run.trajectory),
        features: &features,
        map: Some(&job.map),
    };
    let m = write_mcap(&out.join("run.mcap"), &content)?;
    Ok(json!({"file": "run.mcap", "topics": m.topics}))
}

/// Localizes the log against the map at `path` as `sensorkit localize` does, and writes
/// `out/localization.{jsonl,tum}`.
pub fn localize_against(path: &Path, records: &[Stamped], out: &Path) -> Result<Value, CliError> {
    let result = localize_log(records, &read_map(path)?, &LogLocalizationParams::default())?;
    super::print_warnings(&result.warnings);
    let l = &result.localization;
    write_trajectory(&out.join("localization.jsonl"), &l.trajectory, TrajectoryFormat::JsonLines)?;
    write_trajectory(&out.join("localization.tum"), &l.trajectory, TrajectoryFormat::Tum)?;
    Ok(json!({
        "filter": "ekf", "map": path.display().to_string(), "poses": l.trajectory.len(),
        "updates_applied": l.stats.applied, "updates_rejected_by_gate": l.stats.rejected, "ate_rmse": l.ate_rmse(),
    }))
}
