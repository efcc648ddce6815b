//! EKF-SLAM with laser lines and corners on real indoor logs: the Intel lab (MRPT's conversion
//! of the raw odometry and 180-beam scans) and Malaga's telecom faculty (one loop, 361 beams).
//!
//! The Intel run is scored against the corrected poses of the same building
//! (`carmen-radish-corrected/intel-corrected.log.gz`): 174 of its 910 scans are the same scans
//! as the MRPT log's (mean range difference < 1 cm, `tests/data/intel_corrected_matched.txt`
//! from `scripts/intel_corrected_match.py`), so their poses give an ATE after an SE(2)
//! alignment (Umeyama, no scale), for SLAM and for dead reckoning from the same odometry. The
//! map's sharpness is measured on both logs as the number of 5 cm cells that the scans' points
//! occupy when placed with a trajectory: a blurred or doubled wall occupies more cells.

use sensorkit::eval::{ate, AteParams};
use sensorkit::geometry::Pose2;
use sensorkit::io::{read_any_log, ReadOptions};
use sensorkit::log::{Record, Stamped};
use sensorkit::slam::{slam_log, SlamFeatures, SlamLogParams, SlamLogRun};
use sensorkit::trajectory::{Trajectory, TrajectoryPoint};
use std::collections::HashSet;

fn log(dataset: &str, file: &str) -> Option<Vec<Stamped>> {
    let dir = sensorkit::testdata::dataset(dataset)?;
    Some(read_any_log(&dir.join(file), &ReadOptions::default()).unwrap().records)
}

fn run(records: &[Stamped]) -> SlamLogRun {
    let p = SlamLogParams { features: SlamFeatures::Lines, ..Default::default() };
    let out = slam_log(records, &p).unwrap();
    println!(
        "{} steps, {} landmarks ({} in the map), {:?}, {:.2} s",
        out.trajectory.len(),
        out.run.state.landmarks.len(),
        out.run.state.landmark_map(false).unwrap().len(),
        out.counts,
        out.timings.total
    );
    out
}

/// Distinct 5 cm cells occupied by the scans' valid points placed with `trajectory`.
fn occupied_cells(records: &[Stamped], trajectory: &Trajectory) -> usize {
    let mut cells = HashSet::new();
    for s in records {
        let Record::Scan(scan) = &s.record else { continue };
        let Some(k) = trajectory.nearest_index(s.t, 1e-6) else { continue };
        for p in scan.points_in_world(&trajectory.points[k].pose, None).points {
            cells.insert(((p.point.x / 0.05).floor() as i64, (p.point.y / 0.05).floor() as i64));
        }
    }
    cells.len()
}

/// The corrected poses of the matched Intel scans, at the times of those scans in `records`.
fn intel_reference(records: &[Stamped]) -> Trajectory {
    let scan_times: Vec<f64> = records.iter().filter(|s| matches!(s.record, Record::Scan(_))).map(|s| s.t).collect();
    let points = include_str!("data/intel_corrected_matched.txt")
        .lines()
        .filter(|l| !l.starts_with('#'))
        .map(|l| {
            let f: Vec<f64> = l.split_whitespace().map(|v| v.parse().unwrap()).collect();
            TrajectoryPoint { t: scan_times[f[0] as usize], pose: Pose2::new(f[1], f[2], f[3]), cov: None }
        })
        .collect();
    Trajectory::new(points).unwrap()
}

#[test]
fn intel_lab_lines_beat_dead_reckoning_against_the_corrected_poses() {
    let Some(records) = log("intel-lab-mrpt", "intel_odom_scans.txt.gz") else { return };
    let out = run(&records);
    let reference = intel_reference(&records);
    let params = AteParams { max_dt: 1e-6, align: true };
    let slam = ate(&reference, &out.trajectory, &params).unwrap();
    let dr = ate(&reference, &out.dead_reckoning, &params).unwrap();
    let (cs, cd) = (occupied_cells(&records, &out.trajectory), occupied_cells(&records, &out.dead_reckoning));
    println!(
        "Intel: ATE (SE(2)-aligned, {} corrected poses) SLAM {:.3} m, dead reckoning {:.3} m; occupied 5 cm cells SLAM {cs}, dead reckoning {cd}",
        slam.matched, slam.translation.rmse, dr.translation.rmse
    );
    // Golden run (default parameters): SLAM 3.53 m, dead reckoning 23.7 m; 118 244 vs 154 917
    // cells (7.07 m and 119 425 cells before JCBB's ambiguity rejection). SLAM must stay well
    // below dead reckoning and near its golden value.
    assert_eq!(slam.matched, 174);
    assert!(slam.translation.rmse < 0.4 * dr.translation.rmse, "{} vs {}", slam.translation.rmse, dr.translation.rmse);
    assert!((slam.translation.rmse - 3.53).abs() < 1.5, "{}", slam.translation.rmse);
    assert!((cs as f64) < 0.85 * cd as f64, "{cs} vs {cd}");
}

#[test]
fn malaga_loop_lines_make_a_sharper_map_than_dead_reckoning() {
    let Some(records) = log("malaga-2006-mrpt", "telecom_faculty_one_loop.txt.gz") else { return };
    let out = run(&records);
    let (cs, cd) = (occupied_cells(&records, &out.trajectory), occupied_cells(&records, &out.dead_reckoning));
    let gap = |t: &Trajectory| {
        let (a, b) = (t.points[0].pose, t.points[t.len() - 1].pose);
        (b.translation() - a.translation()).norm()
    };
    println!(
        "Malaga: occupied 5 cm cells SLAM {cs}, dead reckoning {cd}; end-to-start distance SLAM {:.2} m, dead reckoning {:.2} m",
        gap(&out.trajectory),
        gap(&out.dead_reckoning)
    );
    // Golden run: 22 953 vs 42 250 cells.
    assert!((cs as f64) < 0.65 * cd as f64, "{cs} vs {cd}");
}
