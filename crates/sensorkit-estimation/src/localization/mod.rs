//! Map-based localization: the course's answer to unbounded odometry drift.
//!
//! Given the map M, the odometry U and the measurements Z, estimate the poses X. The parts:
//!
//! - [`measurements`]: range-bearing, range-only, bearing-only and wall-line models of a pose
//!   `(x, y, θ)` with their Jacobians, and the inverse models (landmark from measurement).
//! - [`motion`]: odometry composition `x ⊕ u` and velocity commands.
//! - the known map: `sensorkit_core::map` (points, beacons, lines with covariances).
//! - [`Localizer`]: one EKF or UKF step at a time, with gated association.
//! - [`localize`]: a whole log, with trajectory, counts, NIS and errors against truth.
//! - [`range_scale`]: a range scale factor estimated from the innovations, without truth.
//! - [`range_noise`]: the range σ estimated from the innovations (covariance matching), alone or
//!   together with the scale.
//! - [`localize_log`] ([`pipeline`]): the one pipeline of the commands: the range model, the
//!   filter, the NIS and NEES summaries and divergence warnings.

pub mod localizer;
pub mod measurements;
pub mod motion;
pub mod pipeline;
pub mod range_noise;
mod range_run;
pub mod range_scale;
pub mod run;

pub use localizer::{FilterKind, LocalizationParams, LocalizationStats, Localizer, ObservationOutcome};
pub use pipeline::{localize_log, LogLocalization, LogLocalizationParams, RangeSetting, SettingSource};
pub use range_noise::{
    estimate_range_model, estimate_range_sigma, set_range_sigma, RangeModelEstimate, RangeModelParams,
    RangeSigmaEstimate, RangeSigmaParams,
};
pub use range_scale::{
    estimate_range_scale, has_only_range_observations, scale_ranges, RangeScaleEstimate, RangeScaleParams,
};
pub use run::{localize, localize_with, Localization, TruthError};

#[cfg(test)]
mod tests;
