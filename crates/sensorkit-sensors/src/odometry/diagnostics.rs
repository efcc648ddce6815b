//! Linearization diagnostics: does the first-order covariance describe the real spread?
//!
//! Compounding through ⊕ is nonlinear in the heading, so the true distribution of poses after
//! an uncertain motion is a curved "banana", while [`UncertainPose2::compose`] returns an
//! ellipse. Here the increments are sampled, composed exactly, and the fraction of samples
//! whose x, y fall inside the linearized `p` ellipse of the x, y marginal is counted:
//!
//! ```text
//! inside ⇔ (p_xy − μ_xy)ᵀ Σ_xy⁻¹ (p_xy − μ_xy) ≤ χ²₂(p)
//! ```
//!
//! It is `p` (0.95) when the linearization is good and falls as the heading noise grows.

use nalgebra::{Matrix3, Vector2, Vector3};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use sensorkit_core::error::{Error, Result};
use sensorkit_core::geometry::Pose2;
use sensorkit_core::uncertainty::covariance::{cholesky, psd_sqrt};
use sensorkit_core::uncertainty::{chi2_quantile, UncertainPose2};

/// Parameters of a linearization check.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinearizationCheckParams {
    /// Number of sampled paths. Default 10 000 (binomial σ of the fraction ≈ 0.2 %).
    pub samples: usize,
    /// Confidence of the ellipse. Default 0.95.
    pub confidence: f64,
    /// Seed of the sampler. Default 0.
    pub seed: u64,
}

impl Default for LinearizationCheckParams {
    fn default() -> Self {
        LinearizationCheckParams { samples: 10_000, confidence: 0.95, seed: 0 }
    }
}

/// The result of a linearization check.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinearizationCheck {
    /// The linearized (first-order) final pose and covariance.
    pub linearized: UncertainPose2,
    /// Fraction of sampled final poses inside the linearized ellipse of x, y.
    pub fraction_inside: f64,
    /// What the fraction should be for a good linearization (the confidence).
    pub expected: f64,
    /// Number of samples.
    pub samples: usize,
}

/// The check for one step `start ⊕ increment`.
pub fn linearization_check_step(
    start: &UncertainPose2,
    increment: &UncertainPose2,
    params: &LinearizationCheckParams,
) -> Result<LinearizationCheck> {
    linearization_check_path(start, std::slice::from_ref(increment), params)
}

/// The check for a path `start ⊕ u₁ ⊕ … ⊕ u_n` of independent Gaussian increments (each a
/// Gaussian over its (x, y, θ) in the previous robot frame).
pub fn linearization_check_path(
    start: &UncertainPose2,
    increments: &[UncertainPose2],
    params: &LinearizationCheckParams,
) -> Result<LinearizationCheck> {
    if params.samples == 0 {
        return Err(Error::invalid("linearization check needs at least one sample"));
    }
    if !(params.confidence > 0.0 && params.confidence < 1.0) {
        return Err(Error::invalid(format!("confidence is {}, expected in (0, 1)", params.confidence)));
    }
    let mut linearized = UncertainPose2::new(start.mean, start.cov)?;
    let mut gaussians = Vec::with_capacity(increments.len());
    for inc in increments {
        let inc = UncertainPose2::new(inc.mean, inc.cov)?;
        linearized = linearized.compose_unchecked(&inc);
        gaussians.push((inc.mean.to_vector(), psd_sqrt(&inc.cov)));
    }
    let xy = linearized.cov.fixed_view::<2, 2>(0, 0).into_owned();
    let chol = cholesky(&xy, "x, y marginal of the linearized pose")?;
    let gate = chi2_quantile(params.confidence, 2.0)?;
    let mut inside = 0usize;
    for pose in sampled_poses(start, &gaussians, params.samples, params.seed) {
        let d = Vector2::new(pose.x - linearized.mean.x, pose.y - linearized.mean.y);
        if d.dot(&chol.solve(&d)) <= gate {
            inside += 1;
        }
    }
    Ok(LinearizationCheck {
        linearized,
        fraction_inside: inside as f64 / params.samples as f64,
        expected: params.confidence,
        samples: params.samples,
    })
}

/// `samples` final poses of `start ⊕ u₁ ⊕ … ⊕ u_n`, each increment drawn from its Gaussian and
/// composed exactly (the "banana" that the linearized ellipse approximates), seeded by `seed`.
///
/// # Errors
/// `InvalidInput` or `NotPositiveDefinite` when a mean or covariance is not valid.
pub fn sample_path(
    start: &UncertainPose2,
    increments: &[UncertainPose2],
    samples: usize,
    seed: u64,
) -> Result<Vec<Pose2>> {
    let start = UncertainPose2::new(start.mean, start.cov)?;
    let mut gaussians = Vec::with_capacity(increments.len());
    for inc in increments {
        let inc = UncertainPose2::new(inc.mean, inc.cov)?;
        gaussians.push((inc.mean.to_vector(), psd_sqrt(&inc.cov)));
    }
    Ok(sampled_poses(&start, &gaussians, samples, seed))
}

fn sampled_poses(
    start: &UncertainPose2,
    gaussians: &[(Vector3<f64>, Matrix3<f64>)],
    n: usize,
    seed: u64,
) -> Vec<Pose2> {
    let start_sqrt = (start.mean.to_vector(), psd_sqrt(&start.cov));
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..n)
        .map(|_| {
            let mut pose = Pose2::from_vector(&sample(&start_sqrt, &mut rng));
            for g in gaussians {
                pose = pose.compose(&Pose2::from_vector(&sample(g, &mut rng)));
            }
            pose
        })
        .collect()
}

/// `μ + L ε` with `L Lᵀ = Σ` computed once per Gaussian.
fn sample(g: &(Vector3<f64>, Matrix3<f64>), rng: &mut ChaCha8Rng) -> Vector3<f64> {
    let e = Vector3::from_fn(|_, _| StandardNormal.sample(rng));
    g.0 + g.1 * e
}

/// The path of [`fraction_inside_vs_heading_noise`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HeadingNoiseSweepParams {
    /// Number of straight steps. Default 10.
    pub steps: usize,
    /// Length of each step (m). Default 1.
    pub step_length: f64,
    /// σ of each step's x and y (m). Default 0.01.
    pub translation_sigma: f64,
    /// The sampling. Default [`LinearizationCheckParams::default`].
    pub check: LinearizationCheckParams,
}

impl Default for HeadingNoiseSweepParams {
    fn default() -> Self {
        HeadingNoiseSweepParams {
            steps: 10,
            step_length: 1.0,
            translation_sigma: 0.01,
            check: LinearizationCheckParams::default(),
        }
    }
}

/// A table of `(σθ per step, fraction inside)` for a straight path from a known start, each
/// step with independent noise `diag(σ_t², σ_t², σθ²)`.
///
/// ```
/// use sensorkit::odometry::{fraction_inside_vs_heading_noise, HeadingNoiseSweepParams};
/// let mut params = HeadingNoiseSweepParams::default();
/// params.check.samples = 2000;
/// let table = fraction_inside_vs_heading_noise(&[0.001, 0.3], &params)?;
/// assert!(table[0].1 > 0.92 && table[1].1 < table[0].1);
/// # Ok::<(), sensorkit::Error>(())
/// ```
pub fn fraction_inside_vs_heading_noise(
    heading_sigmas: &[f64],
    params: &HeadingNoiseSweepParams,
) -> Result<Vec<(f64, f64)>> {
    heading_sigmas
        .iter()
        .map(|&s| {
            let cov = Matrix3::from_diagonal(&Vector3::new(
                params.translation_sigma.powi(2),
                params.translation_sigma.powi(2),
                s * s,
            ));
            let inc = UncertainPose2::new(Pose2::new(params.step_length, 0.0, 0.0), cov)?;
            let path = vec![inc; params.steps];
            let check = linearization_check_path(&UncertainPose2::certain(Pose2::identity()), &path, &params.check)?;
            Ok((s, check.fraction_inside))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sampled_paths_are_seeded_and_centred_on_the_composed_mean_for_small_noise() {
        let start = UncertainPose2::certain(Pose2::identity());
        let inc =
            UncertainPose2::new(Pose2::new(0.1, 0.0, 0.01), Matrix3::from_diagonal(&Vector3::new(1e-6, 1e-6, 1e-6)))
                .unwrap();
        let steps = vec![inc; 50];
        let a = sample_path(&start, &steps, 500, 7).unwrap();
        assert_eq!(a, sample_path(&start, &steps, 500, 7).unwrap(), "same seed, same samples");
        assert_ne!(a, sample_path(&start, &steps, 500, 8).unwrap());
        let mut mean = start;
        for s in &steps {
            mean = mean.compose(s).unwrap();
        }
        let (mx, my) = (a.iter().map(|p| p.x).sum::<f64>() / 500.0, a.iter().map(|p| p.y).sum::<f64>() / 500.0);
        // σ of the end position is a few cm; the mean of 500 samples is within a few mm.
        assert!((mx - mean.mean.x).abs() < 0.01 && (my - mean.mean.y).abs() < 0.01, "{mx} {my} vs {:?}", mean.mean);
        let bad = UncertainPose2 { mean: Pose2::new(f64::NAN, 0.0, 0.0), cov: Matrix3::identity() };
        assert!(sample_path(&start, &[bad], 10, 0).is_err());
    }
    use crate::odometry::{increment_covariance_from_wheels, increment_from_wheels, PoseUpdateForm, WheelDistances};
    use sensorkit_core::log::OdometryNoise;

    #[test]
    fn small_noise_gives_the_nominal_fraction_for_a_step_and_a_path() {
        let params = LinearizationCheckParams { seed: 3, ..Default::default() };
        println!("seed {}", params.seed);
        let w = WheelDistances { left: 0.5, right: 0.52 };
        // σ(Δθ) ≈ 0.0025 rad per step, 0.011 rad after 20 steps: a regime where ⊕ is nearly linear.
        let noise = OdometryNoise { k_left: 1e-6, k_right: 1e-6 };
        let inc = UncertainPose2 {
            mean: increment_from_wheels(&w, 0.4, PoseUpdateForm::Arc),
            cov: increment_covariance_from_wheels(&w, 0.4, PoseUpdateForm::Arc, &noise),
        };
        let start = UncertainPose2::new(Pose2::new(1.0, 2.0, 0.3), Matrix3::from_diagonal_element(1e-4)).unwrap();
        let step = linearization_check_step(&start, &inc, &params).unwrap();
        let path = linearization_check_path(&start, &[inc; 20], &params).unwrap();
        // Binomial σ of the fraction at n = 10⁴: √(0.95·0.05/10⁴) ≈ 0.0022; ±4σ ≈ 0.009.
        for c in [step, path] {
            println!("fraction inside: {}", c.fraction_inside);
            assert!((c.fraction_inside - 0.95).abs() < 0.009, "{}", c.fraction_inside);
        }
    }

    #[test]
    fn the_fraction_falls_as_heading_noise_grows() {
        let params = HeadingNoiseSweepParams {
            check: LinearizationCheckParams { seed: 5, ..Default::default() },
            ..Default::default()
        };
        println!("seed {}", params.check.seed);
        let sigmas = [0.002, 0.02, 0.1, 0.2, 0.4];
        let table = fraction_inside_vs_heading_noise(&sigmas, &params).unwrap();
        for (s, f) in &table {
            println!("σθ = {s:.3} rad/step: {:.3} inside the linearized 95 % ellipse", f);
        }
        assert!((table[0].1 - 0.95).abs() < 0.009);
        // The banana: at 0.4 rad per step over 10 steps the ellipse misses most of it.
        assert!(table[4].1 < 0.85, "{table:?}");
        // Monotone beyond sampling noise (±0.009).
        assert!(table.windows(2).all(|w| w[1].1 < w[0].1 + 0.009), "{table:?}");
    }

    #[test]
    fn bad_parameters_are_errors() {
        let s = UncertainPose2::certain(Pose2::identity());
        let p = LinearizationCheckParams { samples: 0, ..Default::default() };
        assert!(linearization_check_step(&s, &s, &p).is_err());
        let p = LinearizationCheckParams { confidence: 1.0, ..Default::default() };
        assert!(linearization_check_step(&s, &s, &p).is_err());
        // A certain step has no ellipse to test against.
        assert!(linearization_check_step(&s, &s, &LinearizationCheckParams::default()).is_err());
    }
}
