//! Odometry: motion models, their error models, dead reckoning with covariance, calibration.
//!
//! Dead reckoning is where a robot's uncertainty comes from. This module turns what the
//! wheels or the controls say into pose increments `prev_from_next` (a [`sensorkit_core::geometry::Pose2`]
//! in the previous robot frame, so that they compose with ⊕), gives each increment a
//! covariance from a named error model, and compounds them.
//!
//! - [`differential`]: the course's differential drive from encoder ticks, with the slide,
//!   midpoint and exact-arc pose updates and their Jacobians; [`ticks`] unwraps counters.
//! - [`velocity`]: Ackermann (bicycle) and synchro drive from speed and steering or turn rate.
//! - [`noise`]: the error models (per-wheel, the course's 1D model, rotate-translate-rotate,
//!   control noise).
//! - [`dead_reckoning`]: `P_k = J1 P J1ᵀ + J2 Q J2ᵀ` over increments; [`from_log`] holds the
//!   motion front-end ([`MotionFrontEnd`]) that turns a log's records into increments for
//!   every command and estimator.
//! - [`diagnostics`]: how well the linearized ellipse covers the sampled "banana".
//! - [`calibration`]: UMBmark estimation of the wheel-diameter ratio and the wheelbase
//!   (driven on the simulator by `sensorkit::sim::umbmark`).

pub mod calibration;
pub mod dead_reckoning;
pub mod diagnostics;
pub mod differential;
pub mod from_log;
pub mod noise;
pub mod ticks;
pub mod velocity;

pub use calibration::{drive_square_by_odometry, umbmark_calibration, SquareDirection, UmbmarkCalibration};
pub use dead_reckoning::{dead_reckon, wheel_odometry_step, TimedIncrement};
pub use diagnostics::{
    fraction_inside_vs_heading_noise, linearization_check_path, linearization_check_step, sample_path,
    HeadingNoiseSweepParams, LinearizationCheck, LinearizationCheckParams,
};
pub use differential::{
    increment_from_motion, increment_from_wheels, increment_jacobian_wrt_motion, increment_jacobian_wrt_wheels,
    increment_with_jacobian_wrt_motion, meters_per_tick, motion_jacobian_wrt_wheels, DifferentialDrive, PoseUpdateForm,
    WheelDistances,
};
pub use from_log::{
    dead_reckon_log, default_source, initial_pose, DeadReckoning, DeadReckoningParams, MotionFrontEnd, OdometrySource,
};
pub use noise::{
    dead_reckon_1d, increment_covariance_ackermann, increment_covariance_from_wheels, increment_covariance_rtr,
    increment_covariance_synchro, sample_increment_rtr, sigma_proportional_to_distance_1d,
    wheel_variance_proportional_to_distance, ControlNoise, IncrementNoise, RotateTranslateRotate, ThrunAlphas,
};
pub use ticks::{tick_delta, CounterWidth};
pub use velocity::{
    ackermann_motion, ackermann_motion_jacobian, rear_axle_speed_from_wheel_encoder, synchro_motion, PlanarMotion,
};
