//! The TUM trajectories of `sensorkit run` read by `evo_ape` (PyPI `evo`): its RMSE equals
//! `sensorkit eval ate` to 1e-6, for the SLAM estimate and for dead reckoning against the truth.
//!
//! Needs `evo_ape` on the PATH (`pip install evo`); without it the test is skipped with a
//! message, unless `SENSORKIT_REQUIRE_PEERS=1` (as in CI).
#![allow(clippy::unwrap_used)]

use std::path::Path;
use std::process::Command;

fn evo_rmse(dir: &Path, reference: &str, estimate: &str) -> f64 {
    let zip = dir.join(format!("{estimate}.zip"));
    let o = Command::new("evo_ape")
        .current_dir(dir)
        .args(["tum", reference, estimate, "--no_warnings", "--save_results"])
        .arg(&zip)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let read =
        "import json, sys, zipfile; print(repr(json.load(zipfile.ZipFile(sys.argv[1]).open('stats.json'))['rmse']))";
    let py = Command::new("python3").args(["-c", read]).arg(&zip).output().unwrap();
    assert!(py.status.success(), "{}", String::from_utf8_lossy(&py.stderr));
    String::from_utf8_lossy(&py.stdout).trim().parse().unwrap()
}

fn eval_rmse(dir: &Path, reference: &str, estimate: &str) -> f64 {
    let o = Command::new(env!("CARGO_BIN_EXE_sensorkit"))
        .current_dir(dir)
        .args(["eval", "ate", "--reference", reference, "--estimate", estimate])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    v["ate_rmse"].as_f64().unwrap()
}

#[test]
fn evo_ape_and_eval_ate_agree_on_the_trajectories_of_a_run() {
    let available = Command::new("evo_ape").arg("--help").output().is_ok_and(|o| o.status.success());
    if !available {
        assert!(std::env::var("SENSORKIT_REQUIRE_PEERS").map_or(true, |v| v != "1"), "evo_ape is required");
        eprintln!("skipped: evo_ape is not installed (pip install evo)");
        return;
    }
    let dir = std::env::temp_dir().join(format!("sensorkit-run-evo-{}", std::process::id()));
    let o = Command::new(env!("CARGO_BIN_EXE_sensorkit"))
        .args(["run", "--seed", "2", "--quiet", "--out"])
        .arg(&dir)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for estimate in ["trajectory.tum", "odometry.tum"] {
        let (evo, ours) = (evo_rmse(&dir, "truth.tum", estimate), eval_rmse(&dir, "truth.tum", estimate));
        assert!(ours > 0.0 && (evo - ours).abs() < 1e-6, "{estimate}: evo {evo} vs eval {ours}");
    }
    std::fs::remove_dir_all(dir).ok();
}
