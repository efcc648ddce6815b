//! The numbers README.md quotes are the numbers the code gives: each is computed here and looked
//! up in the README as it is printed there.
#![allow(clippy::unwrap_used)] // helpers outside #[test] functions unwrap too

use sensorkit::eval::{ate, AteParams};
use sensorkit::localization::{localize_log, LogLocalizationParams};
use sensorkit::odometry::{dead_reckon_log, DeadReckoningParams};
use sensorkit::sim::{ground_truth_map, scenario_with_sensors, simulate, SimParams};
use sensorkit::trajectory::{truth_trajectory, Trajectory};

fn readme() -> String {
    std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../README.md")).unwrap()
}

/// ATE RMSE without alignment, matched within 1 µs: the rule of `sensorkit run`.
fn ate_rmse(truth: &Trajectory, estimate: &Trajectory) -> f64 {
    ate(truth, estimate, &AteParams { max_dt: 1e-6, align: false }).unwrap().translation.rmse
}

#[test]
fn the_office_numbers_of_the_readme_are_those_of_the_default_seed() {
    // `sensorkit run` (and `sensorkit simulate --scenario office --seed 1`): seed 1.
    let sc = scenario_with_sensors("office").unwrap();
    let log = simulate(&sc, 1, &SimParams::default()).unwrap();
    let truth = truth_trajectory(&log);
    let dr = ate_rmse(&truth, &dead_reckon_log(&log, &DeadReckoningParams::default()).unwrap().trajectory);
    let map = ground_truth_map(&sc.world).unwrap();
    let loc = localize_log(&log, &map, &LogLocalizationParams::default()).unwrap();
    let ekf = ate_rmse(&truth, &loc.localization.trajectory);
    let quoted = format!("about {:.0} mm ATE from the laser alone, against {dr:.2} m for dead reckoning", 1000.0 * ekf);
    println!("{quoted}");
    assert!(readme().contains(&quoted), "README.md should say: {quoted}");
}

#[test]
fn the_plaza_table_of_the_readme_is_what_localize_gives() {
    let Some(dir) = sensorkit::testdata::dataset("plaza-range-only-cmu") else { return };
    let text = readme();
    for name in ["Plaza1", "Plaza2"] {
        let log = sensorkit::io::plaza::read_plaza(&dir, name, &Default::default()).unwrap();
        let dr_only: Vec<_> = log
            .records
            .iter()
            .filter(|s| !matches!(s.record, sensorkit::log::Record::Ranges { .. }))
            .cloned()
            .collect();
        let dr =
            sensorkit::localization::localize(&dr_only, &log.map, &Default::default()).unwrap().ate_rmse().unwrap();
        let mut cells = Vec::new();
        for filter in [sensorkit::localization::FilterKind::Ekf, sensorkit::localization::FilterKind::Ukf] {
            let params = LogLocalizationParams {
                localization: sensorkit::localization::LocalizationParams { filter, ..Default::default() },
                ..Default::default()
            };
            let out = localize_log(&log.records, &log.map, &params).unwrap();
            if cells.is_empty() {
                let ranges = out.localization.stats.nis.len();
                cells.push(format!(
                    "| {name} | {} | {} | {:.3} | {:.3} m | {dr:.3} m |",
                    thousands(out.localization.truth_errors.len()),
                    thousands(ranges),
                    out.range_scale,
                    out.range_sigma.unwrap()
                ));
            }
            cells.push(format!(" {:.3} m |", out.localization.ate_rmse().unwrap()));
        }
        let row = cells.concat();
        println!("{row}");
        assert!(text.contains(&row), "README.md should have the row {row}");
    }
}

/// `9658` as `9,658`.
fn thousands(n: usize) -> String {
    let s = n.to_string();
    let mut out = String::new();
    for (i, c) in s.chars().enumerate() {
        if i > 0 && (s.len() - i) % 3 == 0 {
            out.push(',');
        }
        out.push(c);
    }
    out
}
