//! EKF-SLAM over the simulator's logs through the log driver (`slam::slam_log`): the built-in
//! worlds with their default sensors (laser lines and corners in the office and the corridor,
//! range-bearing trees in the park), against dead reckoning of the same log and the simulator's
//! true identities.

use sensorkit::sim::{scenario_with_sensors, simulate, SimParams};
use sensorkit::slam::{slam_log, Association, SlamFeatures, SlamLogParams, SlamLogRun};

fn run(name: &str, seed: u64, features: SlamFeatures, association: Association) -> SlamLogRun {
    let sc = scenario_with_sensors(name).unwrap();
    let log = simulate(&sc, seed, &SimParams::default()).unwrap();
    let mut p = SlamLogParams { features, ..Default::default() };
    p.slam.association = association;
    let out = slam_log(&log, &p).unwrap();
    println!(
        "{name} seed {seed} {} {}: ATE {:.3} m vs dead reckoning {:.3} m; {} landmarks; association {:?} p {:?} r {:?}; {:?}; {:.3} s; warnings {:?}",
        features.name(),
        association.name(),
        out.ate_rmse().unwrap(),
        out.dead_reckoning_ate_rmse().unwrap(),
        out.run.state.landmarks.len(),
        out.association,
        out.association.and_then(|a| a.precision()),
        out.association.and_then(|a| a.recall()),
        out.counts,
        out.timings.total,
        out.warnings
    );
    out
}

/// The park's trees by range and bearing, seeds 1–3: JCBB and ICNN both pair with precision
/// ≥ 0.99 and recall ≥ 0.95 against the simulator's ids (which they never read), and the path
/// is far better than dead reckoning. Seed 1 measured: JCBB precision 1.0, recall 0.990, ATE
/// 0.021 m vs dead reckoning 2.45 m.
#[test]
fn park_trees_are_paired_correctly_and_the_path_beats_dead_reckoning() {
    for seed in 1..=3 {
        for assoc in [Association::Jcbb, Association::NearestNeighbour] {
            let out = run("park", seed, SlamFeatures::Both, assoc);
            let a = out.association.unwrap();
            assert!(a.precision().unwrap() >= 0.99 && a.recall().unwrap() >= 0.95, "seed {seed} {assoc:?}: {a:?}");
            let (ate, dr) = (out.ate_rmse().unwrap(), out.dead_reckoning_ate_rmse().unwrap());
            assert!(ate < 0.25 * dr && ate < 0.2, "seed {seed} {assoc:?}: ATE {ate} vs {dr}");
        }
    }
}

/// Walls and corners from the laser in the office and the corridor (seed 1): the path is far
/// better than dead reckoning with both associations. Measured: office ATE 0.001 m vs 1.30 m,
/// corridor 0.005 m vs 3.49 m (the simulated walls are perfectly straight and the laser σ is
/// 1 cm, so the lines are very precise).
#[test]
fn office_and_corridor_walls_and_corners_correct_the_path() {
    for name in ["office", "corridor"] {
        for assoc in [Association::Jcbb, Association::NearestNeighbour] {
            let out = run(name, 1, SlamFeatures::Lines, assoc);
            let (ate, dr) = (out.ate_rmse().unwrap(), out.dead_reckoning_ate_rmse().unwrap());
            assert!(ate < 0.1 * dr && ate < 0.1, "{name} {assoc:?}: ATE {ate} vs {dr}");
            assert!(out.counts.corner_observations > 0 && out.counts.line_observations > 0);
            let map = out.run.state.landmark_map(false).unwrap();
            assert!(map.of_kind(sensorkit::map::LandmarkKind::Line).count() >= 4);
        }
    }
}

/// Known association reads the simulator's ids and maps exactly the true trees seen.
#[test]
fn known_association_maps_the_parks_trees_once_each() {
    let out = run("park", 1, SlamFeatures::Points, Association::Known);
    assert!(out.association.is_none());
    assert!(out.warnings.is_empty(), "{:?}", out.warnings);
    let mut ids: Vec<u64> = out.run.state.landmarks.iter().map(|l| l.id).collect();
    ids.dedup();
    assert_eq!(ids.len(), out.run.state.landmarks.len());
    assert!(out.ate_rmse().unwrap() < 0.1 * out.dead_reckoning_ate_rmse().unwrap());
}
