//! The unscented Kalman filter with scaled sigma points (Julier; Wan and van der Merwe).
//!
//! ```text
//! χ = sigma points of N(x, P)  (α = 0.1, β = 2, κ = 0 by default; see UnscentedParams)
//! predict:  x⁻ = Σ Wᵐ f(χᵢ),  P⁻ = Σ Wᶜ (f(χᵢ) ⊖ x⁻)(…)ᵀ + Q
//! update:   Zᵢ = h(χᵢ), ẑ = Σ Wᵐ Zᵢ,  S = Σ Wᶜ (Zᵢ ⊖ ẑ)(…)ᵀ + R,  P_xz = Σ Wᶜ (χᵢ ⊖ x⁻)(Zᵢ ⊖ ẑ)ᵀ
//!           K = P_xz S⁻¹,  x = x⁻ ⊕ K ν,  P = P⁻ − K P_xzᵀ − P_xz Kᵀ + K S Kᵀ
//! ```
//!
//! The last form is the Joseph form written with `P_xz` and `S` (there is no H): it holds for
//! any gain and equals `P⁻ − K S Kᵀ` for the optimal one. Means and residuals go through the
//! models' hooks, so headings are averaged on the circle. The sigma points come from
//! [`sensorkit_core::uncertainty::unscented`].

use super::model::{MeasurementModel, MotionModel};
use super::update::{
    checked_noise, checked_prediction, checked_state, gate_decision, general_gain_covariance, innovation_statistics,
    Update, UpdateParams,
};
use nalgebra::{SMatrix, SVector};
use sensorkit_core::error::{Error, Result};
use sensorkit_core::uncertainty::covariance::symmetrize;
use sensorkit_core::uncertainty::unscented::{sigma_points, UnscentedParams};
use sensorkit_core::uncertainty::Gaussian;

/// The UKF prediction through `model` with input `u`; Q is evaluated at the mean.
pub fn ukf_predict<const N: usize, Mo: MotionModel<N>>(
    state: &Gaussian<N>,
    model: &Mo,
    u: &Mo::Input,
    params: &UnscentedParams,
) -> Result<Gaussian<N>> {
    let q = checked_noise(&model.noise(&state.mean, u), "process noise Q")?;
    let sp = sigma_points(&state.mean, &state.cov, params)?;
    let ys: Vec<SVector<f64, N>> = sp.points.iter().map(|x| model.predict(x, u)).collect();
    let mean = model.normalize_state(&model.state_mean(&ys, &sp.mean_weights));
    let mut cov = q;
    for (y, w) in ys.iter().zip(&sp.cov_weights) {
        let d = model.state_residual(y, &mean);
        cov += d * d.transpose() * *w;
    }
    checked_prediction(mean, &cov)
}

/// The UKF update with measurement `z` through `model`; see [`Update`] for what it reports.
///
/// The reported `gain` is `P_xz S⁻¹`; the NIS is computed before the gate.
pub fn ukf_update<const N: usize, const M: usize, Me: MeasurementModel<N, M>>(
    state: &Gaussian<N>,
    z: &SVector<f64, M>,
    model: &Me,
    params: &UpdateParams,
    unscented: &UnscentedParams,
) -> Result<Update<N, M>> {
    let r = checked_noise(&model.noise(), "measurement noise R")?;
    let sp = sigma_points(&state.mean, &state.cov, unscented)?;
    let zs: Vec<SVector<f64, M>> = sp.points.iter().map(|x| model.predict(x)).collect();
    let z_hat = model.measurement_mean(&zs, &sp.mean_weights);
    let mut s = r;
    let mut p_xz = SMatrix::<f64, N, M>::zeros();
    for ((x, zi), w) in sp.points.iter().zip(&zs).zip(&sp.cov_weights) {
        let dz = model.residual(zi, &z_hat);
        let dx = model.state_residual(x, &state.mean);
        s += dz * dz.transpose() * *w;
        p_xz += dx * dz.transpose() * *w;
    }
    let s = symmetrize(&s);
    let nu = model.residual(z, &z_hat);
    let (chol, nis) = innovation_statistics(&nu, &s)?;
    let gain = chol.solve(&p_xz.transpose()).transpose();
    if !gain.iter().all(|v| v.is_finite()) {
        return Err(Error::not_pd("Kalman gain is not finite"));
    }
    let accepted = gate_decision(nis, params)?;
    let posterior = if accepted {
        let mean = model.normalize_state(&(state.mean + gain * nu));
        checked_state(mean, &general_gain_covariance(&state.cov, &gain, &p_xz, &s))?
    } else {
        *state
    };
    Ok(Update { state: posterior, innovation: nu, innovation_cov: s, nis, gain, accepted })
}
