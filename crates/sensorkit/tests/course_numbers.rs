//! The worked numbers of the course chapter (1D odometry), reproduced exactly.

use nalgebra::{Matrix1, Vector1};
use sensorkit::uncertainty::{probability_within_sigma, Gaussian};

#[test]
fn a_0_9_m_move_has_sigma_0_09_and_95_percent_within_0_18() {
    let d1: f64 = 0.9;
    let sigma1: f64 = 0.1 * d1;
    assert!((sigma1 - 0.09).abs() < 1e-15);
    // Pr{|d̃| ≤ 0.18} = Pr{|d̃| ≤ 2σ} ≈ 0.95 (the slide's rounding of 0.9545).
    let p = probability_within_sigma(0.18 / sigma1);
    // statrs' erf is accurate to a few 1e-12 here (exact: erf(√2) = 0.9544997361036416).
    assert!((p - 0.9544997361036416).abs() < 1e-11);
    assert_eq!((p * 100.0).round() / 100.0, 0.95);
}

#[test]
fn a_second_move_of_0_85_m_gives_1_75_m_and_sigma_0_12379() {
    // Independent errors: x = d̂₁ + d̂₂, Var = 0.1²(d̂₁² + d̂₂²). As a linear map of two Gaussians.
    let g1 = Gaussian::new(Vector1::new(0.9), Matrix1::new((0.1f64 * 0.9).powi(2))).unwrap();
    let g2 = Gaussian::new(Vector1::new(0.85), Matrix1::new((0.1f64 * 0.85).powi(2))).unwrap();
    let mean = g1.mean[0] + g2.mean[0];
    let sigma = (g1.cov[(0, 0)] + g2.cov[(0, 0)]).sqrt();
    assert!((mean - 1.75).abs() < 1e-15);
    assert!((sigma - 0.1 * (0.9f64.powi(2) + 0.85f64.powi(2)).sqrt()).abs() < 1e-15);
    assert!((sigma - 0.12379).abs() < 5e-6, "{sigma}"); // the issue quotes 5 digits
    assert_eq!((sigma * 100.0).round() / 100.0, 0.12); // the slide's σ ≈ 0.12 m
}
