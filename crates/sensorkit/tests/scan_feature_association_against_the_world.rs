//! The association of scan lines and corners, scored against the simulated world through the
//! true pose of each scan (what `sensorkit run` reports as `association`): high on the office,
//! and it falls apart when the pairings are shuffled or the world is the wrong one.

use sensorkit::run::feature_association;
use sensorkit::sim::{scenario, scenario_with_sensors, simulate, SimParams};
use sensorkit::slam::{slam_log, FeatureKind, SlamLogParams};
use sensorkit::trajectory::truth_trajectory;

/// Office, seed 1, 120 s. Measured (the whole 846-scan run of `sensorkit run`): lines 4055 of
/// 4056 identified, precision 1.000, recall 0.905; corners 668 of 704, precision 0.953, recall
/// 0.980; this 120 s run: lines 2838 of 2839, precision 1.000, recall 0.889; corners 467 of 485,
/// precision 0.965, recall 0.978.
#[test]
fn office_scan_features_pair_with_their_walls_and_shuffled_pairings_do_not() {
    let sc = scenario_with_sensors("office").unwrap();
    let log = simulate(&sc, 1, &SimParams { duration: Some(120.0), ..SimParams::default() }).unwrap();
    let mut run = slam_log(&log, &SlamLogParams::default()).unwrap();
    let truth = truth_trajectory(&log);
    let a = feature_association(&run, &sc.world, &truth).unwrap();
    println!("{a:?}");
    let (lines, corners) = (a.observations.0 as f64, a.observations.1 as f64);
    assert!(lines > 500.0 && corners > 50.0, "{a:?}");
    assert!(a.identified.0 as f64 > 0.99 * lines && a.identified.1 as f64 > 0.85 * corners, "{a:?}");
    assert!(a.lines.precision().unwrap() > 0.98 && a.lines.recall().unwrap() > 0.8, "{a:?}");
    assert!(a.corners.precision().unwrap() > 0.85 && a.corners.recall().unwrap() > 0.85, "{a:?}");

    // Each step's paired lines take the landmark of the next paired line.
    for (r, input) in run.run.reports.iter_mut().zip(&run.inputs) {
        let paired: Vec<usize> = (0..r.pairing.len())
            .filter(|&i| r.pairing[i].is_some() && !r.created[i] && input.observations[i].kind == FeatureKind::Line)
            .collect();
        let targets: Vec<Option<u64>> = paired.iter().map(|&i| r.pairing[i]).collect();
        for (k, &i) in paired.iter().enumerate() {
            r.pairing[i] = targets[(k + 1) % targets.len()];
        }
    }
    let s = feature_association(&run, &sc.world, &truth).unwrap();
    println!("shuffled: {s:?}");
    // Measured: precision 1.000 → 0.593 (steps with one paired line, or two landmarks of one
    // wall, keep their pairs).
    assert!(s.lines.precision().unwrap() < a.lines.precision().unwrap() - 0.25, "{s:?}");
    assert_eq!(s.corners, a.corners, "corners untouched");

    // Against the corridor's world the office's corners are mostly clutter.
    let wrong = feature_association(&run, &scenario("corridor").unwrap().world, &truth).unwrap();
    assert!((wrong.identified.1 as f64) < 0.5 * corners, "{wrong:?}");
}
