//! Unit tests of the EKF-SLAM algebra against dense reference formulas.

use super::*;
use nalgebra::{DMatrix, DVector, Matrix2, Matrix3, Vector2, Vector3};
use sensorkit_core::geometry::Pose2;
use sensorkit_core::numdiff::{jacobians_agree, numerical_jacobian};

fn r_point() -> Matrix2<f64> {
    Matrix2::new(0.01, 0.0, 0.0, 0.0003)
}

fn r_line() -> Matrix2<f64> {
    Matrix2::new(0.004, 0.0001, 0.0001, 0.0002)
}

/// A state with the robot at (1, 2, 0.3), two points and a line, correlated by a prediction.
fn sample_state() -> SlamState {
    let mut s =
        SlamState::new(&Pose2::new(1.0, 2.0, 0.3), &Matrix3::from_diagonal(&Vector3::new(0.02, 0.03, 0.004)), 2)
            .unwrap();
    s.add_landmark(&SlamObservation::point(4.0, 0.5, r_point(), None), false, true).unwrap();
    s.add_landmark(&SlamObservation::point(6.0, -1.0, r_point(), None), false, true).unwrap();
    s.add_landmark(&SlamObservation::line(3.0, 2.0, r_line(), None), false, true).unwrap();
    s.predict(&Pose2::new(0.5, 0.05, 0.1), &Matrix3::from_diagonal(&Vector3::new(1e-3, 5e-4, 2e-4)), false).unwrap();
    s
}

fn dense(s: &SlamState) -> (DVector<f64>, DMatrix<f64>) {
    (DVector::from_column_slice(&s.mean), s.cov.to_dense())
}

#[test]
fn prediction_equals_the_dense_f_p_ft_plus_g_q_gt() {
    let mut s = sample_state();
    let (x0, p0) = dense(&s);
    let delta = Pose2::new(0.7, -0.1, 0.2);
    let q = Matrix3::new(1e-3, 1e-5, 0.0, 1e-5, 4e-4, 0.0, 0.0, 0.0, 1e-4);
    s.predict(&delta, &q, false).unwrap();
    let j = Pose2::new(x0[0], x0[1], x0[2]).compose_jacobians(&delta);
    let n = x0.len();
    let mut f = DMatrix::<f64>::identity(n, n);
    f.view_mut((0, 0), (3, 3)).copy_from(&j.wrt_a);
    let mut g = DMatrix::<f64>::zeros(n, 3);
    g.view_mut((0, 0), (3, 3)).copy_from(&j.wrt_b);
    let qd = DMatrix::from_column_slice(3, 3, q.as_slice());
    let expected = &f * &p0 * f.transpose() + &g * qd * g.transpose();
    assert!((s.cov.to_dense() - expected).abs().max() < 1e-15);
    let next = Pose2::new(x0[0], x0[1], x0[2]).compose(&delta);
    assert!((s.robot().to_vector() - next.to_vector()).norm() < 1e-15);
    // The landmarks did not move.
    assert_eq!(&s.mean[3..], &x0.as_slice()[3..]);
}

#[test]
fn augmentation_equals_the_dense_inverse_model_propagation() {
    let s0 = sample_state();
    let (x0, p0) = dense(&s0);
    let mut s = s0.clone();
    let obs = SlamObservation::point(5.0, 1.2, r_point(), None);
    s.add_landmark(&obs, false, false).unwrap();
    let inv = s0.inverse_observation(&obs);
    let n = x0.len();
    // J = [[I, 0], [G_x 0…, ]], z block G_z R G_zᵀ.
    let mut j = DMatrix::<f64>::zeros(n + 2, n);
    j.view_mut((0, 0), (n, n)).fill_with_identity();
    j.view_mut((n, 0), (2, 3)).copy_from(&inv.wrt_pose);
    let mut expected = &j * &p0 * j.transpose();
    let gz = inv.wrt_measurement * r_point() * inv.wrt_measurement.transpose();
    for a in 0..2 {
        for b in 0..2 {
            expected[(n + a, n + b)] += gz[(a, b)];
        }
    }
    assert!((s.cov.to_dense() - expected).abs().max() < 1e-14);
    assert_eq!(s.dim(), n + 2);
    assert!((Vector2::new(s.mean[n], s.mean[n + 1]) - inv.landmark).norm() < 1e-15);
}

/// The full stacked H of a batch, for the dense reference.
fn dense_h(s: &SlamState, pairs: &[(usize, usize)]) -> (DMatrix<f64>, Vec<Linearization>) {
    let n = s.dim();
    let mut h = DMatrix::<f64>::zeros(2 * pairs.len(), n);
    let mut lins = Vec::new();
    for (p, &(_, k)) in pairs.iter().enumerate() {
        let l = update::linearize_landmark(s, k, false).unwrap();
        let idx = s.landmarks[k].index;
        h.view_mut((2 * p, 0), (2, 3)).copy_from(&l.wrt_robot);
        h.view_mut((2 * p, idx), (2, 2)).copy_from(&l.wrt_landmark);
        lins.push(l);
    }
    (h, lins)
}

/// The dense stacked EKF update of `pairs` (Joseph form, as the dense filters compute it):
/// the expected mean, covariance and joint NIS.
fn dense_update(s: &SlamState, obs: &[SlamObservation], pairs: &[(usize, usize)]) -> (DVector<f64>, DMatrix<f64>, f64) {
    let (x0, p0) = dense(s);
    let (h, lins) = dense_h(s, pairs);
    let m = 2 * pairs.len();
    let mut r = DMatrix::<f64>::zeros(m, m);
    let mut nu = DVector::<f64>::zeros(m);
    for (p, &(i, _)) in pairs.iter().enumerate() {
        r.view_mut((2 * p, 2 * p), (2, 2)).copy_from(&obs[i].cov);
        let v = update::innovation(&obs[i].z, &lins[p].predicted);
        nu[2 * p] = v[0];
        nu[2 * p + 1] = v[1];
    }
    let sm = &h * &p0 * h.transpose() + &r;
    let sinv = sm.clone().try_inverse().unwrap();
    let k = &p0 * h.transpose() * &sinv;
    let n = x0.len();
    let a = DMatrix::<f64>::identity(n, n) - &k * &h;
    let p_expected = &a * &p0 * a.transpose() + &k * &r * k.transpose();
    (&x0 + &k * &nu, p_expected, nu.dot(&(&sinv * &nu)))
}

#[test]
fn the_batch_update_equals_the_dense_stacked_ekf_update() {
    let mut s = sample_state();
    let obs = vec![
        SlamObservation::point(3.7, 0.45, r_point(), None),
        SlamObservation::line(2.6, 1.85, r_line(), None),
        SlamObservation::point(6.2, -1.07, r_point(), None),
    ];
    let pairs = [(0, 0), (1, 2), (2, 1)];
    let (x_expected, p_expected, nis) = dense_update(&s, &obs, &pairs);
    let n = s.dim();
    let out = update_batch(&mut s, &obs, &pairs, false).unwrap();
    assert!((nis - out.nis).abs() < 1e-9 * out.nis.max(1.0));
    assert_eq!(out.dof, 6);
    for i in 0..n {
        let e = if i == 2 || i == 8 {
            sensorkit_core::angle::angle_diff(s.mean[i], x_expected[i])
        } else {
            s.mean[i] - x_expected[i]
        };
        assert!(e.abs() < 1e-12, "state {i}: {e}");
    }
    assert!((s.cov.to_dense() - p_expected).abs().max() < 1e-12);
}

/// A mature random map: `count` points added from a moving robot, so that P is full (every
/// landmark correlated with the robot and every other landmark), as in the benchmarks.
fn random_map(count: usize, seed: u64) -> SlamState {
    use rand::{Rng, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let q = Matrix3::from_diagonal(&Vector3::new(4e-4, 1e-4, 3e-4));
    let mut s = SlamState::new(&Pose2::identity(), &(Matrix3::identity() * 1e-4), count).unwrap();
    for k in 0..count {
        if k % 5 == 0 {
            s.predict(&Pose2::new(0.3, 0.02, 0.05), &q, false).unwrap();
        }
        let z = SlamObservation::point(rng.random_range(1.0..20.0), rng.random_range(-3.1..3.1), r_point(), None);
        s.add_landmark(&z, false, true).unwrap();
    }
    s
}

#[test]
fn the_one_pass_update_of_a_full_random_map_equals_the_dense_stacked_update() {
    // n = 3 + 2·61 = 125 (not a multiple of the kernel's 4 × 4 tiles), a batch of 10
    // observations spread over the map, seeds 1 to 3.
    for seed in 1..=3 {
        let mut s = random_map(61, seed);
        let ids: Vec<usize> = (0..10).map(|k| (k * 61 / 10 + seed as usize) % 61).collect();
        let obs: Vec<SlamObservation> = ids
            .iter()
            .enumerate()
            .map(|(t, &k)| {
                let p = update::linearize_landmark(&s, k, false).unwrap().predicted;
                let off = Vector2::new(0.05 * ((t % 3) as f64 - 1.0), 0.01 * ((t % 4) as f64 - 1.5));
                SlamObservation::point(p[0] + off[0], p[1] + off[1], r_point(), None)
            })
            .collect();
        let pairs: Vec<(usize, usize)> = ids.iter().enumerate().map(|(i, &k)| (i, k)).collect();
        let (x_expected, p_expected, nis) = dense_update(&s, &obs, &pairs);
        let out = update_batch(&mut s, &obs, &pairs, false).unwrap();
        assert!((nis - out.nis).abs() < 1e-9 * nis, "seed {seed}: {nis} vs {}", out.nis);
        let dx = s.mean.iter().zip(x_expected.iter()).enumerate().map(|(i, (a, b))| {
            if i == 2 {
                sensorkit_core::angle::angle_diff(*a, *b).abs()
            } else {
                (a - b).abs()
            }
        });
        let dx = dx.fold(0.0, f64::max);
        // The two forms agree to rounding: relative 1e-9 of the largest entry.
        let scale = p_expected.abs().max();
        let dp = (s.cov.to_dense() - &p_expected).abs().max();
        println!("seed {seed}: |Δx| {dx:.1e}, |ΔP| {dp:.1e} of {scale:.1e}");
        assert!(dx < 1e-9, "seed {seed}: mean differs by {dx}");
        assert!(dp < 1e-9 * scale, "seed {seed}: P differs by {dp} (scale {scale})");
    }
}

#[test]
fn a_failed_update_leaves_the_state_unchanged() {
    let mut s = sample_state();
    let before = s.clone();
    let mut bad = SlamObservation::point(3.7, 0.45, r_point(), None);
    bad.z[0] = f64::NAN;
    assert!(update_batch(&mut s, &[bad], &[(0, 0)], false).is_err());
    assert_eq!(s, before);
    assert!(update_batch(&mut s, &[SlamObservation::point(3.7, 0.45, r_point(), None)], &[(0, 2)], false).is_err());
    assert_eq!(s, before);
}

#[test]
fn slam_jacobians_match_central_differences_and_a_hand_value() {
    for pose in [
        Vector3::new(1.0, 2.0, 0.3),
        Vector3::new(-3.0, 0.5, std::f64::consts::PI - 1e-9),
        Vector3::new(0.0, 0.0, -1e-9),
    ] {
        for (kind, l) in [
            (FeatureKind::Point, Vector2::new(4.0, -1.0)),
            (FeatureKind::Line, Vector2::new(5.0, 2.5)),
            (FeatureKind::Line, Vector2::new(1.0, -std::f64::consts::PI + 1e-9)),
        ] {
            let lin = linearize(kind, &pose, &l, &l).unwrap();
            let nr =
                numerical_jacobian(|x: &Vector3<f64>| linearize(kind, x, &l, &l).unwrap().predicted, &pose, 1e-6, &[1]);
            let nl =
                numerical_jacobian(|v: &Vector2<f64>| linearize(kind, &pose, v, v).unwrap().predicted, &l, 1e-6, &[1]);
            assert!(jacobians_agree(&lin.wrt_robot, &nr, 1e-6, 1e-6), "{kind:?} {}\n{nr}", lin.wrt_robot);
            assert!(jacobians_agree(&lin.wrt_landmark, &nl, 1e-6, 1e-6), "{kind:?} {}\n{nl}", lin.wrt_landmark);
        }
    }
    // Hand value: robot at the origin, point (3, 4): ∂(r, b)/∂l = [[0.6, 0.8], [−0.16, 0.12]].
    let lin =
        linearize(FeatureKind::Point, &Vector3::zeros(), &Vector2::new(3.0, 4.0), &Vector2::new(3.0, 4.0)).unwrap();
    assert!((lin.wrt_landmark - Matrix2::new(0.6, 0.8, -0.16, 0.12)).norm() < 1e-15);
    // Line x = 4 seen from (1, 2, 0): ρ = 3, ∂ρ/∂ρ_w = 1, ρ = ρ_w − x cos α_w − y sin α_w, so ∂ρ/∂α_w = x sin α_w − y cos α_w = −2.
    let lin =
        linearize(FeatureKind::Line, &Vector3::new(1.0, 2.0, 0.0), &Vector2::new(4.0, 0.0), &Vector2::new(4.0, 0.0))
            .unwrap();
    assert!((lin.predicted - Vector2::new(3.0, 0.0)).norm() < 1e-15);
    assert!((lin.wrt_landmark - Matrix2::new(1.0, -2.0, 0.0, 1.0)).norm() < 1e-12, "{}", lin.wrt_landmark);
}

#[test]
fn the_fej_prediction_jacobian_uses_the_previous_predicted_position() {
    let mut a = sample_state();
    // Move the estimate away from its predicted position, as an update would.
    a.mean[0] += 0.3;
    a.mean[1] -= 0.2;
    let mut b = a.clone();
    let (x0, p0) = dense(&a);
    let prior = a.prior_position;
    let delta = Pose2::new(1.0, 0.2, 0.1);
    let q = Matrix3::identity() * 1e-4;
    a.predict(&delta, &q, true).unwrap();
    b.predict(&delta, &q, false).unwrap();
    // F = [[1, 0, −(y⁺ − ỹ)], [0, 1, x⁺ − x̃], [0, 0, 1]] with x̃ the previous predicted position.
    let next = a.robot();
    let f = Matrix3::new(1.0, 0.0, -(next.y - prior[1]), 0.0, 1.0, next.x - prior[0], 0.0, 0.0, 1.0);
    let g = Pose2::new(x0[0], x0[1], x0[2]).compose_jacobians(&delta).wrt_b;
    let prr = Matrix3::from_fn(|i, j| p0[(i, j)]);
    let expected = f * prr * f.transpose() + g * q * g.transpose();
    assert!((a.robot_cov() - expected).norm() < 1e-15);
    assert!((a.robot_cov() - b.robot_cov()).norm() > 1e-6, "FEJ must differ when the estimate moved");
    // The cross-covariance row of the first landmark is F P_rl.
    let prl = Vector3::new(p0[(0, 3)], p0[(1, 3)], p0[(2, 3)]);
    let v = f * prl;
    assert!((Vector3::new(a.cov.get(0, 3), a.cov.get(1, 3), a.cov.get(2, 3)) - v).norm() < 1e-15);
}

#[test]
fn mapping_with_known_poses_keeps_the_robot_certain_and_the_landmarks_independent() {
    let mut s = SlamState::new(&Pose2::identity(), &Matrix3::zeros(), 4).unwrap();
    let truth = [Vector2::new(5.0, 1.0), Vector2::new(3.0, -4.0)];
    let params = SlamParams { association: Association::Known, ..Default::default() };
    for k in 0..20 {
        let pose = Pose2::new(0.2 * k as f64, 0.0, 0.05 * k as f64);
        let obs: Vec<SlamObservation> = truth
            .iter()
            .enumerate()
            .map(|(id, l)| {
                let d = l - pose.translation();
                SlamObservation::point(
                    d.norm(),
                    sensorkit_core::angle::wrap_angle(d.y.atan2(d.x) - pose.theta),
                    r_point(),
                    Some(id as u64),
                )
            })
            .collect();
        slam_step(&mut s, &StepMotion::Known(pose), &obs, &params).unwrap();
    }
    assert_eq!(s.landmarks.len(), 2);
    assert!(s.robot_cov().norm() == 0.0);
    // Noise-free measurements: the landmarks are exact, their covariance shrinks, and they stay
    // uncorrelated with each other.
    for k in 0..2 {
        assert!((s.landmark_mean(k) - truth[s.landmarks[k].id as usize]).norm() < 1e-9);
    }
    assert!(s.landmark_cov(0).trace() < 0.01);
    assert!(s.cov.get(3, 5).abs() < 1e-15 && s.cov.get(4, 6).abs() < 1e-15);
}

#[test]
fn jcbb_returns_the_empty_hypothesis_when_nothing_is_compatible() {
    let s = sample_state();
    let far =
        vec![SlamObservation::point(40.0, 3.0, r_point(), None), SlamObservation::point(0.5, -2.0, r_point(), None)];
    let c = individual_compatibility(&s, &far, 9.21, false);
    let r = jcbb(&s, &c, &JcbbParams::default()).unwrap();
    assert_eq!(r.pairing, vec![None, None]);
    assert_eq!(r.joint_nis, 0.0);
    let none = jcbb(&s, &[], &JcbbParams::default()).unwrap();
    assert!(none.pairing.is_empty());
}

#[test]
fn jcbb_pairs_bearings_across_the_seam_at_pi() {
    // The robot faces +x, a landmark straight behind it: the bearing is ±π.
    let mut s = SlamState::new(&Pose2::identity(), &(Matrix3::identity() * 1e-4), 2).unwrap();
    s.add_landmark(&SlamObservation::point(5.0, std::f64::consts::PI - 0.001, r_point(), None), false, true).unwrap();
    // Seen at −π + 0.01 (the other side of the seam).
    let obs = vec![SlamObservation::point(5.02, -std::f64::consts::PI + 0.01, r_point(), None).checked().unwrap()];
    let c = individual_compatibility(&s, &obs, 9.21, false);
    assert_eq!(c[0].len(), 1, "{c:?}");
    assert!(c[0][0].innovation[1].abs() < 0.02);
    let r = jcbb(&s, &c, &JcbbParams::default()).unwrap();
    assert_eq!(r.pairing, vec![Some(0)]);
}

#[test]
fn jcbb_joint_nis_equals_the_stacked_mahalanobis_distance() {
    let s = sample_state();
    // Observations near the predictions (offsets well inside the noise).
    let offsets = [Vector2::new(0.05, 0.01), Vector2::new(-0.08, -0.015), Vector2::new(0.03, 0.01)];
    let obs: Vec<SlamObservation> = (0..3)
        .map(|k| {
            let z = update::linearize_landmark(&s, k, false).unwrap().predicted + offsets[k];
            let cov = if k == 2 { r_line() } else { r_point() };
            SlamObservation { kind: s.landmarks[k].kind, z, cov, id: None }
        })
        .collect();
    let c = individual_compatibility(&s, &obs, 1e6, false);
    let r = jcbb(&s, &c, &JcbbParams { joint_probability: 0.999999, ..Default::default() }).unwrap();
    assert_eq!(r.pairing, vec![Some(0), Some(1), Some(2)]);
    let pairs = [(0, 0), (1, 1), (2, 2)];
    let mut t = s.clone();
    let out = update_batch(&mut t, &obs, &pairs, false).unwrap();
    assert!((out.nis - r.joint_nis).abs() < 1e-9 * out.nis, "{} vs {}", out.nis, r.joint_nis);
}

#[test]
fn removing_a_landmark_keeps_the_others_and_their_covariance() {
    let s0 = sample_state();
    let mut s = s0.clone();
    s.remove_landmarks(&[1]);
    assert_eq!(s.landmarks.len(), 2);
    assert_eq!(s.dim(), 7);
    assert_eq!(s.landmark_mean(1), s0.landmark_mean(2));
    assert_eq!(s.landmark_cov(1), s0.landmark_cov(2));
    assert_eq!(s.cov.get(5, 0), s0.cov.get(7, 0));
    assert_eq!(s.landmark_by_id(s0.landmarks[2].id), Some(1));
    assert_eq!(s.landmark_by_id(s0.landmarks[1].id), None);
}

#[test]
fn bad_observations_are_errors_not_panics() {
    let mut s = sample_state();
    let params = SlamParams::default();
    for bad in [
        SlamObservation::point(0.0, 0.1, r_point(), None),
        SlamObservation::point(f64::NAN, 0.1, r_point(), None),
        SlamObservation::point(1.0, f64::INFINITY, r_point(), None),
        SlamObservation::point(1.0, 0.1, Matrix2::zeros(), None),
        SlamObservation::line(1.0, 0.1, Matrix2::new(1.0, 2.0, 2.0, 1.0), None),
    ] {
        assert!(bad.checked().is_err(), "{bad:?}");
        assert!(s.add_landmark(&bad, false, true).is_err(), "{bad:?}");
        // A step leaves it out, counts it, and goes on with the valid ones.
        let good = SlamObservation::point(30.0, 0.1, r_point(), None);
        let rep = slam_step(&mut s, &StepMotion::None, &[bad, good], &params).unwrap();
        assert_eq!(rep.invalid, 1, "{bad:?}");
        assert_eq!(rep.pairing.len(), 2);
        assert!(rep.pairing[0].is_none());
    }
    let known = SlamParams { association: Association::Known, ..Default::default() };
    assert!(slam_step(&mut s, &StepMotion::None, &[SlamObservation::point(1.0, 0.1, r_point(), None)], &known).is_err());
    assert!(s.predict(&Pose2::new(f64::NAN, 0.0, 0.0), &Matrix3::identity(), false).is_err());
    assert!(s.predict(&Pose2::identity(), &(-Matrix3::identity()), false).is_err());
    // A line with ρ < 0 is the same line with the normal turned: accepted, canonical.
    let l = SlamObservation::line(-2.0, 0.5, r_line(), None).checked().unwrap();
    assert!(l.z[0] == 2.0 && (l.z[1] - (0.5 - std::f64::consts::PI)).abs() < 1e-12 && l.cov[(0, 1)] < 0.0);
}

/// Point landmarks known to 1 mm at `points` (world), and then the robot at the origin with a
/// wide covariance that none of them shares (the map was built before the robot got lost).
fn lost_robot_among(points: &[(f64, f64)], robot_var: f64) -> SlamState {
    let r = Matrix2::new(1e-6, 0.0, 0.0, 1e-8);
    let mut s = SlamState::new(&Pose2::identity(), &Matrix3::zeros(), points.len()).unwrap();
    for &(x, y) in points {
        s.add_landmark(&SlamObservation::point(x.hypot(y), y.atan2(x), r, None), false, true).unwrap();
    }
    let q = Matrix3::from_diagonal(&Vector3::new(robot_var, robot_var, 1e-4));
    s.predict(&Pose2::identity(), &q, false).unwrap();
    s
}

/// Observations of the landmarks `ids` exactly where they are predicted.
fn exact_observations(s: &SlamState, ids: &[usize]) -> Vec<SlamObservation> {
    ids.iter()
        .map(|&k| {
            let z = update::linearize_landmark(s, k, false).unwrap().predicted;
            SlamObservation::point(z[0], z[1], r_point(), None)
        })
        .collect()
}

#[test]
fn jcbb_leaves_an_observation_between_two_close_landmarks_unpaired() {
    // Two landmarks 0.3 m apart, the robot's position σ = 0.5 m: both are in the gate of an
    // observation of either, with nearly the same likelihood.
    let s = lost_robot_among(&[(5.0, 0.0), (5.0, 0.3)], 0.25);
    let obs = exact_observations(&s, &[0]);
    let c = individual_compatibility(&s, &obs, 9.21, false);
    assert_eq!(c[0].len(), 2, "{c:?}");
    let keep_all = JcbbParams { max_spread: f64::INFINITY, ..Default::default() };
    let r = jcbb(&s, &c, &keep_all).unwrap();
    assert_eq!((r.pairing.clone(), r.ambiguous.clone()), (vec![None], vec![true]), "{r:?}");
    let r = jcbb(&s, &c, &JcbbParams { reject_ambiguous: false, ..keep_all }).unwrap();
    assert_eq!((r.pairing, r.ambiguous), (vec![Some(0)], vec![false]));
}

#[test]
fn jcbb_accepts_a_loop_closure_only_when_two_landmarks_pin_the_pose() {
    // One old landmark seen by a lost robot (σ = 1 m, R's σ 0.1 m and 1°): the gate's area is
    // hundreds of sensor cells, so the lone pairing is left unpaired.
    let s = lost_robot_among(&[(5.0, 0.0), (0.0, 6.0)], 1.0);
    let one = exact_observations(&s, &[0]);
    let c = individual_compatibility(&s, &one, 9.21, false);
    assert_eq!(c[0].len(), 1);
    let r = jcbb(&s, &c, &JcbbParams::default()).unwrap();
    assert_eq!((r.pairing.clone(), r.ambiguous.clone()), (vec![None], vec![true]), "{r:?}");
    let r = jcbb(&s, &c, &JcbbParams { max_spread: f64::INFINITY, ..Default::default() }).unwrap();
    assert_eq!(r.pairing, vec![Some(0)]);
    // Two of them seen together: each pins the pose for the other, and both are paired.
    let two = exact_observations(&s, &[0, 1]);
    let c = individual_compatibility(&s, &two, 9.21, false);
    let r = jcbb(&s, &c, &JcbbParams::default()).unwrap();
    assert_eq!((r.pairing, r.ambiguous), (vec![Some(0), Some(1)], vec![false, false]));
}
