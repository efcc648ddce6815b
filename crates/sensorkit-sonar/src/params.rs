//! The parameters of a Polaroid-style ultrasonic range sensor.

use sensorkit_core::error::{Error, Result};
use std::f64::consts::PI;

/// Beam width, range limits and range noise of one ultrasonic sensor.
///
/// The defaults are those of the Polaroid 6500 ranging module of the Pioneer and Nomad rings:
/// a main lobe about 25° wide, echoes from 0.15 m to about 10 m, and a range error of about
/// 1 cm (1 % at 1 m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SonarParams {
    /// Full width β of the cone (rad), in (0, π]. Default 25°.
    pub beam_width: f64,
    /// Shortest range that gives an echo (m); the transducer is still ringing before. Default 0.15.
    pub range_min: f64,
    /// Ranges at or beyond this are "no echo" (m). Default 10.
    pub range_max: f64,
    /// Standard deviation of the range error (m). Default 0.01.
    pub range_sigma: f64,
}

impl Default for SonarParams {
    fn default() -> Self {
        SonarParams { beam_width: 25f64.to_radians(), range_min: 0.15, range_max: 10.0, range_sigma: 0.01 }
    }
}

impl SonarParams {
    /// Checks that `0 < β ≤ π`, `0 ≤ range_min < range_max` (finite) and `σ ≥ 0` (finite).
    pub fn validate(&self) -> Result<()> {
        validate_beam(self.beam_width, self.range_min, self.range_max)?;
        if !(self.range_sigma >= 0.0 && self.range_sigma.is_finite()) {
            return Err(Error::invalid(format!(
                "sonar range_sigma is {}, expected a finite value ≥ 0",
                self.range_sigma
            )));
        }
        Ok(())
    }

    /// Whether a reading is an echo: `range_min ≤ r < range_max` and `r > 0` (NaN is not).
    #[inline]
    pub fn is_echo(&self, range: f64) -> bool {
        is_echo(range, self.range_min, self.range_max)
    }
}

/// Whether `r` is an echo for a sensor with these limits: `r > 0`, `r ≥ range_min`, `r < range_max`.
///
/// Written so that NaN fails: `null`, 0, negative and max-range readings are "no echo".
#[inline]
pub fn is_echo(range: f64, range_min: f64, range_max: f64) -> bool {
    range > 0.0 && range >= range_min && range < range_max
}

/// Checks a beam width in (0, π] and range limits `0 ≤ range_min < range_max`, all finite.
pub fn validate_beam(beam_width: f64, range_min: f64, range_max: f64) -> Result<()> {
    if !(beam_width > 0.0 && beam_width <= PI) {
        return Err(Error::invalid(format!(
            "sonar beam width is {beam_width} rad ({:.1}°), expected a value in (0°, 180°]",
            beam_width.to_degrees()
        )));
    }
    if !(range_max.is_finite() && range_min.is_finite() && range_min >= 0.0 && range_min < range_max) {
        return Err(Error::invalid(format!(
            "sonar range limits [{range_min}, {range_max}) m, expected 0 ≤ range_min < range_max, finite"
        )));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn zero_max_nan_and_negative_ranges_are_not_echoes() {
        let p = SonarParams::default();
        for r in [0.0, -1.0, f64::NAN, 10.0, 12.0, f64::INFINITY, 0.1] {
            assert!(!p.is_echo(r), "{r}");
        }
        assert!(p.is_echo(0.15) && p.is_echo(9.99));
    }

    #[test]
    fn beam_widths_of_zero_or_above_180_degrees_are_rejected() {
        for beta in [0.0, -0.1, PI + 1e-9, f64::NAN, f64::INFINITY] {
            let p = SonarParams { beam_width: beta, ..SonarParams::default() };
            assert!(p.validate().is_err(), "{beta}");
        }
        assert!(SonarParams { beam_width: PI, ..SonarParams::default() }.validate().is_ok());
        assert!(SonarParams { range_min: 10.0, ..SonarParams::default() }.validate().is_err());
        assert!(SonarParams { range_sigma: -0.1, ..SonarParams::default() }.validate().is_err());
        assert!(SonarParams::default().validate().is_ok());
    }
}
