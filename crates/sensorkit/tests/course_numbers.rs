//! The worked numbers of the course chapter (/work/shared/COURSE.md), each computed by the
//! library and compared with the value the course prints, to the digits it prints.
//!
//! The course: 1D odometry with σ = 0.1·d̂ (0.9 m, then 0.85 m), the map-based prediction of a
//! point P at 3.0 m, a range sensor with σ_d = 0.01·d̂, the 1D Kalman update (with the
//! errata: H = −1, so K = −0.991667; the slide prints |K|), the 1D normal probabilities and the
//! RANSAC trial table. No expected value below is computed by the test itself.

use nalgebra::{Matrix1, Matrix2, Matrix3, RowVector2, Vector1, Vector2, Vector3};
use sensorkit::filters::{kf_predict, kf_update, UpdateParams};
use sensorkit::geometry::{Point2, Pose2};
use sensorkit::odometry::{dead_reckon_1d, sigma_proportional_to_distance_1d, RotateTranslateRotate};
use sensorkit::robust::ransac_trials;
use sensorkit::uncertainty::chi2::chi2_cdf;
use sensorkit::uncertainty::{correlation_coefficient, probability_within_sigma, Gaussian, UncertainPose2};

/// `x` printed with `digits` decimals, as the slides round.
fn printed(x: f64, digits: usize) -> String {
    format!("{x:.digits$}")
}

/// The course's odometry error model: σ = 0.1 · d̂.
const ODOMETRY_FRACTION: f64 = 0.1;
/// The course's range sensor: σ_d = 0.01 · d̂.
const SENSOR_FRACTION: f64 = 0.01;

#[test]
fn the_one_two_three_sigma_probabilities_are_0_68_0_95_0_997() {
    for (k, digits, course) in [(1.0, 2, "0.68"), (2.0, 2, "0.95"), (3.0, 3, "0.997")] {
        let p = probability_within_sigma(k);
        assert_eq!(printed(p, digits), course, "k = {k}: {p}");
        // The same probability as a χ² with one degree of freedom: Pr{d̃²/σ² ≤ k²}.
        let q = chi2_cdf(k * k, 1.0).unwrap();
        assert!((p - q).abs() < 1e-9, "k = {k}: erf {p}, χ² {q}");
    }
}

#[test]
fn a_0_9_m_move_has_sigma_0_09_and_95_percent_within_0_18() {
    let sigma1 = sigma_proportional_to_distance_1d(0.9, ODOMETRY_FRACTION);
    assert_eq!(printed(sigma1, 2), "0.09");
    let path = dead_reckon_1d(&[0.9], ODOMETRY_FRACTION);
    assert_eq!((printed(path[0].0, 1), printed(path[0].1, 2)), ("0.9".into(), "0.09".into()));
    // Pr{|d̃₁| ≤ 0.18 m} through the Gaussian of the move: the 0.18 m point is at Mahalanobis
    // distance 2.
    let g = Gaussian::new(Vector1::new(0.0), Matrix1::new(sigma1 * sigma1)).unwrap();
    let k = g.mahalanobis(&Vector1::new(0.18)).unwrap();
    assert_eq!(printed(probability_within_sigma(k), 2), "0.95");
    // Pr{|d̃₁| ≤ 0.18 m} by the Gaussian's own gate: 0.18 m is inside the 95.5 % region and
    // outside the 95.0 % one (the slide rounds 0.9545).
    assert!(g.within_gate(&Vector1::new(0.18), 0.955).unwrap());
    assert!(!g.within_gate(&Vector1::new(0.18), 0.95).unwrap());
}

#[test]
fn a_second_move_of_0_85_m_gives_1_75_m_and_sigma_0_12() {
    let path = dead_reckon_1d(&[0.9, 0.85], ODOMETRY_FRACTION);
    assert_eq!((printed(path[1].0, 2), printed(path[1].1, 2)), ("1.75".into(), "0.12".into()));
    // The same as a linear map x = [1 1] (d₁, d₂) of two independent Gaussian moves.
    let (s1, s2) = (
        sigma_proportional_to_distance_1d(0.9, ODOMETRY_FRACTION),
        sigma_proportional_to_distance_1d(0.85, ODOMETRY_FRACTION),
    );
    let moves = Gaussian::new(Vector2::new(0.9, 0.85), Matrix2::new(s1 * s1, 0.0, 0.0, s2 * s2)).unwrap();
    let x = moves.affine(&RowVector2::new(1.0, 1.0), &Vector1::zeros());
    assert!((x.mean[0] - path[1].0).abs() < 1e-15 && (x.cov[0].sqrt() - path[1].1).abs() < 1e-15);
    // And as the 2D compounding P = J1 P J1ᵀ + J2 Q J2ᵀ of two straight moves along x.
    let along_x = |d: f64, s: f64| {
        UncertainPose2::new(Pose2::new(d, 0.0, 0.0), Matrix3::from_diagonal(&Vector3::new(s * s, 0.0, 0.0)))
    };
    let x2 = along_x(0.9, s1).unwrap().compose(&along_x(0.85, s2).unwrap()).unwrap();
    assert_eq!((printed(x2.mean.x, 2), printed(x2.cov[(0, 0)].sqrt(), 2)), ("1.75".into(), "0.12".into()));
    assert!((x2.cov[(0, 0)].sqrt() - path[1].1).abs() < 1e-15);
    // The variance as the course's 1D Kalman prediction P⁻ = F P Fᵀ + Q with F = 1, Q = σ₂²
    // (kf_predict has no input term: the mean moves by d̂₂ outside it).
    let prior = Gaussian::new(Vector1::new(0.9), Matrix1::new(s1 * s1)).unwrap();
    let kf = kf_predict(&prior, &Matrix1::new(1.0), &Matrix1::new(s2 * s2)).unwrap();
    assert!((kf.cov[0].sqrt() - path[1].1).abs() < 1e-15);
}

#[test]
fn the_point_at_3_m_is_predicted_1_25_m_ahead_with_sigma_0_12() {
    // x̂_R₂P = −x̂_WR₂ + x_WP = 1.25 m: P sits at 3.0 m in the world.
    let robot =
        UncertainPose2::new(Pose2::new(1.75, 0.0, 0.0), Matrix3::from_diagonal(&Vector3::new(0.0144, 0.0, 0.0)))
            .unwrap();
    let p_world = Point2::new(3.0, 0.0);
    let p_robot = robot.mean.inverse_transform_point(&p_world);
    assert_eq!((printed(p_robot.x, 2), printed(p_robot.y, 2)), ("1.25".into(), "0.00".into()));
    let j = robot.mean.inverse_transform_point_jacobians(&p_world).wrt_pose;
    let cov = j * robot.cov * j.transpose();
    assert_eq!(printed(cov[(0, 0)].sqrt(), 2), "0.12"); // σ_x_R₂P = σ_x_WR₂
                                                        // Through ⊖ and ⊕ of poses: ⊖x_WR₂ ⊕ x_WP.
    let rel = robot.inverse().unwrap().compose(&UncertainPose2::certain(Pose2::new(3.0, 0.0, 0.0))).unwrap();
    assert!((rel.mean.x - p_robot.x).abs() < 1e-15 && (rel.cov[(0, 0)] - cov[(0, 0)]).abs() < 1e-15);
}

#[test]
fn the_range_sensor_has_sigma_0_011_and_r_0_000121() {
    let sigma_d = sigma_proportional_to_distance_1d(1.1, SENSOR_FRACTION);
    assert_eq!(printed(sigma_d, 3), "0.011");
    assert_eq!(printed(sigma_d * sigma_d, 6), "0.000121");
}

/// The course's update: x̂⁻ = 1.75 m, P⁻ = 0.0144 m² (the slide squares its rounded σ ≈ 0.12),
/// z = 1.1 m, R = σ_d², z = −x + x_WP so H = −1 and the offset is 3.0 m.
fn course_update(prior_var: f64) -> sensorkit::filters::Update<1, 1> {
    let sigma_d = sigma_proportional_to_distance_1d(1.1, SENSOR_FRACTION);
    let prior = Gaussian::new(Vector1::new(1.75), Matrix1::new(prior_var)).unwrap();
    kf_update(
        &prior,
        &Vector1::new(1.1),
        &Matrix1::new(-1.0),
        &Vector1::new(3.0),
        &Matrix1::new(sigma_d * sigma_d),
        &UpdateParams::default(),
    )
    .unwrap()
}

#[test]
fn the_1d_kalman_update_gives_1_899_m_and_sigma_0_011() {
    let up = course_update(0.0144);
    // Errata: K = −0.991667241 with H = −1; the slide prints the magnitude.
    assert!(up.gain[0] < 0.0);
    assert_eq!(printed(up.gain[0].abs(), 9), "0.991667241");
    assert_eq!(printed(up.innovation[0], 2), "-0.15"); // z − ẑ = 1.1 − 1.25
    assert_eq!(printed(up.state.mean[0], 3), "1.899");
    assert_eq!(printed(up.state.cov[0], 6), "0.000120");
    assert_eq!(printed(up.state.cov[0].sqrt(), 3), "0.011");
    // With the unrounded prior of the dead reckoning (σ = 0.12379 m) the printed results hold.
    let exact = dead_reckon_1d(&[0.9, 0.85], ODOMETRY_FRACTION)[1].1;
    let up = course_update(exact * exact);
    assert_eq!((printed(up.state.mean[0], 3), printed(up.state.cov[0].sqrt(), 3)), ("1.899".into(), "0.011".into()));
}

#[test]
fn rotate_translate_rotate_is_the_composition_of_its_three_motions() {
    // x_Rk^Rk−1 = (0, 0, φ₁) ⊕ (x₁, 0, 0) ⊕ (0, 0, φ₂).
    let rtr = RotateTranslateRotate { rot1: 0.3, trans: 0.5, rot2: -0.1 };
    let composed = Pose2::new(0.0, 0.0, 0.3).compose(&Pose2::new(0.5, 0.0, 0.0)).compose(&Pose2::new(0.0, 0.0, -0.1));
    assert!((rtr.to_increment().to_vector() - composed.to_vector()).norm() < 1e-15);
    let back = RotateTranslateRotate::from_increment(&composed);
    assert!((back.rot1 - 0.3).abs() < 1e-12 && (back.trans - 0.5).abs() < 1e-12 && (back.rot2 + 0.1).abs() < 1e-12);
}

#[test]
fn the_first_example_covariance_is_uncorrelated_and_the_second_correlated() {
    // Σ = [[25, 0], [0, 9]] and Σ = [[10, 5], [5, 5]].
    assert_eq!(correlation_coefficient(&Matrix2::new(25.0, 0.0, 0.0, 9.0), 0, 1), Some(0.0));
    let rho = correlation_coefficient(&Matrix2::new(10.0, 5.0, 5.0, 5.0), 0, 1).unwrap();
    assert!(rho > 0.5 && rho < 1.0, "{rho}");
    // The unit-Mahalanobis ellipse of the first (probability χ²₂(1)) has the standard
    // deviations √25 and √9 as semi-axes, along x.
    let g = Gaussian::new(Vector2::zeros(), Matrix2::new(25.0, 0.0, 0.0, 9.0)).unwrap();
    let e = g.confidence_ellipse(chi2_cdf(1.0, 2.0).unwrap()).unwrap();
    assert_eq!((printed(e.semi_major, 6), printed(e.semi_minor, 6)), ("5.000000".into(), "3.000000".into()));
    assert!(e.orientation.sin().abs() < 1e-12, "{e:?}"); // along ±x
}

#[test]
fn ransac_needs_29956_trials_for_lines_with_1_percent_inliers() {
    // The course's table: w = 0.01, n = 2, z = 0.05 → t = 29956.
    assert_eq!(ransac_trials(0.01, 2, 0.05, 1_000_000), 29956);
}
