//! Triangulation of a rectified stereo match to a 3D point with its covariance, and depth maps.
//!
//! For a match (u_L, v, u_R) with disparity `d = u_L − u_R + doffs` (INTERFACES.md, `doffs` = 0
//! except for Middlebury), in the left camera's optical frame (x right, y down, z forward):
//!
//! ```text
//! X = (u_L − cx)·b/d,   Y = (v − cy)·b/d,   Z = f·b/d
//!
//!              ⎡ b/d − (u_L−cx)·b/d²   0     (u_L−cx)·b/d² ⎤
//! J = ∂P/∂m =  ⎢ −(v−cy)·b/d²          b/d   (v−cy)·b/d²   ⎥       m = (u_L, v, u_R)
//!              ⎣ −f·b/d²               0     f·b/d²        ⎦
//!
//! Σ_P = J · diag(σ², σ², σ²) · Jᵀ,   so σ_Z = √2·σ·Z²/(f·b)
//! ```
//!
//! The depth error grows with the square of the distance, and since Z is a reciprocal of a
//! Gaussian disparity its distribution is skewed: the linearization is honest while σ_d ≪ d
//! and underestimates the far tail (and the bias `E[Z] − Z ≈ Z·σ_d²/d²`) beyond.

use super::rig::StereoRig;
use crate::Image;
use nalgebra::{Matrix3, Vector3};
use sensorkit_core::error::{Error, Result};

/// A match in a rectified pair: the left pixel (u_L, v) and the right column u_R.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StereoMatch {
    /// Column in the left image, pixels.
    pub u_left: f64,
    /// Row (both images), pixels.
    pub v: f64,
    /// Column in the right image, pixels.
    pub u_right: f64,
}

impl StereoMatch {
    /// The measurement as the vector (u_L, v, u_R).
    pub fn as_vector(&self) -> Vector3<f64> {
        Vector3::new(self.u_left, self.v, self.u_right)
    }
}

/// A triangulated point with its covariance, in the left camera's optical frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StereoPoint {
    /// (X, Y, Z) in metres.
    pub point: Vector3<f64>,
    /// 3×3 covariance of the point, m².
    pub cov: Matrix3<f64>,
    /// ∂(X, Y, Z)/∂(u_L, v, u_R).
    pub jacobian: Matrix3<f64>,
}

/// The point (X, Y, Z) of a match, or an error when the disparity is not positive.
pub fn triangulation_point(rig: &StereoRig, m: &StereoMatch) -> Result<Vector3<f64>> {
    let d = checked_disparity(rig, m)?;
    let s = rig.baseline / d;
    Ok(Vector3::new((m.u_left - rig.cx) * s, (m.v - rig.cy) * s, rig.focal_px * s))
}

/// ∂(X, Y, Z)/∂(u_L, v, u_R) (formula in the module docs).
pub fn triangulation_jacobian(rig: &StereoRig, m: &StereoMatch) -> Result<Matrix3<f64>> {
    let d = checked_disparity(rig, m)?;
    let b = rig.baseline;
    let (du, dv) = (m.u_left - rig.cx, m.v - rig.cy);
    let bd2 = b / (d * d);
    #[rustfmt::skip]
    let j = Matrix3::new(
        b / d - du * bd2, 0.0,   du * bd2,
        -dv * bd2,        b / d, dv * bd2,
        -rig.focal_px * bd2, 0.0, rig.focal_px * bd2,
    );
    Ok(j)
}

/// Triangulates a match with isotropic pixel noise `pixel_sigma` (pixels, ≥ 0) on u_L, v, u_R.
///
/// ```
/// use sensorkit::vision::stereo::{triangulate, StereoMatch, StereoRig};
/// let rig = StereoRig::new(500.0, 320.0, 240.0, 0.1)?;
/// let p = triangulate(&rig, &StereoMatch { u_left: 340.0, v: 250.0, u_right: 315.0 }, 0.5)?;
/// assert!((p.point.z - 2.0).abs() < 1e-12); // 500 · 0.1 / 25
/// # Ok::<(), sensorkit::Error>(())
/// ```
pub fn triangulate(rig: &StereoRig, m: &StereoMatch, pixel_sigma: f64) -> Result<StereoPoint> {
    if !(pixel_sigma >= 0.0 && pixel_sigma.is_finite()) {
        return Err(Error::invalid(format!("pixel sigma is {pixel_sigma}, expected a finite number ≥ 0")));
    }
    let rig = rig.validated()?;
    let point = triangulation_point(&rig, m)?;
    let jacobian = triangulation_jacobian(&rig, m)?;
    let cov = jacobian * jacobian.transpose() * (pixel_sigma * pixel_sigma);
    Ok(StereoPoint { point, cov: sensorkit_core::uncertainty::covariance::symmetrize(&cov), jacobian })
}

fn checked_disparity(rig: &StereoRig, m: &StereoMatch) -> Result<f64> {
    if !(m.u_left.is_finite() && m.v.is_finite() && m.u_right.is_finite()) {
        return Err(Error::invalid(format!("stereo match {m:?} has a non-finite coordinate")));
    }
    let d = m.u_left - m.u_right + rig.doffs_px;
    if !(d > 0.0) {
        return Err(Error::invalid(format!(
            "stereo disparity u_L − u_R + doffs = {d} must be > 0 (point at or behind infinity)"
        )));
    }
    Ok(d)
}

/// Depth and its standard deviation for every pixel of a disparity map.
#[derive(Clone, Debug, PartialEq)]
pub struct DepthMap {
    /// z = f·b/(d + doffs), metres; +inf where the disparity is invalid.
    pub depth: Image<f32>,
    /// σ_z = z²·σ_d/(f·b), metres; +inf where the disparity is invalid.
    pub sigma: Image<f32>,
}

/// Depth and σ from a disparity map (invalid = non-finite or d + doffs ≤ 0) and the disparity
/// noise `disparity_sigma` (pixels).
pub fn depth_from_disparity(disparity: &Image<f32>, rig: &StereoRig, disparity_sigma: f64) -> Result<DepthMap> {
    let rig = rig.validated()?;
    sensorkit_core::error::ensure_finite(disparity_sigma, "disparity sigma")?;
    if disparity_sigma < 0.0 {
        return Err(Error::invalid(format!("disparity sigma is {disparity_sigma}, expected ≥ 0")));
    }
    let fb = rig.focal_baseline();
    let depth = disparity.map(|d| rig.depth(f64::from(d)).map_or(f32::INFINITY, |z| z as f32));
    let sigma = depth.map(|z| if z.is_finite() { (f64::from(z).powi(2) * disparity_sigma / fb) as f32 } else { z });
    Ok(DepthMap { depth, sigma })
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_distr::{Distribution, Normal};
    use sensorkit_core::numdiff::{jacobians_agree, numerical_jacobian};

    fn rig() -> StereoRig {
        StereoRig::new(500.0, 320.0, 240.0, 0.12).unwrap()
    }

    #[test]
    fn point_follows_the_interface_formulas() {
        let m = StereoMatch { u_left: 400.0, v: 200.0, u_right: 380.0 };
        let p = triangulation_point(&rig(), &m).unwrap();
        // d = 20: X = 80·0.12/20, Y = −40·0.12/20, Z = 500·0.12/20.
        assert!((p - Vector3::new(0.48, -0.24, 3.0)).norm() < 1e-12);
        let with_doffs = rig().with_doffs(5.0).unwrap();
        assert!((triangulation_point(&with_doffs, &m).unwrap().z - 60.0 / 25.0).abs() < 1e-12);
    }

    #[test]
    fn jacobian_matches_central_differences_and_a_hand_value() {
        for (m, doffs) in [
            (StereoMatch { u_left: 400.0, v: 200.0, u_right: 380.0 }, 0.0),
            (StereoMatch { u_left: 10.0, v: 470.0, u_right: 7.5 }, 0.0),
            (StereoMatch { u_left: 320.0, v: 240.0, u_right: 319.0 }, 2.0),
        ] {
            let r = rig().with_doffs(doffs).unwrap();
            let f = |x: &Vector3<f64>| {
                triangulation_point(&r, &StereoMatch { u_left: x[0], v: x[1], u_right: x[2] }).unwrap()
            };
            let num = numerical_jacobian(f, &m.as_vector(), 1e-5, &[]);
            let ana = triangulation_jacobian(&r, &m).unwrap();
            // Central differences of 1/d with h = 1e-5 are accurate to ~1e-9 relative here.
            assert!(jacobians_agree(&ana, &num, 1e-9, 1e-7), "{ana}\nvs\n{num}");
        }
        // Hand value: u_L = 400, v = 200, u_R = 380, d = 20, b = 0.12, f = 500:
        // b/d² = 3e-4; ∂X/∂u_L = 0.006 − 80·3e-4 = −0.018, ∂Z/∂u_R = 500·3e-4 = 0.15.
        let j = triangulation_jacobian(&rig(), &StereoMatch { u_left: 400.0, v: 200.0, u_right: 380.0 }).unwrap();
        assert!((j[(0, 0)] + 0.018).abs() < 1e-15);
        assert!((j[(2, 2)] - 0.15).abs() < 1e-15);
        assert!((j[(1, 1)] - 0.006).abs() < 1e-15);
        assert_eq!(j[(0, 1)], 0.0);
    }

    #[test]
    fn depth_sigma_grows_with_the_square_of_depth() {
        let r = rig();
        let s1 = triangulate(&r, &StereoMatch { u_left: 320.0, v: 240.0, u_right: 300.0 }, 0.5).unwrap();
        let s2 = triangulate(&r, &StereoMatch { u_left: 320.0, v: 240.0, u_right: 310.0 }, 0.5).unwrap();
        assert!((s2.point.z / s1.point.z - 2.0).abs() < 1e-12);
        // σ_Z = √2·σ·Z²/(f·b).
        let expected = 2f64.sqrt() * 0.5 * s1.point.z.powi(2) / 60.0;
        assert!((s1.cov[(2, 2)].sqrt() - expected).abs() < 1e-12);
        assert!((s2.cov[(2, 2)] / s1.cov[(2, 2)] - 16.0).abs() < 1e-9);
    }

    #[test]
    fn bad_matches_and_noise_are_refused() {
        let r = rig();
        assert!(triangulate(&r, &StereoMatch { u_left: 10.0, v: 0.0, u_right: 10.0 }, 0.5).is_err());
        assert!(triangulate(&r, &StereoMatch { u_left: 10.0, v: 0.0, u_right: 12.0 }, 0.5).is_err());
        assert!(triangulate(&r, &StereoMatch { u_left: f64::NAN, v: 0.0, u_right: 1.0 }, 0.5).is_err());
        assert!(triangulate(&r, &StereoMatch { u_left: 10.0, v: 0.0, u_right: 1.0 }, -1.0).is_err());
        assert!(triangulate(&r, &StereoMatch { u_left: 10.0, v: 0.0, u_right: 1.0 }, f64::NAN).is_err());
        let bad = StereoRig { baseline: 0.0, ..r };
        assert!(triangulate(&bad, &StereoMatch { u_left: 10.0, v: 0.0, u_right: 1.0 }, 0.5).is_err());
    }

    #[test]
    fn depth_map_marks_invalid_disparities_with_infinity() {
        let disp = Image::from_vec(4, 1, vec![20.0, 0.0, f32::INFINITY, f32::NAN]).unwrap();
        let dm = depth_from_disparity(&disp, &rig(), 0.25).unwrap();
        assert!((dm.depth.as_slice()[0] - 3.0).abs() < 1e-6);
        assert!((dm.sigma.as_slice()[0] - (9.0 * 0.25 / 60.0) as f32).abs() < 1e-7);
        assert!(dm.depth.as_slice()[1..].iter().all(|z| *z == f32::INFINITY));
        assert!(dm.sigma.as_slice()[1..].iter().all(|z| *z == f32::INFINITY));
    }

    /// Monte Carlo of the pixel noise through the exact triangulation.
    ///
    /// Returns (mean NEES against the linearized covariance, relative bias of Z).
    fn monte_carlo(seed: u64, d: f64, sigma: f64, n: usize) -> (f64, f64) {
        let r = rig();
        let m = StereoMatch { u_left: 400.0, v: 300.0, u_right: 400.0 - d };
        let truth = triangulate(&r, &m, sigma).unwrap();
        let info = truth.cov.try_inverse().unwrap();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        let noise = Normal::new(0.0, sigma).unwrap();
        let (mut nees, mut z_sum) = (0.0, 0.0);
        for _ in 0..n {
            let s = StereoMatch {
                u_left: m.u_left + noise.sample(&mut rng),
                v: m.v + noise.sample(&mut rng),
                u_right: m.u_right + noise.sample(&mut rng),
            };
            let p = triangulation_point(&r, &s).unwrap();
            let e = p - truth.point;
            nees += (e.transpose() * info * e)[0];
            z_sum += p.z;
        }
        (nees / n as f64, z_sum / n as f64 / truth.point.z - 1.0)
    }

    /// At d = 40 px, σ = 0.5 px (Z = 1.5 m) the linearized covariance is consistent: the mean
    /// NEES of 20 000 samples is χ²(3)/n with mean 3 and σ = √(6/n) = 0.017, and the band
    /// [2.9, 3.1] (±5.8σ, plus the O(σ_d²/d²) = 3e-4 nonlinearity) passes for any seed; seeds
    /// 1–9 were checked by hand (2.99…3.02). At d = 4 px (Z = 15 m) the depth is visibly skewed: its mean
    /// is biased by ≈ σ_d²/d² + 3σ_d⁴/d⁴ = 3.4 % (σ_d² = 2σ²), far outside the sampling error of
    /// 0.13 % (measured 3.35…3.56 % over seeds 1–9), and the mean NEES rises to ≈ 3.6.
    #[test]
    fn monte_carlo_is_consistent_at_short_range_and_biased_at_long_range() {
        // SENSORKIT_SEED overrides the seed, to check others by hand.
        let seed = std::env::var("SENSORKIT_SEED").ok().and_then(|s| s.parse().ok()).unwrap_or(7);
        println!("seed {seed}");
        let (nees_near, bias_near) = monte_carlo(seed, 40.0, 0.5, 20_000);
        let (nees_far, bias_far) = monte_carlo(seed, 4.0, 0.5, 20_000);
        println!("d = 40 px: mean NEES {nees_near:.3}, Z bias {:.3} %", 100.0 * bias_near);
        println!("d = 4 px: mean NEES {nees_far:.3}, Z bias {:.3} %", 100.0 * bias_far);
        assert!((2.9..3.1).contains(&nees_near), "{nees_near}");
        assert!(bias_near.abs() < 0.002, "{bias_near}");
        assert!((0.028..0.041).contains(&bias_far), "{bias_far}");
        assert!(nees_far > nees_near, "{nees_far} vs {nees_near}");
    }
}
