//! Borenstein and Feng's UMBmark driven on the simulator: the robot steers around a square on
//! its own odometry, clockwise and counter-clockwise, and the true end positions give the
//! systematic errors to [`umbmark_calibration`].
//!
//! Each run starts at the origin heading +x and drives the square of side `L` by pure pursuit
//! on its dead reckoning ([`Steering::Odometry`]). The robot believes it came back; the end
//! error is `ε = true − believed` in the start frame, the quantity that UMBmark measures with a
//! tape. Slip makes each run different, so several runs (seeds `seed, seed + 1, …`) are driven
//! in each direction and [`umbmark_calibration`] takes their centres of gravity.
//!
//! Calibrating is then: [`umbmark`] with the nominal drive, [`UmbmarkRuns::calibrate`],
//! [`UmbmarkCalibration::apply`] to the nominal drive, and [`umbmark`] again with that drive to
//! check the result (`E_max,syst`, [`UmbmarkRuns::max_systematic_error`], should drop).
//!
//! ```
//! use sensorkit::sim::{umbmark, RobotSimParams, UmbmarkParams};
//! // Right wheel 0.4 % larger than the left, wheelbase 1.5 % longer than nominal.
//! let robot = RobotSimParams {
//!     diameter_error_left: -0.002, diameter_error_right: 0.002, wheelbase_error: 0.006,
//!     k_left: 1e-6, k_right: 1e-6, ..RobotSimParams::default()
//! };
//! let params = UmbmarkParams { robot, runs: 2, ..UmbmarkParams::default() };
//! let before = umbmark(&params, 1)?;
//! let cal = before.calibrate(&params)?;
//! assert!((cal.diameter_ratio - 1.004).abs() < 1e-3);
//! let after = umbmark(&UmbmarkParams { drive: Some(cal.apply(&robot.nominal_drive())), ..params }, 1)?;
//! assert!(after.max_systematic_error() < 0.2 * before.max_systematic_error());
//! # Ok::<(), sensorkit::Error>(())
//! ```

use super::robot::RobotSimParams;
use super::scenario::Scenario;
use super::simulate::{simulate, SimParams, Steering};
use super::world::World;
use nalgebra::Vector2;
use sensorkit_core::error::{ensure_positive, Error, Result};
use sensorkit_core::geometry::{Point2, Pose2};
use sensorkit_core::log::Record;
use sensorkit_sensors::odometry::calibration::{umbmark_calibration, SquareDirection, UmbmarkCalibration};
use sensorkit_sensors::odometry::differential::{DifferentialDrive, PoseUpdateForm};
use sensorkit_sensors::odometry::ticks::{tick_delta, CounterWidth};

/// The UMBmark square of side `side` from the origin heading +x, as an open-ground scenario:
/// waypoints `(L, 0), (L, ∓L), (0, ∓L), (0, 0)`, turning right for
/// [`SquareDirection::Clockwise`] and left for counter-clockwise.
pub fn umbmark_square(side: f64, direction: SquareDirection) -> Scenario {
    let s = match direction {
        SquareDirection::Clockwise => -side,
        SquareDirection::CounterClockwise => side,
    };
    let (name, turn) = match direction {
        SquareDirection::Clockwise => ("umbmark-cw", "clockwise"),
        SquareDirection::CounterClockwise => ("umbmark-ccw", "counter-clockwise"),
    };
    let waypoints = vec![Point2::new(side, 0.0), Point2::new(side, s), Point2::new(0.0, s), Point2::new(0.0, 0.0)];
    let description = format!("UMBmark: a {side} m square driven {turn} on open ground");
    Scenario::new(name, &description, World::default(), Pose2::identity(), waypoints)
}

/// How to drive UMBmark on the simulator.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UmbmarkParams {
    /// Side of the square (m). Default 4, as in UMBmark.
    pub side: f64,
    /// Runs in each direction. Default 5, as in UMBmark.
    pub runs: usize,
    /// The simulated robot with its true errors. Default [`RobotSimParams::default`] with a
    /// 0.3 m look-ahead and a 2 cm goal tolerance, so that the corners are nearly sharp.
    pub robot: RobotSimParams,
    /// The drive model the robot steers and believes on; `None` (default): the nominal one,
    /// [`RobotSimParams::nominal_drive`].
    pub drive: Option<DifferentialDrive>,
}

impl Default for UmbmarkParams {
    fn default() -> Self {
        UmbmarkParams {
            side: 4.0,
            runs: 5,
            robot: RobotSimParams { lookahead: 0.3, goal_tolerance: 0.02, ..RobotSimParams::default() },
            drive: None,
        }
    }
}

/// The end errors `ε = true − believed` (m, start frame) of the runs of [`umbmark`].
#[derive(Debug, Clone, PartialEq)]
pub struct UmbmarkRuns {
    /// Clockwise runs, in seed order.
    pub clockwise: Vec<Vector2<f64>>,
    /// Counter-clockwise runs, in seed order.
    pub counter_clockwise: Vec<Vector2<f64>>,
    /// The drive model that was steered on.
    pub drive: DifferentialDrive,
}

impl UmbmarkRuns {
    /// The centre of gravity of the clockwise end errors.
    pub fn clockwise_centre(&self) -> Vector2<f64> {
        centre(&self.clockwise)
    }

    /// The centre of gravity of the counter-clockwise end errors.
    pub fn counter_clockwise_centre(&self) -> Vector2<f64> {
        centre(&self.counter_clockwise)
    }

    /// UMBmark's measure of odometric accuracy, `E_max,syst = max(|c.g._cw|, |c.g._ccw|)` (m).
    pub fn max_systematic_error(&self) -> f64 {
        self.clockwise_centre().norm().max(self.counter_clockwise_centre().norm())
    }

    /// The systematic errors relative to the drive that was steered on,
    /// [`umbmark_calibration`] of these runs; apply them to [`UmbmarkRuns::drive`].
    ///
    /// # Errors
    /// Those of [`umbmark_calibration`].
    pub fn calibrate(&self, params: &UmbmarkParams) -> Result<UmbmarkCalibration> {
        umbmark_calibration(params.side, self.drive.wheelbase, &self.clockwise, &self.counter_clockwise)
    }
}

fn centre(v: &[Vector2<f64>]) -> Vector2<f64> {
    if v.is_empty() {
        Vector2::zeros()
    } else {
        v.iter().sum::<Vector2<f64>>() / v.len() as f64
    }
}

/// Drives `params.runs` UMBmark squares in each direction, steering on odometry with
/// `params.drive`, the run `i` of each direction with seed `seed + i`.
///
/// The believed end pose is the dead reckoning of the logged tick increments with the same
/// drive model (exact arcs), which is what the robot steered on.
///
/// # Errors
/// `InvalidInput` for a non-positive side, zero runs, or a robot or drive model that
/// [`simulate`] rejects; also when a run does not come back within 600 s.
pub fn umbmark(params: &UmbmarkParams, seed: u64) -> Result<UmbmarkRuns> {
    let side = ensure_positive(params.side, "UMBmark square side")?;
    if params.runs == 0 {
        return Err(Error::invalid("UMBmark needs at least one run in each direction"));
    }
    let drive = params.drive.unwrap_or_else(|| params.robot.nominal_drive());
    let sim = SimParams { robot: params.robot, steering: Steering::Odometry(drive), ..SimParams::default() };
    let width = CounterWidth::from_bits(params.robot.encoder_bits)?;
    let run = |direction: SquareDirection, k: u64| -> Result<Vector2<f64>> {
        let square = umbmark_square(side, direction);
        let log = simulate(&square, seed.wrapping_add(k), &SimParams { max_duration: 600.0, ..sim })?;
        let (mut truth, mut believed) = (Pose2::identity(), Pose2::identity());
        let mut last: Option<(i64, i64)> = None;
        for s in &log {
            match s.record {
                Record::Truth { pose } => truth = pose,
                Record::Encoders { left, right } => {
                    if let Some((l0, r0)) = last {
                        let (dl, dr) = (tick_delta(l0, left, width), tick_delta(r0, right, width));
                        believed = believed.compose(&drive.increment_from_ticks(dl, dr, PoseUpdateForm::Arc));
                    }
                    last = Some((left, right));
                }
                _ => {}
            }
        }
        let back = believed.translation().norm();
        if back > side / 2.0 {
            return Err(Error::invalid(format!(
                "the UMBmark run with seed {} ended {back} m from the start by odometry: it did not finish",
                seed.wrapping_add(k)
            )));
        }
        Ok(truth.translation() - believed.translation())
    };
    let mut clockwise = Vec::with_capacity(params.runs);
    let mut counter_clockwise = Vec::with_capacity(params.runs);
    for k in 0..params.runs as u64 {
        clockwise.push(run(SquareDirection::Clockwise, k)?);
        counter_clockwise.push(run(SquareDirection::CounterClockwise, k)?);
    }
    Ok(UmbmarkRuns { clockwise, counter_clockwise, drive })
}
