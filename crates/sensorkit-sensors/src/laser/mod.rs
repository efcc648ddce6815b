//! Laser range finders: the scan model, sensor presets, ray-cast simulation, and line
//! extraction with covariances.
//!
//! - [`LaserScan`] (the scan the log carries, from `sensorkit_core::scan`) with REP 117 reading classes and points with
//!   their 2×2 covariance in the sensor, robot and world frames.
//! - [`presets`]: SICK LMS200/LMS291, Hokuyo URG-04LX/UTM-30LX and 360° scanners.
//! - [`simulate`]: ray casting in a world of wall segments, with noise, quantization, missed
//!   and spurious returns.
//! - [`lines`]: five line extractors with one result type.
//! - [`corners`]: corners at the intersections of adjacent lines, with covariance.
//! - [`evaluate`]: scoring extracted lines against ground-truth walls.

pub mod corners;
pub mod evaluate;
mod front_end;
pub mod lines;
pub mod presets;
pub mod simulate;

pub use front_end::LineFrontEnd;
pub use presets::{LaserPreset, LmsStep};
pub use sensorkit_core::scan::{
    classify_range, polar_point_covariance, LaserScan, ReadingClass, ReadingCounts, ScanPoint, ScanPoints,
    DEFAULT_BEARING_SIGMA, DEFAULT_RANGE_SIGMA,
};
