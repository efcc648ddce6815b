//! Dead reckoning: hand-computed numbers through a whole log, and Monte Carlo consistency of
//! the covariance against the per-wheel noise model it linearizes.
// Helpers outside the #[test] functions unwrap too: a failure there is a test failure.
#![allow(clippy::unwrap_used)]

mod common;

use common::{anees_looks, print_looks, FAMILY_ALPHA};

use nalgebra::{Matrix3, Vector3};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use sensorkit::angle::angle_diff;
use sensorkit::filters::consistency::BandCheck;
use sensorkit::geometry::Pose2;
use sensorkit::log::{OdometryNoise, Record, RobotParams, Stamped};
use sensorkit::odometry::{
    dead_reckon, dead_reckon_log, increment_covariance_from_wheels, increment_from_wheels, DeadReckoningParams,
    OdometrySource, PoseUpdateForm, TimedIncrement, WheelDistances,
};
use sensorkit::uncertainty::UncertainPose2;

fn golden_log() -> Vec<Stamped> {
    let robot = RobotParams {
        wheel_diameter: 0.2,
        encoder_resolution: 500.0,
        gear_ratio: 2.0,
        wheelbase: 0.4,
        odometry_noise: Some(OdometryNoise { k_left: 1e-3, k_right: 2e-3 }),
        encoder_bits: Some(16),
    };
    let mut log = vec![
        Stamped::new(0.0, Record::Robot(robot)),
        Stamped::new(
            0.0,
            Record::Start {
                pose: Pose2::new(1.0, 2.0, 0.5),
                cov: Some(Matrix3::from_diagonal(&Vector3::new(1e-4, 1e-4, 1e-5))),
            },
        ),
    ];
    // Tick increments (500, 600), (500, 600) across the 16-bit wrap, (500, 400), (200, 400),
    // (200, 200) straight, and (0, −200) backward on one wheel.
    let left = [65000, 65500, 464, 964, 1164, 1364, 1364];
    let right = [65000, 65600, 664, 1064, 1464, 1664, 1464];
    for k in 0..7 {
        log.push(Stamped::new(k as f64 * 0.1, Record::Encoders { left: left[k], right: right[k] }));
    }
    log
}

/// The expected poses were computed by hand (a separate script of the course's formulas:
/// c_m = π·0.2/(2·500), ΔU, Δθ, each pose-update form, and P = J1 P J1ᵀ + J2 Q J2ᵀ with
/// Q = Jw diag(k_L|ΔU_L|, k_R|ΔU_R|) Jwᵀ written out as dense products).
#[test]
fn encoder_log_dead_reckons_to_hand_computed_poses_and_covariance() {
    let slide = [
        [1.2736193134732636, 2.211079806110393, 0.6570796326794897],
        [1.5108497626027773, 2.4623643604685754, 0.8141592653589793],
        [1.734720109989993, 2.6350660200134426, 0.6570796326794897],
        [1.8410838466111603, 2.79068520705638, 0.971238898038469],
        [1.911993004358605, 2.8944313317516714, 0.971238898038469],
        [1.8622440382725571, 2.8560531851861453, 0.6570796326794897],
    ];
    let midpoint_last = [1.9123566622846162, 2.805714504286078, 0.6570796326794897];
    let arc_last = [1.9112261957182382, 2.8047116516944737, 0.6570796326794897];
    let arc_cov = Matrix3::new(
        0.005025725729573765,
        -0.005090250297620239,
        -0.008424423281498939,
        -0.005090250297620239,
        0.007429531809340937,
        0.011558596573266331,
        -0.008424423281498939,
        0.011558596573266331,
        0.026320838473814515,
    );
    let slide_cov_00 = 0.007823745643665924;
    let log = golden_log();
    let run = |form| dead_reckon_log(&log, &DeadReckoningParams { form, ..Default::default() }).unwrap();
    let s = run(PoseUpdateForm::Slide);
    assert_eq!((s.source, s.steps, s.trajectory.len()), (OdometrySource::Encoders, 6, 7));
    assert_eq!(s.trajectory.points[0].pose, Pose2::new(1.0, 2.0, 0.5));
    for (k, want) in slide.iter().enumerate() {
        let got = s.trajectory.points[k + 1].pose.to_vector();
        // Same formulas in a different order of operations: ~1e-15.
        assert!((got - Vector3::from(*want)).norm() < 1e-12, "step {}: {got}", k + 1);
    }
    assert!((s.trajectory.points[6].cov.unwrap()[(0, 0)] - slide_cov_00).abs() < 1e-14);
    let m = run(PoseUpdateForm::Midpoint);
    assert!((m.trajectory.points[6].pose.to_vector() - Vector3::from(midpoint_last)).norm() < 1e-12);
    let a = run(PoseUpdateForm::Arc);
    assert!((a.trajectory.points[6].pose.to_vector() - Vector3::from(arc_last)).norm() < 1e-12);
    assert!((a.trajectory.points[6].cov.unwrap() - arc_cov).norm() < 1e-14, "{}", a.trajectory.points[6].cov.unwrap());
    // Midpoint and arc agree to O(ΔU Δθ²) per step; the slide is off by O(ΔU Δθ).
    let (dm, ds) = (
        (m.trajectory.points[6].pose.translation() - a.trajectory.points[6].pose.translation()).norm(),
        (s.trajectory.points[6].pose.translation() - a.trajectory.points[6].pose.translation()).norm(),
    );
    assert!(dm < 2e-3 && ds > 10.0 * dm, "{dm} {ds}");
}

#[test]
fn bad_robot_records_and_missing_parameters_are_clear_errors() {
    let mut log = golden_log();
    log.remove(0);
    let e = dead_reckon_log(&log, &DeadReckoningParams::default()).unwrap_err().to_string();
    assert!(e.contains("before any robot record"), "{e}");
    for (d, b) in [(0.0, 0.4), (-0.2, 0.4), (0.2, 0.0), (0.2, -1.0)] {
        let mut log = golden_log();
        if let Record::Robot(r) = &mut log[0].record {
            r.wheel_diameter = d;
            r.wheelbase = b;
        }
        let e = dead_reckon_log(&log, &DeadReckoningParams::default()).unwrap_err().to_string();
        assert!(e.contains("wheel_diameter") || e.contains("wheelbase"), "{e}");
    }
    assert!(dead_reckon_log(&[], &DeadReckoningParams::default()).is_err());
}

/// The consistency experiment: a curve of 200 steps of 5.75 mm (left wheel 5 mm, right
/// 6.5 mm, b = 0.5 m, 0.6 rad in all), driven by wheels whose true distances are the measured
/// ones plus the per-wheel Gaussian noise σ² = k|ΔU| that the filter models (exact sampling of
/// the model, composed with the exact arc), with `k` chosen for a heading noise of
/// `heading_sigma_deg` per step. `right_scale` ≠ 1 adds a systematic error the filter does not
/// know. Each of `filter_k_scales` is a dead reckoning whose k is that factor times the true
/// one (1.0: the model-matched filter), all scored on the same `runs` sampled truths.
///
/// Why short steps: under the per-wheel model the along-track σ is only b/2 times the heading
/// σ, and the second-order along-track bias of a curved banana, ≈ ΔU σθ² n²/4, grows faster
/// than it. Its ratio to σ_x is ≈ ΔU σθ n^1.5 / (2b): at 0.5°/step and n = 200 it is 0.12 here
/// (ANEES ≈ 3.02), but 2.5 with 10 cm steps, where the linearized covariance is no longer
/// consistent even at this heading noise.
struct Experiment {
    seed: u64,
    runs: usize,
    heading_sigma_deg: f64,
    right_scale: f64,
}

const STEPS: usize = 200;
const LOOKS: usize = 10;

impl Experiment {
    /// The NEES of each run at each of the 10 looks, for each filter.
    fn nees(&self, filter_k_scales: &[f64]) -> Vec<Vec<Vec<f64>>> {
        let b = 0.5;
        let step = 0.005;
        let wheels = WheelDistances { left: step, right: 1.3 * step };
        let sigma_theta = self.heading_sigma_deg.to_radians();
        let k = (sigma_theta * b).powi(2) / (wheels.left.abs() + wheels.right.abs());
        let form = PoseUpdateForm::Arc;
        let looks: Vec<usize> = (1..=LOOKS).map(|i| i * STEPS / LOOKS).collect();
        // Each filter: its trajectory (the same mean for all) and the inverse covariances at the looks.
        let filters: Vec<_> = filter_k_scales
            .iter()
            .map(|&scale| {
                let noise = OdometryNoise { k_left: k * scale, k_right: k * scale };
                let inc = UncertainPose2 {
                    mean: increment_from_wheels(&wheels, b, form),
                    cov: increment_covariance_from_wheels(&wheels, b, form, &noise),
                };
                let incs: Vec<_> = (1..=STEPS).map(|i| TimedIncrement { t: i as f64, increment: inc }).collect();
                let traj = dead_reckon(&UncertainPose2::certain(Pose2::identity()), 0.0, &incs).unwrap();
                let inverses: Vec<Matrix3<f64>> =
                    looks.iter().map(|&s| traj.points[s].cov.unwrap().try_inverse().unwrap()).collect();
                (traj, inverses)
            })
            .collect();
        let mut nees = vec![vec![Vec::new(); LOOKS]; filters.len()];
        let mut rng = ChaCha8Rng::seed_from_u64(self.seed);
        for _ in 0..self.runs {
            let mut truth = Pose2::identity();
            let mut next_look = 0;
            for step in 1..=STEPS {
                let l: f64 = StandardNormal.sample(&mut rng);
                let r: f64 = StandardNormal.sample(&mut rng);
                let true_wheels = WheelDistances {
                    left: wheels.left + (k * wheels.left.abs()).sqrt() * l,
                    right: wheels.right * self.right_scale + (k * wheels.right.abs()).sqrt() * r,
                };
                truth = truth.compose(&increment_from_wheels(&true_wheels, b, form));
                if step == looks[next_look] {
                    for ((traj, inverses), nees) in filters.iter().zip(&mut nees) {
                        let est = traj.points[step].pose;
                        let e = Vector3::new(truth.x - est.x, truth.y - est.y, angle_diff(truth.theta, est.theta));
                        nees[next_look].push(e.dot(&(inverses[next_look] * e)));
                    }
                    next_look = (next_look + 1).min(LOOKS - 1);
                }
            }
        }
        nees
    }
}

/// The looks' ANEES against their bands at the family-wise α = 0.1 % (1 − 0.0001 each), printed.
fn bands(name: &str, nees: &[Vec<f64>]) -> Vec<BandCheck> {
    let b = anees_looks(nees, 3, FAMILY_ALPHA);
    print_looks(name, &(1..=LOOKS).map(|i| i * STEPS / LOOKS).collect::<Vec<_>>(), &b);
    b
}

fn all_inside(b: &[BandCheck]) -> bool {
    b.iter().all(|b| b.inside)
}

/// The check at the family-wise α = 0.1 %: the ANEES at each of the 10 looks inside its exact
/// χ²(3000)/1000 band at 1 − 0.0001, [2.708, 3.311]. Seed sweep (`SENSORKIT_MC_SEED` = 1…20,
/// optimized test build): the model-matched dead reckoning passes for all 20 seeds and the CI
/// seed (looks between 2.749 and 3.228); the one with a 20 % too small k fails for all 20
/// (every look outside; the lowest 3.436).
#[test]
fn dead_reckoning_is_consistent_at_half_a_degree_per_step_and_a_20_percent_too_small_k_is_caught() {
    let seed = sensorkit::testdata::mc_seed(20261213);
    let nees = Experiment { seed, runs: 1000, heading_sigma_deg: 0.5, right_scale: 1.0 }.nees(&[1.0, 0.8]);
    let (model, small_k) = (bands("model", &nees[0]), bands("k×0.8", &nees[1]));
    assert!(all_inside(&model), "the model-matched dead reckoning is inconsistent (seed {seed})");
    assert!(!all_inside(&small_k), "a 20% too small k passes the consistency check (seed {seed})");
}

#[test]
fn dead_reckoning_fails_consistency_at_two_degrees_per_step() {
    let seed = sensorkit::testdata::mc_seed(20261213);
    // 2000 runs: at 1000 the ANEES of the last looks (≈ 3.4–3.5) is only just above the band's
    // 3.31 for some seeds (one look of ten outside for seeds 7 and 9). With 2000 (band
    // [2.792, 3.218]), seeds 1–20 and the CI seed have 3 to 9 of the 10 looks outside.
    let nees = Experiment { seed, runs: 2000, heading_sigma_deg: 2.0, right_scale: 1.0 }.nees(&[1.0]);
    // The linearized covariance misses the banana: the late looks fall outside the band.
    assert!(!all_inside(&bands("2°/step", &nees[0])), "seed {seed}");
}

#[test]
fn an_unmodelled_wheel_diameter_error_makes_the_filter_overconfident() {
    let seed = sensorkit::testdata::mc_seed(20261213);
    // The right wheel is 5 % larger than the filter believes (the mean diameter is off too).
    // Seeds 1–20: the last look's ANEES is 4.46 or more.
    let nees = Experiment { seed, runs: 1000, heading_sigma_deg: 0.5, right_scale: 1.05 }.nees(&[1.0]);
    let a = bands("right wheel +5%", &nees[0]);
    assert!(!all_inside(&a), "seed {seed}");
    // The heading bias grows linearly with distance while σθ grows like its square root, so
    // the ANEES keeps climbing; by the last look it is far above the band.
    assert!(a[9].value > a[9].upper + 1.0 && a[9].value > a[4].value && a[4].value > a[0].value, "{a:?}");
}
