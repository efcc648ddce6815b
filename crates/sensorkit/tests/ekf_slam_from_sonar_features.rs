//! EKF-SLAM from sonar features only: the corners and walls of windows of sonar positions,
//! seen from the window's last position, are SLAM's only observations. Against the
//! simulator's truth the trajectory beats dead reckoning and the map lies on the true corners
//! and walls.

use sensorkit::geometry::{Line2, Point2};
use sensorkit::observation::FeatureFrontEnd;
use sensorkit::sim::{simulate, SimParams};
use sensorkit::slam::{slam_log_with, FeatureKind, SlamFeatures, SlamLogParams, SlamLogStep};
use sensorkit::sonar::{SonarFrontEnd, SonarFrontEndParams, SonarParams, SonarRing, SonarSensor};

#[path = "common/furnished_room.rs"]
mod furnished_room;
use furnished_room::furnished_room;

/// Seed 3 in CI (printed); other seeds by hand with `SONAR_SEED`.
#[test]
fn slam_from_sonar_corners_and_walls_beats_dead_reckoning_and_maps_the_room() {
    let seed: u64 = std::env::var("SONAR_SEED").ok().and_then(|s| s.parse().ok()).unwrap_or(3);
    println!("seed {seed}");
    let sc = furnished_room().with_sensor(Box::new(SonarSensor::new(SonarRing::ring24(0.25), SonarParams::default())));
    let log = simulate(&sc, seed, &SimParams { duration: Some(120.0), ..SimParams::default() }).unwrap();
    let mut front = SonarFrontEnd::new(&log, &SonarFrontEndParams::default()).unwrap();
    let params = SlamLogParams { features: SlamFeatures::Sonar, ..SlamLogParams::default() };
    let extra: &mut dyn FeatureFrontEnd = &mut front;
    let run = slam_log_with(&log, &params, Some(extra), &mut |_: &SlamLogStep<'_>| Ok(())).unwrap();
    let (ate, dr) = (run.ate_rmse().unwrap(), run.dead_reckoning_ate_rmse().unwrap());
    let state = run.state();
    println!(
        "sonar front-end {:?}; SLAM: {} updates, {} landmarks, ATE {ate:.3} m, dead reckoning {dr:.3} m; counts {:?}",
        front.counts,
        run.counts.updates,
        state.landmarks.len(),
        run.counts
    );
    assert!(front.counts.windows >= 20 && front.counts.points > 20 && front.counts.lines > 10, "{:?}", front.counts);
    assert!(ate < dr, "SLAM ATE {ate} against dead reckoning {dr}");
    // The map, in the frame of the start pose (the simulator's start: the world frame here,
    // since the log starts at the true pose).
    let true_corners: Vec<Point2> = sc.world.corners().iter().map(|c| c.position).collect();
    let true_walls: Vec<Line2> = sc.world.wall_lines();
    let (mut near_points, mut points, mut near_lines, mut lines) = (0, 0, 0, 0);
    for (k, lm) in state.landmarks.iter().enumerate() {
        let m = state.landmark_mean(k);
        match lm.kind {
            FeatureKind::Point => {
                points += 1;
                near_points += usize::from(true_corners.iter().any(|c| (c - Point2::new(m[0], m[1])).norm() < 0.3));
            }
            FeatureKind::Line => {
                lines += 1;
                let l = Line2::new(m[0], m[1]);
                near_lines += usize::from(true_walls.iter().any(|w| {
                    (w.rho - l.rho).abs() < 0.3 && sensorkit::angle::angle_diff(w.alpha, l.alpha).abs() < 0.1
                }));
            }
        }
    }
    println!("map: {near_points} of {points} corners within 0.3 m of a true corner, {near_lines} of {lines} walls near a true wall");
    // Seeds 1, 3, 7, 11: ATE 0.04–0.07 m against 0.14–0.47 m; 10 of 15–18 corners near a true
    // corner; 3–6 of 16–20 walls near a true wall (the others are phantom walls tangent to the
    // arcs of corner returns, the line model's known weak spot, see docs/benchmarks/sonar.md).
    assert!(ate < 0.6 * dr, "SLAM ATE {ate} against dead reckoning {dr}");
    assert!(near_points >= 8 && near_points * 2 >= points, "{near_points} of {points}");
    assert!(near_lines >= 2, "{near_lines} of {lines}");
}
