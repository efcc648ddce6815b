//! The voting rules of a sonar return: every point of its arc (corners) or every line tangent
//! to its arc (walls), on the generic [`HoughAccumulator`].
//!
//! A return of range r from a sensor at s with heading h says: a reflector at
//!
//! ```text
//! p(θ) = s + r (cos g, sin g),   g = h + θ,   θ ∈ [−β/2, β/2]      (point model)
//! line with normal g at distance ρ(θ) = s·(cos g, sin g) + r        (line model: tangent at p(θ))
//! ```
//!
//! sampled at `n = round(β/δ) + 1` values of θ spread evenly from −β/2 to β/2. Each return
//! votes at most once per cell (consecutive samples in the same cell count once), so a cell's
//! votes count the returns whose arc passes through it, not how finely the arc was sampled:
//! a close return does not outvote a far one.
//!
//! The directions `g_k` are rotated by one step with a 2×2 rotation instead of calling sin and
//! cos per sample (the error after 100 steps is ~1e-14).

use sensorkit_core::geometry::Pose2;
use sensorkit_robust::{HoughAccumulator, VotingRule};

/// One echo to be voted: the sensor pose in the voting frame, the range and the beam width.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArcReturn {
    /// `frame_from_sonar`: the sensor's position and heading in the frame of the grid.
    pub frame_from_sonar: Pose2,
    /// Range (m), a valid echo.
    pub range: f64,
    /// Full beam width β (rad).
    pub beam_width: f64,
}

/// The arc samples of a beam: `count` angles from `first` in steps of `step` (rad).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArcSampling {
    /// Number of samples (≥ 1).
    pub count: usize,
    /// The first angle, −β/2.
    pub first: f64,
    /// The step between samples (0 when `count` is 1).
    pub step: f64,
}

/// Arc samples are voted in chunks of this many.
const CHUNK: usize = 64;

/// At most this many samples per arc, whatever the step (a 1e-9 step would hang the vote).
pub const MAX_ARC_SAMPLES: usize = 10_000;

/// The samples of a beam of width `beam_width` at about `arc_step`: `round(β/δ) + 1` of them,
/// evenly from −β/2 to β/2 (one sample at 0 for a zero or invalid width or step).
pub fn arc_sampling(beam_width: f64, arc_step: f64) -> ArcSampling {
    let n = (beam_width / arc_step).round();
    if !(n >= 1.0 && beam_width.is_finite()) {
        return ArcSampling { count: 1, first: 0.0, step: 0.0 };
    }
    let count = (n as usize).min(MAX_ARC_SAMPLES - 1) + 1;
    ArcSampling { count, first: -0.5 * beam_width, step: beam_width / (count - 1) as f64 }
}

/// The point model: a return votes for every point of its arc, on an (x, y) grid
/// (axis 0 is x, axis 1 is y, both linear).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointArcVote {
    /// Angular step δ between arc samples (rad).
    pub arc_step: f64,
}

/// The line model: a return votes for every line tangent to its arc, on a (ρ, α) grid
/// (axis 0 is ρ, linear; axis 1 is α, a wrapping angle axis).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LineArcVote {
    /// Angular step δ between arc samples (rad).
    pub arc_step: f64,
}

/// The cell index of `offset` (already in cells), or `usize::MAX` (outside) when negative or NaN.
#[inline(always)]
fn cell(offset: f64) -> usize {
    if offset >= 0.0 {
        offset as usize
    } else {
        usize::MAX
    }
}

impl VotingRule<ArcReturn> for PointArcVote {
    fn vote(&self, ret: &ArcReturn, acc: &mut HoughAccumulator) {
        vote_point_arc(acc, ret, self.arc_step, 1.0);
    }
}

impl VotingRule<ArcReturn> for LineArcVote {
    fn vote(&self, ret: &ArcReturn, acc: &mut HoughAccumulator) {
        vote_line_arc(acc, ret, self.arc_step, 1.0);
    }
}

/// Adds `weight` to every (x, y) cell of the arc of `ret` (once per cell); a weight of −1
/// takes back exactly the votes of a weight of 1.
pub fn vote_point_arc(acc: &mut HoughAccumulator, ret: &ArcReturn, arc_step: f64, weight: f64) {
    let samples = arc_sampling(ret.beam_width, arc_step);
    let [ax, ay] = acc.axes;
    let (inv_x, inv_y) = (1.0 / ax.width(), 1.0 / ay.width());
    let s = ret.frame_from_sonar;
    let r = ret.range;
    // Offsets in cells: (s + r u − min) / width = s' + r' u.
    let (ox, oy) = ((s.x - ax.min) * inv_x, (s.y - ay.min) * inv_y);
    let (rx, ry) = (r * inv_x, r * inv_y);
    let (mut sn, mut cs) = (s.theta + samples.first).sin_cos();
    let (sd, cd) = samples.step.sin_cos();
    // The cells of the arc into a buffer, consecutive repeats dropped without a branch
    // (the write always happens, the cursor moves only on a new cell).
    let mut buf = [(usize::MAX, usize::MAX); CHUNK + 1];
    let mut last = (usize::MAX, usize::MAX);
    let mut k = 0;
    while k < samples.count {
        let end = (k + CHUNK).min(samples.count);
        let mut n = 0;
        for _ in k..end {
            let c = (cell(ox + rx * cs), cell(oy + ry * sn));
            (cs, sn) = (cs * cd - sn * sd, sn * cd + cs * sd);
            buf[n] = c;
            n += usize::from(c != last);
            last = c;
        }
        acc.add_cells(buf[..n].iter().copied(), weight);
        k = end;
    }
}

/// Adds `weight` to every (ρ, α) cell of the lines tangent to the arc of `ret` (once per cell).
pub fn vote_line_arc(acc: &mut HoughAccumulator, ret: &ArcReturn, arc_step: f64, weight: f64) {
    let samples = arc_sampling(ret.beam_width, arc_step);
    let [arho, aalpha] = acc.axes;
    let inv_rho = 1.0 / arho.width();
    let nb = aalpha.bins;
    let nbf = nb as f64;
    let inv_a = 1.0 / aalpha.width();
    let s = ret.frame_from_sonar;
    let g0 = s.theta + samples.first;
    // α offset in cells from the axis start, in [0, nb); a flipped line (ρ < 0) is half a turn on.
    let a0 = ((g0 - aalpha.min) * inv_a).rem_euclid(nbf);
    let a_step = samples.step * inv_a;
    let half_turn = 0.5 * nbf;
    // ρ in cells: (s·u + r) / width, then offset by the axis start.
    let (ox, oy, r_c, min_c) = (s.x * inv_rho, s.y * inv_rho, ret.range * inv_rho, arho.min * inv_rho);
    let (mut sn, mut cs) = g0.sin_cos();
    let (sd, cd) = samples.step.sin_cos();
    let mut buf = [(usize::MAX, usize::MAX); CHUNK + 1];
    let mut last = (usize::MAX, usize::MAX);
    let mut k = 0;
    while k < samples.count {
        let end = (k + CHUNK).min(samples.count);
        let mut n = 0;
        for i in k..end {
            let rho = ox * cs + oy * sn + r_c;
            let a = a0 + i as f64 * a_step;
            // s·u + r < 0: the line is (−ρ, g + π).
            let (rho, a) = if rho >= 0.0 { (rho, a) } else { (-rho, a + half_turn) };
            let mut ia = a as usize;
            while ia >= nb {
                ia -= nb;
            }
            let c = (cell(rho - min_c), ia);
            (cs, sn) = (cs * cd - sn * sd, sn * cd + cs * sd);
            buf[n] = c;
            n += usize::from(c != last);
            last = c;
        }
        acc.add_cells(buf[..n].iter().copied(), weight);
        k = end;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use sensorkit_core::angle::angle_diff;
    use sensorkit_robust::HoughAxis;

    #[test]
    fn arc_sampling_spreads_round_beta_over_delta_plus_one_samples_over_the_beam() {
        let s = arc_sampling(30f64.to_radians(), 1f64.to_radians());
        assert_eq!(s.count, 31);
        assert!((s.first + 15f64.to_radians()).abs() < 1e-15);
        assert!((s.first + 30.0 * s.step - 15f64.to_radians()).abs() < 1e-15);
        assert_eq!(arc_sampling(0.0, 0.01).count, 1);
        assert_eq!(arc_sampling(0.4, f64::NAN).count, 1);
        assert_eq!(arc_sampling(0.4, 1e-12).count, MAX_ARC_SAMPLES);
    }

    /// The votes by the definition: each sample through `HoughAxis::bin`, once per cell per return.
    fn naive_point_votes(rets: &[ArcReturn], step: f64, acc: &mut HoughAccumulator) {
        for r in rets {
            let s = arc_sampling(r.beam_width, step);
            let mut cells = Vec::new();
            for k in 0..s.count {
                let g = r.frame_from_sonar.theta + s.first + k as f64 * s.step;
                let (x, y) = (r.frame_from_sonar.x + r.range * g.cos(), r.frame_from_sonar.y + r.range * g.sin());
                if let (Some(i), Some(j)) = (acc.axes[0].bin(x), acc.axes[1].bin(y)) {
                    if !cells.contains(&(i, j)) {
                        cells.push((i, j));
                    }
                }
            }
            for (i, j) in cells {
                acc.add(i, j, 1.0);
            }
        }
    }

    fn naive_line_votes(rets: &[ArcReturn], step: f64, acc: &mut HoughAccumulator) {
        for r in rets {
            let s = arc_sampling(r.beam_width, step);
            let mut cells = Vec::new();
            for k in 0..s.count {
                let g = r.frame_from_sonar.theta + s.first + k as f64 * s.step;
                let line = sensorkit_core::geometry::Line2::new(
                    r.frame_from_sonar.x * g.cos() + r.frame_from_sonar.y * g.sin() + r.range,
                    g,
                );
                if let (Some(i), Some(j)) = (acc.axes[0].bin(line.rho), acc.axes[1].bin(line.alpha)) {
                    if !cells.contains(&(i, j)) {
                        cells.push((i, j));
                    }
                }
            }
            for (i, j) in cells {
                acc.add(i, j, 1.0);
            }
        }
    }

    fn returns() -> Vec<ArcReturn> {
        // Sensors around a corner at (2.025, 1.025) (a cell centre of the test grids), some out of the grid, one behind the origin
        // (ρ < 0 for its tangent lines), one across α = ±π.
        let mut v = Vec::new();
        for k in 0..12 {
            let sx = -1.0 + 0.3 * k as f64;
            let (dx, dy) = (2.025 - sx, 1.025 - 0.2 * k as f64);
            v.push(ArcReturn {
                frame_from_sonar: Pose2::new(sx, 0.2 * k as f64 - 0.0, dy.atan2(dx) + 0.04 * (k as f64 - 6.0)),
                range: dx.hypot(dy),
                beam_width: 0.5,
            });
        }
        v.push(ArcReturn { frame_from_sonar: Pose2::new(0.5, 0.0, std::f64::consts::PI), range: 0.3, beam_width: 0.6 });
        v.push(ArcReturn { frame_from_sonar: Pose2::new(-3.0, 0.1, 3.1), range: 2.0, beam_width: 0.4 });
        v
    }

    #[test]
    fn point_votes_match_the_votes_by_the_definition_apart_from_bin_edges() {
        let step = 1f64.to_radians();
        let axes = (HoughAxis::linear(-2.0, 4.0, 120).unwrap(), HoughAxis::linear(-1.0, 3.0, 80).unwrap());
        let mut fast = HoughAccumulator::new(axes.0, axes.1);
        let mut slow = fast.clone();
        fast.vote_all(&returns(), &PointArcVote { arc_step: step });
        naive_point_votes(&returns(), step, &mut slow);
        let differ = fast.votes().iter().zip(slow.votes()).filter(|(a, b)| a != b).count();
        let total: f64 = slow.votes().iter().sum();
        // The rotation recurrence may move a sample lying within 1e-13 of a cell edge.
        assert!(differ <= 2, "{differ} cells differ of {total} votes");
        assert!(total > 100.0);
        // The corner collects one vote per return whose arc covers it (the arc samples are 1° apart,
        // up to 5 cm at 3 m: a sample may fall in the next cell).
        let peak = fast.peaks(&Default::default())[0];
        assert!((peak.value[0] - 2.025).abs() < 0.06 && (peak.value[1] - 1.025).abs() < 0.06, "{peak:?}");
        assert!(peak.votes >= 10.0, "{peak:?}");
    }

    #[test]
    fn line_votes_match_the_votes_by_the_definition_across_the_seam_and_for_negative_rho() {
        let step = 1f64.to_radians();
        let mut fast = HoughAccumulator::new(HoughAxis::linear(0.0, 6.0, 300).unwrap(), HoughAxis::angle(360).unwrap());
        let mut slow = fast.clone();
        fast.vote_all(&returns(), &LineArcVote { arc_step: step });
        naive_line_votes(&returns(), step, &mut slow);
        let differ = fast.votes().iter().zip(slow.votes()).filter(|(a, b)| a != b).count();
        assert!(differ <= 2, "{differ} cells differ");
        assert!(slow.votes().iter().sum::<f64>() > 300.0);
        // The flipped return: sensor at (0.5, 0) looking back at 0.3 m gives lines with
        // ρ = 0.5 cos g + 0.3 < 0 near g = π, i.e. ρ ≈ 0.2 at α ≈ 0.
        let a = fast.axes;
        let (i, j) = (a[0].bin(0.2).unwrap(), a[1].bin(0.0).unwrap());
        assert!((0..3).any(|d| fast.get(i - 1 + d, j) > 0.0 || fast.get(i - 1 + d, j - 1) > 0.0));
        assert!(angle_diff(a[1].center(j), 0.0).abs() < 0.02);
    }
}
