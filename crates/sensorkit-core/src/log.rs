//! The sensor-log data model: the records of a robot log, in memory.
//!
//! This is the in-memory form of the JSON Lines log of `INTERFACES.md`; readers of real logs
//! (`sensorkit_io`) convert to it, the simulator writes it, and every command consumes it.
//! It depends on no I/O crate.

use crate::geometry::Pose2;
use crate::scan::LaserScan;
use nalgebra::Matrix3;

/// One record with its time stamp and, when the log has several sensors of a kind, the sensor
/// that produced it.
///
/// The struct is `#[non_exhaustive]` so that it can carry more per-record metadata later; build
/// it with [`Stamped::new`] (and [`Stamped::with_sensor`]).
///
/// ```
/// use sensorkit::geometry::Pose2;
/// use sensorkit::log::{Record, Stamped};
/// let s = Stamped::new(1.5, Record::Truth { pose: Pose2::identity() }).with_sensor("gps");
/// assert_eq!(s.sensor.as_deref(), Some("gps"));
/// ```
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct Stamped {
    /// Time (s).
    pub t: f64,
    /// The record.
    pub record: Record,
    /// Which sensor produced the record (the optional `"sensor"` field of JSON Lines), e.g.
    /// `"front_laser"`; `None` when the log has one sensor of each kind.
    pub sensor: Option<String>,
}

impl Stamped {
    /// A record at time `t` from the log's only sensor of its kind.
    pub fn new(t: f64, record: Record) -> Self {
        Stamped { t, record, sensor: None }
    }

    /// The same record, from the sensor named `sensor`.
    pub fn with_sensor(self, sensor: impl Into<String>) -> Self {
        Stamped { sensor: Some(sensor.into()), ..self }
    }
}

/// Each wheel's distance variance per metre travelled (m²/m): `σ² = k |ΔU|`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OdometryNoise {
    /// Left wheel.
    pub k_left: f64,
    /// Right wheel.
    pub k_right: f64,
}

/// Differential-drive robot parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RobotParams {
    /// Nominal wheel diameter D_n (m).
    pub wheel_diameter: f64,
    /// Encoder resolution C_e (ticks per motor turn).
    pub encoder_resolution: f64,
    /// Gear ratio n (motor turns per wheel turn).
    pub gear_ratio: f64,
    /// Distance between the wheels b (m).
    pub wheelbase: f64,
    /// Per-wheel noise model, if known.
    pub odometry_noise: Option<OdometryNoise>,
    /// Width of the unsigned encoder counters, if they wrap.
    pub encoder_bits: Option<u32>,
}

impl RobotParams {
    /// A vehicle known only by its wheelbase (m): no wheel encoders and no noise model, as a car
    /// driven by Ackermann `control` records (speed and steering angle) is described.
    pub fn wheelbase_only(wheelbase: f64) -> Self {
        RobotParams {
            wheel_diameter: 0.0,
            encoder_resolution: 0.0,
            gear_ratio: 0.0,
            wheelbase,
            odometry_noise: None,
            encoder_bits: None,
        }
    }
}

/// One sonar reading of a ring.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SonarReading {
    /// Mounting pose `robot_from_sonar`.
    pub sensor_pose: Pose2,
    /// Range (m); NaN (`null` in JSON) when there was no echo.
    pub range: f64,
}

/// One beam of a mechanically scanned imaging sonar.
#[derive(Debug, Clone, PartialEq)]
pub struct SonarImageBeam {
    /// Beam angle in the sensor frame (rad).
    pub angle: f64,
    /// Time of the beam (s).
    pub t: f64,
    /// Echo intensity of each range bin, from the head outwards.
    pub bins: Vec<u8>,
}

/// One 360° scan of an imaging sonar (the `sonar_image` record).
#[derive(Debug, Clone, PartialEq)]
pub struct SonarImage {
    /// Range of one bin (m).
    pub range_resolution: f64,
    /// Beam width (rad).
    pub beam_width: f64,
    /// The beams, in time order.
    pub beams: Vec<SonarImageBeam>,
}

/// A range-bearing observation of a point landmark.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LandmarkObservation {
    /// Range (m).
    pub range: f64,
    /// Bearing (rad), in the robot frame.
    pub bearing: f64,
    /// Known identity, when association is given.
    pub id: Option<u64>,
}

/// A range-only observation of a known beacon.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RangeObservation {
    /// Range (m).
    pub range: f64,
    /// Beacon identity.
    pub id: u64,
}

/// A camera frame stored beside the log (the `image` record).
///
/// The log refers to the image file instead of carrying the pixels, as ROS bags of compressed
/// images and the TUM and EuRoC data sets do: logs stay small and text, and the images stay
/// readable by any viewer. `io::image_file` reads the file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ImageFrame {
    /// Path of the image file, relative to the log's folder (or absolute).
    pub path: String,
    /// Name of the camera (its calibration), if the log has one.
    pub camera: Option<String>,
}

/// A log record; see the table in `INTERFACES.md`.
///
/// The enum is `#[non_exhaustive]`: new sensors add variants, so a `match` outside this crate
/// ends with a `_` arm (usually "not for me, skip").
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum Record {
    /// Robot parameters, once, before any `encoders` record.
    Robot(RobotParams),
    /// The initial pose and its covariance.
    Start {
        /// Initial pose.
        pose: Pose2,
        /// Initial covariance (zero when absent).
        cov: Option<Matrix3<f64>>,
    },
    /// Cumulative encoder ticks.
    Encoders {
        /// Left wheel ticks.
        left: i64,
        /// Right wheel ticks.
        right: i64,
    },
    /// An odometry increment in the previous robot frame.
    Odometry {
        /// The increment.
        delta: Pose2,
        /// Its covariance, if given.
        cov: Option<Matrix3<f64>>,
    },
    /// Velocity command or measurement, applied until the next record.
    Control {
        /// Speed (m/s).
        speed: f64,
        /// Steering angle (rad), Ackermann.
        steering: Option<f64>,
        /// Turn rate (rad/s).
        omega: Option<f64>,
    },
    /// A laser scan.
    Scan(LaserScan),
    /// One firing of a sonar ring.
    Sonar {
        /// Beam width (rad).
        beam_width: f64,
        /// Maximum range (m).
        range_max: f64,
        /// The readings; a range that is NaN (`null`), ≤ 0 or ≥ `range_max` is no echo.
        readings: Vec<SonarReading>,
        /// Minimum range (m), if given.
        range_min: Option<f64>,
        /// Range noise σ (m), if given.
        range_sigma: Option<f64>,
    },
    /// One 360° scan of a mechanically scanned imaging sonar.
    SonarImage(SonarImage),
    /// A camera frame.
    Image(ImageFrame),
    /// Range-bearing observations of point landmarks.
    Landmarks {
        /// The observations.
        observations: Vec<LandmarkObservation>,
        /// Range σ (m).
        range_sigma: Option<f64>,
        /// Bearing σ (rad).
        bearing_sigma: Option<f64>,
    },
    /// Range-only observations of beacons.
    Ranges {
        /// The observations.
        observations: Vec<RangeObservation>,
        /// Range σ (m).
        range_sigma: Option<f64>,
    },
    /// Ground truth in the world frame; estimators must not read it.
    Truth {
        /// The true pose.
        pose: Pose2,
    },
}

impl Record {
    /// The `"type"` name of the record in JSON Lines.
    pub fn type_name(&self) -> &'static str {
        match self {
            Record::Robot(_) => "robot",
            Record::Start { .. } => "start",
            Record::Encoders { .. } => "encoders",
            Record::Odometry { .. } => "odometry",
            Record::Control { .. } => "control",
            Record::Scan(_) => "scan",
            Record::Sonar { .. } => "sonar",
            Record::SonarImage(_) => "sonar_image",
            Record::Image(_) => "image",
            Record::Landmarks { .. } => "landmarks",
            Record::Ranges { .. } => "ranges",
            Record::Truth { .. } => "truth",
        }
    }
}
