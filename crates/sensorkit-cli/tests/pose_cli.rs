//! The pose calculator through the real binary: JSON keys, negative arguments, exit codes.

mod common;
use common::sensorkit;

fn json(out: &std::process::Output) -> serde_json::Value {
    serde_json::from_slice(&out.stdout).expect("stdout is JSON")
}

#[test]
fn compose_prints_pose_covariance_and_both_jacobians() {
    let out =
        sensorkit(&["pose", "compose", "1,2,1.5707963267948966", "3,4,0", "--cov-a", "0.01,0,0,0,0.01,0,0,0,0.001"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v = json(&out);
    let pose: Vec<f64> = v["pose"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
    assert!((pose[0] + 3.0).abs() < 1e-12 && (pose[1] - 5.0).abs() < 1e-12);
    // J1⊕ (0,2) = −x₂ sin φ₁ − y₂ cos φ₁ = −3.
    assert!((v["jacobians"]["wrt_a"][0][2].as_f64().unwrap() + 3.0).abs() < 1e-12);
    assert!((v["jacobians"]["wrt_b"][0][1].as_f64().unwrap() + 1.0).abs() < 1e-12);
    // Heading variance 0.001 becomes x variance 0.01 + 0.001·(−3)² = 0.019.
    assert!((v["cov"][0][0].as_f64().unwrap() - 0.019).abs() < 1e-12);
}

#[test]
fn negative_values_work_without_double_dash() {
    let out = sensorkit(&["pose", "inverse", "-1,2,-0.3"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v = json(&out);
    assert!(v.get("jacobian").is_some() && v.get("cov").is_some());
    let out = sensorkit(&["pose", "between", "-1,-2,-3", "-0.5,2,-0.1"]);
    assert!(out.status.success());
    assert!(json(&out)["jacobians"]["wrt_a"].is_array());
}

#[test]
fn bad_input_exits_3_and_usage_errors_exit_2() {
    // A pose argument that is not three finite numbers is a usage error, like any bad argument;
    // a covariance that is not one (not positive semi-definite) is bad input.
    assert_eq!(sensorkit(&["pose", "compose", "1,2", "3,4,0"]).status.code(), Some(2));
    assert_eq!(sensorkit(&["pose", "compose", "nan,2,0", "3,4,0"]).status.code(), Some(2));
    assert_eq!(sensorkit(&["pose", "compose", "a,b,c", "3,4,0"]).status.code(), Some(2));
    assert_eq!(
        sensorkit(&["pose", "compose", "1,2,0", "3,4,0", "--cov-a", "1,0,0,0,-1,0,0,0,1"]).status.code(),
        Some(3)
    );
    assert_eq!(sensorkit(&["pose", "compose", "1,2,0"]).status.code(), Some(2));
    assert_eq!(sensorkit(&["pose", "spin", "1,2,0"]).status.code(), Some(2));
    assert_eq!(sensorkit(&["pose", "inverse", "1,2,0", "1,1,1"]).status.code(), Some(2));
    let out = sensorkit(&["pose", "compose", "1,2", "3,4,0"]);
    assert!(String::from_utf8_lossy(&out.stderr).contains("pose A"));
}

#[test]
fn results_that_overflow_exit_3_instead_of_printing_null() {
    let out = sensorkit(&["pose", "compose", "1e308,1e308,0", "1e308,0,0"]);
    assert_eq!(out.status.code(), Some(3), "{}", String::from_utf8_lossy(&out.stdout));
    assert!(String::from_utf8_lossy(&out.stderr).contains("not finite"), "{}", String::from_utf8_lossy(&out.stderr));
    let cov = "1e308,0,0,0,1e308,0,0,0,1e308";
    assert_eq!(
        sensorkit(&["pose", "compose", "0,0,0", "1e10,0,0.5", "--cov-a", cov, "--cov-b", cov]).status.code(),
        Some(3)
    );
}
