//! Ray-cast simulation of a 2D laser scanner in a world of wall segments.
//!
//! The simulator of the `sim` module owns the world and the robot; this module turns the beams
//! into readings: the exact range to the nearest wall (cast by [`sensorkit_core::geometry`]'s one ray
//! caster), then range noise, quantization, missed returns and
//! spurious short returns, all drawn from a seeded generator.

use super::presets::LaserPreset;
use nalgebra::Vector2;
use rand::Rng;
use rand_distr::{Distribution, Normal};
use sensorkit_core::geometry::{ray_cast_segments, Point2, Pose2, Segment2};
use sensorkit_core::scan::LaserScan;

/// The exact ranges of every beam of `preset` from `world_from_laser`, with the wall each beam
/// hits (`None` for no return, range +∞), by [`ray_cast_segments`] (the ray-casting rule of
/// [`sensorkit_core::geometry::NearestHit`], which `sim::World::raycast` follows too).
pub fn ideal_ranges(walls: &[Segment2], preset: &LaserPreset, world_from_laser: &Pose2) -> Vec<(f64, Option<usize>)> {
    ideal_ranges_with(preset, world_from_laser, |origin, direction, max_range| {
        ray_cast_segments(walls.iter().copied(), origin, direction, max_range)
    })
}

/// The exact ranges of every beam, with any ray caster `cast(origin, unit direction, max_range)
/// -> Option<(range, target index)>` (e.g. `sim::World::raycast`).
pub fn ideal_ranges_with(
    preset: &LaserPreset,
    world_from_laser: &Pose2,
    cast: impl Fn(&Point2, &Vector2<f64>, f64) -> Option<(f64, usize)>,
) -> Vec<(f64, Option<usize>)> {
    let origin = Point2::new(world_from_laser.x, world_from_laser.y);
    (0..preset.beams)
        .map(|i| {
            let phi = world_from_laser.theta + preset.angle_min + i as f64 * preset.angle_increment;
            match cast(&origin, &Vector2::new(phi.cos(), phi.sin()), preset.range_max) {
                Some((r, k)) => (r, Some(k)),
                None => (f64::INFINITY, None),
            }
        })
        .collect()
}

/// How simulated readings depart from the exact range.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LaserSimParams {
    /// Range noise σ (m); `None` takes the preset's. Default `None`.
    pub range_sigma: Option<f64>,
    /// Quantization step (m); `None` takes the preset's resolution. Default `None`.
    pub quantization: Option<f64>,
    /// Probability that a beam that hits a wall returns nothing (+∞). Default 0.
    pub miss_rate: f64,
    /// Probability of a spurious return, uniform between `range_min` and the true range
    /// (dust, a passing leg, a mixed pixel). Default 0.
    pub spurious_rate: f64,
}

impl Default for LaserSimParams {
    fn default() -> Self {
        LaserSimParams { range_sigma: None, quantization: None, miss_rate: 0.0, spurious_rate: 0.0 }
    }
}

/// A simulated scan and the wall each beam truly hit.
#[derive(Debug, Clone, PartialEq)]
pub struct SimulatedScan {
    /// The scan, as the sensor reports it.
    pub scan: LaserScan,
    /// For every beam, the wall index it hit in the noise-free world (before misses and spurious
    /// returns), or `None`.
    pub hit_wall: Vec<Option<usize>>,
    /// For every beam, true when its reading is a spurious return.
    pub spurious: Vec<bool>,
}

/// Simulates one scan of `preset` at `world_from_robot ⊕ robot_from_laser`.
///
/// ```text
/// r = quantize(r_true + N(0, σ²))                       with probability 1 − miss − spurious
/// r = +∞                                                 with probability miss
/// r ~ U(range_min, r_true)                               with probability spurious
/// ```
/// Readings below `range_min` after noise are kept (the sensor reports them; they are invalid).
pub fn simulate_scan(
    walls: &[Segment2],
    preset: &LaserPreset,
    world_from_robot: &Pose2,
    robot_from_laser: &Pose2,
    params: &LaserSimParams,
    rng: &mut impl Rng,
) -> SimulatedScan {
    let world_from_laser = world_from_robot.compose(robot_from_laser);
    corrupt(&ideal_ranges(walls, preset, &world_from_laser), preset, robot_from_laser, params, rng)
}

/// Turns exact ranges (from [`ideal_ranges`] or [`ideal_ranges_with`]) into a sensor's readings,
/// with the noise model of [`simulate_scan`].
pub fn corrupt(
    ideal: &[(f64, Option<usize>)],
    preset: &LaserPreset,
    robot_from_laser: &Pose2,
    params: &LaserSimParams,
    rng: &mut impl Rng,
) -> SimulatedScan {
    let sigma = params.range_sigma.unwrap_or(preset.range_sigma).max(0.0);
    let step = params.quantization.unwrap_or(preset.range_resolution);
    let noise = Normal::new(0.0, sigma).ok();
    let mut spurious = vec![false; ideal.len()];
    let ranges = ideal
        .iter()
        .enumerate()
        .map(|(i, &(r, _))| {
            if !r.is_finite() {
                return f64::INFINITY;
            }
            let u: f64 = rng.random();
            if u < params.miss_rate {
                return f64::INFINITY;
            }
            let mut m = if u < params.miss_rate + params.spurious_rate {
                spurious[i] = true;
                preset.range_min + rng.random::<f64>() * (r - preset.range_min).max(0.0)
            } else {
                r + noise.map_or(0.0, |n| n.sample(rng))
            };
            if step > 0.0 {
                m = (m / step).round() * step;
            }
            m
        })
        .collect();
    let mut scan = preset.scan(ranges, *robot_from_laser);
    scan.range_sigma = Some(sigma);
    SimulatedScan { scan, hit_wall: ideal.iter().map(|h| h.1).collect(), spurious }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::laser::presets::LmsStep;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    fn square_room() -> Vec<Segment2> {
        let c = [(-2.0, -2.0), (3.0, -2.0), (3.0, 2.0), (-2.0, 2.0)];
        (0..4)
            .map(|i| Segment2::new(Point2::new(c[i].0, c[i].1), Point2::new(c[(i + 1) % 4].0, c[(i + 1) % 4].1)))
            .collect()
    }

    #[test]
    fn noise_free_scan_is_exact_and_noisy_scan_has_the_requested_sigma() {
        let walls = square_room();
        let preset = LaserPreset::sick_lms200(LmsStep::HalfDegree);
        let exact = LaserSimParams { range_sigma: Some(0.0), quantization: Some(0.0), ..Default::default() };
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let s = simulate_scan(&walls, &preset, &Pose2::identity(), &Pose2::identity(), &exact, &mut rng);
        assert!((s.scan.ranges[180] - 3.0).abs() < 1e-12, "straight ahead");
        assert!((s.scan.ranges[0] - 2.0).abs() < 1e-12, "to the right");
        let seed = 11;
        println!("seed {seed}");
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let noisy = LaserSimParams { range_sigma: Some(0.01), quantization: Some(0.0), ..Default::default() };
        let mut sq = 0.0;
        let mut n = 0;
        for _ in 0..20 {
            let t = simulate_scan(&walls, &preset, &Pose2::identity(), &Pose2::identity(), &noisy, &mut rng);
            for (a, b) in t.scan.ranges.iter().zip(&s.scan.ranges) {
                sq += (a - b).powi(2);
                n += 1;
            }
        }
        // 7220 samples: the sample σ is within 5% of 1 cm with overwhelming probability (its
        // relative standard error is 1/√(2n) ≈ 0.8%).
        let sd = (sq / n as f64).sqrt();
        assert!((sd - 0.01).abs() < 5e-4, "sd {sd}");
    }

    #[test]
    fn misses_spurious_returns_and_quantization_follow_their_rates() {
        let walls = square_room();
        let preset = LaserPreset::sick_lms200(LmsStep::HalfDegree);
        let p = LaserSimParams { range_sigma: Some(0.0), quantization: Some(0.01), miss_rate: 0.1, spurious_rate: 0.2 };
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let (mut miss, mut spur, mut n) = (0, 0, 0);
        for _ in 0..20 {
            let s = simulate_scan(&walls, &preset, &Pose2::identity(), &Pose2::identity(), &p, &mut rng);
            n += s.scan.ranges.len();
            miss += s.scan.ranges.iter().filter(|r| r.is_infinite()).count();
            spur += s.spurious.iter().filter(|&&b| b).count();
            for r in s.scan.ranges.iter().filter(|r| r.is_finite()) {
                assert!(((r / 0.01).round() * 0.01 - r).abs() < 1e-12, "quantized to 1 cm");
            }
        }
        // Binomial counts of n = 7220: 6σ bands.
        let (fm, fs) = (miss as f64 / n as f64, spur as f64 / n as f64);
        assert!((fm - 0.1).abs() < 6.0 * (0.09 / n as f64).sqrt(), "{fm}");
        assert!((fs - 0.2).abs() < 6.0 * (0.16 / n as f64).sqrt(), "{fs}");
        // The same seed gives the same scan.
        let scan_with_seed_5 = || {
            simulate_scan(
                &walls,
                &preset,
                &Pose2::identity(),
                &Pose2::identity(),
                &p,
                &mut ChaCha8Rng::seed_from_u64(5),
            )
        };
        let (a, b) = (scan_with_seed_5(), scan_with_seed_5());
        assert_eq!(
            a.scan.ranges.iter().map(|r| r.to_bits()).collect::<Vec<_>>(),
            b.scan.ranges.iter().map(|r| r.to_bits()).collect::<Vec<_>>()
        );
    }
}
