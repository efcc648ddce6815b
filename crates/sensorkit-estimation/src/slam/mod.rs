//! EKF-SLAM with point and line landmarks, and its data association.
//!
//! Localization needs a map; most applications have none (a priori maps are costly,
//! inaccurate or out of date). SLAM estimates the robot's poses and the map together. This
//! module is the EKF version of the course: one Gaussian over the robot pose and every
//! landmark, built on the measurement models of [`crate::localization::measurements`] (their
//! h, Jacobians and inverse models are reused, not repeated) and on the χ² tools of
//! [`sensorkit_core::uncertainty`] and [`crate::filters::consistency`].
//!
//! - [`state`]: the state, O(n) prediction from a pose increment and its covariance,
//!   augmentation by the inverse model, removal, mapping with known poses.
//! - [`packed`]: the covariance as a packed lower triangle in one growable buffer.
//! - [`update`]: the batch update of many observations in one pass over P.
//! - [`association`]: individual compatibility, ICNN and JCBB.
//! - [`step`]: one SLAM step with association and map management.
//! - [`run`]: a whole run over plain inputs (motion and observations per step).
//!
//! The complexity per step with n = 3 + 2N states and m observations: prediction O(n),
//! association O(N m) (individual) plus the JCBB search, update O(n² m) arithmetic in one pass
//! over the n²/2 stored numbers.

pub mod association;
pub mod packed;
pub mod run;
pub mod state;
pub mod step;
pub mod update;

pub use association::{individual_compatibility, jcbb, nearest_neighbour, Candidate, JcbbParams, JcbbResult};
pub use packed::PackedSymmetric;
pub use run::{slam_run, SlamInput, SlamRun};
pub use state::{FeatureKind, MapLandmark, SlamObservation, SlamState};
pub use step::{slam_step, Association, SensorFootprint, SlamParams, StepMotion, StepReport};
pub use update::{linearize, update_batch, BatchUpdate, Linearization};

#[cfg(test)]
mod tests;
