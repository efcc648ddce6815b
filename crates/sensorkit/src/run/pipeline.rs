//! [`main_job`]: SLAM streamed to the output folder, then sonar, camera, summary and report.

use super::association::association_part;
use super::camera::camera_part;
use super::figures::{banana, laser_points, scan_figure, truth_is_the_odometry};
use super::output::{nees_summary, SlamOutput};
use super::sonar::sonar_part;
use super::RUN_SONAR_RING;
use crate::filters::consistency_summary::{summarize, ConsistencySummary, Verdict};
use crate::io::output::consistency_json;
use crate::io::trajectory::{write_trajectory, TrajectoryFormat};
use crate::log::Stamped;
use crate::map::LandmarkMap;
use crate::report::{run_report, HtmlReport, RunFigures};
use crate::sim::World;
use crate::slam::{slam_log_streaming, SlamLogParams, SlamLogRun, SlamLogStep, SlamSink};
use crate::trajectory::truth_trajectory;
use crate::Result;
use serde_json::{json, Value};
use std::path::Path;
use std::time::Instant;

/// What the main job runs on.
#[derive(Debug, Clone, Copy)]
pub struct MainJobInput<'a> {
    /// Where the log came from, for the report ("the simulated office scenario, seed 1").
    pub source: &'a str,
    /// The log.
    pub records: &'a [Stamped],
    /// The simulated world, if the log was simulated (sonar scoring and the camera need it).
    pub world: Option<&'a World>,
    /// Seed of the run's own sampling (the banana).
    pub seed: u64,
}

/// The main job's results; the output folder holds the SLAM files and `odometry.*`/`truth.tum`.
#[derive(Debug)]
pub struct MainJob {
    /// `summary.json` (without `stages`, which the caller completes and writes).
    pub summary: Value,
    /// The report, to be written as `report.html`.
    pub report: HtmlReport,
    /// The SLAM run.
    pub run: SlamLogRun,
    /// The final map.
    pub map: LandmarkMap,
    /// Seconds per stage, the caller's first stages included.
    pub stages: Vec<(String, f64)>,
    /// What a user must hear on stderr: the missing ATE's reason, estimator bands left.
    pub warnings: Vec<String>,
}

/// The output folder's sink plus the NIS of every update and the caller's callback.
struct Sink<'a, 'b> {
    out: SlamOutput<'a>,
    nis: Vec<(f64, f64, usize)>,
    on_step: &'b mut dyn FnMut(&SlamLogStep<'_>) -> Result<()>,
}

impl SlamSink for Sink<'_, '_> {
    fn on_step(&mut self, step: &SlamLogStep<'_>) -> Result<()> {
        (self.on_step)(step)?;
        self.out.on_step(step)?;
        if let Some(r) = step.report.filter(|r| r.dof > 0) {
            self.nis.push((step.t, r.nis, r.dof));
        }
        Ok(())
    }
}

/// The warning for a NEES or NIS summary outside its band (`what` = "NEES" or "NIS"), or `None`.
pub fn consistency_warning(what: &str, s: &ConsistencySummary) -> Option<String> {
    let meaning = match s.verdict {
        Verdict::Inside => return None,
        Verdict::Above => "the errors are larger than the estimator's covariance claims (over-confident)",
        Verdict::Below => "the errors are smaller than the estimator's covariance claims (pessimistic)",
    };
    Some(format!(
        "{what} outside its 95 % band: mean {:.2} against [{:.2}, {:.2}] for a consistent estimator (median {:.2}, \
         {:.0} % of samples inside their own band): {meaning}. The band assumes independent samples; a \
         run's samples are correlated in time, so take this as a reason to look.",
        s.mean,
        s.mean_band.0,
        s.mean_band.1,
        s.median,
        100.0 * s.fraction_inside
    ))
}

/// Runs the main job on `input`, writing the SLAM output folder `out` as it goes; `on_step` is
/// called at every SLAM step (for progress; an error from it stops the run). `stages` holds the
/// caller's stages so far (reading or simulating).
///
/// # Errors
/// The errors of SLAM (and of `on_step`), and `Io` when a file cannot be written.
pub fn main_job(
    input: &MainJobInput<'_>,
    out: &Path,
    mut stages: Vec<(String, f64)>,
    on_step: &mut dyn FnMut(&SlamLogStep<'_>) -> Result<()>,
) -> Result<MainJob> {
    let records = input.records;
    let mut sink = Sink { out: SlamOutput::create(out, records)?, nis: Vec::new(), on_step };
    let run = slam_log_streaming(records, &SlamLogParams::default(), &mut sink)?;
    let Sink { out: output, nis, .. } = sink;
    stages.push(("feature extraction and motion".into(), run.timings.front_end));
    stages.push(("EKF-SLAM".into(), run.timings.slam));
    stages.push(("writing as the run goes".into(), run.timings.sink));

    let t = Instant::now();
    let dr = &run.dead_reckoning;
    write_trajectory(&out.join("odometry.jsonl"), dr, TrajectoryFormat::JsonLines)?;
    write_trajectory(&out.join("odometry.tum"), dr, TrajectoryFormat::Tum)?;
    let truth = truth_trajectory(records);
    let own_truth = truth_is_the_odometry(run.dead_reckoning_ate_rmse(), 1e-3);
    let independent = (!truth.is_empty() && !own_truth).then_some(&truth);
    if let Some(tr) = independent {
        write_trajectory(&out.join("truth.tum"), tr, TrajectoryFormat::Tum)?;
    }
    let map = run.run.state.landmark_map(false)?;
    let mut summary = json!({"command": "run", "source": input.source, "records": records.len()});
    let c = &run.counts;
    let scans = c.scans.max(1) as f64;
    summary["features_per_scan"] =
        json!({"lines": c.line_observations as f64 / scans, "corners": c.corner_observations as f64 / scans});
    let association = association_part(&run, input.world, independent)?;
    if let Some(a) = &association {
        summary["association"] = a.summary();
    }
    let mut summary = output.finish(&run, summary)?;
    let ate = run.ate_rmse().zip(run.dead_reckoning_ate_rmse()).filter(|_| independent.is_some());
    let ate_note = ate_note(truth.len(), own_truth, ate.is_some());
    let mut warnings: Vec<String> = association.iter().filter_map(|a| a.warning()).collect();
    if let Some(note) = &ate_note {
        summary["ate_rmse"] = Value::Null;
        summary["dead_reckoning_ate_rmse"] = Value::Null;
        summary["ate_note"] = json!(note);
        if let Some(o) = summary.as_object_mut() {
            o.remove("nees");
            o.remove("truth_poses");
        }
        warnings.push(note.clone());
    }
    let nees_s = if ate.is_some() { nees_summary(&run)? } else { None };
    let nis_s = summarize(&nis.iter().map(|n| (n.1, n.2)).collect::<Vec<_>>(), 0, 0, 0.95)?;
    if let Some(s) = &nis_s {
        summary["nis"] = consistency_json(s);
    }
    let flags: Vec<String> = [("NEES", &nees_s), ("NIS", &nis_s)]
        .iter()
        .filter_map(|(what, s)| s.as_ref().and_then(|s| consistency_warning(what, s)))
        .collect();
    summary["consistency_flagged"] = json!(flags);
    warnings.extend(flags.iter().cloned());
    let nees: Vec<(f64, f64)> =
        if ate.is_some() { run.truth_errors.iter().filter_map(|e| Some((e.t, e.nees?))).collect() } else { vec![] };
    stages.push(("trajectories and map files".into(), t.elapsed().as_secs_f64()));

    let t = Instant::now();
    let sonar = sonar_part(records, input.world, independent, Some(&run.trajectory), RUN_SONAR_RING)?;
    if let Some(s) = &sonar {
        summary["sonar"] = s.summary();
        stages.push(("sonar voting and scoring".into(), t.elapsed().as_secs_f64()));
    }
    let t = Instant::now();
    let camera = match (input.world, independent) {
        (Some(w), Some(tr)) => camera_part(w, tr)?,
        _ => None,
    };
    if let Some(c) = &camera {
        summary["camera"] = c.summary();
        stages.push(("camera rendering and vertical edges".into(), t.elapsed().as_secs_f64()));
    }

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
    for (what, s) in [("NEES", &nees_s), ("NIS", &nis_s)] {
        if let Some(s) = s {
            let row = format!(
                "{:.2} (median {:.2}; band of the mean {:.2}–{:.2}: {})",
                s.mean,
                s.median,
                s.mean_band.0,
                s.mean_band.1,
                s.verdict.name()
            );
            figures.push((format!("{what} mean"), row));
        }
    }
    figures.extend(association.iter().flat_map(|a| a.rows()));
    figures.extend(sonar.iter().flat_map(|s| s.rows()));
    figures.extend(camera.iter().flat_map(|c| c.rows()));
    let laser = laser_points(records, &run.trajectory);
    let mut shown = flags.clone();
    shown.extend(run.warnings.iter().take(3).cloned());
    let figures_in = RunFigures {
        source: input.source.to_string(),
        world: input.world,
        truth: independent,
        truth_note: ate_note.filter(|_| !truth.is_empty()),
        dead_reckoning: Some(dr),
        estimate: Some((&run.trajectory, "EKF-SLAM".to_string())),
        map: Some(&map),
        laser_points: &laser,
        scan: scan_figure(records),
        nees,
        nis,
        banana: banana(records, 20.0, input.seed),
        sonar: sonar.and_then(|s| s.figure),
        camera: camera.and_then(|c| c.figure),
        stages: stages.clone(),
        figures,
        ate,
        warnings: shown,
    };
    let report = run_report(&figures_in);
    stages.push(("report".into(), t.elapsed().as_secs_f64()));
    Ok(MainJob { summary, report, run, map, stages, warnings })
}

/// Why there is no ATE, or `None` when there is one.
fn ate_note(truth_records: usize, own_truth: bool, have_ate: bool) -> Option<String> {
    if have_ate {
        None
    } else if truth_records == 0 {
        Some("no ATE: the log has no truth records (independent ground truth)".into())
    } else if own_truth {
        Some(
            "no ATE: the log's reference poses are its own odometry (a corrected log: dead reckoning matches them \
             to under 1 mm), so they are not independent ground truth"
                .into(),
        )
    } else {
        Some(format!(
            "no ATE: none of the log's {truth_records} truth records has the time of an estimated pose \
             (matched within 1 µs); are the time stamps shuffled or resampled?"
        ))
    }
}
