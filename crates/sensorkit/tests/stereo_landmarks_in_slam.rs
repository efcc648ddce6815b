//! Stereo points as EKF-SLAM point landmarks on the simulator: the scale is observable.
//!
//! The robot drives the simulator's park loop (`sim::park`, 60 trees, ~100 m) with its true
//! path from `sim::simulate`. A rectified stereo rig looks ahead (f = 400 px, b = 0.5 m,
//! 640×480, σ = 0.5 px on u_L, v and u_R, disparities ≥ 16 px: trees up to 12.5 m) and sees a
//! mark 1 m up each trunk; each match is triangulated with its covariance and handed to SLAM as
//! a range-bearing observation with its 2×2 covariance (`PlanarStereoRig::observe`). Odometry
//! per 0.5 m step: σ = 2 % of the distance forward, 1 cm lateral, 0.3° heading.
//!
//! A single camera measures bearings only, and bearings do not change when the world and the
//! path are scaled together about the camera: its map can take its scale only from odometry.
//! Stereo measures range through the baseline, so SLAM keeps the true scale even when the
//! odometry's scale is wrong.

use nalgebra::{Matrix3, Vector2, Vector3};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use sensorkit::angle::angle_diff;
use sensorkit::filters::consistency::nees;
use sensorkit::geometry::Pose2;
use sensorkit::observation::Observation;
use sensorkit::sim::{park, simulate, LandmarkKind, RobotSimParams, SimParams};
use sensorkit::slam::{slam_step, Association, SlamObservation, SlamParams, SlamState, StepMotion};
use sensorkit::trajectory::truth_trajectory;
use sensorkit::vision::stereo::{PlanarStereoRig, StereoRig};

const STEP: f64 = 0.5;
const SIGMA_FWD: f64 = 0.02; // per metre
const SIGMA_LAT: f64 = 0.01;
const SIGMA_HEADING_DEG: f64 = 0.3;

fn seed_or(default: u64) -> u64 {
    std::env::var("SLAM_SEED").ok().and_then(|s| s.parse().ok()).unwrap_or(default)
}

fn rig() -> PlanarStereoRig {
    PlanarStereoRig {
        rig: StereoRig::new(400.0, 320.0, 240.0, 0.5).unwrap(),
        robot_from_camera: Pose2::identity(),
        camera_height: 0.5,
        width: 640,
        height: 480,
        pixel_sigma: 0.5,
        min_disparity: 16.0,
    }
}

/// The true poses of one park loop, every `STEP` metres of driving.
fn park_path() -> Vec<Pose2> {
    let scenario = park();
    let params = SimParams { robot: RobotSimParams::noiseless(), ..SimParams::default() };
    let truth = truth_trajectory(&simulate(&scenario, 1, &params).unwrap());
    let mut out = vec![truth.points[0].pose];
    for p in &truth.points {
        if (p.pose.translation() - out[out.len() - 1].translation()).norm() >= STEP {
            out.push(p.pose);
        }
    }
    out
}

fn trees() -> Vec<(u64, Vector2<f64>)> {
    park().world.landmarks.iter().filter(|l| l.kind == LandmarkKind::Tree).map(|l| (l.id, l.position.coords)).collect()
}

/// The odometry covariance of a step of `dist` metres, with `fwd` the forward σ per metre.
fn q(dist: f64, fwd: f64) -> Matrix3<f64> {
    let s = [fwd * dist.max(0.05), SIGMA_LAT, SIGMA_HEADING_DEG.to_radians()];
    Matrix3::from_diagonal(&Vector3::new(s[0] * s[0], s[1] * s[1], s[2] * s[2]))
}

struct Run {
    slam: Vec<Pose2>,
    slam_cov: Vec<Matrix3<f64>>,
    dead_reckoning: Vec<Pose2>,
    map: Vec<(u64, Vector2<f64>)>,
    observations: usize,
}

/// One run: odometry with noise and a scale factor `odometry_scale` on the distance (1 = right),
/// stereo observations of the trees with known association; the filter assumes a forward σ of
/// `filter_fwd` per metre.
fn run(truth: &[Pose2], odometry_scale: f64, filter_fwd: f64, fej: bool, seed: u64) -> Run {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let n01 = Normal::new(0.0, 1.0).unwrap();
    let (cam, trees) = (rig(), trees());
    let mut s = SlamState::new(&truth[0], &Matrix3::zeros(), 64).unwrap();
    let params = SlamParams { association: Association::Known, fej, ..SlamParams::default() };
    let (mut slam, mut slam_cov, mut dr) = (vec![s.robot()], vec![s.robot_cov()], vec![truth[0]]);
    let mut observations = 0;
    for w in truth.windows(2) {
        let u = w[0].between(&w[1]);
        let dist = u.translation().norm();
        let sd = q(dist, SIGMA_FWD).map_diagonal(f64::sqrt);
        let delta = Pose2::new(
            odometry_scale * u.x + sd[0] * n01.sample(&mut rng),
            odometry_scale * u.y + sd[1] * n01.sample(&mut rng),
            u.theta + sd[2] * n01.sample(&mut rng),
        );
        dr.push(dr[dr.len() - 1].compose(&delta));
        let mut z = Vec::new();
        for (id, t) in &trees {
            let p = w[1].inverse_transform_point(&(*t).into());
            let Some(m) = cam.simulate(&Vector3::new(p.x, p.y, 1.0), &mut rng) else { continue };
            if let Observation::RangeBearing { range, bearing, cov, id } =
                cam.observe(&m).unwrap().observation(Some(*id))
            {
                z.push(SlamObservation::point(range, bearing, cov, id));
            }
        }
        observations += z.len();
        slam_step(&mut s, &StepMotion::Increment { delta, cov: q(dist, filter_fwd) }, &z, &params).unwrap();
        slam.push(s.robot());
        slam_cov.push(s.robot_cov());
    }
    let map = (0..s.landmarks.len()).map(|k| (s.landmarks[k].id, s.landmark_mean(k))).collect();
    Run { slam, slam_cov, dead_reckoning: dr, map, observations }
}

fn ate(est: &[Pose2], truth: &[Pose2]) -> f64 {
    let s: f64 = est.iter().zip(truth).map(|(e, t)| (e.translation() - t.translation()).norm_squared()).sum();
    (s / est.len() as f64).sqrt()
}

/// Scale of `est` against `truth` over poses `range`: the summed lengths of 10-step chords
/// (5 m, long enough that pose noise hardly lengthens them), estimated over true.
fn chord_scale(est: &[Pose2], truth: &[Pose2], range: std::ops::Range<usize>) -> f64 {
    let chord = |p: &[Pose2], k: usize| (p[k + 10].translation() - p[k].translation()).norm();
    let ks = range.step_by(10).filter(|&k| k + 10 < truth.len());
    let (e, t) = ks.fold((0.0, 0.0), |(e, t), k| (e + chord(est, k), t + chord(truth, k)));
    e / t
}

/// Scale of the map: the RMS distance of the mapped trees from their centroid, over the truth's.
fn map_scale(map: &[(u64, Vector2<f64>)]) -> f64 {
    let trees = trees();
    let truth: Vec<Vector2<f64>> =
        map.iter().map(|(id, _)| trees.iter().find(|t| t.0 == *id).map(|t| t.1).unwrap()).collect();
    let est: Vec<Vector2<f64>> = map.iter().map(|m| m.1).collect();
    let spread = |v: &[Vector2<f64>]| {
        let c = v.iter().sum::<Vector2<f64>>() / v.len() as f64;
        (v.iter().map(|p| (p - c).norm_squared()).sum::<f64>() / v.len() as f64).sqrt()
    };
    spread(&est) / spread(&truth)
}

fn robot_nees(est: &Pose2, cov: &Matrix3<f64>, truth: &Pose2) -> f64 {
    let e = Vector3::new(truth.x - est.x, truth.y - est.y, angle_diff(truth.theta, est.theta));
    nees(&e, cov).unwrap()
}

/// Unbiased odometry, 10 runs on the same path: SLAM's ATE is well below dead reckoning's, and
/// the robot's NEES averaged over all steps of all runs (3 for a consistent filter) lies in a
/// loose band [2, 4.5] with first-estimates Jacobians (FEJ). Standard EKF-SLAM grows optimistic
/// over the loop here (a narrow field of view, 3.6 points per step, heading corrected slowly):
/// its ANEES is printed, not checked. Seed 5: ATE 0.21 m (FEJ) and 0.27 m (standard) against
/// 1.31 m, ANEES 3.1 (FEJ) and 7.9 (standard); seeds 1–4 by hand (`SLAM_SEED=N`): ATE 0.19–0.24
/// against 0.86–1.14 m, ANEES 2.8–3.9 (FEJ) and 5.1–12.1 (standard).
#[test]
fn stereo_slam_beats_dead_reckoning_and_stays_consistent() {
    let seed = seed_or(5);
    println!("seed {seed}");
    let truth = park_path();
    let n = truth.len() - 1;
    let runs = 10;
    for fej in [true, false] {
        let (mut ate_slam, mut ate_dr, mut anees, mut obs) = (0.0, 0.0, 0.0, 0);
        for r in 0..runs {
            let run = run(&truth, 1.0, SIGMA_FWD, fej, seed * 1000 + r);
            ate_slam += ate(&run.slam, &truth) / runs as f64;
            ate_dr += ate(&run.dead_reckoning, &truth) / runs as f64;
            anees += (1..=n).map(|k| robot_nees(&run.slam[k], &run.slam_cov[k], &truth[k])).sum::<f64>()
                / (n * runs as usize) as f64;
            obs += run.observations;
        }
        println!(
            "FEJ {fej}: {n} steps, {:.1} stereo points per step; mean ATE slam {ate_slam:.3} m, dead reckoning \
             {ate_dr:.3} m; ANEES {anees:.2}",
            obs as f64 / (runs as usize * n) as f64
        );
        assert!(ate_slam < 0.3 * ate_dr, "FEJ {fej}: ATE {ate_slam} vs dead reckoning {ate_dr}");
        if fej {
            assert!((2.0..4.5).contains(&anees), "ANEES {anees}");
        }
    }
}

/// Odometry that overstates every distance by 5 % (a wheel-diameter error the filter does not
/// model; its forward σ is raised to 6 %/m to cover it): dead reckoning's path is 5 % too long
/// in every quarter of the loop, while stereo SLAM's path and map keep the true scale within 2 %
/// throughout (with the filter left at 2 %/m: 1.3–2.6 % too long, the odometry then outweighs
/// the ranges). A single camera cannot do this: its
/// bearings of a world and path scaled by 1.05 about the start are the same to rounding, so it
/// would inherit the odometry's 5 %. Seed 9: chord scale per quarter 0.998–1.005 (SLAM) against
/// 1.048–1.052 (dead reckoning), map scale 1.003; seeds 1–4 by hand: SLAM 1.000–1.013, dead
/// reckoning 1.046–1.055, map 1.001–1.005.
#[test]
fn stereo_slam_keeps_the_scale_that_odometry_and_a_single_camera_lose() {
    let seed = seed_or(9);
    println!("seed {seed}");
    let truth = park_path();
    let run = run(&truth, 1.05, 0.06, false, seed);
    let n = truth.len();
    for q in 0..4 {
        let range = q * n / 4..(q + 1) * n / 4;
        let s = chord_scale(&run.slam, &truth, range.clone());
        let d = chord_scale(&run.dead_reckoning, &truth, range.clone());
        println!("quarter {q}: chord scale slam {s:.4}, dead reckoning {d:.4}");
        assert!((s - 1.0).abs() < 0.02, "quarter {q}: SLAM scale {s}");
        assert!((d - 1.05).abs() < 0.02, "quarter {q}: dead-reckoning scale {d}");
    }
    let ms = map_scale(&run.map);
    println!("map scale {ms:.4} over {} trees", run.map.len());
    assert!((ms - 1.0).abs() < 0.02, "map scale {ms}");

    // Bearings of every tree from every pose, in the world as it is and scaled by 1.05 about
    // the start (poses scaled with it): the same, so bearings alone do not fix the scale.
    let origin = truth[0].translation();
    let scaled = |p: Vector2<f64>| origin + 1.05 * (p - origin);
    let mut worst: f64 = 0.0;
    for pose in &truth {
        let moved = Pose2::new(scaled(pose.translation()).x, scaled(pose.translation()).y, pose.theta);
        for (_, t) in trees() {
            let b = |pose: &Pose2, t: Vector2<f64>| {
                let p = pose.inverse_transform_point(&t.into());
                p.y.atan2(p.x)
            };
            worst = worst.max(angle_diff(b(pose, t), b(&moved, scaled(t))).abs());
        }
    }
    println!("largest bearing change under a 5 % scale: {worst:.2e} rad");
    // Rounding of coordinates up to 50 m: a few 1e-15 relative.
    assert!(worst < 1e-12, "{worst}");
}
