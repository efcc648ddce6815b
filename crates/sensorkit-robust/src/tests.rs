//! Seeded statistical and edge-case tests of the RANSAC engine and its estimators.

use super::*;
use nalgebra::Vector3;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use sensorkit_core::geometry::{Line2, Plane3, Point2, Point3};

/// Seeds of the statistical tests. Each test must pass for every one of them; they were also
/// run by hand for seeds 0..200 (all passed) to check that the bands are not a lottery.
const SEEDS: [u64; 8] = [1, 2, 3, 5, 8, 13, 21, 34];

/// 100 points on `x cos α + y sin α = ρ` with N(0, σ = 5 mm) across it, and 100 uniform
/// outliers in [−5, 5]²: 50 % outliers.
fn noisy_line(line: &Line2, rng: &mut ChaCha8Rng) -> Vec<Point2> {
    let noise = Normal::new(0.0, 0.005).unwrap();
    let (n, t) = (line.normal(), nalgebra::Vector2::new(-line.alpha.sin(), line.alpha.cos()));
    let mut pts: Vec<Point2> = (0..100)
        .map(|_| {
            let s: f64 = rng.random_range(-3.0..3.0);
            Point2::from(n * (line.rho + noise.sample(rng)) + t * s)
        })
        .collect();
    pts.extend((0..100).map(|_| Point2::new(rng.random_range(-5.0..5.0), rng.random_range(-5.0..5.0))));
    pts
}

#[test]
fn ransac_trials_match_the_course_table() {
    assert_eq!(ransac_trials(0.01, 2, 0.05, 100_000), 29956);
    assert_eq!(ransac_trials(0.5, 2, 0.01, 1000), 17);
    assert_eq!(ransac_trials(0.5, 3, 0.01, 1000), 35);
    assert_eq!(ransac_trials(1.0, 3, 0.01, 1000), 1);
    // The table value is above the configured maximum: clamped.
    assert_eq!(ransac_trials(0.01, 2, 0.05, 1000), 1000);
}

#[test]
fn ransac_trials_without_an_answer_give_the_maximum() {
    assert_eq!(ransac_trials(0.0, 2, 0.01, 777), 777);
    // wⁿ = 1e-40: 1 − wⁿ rounds to 1.
    assert_eq!(ransac_trials(1e-20, 2, 0.01, 777), 777);
    assert_eq!(ransac_trials(1e-200, 3, 0.01, 777), 777);
    assert_eq!(ransac_trials(f64::NAN, 2, 0.01, 777), 777);
    assert_eq!(ransac_trials(0.5, 2, 0.0, 777), 777);
    assert_eq!(ransac_trials(0.5, 2, f64::NAN, 777), 777);
    assert_eq!(ransac_trials(-0.5, 2, 0.01, 777), 777);
    assert_eq!(ransac_trials(0.5, 2, 1.0, 777), 1);
    assert_eq!(ransac_trials(0.5, 2, 0.01, 0), 1);
}

#[test]
fn line_with_half_outliers_is_found_within_tolerance() {
    for seed in SEEDS {
        println!("seed {seed}");
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let truth = Line2::new(1.5, 2.5);
        let pts = noisy_line(&truth, &mut rng);
        for scoring in [Scoring::Ransac, Scoring::Msac] {
            let params = RansacParams { threshold: 0.015, scoring, seed, ..Default::default() };
            let fit = ransac(&pts, &LineEstimator, &params).unwrap();
            // σ_α ≈ σ / (L √(n/12)) ≈ 5e-3 / (6 · 2.9) ≈ 3e-4 and σ_ρ ≈ σ/√n ≈ 5e-4 (plus the
            // ρ–α correlation over a 3 m lever): 5e-3 is > 10σ for both.
            assert!((fit.model.rho - truth.rho).abs() < 5e-3, "seed {seed}: {:?}", fit.model);
            assert!(
                sensorkit_core::angle::angle_diff(fit.model.alpha, truth.alpha).abs() < 5e-3,
                "seed {seed}: {:?}",
                fit.model
            );
            // 3σ band keeps 99.7 % of the 100 inliers; fewer than 95 has probability < 1e-6.
            // Outliers falling in the 3 cm × 6 m band: about 0.2 expected, 5 is far out.
            let true_inliers = fit.inliers.iter().filter(|&&i| i < 100).count();
            assert!(true_inliers >= 95 && fit.inliers.len() - true_inliers <= 5, "seed {seed}: {fit:?}");
            assert_eq!(fit.stop_reason, StopReason::Confident);
            // About 50 % inliers: ~17 trials (fewer when outliers in the band raise w).
            assert!(fit.trials >= 5 && fit.trials < 100, "seed {seed}: {} trials", fit.trials);
        }
    }
}

#[test]
fn plane_with_half_outliers_is_found_within_tolerance() {
    let noise = Normal::new(0.0, 0.005).unwrap();
    let truth = Plane3::new(Vector3::new(0.2, -0.3, 1.0), 1.2).unwrap();
    let n = truth.normal.into_inner();
    let u = n.cross(&Vector3::x()).normalize();
    let v = n.cross(&u);
    for seed in SEEDS {
        println!("seed {seed}");
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut pts: Vec<Point3> = (0..300)
            .map(|_| {
                let (a, b): (f64, f64) = (rng.random_range(-2.0..2.0), rng.random_range(-2.0..2.0));
                Point3::from(n * (-truth.d + noise.sample(&mut rng)) + u * a + v * b)
            })
            .collect();
        pts.extend((0..300).map(|_| {
            Point3::new(rng.random_range(-3.0..3.0), rng.random_range(-3.0..3.0), rng.random_range(-3.0..3.0))
        }));
        let params = RansacParams { threshold: 0.015, seed, ..Default::default() };
        let fit = ransac(&pts, &PlaneEstimator, &params).unwrap();
        // σ of the normal ≈ σ / (2.3 · √300) ≈ 1.3e-4 rad; 5e-3 is a wide band.
        let dn = (fit.model.normal.into_inner() - n).norm();
        assert!(dn < 5e-3 && (fit.model.d - truth.d).abs() < 5e-3, "seed {seed}: {:?}", fit.model);
        let true_inliers = fit.inliers.iter().filter(|&&i| i < 300).count();
        assert!(true_inliers >= 290, "seed {seed}: {true_inliers}");
    }
}

#[test]
fn circle_with_outliers_is_found_within_tolerance() {
    let noise = Normal::new(0.0, 0.005).unwrap();
    for seed in SEEDS {
        println!("seed {seed}");
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut pts: Vec<Point2> = (0..60)
            .map(|_| {
                let a: f64 = rng.random_range(-3.0..3.0);
                let r = 0.4 + noise.sample(&mut rng);
                Point2::new(2.0 + r * a.cos(), -1.0 + r * a.sin())
            })
            .collect();
        pts.extend((0..60).map(|_| Point2::new(rng.random_range(0.0..4.0), rng.random_range(-3.0..1.0))));
        let params = RansacParams { threshold: 0.015, seed, ..Default::default() };
        let fit = ransac(&pts, &CircleEstimator, &params).unwrap();
        // σ of the centre and radius ≈ σ/√(n/2) ≈ 1e-3; 1e-2 is a wide band.
        assert!((fit.model.center - Point2::new(2.0, -1.0)).norm() < 1e-2, "seed {seed}: {:?}", fit.model);
        assert!((fit.model.radius - 0.4).abs() < 1e-2, "seed {seed}: {:?}", fit.model);
        assert!(fit.inliers.iter().filter(|&&i| i < 60).count() >= 56, "seed {seed}");
    }
}

#[test]
fn same_seed_gives_the_same_result() {
    let mut data_rng = ChaCha8Rng::seed_from_u64(99);
    let pts = noisy_line(&Line2::new(0.7, -1.0), &mut data_rng);
    let params = RansacParams { threshold: 0.015, scoring: Scoring::Msac, seed: 5, ..Default::default() };
    let a = ransac(&pts, &LineEstimator, &params).unwrap();
    let b = ransac(&pts, &LineEstimator, &params).unwrap();
    assert_eq!(a, b);
}

#[test]
fn too_few_identical_or_collinear_points_have_no_consensus() {
    let params = RansacParams::default();
    assert!(ransac(&[Point2::new(1.0, 2.0)], &LineEstimator, &params).is_none());
    assert!(ransac(&[] as &[Point3], &PlaneEstimator, &params).is_none());
    let same2 = vec![Point2::new(1.0, 2.0); 50];
    assert!(ransac(&same2, &LineEstimator, &params).is_none());
    let same3 = vec![Point3::new(1.0, 2.0, 3.0); 50];
    let none = ransac(&same3, &PlaneEstimator, &params);
    assert!(none.is_none());
    let collinear: Vec<Point3> = (0..50).map(|i| Point3::new(i as f64, 1.0 - i as f64, 2.0)).collect();
    assert!(ransac(&collinear, &PlaneEstimator, &params).is_none());
    let collinear2: Vec<Point2> = (0..50).map(|i| Point2::new(i as f64, 1.0)).collect();
    assert!(ransac(&collinear2, &CircleEstimator, &params).is_none());
    let nan = vec![Point2::new(f64::NAN, 0.0); 10];
    assert!(ransac(&nan, &LineEstimator, &params).is_none());
    let bad = RansacParams { threshold: f64::NAN, ..Default::default() };
    assert!(ransac(&collinear2, &LineEstimator, &bad).is_none());
}

#[test]
fn consensus_threshold_accepts_early_or_fails_after_max_trials() {
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    let pts = noisy_line(&Line2::new(1.0, 0.5), &mut rng);
    let params = RansacParams { threshold: 0.015, consensus_threshold: Some(80), seed: 4, ..Default::default() };
    let fit = ransac(&pts, &LineEstimator, &params).unwrap();
    assert_eq!(fit.stop_reason, StopReason::ConsensusReached);
    assert!(fit.trials < 1000 && fit.inliers.len() >= 80);
    let impossible = RansacParams { consensus_threshold: Some(150), max_trials: 50, ..params };
    assert!(ransac(&pts, &LineEstimator, &impossible).is_none());
}

#[test]
fn fixed_trials_run_exactly_the_maximum() {
    let mut rng = ChaCha8Rng::seed_from_u64(6);
    let pts = noisy_line(&Line2::new(1.0, 0.5), &mut rng);
    let params = RansacParams { threshold: 0.015, adaptive: false, max_trials: 123, seed: 6, ..Default::default() };
    let fit = ransac(&pts, &LineEstimator, &params).unwrap();
    assert_eq!((fit.trials, fit.stop_reason), (123, StopReason::MaxTrials));
}

#[test]
fn sequential_extraction_finds_two_lines_with_disjoint_inliers() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let mut pts = noisy_line(&Line2::new(1.0, 0.0), &mut rng);
    pts.extend(noisy_line(&Line2::new(2.0, 1.5), &mut rng).into_iter().take(100));
    let params = RansacParams { threshold: 0.015, seed: 11, ..Default::default() };
    let seq = SequentialParams { max_models: 5, min_fraction: 0.2 };
    let found = ransac_sequential(&pts, &LineEstimator, &params, &seq);
    assert_eq!(found.len(), 2, "{found:?}");
    let mut seen = vec![false; pts.len()];
    for f in &found {
        for &i in &f.inliers {
            assert!(!seen[i]);
            seen[i] = true;
        }
    }
    let alphas: Vec<f64> = found.iter().map(|f| f.model.alpha).collect();
    assert!(alphas.iter().any(|a| a.abs() < 5e-3) && alphas.iter().any(|a| (a - 1.5).abs() < 5e-3), "{alphas:?}");
}

#[test]
fn result_is_the_same_with_and_without_the_parallel_feature() {
    // Golden values, identical for `cargo test` and `cargo test --features parallel`: the
    // random stream is drawn in fixed batches whatever the thread count.
    let mut data_rng = ChaCha8Rng::seed_from_u64(2024);
    let pts = noisy_line(&Line2::new(0.9, 0.4), &mut data_rng);
    let params = RansacParams { threshold: 0.015, scoring: Scoring::Msac, seed: 77, ..Default::default() };
    let fit = ransac(&pts, &LineEstimator, &params).unwrap();
    println!("{} trials, {} inliers, rho {:.17}", fit.trials, fit.inliers.len(), fit.model.rho);
    assert_eq!((fit.trials, fit.inliers.len()), (19, 99));
    // Bit-identical model: the refit sums in the same order in both builds. (The closed-form
    // TLS refit of `LineMoments` gives 1e-15 below the former eigen-decomposition refit.)
    assert_eq!(fit.model.rho, 0.900_324_639_003_822_8);
}

/// A minimal solver with two solutions per sample, only one of them right: the line through
/// the two points, pushed after a decoy through the first point and perpendicular to them (as
/// the 7-point fundamental matrix or P3P give up to three or four candidates).
struct TwoCandidateLines;

impl Estimator for TwoCandidateLines {
    type Point = Point2;
    type Model = Line2;

    fn sample_size(&self) -> usize {
        2
    }

    fn fit_minimal(&self, points: &[Point2], sample: &[usize], models: &mut Vec<Line2>) {
        let (a, b) = (points[sample[0]], points[sample[1]]);
        let Some(right) = Line2::from_points(&a, &b) else { return };
        let along = nalgebra::Vector2::new(-right.alpha.sin(), right.alpha.cos());
        models.push(Line2::new(along.dot(&a.coords), along.y.atan2(along.x)));
        models.push(right);
    }

    fn residual(&self, model: &Line2, point: &Point2) -> f64 {
        model.signed_distance(point)
    }

    fn refit(&self, points: &[Point2], inliers: &[usize]) -> Option<Line2> {
        LineEstimator.refit(points, inliers)
    }
}

#[test]
fn a_minimal_solver_with_two_candidates_per_sample_finds_the_right_one() {
    for seed in SEEDS {
        println!("seed {seed}");
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let truth = Line2::new(1.5, 2.5);
        let pts = noisy_line(&truth, &mut rng);
        let params = RansacParams { threshold: 0.015, seed, ..Default::default() };
        let fit = ransac(&pts, &TwoCandidateLines, &params).unwrap();
        // The right candidate is the second of each pair: an engine that kept one model per
        // sample would only ever see decoys, which hold a handful of points each.
        assert!((fit.model.rho - truth.rho).abs() < 5e-3, "seed {seed}: {:?}", fit.model);
        assert!(sensorkit_core::angle::angle_diff(fit.model.alpha, truth.alpha).abs() < 5e-3, "seed {seed}");
        assert!(fit.inliers.iter().filter(|&&i| i < 100).count() >= 95, "seed {seed}: {fit:?}");
        // Trials count samples, not candidates.
        let fixed = RansacParams { adaptive: false, max_trials: 50, ..params };
        let fit = ransac(&pts, &TwoCandidateLines, &fixed).unwrap();
        assert_eq!((fit.trials, fit.degenerate_trials), (50, 0));
    }
}

#[test]
fn the_sequential_engine_follows_the_callers_keep_discard_and_stop() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let mut pts = noisy_line(&Line2::new(1.0, 0.0), &mut rng);
    pts.extend(noisy_line(&Line2::new(2.0, 1.5), &mut rng).into_iter().take(100));
    let params = RansacParams { threshold: 0.015, seed: 11, ..Default::default() };
    let seq = SequentialParams { max_models: 5, min_fraction: 0.2 };
    // Discard the line at α = 0: it leaves the pool, and only the other one is kept.
    let mut rounds = 0;
    let kept = sequential_ransac(
        pts.clone(),
        |_| LineEstimator,
        &params,
        &seq,
        |round| {
            rounds += 1;
            let taken = round.fit.inliers.clone();
            assert!(taken.iter().all(|&k| k < round.points.len() && round.original[k] < 300));
            if round.fit.model.alpha.abs() < 0.1 {
                SequentialStep::Discard { taken }
            } else {
                SequentialStep::Keep { output: (round.fit.model, round.original_indices(&taken)), taken }
            }
        },
    );
    assert_eq!((rounds, kept.len()), (2, 1), "{kept:?}");
    assert!((kept[0].0.alpha - 1.5).abs() < 5e-3 && kept[0].1.iter().filter(|&&i| i >= 200).count() >= 95);
    // Stop at once: nothing kept; a round that takes nothing ends the loop instead of repeating.
    let none: Vec<()> = sequential_ransac(pts.clone(), |_| LineEstimator, &params, &seq, |_| SequentialStep::Stop);
    assert!(none.is_empty());
    let mut calls = 0;
    let idle = sequential_ransac(
        pts.clone(),
        |_| LineEstimator,
        &params,
        &seq,
        |_| {
            calls += 1;
            SequentialStep::Keep { output: (), taken: Vec::new() }
        },
    );
    assert_eq!((calls, idle.len()), (1, 1));
    // The plain use keeps both lines, as the engine with "keep and take the inliers" does.
    let plain = ransac_sequential(&pts, &LineEstimator, &params, &seq);
    let hooked = sequential_ransac(
        pts.clone(),
        |_| LineEstimator,
        &params,
        &seq,
        |round| {
            let taken = round.fit.inliers.clone();
            SequentialStep::Keep { output: round.original_indices(&taken), taken }
        },
    );
    assert_eq!(plain.iter().map(|f| f.inliers.clone()).collect::<Vec<_>>(), hooked);
}
