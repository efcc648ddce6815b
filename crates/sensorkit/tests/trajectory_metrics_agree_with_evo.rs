//! ATE and RPE against numbers computed by `evo` 1.38.1 on the same files
//! (`tests/data/eval/pairN_{reference,estimate}.tum`: small synthetic trajectories, the
//! estimates with drift, noise, a rigid offset, stamp jitter of ±4 ms and dropped poses).
//!
//! evo calls: `sync.associate_trajectories(ref, est, max_diff=0.01)`, then `APE(translation_part)`
//! (after `est.align(ref, correct_scale=False)` for the aligned case) and
//! `RPE(translation_part | rotation_angle_rad, delta, delta_unit, all_pairs=False)`.
#![allow(clippy::unwrap_used)] // helpers outside #[test] functions unwrap too

use sensorkit::eval::{ate, rpe, AteParams, DeltaUnit, RpeParams};
use sensorkit::geometry::Pose2;
use sensorkit::io::trajectory::read_trajectory;
use sensorkit::trajectory::{Trajectory, TrajectoryPoint};
use std::path::PathBuf;

fn pair(k: usize) -> (Trajectory, Trajectory) {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/eval");
    let r = read_trajectory(&dir.join(format!("pair{k}_reference.tum")), None).unwrap();
    let e = read_trajectory(&dir.join(format!("pair{k}_estimate.tum")), None).unwrap();
    (r, e)
}

struct Expected {
    matched: usize,
    ate: f64,
    ate_max: f64,
    ate_aligned: f64,
    ate_aligned_max: f64,
    rpe1: (f64, usize, f64),
    rpe5: (f64, usize, f64),
    rpe2m: (f64, usize, f64),
}

const EVO: [Expected; 3] = [
    Expected {
        matched: 115,
        ate: 1.783737334075038,
        ate_max: 2.410546004903369,
        ate_aligned: 0.1218207307027009,
        ate_aligned_max: 0.3035999200272375,
        rpe1: (0.08508389709663522, 114, 0.014387261524784783),
        rpe5: (0.09670505993388842, 22, 0.012792377099568738),
        rpe2m: (0.10137789775181057, 12, 0.01253215074679094),
    },
    Expected {
        matched: 143,
        ate: 4.927004202515434,
        ate_max: 7.263124829138173,
        ate_aligned: 0.11729374766724183,
        ate_aligned_max: 0.27298966595366636,
        rpe1: (0.09731818949713743, 142, 0.013055435810209187),
        rpe5: (0.11929219387916172, 28, 0.014801505549557262),
        rpe2m: (0.09098424010684696, 12, 0.010841084172171854),
    },
    Expected {
        matched: 92,
        ate: 16.644930797824372,
        ate_max: 24.73605261605685,
        ate_aligned: 0.0978278525899766,
        ate_aligned_max: 0.2792397669534708,
        rpe1: (0.10513944158582476, 91, 0.015228887422889331),
        rpe5: (0.10622046485523862, 18, 0.01606030183870512),
        rpe2m: (0.14200416987683542, 9, 0.01514050421991268),
    },
];

#[test]
fn ate_and_rpe_agree_with_evo_to_1e6_on_three_pairs() {
    for (k, ex) in EVO.iter().enumerate() {
        let (r, e) = pair(k + 1);
        let plain = ate(&r, &e, &AteParams::default()).unwrap();
        assert_eq!(plain.matched, ex.matched);
        assert!((plain.translation.rmse - ex.ate).abs() < 1e-6, "pair {}: {}", k + 1, plain.translation.rmse);
        assert!((plain.translation.max - ex.ate_max).abs() < 1e-6);
        let aligned = ate(&r, &e, &AteParams { align: true, ..Default::default() }).unwrap();
        assert!(
            (aligned.translation.rmse - ex.ate_aligned).abs() < 1e-6,
            "pair {}: {}",
            k + 1,
            aligned.translation.rmse
        );
        assert!((aligned.translation.max - ex.ate_aligned_max).abs() < 1e-6);
        for (delta, unit, (t, n, rot)) in
            [(1.0, DeltaUnit::Frames, ex.rpe1), (5.0, DeltaUnit::Frames, ex.rpe5), (2.0, DeltaUnit::Metres, ex.rpe2m)]
        {
            let res = rpe(&r, &e, &RpeParams { delta, unit, ..Default::default() }).unwrap();
            assert_eq!(res.pairs, n, "pair {} delta {delta} {unit:?}", k + 1);
            assert!((res.translation.rmse - t).abs() < 1e-6, "pair {} delta {delta}: {}", k + 1, res.translation.rmse);
            assert!((res.rotation.rmse - rot).abs() < 1e-6, "pair {} delta {delta}: {}", k + 1, res.rotation.rmse);
        }
    }
}

#[test]
fn identical_trajectories_have_zero_error() {
    let (r, _) = pair(2);
    let a = ate(&r, &r, &AteParams::default()).unwrap();
    assert_eq!(a.translation.rmse, 0.0);
    assert_eq!(a.matched, r.len());
    let al = ate(&r, &r, &AteParams { align: true, ..Default::default() }).unwrap();
    // Alignment of identical sets recovers the identity up to round-off of the centroids.
    assert!(al.translation.rmse < 1e-12);
    let p = rpe(&r, &r, &RpeParams::default()).unwrap();
    assert!(p.translation.rmse < 1e-12 && p.rotation.rmse < 1e-12);
}

#[test]
fn errors_are_invariant_to_a_rigid_transform_of_both_trajectories() {
    let g = Pose2::new(-7.0, 12.5, 2.2);
    let moved = |t: &Trajectory| {
        Trajectory::new(t.points.iter().map(|p| TrajectoryPoint { pose: g.compose(&p.pose), ..*p }).collect()).unwrap()
    };
    for k in 1..=3 {
        let (r, e) = pair(k);
        let (r2, e2) = (moved(&r), moved(&e));
        for align in [false, true] {
            let p = AteParams { align, ..Default::default() };
            let (a, b) = (ate(&r, &e, &p).unwrap(), ate(&r2, &e2, &p).unwrap());
            assert!((a.translation.rmse - b.translation.rmse).abs() < 1e-9, "pair {k} align {align}");
        }
        for unit in [DeltaUnit::Frames, DeltaUnit::Metres] {
            let p = RpeParams { delta: 2.0, unit, ..Default::default() };
            let (a, b) = (rpe(&r, &e, &p).unwrap(), rpe(&r2, &e2, &p).unwrap());
            assert!((a.translation.rmse - b.translation.rmse).abs() < 1e-9);
            assert!((a.rotation.rmse - b.rotation.rmse).abs() < 1e-9);
        }
    }
}

#[test]
fn bad_metric_options_are_errors() {
    let (r, e) = pair(1);
    assert!(ate(&r, &e, &AteParams { max_dt: f64::NAN, align: false }).is_err());
    assert!(rpe(&r, &e, &RpeParams { delta: 0.0, ..Default::default() }).is_err());
    assert!(rpe(&r, &e, &RpeParams { delta: 1.5, unit: DeltaUnit::Frames, ..Default::default() }).is_err());
    let far = Trajectory::new(vec![TrajectoryPoint { t: 1e6, pose: Pose2::identity(), cov: None }]).unwrap();
    assert!(ate(&r, &far, &AteParams::default()).is_err());
}
