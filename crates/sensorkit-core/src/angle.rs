//! Angle wrapping: the one place where angles are normalized.
//!
//! Every angle output is wrapped to (−π, π], and every difference of angles goes through
//! [`angle_diff`]. Innovations, residuals and averages of angles use these functions.

use std::f64::consts::{PI, TAU};

/// Wraps an angle to (−π, π].
///
/// ```
/// use sensorkit::angle::wrap_angle;
/// use std::f64::consts::PI;
/// assert_eq!(wrap_angle(-PI), PI);
/// assert!((wrap_angle(3.0 * PI / 2.0) + PI / 2.0).abs() < 1e-15);
/// ```
pub fn wrap_angle(angle: f64) -> f64 {
    if angle > -PI && angle <= PI {
        return angle;
    }
    let r = angle.rem_euclid(TAU); // [0, 2π)
    if r > PI {
        r - TAU
    } else {
        r
    }
}

/// The difference `a − b` of two angles, wrapped to (−π, π].
pub fn angle_diff(a: f64, b: f64) -> f64 {
    wrap_angle(a - b)
}

/// The circular mean of weighted angles: `atan2(Σ wᵢ sin θᵢ, Σ wᵢ cos θᵢ)`.
///
/// Returns `None` when the weighted resultant vanishes (e.g. two opposite angles), relative
/// to the total weight.
pub fn mean_angle(angles: impl IntoIterator<Item = (f64, f64)>) -> Option<f64> {
    let (mut s, mut c, mut total) = (0.0, 0.0, 0.0);
    for (theta, w) in angles {
        s += w * theta.sin();
        c += w * theta.cos();
        total += w.abs();
    }
    // Relative to the total weight: sin(π) is 1.2e-16, not 0.
    if !(s.hypot(c) > 1e-12 * total) {
        None
    } else {
        Some(wrap_angle(s.atan2(c)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wrapped_angles_stay_in_half_open_interval() {
        for k in -2000..=2000 {
            let a = k as f64 * 0.0137;
            let w = wrap_angle(a);
            assert!(w > -PI && w <= PI, "{a} -> {w}");
            // Same direction on the circle.
            assert!(((a - w) / TAU - ((a - w) / TAU).round()).abs() < 1e-9);
        }
        assert_eq!(wrap_angle(PI), PI);
        assert_eq!(wrap_angle(-PI), PI);
        assert_eq!(wrap_angle(3.0 * PI), PI);
        assert!(wrap_angle(f64::NAN).is_nan());
    }

    #[test]
    fn angle_diff_crosses_the_seam_the_short_way() {
        let d = angle_diff(-PI + 0.1, PI - 0.1);
        assert!((d - 0.2).abs() < 1e-12);
    }

    #[test]
    fn mean_angle_is_circular() {
        let m = mean_angle([(PI - 0.1, 1.0), (-PI + 0.1, 1.0)]).unwrap();
        assert!((m.abs() - PI).abs() < 1e-12);
        assert!(mean_angle([(0.0, 1.0), (PI, 1.0)]).is_none());
    }
}
