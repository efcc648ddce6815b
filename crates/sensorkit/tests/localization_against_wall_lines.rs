//! Map-based localization from laser lines: split-and-merge segments of simulated scans,
//! associated by gated nearest neighbour with the known wall lines of the office.

use sensorkit::laser::{LaserPreset, LmsStep};
use sensorkit::localization::{localize, LocalizationParams};
use sensorkit::map::{LandmarkKind, LandmarkMap};
use sensorkit::odometry::{dead_reckon_log, DeadReckoningParams};
use sensorkit::sim::{ground_truth_map, scenario, simulate, LaserSensor, SimParams};

#[test]
fn wall_lines_from_scans_bound_the_odometry_drift() {
    let seed = 11;
    println!("seed {seed}");
    let mut sc = scenario("office").unwrap();
    let mut laser = LaserSensor::new(LaserPreset::sick_lms200(LmsStep::HalfDegree));
    laser.period_s = 0.2;
    sc.sensors.push(Box::new(laser));
    let records = simulate(&sc, seed, &SimParams::default()).unwrap();
    let full = ground_truth_map(&sc.world).unwrap();
    let lines = LandmarkMap::new(full.of_kind(LandmarkKind::Line).copied().collect()).unwrap();

    let loc = localize(&records, &lines, &LocalizationParams::default()).unwrap();
    let ate = loc.ate_rmse().unwrap();
    let odo = dead_reckon_log(&records, &DeadReckoningParams::default()).unwrap();
    let truth: Vec<_> = loc.truth_errors.iter().map(|e| e.t).collect();
    assert!(!truth.is_empty());
    // Dead reckoning's error against the same truth records.
    let mut sum = 0.0;
    let mut n = 0;
    for s in &records {
        if let sensorkit::log::Record::Truth { pose } = &s.record {
            let p = odo.trajectory.pose_at(s.t).unwrap();
            sum += (p.x - pose.x).powi(2) + (p.y - pose.y).powi(2);
            n += 1;
        }
    }
    let odo_ate = (sum / n as f64).sqrt();
    println!("ATE: lines {ate:.4} m, dead reckoning {odo_ate:.4} m, {} line updates", loc.stats.applied);
    assert!(loc.stats.applied > 1000, "most scans give associated lines");
    // Lines from 361 beams at σ = 1 cm fix the pose to centimetres; odometry drifts by metres.
    assert!(ate < 0.05 && ate < odo_ate / 3.0, "lines {ate} m vs dead reckoning {odo_ate} m");

    // Without scan lines the same map gives no updates.
    let params = LocalizationParams { scan_lines: false, ..Default::default() };
    let blind = localize(&records, &lines, &params).unwrap();
    assert_eq!(blind.stats.applied, 0);
}
