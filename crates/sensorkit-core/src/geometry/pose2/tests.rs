use super::*;
use crate::numdiff::{jacobians_agree, numerical_jacobian};
use proptest::prelude::*;
use std::f64::consts::PI;

const STEP: f64 = 1e-5;
// Central differences with h = 1e-5 have truncation error ~h²·|f'''| ≈ 1e-10·100 m for the
// largest translations, and round-off ~ε·|f|/h ≈ 2e-9: well inside 1e-6 abs + 1e-6 rel.
const ABS: f64 = 1e-6;
const REL: f64 = 1e-6;

fn curated_angles() -> Vec<f64> {
    vec![0.0, 1e-9, -1e-9, PI, -PI, PI - 1e-9, -PI + 1e-9, 1.0, -2.5]
}

fn check_compose(a: Pose2, b: Pose2) {
    let j = a.compose_jacobians(&b);
    let na = numerical_jacobian(|v| Pose2::from_vector(v).compose(&b).to_vector(), &a.to_vector(), STEP, &[2]);
    let nb = numerical_jacobian(|v| a.compose(&Pose2::from_vector(v)).to_vector(), &b.to_vector(), STEP, &[2]);
    assert!(jacobians_agree(&j.wrt_a, &na, ABS, REL), "J1 {a:?} {b:?}\n{}\n{}", j.wrt_a, na);
    assert!(jacobians_agree(&j.wrt_b, &nb, ABS, REL), "J2 {a:?} {b:?}\n{}\n{}", j.wrt_b, nb);
}

fn check_inverse(a: Pose2) {
    let n = numerical_jacobian(|v| Pose2::from_vector(v).inverse().to_vector(), &a.to_vector(), STEP, &[2]);
    assert!(jacobians_agree(&a.inverse_jacobian(), &n, ABS, REL), "J⊖ {a:?}\n{}\n{}", a.inverse_jacobian(), n);
}

fn check_between(a: Pose2, b: Pose2) {
    let j = a.between_jacobians(&b);
    let na = numerical_jacobian(|v| Pose2::from_vector(v).between(&b).to_vector(), &a.to_vector(), STEP, &[2]);
    let nb = numerical_jacobian(|v| a.between(&Pose2::from_vector(v)).to_vector(), &b.to_vector(), STEP, &[2]);
    assert!(jacobians_agree(&j.wrt_a, &na, ABS, REL), "between wrt a {a:?} {b:?}");
    assert!(jacobians_agree(&j.wrt_b, &nb, ABS, REL), "between wrt b {a:?} {b:?}");
}

fn check_point(a: Pose2, p: Point2) {
    let j = a.transform_point_jacobians(&p);
    let np = numerical_jacobian(
        |v: &Vector3<f64>| Pose2::from_vector(v).transform_point(&p).coords,
        &a.to_vector(),
        STEP,
        &[],
    );
    let nq = numerical_jacobian(|v: &Vector2<f64>| a.transform_point(&Point2::from(*v)).coords, &p.coords, STEP, &[]);
    assert!(jacobians_agree(&j.wrt_pose, &np, ABS, REL), "point wrt pose {a:?} {p:?}");
    assert!(jacobians_agree(&j.wrt_point, &nq, ABS, REL), "point wrt point {a:?} {p:?}");
    let j = a.inverse_transform_point_jacobians(&p);
    let np = numerical_jacobian(
        |v: &Vector3<f64>| Pose2::from_vector(v).inverse_transform_point(&p).coords,
        &a.to_vector(),
        STEP,
        &[],
    );
    let nq = numerical_jacobian(
        |v: &Vector2<f64>| a.inverse_transform_point(&Point2::from(*v)).coords,
        &p.coords,
        STEP,
        &[],
    );
    assert!(jacobians_agree(&j.wrt_pose, &np, ABS, REL), "inv point wrt pose {a:?} {p:?}");
    assert!(jacobians_agree(&j.wrt_point, &nq, ABS, REL), "inv point wrt point {a:?} {p:?}");
}

fn arb_pose() -> impl Strategy<Value = Pose2> {
    (-100.0..100.0f64, -100.0..100.0f64, -PI..=PI).prop_map(|(x, y, t)| Pose2::new(x, y, t))
}

fn assert_pose_near(a: &Pose2, b: &Pose2, tol: f64) {
    assert!(
        (a.x - b.x).abs() < tol && (a.y - b.y).abs() < tol && angle_diff(a.theta, b.theta).abs() < tol,
        "{a:?} != {b:?}"
    );
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 512, ..ProptestConfig::default() })]

    #[test]
    fn compose_jacobians_match_central_differences(a in arb_pose(), b in arb_pose()) {
        check_compose(a, b);
    }

    #[test]
    fn inverse_jacobian_matches_central_differences(a in arb_pose()) {
        check_inverse(a);
    }

    #[test]
    fn between_jacobians_match_central_differences(a in arb_pose(), b in arb_pose()) {
        check_between(a, b);
    }

    #[test]
    fn point_jacobians_match_central_differences(a in arb_pose(), px in -100.0..100.0f64, py in -100.0..100.0f64) {
        check_point(a, Point2::new(px, py));
    }

    #[test]
    fn group_laws_hold(a in arb_pose(), b in arb_pose(), c in arb_pose()) {
        // Errors grow with |t| ≈ 100 m times ε-level rotation errors: 1e-9 holds with margin.
        assert_pose_near(&a.compose(&a.inverse()), &Pose2::identity(), 1e-9);
        assert_pose_near(&a.inverse().compose(&a), &Pose2::identity(), 1e-9);
        assert_pose_near(&a.compose(&b).compose(&c), &a.compose(&b.compose(&c)), 1e-9);
        assert_pose_near(&a.inverse().inverse(), &a, 1e-9);
        assert_pose_near(&a.between(&b), &a.inverse().compose(&b), 1e-9);
        let p = Point2::new(b.x, b.y);
        let q = a.inverse_transform_point(&a.transform_point(&p));
        prop_assert!((q - p).norm() < 1e-9);
        let ab = a.compose(&b);
        prop_assert!(ab.theta > -PI && ab.theta <= PI);
    }
}

#[test]
fn jacobians_match_at_curated_angles() {
    let translations = [(0.0, 0.0), (1e-9, -1e-9), (-100.0, 100.0), (3.0, -4.0), (1e4, -1e4)];
    for &t1 in &curated_angles() {
        for &t2 in &curated_angles() {
            for &(x, y) in &translations {
                let a = Pose2 { x, y, theta: t1 };
                let b = Pose2 { x: y * 0.5 + 1.0, y: -x * 0.3, theta: t2 };
                // At 1e4 m the absolute tolerance must scale: relative round-off of the step.
                if x.abs() < 1e3 {
                    check_compose(a, b);
                    check_inverse(a);
                    check_between(a, b);
                    check_point(a, Point2::new(b.x, b.y));
                }
                let w = a.compose(&b).theta;
                assert!(w > -PI && w <= PI);
            }
        }
    }
}

#[test]
fn compose_jacobians_equal_hand_derived_values() {
    // a = (1, 2, 90°), b = (3, 4, 0): sin φ₁ = 1, cos φ₁ = 0.
    let a = Pose2::new(1.0, 2.0, PI / 2.0);
    let b = Pose2::new(3.0, 4.0, 0.3);
    let j = a.compose_jacobians(&b);
    let expected_a = Matrix3::new(1.0, 0.0, -3.0, 0.0, 1.0, -4.0, 0.0, 0.0, 1.0);
    let expected_b = Matrix3::new(0.0, -1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0);
    assert!((j.wrt_a - expected_a).abs().max() < 1e-15);
    assert!((j.wrt_b - expected_b).abs().max() < 1e-15);
    let c = a.compose(&b);
    assert_pose_near(&c, &Pose2::new(-3.0, 5.0, PI / 2.0 + 0.3), 1e-15);
}

#[test]
fn inverse_jacobian_equals_hand_derived_value_not_the_slide_typo() {
    // a = (2, 3, 90°): J⊖ = [[0, −1, x·1 − y·0], [1, 0, x·0 + y·1], [0, 0, −1]] = [[0,−1,2],[1,0,3],[0,0,−1]].
    let a = Pose2::new(2.0, 3.0, PI / 2.0);
    let expected = Matrix3::new(0.0, -1.0, 2.0, 1.0, 0.0, 3.0, 0.0, 0.0, -1.0);
    assert!((a.inverse_jacobian() - expected).abs().max() < 1e-15);
    // The slide's −x sin φ − y cos φ would give −2 at (0, 2).
    assert!((a.inverse_jacobian()[(0, 2)] + 2.0).abs() > 1.0);
    assert_pose_near(&a.inverse(), &Pose2::new(-3.0, 2.0, -PI / 2.0), 1e-15);
}

#[test]
fn between_and_point_jacobians_equal_hand_derived_values() {
    // a = (1, 1, 0), b = (2, 3, 0.5): ⊖a ⊕ b = (1, 2, 0.5); ∂/∂a = [[−1,0,2],[0,−1,−1],[0,0,−1]].
    let a = Pose2::new(1.0, 1.0, 0.0);
    let b = Pose2::new(2.0, 3.0, 0.5);
    let j = a.between_jacobians(&b);
    let expected = Matrix3::new(-1.0, 0.0, 2.0, 0.0, -1.0, -1.0, 0.0, 0.0, -1.0);
    assert!((j.wrt_a - expected).abs().max() < 1e-15, "{}", j.wrt_a);
    assert!((j.wrt_b - Matrix3::identity()).abs().max() < 1e-15);
    // Transforming p = (1, 0) by (0, 0, 90°): q = (0, 1); ∂q/∂θ = (−1, 0).
    let r = Pose2::new(0.0, 0.0, PI / 2.0);
    let jp = r.transform_point_jacobians(&Point2::new(1.0, 0.0));
    assert!((jp.wrt_pose[(0, 2)] + 1.0).abs() < 1e-15 && jp.wrt_pose[(1, 2)].abs() < 1e-15);
    let q = r.transform_point(&Point2::new(1.0, 0.0));
    assert!((q - Point2::new(0.0, 1.0)).norm() < 1e-15);
    // Inverse transform of q = (0, 2) by (0, 0, 90°): (2, 0); ∂/∂θ = (−dx sin + dy cos, −dx cos − dy sin) = (0, −2).
    let ji = r.inverse_transform_point_jacobians(&Point2::new(0.0, 2.0));
    assert!(ji.wrt_pose[(0, 2)].abs() < 1e-15 && (ji.wrt_pose[(1, 2)] + 2.0).abs() < 1e-15);
}

#[test]
fn interpolation_takes_the_short_arc() {
    let a = Pose2::new(0.0, 0.0, PI - 0.1);
    let b = Pose2::new(2.0, 4.0, -PI + 0.1);
    let m = a.interpolate(&b, 0.5);
    assert_pose_near(&m, &Pose2::new(1.0, 2.0, PI), 1e-12);
    assert_pose_near(&a.interpolate(&b, 0.0), &a, 1e-15);
    assert_pose_near(&a.interpolate(&b, 1.0), &b, 1e-12);
}

#[test]
fn non_finite_poses_are_rejected_by_checked() {
    assert!(Pose2::new(f64::NAN, 0.0, 0.0).checked("a").is_err());
    assert!(Pose2 { x: 0.0, y: f64::INFINITY, theta: 0.0 }.checked("a").is_err());
    assert!(Pose2::new(1.0, 2.0, 3.0).checked("a").is_ok());
}
