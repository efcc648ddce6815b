//! EKF-SLAM on simulated worlds: accuracy against dead reckoning, the robot's consistency over
//! 100 Monte Carlo runs, and data association precision and recall in clutter.
//!
//! The world (generated here, so that the filter's noise model is exactly the simulator's): a
//! robot drives loops of radius 10 m in 0.5 m steps among point landmarks in the annulus
//! 6–14 m, and sees them by range and bearing within 6 m and ±90° (σ_r = 5 cm, σ_b = 0.5°).
//! Odometry noise per step: σ = 2 cm forward, 1 cm lateral, 0.3° heading (the brief caps
//! heading noise at 0.5° per step).

use nalgebra::{Matrix2, Matrix3, Vector2, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use sensorkit::angle::{angle_diff, wrap_angle};
use sensorkit::filters::consistency::{anees, nees};
use sensorkit::geometry::Pose2;
use sensorkit::slam::{slam_step, Association, SensorFootprint, SlamObservation, SlamParams, SlamState, StepMotion};
use std::collections::HashMap;

const STEP: f64 = 0.5;
const RADIUS: f64 = 10.0;
const SIGMA_XY: [f64; 2] = [0.02, 0.01];
const SIGMA_R: f64 = 0.05;
const SIGMA_B: f64 = 0.5 * std::f64::consts::PI / 180.0;
const MAX_RANGE: f64 = 6.0;
const HALF_FOV: f64 = std::f64::consts::FRAC_PI_2;

/// The test's seed, or `SLAM_SEED` from the environment (to check other seeds by hand).
fn seed_or(default: u64) -> u64 {
    std::env::var("SLAM_SEED").ok().and_then(|s| s.parse().ok()).unwrap_or(default)
}

fn q(heading_sigma: f64) -> Matrix3<f64> {
    Matrix3::from_diagonal(&Vector3::new(SIGMA_XY[0].powi(2), SIGMA_XY[1].powi(2), heading_sigma.powi(2)))
}

fn r() -> Matrix2<f64> {
    Matrix2::new(SIGMA_R * SIGMA_R, 0.0, 0.0, SIGMA_B * SIGMA_B)
}

/// Landmarks in the annulus, at least `min_sep` apart; with `close_pairs`, every other one has a
/// twin `pair_sep` away (closer than the robot's pose error at loop closure).
fn world(rng: &mut ChaCha8Rng, count: usize, min_sep: f64, close_pairs: Option<f64>) -> Vec<Vector2<f64>> {
    let mut out: Vec<Vector2<f64>> = Vec::new();
    while out.len() < count {
        let (a, rr) = (rng.random_range(-std::f64::consts::PI..std::f64::consts::PI), rng.random_range(6.0..14.0));
        let p = Vector2::new(rr * a.cos(), rr * a.sin());
        // Not on the robot's path (radius 10 m), where a range could come out ≤ 0.
        if (rr - RADIUS).abs() > 1.0 && out.iter().all(|q| (q - p).norm() >= min_sep) {
            out.push(p);
            if let Some(sep) = close_pairs {
                let b = rng.random_range(-std::f64::consts::PI..std::f64::consts::PI);
                out.push(p + Vector2::new(sep * b.cos(), sep * b.sin()));
            }
        }
    }
    out
}

/// One simulated run: true poses, noisy increments, and observations with their true ids
/// (`None` for clutter).
struct Run {
    heading_sigma: f64,
    truth: Vec<Pose2>,
    increments: Vec<Pose2>,
    observations: Vec<Vec<(SlamObservation, Option<u64>)>>,
}

fn simulate(
    rng: &mut ChaCha8Rng,
    landmarks: &[Vector2<f64>],
    steps: usize,
    clutter_per_step: f64,
    heading_deg: f64,
) -> Run {
    let heading_sigma = heading_deg.to_radians();
    let n01 = Normal::new(0.0, 1.0).unwrap();
    let turn = STEP / RADIUS;
    let mut pose = Pose2::new(RADIUS, 0.0, std::f64::consts::FRAC_PI_2);
    let (mut truth, mut increments, mut observations) = (vec![pose], Vec::new(), Vec::new());
    for _ in 0..steps {
        let u = Pose2::new(STEP, 0.0, turn);
        pose = pose.compose(&u);
        truth.push(pose);
        increments.push(Pose2::new(
            u.x + SIGMA_XY[0] * n01.sample(rng),
            u.y + SIGMA_XY[1] * n01.sample(rng),
            u.theta + heading_sigma * n01.sample(rng),
        ));
        let mut obs = Vec::new();
        for (id, l) in landmarks.iter().enumerate() {
            let d = l - pose.translation();
            let (range, bearing) = (d.norm(), angle_diff(d.y.atan2(d.x), pose.theta));
            if range <= MAX_RANGE && bearing.abs() <= HALF_FOV {
                let z = SlamObservation::point(
                    range + SIGMA_R * n01.sample(rng),
                    wrap_angle(bearing + SIGMA_B * n01.sample(rng)),
                    r(),
                    Some(id as u64),
                );
                obs.push((z, Some(id as u64)));
            }
        }
        // Clutter: Poisson-like count (Bernoulli per slot), uniform in the footprint.
        for _ in 0..4 {
            if rng.random::<f64>() < clutter_per_step / 4.0 {
                let z = SlamObservation::point(
                    rng.random_range(1.0..MAX_RANGE),
                    rng.random_range(-HALF_FOV..HALF_FOV),
                    r(),
                    None,
                );
                obs.push((z, None));
            }
        }
        observations.push(obs);
    }
    Run { heading_sigma, truth, increments, observations }
}

fn start(run: &Run) -> SlamState {
    SlamState::new(&run.truth[0], &Matrix3::zeros(), 64).unwrap()
}

/// Runs SLAM; returns the estimated poses and the association counts
/// (correct, wrong, missed, where `missed` counts observations of mapped true landmarks left unpaired).
fn run_slam(run: &Run, params: &SlamParams) -> (Vec<Pose2>, Vec<Matrix3<f64>>, [usize; 3]) {
    let mut s = start(run);
    let mut poses = vec![s.robot()];
    let mut covs = vec![s.robot_cov()];
    let mut map_truth: HashMap<u64, Option<u64>> = HashMap::new();
    let mut counts = [0usize; 3];
    for (u, obs) in run.increments.iter().zip(&run.observations) {
        let z: Vec<SlamObservation> = obs.iter().map(|o| o.0).collect();
        // Which true landmarks the map holds before this step.
        let mapped: Vec<Option<u64>> = s.landmarks.iter().map(|l| map_truth.get(&l.id).copied().flatten()).collect();
        let rep =
            slam_step(&mut s, &StepMotion::Increment { delta: *u, cov: q(run.heading_sigma) }, &z, params).unwrap();
        for (i, (_, truth)) in obs.iter().enumerate() {
            match (rep.created[i], rep.pairing[i]) {
                (true, Some(id)) => {
                    map_truth.insert(id, *truth);
                }
                (false, Some(id)) => {
                    if map_truth.get(&id).copied().flatten() == *truth && truth.is_some() {
                        counts[0] += 1;
                    } else {
                        counts[1] += 1;
                        if std::env::var("SLAM_DEBUG").is_ok() {
                            println!(
                                "step {} wrong: obs truth {:?} (z {:?}) -> map {id} truth {:?}; candidates {}",
                                s.step,
                                truth,
                                z[i].z,
                                map_truth.get(&id),
                                rep.jcbb_nodes
                            );
                        }
                    }
                }
                _ => {
                    if truth.is_some() && mapped.contains(truth) {
                        counts[2] += 1;
                    }
                }
            }
        }
        poses.push(s.robot());
        covs.push(s.robot_cov());
    }
    (poses, covs, counts)
}

fn dead_reckoning(run: &Run) -> Vec<Pose2> {
    let mut p = run.truth[0];
    let mut out = vec![p];
    for u in &run.increments {
        p = p.compose(u);
        out.push(p);
    }
    out
}

fn ate(est: &[Pose2], truth: &[Pose2]) -> f64 {
    let s: f64 = est.iter().zip(truth).map(|(e, t)| (e.translation() - t.translation()).norm_squared()).sum();
    (s / est.len() as f64).sqrt()
}

fn robot_nees(est: &Pose2, cov: &Matrix3<f64>, truth: &Pose2) -> f64 {
    let e = Vector3::new(truth.x - est.x, truth.y - est.y, angle_diff(truth.theta, est.theta));
    nees(&e, cov).unwrap_or_else(|err| panic!("{err}: P = {cov}, e = {e}"))
}

/// Two loops with JCBB: the trajectory error is a fraction of dead reckoning's. Seeds checked
/// by hand (`SLAM_SEED=N`): 11 → 0.24 m vs 0.99 m, 1 → 0.23 vs 0.55, 2 → 0.19 vs 0.94,
/// 4 → 0.11 vs 0.63.
#[test]
fn slam_trajectory_error_is_well_below_dead_reckoning_after_two_loops() {
    let seed = seed_or(11);
    println!("seed {seed}");
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let lm = world(&mut rng, 40, 1.5, None);
    let run = simulate(&mut rng, &lm, 252, 0.0, 0.3);
    let params = SlamParams { association: Association::Jcbb, ..Default::default() };
    let (poses, _, counts) = run_slam(&run, &params);
    let (a_slam, a_dr) = (ate(&poses, &run.truth), ate(&dead_reckoning(&run), &run.truth));
    println!("ATE slam {a_slam:.3} m, dead reckoning {a_dr:.3} m, association {counts:?}");
    assert!(a_slam < 0.5 * a_dr, "ATE {a_slam} vs dead reckoning {a_dr}");
    assert!(a_slam < 0.3, "ATE {a_slam}");
}

/// The robot's ANEES over 100 runs, at 5 spaced steps of one loop (known association, so that
/// only the filter is tested), each against its two-sided band at 1 − 0.05/5 (Bonferroni: the
/// family is at 95%). Standard EKF-SLAM is optimistic as heading uncertainty grows (Bailey et
/// al. 2006); at 0.3°/step over one loop it stays inside. Seed 3: ANEES 2.92–3.10 (standard)
/// and 2.89–3.13 (FEJ) in the band [2.41, 3.67]; time-averaged 3.03 and 3.05, so FEJ brings
/// no measurable gain in this regime. Seeds 1, 2, 4 by hand (`SLAM_SEED=N`): every checked
/// step inside the band (ANEES 2.71–3.52), time-averaged 3.09 / 2.83 / 2.83 standard and
/// 3.03 / 2.77 / 2.79 FEJ: FEJ is at most slightly less optimistic.
#[test]
fn robot_anees_over_100_runs_lies_in_its_band_with_and_without_fej() {
    let seed = seed_or(3);
    println!("seed {seed}");
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let checks = [25usize, 50, 75, 100, 125];
    let runs = 100;
    let mut nees_std = vec![Vec::new(); checks.len()];
    let mut nees_fej = vec![Vec::new(); checks.len()];
    let mut mean_std = 0.0;
    let mut mean_fej = 0.0;
    for _ in 0..runs {
        let lm = world(&mut rng, 30, 1.5, None);
        let run = simulate(&mut rng, &lm, 126, 0.0, 0.3);
        for (fej, out, mean) in [(false, &mut nees_std, &mut mean_std), (true, &mut nees_fej, &mut mean_fej)] {
            let params = SlamParams { association: Association::Known, fej, ..Default::default() };
            let (poses, covs, _) = run_slam(&run, &params);
            for (c, &k) in checks.iter().enumerate() {
                out[c].push(robot_nees(&poses[k], &covs[k], &run.truth[k]));
            }
            *mean += (1..poses.len()).map(|k| robot_nees(&poses[k], &covs[k], &run.truth[k])).sum::<f64>()
                / ((poses.len() - 1) * runs) as f64;
        }
    }
    println!("time-averaged ANEES: standard {mean_std:.2}, FEJ {mean_fej:.2} (3 is consistent)");
    let p = 1.0 - 0.05 / checks.len() as f64;
    for (c, &k) in checks.iter().enumerate() {
        let a = anees(&nees_std[c], 3, p).unwrap();
        let f = anees(&nees_fej[c], 3, p).unwrap();
        println!("step {k}: ANEES standard {:.2}, FEJ {:.2}, band [{:.2}, {:.2}]", a.value, f.value, a.lower, a.upper);
        assert!(a.inside, "standard EKF-SLAM at step {k}: {a:?}");
        assert!(f.inside, "FEJ EKF-SLAM at step {k}: {f:?}");
    }
}

/// Clutter (a spurious detection every fourth step on average, uniform in the field of view) and
/// close pairs (every landmark has a twin 1 m away, a few times the robot's position error at loop
/// closure with 0.5°/step of heading noise): JCBB keeps precision ≥ 0.99 and recall ≥ 0.95, and
/// makes no more wrong pairings than ICNN. Five worlds of two loops each. Seed sweep by hand
/// (`SLAM_SEED=N`), JCBB precision / recall (wrong pairings) vs ICNN precision (wrong):
/// 1 → 0.9995 / 0.994 (1) vs 0.9991 (2); 2 → 0.9990 / 0.986 (2) vs 0.985 (31);
/// 3 → 1.0000 / 0.981 (0) vs 0.991 (18); 4 → 0.9995 / 0.979 (1) vs 0.964 (72);
/// 5 → 0.9980 / 0.974 (4) vs 0.970 (60); 7 → 0.9995 / 0.980 (1) vs 0.977 (49);
/// 8 → 0.9932 / 0.968 (14) vs 0.992 (16); 9 → 0.9923 / 0.980 (16) vs 0.978 (46);
/// 10 → 0.9995 / 0.989 (1) vs 0.979 (43); 11 → 0.9986 / 0.982 (3) vs 0.981 (41);
/// 12 → 0.9995 / 0.984 (1) vs 0.970 (59); 13 → 0.9995 / 0.977 (1) vs 0.978 (47).
/// Before ambiguity rejection and the spread rule (see `slam::association`), JCBB had the
/// wrong pairings of ICNN where a twin seen alone at the loop closure fell into its mapped
/// twin's gate: 0.977 (49) for seed 7, 0.975 (50) for seed 4, 0.971 (59) for seed 5.
#[test]
fn jcbb_is_precise_in_clutter_and_beats_nearest_neighbour() {
    let seed = seed_or(7);
    println!("seed {seed}");
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let fp = SensorFootprint { max_range: 0.9 * MAX_RANGE, half_fov: 80f64.to_radians() };
    let (mut jc, mut nn) = ([0usize; 3], [0usize; 3]);
    for _ in 0..5 {
        let lm = world(&mut rng, 20, 3.0, Some(1.0));
        let run = simulate(&mut rng, &lm, 252, 0.25, 0.5);
        for (assoc, acc) in [(Association::Jcbb, &mut jc), (Association::NearestNeighbour, &mut nn)] {
            let params = SlamParams { association: assoc, footprint: Some(fp), ..Default::default() };
            let (_, _, c) = run_slam(&run, &params);
            for t in 0..3 {
                acc[t] += c[t];
            }
        }
    }
    let pr = |c: [usize; 3]| (c[0] as f64 / (c[0] + c[1]) as f64, c[0] as f64 / (c[0] + c[2]) as f64);
    let (jp, jr) = pr(jc);
    let (np, nr) = pr(nn);
    println!("JCBB precision {jp:.4} recall {jr:.4} {jc:?}; ICNN precision {np:.4} recall {nr:.4} {nn:?}");
    assert!(jp >= 0.99, "JCBB precision {jp}");
    assert!(jr >= 0.95, "JCBB recall {jr}");
    assert!(jc[1] <= nn[1], "JCBB wrong pairings {} vs ICNN {}", jc[1], nn[1]);
}

/// Wall lines: a square room (walls x = ±8, y = ±8, one of them at α = π, on the seam), seen
/// as (ρ, α) from the robot (σ_ρ = 2 cm, σ_α = 0.5°) while it drives one loop; known
/// association. The walls end within 3σ of their truth (their final σ from P) and the path is
/// better than dead reckoning. Seed 5 (and 1, 2 by hand with `SLAM_SEED`).
#[test]
fn wall_lines_are_mapped_on_the_seam_and_correct_the_path() {
    use sensorkit::geometry::Line2;
    let seed = seed_or(5);
    println!("seed {seed}");
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let n01 = Normal::new(0.0, 1.0).unwrap();
    let walls = [
        Line2::new(8.0, 0.0),
        Line2::new(8.0, std::f64::consts::FRAC_PI_2),
        Line2::new(8.0, std::f64::consts::PI),
        Line2::new(8.0, -std::f64::consts::FRAC_PI_2),
    ];
    let (sr, sa) = (0.02, 0.5f64.to_radians());
    let rl = Matrix2::new(sr * sr, 0.0, 0.0, sa * sa);
    let run = simulate(&mut rng, &[], 126, 0.0, 0.5);
    let mut s = SlamState::new(&run.truth[0], &Matrix3::zeros(), 8).unwrap();
    let params = SlamParams { association: Association::Known, ..Default::default() };
    let mut poses = vec![s.robot()];
    for (k, u) in run.increments.iter().enumerate() {
        let pose = run.truth[k + 1];
        let obs: Vec<SlamObservation> = walls
            .iter()
            .enumerate()
            .map(|(id, w)| {
                let l = w.transform(&pose.inverse());
                SlamObservation::line(
                    l.rho + sr * n01.sample(&mut rng),
                    wrap_angle(l.alpha + sa * n01.sample(&mut rng)),
                    rl,
                    Some(id as u64),
                )
            })
            .collect();
        slam_step(&mut s, &StepMotion::Increment { delta: *u, cov: q(run.heading_sigma) }, &obs, &params).unwrap();
        poses.push(s.robot());
    }
    assert_eq!(s.landmarks.len(), 4);
    for k in 0..4 {
        let truth = walls[s.landmarks[k].id as usize];
        let (m, c) = (s.landmark_mean(k), s.landmark_cov(k));
        let (e_rho, e_alpha) = (m[0] - truth.rho, angle_diff(m[1], truth.alpha));
        println!(
            "wall {}: ρ error {e_rho:.4} m (σ {:.4}), α error {e_alpha:.5} rad (σ {:.5})",
            s.landmarks[k].id,
            c[(0, 0)].sqrt(),
            c[(1, 1)].sqrt()
        );
        assert!(m[0] >= 0.0 && m[1] > -std::f64::consts::PI && m[1] <= std::f64::consts::PI);
        assert!(e_rho.abs() < 3.0 * c[(0, 0)].sqrt() + 1e-3, "wall {k}: ρ error {e_rho}");
        assert!(e_alpha.abs() < 3.0 * c[(1, 1)].sqrt() + 1e-4, "wall {k}: α error {e_alpha}");
    }
    let (a_slam, a_dr) = (ate(&poses, &run.truth), ate(&dead_reckoning(&run), &run.truth));
    println!("ATE with walls {a_slam:.3} m, dead reckoning {a_dr:.3} m");
    assert!(a_slam < a_dr, "ATE {a_slam} vs dead reckoning {a_dr}");
}
