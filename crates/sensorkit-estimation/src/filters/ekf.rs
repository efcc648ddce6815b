//! The extended Kalman filter: linearize f and h at the current estimate.
//!
//! ```text
//! predict:  x⁻ = f(x, u),          P⁻ = F P Fᵀ + Q
//! update:   ν = z ⊖ h(x⁻),  S = H P⁻ Hᵀ + R,  K = P⁻ Hᵀ S⁻¹
//!           x = x⁻ ⊕ K ν,   P = (I − K H) P⁻ (I − K H)ᵀ + K R Kᵀ   (Joseph form)
//! ```

use super::model::{MeasurementModel, MotionModel};
use super::update::{checked_noise, linear_prediction, linear_update, Update, UpdateParams};
use nalgebra::SVector;
use sensorkit_core::error::Result;
use sensorkit_core::uncertainty::Gaussian;

/// The EKF prediction through `model` with input `u`.
///
/// Errors: a non-finite or indefinite Q (`Q = 0` is allowed), a non-finite prediction.
#[inline]
pub fn ekf_predict<const N: usize, Mo: MotionModel<N>>(
    state: &Gaussian<N>,
    model: &Mo,
    u: &Mo::Input,
) -> Result<Gaussian<N>> {
    let q = checked_noise(&model.noise(&state.mean, u), "process noise Q")?;
    let f = model.jacobian(&state.mean, u);
    let mean = model.normalize_state(&model.predict(&state.mean, u));
    linear_prediction(mean, &state.cov, &f, &q)
}

/// The EKF update with measurement `z` through `model`; see [`Update`] for what it reports.
///
/// The NIS is computed before the gate. A gated-out measurement leaves the state unchanged
/// (`accepted = false`) and is not an error.
///
/// Errors: a non-finite or indefinite R (a singular R is allowed as long as S is positive
/// definite), S not positive definite, a non-finite measurement or posterior.
#[inline]
pub fn ekf_update<const N: usize, const M: usize, Me: MeasurementModel<N, M>>(
    state: &Gaussian<N>,
    z: &SVector<f64, M>,
    model: &Me,
    params: &UpdateParams,
) -> Result<Update<N, M>> {
    let r = checked_noise(&model.noise(), "measurement noise R")?;
    let h = model.jacobian(&state.mean);
    let nu = model.residual(z, &model.predict(&state.mean));
    linear_update(state, &nu, &h, &r, params, |x| model.normalize_state(x))
}
