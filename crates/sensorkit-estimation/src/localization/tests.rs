//! Localizer behaviour on small hand-made logs: association, gating, bad input, motion sources.

use super::*;
use nalgebra::{Matrix2, Matrix3, Vector2};
use sensorkit_core::geometry::Pose2;
use sensorkit_core::log::{LandmarkObservation, OdometryNoise, RangeObservation, Record, RobotParams, Stamped};
use sensorkit_core::map::{Landmark, LandmarkKind, LandmarkMap};

fn map() -> LandmarkMap {
    LandmarkMap::new(vec![
        Landmark::from_mean(1, LandmarkKind::Point, Vector2::new(5.0, 0.0), Matrix2::zeros()),
        Landmark::from_mean(2, LandmarkKind::Point, Vector2::new(0.0, 5.0), Matrix2::zeros()),
        Landmark::from_mean(3, LandmarkKind::Beacon, Vector2::new(-5.0, 0.0), Matrix2::zeros()),
        Landmark::from_mean(4, LandmarkKind::Line, Vector2::new(10.0, 0.0), Matrix2::zeros()),
    ])
    .unwrap()
}

fn start() -> Stamped {
    Stamped::new(0.0, Record::Start { pose: Pose2::identity(), cov: Some(Matrix3::identity() * 0.01) })
}

fn sighting(t: f64, range: f64, bearing: f64, id: Option<u64>) -> Stamped {
    Stamped::new(
        t,
        Record::Landmarks {
            observations: vec![LandmarkObservation { range, bearing, id }],
            range_sigma: Some(0.05),
            bearing_sigma: Some(0.01),
        },
    )
}

#[test]
fn nearest_neighbour_association_picks_the_right_landmark_and_rejects_far_ones() {
    let m = map();
    let mut loc = Localizer::new(
        m.clone(),
        LocalizationParams::default(),
        sensorkit_core::uncertainty::Gaussian::new(nalgebra::Vector3::zeros(), Matrix3::identity() * 0.01).unwrap(),
    )
    .unwrap();
    let noise = Matrix2::new(0.0025, 0.0, 0.0, 1e-4);
    let o = loc.observe_point(5.02, std::f64::consts::FRAC_PI_2 - 0.01, None, &noise).unwrap();
    assert!(matches!(o, ObservationOutcome::Applied { id: 2, .. }), "{o:?}");
    // Nothing is 2 m away straight behind.
    assert_eq!(loc.observe_point(2.0, std::f64::consts::PI, None, &noise).unwrap(), ObservationOutcome::Unassociated);
    // Known id of a beacon through the point interface: unknown kind, a no-op.
    assert_eq!(loc.observe_point(5.0, std::f64::consts::PI, Some(3), &noise).unwrap(), ObservationOutcome::Unknown);
    assert_eq!(loc.observe_range(99, 3.0, 0.01).unwrap(), ObservationOutcome::Unknown);
    // A wall line x = 10 seen at ρ = 10, α = 0.
    let o = loc
        .observe_line(4, &sensorkit_core::geometry::Line2::new(10.0, 0.0), &Matrix2::new(1e-4, 0.0, 0.0, 1e-4))
        .unwrap();
    assert!(matches!(o, ObservationOutcome::Applied { id: 4, .. }), "{o:?}");
    // A gross outlier of a known landmark is rejected and leaves the state as it was.
    let before = loc.state;
    assert!(matches!(
        loc.observe_point(9.0, 0.0, Some(1), &noise).unwrap(),
        ObservationOutcome::Rejected { id: 1, .. }
    ));
    assert_eq!(loc.state, before);
    assert_eq!((loc.stats.applied, loc.stats.rejected, loc.stats.unknown, loc.stats.unassociated), (2, 1, 2, 1));
}

#[test]
fn unknown_landmarks_zero_time_steps_and_zero_noise_are_documented_no_ops() {
    let log = vec![
        start(),
        Stamped::new(0.0, Record::Control { speed: 1.0, steering: None, omega: Some(0.0) }),
        // dt = 0 after the control: no motion yet.
        sighting(0.0, 5.0, 0.0, Some(77)),
        Stamped::new(1.0, Record::Odometry { delta: Pose2::new(0.0, 0.0, 0.0), cov: Some(Matrix3::zeros()) }),
        Stamped::new(
            1.0,
            Record::Ranges { observations: vec![RangeObservation { range: 6.0, id: 3 }], range_sigma: Some(0.1) },
        ),
    ];
    // Motion comes from one source, as in dead reckoning: the controls here, so the odometry
    // record is skipped and counted.
    let motion = sensorkit_sensors::odometry::DeadReckoningParams {
        source: Some(sensorkit_sensors::odometry::OdometrySource::Control),
        ..Default::default()
    };
    let out = localize(&log, &map(), &LocalizationParams { motion, ..Default::default() }).unwrap();
    assert_eq!(out.stats.unknown, 1);
    assert_eq!(out.stats.applied, 1);
    assert_eq!(out.skipped_records, 1);
    // 1 s at 1 m/s by the control.
    let last = out.trajectory.points.last().unwrap();
    assert!((last.pose.x - 1.0).abs() < 0.05, "{last:?}");
    assert!(out.trajectory.points.iter().all(|p| p.pose.is_finite() && p.cov.unwrap().iter().all(|v| v.is_finite())));
}

#[test]
fn bad_inputs_are_typed_errors() {
    let m = map();
    let run = |extra: Stamped| localize(&[start(), extra], &m, &LocalizationParams::default());
    assert!(run(sighting(1.0, f64::NAN, 0.0, Some(1))).is_err());
    let zero_sigma = Stamped::new(
        1.0,
        Record::Ranges { observations: vec![RangeObservation { range: 5.0, id: 3 }], range_sigma: Some(0.0) },
    );
    assert!(run(zero_sigma).is_err());
    let nan_cov = Stamped::new(
        1.0,
        Record::Odometry { delta: Pose2::new(1.0, 0.0, 0.0), cov: Some(Matrix3::identity() * f64::NAN) },
    );
    assert!(run(nan_cov).is_err());
    let inf_delta = Stamped::new(1.0, Record::Odometry { delta: Pose2::new(f64::INFINITY, 0.0, 0.0), cov: None });
    assert!(run(inf_delta).is_err());
    let steer = Stamped::new(1.0, Record::Control { speed: 1.0, steering: Some(0.1), omega: None });
    assert!(localize(&[start(), steer, sighting(2.0, 5.0, 0.0, Some(1))], &m, &LocalizationParams::default()).is_err());
    assert!(Localizer::new(
        m.clone(),
        LocalizationParams { range_sigma: -1.0, ..Default::default() },
        sensorkit_core::uncertainty::Gaussian::new(nalgebra::Vector3::zeros(), Matrix3::zeros()).unwrap()
    )
    .is_err());
    // Time going back is held at the latest time: no negative step.
    let back = vec![start(), sighting(2.0, 5.0, 0.0, Some(1)), sighting(1.0, 5.0, 0.0, Some(1))];
    let out = localize(&back, &m, &LocalizationParams::default()).unwrap();
    assert!(out.trajectory.points.windows(2).all(|w| w[1].t >= w[0].t));
}

#[test]
fn encoders_are_preferred_to_odometry_and_go_through_the_wheel_model() {
    let robot = RobotParams {
        wheel_diameter: 0.2,
        encoder_resolution: 1000.0,
        gear_ratio: 1.0,
        wheelbase: 0.5,
        odometry_noise: Some(OdometryNoise { k_left: 1e-4, k_right: 1e-4 }),
        encoder_bits: None,
    };
    let per_tick = std::f64::consts::PI * 0.2 / 1000.0;
    let ticks = (1.0 / per_tick).round() as i64;
    let log = vec![
        start(),
        Stamped::new(0.0, Record::Robot(robot)),
        Stamped::new(0.0, Record::Encoders { left: 0, right: 0 }),
        Stamped::new(1.0, Record::Encoders { left: ticks, right: ticks }),
        // Disagrees with the encoders; ignored because encoders are present.
        Stamped::new(1.0, Record::Odometry { delta: Pose2::new(5.0, 0.0, 0.0), cov: None }),
    ];
    let out = localize(&log, &map(), &LocalizationParams::default()).unwrap();
    let last = out.trajectory.points.last().unwrap();
    assert!((last.pose.x - ticks as f64 * per_tick).abs() < 1e-12, "{last:?}");
    assert_eq!(out.stats.predictions, 1);
    let motion = sensorkit_sensors::odometry::DeadReckoningParams {
        source: Some(sensorkit_sensors::odometry::OdometrySource::Odometry),
        ..Default::default()
    };
    let odo = LocalizationParams { motion, ..Default::default() };
    let out = localize(&log, &map(), &odo).unwrap();
    assert!((out.trajectory.points.last().unwrap().pose.x - 5.0).abs() < 1e-12);
}

#[test]
fn a_control_step_is_recorded_after_the_pose_of_the_previous_step() {
    // Start at 0, drive at 1 m/s straight from t = 0; truth x = 0, 1, 2 at t = 0, 1, 2.
    let truth = |t: f64| Stamped::new(t, Record::Truth { pose: Pose2::new(t, 0.0, 0.0) });
    let log = vec![
        start(),
        Stamped::new(0.0, Record::Control { speed: 1.0, steering: None, omega: Some(0.0) }),
        truth(0.0),
        truth(1.0),
        truth(2.0),
    ];
    let out = localize(&log, &map(), &LocalizationParams::default()).unwrap();
    let xs: Vec<(f64, f64)> = out.trajectory.points.iter().map(|p| (p.t, p.pose.x)).collect();
    assert_eq!(xs.len(), 3);
    for (k, (t, x)) in xs.iter().enumerate() {
        assert_eq!(*t, k as f64);
        // Straight-line velocity integration is exact up to rounding.
        assert!((x - k as f64).abs() < 1e-12, "{xs:?}");
    }
    assert!(out.ate_rmse().unwrap() < 1e-12, "{:?}", out.ate_rmse());
}
