//! The JSON form of one log line, as serde derives: `{"t", "type", "sensor"?, …fields}`.
//!
//! These types mirror [`Record`] field by field in the spelling of `INTERFACES.md`; the core
//! types stay free of serde, and the conversions below are where the file's rules live
//! (`null` ranges, "no return" above `range_max`, `encoder_bits` in 1..=64).

use crate::json::{nullable, opt_cov, pose};
use sensorkit_core::geometry::Pose2;
use sensorkit_core::log::{
    ImageFrame, LandmarkObservation, OdometryNoise, RangeObservation, Record, RobotParams, SonarImage, SonarImageBeam,
    SonarReading, Stamped,
};
use sensorkit_core::scan::LaserScan;
use serde::{Deserialize, Deserializer, Serialize};

/// One line of the log.
#[derive(Serialize, Deserialize)]
pub(super) struct Line {
    pub t: f64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sensor: Option<String>,
    #[serde(flatten)]
    pub record: Wire,
}

/// The records by `"type"`; an unknown type reads as [`Wire::Unknown`].
#[derive(Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case")]
pub(super) enum Wire {
    Robot(Robot),
    Start {
        #[serde(with = "pose")]
        pose: Pose2,
        #[serde(default, skip_serializing_if = "Option::is_none", with = "opt_cov")]
        cov: Option<nalgebra::Matrix3<f64>>,
    },
    Encoders {
        left: i64,
        right: i64,
    },
    Odometry {
        #[serde(with = "pose")]
        delta: Pose2,
        #[serde(default, skip_serializing_if = "Option::is_none", with = "opt_cov")]
        cov: Option<nalgebra::Matrix3<f64>>,
    },
    Control {
        speed: f64,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        steering: Option<f64>,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        omega: Option<f64>,
    },
    Scan(Scan),
    Sonar {
        beam_width: f64,
        range_max: f64,
        readings: Vec<Sonar>,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        range_min: Option<f64>,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        range_sigma: Option<f64>,
    },
    SonarImage {
        range_resolution: f64,
        beam_width: f64,
        beams: Vec<Beam>,
    },
    Image {
        path: String,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        camera: Option<String>,
    },
    Landmarks {
        observations: Vec<Sighting>,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        range_sigma: Option<f64>,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        bearing_sigma: Option<f64>,
    },
    Ranges {
        observations: Vec<BeaconRange>,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        range_sigma: Option<f64>,
    },
    Truth {
        #[serde(with = "pose")]
        pose: Pose2,
    },
    #[serde(other, skip_serializing)]
    Unknown,
}

#[derive(Serialize, Deserialize)]
pub(super) struct Robot {
    wheel_diameter: f64,
    encoder_resolution: f64,
    gear_ratio: f64,
    wheelbase: f64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    odometry_noise: Option<Noise>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    encoder_bits: Option<u32>,
}

#[derive(Serialize, Deserialize)]
struct Noise {
    k_left: f64,
    k_right: f64,
}

#[derive(Serialize, Deserialize)]
pub(super) struct Scan {
    angle_min: f64,
    angle_increment: f64,
    range_min: f64,
    range_max: f64,
    #[serde(deserialize_with = "ranges_in")]
    ranges: Vec<f64>,
    #[serde(default = "Pose2::identity", with = "pose")]
    sensor_pose: Pose2,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    range_sigma: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    bearing_sigma: Option<f64>,
}

#[derive(Serialize, Deserialize)]
pub(super) struct Sonar {
    #[serde(with = "pose")]
    sensor_pose: Pose2,
    /// `null` is no echo (NaN); so are ≤ 0 and ≥ `range_max`, by value.
    #[serde(with = "nullable")]
    range: f64,
}

#[derive(Serialize, Deserialize)]
pub(super) struct Beam {
    angle: f64,
    t: f64,
    bins: Vec<u8>,
}

#[derive(Serialize, Deserialize)]
pub(super) struct Sighting {
    range: f64,
    bearing: f64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    id: Option<u64>,
}

#[derive(Serialize, Deserialize)]
pub(super) struct BeaconRange {
    range: f64,
    id: u64,
}

/// Laser ranges: `null` reads as NaN (an invalid reading).
fn ranges_in<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<f64>, D::Error> {
    Ok(Vec::<Option<f64>>::deserialize(d)?.into_iter().map(|r| r.unwrap_or(f64::NAN)).collect())
}

/// A range for the file. JSON has no infinities: "no return" (+∞) is written as a value above
/// `range_max`; NaN and "too close" (−∞) are written as `null`, which `INTERFACES.md` reads as an
/// invalid reading (it has no separate too-close value): neither becomes a point.
fn range_out(r: f64, range_max: f64) -> Option<f64> {
    if r == f64::INFINITY {
        Some(range_max + 1.0)
    } else {
        r.is_finite().then_some(r)
    }
}

impl Line {
    /// The wire form of a record (ranges already mapped for the file).
    pub fn from_stamped(s: &Stamped) -> Self {
        Line { t: s.t, sensor: s.sensor.clone(), record: Wire::from_record(&s.record) }
    }
}

impl Wire {
    fn from_record(record: &Record) -> Self {
        match record {
            Record::Robot(r) => Wire::Robot(Robot {
                wheel_diameter: r.wheel_diameter,
                encoder_resolution: r.encoder_resolution,
                gear_ratio: r.gear_ratio,
                wheelbase: r.wheelbase,
                odometry_noise: r.odometry_noise.map(|n| Noise { k_left: n.k_left, k_right: n.k_right }),
                encoder_bits: r.encoder_bits,
            }),
            Record::Start { pose, cov } => Wire::Start { pose: *pose, cov: *cov },
            Record::Encoders { left, right } => Wire::Encoders { left: *left, right: *right },
            Record::Odometry { delta, cov } => Wire::Odometry { delta: *delta, cov: *cov },
            Record::Control { speed, steering, omega } => {
                Wire::Control { speed: *speed, steering: *steering, omega: *omega }
            }
            Record::Scan(s) => Wire::Scan(Scan {
                angle_min: s.angle_min,
                angle_increment: s.angle_increment,
                range_min: s.range_min,
                range_max: s.range_max,
                // serde_json writes NaN as `null`.
                ranges: s.ranges.iter().map(|&r| range_out(r, s.range_max).unwrap_or(f64::NAN)).collect(),
                sensor_pose: s.sensor_pose,
                range_sigma: s.range_sigma,
                bearing_sigma: s.bearing_sigma,
            }),
            Record::Sonar { beam_width, range_max, readings, range_min, range_sigma } => Wire::Sonar {
                beam_width: *beam_width,
                range_max: *range_max,
                readings: readings.iter().map(|r| Sonar { sensor_pose: r.sensor_pose, range: r.range }).collect(),
                range_min: *range_min,
                range_sigma: *range_sigma,
            },
            Record::SonarImage(img) => Wire::SonarImage {
                range_resolution: img.range_resolution,
                beam_width: img.beam_width,
                beams: img.beams.iter().map(|b| Beam { angle: b.angle, t: b.t, bins: b.bins.clone() }).collect(),
            },
            Record::Image(f) => Wire::Image { path: f.path.clone(), camera: f.camera.clone() },
            Record::Landmarks { observations, range_sigma, bearing_sigma } => Wire::Landmarks {
                observations: observations
                    .iter()
                    .map(|o| Sighting { range: o.range, bearing: o.bearing, id: o.id })
                    .collect(),
                range_sigma: *range_sigma,
                bearing_sigma: *bearing_sigma,
            },
            Record::Ranges { observations, range_sigma } => Wire::Ranges {
                observations: observations.iter().map(|o| BeaconRange { range: o.range, id: o.id }).collect(),
                range_sigma: *range_sigma,
            },
            Record::Truth { pose } => Wire::Truth { pose: *pose },
            // A record this version cannot write (none today): no fields but `t` and `type`.
            _ => Wire::Unknown,
        }
    }

    /// The record, or `None` for an unknown type; `Err` names what breaks the file's rules.
    pub fn into_record(self) -> Result<Option<Record>, String> {
        Ok(Some(match self {
            Wire::Robot(r) => Record::Robot(RobotParams {
                wheel_diameter: r.wheel_diameter,
                encoder_resolution: r.encoder_resolution,
                gear_ratio: r.gear_ratio,
                wheelbase: r.wheelbase,
                odometry_noise: r.odometry_noise.map(|n| OdometryNoise { k_left: n.k_left, k_right: n.k_right }),
                encoder_bits: match r.encoder_bits {
                    Some(b) if !(1..=64).contains(&b) => {
                        return Err("\"encoder_bits\" must be an integer in 1..=64".into())
                    }
                    b => b,
                },
            }),
            Wire::Start { pose, cov } => Record::Start { pose, cov },
            Wire::Encoders { left, right } => Record::Encoders { left, right },
            Wire::Odometry { delta, cov } => Record::Odometry { delta, cov },
            Wire::Control { speed, steering, omega } => Record::Control { speed, steering, omega },
            Wire::Scan(s) => Record::Scan(LaserScan {
                angle_min: s.angle_min,
                angle_increment: s.angle_increment,
                range_min: s.range_min,
                range_max: s.range_max,
                ranges: s.ranges,
                sensor_pose: s.sensor_pose,
                range_sigma: s.range_sigma,
                bearing_sigma: s.bearing_sigma,
            }),
            Wire::Sonar { beam_width, range_max, readings, range_min, range_sigma } => Record::Sonar {
                beam_width,
                range_max,
                readings: readings
                    .into_iter()
                    .map(|r| SonarReading { sensor_pose: r.sensor_pose, range: r.range })
                    .collect(),
                range_min,
                range_sigma,
            },
            Wire::SonarImage { range_resolution, beam_width, beams } => Record::SonarImage(SonarImage {
                range_resolution,
                beam_width,
                beams: beams.into_iter().map(|b| SonarImageBeam { angle: b.angle, t: b.t, bins: b.bins }).collect(),
            }),
            Wire::Image { path, camera } => Record::Image(ImageFrame { path, camera }),
            Wire::Landmarks { observations, range_sigma, bearing_sigma } => Record::Landmarks {
                observations: observations
                    .into_iter()
                    .map(|o| LandmarkObservation { range: o.range, bearing: o.bearing, id: o.id })
                    .collect(),
                range_sigma,
                bearing_sigma,
            },
            Wire::Ranges { observations, range_sigma } => Record::Ranges {
                observations: observations.into_iter().map(|o| RangeObservation { range: o.range, id: o.id }).collect(),
                range_sigma,
            },
            Wire::Truth { pose } => Record::Truth { pose },
            Wire::Unknown => return Ok(None),
        }))
    }
}
