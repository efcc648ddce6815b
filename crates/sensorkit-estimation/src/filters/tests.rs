//! Tests of the filter algebra: the course example, the Joseph form, gating, bad input,
//! UKF against KF, and the consistency tooling.

use super::consistency::*;
use super::*;
use nalgebra::{Matrix1, Matrix2, Matrix2x3, Matrix3, SVector, Vector1, Vector2, Vector3};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use sensorkit_core::uncertainty::unscented::UnscentedParams;
use sensorkit_core::uncertainty::Gaussian;
use sensorkit_core::Error;

fn course_update() -> Update<1, 1> {
    let prior = Gaussian::new(Vector1::new(1.75), Matrix1::new(0.0144)).unwrap();
    kf_update(
        &prior,
        &Vector1::new(1.1),
        &Matrix1::new(-1.0),
        &Vector1::new(3.0),
        &Matrix1::new(0.000121),
        &UpdateParams::default(),
    )
    .unwrap()
}

#[test]
fn course_1d_example_matches_the_closed_form() {
    let up = course_update();
    let (p, r, h) = (0.0144, 0.000121, -1.0);
    let k = p * h / (h * h * p + r);
    assert!((up.gain[0] - k).abs() < 1e-12);
    assert!((up.gain[0] + 0.991_667_2).abs() < 1e-7, "K = {}", up.gain[0]);
    let x = 1.75 + k * (1.1 - (-1.75 + 3.0));
    assert!((up.state.mean[0] - x).abs() < 1e-12);
    assert!((up.state.mean[0] - 1.898_750_1).abs() < 1e-7);
    let post = p * r / (p + r);
    assert!((up.state.cov[0] - post).abs() < 1e-12);
    assert!((up.state.cov[0] - 1.199_917e-4).abs() < 1e-10);
    assert!((up.state.cov[0].sqrt() - 0.010_954_1).abs() < 1e-7);
    assert!((up.innovation[0] + 0.15).abs() < 1e-12);
    assert!((up.innovation_cov[0] - (p + r)).abs() < 1e-15);
    assert!((up.nis - 0.15 * 0.15 / (p + r)).abs() < 1e-12);
}

#[test]
fn course_1d_example_reproduces_the_printed_digits() {
    let up = course_update();
    assert_eq!(format!("{:.3}", up.state.mean[0]), "1.899");
    assert_eq!(format!("{:.6}", up.state.cov[0]), "0.000120");
    assert_eq!(format!("{:.3}", up.state.cov[0].sqrt()), "0.011");
    assert_eq!(format!("{:.6}", up.gain[0].abs()), "0.991667");
}

#[test]
fn joseph_form_matches_monte_carlo_for_a_suboptimal_gain_and_the_short_form_does_not() {
    // Seeds 1–20 pass (SENSORKIT_MC_SEED): the margins are ~6 standard errors.
    let seed = sensorkit_core::testdata::mc_seed(20261213);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let p = Matrix2::new(0.5, 0.1, 0.1, 0.3);
    let h = nalgebra::Matrix1x2::new(1.0, 0.5);
    let r = Matrix1::new(0.4);
    let s = h * p * h.transpose() + r;
    let k_opt = p * h.transpose() / s[0];
    let k = k_opt * 1.1; // deliberately 10% off
    let joseph = joseph_covariance(&p, &k, &h, &r);
    let short = short_form_covariance(&p, &k, &h);
    let prior = Gaussian::new(Vector2::zeros(), p).unwrap();
    let a = Matrix2::identity() - k * h;
    let n = 200_000;
    let mut mc = Matrix2::zeros();
    for _ in 0..n {
        let e = prior.sample(&mut rng);
        let v: f64 = StandardNormal.sample(&mut rng);
        let post = a * e - k * (v * r[0].sqrt());
        mc += post * post.transpose();
    }
    mc /= n as f64;
    // MC standard error of a variance is √(2/n) ≈ 0.3% relative, so 2% is ~6σ.
    let rel = |m: &Matrix2<f64>| (m - mc).norm() / mc.norm();
    println!("Joseph {:.4}, short {:.4} relative to MC", rel(&joseph), rel(&short));
    assert!(rel(&joseph) < 0.02);
    assert!(rel(&short) > 0.05, "the short form is expected to be clearly wrong here");
    // At the optimal gain all three forms agree.
    let j_opt = joseph_covariance(&p, &k_opt, &h, &r);
    let s_opt = short_form_covariance(&p, &k_opt, &h);
    assert!((j_opt - s_opt).norm() < 1e-12);
}

#[test]
fn gate_rejects_outliers_but_reports_their_nis() {
    let prior = Gaussian::new(Vector2::new(0.0, 0.0), Matrix2::identity() * 0.01).unwrap();
    let params = UpdateParams::with_gate_probability(0.99, 2).unwrap();
    assert!((params.gate.unwrap() - 9.210_340_371_976_18).abs() < 1e-9);
    let h = Matrix2::identity();
    let r = Matrix2::identity() * 0.01;
    let far = kf_update(&prior, &Vector2::new(1.0, 0.0), &h, &Vector2::zeros(), &r, &params).unwrap();
    assert!(!far.accepted);
    assert_eq!(far.state, prior);
    assert!((far.nis - 50.0).abs() < 1e-9);
    let near = kf_update(&prior, &Vector2::new(0.1, 0.0), &h, &Vector2::zeros(), &r, &params).unwrap();
    assert!(near.accepted && (near.state.mean[0] - 0.05).abs() < 1e-12);
}

#[test]
fn bad_noise_gives_typed_errors_and_never_nan() {
    let prior = Gaussian::new(Vector2::new(1.0, 2.0), Matrix2::identity() * 0.1).unwrap();
    let h = Matrix2::identity();
    let z = Vector2::new(1.1, 2.1);
    let upd = |r: Matrix2<f64>, p: &Gaussian<2>| kf_update(p, &z, &h, &Vector2::zeros(), &r, &UpdateParams::default());
    let mut nan = Matrix2::identity();
    nan[(0, 0)] = f64::NAN;
    assert!(matches!(upd(nan, &prior), Err(Error::InvalidInput { .. })));
    assert!(matches!(upd(Matrix2::identity() * f64::INFINITY, &prior), Err(Error::InvalidInput { .. })));
    assert!(matches!(upd(Matrix2::new(1.0, 2.0, 2.0, 1.0), &prior), Err(Error::NotPositiveDefinite { .. })));
    // A zero R is fine while P is positive definite: the update trusts the measurement.
    let exact = upd(Matrix2::zeros(), &prior).unwrap();
    assert!((exact.state.mean - z).norm() < 1e-12 && exact.state.cov.norm() < 1e-12);
    // Zero R and zero P: S is singular.
    let certain = Gaussian::new(Vector2::new(1.0, 2.0), Matrix2::zeros()).unwrap();
    assert!(matches!(upd(Matrix2::zeros(), &certain), Err(Error::NotPositiveDefinite { .. })));
    // Non-finite measurement.
    let bad_z = Vector2::new(f64::NAN, 0.0);
    assert!(kf_update(&prior, &bad_z, &h, &Vector2::zeros(), &Matrix2::identity(), &UpdateParams::default()).is_err());
    // Q = 0 is a valid (deterministic) prediction; a NaN Q is not.
    let f = Matrix2::new(1.0, 0.1, 0.0, 1.0);
    let pred = kf_predict(&prior, &f, &Matrix2::zeros()).unwrap();
    assert!((pred.cov - f * prior.cov * f.transpose()).norm() < 1e-15);
    assert!(kf_predict(&prior, &f, &nan).is_err());
    let ut = UnscentedParams::default();
    let lm = LinearMeasurement { h, offset: Vector2::zeros(), r: nan };
    assert!(ukf_update(&prior, &z, &lm, &UpdateParams::default(), &ut).is_err());
}

#[test]
fn ukf_equals_the_kalman_filter_on_linear_models() {
    let prior =
        Gaussian::new(Vector3::new(1.0, -2.0, 0.5), Matrix3::new(0.5, 0.1, 0.0, 0.1, 0.4, 0.05, 0.0, 0.05, 0.2))
            .unwrap();
    let motion =
        LinearMotion { f: Matrix3::new(1.0, 0.0, 0.1, 0.0, 1.0, 0.2, 0.0, 0.0, 1.0), q: Matrix3::identity() * 0.01 };
    let meas = LinearMeasurement {
        h: Matrix2x3::new(1.0, 0.0, 0.0, 0.3, 1.0, 0.0),
        offset: Vector2::new(0.5, 0.0),
        r: Matrix2::identity() * 0.2,
    };
    let ut = UnscentedParams::default();
    let (pk, pu) = (ekf_predict(&prior, &motion, &()).unwrap(), ukf_predict(&prior, &motion, &(), &ut).unwrap());
    // α = 0.1 makes the centre weight −99: the sums cancel to ~1e-13 relative.
    assert!((pk.mean - pu.mean).norm() < 1e-10 && (pk.cov - pu.cov).norm() < 1e-10);
    let z = Vector2::new(2.0, -1.0);
    let up = UpdateParams::default();
    let (uk, uu) = (ekf_update(&pk, &z, &meas, &up).unwrap(), ukf_update(&pk, &z, &meas, &up, &ut).unwrap());
    assert!((uk.state.mean - uu.state.mean).norm() < 1e-10);
    assert!((uk.state.cov - uu.state.cov).norm() < 1e-10);
    assert!((uk.nis - uu.nis).abs() < 1e-9 && (uk.innovation_cov - uu.innovation_cov).norm() < 1e-10);
}

/// A heading measured directly: z = θ (state component 0 is an angle).
struct Heading;
impl MeasurementModel<1, 1> for Heading {
    fn predict(&self, x: &Vector1<f64>) -> Vector1<f64> {
        *x
    }
    fn jacobian(&self, _: &Vector1<f64>) -> Matrix1<f64> {
        Matrix1::new(1.0)
    }
    fn noise(&self) -> Matrix1<f64> {
        Matrix1::new(0.01)
    }
    fn measurement_angles(&self) -> &[usize] {
        &[0]
    }
    fn state_angles(&self) -> &[usize] {
        &[0]
    }
}

#[test]
fn angle_innovations_and_states_wrap_across_the_seam() {
    let pi = std::f64::consts::PI;
    let prior = Gaussian::new(Vector1::new(pi - 0.05), Matrix1::new(0.01)).unwrap();
    let z = Vector1::new(-pi + 0.05);
    for up in [
        ekf_update(&prior, &z, &Heading, &UpdateParams::default()).unwrap(),
        ukf_update(&prior, &z, &Heading, &UpdateParams::default(), &UnscentedParams::default()).unwrap(),
    ] {
        assert!((up.innovation[0] - 0.1).abs() < 1e-9, "{}", up.innovation[0]);
        // Halfway: exactly at ±π, wrapped to +π.
        assert!((up.state.mean[0].abs() - pi).abs() < 1e-9);
        assert!(up.state.mean[0] > -pi && up.state.mean[0] <= pi);
    }
}

#[test]
fn anees_band_holds_for_chi2_samples_and_rejects_scaled_ones() {
    // Two checks of χ² samples share the family-wise α = 0.1 %: each band at 1 − 0.0005, so a
    // seed fails about once in a thousand (seeds 1–20 pass, SENSORKIT_MC_SEED); ×1.3 gives
    // 3.9 against an upper bound of 3.27.
    let p = 1.0 - 0.0005;
    let seed = sensorkit_core::testdata::mc_seed(7);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let samples: Vec<f64> =
        (0..1000).map(|_| (0..3).map(|_| StandardNormal.sample(&mut rng)).map(|v: f64| v * v).sum()).collect();
    let ok = anees(&samples, 3, p).unwrap();
    assert!(ok.inside, "{ok:?}");
    // The 99% band for N = 1000, n = 3 is about [2.80, 3.20].
    let b99 = anees(&samples, 3, 0.99).unwrap();
    assert!((b99.lower - 2.804).abs() < 1e-3 && (b99.upper - 3.203).abs() < 1e-3, "{b99:?}");
    let over: Vec<f64> = samples.iter().map(|v| v * 1.3).collect();
    assert!(!anees(&over, 3, p).unwrap().inside);
    let tav = time_averaged_nis(&samples.iter().map(|&v| (v, 3)).collect::<Vec<_>>(), p).unwrap();
    assert!(tav.inside, "{tav:?}");
    assert!(anees(&[], 3, 0.99).is_err() && anees(&[f64::NAN], 3, 0.99).is_err());
    let p = Matrix2::new(2.0, 0.0, 0.0, 0.5);
    assert!((nees(&Vector2::new(2.0, 1.0), &p).unwrap() - 4.0).abs() < 1e-12);
    assert!(nis(&Vector2::new(1.0, 1.0), &Matrix2::zeros()).is_err());
}

#[test]
fn whiteness_accepts_white_noise_and_rejects_a_random_walk() {
    // At 99.9 % over the 10 lags a white sequence fails for about one seed in a thousand
    // (seeds 1–20 pass, SENSORKIT_MC_SEED); the AR(1) sequence has ρ(1) ≈ 0.5 against a bound
    // of ≈ 0.06.
    let seed = sensorkit_core::testdata::mc_seed(11);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let white: Vec<SVector<f64, 2>> =
        (0..2000).map(|_| Vector2::new(StandardNormal.sample(&mut rng), StandardNormal.sample(&mut rng))).collect();
    let w = innovation_whiteness(&white, 10, 0.999).unwrap();
    assert!(w.white, "{w:?}");
    let mut acc = Vector2::zeros();
    let correlated: Vec<SVector<f64, 2>> = white
        .iter()
        .map(|v| {
            acc = acc * 0.5 + v;
            acc
        })
        .collect();
    let c = innovation_whiteness(&correlated, 10, 0.999).unwrap();
    assert!(!c.white && (c.autocorrelation[0] - 0.5).abs() < 0.05, "{c:?}");
    assert!(innovation_whiteness(&white[..5], 10, 0.95).is_err());
}
