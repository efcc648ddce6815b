//! Bad input: no panics, a clear error or an empty result.

use super::*;
use nalgebra::Matrix3;
use sensorkit_core::geometry::Pose2;
use sensorkit_core::log::{Record, SonarReading, Stamped};
use sensorkit_sensors::odometry::DeadReckoningParams;

fn position(readings: Vec<SonarReading>) -> SonarPosition {
    SonarPosition {
        t: 0.0,
        world_from_robot: Pose2::identity(),
        cov: Matrix3::zeros(),
        beam_width: 0.4,
        range_min: 0.1,
        range_max: 5.0,
        range_sigma: 0.01,
        readings,
    }
}

fn ring(ranges: &[f64]) -> Vec<SonarReading> {
    let mounts = SonarRing::uniform(ranges.len(), 0.2).robot_from_sonar;
    mounts.iter().zip(ranges).map(|(m, &r)| SonarReading { sensor_pose: *m, range: r }).collect()
}

#[test]
fn zero_max_nan_and_negative_ranges_vote_nothing() {
    let p = position(ring(&[0.0, 5.0, f64::NAN, -1.0, 7.0, f64::INFINITY, 0.05, f64::NEG_INFINITY]));
    let w = vote_window(&[p.clone(), p], &SonarVotingParams::default()).unwrap();
    assert_eq!((w.returns, w.points.len(), w.lines.len()), (0, 0, 0));
    assert!(w.point_votes.is_none());
}

#[test]
fn an_empty_window_gives_no_features_and_an_empty_ring_is_an_error() {
    let w = vote_window(&[], &SonarVotingParams::default()).unwrap();
    assert!(w.points.is_empty() && w.lines.is_empty());
    let err = vote_window(&[position(vec![])], &SonarVotingParams::default()).unwrap_err().to_string();
    assert!(err.contains("no sensors"), "{err}");
}

#[test]
fn beam_widths_of_zero_or_above_180_degrees_and_nan_poses_are_errors() {
    for beta in [0.0, 3.2, f64::NAN] {
        let mut p = position(ring(&[1.0, 2.0]));
        p.beam_width = beta;
        let err = vote_window(&[p], &SonarVotingParams::default()).unwrap_err().to_string();
        assert!(err.contains("beam width"), "{err}");
    }
    let mut p = position(ring(&[1.0, 2.0]));
    p.world_from_robot.x = f64::NAN;
    assert!(vote_window(&[p], &SonarVotingParams::default()).is_err());
    let mut p = position(ring(&[1.0, 2.0]));
    p.cov[(0, 0)] = f64::INFINITY;
    assert!(vote_window(&[p], &SonarVotingParams::default()).is_err());
}

#[test]
fn duplicate_sensor_poses_are_an_error_naming_the_sensors() {
    let mut readings = ring(&[1.0, 2.0, 3.0]);
    readings[2].sensor_pose = readings[0].sensor_pose;
    let err = vote_window(&[position(readings)], &SonarVotingParams::default()).unwrap_err().to_string();
    assert!(err.contains("0 and 2"), "{err}");
}

#[test]
fn a_window_larger_than_the_log_or_of_zero_is_an_error() {
    let p = position(ring(&[1.0, 2.0]));
    let ps = vec![p.clone(), p];
    let err = vote_windows(&ps, Some(3), &SonarVotingParams::default()).unwrap_err().to_string();
    assert!(err.contains("3 positions") && err.contains("2 sonar records"), "{err}");
    assert!(vote_windows(&ps, Some(0), &SonarVotingParams::default()).is_err());
    assert_eq!(vote_windows(&ps, Some(2), &SonarVotingParams::default()).unwrap().len(), 1);
    assert_eq!(vote_windows(&[], None, &SonarVotingParams::default()).unwrap().len(), 1);
}

#[test]
fn bad_voting_parameters_and_huge_grids_are_errors() {
    let ps = vec![position(ring(&[1.0, 2.0]))];
    for bad in [
        SonarVotingParams { arc_step: 0.0, ..Default::default() },
        SonarVotingParams { point_cell: f64::NAN, ..Default::default() },
        SonarVotingParams { alpha_bins: 0, ..Default::default() },
        SonarVotingParams { point_cell: 1e-5, ..Default::default() },
    ] {
        assert!(vote_window(&ps, &bad).is_err(), "{bad:?}");
    }
}

#[test]
fn a_log_without_odometry_places_every_record_at_the_start_pose() {
    let rec = |t: f64| {
        Stamped::new(
            t,
            Record::Sonar {
                beam_width: 0.4,
                range_max: 5.0,
                readings: ring(&[1.0]),
                range_min: None,
                range_sigma: None,
            },
        )
    };
    let log = sonar_log(&[rec(0.0), rec(1.0)], &DeadReckoningParams::default()).unwrap();
    assert!(!log.has_odometry && log.positions.len() == 2 && !log.warnings.is_empty());
    assert_eq!(log.positions[1].world_from_robot, Pose2::identity());
    assert!((log.positions[0].range_min - 0.15).abs() < 1e-12);
}

#[test]
fn sonar_records_round_trip_through_json_with_null_for_no_echo() {
    use sensorkit::io::jsonl::{parse_line, record_to_json};
    use std::path::Path;
    let s = Stamped::new(
        1.5,
        Record::Sonar {
            beam_width: 0.44,
            range_max: 5.0,
            readings: ring(&[1.25, f64::NAN]),
            range_min: Some(0.15),
            range_sigma: Some(0.02),
        },
    );
    let text = record_to_json(&s);
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert!(v["readings"][1]["range"].is_null() && v["range_sigma"] == 0.02);
    let back = parse_line(&text, Path::new("log.jsonl"), 1).unwrap().unwrap().record;
    let Record::Sonar { readings, range_min, range_sigma, .. } = back else { panic!("{back:?}") };
    assert_eq!((readings[0].range, range_min, range_sigma), (1.25, Some(0.15), Some(0.02)));
    assert!(readings[1].range.is_nan());
    // Without the optional fields.
    let text =
        r#"{"t":0,"type":"sonar","beam_width":0.4,"range_max":5,"readings":[{"sensor_pose":[0,0,0],"range":null}]}"#;
    let Some(Record::Sonar { range_min: None, range_sigma: None, readings, .. }) =
        parse_line(text, Path::new("log.jsonl"), 1).unwrap().map(|s| s.record)
    else {
        panic!()
    };
    assert!(readings[0].range.is_nan());
}
