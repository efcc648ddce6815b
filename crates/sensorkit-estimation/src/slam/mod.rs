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
//! - [`log_run`]: a whole run over a sensor log ([`slam_log`]): the motion front-end, points
//!   from `landmarks` records, lines and corners from scans ([`scan_features()`]), streamed to a
//!   sink ([`SlamSink`]), scored against true ids when the log has them ([`association_stats`]), or after the run
//!   against identities given from outside ([`association_majority`]: each landmark takes its
//!   features' majority identity).
//!
//! The complexity per step with n = 3 + 2N states and m observations: prediction O(n),
//! association O(N m) (individual) plus the JCBB search, update O(n² m) arithmetic in one pass
//! over the n²/2 stored numbers.

pub mod association;
pub mod association_majority;
pub mod association_stats;
pub mod log_params;
pub mod log_run;
pub mod packed;
pub mod run;
pub mod scan_features;
pub mod state;
pub mod step;
pub mod update;

pub use association::{individual_compatibility, jcbb, nearest_neighbour, Candidate, JcbbParams, JcbbResult};
pub use association_majority::score_by_majority;
pub use association_stats::AssociationStats;
pub use log_params::{
    position_rmse, SlamFeatures, SlamLogCounts, SlamLogParams, SlamLogRun, SlamLogStep, SlamSink, SlamTimings,
};
pub use log_run::{slam_log, slam_log_streaming, slam_log_with};
pub use packed::PackedSymmetric;
pub use run::{slam_run, SlamInput, SlamRun};
pub use scan_features::{scan_features, ScanFeatures};
pub use state::{FeatureKind, MapLandmark, SlamObservation, SlamState};
pub use step::{slam_step, Association, SensorFootprint, SlamParams, StepMotion, StepReport};
pub use update::{linearize, update_batch, BatchUpdate, Linearization};

#[cfg(test)]
mod log_run_tests;
#[cfg(test)]
mod tests;
