//! Differential drive from wheel encoders, in the course's notation.
//!
//! ```text
//! c_m = π D_n / (n C_e)                  metres per encoder tick
//! ΔU_L = c_m N_L,  ΔU_R = c_m N_R        wheel distances
//! ΔU = (ΔU_R + ΔU_L) / 2,  Δθ = (ΔU_R − ΔU_L) / b
//! ```
//!
//! The increment is returned as a [`Pose2`] in the previous robot frame (`prev_from_next`), so
//! that the new pose is `world_from_prev ⊕ increment`. Three forms of the increment:
//!
//! ```text
//! Slide    (the course's):  [ΔU cos Δθ,        ΔU sin Δθ,        Δθ]
//! Midpoint:                 [ΔU cos(Δθ/2),     ΔU sin(Δθ/2),     Δθ]
//! Arc      (exact):         [ΔU sin Δθ / Δθ,   ΔU (1 − cos Δθ)/Δθ, Δθ]
//! ```
//!
//! The exact arc is the chord `ΔU · sin(Δθ/2)/(Δθ/2)` at the direction `Δθ/2`, for wheels that
//! turn at constant speeds during the step. Against it:
//! - **Slide** moves along the *final* heading instead of the chord direction: the position is
//!   off by `≈ ΔU |Δθ| / 2` (first order in Δθ), mostly sideways.
//! - **Midpoint** has the chord's direction and its length `ΔU` instead of `ΔU sinc(Δθ/2)`:
//!   the position is off by `ΔU (1 − sin(Δθ/2)/(Δθ/2)) ≈ ΔU Δθ² / 24` (second order), along
//!   the chord.
//!
//! All three have the same heading `Δθ`.

use nalgebra::{Matrix2, Matrix3x2};
use sensorkit_core::error::{ensure_positive, Result};
use sensorkit_core::geometry::Pose2;
use sensorkit_core::log::RobotParams;

/// Which pose-update formula turns (ΔU, Δθ) into an increment.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum PoseUpdateForm {
    /// The course's form: move ΔU along the new heading θ_{k−1} + Δθ. Error `≈ ΔU|Δθ|/2`.
    Slide,
    /// Move ΔU along the mean heading θ_{k−1} + Δθ/2. Error `≈ ΔU Δθ²/24`.
    Midpoint,
    /// The exact circular arc (constant wheel speeds during the step). The default.
    #[default]
    Arc,
}

impl PoseUpdateForm {
    /// The names [`PoseUpdateForm::from_name`] accepts: `slide`, `midpoint`, `arc`.
    pub const NAMES: [&'static str; 3] = ["slide", "midpoint", "arc"];

    /// The form of a name of [`PoseUpdateForm::NAMES`].
    pub fn from_name(name: &str) -> Option<Self> {
        match name {
            "slide" => Some(PoseUpdateForm::Slide),
            "midpoint" => Some(PoseUpdateForm::Midpoint),
            "arc" => Some(PoseUpdateForm::Arc),
            _ => None,
        }
    }
}

/// Distances travelled by the two wheels during one step (m).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct WheelDistances {
    /// ΔU_L.
    pub left: f64,
    /// ΔU_R.
    pub right: f64,
}

impl WheelDistances {
    /// The distance of the axle's centre, `ΔU = (ΔU_R + ΔU_L)/2`.
    pub fn forward(&self) -> f64 {
        0.5 * (self.right + self.left)
    }

    /// The heading change `Δθ = (ΔU_R − ΔU_L)/b` for wheelbase `b`.
    pub fn rotation(&self, wheelbase: f64) -> f64 {
        (self.right - self.left) / wheelbase
    }
}

/// A validated differential-drive geometry: metres per tick for each wheel, and the wheelbase.
///
/// The course has one `c_m` for both wheels; the two factors differ only after a calibration
/// ([`crate::odometry::UmbmarkCalibration`]) finds unequal wheel diameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DifferentialDrive {
    /// Metres per tick of the left wheel.
    pub meters_per_tick_left: f64,
    /// Metres per tick of the right wheel.
    pub meters_per_tick_right: f64,
    /// Distance between the wheels b (m).
    pub wheelbase: f64,
}

/// The course's `c_m = π D_n / (n C_e)`: metres per encoder tick.
///
/// ```
/// // D_n = 0.1 m, C_e = 1000 ticks per motor turn, n = 10 motor turns per wheel turn.
/// let c_m = sensorkit::odometry::meters_per_tick(0.1, 1000.0, 10.0);
/// assert!((c_m - std::f64::consts::PI * 1e-5).abs() < 1e-18);
/// ```
pub fn meters_per_tick(wheel_diameter: f64, encoder_resolution: f64, gear_ratio: f64) -> f64 {
    std::f64::consts::PI * wheel_diameter / (gear_ratio * encoder_resolution)
}

impl DifferentialDrive {
    /// From the robot parameters of a log. Diameter, resolution, gear ratio and wheelbase must
    /// be finite and strictly positive.
    pub fn from_robot(robot: &RobotParams) -> Result<Self> {
        let d = ensure_positive(robot.wheel_diameter, "wheel_diameter")?;
        let ce = ensure_positive(robot.encoder_resolution, "encoder_resolution")?;
        let n = ensure_positive(robot.gear_ratio, "gear_ratio")?;
        let b = ensure_positive(robot.wheelbase, "wheelbase")?;
        let c_m = meters_per_tick(d, ce, n);
        Ok(DifferentialDrive { meters_per_tick_left: c_m, meters_per_tick_right: c_m, wheelbase: b })
    }

    /// Wheel distances for tick increments `N_L`, `N_R`: `ΔU = c_m N`.
    pub fn wheel_distances(&self, ticks_left: i64, ticks_right: i64) -> WheelDistances {
        WheelDistances {
            left: self.meters_per_tick_left * ticks_left as f64,
            right: self.meters_per_tick_right * ticks_right as f64,
        }
    }

    /// The increment `prev_from_next` for tick increments `N_L`, `N_R`.
    pub fn increment_from_ticks(&self, ticks_left: i64, ticks_right: i64, form: PoseUpdateForm) -> Pose2 {
        increment_from_wheels(&self.wheel_distances(ticks_left, ticks_right), self.wheelbase, form)
    }
}

/// The increment `prev_from_next` for wheel distances and wheelbase `b`.
///
/// ```
/// use sensorkit::odometry::{increment_from_wheels, PoseUpdateForm, WheelDistances};
/// // Right wheel π/4 m, left wheel 0, wheelbase 0.5: a quarter turn about the left wheel.
/// let w = WheelDistances { left: 0.0, right: std::f64::consts::FRAC_PI_4 };
/// let inc = increment_from_wheels(&w, 0.5, PoseUpdateForm::Arc);
/// assert!((inc.x - 0.25).abs() < 1e-15 && (inc.y - 0.25).abs() < 1e-15);
/// ```
pub fn increment_from_wheels(wheels: &WheelDistances, wheelbase: f64, form: PoseUpdateForm) -> Pose2 {
    increment_from_motion(wheels.forward(), wheels.rotation(wheelbase), form)
}

/// The increment `prev_from_next` for a forward distance ΔU and a heading change Δθ.
pub fn increment_from_motion(delta_u: f64, delta_theta: f64, form: PoseUpdateForm) -> Pose2 {
    let (dx, dy) = match form {
        PoseUpdateForm::Slide => {
            let (s, c) = delta_theta.sin_cos();
            (delta_u * c, delta_u * s)
        }
        PoseUpdateForm::Midpoint => {
            let (s, c) = (0.5 * delta_theta).sin_cos();
            (delta_u * c, delta_u * s)
        }
        PoseUpdateForm::Arc => {
            let a = ArcFactors::new(delta_theta);
            (delta_u * a.f, delta_u * a.g)
        }
    };
    Pose2::new(dx, dy, delta_theta)
}

/// `f = sin Δθ / Δθ`, `g = (1 − cos Δθ)/Δθ` and their derivatives, with series below 1e-2 rad.
struct ArcFactors {
    f: f64,
    g: f64,
    df: f64,
    dg: f64,
}

impl ArcFactors {
    /// Below |Δθ| = 1e-2 the closed forms lose digits to cancellation (`1 − cos`), so the
    /// Taylor series are used; their truncation error there is below 1e-18.
    fn new(t: f64) -> Self {
        if t.abs() < 1e-2 {
            let t2 = t * t;
            ArcFactors {
                f: 1.0 - t2 / 6.0 * (1.0 - t2 / 20.0 * (1.0 - t2 / 42.0)),
                g: t / 2.0 * (1.0 - t2 / 12.0 * (1.0 - t2 / 30.0)),
                df: -t / 3.0 * (1.0 - t2 / 10.0 * (1.0 - t2 / 28.0)),
                dg: 0.5 - t2 / 8.0 * (1.0 - t2 / 18.0),
            }
        } else {
            let (s, c) = t.sin_cos();
            ArcFactors { f: s / t, g: (1.0 - c) / t, df: (t * c - s) / (t * t), dg: (t * s - (1.0 - c)) / (t * t) }
        }
    }
}

/// Jacobian of the increment `[dx, dy, dθ]` with respect to `(ΔU, Δθ)`.
///
/// ```text
/// Slide:    [[cos Δθ, −ΔU sin Δθ], [sin Δθ, ΔU cos Δθ], [0, 1]]
/// Midpoint: [[cos h, −ΔU sin h / 2], [sin h, ΔU cos h / 2], [0, 1]],  h = Δθ/2
/// Arc:      [[f, ΔU f'], [g, ΔU g'], [0, 1]],  f = sin Δθ/Δθ, g = (1 − cos Δθ)/Δθ
/// ```
pub fn increment_jacobian_wrt_motion(delta_u: f64, delta_theta: f64, form: PoseUpdateForm) -> Matrix3x2<f64> {
    match form {
        PoseUpdateForm::Slide => {
            let (s, c) = delta_theta.sin_cos();
            Matrix3x2::new(c, -delta_u * s, s, delta_u * c, 0.0, 1.0)
        }
        PoseUpdateForm::Midpoint => {
            let (s, c) = (0.5 * delta_theta).sin_cos();
            Matrix3x2::new(c, -0.5 * delta_u * s, s, 0.5 * delta_u * c, 0.0, 1.0)
        }
        PoseUpdateForm::Arc => {
            let a = ArcFactors::new(delta_theta);
            Matrix3x2::new(a.f, delta_u * a.df, a.g, delta_u * a.dg, 0.0, 1.0)
        }
    }
}

/// The increment and its Jacobian with respect to `(ΔU, Δθ)` together, sharing one `sin_cos`:
/// the same values as [`increment_from_motion`] and [`increment_jacobian_wrt_motion`].
pub fn increment_with_jacobian_wrt_motion(
    delta_u: f64,
    delta_theta: f64,
    form: PoseUpdateForm,
) -> (Pose2, Matrix3x2<f64>) {
    let (dx, dy, j) = match form {
        PoseUpdateForm::Slide => {
            let (s, c) = delta_theta.sin_cos();
            (delta_u * c, delta_u * s, Matrix3x2::new(c, -delta_u * s, s, delta_u * c, 0.0, 1.0))
        }
        PoseUpdateForm::Midpoint => {
            let (s, c) = (0.5 * delta_theta).sin_cos();
            (delta_u * c, delta_u * s, Matrix3x2::new(c, -0.5 * delta_u * s, s, 0.5 * delta_u * c, 0.0, 1.0))
        }
        PoseUpdateForm::Arc => {
            let a = ArcFactors::new(delta_theta);
            (delta_u * a.f, delta_u * a.g, Matrix3x2::new(a.f, delta_u * a.df, a.g, delta_u * a.dg, 0.0, 1.0))
        }
    };
    (Pose2::new(dx, dy, delta_theta), j)
}

/// `∂(ΔU, Δθ)/∂(ΔU_L, ΔU_R) = [[1/2, 1/2], [−1/b, 1/b]]`.
pub fn motion_jacobian_wrt_wheels(wheelbase: f64) -> Matrix2<f64> {
    Matrix2::new(0.5, 0.5, -1.0 / wheelbase, 1.0 / wheelbase)
}

/// Jacobian of the increment `[dx, dy, dθ]` with respect to `(ΔU_L, ΔU_R)`:
/// `∂inc/∂(ΔU, Δθ) · ∂(ΔU, Δθ)/∂(ΔU_L, ΔU_R)`.
pub fn increment_jacobian_wrt_wheels(wheels: &WheelDistances, wheelbase: f64, form: PoseUpdateForm) -> Matrix3x2<f64> {
    increment_jacobian_wrt_motion(wheels.forward(), wheels.rotation(wheelbase), form)
        * motion_jacobian_wrt_wheels(wheelbase)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector2;
    use sensorkit_core::numdiff::{jacobians_agree, numerical_jacobian};

    const FORMS: [PoseUpdateForm; 3] = [PoseUpdateForm::Slide, PoseUpdateForm::Midpoint, PoseUpdateForm::Arc];

    fn position_error(form: PoseUpdateForm, du: f64, dth: f64) -> f64 {
        let a = increment_from_motion(du, dth, form);
        let e = increment_from_motion(du, dth, PoseUpdateForm::Arc);
        (a.translation() - e.translation()).norm()
    }

    #[test]
    fn arc_is_exact_for_a_quarter_circle() {
        // Radius 2 m, quarter circle: ends at (2, 2) facing +y.
        let inc = increment_from_motion(std::f64::consts::PI, std::f64::consts::FRAC_PI_2, PoseUpdateForm::Arc);
        assert!((inc.x - 2.0).abs() < 1e-15 && (inc.y - 2.0).abs() < 1e-15);
        // Integrating the same arc in 10⁴ small midpoint steps converges to it.
        let mut p = Pose2::identity();
        for _ in 0..10_000 {
            p = p.compose(&increment_from_motion(
                std::f64::consts::PI / 1e4,
                std::f64::consts::FRAC_PI_2 / 1e4,
                PoseUpdateForm::Midpoint,
            ));
        }
        // Midpoint error per step ΔU Δθ²/24 ≈ 1.6e-13, summed over 10⁴ steps ≈ 1.6e-9.
        assert!((p.x - 2.0).abs() < 1e-8 && (p.y - 2.0).abs() < 1e-8);
    }

    #[test]
    fn slide_error_is_first_order_and_midpoint_second_order_in_the_heading_change() {
        let du = 1.0;
        for dth in [0.2, 0.1, 0.05, -0.05] {
            let slide = position_error(PoseUpdateForm::Slide, du, dth);
            let mid = position_error(PoseUpdateForm::Midpoint, du, dth);
            // Leading terms: ΔU|Δθ|/2 and ΔU Δθ²/24; the next terms are relatively O(Δθ²).
            assert!((slide / (du * dth.abs() / 2.0) - 1.0).abs() < dth * dth, "slide {slide} at {dth}");
            assert!((mid / (du * dth * dth / 24.0) - 1.0).abs() < dth * dth, "midpoint {mid} at {dth}");
        }
        // Halving Δθ halves the slide error and quarters the midpoint error.
        let r_slide = position_error(PoseUpdateForm::Slide, du, 0.1) / position_error(PoseUpdateForm::Slide, du, 0.05);
        let r_mid =
            position_error(PoseUpdateForm::Midpoint, du, 0.1) / position_error(PoseUpdateForm::Midpoint, du, 0.05);
        assert!((r_slide - 2.0).abs() < 0.01 && (r_mid - 4.0).abs() < 0.01, "{r_slide} {r_mid}");
        // Straight motion: every form is exact.
        for form in FORMS {
            assert_eq!(increment_from_motion(0.7, 0.0, form), Pose2::new(0.7, 0.0, 0.0));
        }
    }

    /// D = 0.2 m, C_e = 500, n = 2, b = 0.4 m, no noise model, counters that do not wrap.
    fn robot_d20() -> RobotParams {
        RobotParams {
            wheel_diameter: 0.2,
            encoder_resolution: 500.0,
            gear_ratio: 2.0,
            wheelbase: 0.4,
            odometry_noise: None,
            encoder_bits: None,
        }
    }

    #[test]
    fn hand_computed_increment_from_ticks() {
        // D = 0.2 m, C_e = 500, n = 2: c_m = π·0.2/1000 = 6.283185307179586e-4 m/tick.
        let robot = robot_d20();
        let dd = DifferentialDrive::from_robot(&robot).unwrap();
        // N_L = 100, N_R = 300: ΔU_L = 0.06283185, ΔU_R = 0.18849556, ΔU = 0.12566371,
        // Δθ = 0.12566371/0.4 = 0.31415927 rad.
        let inc = dd.increment_from_ticks(100, 300, PoseUpdateForm::Slide);
        assert!((inc.theta - 0.314_159_265_358_979_3).abs() < 1e-15);
        // Slide: ΔU cos Δθ = 0.12566371·0.95105652 = 0.11951329; ΔU sin Δθ = 0.03883222.
        assert!((inc.x - 0.119_513_286_6).abs() < 1e-9 && (inc.y - 0.038_832_220_8).abs() < 1e-9, "{inc:?}");
    }

    #[test]
    fn bad_robot_parameters_are_errors() {
        let good = robot_d20();
        assert!(DifferentialDrive::from_robot(&good).is_ok());
        for bad in [
            RobotParams { wheelbase: 0.0, ..good },
            RobotParams { wheelbase: -0.4, ..good },
            RobotParams { wheel_diameter: 0.0, ..good },
            RobotParams { wheel_diameter: -1.0, ..good },
            RobotParams { gear_ratio: f64::NAN, ..good },
        ] {
            let e = DifferentialDrive::from_robot(&bad).unwrap_err().to_string();
            assert!(e.contains("wheel") || e.contains("gear"), "{e}");
        }
    }

    #[test]
    fn increment_jacobians_match_numerical_ones() {
        let b = 0.45;
        for form in FORMS {
            for (l, r) in
                [(0.3, 0.32), (0.1, -0.1), (0.2, 0.2), (0.2, 0.2 + 1e-9), (-0.3, 0.5), (0.0, 0.004), (1.0, 1.6)]
            {
                let w = WheelDistances { left: l, right: r };
                let analytic = increment_jacobian_wrt_wheels(&w, b, form);
                let f = |v: &Vector2<f64>| {
                    increment_from_wheels(&WheelDistances { left: v[0], right: v[1] }, b, form).to_vector()
                };
                let numeric = numerical_jacobian(f, &Vector2::new(l, r), 1e-6, &[2]);
                // Central differences with h = 1e-6: truncation ~h² ≈ 1e-12, round-off ~ε/h ≈ 1e-10.
                assert!(jacobians_agree(&analytic, &numeric, 1e-8, 1e-7), "{form:?} {l} {r}\n{analytic}{numeric}");
            }
        }
        // Hand-derived: a straight step of ΔU = 1 with the arc: ∂dy/∂Δθ = ΔU/2, ∂dx/∂Δθ = 0.
        let j = increment_jacobian_wrt_motion(1.0, 0.0, PoseUpdateForm::Arc);
        assert_eq!(j, Matrix3x2::new(1.0, 0.0, 0.0, 0.5, 0.0, 1.0));
        // And the slide: ∂dy/∂Δθ = ΔU.
        let j = increment_jacobian_wrt_motion(1.0, 0.0, PoseUpdateForm::Slide);
        assert_eq!(j, Matrix3x2::new(1.0, 0.0, 0.0, 1.0, 0.0, 1.0));
    }

    #[test]
    fn arc_series_and_closed_form_agree_at_the_switch() {
        for t in [1e-2 - 1e-12, 1e-2, -1e-2] {
            let below = ArcFactors::new(t * (1.0 - 1e-9));
            let above = ArcFactors::new(t * (1.0 + 1e-9));
            // The factors are smooth; both sides differ by ~1e-11 from the 1e-9 step itself.
            for (a, b) in [(below.f, above.f), (below.g, above.g), (below.df, above.df), (below.dg, above.dg)] {
                assert!((a - b).abs() < 1e-10, "{t}: {a} {b}");
            }
        }
        for form in FORMS {
            for (du, dth) in [(0.3, 0.2), (1.0, 0.0), (-0.5, -3.0)] {
                let (inc, j) = increment_with_jacobian_wrt_motion(du, dth, form);
                assert_eq!(inc, increment_from_motion(du, dth, form));
                assert_eq!(j, increment_jacobian_wrt_motion(du, dth, form));
            }
        }
        let inc = increment_from_motion(2.0, 1e-9, PoseUpdateForm::Arc);
        assert!((inc.y - 1e-9).abs() < 1e-24 && inc.x == 2.0);
    }
}
