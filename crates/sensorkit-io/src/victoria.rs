//! Victoria Park dead reckoning (Guivant and Nebot): `time_ms speed_m_per_s steering_rad`.
//!
//! Each row becomes a `control` record with the speed of the **rear-axle centre** and the
//! steering angle, after a `robot` record with the wheelbase `L = 2.83 m`. The vehicle's
//! speed encoder sits on the left rear wheel, `H = 0.76 m` from the centre of the axle, so
//! the centre's speed is `v_c = v_e / (1 − (H/L) tan α)`
//! ([`sensorkit_sensors::odometry::rear_axle_speed_from_wheel_encoder`]). The `robot` record's encoder
//! fields are 0: the vehicle has no differential-drive encoders.
//!
//! The GPS file of the data set is not read: the log format has no GPS record.

use super::jsonl::Log;
use super::real_log::{parse_fields, LogBuilder, ReadOptions};
use super::text::numbered_lines;
use sensorkit_core::error::Result;
use sensorkit_core::log::{Record, RobotParams};
use sensorkit_sensors::odometry::rear_axle_speed_from_wheel_encoder;
use std::path::Path;

/// Wheelbase L of the Victoria Park vehicle (m).
pub const VICTORIA_WHEELBASE: f64 = 2.83;
/// Lateral offset H of the speed encoder from the rear-axle centre (m).
pub const VICTORIA_ENCODER_OFFSET: f64 = 0.76;

/// Reads `dead_reckoning_speed_steering.txt(.gz)`.
pub fn read_victoria_dead_reckoning(path: &Path, options: &ReadOptions) -> Result<Log> {
    let mut b = LogBuilder::new(path, options);
    let mut robot_written = false;
    let mut clamped = 0usize;
    for line in numbered_lines(path)? {
        let (lineno, line) = line?;
        let fields: Vec<&str> = line.split_ascii_whitespace().collect();
        if fields.is_empty() || fields[0].starts_with('#') {
            continue;
        }
        if fields.len() != 3 {
            b.malformed(lineno, format!("{} fields, expected 3 (time_ms speed steering)", fields.len()))?;
            continue;
        }
        let v = match parse_fields::<f64>(&fields, 0) {
            Ok(v) if v.iter().all(|x| x.is_finite()) => v,
            Ok(_) => {
                b.malformed(lineno, "a value is not finite")?;
                continue;
            }
            Err(m) => {
                b.malformed(lineno, m)?;
                continue;
            }
        };
        let t = v[0] * 1e-3;
        if !robot_written {
            b.push(lineno, t, Record::Robot(RobotParams::wheelbase_only(VICTORIA_WHEELBASE)))?;
            robot_written = true;
        }
        let speed = rear_axle_speed_from_wheel_encoder(v[1], v[2], VICTORIA_WHEELBASE, VICTORIA_ENCODER_OFFSET)
            .unwrap_or_else(|| {
                clamped += 1;
                v[1]
            });
        b.push(lineno, t, Record::Control { speed, steering: Some(v[2]), omega: None })?;
    }
    let mut log = b.finish();
    if clamped > 0 {
        log.warnings.push(format!(
            "{}: {clamped} rows steer too hard for the encoder-offset correction; their speed is used as measured",
            path.display()
        ));
    }
    Ok(log)
}
