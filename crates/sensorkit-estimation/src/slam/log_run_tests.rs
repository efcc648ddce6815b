//! Tests of EKF-SLAM over logs: streaming, ids, and the bad input of the brief.

use super::log_params::{SlamFeatures, SlamLogParams, SlamLogStep};
use super::log_run::{slam_log, slam_log_streaming};
use super::step::Association;
use sensorkit_core::error::Error;
use sensorkit_core::geometry::Pose2;
use sensorkit_core::log::{LandmarkObservation, Record, Stamped};
use sensorkit_core::scan::LaserScan;

const TREES: [(f64, f64); 4] = [(6.0, 3.0), (9.0, -2.5), (14.0, 2.0), (18.0, -3.0)];

/// A robot driving along x in 0.5 m steps, seeing the trees within 8 m (exact readings), with
/// a truth record per step; `id_of` maps a tree's index to the id written in the log.
fn straight_log(steps: usize, id_of: impl Fn(usize) -> Option<u64>) -> Vec<Stamped> {
    let mut log = vec![
        Stamped::new(0.0, Record::Start { pose: Pose2::identity(), cov: None }),
        Stamped::new(0.0, Record::Truth { pose: Pose2::identity() }),
    ];
    for k in 1..=steps {
        let t = k as f64;
        let x = 0.5 * t;
        log.push(Stamped::new(t, Record::Odometry { delta: Pose2::new(0.5, 0.0, 0.0), cov: None }));
        let observations = TREES
            .iter()
            .enumerate()
            .filter(|(_, (tx, ty))| (tx - x).hypot(*ty) < 8.0 && *tx > x)
            .map(|(j, (tx, ty))| LandmarkObservation {
                range: (tx - x).hypot(*ty),
                bearing: ty.atan2(tx - x),
                id: id_of(j),
            })
            .collect();
        log.push(Stamped::new(
            t,
            Record::Landmarks { observations, range_sigma: Some(0.05), bearing_sigma: Some(0.01) },
        ));
        log.push(Stamped::new(t, Record::Truth { pose: Pose2::new(x, 0.0, 0.0) }));
    }
    log
}

#[test]
fn the_sink_sees_every_time_step_in_order_and_the_run_maps_every_tree() {
    let log = straight_log(30, |j| Some(j as u64));
    let mut seen: Vec<(f64, bool, usize)> = Vec::new();
    let out = slam_log_streaming(&log, &SlamLogParams::default(), &mut |s: &SlamLogStep<'_>| {
        seen.push((s.t, s.report.is_some(), s.state.landmarks.len()));
        Ok(())
    })
    .unwrap();
    assert_eq!(seen.len(), 31);
    assert_eq!(out.trajectory.len(), 31);
    assert!(seen.windows(2).all(|w| w[1].0 > w[0].0));
    assert!(!seen[0].1 && seen[1].1, "step 0 has no observations, step 1 has");
    assert_eq!(out.run.state.landmarks.len(), 4);
    let map = out.run.state.landmark_map(false).unwrap();
    assert_eq!(map.len(), 4);
    for (tx, ty) in TREES {
        assert!(map.landmarks().iter().any(|l| (l.mean() - nalgebra::Vector2::new(tx, ty)).norm() < 0.05));
    }
    let a = out.association.unwrap();
    assert_eq!((a.wrong, a.missed, a.duplicates, a.true_landmarks_mapped), (0, 0, 0, 4));
    assert!(out.ate_rmse().unwrap() < 0.02, "{:?}", out.ate_rmse());
    assert!(out.dead_reckoning_ate_rmse().unwrap() < 1e-9);
    assert_eq!(out.inputs.len(), out.run.reports.len());
    // A sink error stops the run and comes back.
    let stop = slam_log_streaming(&log, &SlamLogParams::default(), &mut |s: &SlamLogStep<'_>| {
        if s.t >= 3.0 {
            Err(Error::invalid("disk full"))
        } else {
            Ok(())
        }
    });
    assert!(matches!(stop, Err(Error::InvalidInput { what }) if what.contains("disk full")));
}

#[test]
fn nn_and_jcbb_never_read_the_observation_ids() {
    let a = straight_log(30, |j| Some(j as u64));
    let b = straight_log(30, |j| Some(1000 - 7 * j as u64));
    let c = straight_log(30, |_| None);
    for assoc in [Association::Jcbb, Association::NearestNeighbour] {
        let mut p = SlamLogParams::default();
        p.slam.association = assoc;
        let (ra, rb, rc) = (slam_log(&a, &p).unwrap(), slam_log(&b, &p).unwrap(), slam_log(&c, &p).unwrap());
        assert_eq!(ra.trajectory, rb.trajectory);
        assert_eq!(ra.trajectory, rc.trajectory);
        assert_eq!(ra.run.state, rb.run.state);
        assert!(ra.inputs.iter().flat_map(|i| &i.observations).all(|o| o.id.is_none()));
        assert!(rc.association.is_some(), "clutter-only truth is still scored");
    }
    // Known association reads them, and needs them.
    let mut p = SlamLogParams::default();
    p.slam.association = Association::Known;
    let rk = slam_log(&a, &p).unwrap();
    assert_eq!(rk.run.state.landmarks.iter().map(|l| l.id).collect::<Vec<_>>(), vec![0, 1, 2, 3]);
    assert!(slam_log(&c, &p).is_err());
}

#[test]
fn observations_before_odometry_nan_and_zero_ranges_and_featureless_scans_warn_and_go_on() {
    let mut log = straight_log(20, |j| Some(j as u64));
    // Observations at t = 0, before any odometry record.
    let early = LandmarkObservation { range: 6.7, bearing: 0.46, id: Some(0) };
    log.insert(
        2,
        Stamped::new(0.0, Record::Landmarks { observations: vec![early], range_sigma: None, bearing_sigma: None }),
    );
    // A NaN bearing, a zero range and a tree behind the robot at step 5.
    let bad = vec![
        LandmarkObservation { range: 3.0, bearing: f64::NAN, id: Some(9) },
        LandmarkObservation { range: 0.0, bearing: 0.2, id: Some(9) },
        LandmarkObservation { range: 2.0, bearing: std::f64::consts::PI, id: Some(11) },
    ];
    let at5 = log.iter().position(|s| s.t == 5.0).unwrap();
    log.insert(at5, Stamped::new(5.0, Record::Landmarks { observations: bad, range_sigma: None, bearing_sigma: None }));
    // A scan that sees nothing.
    let empty = LaserScan {
        angle_min: -1.5,
        angle_increment: 0.01,
        range_min: 0.1,
        range_max: 30.0,
        ranges: vec![f64::INFINITY; 300],
        sensor_pose: Pose2::identity(),
        range_sigma: None,
        bearing_sigma: None,
    };
    log.insert(at5, Stamped::new(5.0, Record::Scan(empty)));
    let out = slam_log(&log, &SlamLogParams::default()).unwrap();
    assert_eq!(out.counts.invalid_observations, 2);
    assert_eq!((out.counts.scans, out.counts.scans_without_features), (1, 1));
    let w = out.warnings.join("\n");
    assert!(w.contains("before the first motion record"), "{w}");
    assert!(w.contains("invalid"), "{w}");
    assert!(w.contains("no line or corner"), "{w}");
    // The tree behind the robot (at x = 2.5 − 2 = 0.5) is a landmark like any other.
    let behind = (0..out.run.state.landmarks.len())
        .map(|k| out.run.state.landmark_mean(k))
        .any(|m| (m[0] - 0.5).abs() < 0.1 && m[1].abs() < 0.1);
    assert!(behind);
    assert!(out.ate_rmse().unwrap() < 0.05);
}

#[test]
fn a_log_without_motion_warns_and_bad_times_and_motion_stop_with_the_record() {
    let mut log = straight_log(5, |j| Some(j as u64));
    log.retain(|s| !matches!(s.record, Record::Odometry { .. }));
    let out = slam_log(&log, &SlamLogParams::default()).unwrap();
    assert!(out.warnings[0].contains("no encoders, odometry or control"), "{:?}", out.warnings);
    assert_eq!(out.trajectory.len(), 6);

    let mut log = straight_log(5, |j| Some(j as u64));
    log[6].t = f64::NAN;
    let e = slam_log(&log, &SlamLogParams::default()).unwrap_err().to_string();
    assert!(e.contains("record 7"), "{e}");

    let mut log = straight_log(5, |j| Some(j as u64));
    let k = log.iter().position(|s| matches!(s.record, Record::Odometry { .. }) && s.t == 3.0).unwrap();
    log[k].record = Record::Odometry { delta: Pose2 { x: f64::NAN, y: 0.0, theta: 0.0 }, cov: None };
    let e = slam_log(&log, &SlamLogParams::default()).unwrap_err().to_string();
    assert!(e.contains(&format!("record {}", k + 1)), "{e}");
}

#[test]
fn known_association_warns_that_scans_are_not_used_and_lines_alone_need_scans() {
    let mut log = straight_log(5, |j| Some(j as u64));
    let scan = LaserScan {
        angle_min: -1.5,
        angle_increment: 0.01,
        range_min: 0.1,
        range_max: 30.0,
        ranges: (0..300).map(|i| 3.0 / (-1.5 + 0.01 * i as f64).cos().max(0.1)).collect(),
        sensor_pose: Pose2::identity(),
        range_sigma: None,
        bearing_sigma: None,
    };
    log.push(Stamped::new(6.0, Record::Scan(scan)));
    let mut p = SlamLogParams::default();
    p.slam.association = Association::Known;
    let out = slam_log(&log, &p).unwrap();
    assert!(out.warnings.iter().any(|w| w.contains("scans are not used")), "{:?}", out.warnings);
    assert_eq!(out.counts.line_observations, 0);
    let lines = SlamLogParams { features: SlamFeatures::Lines, ..Default::default() };
    let out = slam_log(&log, &lines).unwrap();
    assert_eq!(out.counts.point_observations, 0);
    assert!(out.counts.line_observations >= 1, "{:?}", out.counts);
}

#[test]
fn two_landmarks_at_one_place_make_one_landmark_and_a_blown_up_covariance_warns() {
    let mut log = straight_log(10, |j| Some(j as u64));
    for s in log.iter_mut() {
        if let Record::Landmarks { observations, .. } = &mut s.record {
            let copy = observations.clone();
            observations.extend(copy);
        }
    }
    let out = slam_log(&log, &SlamLogParams::default()).unwrap();
    assert_eq!(out.run.state.landmarks.len(), 2, "{:?}", out.run.state.landmarks);
    assert!(out.counts.dropped_observations > 0);
    // Odometry whose covariance is 10¹² m²: the position σ passes the blow-up threshold.
    let mut log = straight_log(10, |j| Some(j as u64));
    for s in log.iter_mut() {
        if let Record::Odometry { cov, .. } = &mut s.record {
            *cov = Some(nalgebra::Matrix3::identity() * 1e12);
        }
    }
    let out = slam_log(&log, &SlamLogParams::default()).unwrap();
    assert!(out.warnings.iter().any(|w| w.contains("blown up")), "{:?}", out.warnings);
    assert_eq!(out.trajectory.len(), 11);
}
