//! Hough-transform line extraction on the points, on the generic accumulator
//! [`sensorkit_robust::HoughAccumulator`].
//!
//! The grid is (ρ, α) with ρ from 0 to the farthest point of the scan and α over the full turn
//! (so that ρ ≥ 0), at the resolutions of [`HoughLineParams`]. Each point votes along
//! `ρ = x cos α + y sin α` within a window of α around its local normal (the TLS normal of its
//! neighbours), which keeps the votes few without losing the point's line. Peaks are found by
//! non-maximum suppression that wraps around in α. Each peak, strongest first, takes the
//! unassigned points within the threshold of its line, refits the line, and splits its support
//! into runs of neighbouring beams; runs with `min_points` points are candidate segments.

use super::fit::Moments;
use super::prepare::{runs, Prepared};
use super::LineExtractionParams;
use sensorkit_robust::{HoughAccumulator, HoughAxis, HoughPeakParams};
use std::cell::RefCell;
use std::f64::consts::PI;

/// Hough line options.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HoughLineParams {
    /// ρ cell size (m). Default 0.01 m.
    pub rho_resolution: f64,
    /// α cell size (rad). Default 0.9°.
    pub alpha_resolution: f64,
    /// Half-width of the α window a point votes in, around its local normal (rad); points
    /// without a local normal vote over the full turn. Default 15°.
    pub vote_window: f64,
    /// Neighbours on each side for the local normal, at least. Default 3.
    pub normal_neighbours: usize,
    /// The neighbours of a local normal span at least this (m), up to 8 × `normal_neighbours`
    /// on each side. Default 0.15 m.
    pub normal_span: f64,
    /// Non-maximum suppression radius in cells, (ρ, α). Default (5, 3).
    pub suppression_radius: [usize; 2],
    /// At most this many peaks. Default 40.
    pub max_peaks: usize,
    /// A peak's line takes the points within this fraction of the shared threshold. Default
    /// 0.6 (3σ at the defaults, as for RANSAC).
    pub threshold_fraction: f64,
}

impl Default for HoughLineParams {
    fn default() -> Self {
        HoughLineParams {
            rho_resolution: 0.01,
            alpha_resolution: 0.9f64.to_radians(),
            vote_window: 15f64.to_radians(),
            normal_neighbours: 3,
            normal_span: 0.15,
            suppression_radius: [5, 3],
            max_peaks: 40,
            threshold_fraction: 0.6,
        }
    }
}

/// The direction α of the TLS normal of `m`, pointing away from the origin (ρ ≥ 0); `None` for
/// fewer than two points or an isotropic scatter. From the trigonometry-free normal of
/// [`Moments`], flipped to the side of the centroid, then one `atan2`.
fn normal_direction(m: &Moments) -> Option<f64> {
    let l = m.tls()?;
    let flip = if l.c * l.mx + l.s * l.my < 0.0 { -1.0 } else { 1.0 };
    Some((flip * l.s).atan2(flip * l.c))
}

/// The local normal direction of each point: the TLS normal of its neighbours in the same
/// cluster, at least `k` on each side and more until they span `span` metres (at most 8k), so
/// that dense scans do not give normals made of noise. Windows come from prefix sums.
fn local_normals(prep: &Prepared, k: usize, span: f64) -> Vec<Option<f64>> {
    let pts = &prep.points;
    let mut out = vec![None; pts.len()];
    let mut prefix = Vec::with_capacity(pts.len() + 1);
    for c in &prep.clusters {
        if c.len() < 3 {
            continue;
        }
        prefix.clear();
        let mut m = Moments::default();
        prefix.push(m);
        for p in &pts[c.clone()] {
            m.add(&p.point);
            prefix.push(m);
        }
        for i in c.clone() {
            let mut h = k.max(1);
            let (mut a, mut b) = (i.saturating_sub(h).max(c.start), (i + h + 1).min(c.end));
            while h < 8 * k.max(1) && (pts[b - 1].point - pts[a].point).norm() < span && (a > c.start || b < c.end) {
                h *= 2;
                (a, b) = (i.saturating_sub(h).max(c.start), (i + h + 1).min(c.end));
            }
            out[i] = normal_direction(&prefix[b - c.start].minus(&prefix[a - c.start]));
        }
    }
    out
}

/// Most cells of the (ρ, α) grid.
const MAX_CELLS: usize = 1 << 23;
/// Most α cells (a resolution of 0.0055°).
const MAX_ALPHA_BINS: usize = 1 << 16;

/// The candidate point sets of the Hough transform.
pub fn candidates(prep: &Prepared, params: &LineExtractionParams, h: &HoughLineParams) -> Vec<Vec<usize>> {
    let min_points = params.min_points.max(2);
    let pts = &prep.points;
    if pts.len() < min_points || !(h.rho_resolution > 0.0 && h.alpha_resolution > 0.0) {
        return Vec::new();
    }
    let rho_max = pts.iter().map(|p| p.point.coords.norm()).fold(0.0, f64::max);
    // The grid holds at most MAX_CELLS cells (64 MB of votes): α first, then as many ρ cells as
    // fit. Points beyond the last ρ cell (hundreds of metres at the defaults) do not vote. The
    // bin counts are clamped in f64, so that absurd ranges or resolutions cannot overflow them.
    let alpha_bins = (2.0 * PI / h.alpha_resolution).round().clamp(1.0, MAX_ALPHA_BINS as f64) as usize;
    let rho_cap = (MAX_CELLS / alpha_bins).min(1 << 20);
    let rho_bins = ((rho_max / h.rho_resolution).ceil() + 1.0).clamp(1.0, rho_cap as f64) as usize;
    let (Ok(rho_axis), Ok(alpha_axis)) =
        (HoughAxis::linear(0.0, rho_bins as f64 * h.rho_resolution, rho_bins), HoughAxis::angle(alpha_bins))
    else {
        return Vec::new();
    };
    // One workspace per thread, reused from scan to scan: `reset` clears only the cells the
    // last scan voted, instead of allocating and zeroing the whole grid for every scan.
    WORKSPACE.with(|cell| {
        let mut slot = cell.borrow_mut();
        let ws = slot.get_or_insert_with(|| Workspace {
            acc: HoughAccumulator::new(rho_axis, alpha_axis),
            cos: Vec::new(),
            sin: Vec::new(),
        });
        ws.reset(rho_axis, alpha_axis);
        vote_and_extract(prep, params, h, ws)
    })
}

/// The reusable state of [`candidates`]: the accumulator and the cos/sin of the α cell centres,
/// stored twice over (`cos[j + bins] = cos[j]`) so that a window of α cells that wraps around
/// the turn is one contiguous slice.
struct Workspace {
    acc: HoughAccumulator,
    cos: Vec<f64>,
    sin: Vec<f64>,
}

impl Workspace {
    /// Clears the votes and shapes the grid; recomputes the tables when the α axis changed.
    fn reset(&mut self, rho_axis: HoughAxis, alpha_axis: HoughAxis) {
        let same_alpha = self.acc.axes[1] == alpha_axis && self.cos.len() == 2 * alpha_axis.bins;
        self.acc.reset(rho_axis, alpha_axis);
        if !same_alpha {
            (self.cos, self.sin) = (0..2 * alpha_axis.bins)
                .map(|j| alpha_axis.center(j % alpha_axis.bins).sin_cos())
                .map(|(s, c)| (c, s))
                .unzip();
        }
    }
}

thread_local! {
    /// The workspace of [`candidates`] on this thread.
    static WORKSPACE: RefCell<Option<Workspace>> = const { RefCell::new(None) };
}

/// Votes every point into the workspace's accumulator (already shaped and cleared), then turns
/// the peaks into candidate point sets.
fn vote_and_extract(
    prep: &Prepared,
    params: &LineExtractionParams,
    h: &HoughLineParams,
    ws: &mut Workspace,
) -> Vec<Vec<usize>> {
    let min_points = params.min_points.max(2);
    let pts = &prep.points;
    let Workspace { acc, cos, sin } = ws;
    let [_, alpha_axis] = acc.axes;
    let alpha_bins = alpha_axis.bins;
    let normals = local_normals(prep, h.normal_neighbours, h.normal_span);
    let window = (h.vote_window / alpha_axis.width()).ceil() as isize;
    let full = (2 * window as usize + 1) >= alpha_bins;
    let mut rhos: Vec<f64> = Vec::with_capacity(alpha_bins);
    // ρ cells per metre: a product instead of a quotient per vote (they can differ only when ρ
    // lies within a rounding error of a cell edge, where either cell is right).
    let per_cell = 1.0 / h.rho_resolution;
    for (p, normal) in pts.iter().zip(&normals) {
        let (x, y) = (p.point.x, p.point.y);
        // The cell of the normal direction: `atan2` gives α in [−π, π], so no wrapping is
        // needed beyond folding α = π onto the first cell.
        let centre = normal.map(|a| (((a - alpha_axis.min) / alpha_axis.width()) as u32 as usize) % alpha_bins);
        // The α cells a point votes in: centre − window ..= centre + window, wrapped around
        // the turn (the tables hold two turns), or all of them without a local normal.
        let (first, count) = match centre {
            Some(centre) if !full => ((centre + alpha_bins - window as usize) % alpha_bins, 2 * window as usize + 1),
            _ => (0, alpha_bins),
        };
        // ρ of every cell first (a loop that vectorises), then the votes.
        rhos.clear();
        rhos.extend(cos[first..first + count].iter().zip(&sin[first..first + count]).map(|(c, s)| x * c + y * s));
        let cells = rhos.iter().enumerate().filter(|(_, &rho)| rho >= 0.0).map(|(t, &rho)| {
            let j = first + t;
            // ρ < 2²⁰ cells (the axis is capped there), so u32 holds every cell index.
            ((rho * per_cell) as u32 as usize, if j >= alpha_bins { j - alpha_bins } else { j })
        });
        acc.add_cells(cells, 1.0);
    }
    let peaks = acc.peaks(&HoughPeakParams {
        min_votes: min_points as f64,
        suppression_radius: h.suppression_radius,
        max_peaks: h.max_peaks,
    });
    let thr = h.threshold_fraction * prep.threshold;
    let (xs, ys): (Vec<f64>, Vec<f64>) = pts.iter().map(|p| (p.point.x, p.point.y)).unzip();
    // The points not yet assigned, in order; compacted whenever a peak takes some.
    let mut free: Vec<usize> = (0..pts.len()).collect();
    let mut taken = vec![false; pts.len()];
    let mut support = vec![0usize; pts.len()];
    let mut out = Vec::new();
    for peak in peaks {
        // The line as (cos α, sin α, ρ): the distance of a point is then `x c + y s − ρ`.
        let (s, c) = peak.value[1].sin_cos();
        let mut line = (c, s, peak.value[0]);
        let mut len = 0;
        for _ in 0..2 {
            let (c, s, rho) = line;
            // The free points within the threshold, gathered without branches.
            len = 0;
            for &i in &free {
                support[len] = i;
                len += usize::from((xs[i] * c + ys[i] * s - rho).abs() <= thr);
            }
            let mut m = Moments::default();
            support[..len].iter().for_each(|&i| m.add(&pts[i].point));
            match m.normal() {
                Some(normal) => line = normal,
                None => break,
            }
        }
        let mut took = false;
        for run in runs(prep, &support[..len], params.max_skipped) {
            if run.len() >= min_points {
                run.iter().for_each(|&i| taken[i] = true);
                took = true;
                out.push(run);
            }
        }
        if took {
            free.retain(|&i| !taken[i]);
        }
    }
    out
}
