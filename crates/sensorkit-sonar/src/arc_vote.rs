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
//! The directions come from a per-beam table of `(cos θ_k, sin θ_k)` ([`ArcTable`]), rotated
//! by the sensor's heading once per return. A return's samples become flat cell indices in one
//! branch-free loop (it vectorizes), consecutive repeats are dropped, and the rest are added
//! with one scatter ([`HoughAccumulator::add_flat`]).

use sensorkit_core::geometry::Pose2;
use sensorkit_robust::{HoughAccumulator, VotingRule};

pub use super::arc_table::ArcTable;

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

/// An invalid cell: a sample outside the grid (it still breaks a run of repeats, and
/// [`HoughAccumulator::add_flat`] skips it).
const OUTSIDE: usize = usize::MAX;

/// The flat cell `i0 · bins1 + i1`, or [`OUTSIDE`]; `inside` comes from the float offsets, so
/// a NaN or out-of-range sample never reaches the integer conversion's saturation.
#[inline(always)]
fn flat_cell(inside: bool, i0: u32, i1: u32, bins1: usize) -> usize {
    // Wrapping: an outside sample's saturated indices must not overflow; it is discarded.
    let flat = (i0 as usize).wrapping_mul(bins1).wrapping_add(i1 as usize);
    if inside {
        flat
    } else {
        OUTSIDE
    }
}

/// Votes the flat cells of one chunk: consecutive repeats count once (branch-free: the
/// write always happens, the cursor moves only on a new cell), then one scatter,
/// [`HoughAccumulator::add_flat`].
#[inline(always)]
fn add_chunk(acc: &mut HoughAccumulator, cells: &[usize], last: &mut usize, weight: f64) {
    let mut buf = [OUTSIDE; CHUNK];
    let mut n = 0;
    for (&c, slot) in cells.iter().zip(0..CHUNK) {
        buf[n.min(slot)] = c;
        n += usize::from(c != *last);
        *last = c;
    }
    acc.add_flat(&buf[..n], weight);
}

/// The bins of an axis as a float bound for the cell offsets (an axis past `i32::MAX` cells
/// keeps its first `i32::MAX`; such a grid would not fit in memory anyway).
fn bins_bound(bins: usize) -> f64 {
    bins.min(i32::MAX as usize) as f64
}

impl VotingRule<ArcReturn> for PointArcVote {
    fn vote(&self, ret: &ArcReturn, acc: &mut HoughAccumulator) {
        vote_point_arc(acc, ret, self.arc_step, 1.0);
    }

    fn vote_all(&self, rets: &[ArcReturn], acc: &mut HoughAccumulator) {
        let mut table = ArcTable::new(rets.first().map_or(0.0, |r| r.beam_width), self.arc_step);
        for ret in rets {
            vote_point_arc_with(acc, ret, &mut table, 1.0);
        }
    }
}

impl VotingRule<ArcReturn> for LineArcVote {
    fn vote(&self, ret: &ArcReturn, acc: &mut HoughAccumulator) {
        vote_line_arc(acc, ret, self.arc_step, 1.0);
    }

    fn vote_all(&self, rets: &[ArcReturn], acc: &mut HoughAccumulator) {
        let mut table = ArcTable::new(rets.first().map_or(0.0, |r| r.beam_width), self.arc_step);
        for ret in rets {
            vote_line_arc_with(acc, ret, &mut table, 1.0);
        }
    }
}

/// Adds `weight` to every (x, y) cell of the arc of `ret` (once per cell); a weight of −1
/// takes back exactly the votes of a weight of 1. Builds the arc table on every call:
/// [`vote_point_arc_with`] reuses one.
pub fn vote_point_arc(acc: &mut HoughAccumulator, ret: &ArcReturn, arc_step: f64, weight: f64) {
    vote_point_arc_with(acc, ret, &mut ArcTable::new(ret.beam_width, arc_step), weight);
}

/// [`vote_point_arc`] with a reusable arc table (rebuilt only when the beam width or the
/// step differ from the table's).
///
/// In cells, the sample k lands at `(x_k, y_k) = o + r' (cos(h + θ_k), sin(h + θ_k))`, with
/// `o = (s − min) / width` and `r' = r / width` per axis.
pub fn vote_point_arc_with(acc: &mut HoughAccumulator, ret: &ArcReturn, table: &mut ArcTable, weight: f64) {
    table.refit(ret.beam_width, table.key.1);
    let [ax, ay] = acc.axes;
    let (inv_x, inv_y) = (1.0 / ax.width(), 1.0 / ay.width());
    let s = ret.frame_from_sonar;
    let (ox, oy) = ((s.x - ax.min) * inv_x, (s.y - ay.min) * inv_y);
    let (rx, ry) = (ret.range * inv_x, ret.range * inv_y);
    let (sh, ch) = s.theta.sin_cos();
    // x_k = ox + rx (ch c_k − sh s_k), y_k = oy + ry (sh c_k + ch s_k).
    let (xc, xs, yc, ys) = (rx * ch, -(rx * sh), ry * sh, ry * ch);
    let (bx, by) = (bins_bound(ax.bins), bins_bound(ay.bins));
    let b1 = ay.bins;
    let mut cells = [OUTSIDE; CHUNK];
    let mut last = OUTSIDE;
    for (cos, sin) in table.cos.chunks(CHUNK).zip(table.sin.chunks(CHUNK)) {
        for ((cell, &c), &s) in cells.iter_mut().zip(cos).zip(sin) {
            let x = ox + xc * c + xs * s;
            let y = oy + yc * c + ys * s;
            let inside = (x >= 0.0) & (x < bx) & (y >= 0.0) & (y < by);
            *cell = flat_cell(inside, x as i32 as u32, y as i32 as u32, b1);
        }
        add_chunk(acc, &cells[..cos.len()], &mut last, weight);
    }
}

/// Adds `weight` to every (ρ, α) cell of the lines tangent to the arc of `ret` (once per
/// cell). Builds the arc table on every call: [`vote_line_arc_with`] reuses one.
pub fn vote_line_arc(acc: &mut HoughAccumulator, ret: &ArcReturn, arc_step: f64, weight: f64) {
    vote_line_arc_with(acc, ret, &mut ArcTable::new(ret.beam_width, arc_step), weight);
}

/// [`vote_line_arc`] with a reusable arc table.
///
/// The tangent at sample k has normal `g_k = h + θ_k` and, in ρ cells,
/// `ρ_k = (s · u_k + r) / width = A cos θ_k + B sin θ_k + r'` with
/// `A = (s_x cos h + s_y sin h) / width`, `B = (s_y cos h − s_x sin h) / width`; its α cell
/// offset is `a_0 + k δ / width_α`, half a turn on when ρ_k < 0 (the line (−ρ, g + π)).
pub fn vote_line_arc_with(acc: &mut HoughAccumulator, ret: &ArcReturn, table: &mut ArcTable, weight: f64) {
    table.refit(ret.beam_width, table.key.1);
    let samples = table.sampling;
    let [arho, aalpha] = acc.axes;
    let inv_rho = 1.0 / arho.width();
    let nb = aalpha.bins.min(i32::MAX as usize);
    let nbf = nb as f64;
    let inv_a = 1.0 / aalpha.width();
    let s = ret.frame_from_sonar;
    let g0 = s.theta + samples.first;
    // α offset in cells from the axis start, in [0, nb); a flipped line is half a turn on.
    let a0 = ((g0 - aalpha.min) * inv_a).rem_euclid(nbf);
    let a_step = samples.step * inv_a;
    let half_turn = 0.5 * nbf;
    // Offsets below 3 nb wrap with two subtractions; a beam wider than a turn takes the remainder.
    let narrow = a0 + (samples.count as f64) * a_step + half_turn < 3.0 * nbf && 3.0 * nbf <= i32::MAX as f64;
    let (sh, ch) = s.theta.sin_cos();
    let (ox, oy, r_c, min_c) = (s.x * inv_rho, s.y * inv_rho, ret.range * inv_rho, arho.min * inv_rho);
    let (a, b) = (ox * ch + oy * sh, oy * ch - ox * sh);
    let bins_rho = bins_bound(arho.bins);
    let nb32 = nb as u32;
    let mut cells = [OUTSIDE; CHUNK];
    let mut last = OUTSIDE;
    for ((cos, sin), ks) in table.cos.chunks(CHUNK).zip(table.sin.chunks(CHUNK)).zip(table.index.chunks(CHUNK)) {
        for (((cell, &c), &s), &k) in cells.iter_mut().zip(cos).zip(sin).zip(ks) {
            let rho = a * c + b * s + r_c;
            let alpha = a0 + k * a_step;
            // s·u + r < 0 (or NaN): the line is (−ρ, g + π).
            let flip = !(rho >= 0.0);
            let (rho, alpha) = if flip { (-rho, alpha + half_turn) } else { (rho, alpha) };
            let off = rho - min_c;
            let ia = if narrow {
                // 0 ≤ alpha < 3 nb ≤ i32::MAX: the i32 conversion is exact and vectorizes.
                let mut ia = alpha as i32 as u32;
                ia -= if ia >= nb32 { nb32 } else { 0 };
                ia -= if ia >= nb32 { nb32 } else { 0 };
                ia
            } else {
                (alpha as u32) % nb32
            };
            *cell = flat_cell((off >= 0.0) & (off < bins_rho), off as i32 as u32, ia, aalpha.bins);
        }
        add_chunk(acc, &cells[..cos.len()], &mut last, weight);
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
