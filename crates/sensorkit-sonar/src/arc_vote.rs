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
//! by the sensor's heading once per return (an inlined `sin_cos`, no libm call). A return's
//! samples become flat cell indices and consecutive repeats are dropped in the lanes of
//! `arc_lanes` (AVX2 when the CPU has it, plain loops otherwise, the same cells), and the cells
//! of many returns are added with one scatter ([`HoughAccumulator::add_flat`]).

use sensorkit_core::geometry::Pose2;
use sensorkit_robust::{HoughAccumulator, HoughAxis, VotingRule};

#[cfg(target_arch = "x86_64")]
use super::arc_lanes::Avx2;
use super::arc_lanes::{Lanes, LineArc, PointArc, Portable, CHUNK, LANES, OUTSIDE};
pub use super::arc_table::ArcTable;
use super::sin_cos::sin_cos;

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

/// The cells of many returns are collected in blocks of this many before one scatter.
const BLOCK: usize = 512;

/// The block of a single return: one chunk and a vector's scratch (a small block spares
/// clearing a large one on every call).
const SMALL_BLOCK: usize = CHUNK + 2 * LANES;

/// The cells of consecutive returns, once per run of repeats, waiting for one scatter.
struct CellBlock<const N: usize> {
    /// `cells[..n]`; the slots past `n` are scratch for the kernels' whole-vector writes.
    cells: [usize; N],
    n: usize,
}

impl<const N: usize> CellBlock<N> {
    fn new() -> Self {
        CellBlock { cells: [OUTSIDE; N], n: 0 }
    }

    /// Scatters first when `samples` more cells might not fit (with a vector's scratch).
    #[inline(always)]
    fn make_room(&mut self, acc: &mut HoughAccumulator, samples: usize, weight: f64) {
        if N - self.n < samples + LANES {
            self.flush(acc, weight);
        }
    }

    /// Adds `weight` to every collected cell ([`HoughAccumulator::add_flat`]) and empties the block.
    fn flush(&mut self, acc: &mut HoughAccumulator, weight: f64) {
        acc.add_flat(&self.cells[..self.n], weight);
        self.n = 0;
    }
}

/// The bins of an axis as a float bound for the cell offsets (an axis past `i32::MAX` cells
/// keeps its first `i32::MAX`; such a grid would not fit in memory anyway).
fn bins_bound(bins: usize) -> f64 {
    bins.min(i32::MAX as usize) as f64
}

/// Whether every flat index of a `bins0 × bins1` grid is below 2³¹.
fn small_grid(bins0: usize, bins1: usize) -> bool {
    bins0.checked_mul(bins1).is_some_and(|n| n <= i32::MAX as usize)
}

impl VotingRule<ArcReturn> for PointArcVote {
    fn vote(&self, ret: &ArcReturn, acc: &mut HoughAccumulator) {
        vote_point_arc(acc, ret, self.arc_step, 1.0);
    }

    fn vote_all(&self, rets: &[ArcReturn], acc: &mut HoughAccumulator) {
        let mut table = ArcTable::new(rets.first().map_or(0.0, |r| r.beam_width), self.arc_step);
        vote_arcs(acc, rets, &mut table, 1.0, Model::Point);
    }
}

impl VotingRule<ArcReturn> for LineArcVote {
    fn vote(&self, ret: &ArcReturn, acc: &mut HoughAccumulator) {
        vote_line_arc(acc, ret, self.arc_step, 1.0);
    }

    fn vote_all(&self, rets: &[ArcReturn], acc: &mut HoughAccumulator) {
        let mut table = ArcTable::new(rets.first().map_or(0.0, |r| r.beam_width), self.arc_step);
        vote_arcs(acc, rets, &mut table, 1.0, Model::Line);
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
    vote_arcs(acc, std::slice::from_ref(ret), table, weight, Model::Point);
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
    vote_arcs(acc, std::slice::from_ref(ret), table, weight, Model::Line);
}

/// Which cells a return votes for.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Model {
    Point,
    Line,
}

/// The grid's axes and their inverse cell widths, shared by every return of a vote.
#[derive(Debug, Clone, Copy)]
struct Grid {
    axes: [HoughAxis; 2],
    inv: [f64; 2],
}

impl Grid {
    fn new(axes: [HoughAxis; 2]) -> Self {
        Grid { axes, inv: [1.0 / axes[0].width(), 1.0 / axes[1].width()] }
    }
}

/// `v.rem_euclid(n)` for `n > 0`, bit for bit, without the `fmod` call when `−n < v < 2n`
/// (there `fmod(v, n)` is `v`, or `v − n` exactly, and `rem_euclid` adds `n` to a negative
/// remainder).
#[inline(always)]
fn rem_turn(v: f64, n: f64) -> f64 {
    if v >= 0.0 && v < n {
        v
    } else if v >= n && v < 2.0 * n {
        v - n
    } else if v < 0.0 && v > -n {
        v + n
    } else {
        v.rem_euclid(n)
    }
}

/// The point model's coefficients of `ret` on `grid` (doc of [`vote_point_arc_with`]).
#[inline(always)]
fn point_arc(grid: &Grid, ret: &ArcReturn) -> PointArc {
    let [ax, ay] = grid.axes;
    let [inv_x, inv_y] = grid.inv;
    let s = ret.frame_from_sonar;
    let (rx, ry) = (ret.range * inv_x, ret.range * inv_y);
    let (sh, ch) = sin_cos(s.theta);
    // x_k = ox + rx (ch c_k − sh s_k), y_k = oy + ry (sh c_k + ch s_k).
    PointArc {
        ox: (s.x - ax.min) * inv_x,
        oy: (s.y - ay.min) * inv_y,
        xc: rx * ch,
        xs: -(rx * sh),
        yc: ry * sh,
        ys: ry * ch,
        bx: bins_bound(ax.bins),
        by: bins_bound(ay.bins),
        bins1: ay.bins,
        small_grid: small_grid(ax.bins, ay.bins),
    }
}

/// The line model's coefficients of `ret` on `grid` (doc of [`vote_line_arc_with`]).
#[inline(always)]
fn line_arc(grid: &Grid, ret: &ArcReturn, samples: ArcSampling) -> LineArc {
    let [arho, aalpha] = grid.axes;
    let [inv_rho, inv_a] = grid.inv;
    let nb = aalpha.bins.min(i32::MAX as usize);
    let nbf = nb as f64;
    let s = ret.frame_from_sonar;
    // α offset in cells from the axis start, in [0, nb); a flipped line is half a turn on.
    let a0 = rem_turn((s.theta + samples.first - aalpha.min) * inv_a, nbf);
    let a_step = samples.step * inv_a;
    let half_turn = 0.5 * nbf;
    // Offsets below 3 nb wrap with two subtractions; a beam wider than a turn takes the remainder.
    let narrow = a0 + (samples.count as f64) * a_step + half_turn < 3.0 * nbf && 3.0 * nbf <= i32::MAX as f64;
    let (sh, ch) = sin_cos(s.theta);
    let (ox, oy) = (s.x * inv_rho, s.y * inv_rho);
    LineArc {
        a: ox * ch + oy * sh,
        b: oy * ch - ox * sh,
        r_c: ret.range * inv_rho,
        min_c: arho.min * inv_rho,
        a0,
        a_step,
        half_turn,
        bins_rho: bins_bound(arho.bins),
        nb: nb as u32,
        bins_alpha: aalpha.bins,
        // Negative steps (an invalid beam) stay with the plain loop's wrapping.
        narrow: narrow && a_step >= 0.0,
        small_grid: small_grid(arho.bins, aalpha.bins),
    }
}

/// Votes the arcs of `rets` with `weight`, on this CPU's fastest lanes.
fn vote_arcs(acc: &mut HoughAccumulator, rets: &[ArcReturn], table: &mut ArcTable, weight: f64, model: Model) {
    if rets.len() <= 1 {
        vote_arcs_blocked::<SMALL_BLOCK>(acc, rets, table, weight, model);
    } else {
        vote_arcs_blocked::<BLOCK>(acc, rets, table, weight, model);
    }
}

/// [`vote_arcs`] with blocks of `N` cells.
fn vote_arcs_blocked<const N: usize>(
    acc: &mut HoughAccumulator,
    rets: &[ArcReturn],
    table: &mut ArcTable,
    weight: f64,
    model: Model,
) {
    #[cfg(target_arch = "x86_64")]
    if let Some(lanes) = Avx2::detect() {
        return lanes.run(VoteJob::<_, N> { lanes, acc, rets, table, weight, model });
    }
    vote_arcs_in::<_, N>(Portable, acc, rets, table, weight, model)
}

/// [`vote_arcs_in`] as a job for [`Lanes::run`]: its `call` always inlines, so the whole vote
/// is compiled in the lanes' frame (a closure of this size would be called from it instead).
struct VoteJob<'a, L, const N: usize> {
    lanes: L,
    acc: &'a mut HoughAccumulator,
    rets: &'a [ArcReturn],
    table: &'a mut ArcTable,
    weight: f64,
    model: Model,
}

impl<L: Lanes, const N: usize> pulp::NullaryFnOnce for VoteJob<'_, L, N> {
    type Output = ();

    #[inline(always)]
    fn call(self) {
        vote_arcs_in::<_, N>(self.lanes, self.acc, self.rets, self.table, self.weight, self.model)
    }
}

/// Votes the arcs of `rets` with `weight` on `lanes`: per return the model's coefficients,
/// then per chunk of samples the cells ([`Lanes`]), consecutive repeats once, and one scatter
/// per block of cells.
#[inline(always)]
fn vote_arcs_in<L: Lanes, const N: usize>(
    lanes: L,
    acc: &mut HoughAccumulator,
    rets: &[ArcReturn],
    table: &mut ArcTable,
    weight: f64,
    model: Model,
) {
    let mut block = CellBlock::<N>::new();
    let grid = Grid::new(acc.axes);
    for ret in rets {
        table.refit(ret.beam_width, table.key.1);
        let count = table.sampling.count;
        let (point, line) = match model {
            Model::Point => (Some(point_arc(&grid, ret)), None),
            Model::Line => (None, Some(line_arc(&grid, ret, table.sampling))),
        };
        let mut last = OUTSIDE;
        for k0 in (0..count).step_by(CHUNK) {
            let len = CHUNK.min(count - k0);
            let lanes_end = k0 + len.div_ceil(LANES) * LANES;
            let (cos, sin) = (&table.cos[k0..lanes_end], &table.sin[k0..lanes_end]);
            block.make_room(acc, len, weight);
            let (out, n) = (&mut block.cells[..], block.n);
            block.n = if let Some(p) = &point {
                lanes.point_runs(p, cos, sin, len, &mut last, out, n)
            } else if let Some(l) = &line {
                lanes.line_runs(l, cos, sin, &table.index[k0..lanes_end], len, &mut last, out, n)
            } else {
                n
            };
        }
    }
    block.flush(acc, weight);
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

    #[test]
    fn rem_turn_is_rem_euclid_bit_for_bit() {
        let n = 360.0f64;
        let mut values = vec![0.0, -0.0, n, -n, 2.0 * n, -2.0 * n, 1e-300, -1e-300, 1e-20, -1e-20, f64::NAN];
        values.extend([f64::INFINITY, f64::NEG_INFINITY, 5e9, -5e9, n - 1e-13, -n + 1e-13, 2.0 * n - 1e-13]);
        values.extend((0..20_000).map(|i| -800.0 + 0.0771 * i as f64));
        for &v in &values {
            for n in [n, 7.0, 1.0] {
                assert_eq!(rem_turn(v, n).to_bits(), v.rem_euclid(n).to_bits(), "{v} mod {n}");
            }
        }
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

    /// Returns at random poses and ranges (seeded), with long arcs (past one chunk), invalid
    /// ranges, arcs partly or wholly off the grid and headings far outside (−π, π].
    fn random_returns(seed: u64, n: usize) -> Vec<ArcReturn> {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        let odd = [f64::NAN, f64::INFINITY, -0.5, 0.0, 1e-9, 40.0];
        (0..n)
            .map(|i| {
                let range = if i % 17 == 0 { odd[i / 17 % odd.len()] } else { rng.random_range(0.05..6.0) };
                let theta = if i % 23 == 0 { rng.random_range(-40.0..40.0) } else { rng.random_range(-3.2..3.2) };
                ArcReturn {
                    frame_from_sonar: Pose2::new(rng.random_range(-4.0..5.0), rng.random_range(-3.0..4.0), theta),
                    range,
                    beam_width: [0.5, 0.44, 2.2][i % 3],
                }
            })
            .collect()
    }

    #[test]
    fn avx2_and_portable_lanes_vote_the_same_cells() {
        #[cfg(target_arch = "x86_64")]
        {
            let Some(lanes) = Avx2::detect() else {
                println!("no AVX2 on this CPU: nothing to compare");
                return;
            };
            let step = 1f64.to_radians();
            let grids = [
                (HoughAxis::linear(-2.0, 4.0, 120).unwrap(), HoughAxis::linear(-1.0, 3.0, 80).unwrap(), Model::Point),
                (HoughAxis::linear(0.0, 6.0, 300).unwrap(), HoughAxis::angle(360).unwrap(), Model::Line),
                (HoughAxis::linear(0.5, 3.0, 100).unwrap(), HoughAxis::angle(7).unwrap(), Model::Line),
            ];
            for seed in 0..4 {
                let rets = random_returns(seed, 700);
                for &(a0, a1, model) in &grids {
                    let mut fast = HoughAccumulator::new(a0, a1);
                    let mut plain = fast.clone();
                    let mut table = ArcTable::new(0.5, step);
                    let acc = &mut fast;
                    lanes.run(VoteJob::<_, BLOCK> { lanes, acc, rets: &rets, table: &mut table, weight: 1.0, model });
                    vote_arcs_in::<_, BLOCK>(Portable, &mut plain, &rets, &mut table, 1.0, model);
                    let total: f64 = plain.votes().iter().sum();
                    assert!(total > 5000.0, "seed {seed}: {total} votes");
                    assert_eq!(fast, plain, "seed {seed}, {model:?}");
                    assert_eq!(fast.peaks(&Default::default()), plain.peaks(&Default::default()));
                    // Taking back every other return (through the small block) leaves the same grid in both.
                    let half: Vec<_> = rets.iter().copied().step_by(2).collect();
                    let (acc, rets) = (&mut fast, &half[..]);
                    lanes.run(VoteJob::<_, SMALL_BLOCK> { lanes, acc, rets, table: &mut table, weight: -1.0, model });
                    vote_arcs_in::<_, SMALL_BLOCK>(Portable, &mut plain, &half, &mut table, -1.0, model);
                    assert_eq!(fast, plain, "seed {seed}, {model:?}, after removal");
                }
            }
        }
    }
}
