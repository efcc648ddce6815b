//! With no observations, localization is dead reckoning: `localize` and `dead_reckon_log` take
//! their motion from the same front-end with the same defaults, so their poses and covariances
//! agree at every dead-reckoning time, for encoders, odometry with and without `cov`, and
//! Ackermann and synchro controls.

use nalgebra::Matrix3;
use sensorkit::geometry::Pose2;
use sensorkit::localization::{localize, LocalizationParams};
use sensorkit::log::{Record, RobotParams, Stamped};
use sensorkit::map::LandmarkMap;
use sensorkit::odometry::{dead_reckon_log, DeadReckoningParams, OdometrySource};
use sensorkit::sim::{scenario, simulate, SimParams};

/// Relative agreement of two matrices or poses: round-off of the two evaluation orders.
const TOL: f64 = 1e-10;

fn assert_same_trajectory(log: &[Stamped], source: Option<OdometrySource>) {
    let motion = DeadReckoningParams { source, ..Default::default() };
    let dr = dead_reckon_log(log, &motion).unwrap();
    let loc = localize(log, &LandmarkMap::default(), &LocalizationParams { motion, ..Default::default() }).unwrap();
    assert_eq!(loc.stats.applied, 0);
    assert!(dr.trajectory.len() > 5, "{source:?}: {} poses", dr.trajectory.len());
    let mut compared = 0;
    for (k, p) in dr.trajectory.points.iter().enumerate() {
        // Compare the last dead-reckoning pose of each time stamp with localization's pose then.
        if dr.trajectory.points.get(k + 1).is_some_and(|n| n.t == p.t) {
            continue;
        }
        let q = loc.trajectory.points.iter().find(|q| q.t == p.t).unwrap_or_else(|| panic!("no pose at t = {}", p.t));
        let scale = 1.0 + p.pose.translation().norm();
        assert!((p.pose.x - q.pose.x).abs() < TOL * scale, "{source:?} t = {}: {:?} vs {:?}", p.t, p.pose, q.pose);
        assert!((p.pose.y - q.pose.y).abs() < TOL * scale);
        assert!(sensorkit::angle::angle_diff(p.pose.theta, q.pose.theta).abs() < TOL);
        let (a, b) = (p.cov.unwrap(), q.cov.unwrap());
        assert!((a - b).norm() <= TOL * a.norm().max(1e-12), "{source:?} t = {}: cov\n{a}\nvs\n{b}", p.t);
        compared += 1;
    }
    assert!(compared + 1 >= dr.trajectory.len() / 2, "{source:?}: compared {compared}");
}

fn office_log() -> Vec<Stamped> {
    let mut sc = scenario("office").unwrap();
    sc.sensors.clear();
    let params = SimParams { duration: Some(20.0), ..Default::default() };
    simulate(&sc, 3, &params).unwrap()
}

#[test]
fn encoders_give_the_same_trajectory_and_covariance() {
    assert_same_trajectory(&office_log(), None);
    assert_same_trajectory(&office_log(), Some(OdometrySource::Encoders));
    // Without the robot's own wheel noise, both fall back to the one documented default.
    let without_noise: Vec<Stamped> = office_log()
        .into_iter()
        .map(|s| match s.record {
            Record::Robot(r) => Stamped::new(s.t, Record::Robot(RobotParams { odometry_noise: None, ..r })),
            r => Stamped::new(s.t, r),
        })
        .collect();
    assert_same_trajectory(&without_noise, None);
}

#[test]
fn odometry_with_and_without_cov_gives_the_same_trajectory_and_covariance() {
    let log = office_log();
    assert!(log.iter().any(|s| matches!(s.record, Record::Odometry { cov: Some(_), .. })));
    assert_same_trajectory(&log, Some(OdometrySource::Odometry));
    let without: Vec<Stamped> = log
        .into_iter()
        .map(|s| match s.record {
            Record::Odometry { delta, .. } => Stamped::new(s.t, Record::Odometry { delta, cov: None }),
            r => Stamped::new(s.t, r),
        })
        .collect();
    assert_same_trajectory(&without, Some(OdometrySource::Odometry));
}

#[test]
fn ackermann_and_synchro_controls_give_the_same_trajectory_and_covariance() {
    let robot = RobotParams::wheelbase_only(2.83);
    let start = Record::Start { pose: Pose2::new(1.0, -2.0, 0.3), cov: Some(Matrix3::identity() * 1e-3) };
    let mut ackermann = vec![Stamped::new(0.0, Record::Robot(robot)), Stamped::new(0.0, start.clone())];
    let mut synchro = vec![Stamped::new(0.0, start)];
    for k in 0..40 {
        let t = 0.1 * k as f64;
        let steering = 0.2 * (0.3 * t).sin();
        ackermann.push(Stamped::new(t, Record::Control { speed: 2.0, steering: Some(steering), omega: None }));
        synchro.push(Stamped::new(t, Record::Control { speed: 1.0, steering: None, omega: Some(steering) }));
        if k % 3 == 0 {
            // Another record splits the control interval.
            let truth = Record::Truth { pose: Pose2::identity() };
            ackermann.push(Stamped::new(t + 0.05, truth.clone()));
            synchro.push(Stamped::new(t + 0.05, truth));
        }
    }
    assert_same_trajectory(&ackermann, None);
    assert_same_trajectory(&synchro, Some(OdometrySource::Control));
}
