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

#[test]
fn probe() {
    for name in ["office", "corridor", "park"] {
        for a in [Association::Jcbb, Association::NearestNeighbour] {
            run(name, 1, SlamFeatures::Both, a);
        }
    }
    run("park", 1, SlamFeatures::Points, Association::Known);
}
