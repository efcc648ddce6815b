//! Sonar Hough voting on simulated logs: redundancy at work. Recall of corners and walls grows
//! with the number of robot positions in the window, and one position alone finds little.

use sensorkit::odometry::DeadReckoningParams;
use sensorkit::sim::{scenario, simulate, Scenario, SimParams};
use sensorkit::sonar::SonarSensor;
use sensorkit::sonar::{
    evaluate_windows, sonar_log, FeatureTolerances, SonarParams, SonarRing, SonarVotingParams, WindowScore,
};
use sensorkit::trajectory::truth_trajectory;

#[path = "common/furnished_room.rs"]
mod furnished_room;
use furnished_room::furnished_room;

fn scores(sc: Scenario, ring: SonarRing, seed: u64, duration: f64, sizes: &[usize]) -> Vec<WindowScore> {
    let sc = sc.with_sensor(Box::new(SonarSensor::new(ring, SonarParams::default())));
    let params = SimParams { duration: Some(duration), ..SimParams::default() };
    let log = simulate(&sc, seed, &params).unwrap();
    let truth = truth_trajectory(&log);
    let sonar = sonar_log(&log, &DeadReckoningParams::default()).unwrap();
    assert!(sonar.has_odometry);
    let s = evaluate_windows(
        &sonar.positions,
        &truth,
        &sc.world,
        sizes,
        12,
        &SonarVotingParams::default(),
        &FeatureTolerances::default(),
    )
    .unwrap();
    for w in &s {
        println!(
            "{} seed {seed}: N = {:3} ({} windows): corners P {:.2} R {:.2} ({} found, {} observable); walls P {:.2} R {:.2} ({} found, {} observable)",
            sc.name,
            w.positions,
            w.windows,
            w.corners.precision(),
            w.corners.recall(),
            w.corners.found,
            w.corners.observable,
            w.walls.precision(),
            w.walls.recall(),
            w.walls.found,
            w.walls.observable
        );
    }
    s
}

/// Seed 3 in CI (printed); seeds 1, 3, 7 and 11 were checked by hand (`SONAR_SEED=7`).
#[test]
fn recall_grows_with_positions_and_one_position_finds_little() {
    let seed: u64 = std::env::var("SONAR_SEED").ok().and_then(|s| s.parse().ok()).unwrap_or(3);
    println!("seed {seed}");
    let sizes = [1, 2, 5, 10, 20];
    for (sc, ring) in
        [(furnished_room(), SonarRing::ring24(0.25)), (scenario("office").unwrap(), SonarRing::pioneer16())]
    {
        let name = sc.name.clone();
        let s = scores(sc, ring, seed, 60.0, &sizes);
        let (one, two, twenty) = (&s[0], &s[1], &s[4]);
        // One position: no feature gets 3 returns from 2 positions, so nothing is found.
        assert!(one.corners.recall() <= 0.05 && one.walls.recall() <= 0.05, "{name}: {one:?}");
        assert!(one.corners.observable > 20 && one.walls.observable > 10, "{name}: the sonars saw features");
        // Redundancy: 20 positions find far more of what the sonars saw than 2 do.
        assert!(twenty.corners.recall() > two.corners.recall() + 0.25, "{name}: {two:?} {twenty:?}");
        assert!(twenty.walls.recall() > two.walls.recall() + 0.1, "{name}: {two:?} {twenty:?}");
        assert!(twenty.corners.recall() > 0.4 && twenty.corners.precision() > 0.6, "{name}: {twenty:?}");
        // Monotone up to noise: each size at least as good as half the next smaller one's gain.
        for w in s.windows(2).skip(1) {
            assert!(w[1].corners.recall() + 0.1 >= w[0].corners.recall(), "{name}: {w:?}");
        }
    }
}
