//! The simulated differential-drive robot: exact kinematics for the truth, and wheel encoders
//! with quantization, systematic wheel errors and random slip for the measurement.
//!
//! Per step of `dt` with commanded speed `v` and turn rate `ω` (held constant over the step),
//! the robot moves along the exact arc `Δs = v dt`, `Δθ = ω dt`. Its true wheels travel
//!
//! ```text
//! ΔU_L = Δs − Δθ b/2,   ΔU_R = Δs + Δθ b/2        (b = true wheelbase = b_n + e_b)
//! ```
//!
//! Each wheel then slips: it turns by the distance `ΔU + ε`, `ε ~ N(0, k |ΔU|)` (the
//! `odometry_noise` of the `robot` record: k is a variance per metre, m²/m). A wheel whose true
//! diameter is `D_n (1 + e)` counts `(ΔU + ε) / (c_m (1 + e))` ticks, with `c_m = π D_n / (n C_e)`
//! the nominal metres per tick, so odometry that uses `D_n` sees `(ΔU + ε) / (1 + e)`. The
//! counters hold the rounded cumulative count, so quantization never accumulates (its error
//! stays within half a tick of the cumulative travel), and wrap at `2^bits` when
//! `encoder_bits` is set.

use nalgebra::{Matrix2, Matrix3};
use rand::Rng;
use rand_distr::StandardNormal;
use sensorkit_core::error::{ensure_finite, ensure_positive, Error, Result};
use sensorkit_core::geometry::Pose2;
use sensorkit_core::log::{OdometryNoise, RobotParams};
use sensorkit_sensors::odometry::differential::{
    increment_from_motion, increment_with_jacobian_wrt_motion, motion_jacobian_wrt_wheels, DifferentialDrive,
    PoseUpdateForm,
};

/// Parameters of the simulated robot, its encoders and its errors.
///
/// The defaults are a small indoor robot: 0.1 m wheels, 512-tick encoders behind a 30:1
/// gearbox (c_m = 20.45 µm per tick), a 0.4 m wheelbase, diameters 0.05% off in opposite
/// directions (UMBmark's type-A error, `E_d = D_R/D_L = 0.999`), a 1 mm wheelbase error
/// (type B), and slip `k = 1e-5 m²/m` per wheel (3.2 mm standard deviation after 1 m), at
/// 10 Hz, up to 0.5 m/s and 1 rad/s. With these, dead reckoning on the built-in routes ends
/// 1–8% of the distance travelled off (office, park) and 5–12% (corridor), depending on the seed.
///
/// For consistency tests use [`RobotSimParams::model_matched`]: no systematic error, so the
/// only noise is what a filter with `odometry_noise = {k_left, k_right}` models.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RobotSimParams {
    /// Nominal wheel diameter D_n (m), as written in the `robot` record. Default 0.1.
    pub wheel_diameter: f64,
    /// Encoder resolution C_e (ticks per motor turn). Default 512.
    pub encoder_resolution: f64,
    /// Gear ratio n (motor turns per wheel turn). Default 30.
    pub gear_ratio: f64,
    /// Nominal wheelbase b_n (m), as written in the `robot` record. Default 0.4.
    pub wheelbase: f64,
    /// Width of the unsigned encoder counters; `None` (default) for counters that do not wrap.
    pub encoder_bits: Option<u32>,
    /// Relative error of the true left wheel diameter: `D_L = D_n (1 + e_L)`. Default +0.0005.
    pub diameter_error_left: f64,
    /// Relative error of the true right wheel diameter: `D_R = D_n (1 + e_R)`. Default −0.0005.
    pub diameter_error_right: f64,
    /// Error of the true wheelbase (m): `b = b_n + e_b`. Default 0.001.
    pub wheelbase_error: f64,
    /// Left wheel slip variance per metre travelled (m²/m). Default 1e-5.
    pub k_left: f64,
    /// Right wheel slip variance per metre travelled (m²/m). Default 1e-5.
    pub k_right: f64,
    /// Control and integration rate (Hz); `truth`, `encoders` and `odometry` come at this rate.
    /// Default 10.
    pub rate_hz: f64,
    /// Top speed (m/s). Default 0.5.
    pub max_speed: f64,
    /// Top turn rate (rad/s). Default 1.0.
    pub max_turn_rate: f64,
    /// Pure-pursuit look-ahead distance (m). Default 0.5.
    pub lookahead: f64,
    /// A waypoint is reached within this distance (m). Default 0.1.
    pub goal_tolerance: f64,
}

/// The largest simulated rate (Hz): encoders and odometry of real robots come at 10–1000 Hz.
pub const MAX_RATE_HZ: f64 = 1000.0;
/// The largest slip variance per metre (m²/m): σ of 1 m per metre travelled, far beyond any
/// wheel; larger values overflow the tick counters.
pub const MAX_SLIP: f64 = 1.0;

impl Default for RobotSimParams {
    fn default() -> Self {
        RobotSimParams {
            wheel_diameter: 0.1,
            encoder_resolution: 512.0,
            gear_ratio: 30.0,
            wheelbase: 0.4,
            encoder_bits: None,
            diameter_error_left: 0.0005,
            diameter_error_right: -0.0005,
            wheelbase_error: 0.001,
            k_left: 1e-5,
            k_right: 1e-5,
            rate_hz: 10.0,
            max_speed: 0.5,
            max_turn_rate: 1.0,
            lookahead: 0.5,
            goal_tolerance: 0.1,
        }
    }
}

impl RobotSimParams {
    /// The defaults without systematic error (true diameters and wheelbase are nominal) and
    /// with slip variance `k` m²/m on both wheels: the only noise is per-wheel Gaussian with
    /// variance `k |ΔU|` per step, plus quantization, which stays within half a tick
    /// (10 µm) of the cumulative travel. A filter with `odometry_noise = {k, k}` is consistent.
    ///
    /// The heading noise per step is `σ_Δθ = √(k (|ΔU_L| + |ΔU_R|)) / b`: at full speed
    /// (5 cm steps at 10 Hz) and b = 0.4 m, k = 1e-4 gives 0.45° per step and k = 1e-5 gives
    /// 0.14°. Over 200 steps at 0.45° the linearized covariance is already a few percent too
    /// small (ANEES 4–8% high on a straight-then-turn route), at 0.14° it is consistent.
    pub fn model_matched(k: f64) -> Self {
        RobotSimParams {
            diameter_error_left: 0.0,
            diameter_error_right: 0.0,
            wheelbase_error: 0.0,
            k_left: k,
            k_right: k,
            ..RobotSimParams::default()
        }
    }

    /// The defaults, or with `systematic == false` the [`model_matched`](Self::model_matched)
    /// robot of the default slip; `slip` (m²/m) then replaces both wheels' slip variance, and
    /// `rate_hz` and `encoder_bits` set the rate and counter width. The result is checked with
    /// [`validate`](Self::validate).
    pub fn configured(systematic: bool, slip: Option<f64>, rate_hz: f64, encoder_bits: Option<u32>) -> Result<Self> {
        let mut robot = if systematic { Self::default() } else { Self::model_matched(Self::default().k_left) };
        if let Some(k) = slip {
            (robot.k_left, robot.k_right) = (k, k);
        }
        (robot.rate_hz, robot.encoder_bits) = (rate_hz, encoder_bits);
        robot.validate()?;
        Ok(robot)
    }

    /// The same parameters without any noise or systematic error (quantization remains).
    pub fn noiseless() -> Self {
        RobotSimParams::model_matched(0.0)
    }

    /// Checks every parameter: positive wheel diameter, resolution, gear ratio, wheelbase, rate
    /// (at most [`MAX_RATE_HZ`]), speeds, look-ahead and tolerance; true diameters and wheelbase
    /// positive; slip variances in `0..=`[`MAX_SLIP`]; `encoder_bits` in 1..=62 and wide enough
    /// that a wheel moves less than a quarter of a wrap per step at top speed (else the counts
    /// alias).
    pub fn validate(&self) -> Result<()> {
        ensure_positive(self.wheel_diameter, "wheel_diameter")?;
        ensure_positive(self.encoder_resolution, "encoder_resolution")?;
        ensure_positive(self.gear_ratio, "gear_ratio")?;
        ensure_positive(self.wheelbase, "wheelbase")?;
        ensure_positive(self.rate_hz, "rate_hz")?;
        ensure_positive(self.max_speed, "max_speed")?;
        ensure_positive(self.max_turn_rate, "max_turn_rate")?;
        ensure_positive(self.lookahead, "lookahead")?;
        ensure_positive(self.goal_tolerance, "goal_tolerance")?;
        ensure_positive(1.0 + self.diameter_error_left, "1 + diameter_error_left")?;
        ensure_positive(1.0 + self.diameter_error_right, "1 + diameter_error_right")?;
        ensure_positive(self.wheelbase + self.wheelbase_error, "true wheelbase (wheelbase + wheelbase_error)")?;
        if self.rate_hz > MAX_RATE_HZ {
            return Err(Error::invalid(format!("rate_hz is {}, expected at most {MAX_RATE_HZ} Hz", self.rate_hz)));
        }
        for (k, name) in [(self.k_left, "k_left"), (self.k_right, "k_right")] {
            if !(ensure_finite(k, name)? >= 0.0 && k <= MAX_SLIP) {
                return Err(Error::invalid(format!(
                    "{name} is {k}, expected a variance per metre in 0..={MAX_SLIP} m²/m (σ of 1 m per metre travelled)"
                )));
            }
        }
        if let Some(b) = self.encoder_bits {
            if !(1..=62).contains(&b) {
                return Err(Error::invalid(format!("encoder_bits is {b}, expected 1 to 62")));
            }
            // A wrapped counter is unwrapped by the shortest way round, which is right only while
            // a wheel moves less than half a wrap per step; keep a factor 2 for slip.
            let wheel_speed = self.max_speed + self.max_turn_rate * self.wheelbase / 2.0;
            let ticks_per_step = wheel_speed / self.rate_hz / self.meters_per_tick();
            let half_wrap = 2f64.powi(b as i32 - 1);
            if half_wrap <= 2.0 * ticks_per_step {
                let needed = (4.0 * ticks_per_step).log2().ceil() as u32;
                return Err(Error::invalid(format!(
                    "encoder_bits {b} wraps every {} ticks, but a wheel moves up to {ticks_per_step:.0} ticks per step at \
                     {} Hz: the counts would alias; use at least {needed} bits",
                    2f64.powi(b as i32),
                    self.rate_hz
                )));
            }
        }
        Ok(())
    }

    /// Nominal metres of wheel travel per tick, `c_m = π D_n / (n C_e)`.
    pub fn meters_per_tick(&self) -> f64 {
        std::f64::consts::PI * self.wheel_diameter / (self.gear_ratio * self.encoder_resolution)
    }

    /// The drive model of the nominal parameters, `c_m` on both wheels and `b_n`: what the
    /// robot's own odometry assumes.
    pub fn nominal_drive(&self) -> DifferentialDrive {
        let c_m = self.meters_per_tick();
        DifferentialDrive { meters_per_tick_left: c_m, meters_per_tick_right: c_m, wheelbase: self.wheelbase }
    }

    /// The drive model of the true geometry, `c_m (1 + e_L)`, `c_m (1 + e_R)` and `b_n + e_b`:
    /// the model that a perfect calibration would find (slip aside). Its
    /// `E_d = D_R / D_L = (1 + e_R) / (1 + e_L)` and `E_b = (b_n + e_b) / b_n`.
    pub fn true_drive(&self) -> DifferentialDrive {
        let c_m = self.meters_per_tick();
        DifferentialDrive {
            meters_per_tick_left: c_m * (1.0 + self.diameter_error_left),
            meters_per_tick_right: c_m * (1.0 + self.diameter_error_right),
            wheelbase: self.wheelbase + self.wheelbase_error,
        }
    }

    /// The `robot` record: nominal parameters and the slip model.
    pub fn robot_params(&self) -> RobotParams {
        RobotParams {
            wheel_diameter: self.wheel_diameter,
            encoder_resolution: self.encoder_resolution,
            gear_ratio: self.gear_ratio,
            wheelbase: self.wheelbase,
            odometry_noise: Some(OdometryNoise { k_left: self.k_left, k_right: self.k_right }),
            encoder_bits: self.encoder_bits,
        }
    }
}

/// The exact arc of length `ds` turning by `dtheta`, in the frame at its start (the odometry
/// module's exact-arc increment).
pub(crate) fn arc(ds: f64, dtheta: f64) -> Pose2 {
    increment_from_motion(ds, dtheta, PoseUpdateForm::Arc)
}

/// The wheel encoders of the simulated robot: exact cumulative counts and the wrapped value.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Encoders {
    /// Cumulative wheel turning in ticks, before rounding (left, right).
    exact: [f64; 2],
    /// Rounded cumulative counts at the last reading, not wrapped.
    pub ticks: [i64; 2],
}

impl Encoders {
    pub(crate) fn new() -> Self {
        Encoders { exact: [0.0; 2], ticks: [0; 2] }
    }

    /// Advances by one step of true wheel travel `[ΔU_L, ΔU_R]` (m), drawing slip from `rng`,
    /// and returns the tick increments.
    pub(crate) fn advance<R: Rng + ?Sized>(&mut self, p: &RobotSimParams, travel: [f64; 2], rng: &mut R) -> [i64; 2] {
        let c_m = p.meters_per_tick();
        let spec = [(p.k_left, p.diameter_error_left), (p.k_right, p.diameter_error_right)];
        let mut inc = [0; 2];
        for i in 0..2 {
            let (k, e) = spec[i];
            let z: f64 = rng.sample(StandardNormal);
            let turned = travel[i] + (k * travel[i].abs()).sqrt() * z;
            self.exact[i] += turned / (c_m * (1.0 + e));
            let t = self.exact[i].round() as i64;
            inc[i] = t - self.ticks[i];
            self.ticks[i] = t;
        }
        inc
    }

    /// The counter values as written in the log: wrapped to `[0, 2^bits)` when counters wrap.
    pub(crate) fn reading(&self, bits: Option<u32>) -> [i64; 2] {
        match bits {
            Some(b) => self.ticks.map(|t| t.rem_euclid(1i64 << b)),
            None => self.ticks,
        }
    }
}

/// The robot's own odometry from tick increments: the exact arc of the nominal model, and its
/// covariance from the per-wheel variances `k |ΔU|` through the same arc's Jacobian
/// `∂(Δx, Δy, Δθ)/∂(ΔU_L, ΔU_R)`, so that the logged covariance belongs to the logged mean.
pub(crate) fn odometry_increment(p: &RobotSimParams, ticks: [i64; 2]) -> (Pose2, Matrix3<f64>) {
    let c_m = p.meters_per_tick();
    let (dl, dr) = (ticks[0] as f64 * c_m, ticks[1] as f64 * c_m);
    let (du, dth) = (0.5 * (dl + dr), (dr - dl) / p.wheelbase);
    let (increment, j_u) = increment_with_jacobian_wrt_motion(du, dth, PoseUpdateForm::Arc);
    let u_wheels = motion_jacobian_wrt_wheels(p.wheelbase);
    let j = j_u * u_wheels;
    let q = Matrix2::new(p.k_left * dl.abs(), 0.0, 0.0, p.k_right * dr.abs());
    let cov = j * q * j.transpose();
    (increment, 0.5 * (cov + cov.transpose()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn a_configured_robot_takes_each_override_and_is_checked() {
        let plain = RobotSimParams::configured(true, None, 10.0, None).unwrap();
        assert_eq!(plain, RobotSimParams::default());
        let matched = RobotSimParams::configured(false, Some(1e-4), 20.0, Some(16)).unwrap();
        let want = RobotSimParams { rate_hz: 20.0, encoder_bits: Some(16), ..RobotSimParams::model_matched(1e-4) };
        assert_eq!(matched, want);
        assert_eq!(
            RobotSimParams::configured(false, None, 10.0, None).unwrap().k_right,
            RobotSimParams::default().k_left
        );
        assert!(RobotSimParams::configured(true, Some(-1.0), 10.0, None).is_err());
        assert!(RobotSimParams::configured(true, None, 0.0, None).is_err());
    }

    #[test]
    fn default_parameters_are_valid_and_bad_ones_are_errors() {
        assert!(RobotSimParams::default().validate().is_ok());
        let bad = [
            RobotSimParams { wheelbase: 0.0, ..Default::default() },
            RobotSimParams { wheelbase: -0.4, ..Default::default() },
            RobotSimParams { wheel_diameter: 0.0, ..Default::default() },
            RobotSimParams { wheel_diameter: -0.1, ..Default::default() },
            RobotSimParams { wheel_diameter: f64::NAN, ..Default::default() },
            RobotSimParams { k_left: -1e-4, ..Default::default() },
            RobotSimParams { encoder_bits: Some(0), ..Default::default() },
            RobotSimParams { diameter_error_left: -1.0, ..Default::default() },
            RobotSimParams { rate_hz: 0.0, ..Default::default() },
            // Settings whose logs cannot be read back: overflowing slip, aliasing counters, a
            // rate beyond any odometry.
            RobotSimParams { k_left: 1e300, ..Default::default() },
            RobotSimParams { k_right: 1.5, ..Default::default() },
            RobotSimParams { encoder_bits: Some(1), ..Default::default() },
            RobotSimParams { encoder_bits: Some(8), ..Default::default() },
            RobotSimParams { encoder_bits: Some(13), ..Default::default() },
            RobotSimParams { rate_hz: 1e9, ..Default::default() },
        ];
        for p in bad {
            assert!(p.validate().is_err(), "{p:?}");
        }
        // 3421 ticks per step at 0.7 m/s and 10 Hz: 14 bits (half a wrap 8192) are enough, and a
        // faster rate makes fewer bits enough.
        let e = RobotSimParams { encoder_bits: Some(8), ..Default::default() }.validate().unwrap_err().to_string();
        assert!(e.contains("alias") && e.contains("at least 14 bits"), "{e}");
        assert!(RobotSimParams { encoder_bits: Some(14), ..Default::default() }.validate().is_ok());
        assert!(RobotSimParams { encoder_bits: Some(12), rate_hz: 100.0, ..Default::default() }.validate().is_ok());
        assert!(RobotSimParams { k_left: 1.0, k_right: 0.0, ..Default::default() }.validate().is_ok());
    }

    #[test]
    fn meters_per_tick_follow_the_course_formula() {
        // c_m = π · 0.1 / (30 · 512) = 2.0453e-5 m.
        assert!((RobotSimParams::default().meters_per_tick() - 2.045_307_717_180_855e-5).abs() < 1e-18);
    }

    #[test]
    fn noiseless_encoders_count_the_exact_travel_up_to_half_a_tick() {
        let p = RobotSimParams::noiseless();
        let mut e = Encoders::new();
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let mut total = [0.0; 2];
        for i in 0..500 {
            let travel = [0.01 + 1e-5 * i as f64, -0.003];
            e.advance(&p, travel, &mut rng);
            total = [total[0] + travel[0], total[1] + travel[1]];
            for (ticks, travelled) in e.ticks.iter().zip(total) {
                let err = *ticks as f64 * p.meters_per_tick() - travelled;
                assert!(err.abs() <= 0.5 * p.meters_per_tick() + 1e-12, "step {i}: {err}");
            }
        }
    }

    #[test]
    fn a_bigger_wheel_counts_fewer_ticks() {
        let p = RobotSimParams { diameter_error_left: 0.01, diameter_error_right: 0.0, ..RobotSimParams::noiseless() };
        let mut e = Encoders::new();
        e.advance(&p, [1.0, 1.0], &mut ChaCha8Rng::seed_from_u64(1));
        let (l, r) = (e.ticks[0] as f64 * p.meters_per_tick(), e.ticks[1] as f64 * p.meters_per_tick());
        // 1 m on a wheel 1% too big reads 1/1.01 m.
        assert!((l - 1.0 / 1.01).abs() < p.meters_per_tick());
        assert!((r - 1.0).abs() < p.meters_per_tick());
    }

    #[test]
    fn sixteen_bit_counters_wrap_both_ways() {
        let e = Encoders { exact: [0.0; 2], ticks: [65_536 + 5, -3] };
        assert_eq!(e.reading(Some(16)), [5, 65_533]);
        assert_eq!(e.reading(None), [65_541, -3]);
    }

    #[test]
    fn slip_has_variance_k_per_metre() {
        // 4000 steps of 0.1 m with k = 1e-4: each wheel's error has variance 1e-5 per step.
        // The sample variance of 4000 draws lies within ±10% of the truth with probability
        // > 99.9% (its relative standard deviation is √(2/4000) = 2.2%).
        let p = RobotSimParams { wheel_diameter: 1.0, ..RobotSimParams::model_matched(1e-4) };
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let mut e = Encoders::new();
        let mut sum2 = 0.0;
        let n = 4000;
        for _ in 0..n {
            let inc = e.advance(&p, [0.1, 0.1], &mut rng);
            let d = inc[0] as f64 * p.meters_per_tick() - 0.1;
            sum2 += d * d;
        }
        let var = sum2 / n as f64;
        assert!((var / 1e-5 - 1.0).abs() < 0.1, "variance {var}");
    }

    #[test]
    fn odometry_of_equal_ticks_is_straight_and_its_variance_is_the_mean_wheel_variance() {
        let p = RobotSimParams::default();
        let n = 10_000;
        let (d, cov) = odometry_increment(&p, [n, n]);
        let u = n as f64 * p.meters_per_tick();
        assert!((d.x - u).abs() < 1e-15 && d.y.abs() < 1e-15 && d.theta.abs() < 1e-15);
        // σx² = (k u + k u)/4, σθ² = 2 k u / b².
        assert!((cov[(0, 0)] - 0.5 * 1e-5 * u).abs() < 1e-15);
        assert!((cov[(2, 2)] - 2.0 * 1e-5 * u / 0.16).abs() < 1e-15);
    }

    #[test]
    fn the_arc_of_a_quarter_circle_ends_at_radius_r() {
        let r = 2.0;
        let a = arc(r * std::f64::consts::FRAC_PI_2, std::f64::consts::FRAC_PI_2);
        assert!((a.x - r).abs() < 1e-12 && (a.y - r).abs() < 1e-12);
        let tiny = arc(1.0, 1e-12);
        assert!((tiny.x - 1.0).abs() < 1e-12 && (tiny.y - 5e-13).abs() < 1e-18);
    }
}
