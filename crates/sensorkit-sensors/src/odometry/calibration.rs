//! Odometry calibration with Borenstein and Feng's UMBmark.
//!
//! The robot drives a square of side `L` by its own odometry, clockwise and counter-clockwise,
//! and the true end position is measured. Two systematic errors explain the end errors to
//! first order:
//! - **Type A**, the wheelbase: `b_true = E_b b_nominal`, so each 90° turn by odometry is a
//!   true turn of `90° − α` with `E_b = 90° / (90° − α)`.
//! - **Type B**, the ratio of wheel diameters `E_d = D_R / D_L` (their mean is right): each
//!   "straight" leg is an arc of heading change β with radius `R = (L/2) / sin(β/2)` and
//!   `E_d = (R + b/2) / (R − b/2)`.
//!
//! With the start heading along +x and the end error `ε = true − odometry` (odometry says the
//! square closed), a first-order expansion gives
//!
//! ```text
//! clockwise:          ε_x = ε_y = −2L (α + β)
//! counter-clockwise:  ε_x = −ε_y = 2L (β − α)
//! α = (x_cw + x_ccw)/(−4L) = (y_cw − y_ccw)/(−4L)
//! β = (x_cw − x_ccw)/(−4L) = (y_cw + y_ccw)/(−4L)
//! ```
//!
//! The centres of gravity of several runs in each direction are used, and α, β are the means
//! of their x and y estimates.
//!
//! [`drive_square_by_odometry`] drives the square with exact kinematics (no controller, no
//! noise), for checking the formulas. On the simulator, `sensorkit::sim::umbmark` drives it as
//! UMBmark does: the robot steers by pure pursuit on its own dead reckoning
//! (`sensorkit::sim::Steering::Odometry`) from quantized, slipping encoders, and the true end
//! positions give the errors. With the right wheel 0.4 % larger than the left
//! (`E_d = 1.00401`) and a wheelbase 1.5 % long (`E_b = 1.015`), 5 runs each way at slip
//! k = 1e-6 m²/m estimate `E_d = 1.00392`, `E_b = 1.01525`, and the calibrated model cuts
//! `E_max,syst` from 0.713 m to 0.038 m and the drift on the 81 m office loop from 5.2 m to
//! 0.21 m RMS (`tests/umbmark_calibration_on_the_simulator.rs`).

use super::differential::{increment_from_wheels, DifferentialDrive, PoseUpdateForm, WheelDistances};
use nalgebra::Vector2;
use sensorkit_core::error::{ensure_positive, Error, Result};
use sensorkit_core::geometry::Pose2;
use std::f64::consts::FRAC_PI_2;

/// Direction of a UMBmark square.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SquareDirection {
    /// Turning right at each corner.
    Clockwise,
    /// Turning left at each corner.
    CounterClockwise,
}

/// The systematic errors estimated by UMBmark.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UmbmarkCalibration {
    /// Turn error per 90° corner α (rad).
    pub alpha: f64,
    /// Heading change per straight leg β (rad).
    pub beta: f64,
    /// `E_d = D_R / D_L`.
    pub diameter_ratio: f64,
    /// `E_b = b_true / b_nominal`.
    pub wheelbase_scale: f64,
}

impl UmbmarkCalibration {
    /// The corrected drive: the wheelbase times `E_b`, and the wheel factors scaled by
    /// `2/(E_d + 1)` (left) and `2E_d/(E_d + 1)` (right), which keeps their mean.
    pub fn apply(&self, drive: &DifferentialDrive) -> DifferentialDrive {
        let e = self.diameter_ratio;
        DifferentialDrive {
            meters_per_tick_left: drive.meters_per_tick_left * 2.0 / (e + 1.0),
            meters_per_tick_right: drive.meters_per_tick_right * 2.0 * e / (e + 1.0),
            wheelbase: drive.wheelbase * self.wheelbase_scale,
        }
    }
}

/// UMBmark from the end errors `true − odometry` (start frame, start heading +x) of runs of a
/// square of side `side` driven clockwise and counter-clockwise, for nominal wheelbase
/// `wheelbase`.
///
/// ```
/// use sensorkit::odometry::umbmark_calibration;
/// use nalgebra::Vector2;
/// // Pure wheelbase error: α = 0.01 rad, so ε_cw = (−0.08, −0.08), ε_ccw = (−0.08, 0.08) on 4 m.
/// let cal = umbmark_calibration(4.0, 0.5, &[Vector2::new(-0.08, -0.08)], &[Vector2::new(-0.08, 0.08)])?;
/// assert!((cal.alpha - 0.01).abs() < 1e-15 && cal.beta.abs() < 1e-15);
/// assert!((cal.diameter_ratio - 1.0).abs() < 1e-15);
/// # Ok::<(), sensorkit::Error>(())
/// ```
pub fn umbmark_calibration(
    side: f64,
    wheelbase: f64,
    clockwise_errors: &[Vector2<f64>],
    counter_clockwise_errors: &[Vector2<f64>],
) -> Result<UmbmarkCalibration> {
    let l = ensure_positive(side, "square side")?;
    let b = ensure_positive(wheelbase, "wheelbase")?;
    let centre = |runs: &[Vector2<f64>], name: &str| -> Result<Vector2<f64>> {
        if runs.is_empty() || runs.iter().any(|e| !e.iter().all(|v| v.is_finite())) {
            return Err(Error::invalid(format!("UMBmark needs finite {name} end errors")));
        }
        Ok(runs.iter().sum::<Vector2<f64>>() / runs.len() as f64)
    };
    let cw = centre(clockwise_errors, "clockwise")?;
    let ccw = centre(counter_clockwise_errors, "counter-clockwise")?;
    let alpha = 0.5 * ((cw.x + ccw.x) + (cw.y - ccw.y)) / (-4.0 * l);
    let beta = 0.5 * ((cw.x - ccw.x) + (cw.y + ccw.y)) / (-4.0 * l);
    if !(alpha.abs() < FRAC_PI_2 && beta.abs() < 1.0) {
        return Err(Error::invalid(format!(
            "UMBmark errors are too large for its first-order model (α = {alpha}, β = {beta})"
        )));
    }
    // 1/R = 2 sin(β/2)/L, so that β = 0 needs no special case.
    let half_b_over_r = 0.5 * b * 2.0 * (0.5 * beta).sin() / l;
    Ok(UmbmarkCalibration {
        alpha,
        beta,
        diameter_ratio: (1.0 + half_b_over_r) / (1.0 - half_b_over_r),
        wheelbase_scale: FRAC_PI_2 / (FRAC_PI_2 - alpha),
    })
}

/// Drives one UMBmark square by odometry with exact kinematics: the controller commands
/// wheel motions so that the `believed` drive sees four legs of `side` and four 90° turns on
/// the spot; the `actual` drive says where the robot really goes. Returns the true end pose
/// in the start frame (odometry believes it is back at the identity).
pub fn drive_square_by_odometry(
    actual: &DifferentialDrive,
    believed: &DifferentialDrive,
    side: f64,
    direction: SquareDirection,
) -> Pose2 {
    let turn = match direction {
        SquareDirection::Clockwise => -FRAC_PI_2,
        SquareDirection::CounterClockwise => FRAC_PI_2,
    };
    // Ticks (real-valued) that the believed model turns into the wanted wheel distances.
    let true_wheels = |left: f64, right: f64| WheelDistances {
        left: actual.meters_per_tick_left * left / believed.meters_per_tick_left,
        right: actual.meters_per_tick_right * right / believed.meters_per_tick_right,
    };
    let leg = true_wheels(side, side);
    let half_turn_arc = 0.5 * turn * believed.wheelbase;
    let corner = true_wheels(-half_turn_arc, half_turn_arc);
    let mut pose = Pose2::identity();
    for _ in 0..4 {
        pose = pose.compose(&increment_from_wheels(&leg, actual.wheelbase, PoseUpdateForm::Arc));
        pose = pose.compose(&increment_from_wheels(&corner, actual.wheelbase, PoseUpdateForm::Arc));
    }
    pose
}

#[cfg(test)]
mod tests {
    use super::*;

    fn drive(left_scale: f64, right_scale: f64, b: f64) -> DifferentialDrive {
        DifferentialDrive {
            meters_per_tick_left: 1e-4 * left_scale,
            meters_per_tick_right: 1e-4 * right_scale,
            wheelbase: b,
        }
    }

    fn end_error(actual: &DifferentialDrive, believed: &DifferentialDrive, dir: SquareDirection) -> Vector2<f64> {
        drive_square_by_odometry(actual, believed, 4.0, dir).translation()
    }

    #[test]
    fn a_perfect_robot_closes_the_square() {
        let d = drive(1.0, 1.0, 0.5);
        for dir in [SquareDirection::Clockwise, SquareDirection::CounterClockwise] {
            let e = drive_square_by_odometry(&d, &d, 4.0, dir);
            assert!(e.translation().norm() < 1e-14 && e.theta.abs() < 1e-14, "{e:?}");
        }
    }

    #[test]
    fn umbmark_recovers_known_errors_and_calibration_removes_most_of_the_drift() {
        // The right wheel is 0.5 % larger than the left (mean kept), the wheelbase 2 % larger.
        let e_d: f64 = 1.005;
        let (sl, sr) = (2.0 / (e_d + 1.0), 2.0 * e_d / (e_d + 1.0));
        let nominal = drive(1.0, 1.0, 0.5);
        let actual = drive(sl, sr, 0.51);
        let cw = end_error(&actual, &nominal, SquareDirection::Clockwise);
        let ccw = end_error(&actual, &nominal, SquareDirection::CounterClockwise);
        let cal = umbmark_calibration(4.0, 0.5, &[cw], &[ccw]).unwrap();
        println!(
            "before: cw {:.4} m, ccw {:.4} m; E_d = {:.5}, E_b = {:.5}",
            cw.norm(),
            ccw.norm(),
            cal.diameter_ratio,
            cal.wheelbase_scale
        );
        // First-order estimates: the errors of the model are O(α², β²) relative.
        assert!((cal.diameter_ratio - e_d).abs() < 2e-4, "{cal:?}");
        assert!((cal.wheelbase_scale - 1.02).abs() < 2e-3, "{cal:?}");
        let corrected = cal.apply(&nominal);
        let cw2 = end_error(&actual, &corrected, SquareDirection::Clockwise);
        let ccw2 = end_error(&actual, &corrected, SquareDirection::CounterClockwise);
        println!("after: cw {:.4} m, ccw {:.4} m", cw2.norm(), ccw2.norm());
        // UMBmark's measure is the larger of the two centre-of-gravity errors.
        let before = cw.norm().max(ccw.norm());
        let after = cw2.norm().max(ccw2.norm());
        assert!(after < 0.1 * before, "before {before}, after {after}");
        // One more round converges further.
        let cal2 = umbmark_calibration(4.0, corrected.wheelbase, &[cw2], &[ccw2]).unwrap();
        let twice = cal2.apply(&corrected);
        let after2 = end_error(&actual, &twice, SquareDirection::Clockwise).norm();
        assert!(after2 < 0.2 * after, "{after2} {after}");
    }

    #[test]
    fn diameter_error_alone_curves_both_squares_the_same_way() {
        let e_d: f64 = 1.01;
        let actual = drive(2.0 / (e_d + 1.0), 2.0 * e_d / (e_d + 1.0), 0.5);
        let nominal = drive(1.0, 1.0, 0.5);
        let cw = end_error(&actual, &nominal, SquareDirection::Clockwise);
        let ccw = end_error(&actual, &nominal, SquareDirection::CounterClockwise);
        let cal = umbmark_calibration(4.0, 0.5, &[cw], &[ccw]).unwrap();
        // β ≈ 0.08 rad here; the first-order model leaks O(β²) ≈ 0.006 into α.
        assert!(cal.alpha.abs() < 0.1 * cal.beta && cal.beta > 0.0, "{cal:?}");
        assert!((cal.diameter_ratio - e_d).abs() < 5e-4, "{cal:?}");
        assert!(umbmark_calibration(4.0, 0.5, &[], &[ccw]).is_err());
        assert!(umbmark_calibration(0.0, 0.5, &[cw], &[ccw]).is_err());
    }
}
