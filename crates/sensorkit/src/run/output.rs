//! The SLAM output folder of `INTERFACES.md`, written as the run goes: `trajectory.jsonl` and
//! `trajectory.tum` appended and flushed at every step; `map.json`, `map.svg` and a partial
//! `summary.json` (`"complete": false`) rewritten every few seconds (each through a temporary
//! file and a rename, so that an interrupted run leaves whole files); at the end the final
//! map, figure, summary and `graph.g2o`. Shared by `sensorkit slam` and the main job ([`super::main_job`]).

use crate::filters::consistency_summary::{summarize, ConsistencySummary};
use crate::geometry::Point2;
use crate::io::g2o::{write_g2o, G2oGraph};
use crate::io::map::write_map;
use crate::io::output::consistency_json;
use crate::io::trajectory::{write_trajectory_to, TrajectoryFormat};
use crate::log::{Record, Stamped};
use crate::map::{LandmarkKind, LandmarkMap};
use crate::plot::{plot_landmark_map, MapLayers, SvgPlot};
use crate::slam::{SlamLogRun, SlamLogStep, SlamSink, SlamState};
use crate::trajectory::{Trajectory, TrajectoryPoint};
use crate::{Error, Result};
use serde_json::{json, Value};
use std::collections::HashSet;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// Laser points are kept one per cell of this size (m) for the figure.
const LASER_CELL: f64 = 0.05;
/// At most this many laser points go into the figure.
const MAX_LASER_POINTS: usize = 200_000;
/// The period of the partial rewrites.
const REWRITE_EVERY: Duration = Duration::from_secs(3);

/// The writer of the SLAM output folder; a [`SlamSink`] during the run.
pub struct SlamOutput<'a> {
    dir: PathBuf,
    records: &'a [Stamped],
    jsonl: BufWriter<File>,
    tum: BufWriter<File>,
    points: Vec<TrajectoryPoint>,
    cells: HashSet<(i64, i64)>,
    laser: Vec<Point2>,
    last_rewrite: Instant,
}

fn io_err(path: &Path, e: std::io::Error) -> Error {
    Error::Io { path: path.into(), source: e }
}

fn create(path: &Path) -> Result<BufWriter<File>> {
    File::create(path).map(BufWriter::new).map_err(|e| io_err(path, e))
}

/// Writes `path` through `path.tmp` and a rename.
fn replace(path: &Path, write: impl FnOnce(&Path) -> Result<()>) -> Result<()> {
    let tmp = path.with_extension(format!("{}.tmp", path.extension().and_then(|e| e.to_str()).unwrap_or("")));
    write(&tmp)?;
    std::fs::rename(&tmp, path).map_err(|e| io_err(path, e))
}

impl<'a> SlamOutput<'a> {
    /// Creates `dir` and the trajectory files; `records` is the log (its scans go into the figure).
    ///
    /// # Errors
    /// `Io` when the folder or a file cannot be created.
    pub fn create(dir: &Path, records: &'a [Stamped]) -> Result<Self> {
        std::fs::create_dir_all(dir).map_err(|e| io_err(dir, e))?;
        Ok(SlamOutput {
            dir: dir.to_path_buf(),
            records,
            jsonl: create(&dir.join("trajectory.jsonl"))?,
            tum: create(&dir.join("trajectory.tum"))?,
            points: Vec::new(),
            cells: HashSet::new(),
            laser: Vec::new(),
            last_rewrite: Instant::now(),
        })
    }

    fn write_map_files(&self, state: &SlamState, dead_reckoning: Option<&Trajectory>) -> Result<LandmarkMap> {
        let map = state.landmark_map(false)?;
        replace(&self.dir.join("map.json"), |p| write_map(p, &map))?;
        let trajectory = Trajectory { points: self.points.clone() };
        let mut plot = SvgPlot::new(1000.0, 800.0);
        plot.set_title("EKF-SLAM: map (2σ) over the laser points");
        let layers = MapLayers { laser_points: &self.laser, trajectory: Some(&trajectory), dead_reckoning };
        plot_landmark_map(&mut plot, &map, &layers, 0.1);
        replace(&self.dir.join("map.svg"), |p| plot.write(p))?;
        Ok(map)
    }

    /// Writes the final map, figure, `summary.json` (returned) and `graph.g2o`.
    pub fn finish(mut self, run: &SlamLogRun, mut summary: Value) -> Result<Value> {
        for w in [&mut self.jsonl, &mut self.tum] {
            w.flush().map_err(|e| io_err(&self.dir, e))?;
        }
        self.points = run.trajectory.points.clone();
        let map = self.write_map_files(&run.run.state, Some(&run.dead_reckoning))?;
        let graph = G2oGraph::from_slam_run(&run.run, &run.inputs);
        write_g2o(&self.dir.join("graph.g2o"), &graph)?;
        let extra = summary_json(run, &map);
        if let (Some(s), Value::Object(e)) = (summary.as_object_mut(), extra) {
            s.extend(e);
        }
        summary["graph_g2o"] = json!({"poses": graph.poses.len(), "points": graph.points.len(), "edges_se2": graph.odometry.len(), "edges_se2_xy": graph.sightings.len()});
        replace(&self.dir.join("summary.json"), |p| write_json(p, &summary))?;
        Ok(summary)
    }
}

fn write_json(path: &Path, v: &Value) -> Result<()> {
    let text = serde_json::to_string_pretty(v).map_err(|e| Error::invalid(format!("cannot serialize: {e}")))?;
    std::fs::write(path, text + "\n").map_err(|e| io_err(path, e))
}

impl SlamSink for SlamOutput<'_> {
    fn on_step(&mut self, step: &SlamLogStep<'_>) -> Result<()> {
        let p = TrajectoryPoint { t: step.t, pose: step.pose, cov: Some(step.cov) };
        let one = Trajectory { points: vec![p] };
        write_trajectory_to(&mut self.jsonl, &one, TrajectoryFormat::JsonLines)
            .and_then(|_| write_trajectory_to(&mut self.tum, &one, TrajectoryFormat::Tum))
            .and_then(|_| self.jsonl.flush())
            .and_then(|_| self.tum.flush())
            .map_err(|e| io_err(&self.dir, e))?;
        self.points.push(p);
        for s in &self.records[step.records.clone()] {
            let Record::Scan(scan) = &s.record else { continue };
            for q in scan.points_in_world(&step.pose, None).points {
                let cell = ((q.point.x / LASER_CELL).floor() as i64, (q.point.y / LASER_CELL).floor() as i64);
                if self.laser.len() < MAX_LASER_POINTS && self.cells.insert(cell) {
                    self.laser.push(q.point);
                }
            }
        }
        if self.last_rewrite.elapsed() >= REWRITE_EVERY {
            self.last_rewrite = Instant::now();
            self.write_map_files(step.state, None)?;
            let partial = json!({"command": "slam", "complete": false, "t": step.t, "steps": self.points.len(), "landmarks": step.state.landmarks.len()});
            replace(&self.dir.join("summary.json"), |p| write_json(p, &partial))?;
        }
        Ok(())
    }
}

/// The run's part of `summary.json`: counts, association, errors against truth, timings.
pub fn summary_json(run: &SlamLogRun, map: &LandmarkMap) -> Value {
    let c = &run.counts;
    let mut s = json!({
        "complete": true,
        "poses": run.trajectory.len(),
        "slam_steps": c.updates,
        "landmarks": {
            "total": map.len(),
            "points": map.of_kind(LandmarkKind::Point).count(),
            "lines": map.of_kind(LandmarkKind::Line).count(),
            "tentative_not_in_map": run.run.state.landmarks.len() - map.len(),
            "created": c.landmarks_created,
            "removed": c.landmarks_removed,
        },
        "observations": {
            "points": c.point_observations, "lines": c.line_observations, "corners": c.corner_observations,
            "paired": c.paired_observations, "dropped": c.dropped_observations, "invalid": c.invalid_observations,
        },
        "scans": c.scans,
        "scans_without_features": c.scans_without_features,
        "failed_updates": c.failed_updates,
        "timing_s": {
            "front_end": run.timings.front_end, "slam": run.timings.slam, "writing": run.timings.sink,
            "run": run.timings.total, "per_slam_step_us": 1e6 * run.timings.slam / c.updates.max(1) as f64,
        },
        "warnings": run.warnings,
    });
    if let Some(a) = &run.association {
        s["association_vs_true_ids"] = json!({
            "correct": a.correct, "wrong": a.wrong, "missed": a.missed, "duplicates": a.duplicates,
            "true_landmarks_mapped": a.true_landmarks_mapped, "precision": a.precision(), "recall": a.recall(),
        });
    }
    if let Some(ate) = run.ate_rmse() {
        s["ate_rmse"] = json!(ate);
        s["dead_reckoning_ate_rmse"] = json!(run.dead_reckoning_ate_rmse());
        s["truth_poses"] = json!(run.truth_errors.len());
        if let Ok(Some(nees)) = nees_summary(run) {
            s["nees"] = consistency_json(&nees);
        }
    }
    s
}

/// The NEES of the run's poses against truth at 95 %, on the supported subspace of each
/// covariance (`None` without a pose with truth).
///
/// # Errors
/// Only for an invalid band probability, which this call does not pass.
pub fn nees_summary(run: &SlamLogRun) -> Result<Option<ConsistencySummary>> {
    let samples: Vec<(f64, usize)> = run.truth_errors.iter().filter_map(|e| e.nees.map(|v| (v, e.nees_dof))).collect();
    let rank_deficient = run.truth_errors.iter().filter(|e| e.nees.is_some() && e.nees_dof < 3).count();
    summarize(&samples, rank_deficient, run.truth_errors.len() - samples.len(), 0.95)
}
