//! The Hough engine: a dense 2D vote grid, pluggable voting rules, peaks with wrap-around.
//!
//! The accumulator is plain data: two [`HoughAxis`] and a row-major grid of votes that can be
//! read ([`HoughAccumulator::votes`]) and plotted. It also keeps the list of the cells that
//! were voted, so that finding peaks and clearing the grid cost in proportion to the votes,
//! not to the size of the grid; [`HoughAccumulator::reset`] makes one accumulator reusable
//! from scan to scan without allocating or zeroing the whole grid again.
//!
//! What votes where is the caller's [`VotingRule`]: a laser point votes along
//! `ρ = x cos α + y sin α`, a sonar return votes over the arc of its beam, an edge pixel votes
//! in a narrow band of α around its gradient.

use sensorkit_core::angle::{angle_diff, wrap_angle};
use sensorkit_core::error::{Error, Result};
use sensorkit_core::geometry::Point2;
use std::f64::consts::PI;

/// One axis of the parameter grid: `bins` cells of equal width over `[min, max)`.
///
/// A wrapping axis is an angle covering one full turn from `min` (for example −π to π):
/// values are wrapped with [`wrap_angle`] and neighbourhoods wrap around its ends.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HoughAxis {
    /// Lower edge of the first cell.
    pub min: f64,
    /// Upper edge of the last cell.
    pub max: f64,
    /// Number of cells (> 0).
    pub bins: usize,
    /// Whether the axis is an angle that wraps around (then `max − min = 2π`).
    pub wraps: bool,
}

impl HoughAxis {
    /// A linear axis with `bins` cells over `[min, max)`.
    ///
    /// Errors unless `min < max` are finite and `bins > 0`.
    pub fn linear(min: f64, max: f64, bins: usize) -> Result<Self> {
        if !(min.is_finite() && max.is_finite() && min < max && bins > 0) {
            return Err(Error::invalid(format!("Hough axis [{min}, {max}) with {bins} bins")));
        }
        Ok(HoughAxis { min, max, bins, wraps: false })
    }

    /// A wrapping angle axis over one full turn, `[−π, π)`, with `bins` cells.
    ///
    /// Errors when `bins` is 0.
    pub fn angle(bins: usize) -> Result<Self> {
        if bins == 0 {
            return Err(Error::invalid("Hough angle axis with 0 bins"));
        }
        Ok(HoughAxis { min: -PI, max: PI, bins, wraps: true })
    }

    /// The width of one cell.
    pub fn width(&self) -> f64 {
        (self.max - self.min) / self.bins as f64
    }

    /// The centre of cell `i`: `min + (i + ½) · width` (wrapped for an angle axis).
    pub fn center(&self, i: usize) -> f64 {
        let c = self.min + (i as f64 + 0.5) * self.width();
        if self.wraps {
            wrap_angle(c)
        } else {
            c
        }
    }

    /// The cell holding `value`, or `None` when it is outside a linear axis or not finite.
    pub fn bin(&self, value: f64) -> Option<usize> {
        if !value.is_finite() {
            return None;
        }
        if self.wraps {
            let offset = angle_diff(wrap_angle(value), self.min).rem_euclid(2.0 * PI);
            let i = (offset / self.width()).floor() as usize;
            return Some(i % self.bins);
        }
        if value < self.min || value >= self.max {
            return None;
        }
        Some((((value - self.min) / self.width()).floor() as usize).min(self.bins - 1))
    }

    /// Index `i + delta`, wrapped on a wrapping axis, `None` past the ends of a linear one.
    #[inline]
    fn offset(&self, i: usize, delta: isize) -> Option<usize> {
        let j = i as isize + delta;
        let n = self.bins as isize;
        if self.wraps {
            // One wrap is enough for offsets within a turn; a division only beyond.
            Some(if j < 0 && j >= -n {
                (j + n) as usize
            } else if j >= n && j < 2 * n {
                (j - n) as usize
            } else {
                j.rem_euclid(n) as usize
            })
        } else {
            (0..n).contains(&j).then_some(j as usize)
        }
    }
}

/// A dense vote grid over two parameter axes; `votes[i0 · bins1 + i1]`.
///
/// Besides the grid it lists the cells that went from zero to non-zero (the voted cells):
/// [`HoughAccumulator::peaks`] and [`HoughAccumulator::reset`] visit only those. Two
/// accumulators are equal when their axes and votes are.
#[derive(Debug, Clone)]
pub struct HoughAccumulator {
    /// The two axes, e.g. (ρ, α) for lines or (x, y) for points.
    pub axes: [HoughAxis; 2],
    votes: Vec<f64>,
    /// Flat indices of the cells voted since the last reset, in `voted[..n_voted]` (a cell may
    /// appear twice when its votes went back to zero and it was voted again). The slots past
    /// `n_voted` are scratch, so that recording a vote needs no branch.
    voted: Vec<usize>,
    n_voted: usize,
}

impl PartialEq for HoughAccumulator {
    fn eq(&self, other: &Self) -> bool {
        self.axes == other.axes && self.votes == other.votes
    }
}

/// Casts the votes of one item into an accumulator: the plug point of the Hough engine.
///
/// Any closure `Fn(&T, &mut HoughAccumulator)` is a voting rule.
pub trait VotingRule<T> {
    /// Adds the votes of `item`.
    fn vote(&self, item: &T, accumulator: &mut HoughAccumulator);

    /// Adds the votes of every item, in order: the same as [`VotingRule::vote`] on each. A rule
    /// whose items share work (a table of directions) overrides it to do that work once.
    fn vote_all(&self, items: &[T], accumulator: &mut HoughAccumulator) {
        for item in items {
            self.vote(item, accumulator);
        }
    }
}

impl<T, F: Fn(&T, &mut HoughAccumulator)> VotingRule<T> for F {
    fn vote(&self, item: &T, accumulator: &mut HoughAccumulator) {
        self(item, accumulator)
    }
}

/// The classic line vote on a (ρ, α) grid: a point `(x, y)` votes once per α cell, at
/// `ρ = x cos α + y sin α` (cells with ρ outside the ρ axis get nothing).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PointLineVote;

impl VotingRule<Point2> for PointLineVote {
    fn vote(&self, p: &Point2, acc: &mut HoughAccumulator) {
        acc.vote_curve(None, 1.0, |alpha| p.x * alpha.cos() + p.y * alpha.sin());
    }
}

/// Parameters of [`HoughAccumulator::peaks`].
#[derive(Debug, Clone, PartialEq)]
pub struct HoughPeakParams {
    /// A peak needs at least this many votes. Default 1.
    pub min_votes: f64,
    /// Non-maximum suppression window half-size, in cells, per axis. Default `[2, 2]`.
    pub suppression_radius: [usize; 2],
    /// At most this many peaks. Default 10.
    pub max_peaks: usize,
}

impl Default for HoughPeakParams {
    fn default() -> Self {
        HoughPeakParams { min_votes: 1.0, suppression_radius: [2, 2], max_peaks: 10 }
    }
}

/// A local maximum of the votes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HoughPeak {
    /// Cell indices along the two axes.
    pub index: [usize; 2],
    /// Parameter values at the cell centres.
    pub value: [f64; 2],
    /// Votes in the cell.
    pub votes: f64,
}

impl HoughAccumulator {
    /// An empty accumulator over `axis0 × axis1`.
    pub fn new(axis0: HoughAxis, axis1: HoughAxis) -> Self {
        HoughAccumulator {
            axes: [axis0, axis1],
            votes: vec![0.0; axis0.bins * axis1.bins],
            voted: Vec::new(),
            n_voted: 0,
        }
    }

    /// Clears every vote and gives the accumulator the axes `axis0 × axis1`, reusing its memory:
    /// only the voted cells are zeroed, so a reused accumulator costs in proportion to the
    /// votes of the last use, not to the grid size.
    ///
    /// ```
    /// use sensorkit::robust::{HoughAccumulator, HoughAxis};
    /// let mut acc = HoughAccumulator::new(HoughAxis::linear(0.0, 1.0, 10)?, HoughAxis::angle(36)?);
    /// acc.add(3, 4, 1.0);
    /// acc.reset(HoughAxis::linear(0.0, 2.0, 20)?, HoughAxis::angle(36)?);
    /// assert_eq!(acc.votes().len(), 20 * 36);
    /// assert!(acc.votes().iter().all(|&v| v == 0.0));
    /// # Ok::<(), sensorkit::Error>(())
    /// ```
    pub fn reset(&mut self, axis0: HoughAxis, axis1: HoughAxis) {
        for &k in &self.voted[..self.n_voted] {
            self.votes[k] = 0.0;
        }
        self.n_voted = 0;
        self.axes = [axis0, axis1];
        self.votes.resize(axis0.bins * axis1.bins, 0.0);
    }

    /// The votes, row-major: `votes()[i0 * axes[1].bins + i1]`.
    pub fn votes(&self) -> &[f64] {
        &self.votes
    }

    /// The votes in cell `(i0, i1)`.
    ///
    /// # Panics
    /// When an index is out of range.
    pub fn get(&self, i0: usize, i1: usize) -> f64 {
        assert!(i0 < self.axes[0].bins && i1 < self.axes[1].bins, "Hough cell ({i0}, {i1}) out of range");
        self.votes[i0 * self.axes[1].bins + i1]
    }

    /// Adds `weight` to cell `(i0, i1)`; out-of-range cells are ignored.
    #[inline]
    pub fn add(&mut self, i0: usize, i1: usize, weight: f64) {
        if i0 < self.axes[0].bins && i1 < self.axes[1].bins {
            let k = i0 * self.axes[1].bins + i1;
            let fresh = (self.votes[k] == 0.0) & (weight != 0.0);
            self.votes[k] += weight;
            if self.n_voted == self.voted.len() {
                self.grow_voted();
            }
            // Written always, kept only when the cell was fresh: no unpredictable branch.
            self.voted[self.n_voted] = k;
            self.n_voted += usize::from(fresh);
        }
    }

    /// Adds `weight` to every cell `(i0, i1)` of `cells` (out-of-range cells are ignored): the
    /// same as [`HoughAccumulator::add`] on each, in one loop that keeps its bookkeeping in
    /// registers; the fast way to cast many votes.
    pub fn add_cells(&mut self, cells: impl IntoIterator<Item = (usize, usize)>, weight: f64) {
        let [b0, b1] = [self.axes[0].bins, self.axes[1].bins];
        let nonzero = weight != 0.0;
        let mut n = self.n_voted;
        for (i0, i1) in cells {
            if i0 < b0 && i1 < b1 {
                let k = i0 * b1 + i1;
                let old = self.votes[k];
                self.votes[k] = old + weight;
                if n == self.voted.len() {
                    self.grow_voted();
                }
                self.voted[n] = k;
                n += usize::from((old == 0.0) & nonzero);
            }
        }
        self.n_voted = n;
    }

    /// Adds `weight` to the cells of the flat indices `cells` (`i0 · bins1 + i1`, row-major as
    /// [`HoughAccumulator::votes`]); indices past the grid are ignored. The same as
    /// [`HoughAccumulator::add`] on each, without the per-cell index arithmetic and with the
    /// voted-cell list grown once per call: the scatter of kernels that compute flat indices.
    pub fn add_flat(&mut self, cells: &[usize], weight: f64) {
        let need = self.n_voted + cells.len();
        if need > self.voted.len() {
            self.grow_voted_to(need);
        }
        let nonzero = weight != 0.0;
        let mut n = self.n_voted;
        // Both as local slices: their pointers and lengths stay in registers.
        let (votes, voted) = (&mut self.votes[..], &mut self.voted[..need]);
        for &k in cells {
            if let Some(v) = votes.get_mut(k) {
                let old = *v;
                *v = old + weight;
                // n < need: at most one slot per cell of `cells`.
                voted[n] = k;
                n += usize::from((old == 0.0) & nonzero);
            }
        }
        self.n_voted = n;
    }

    /// Doubles the slots of the voted-cell list.
    #[cold]
    fn grow_voted(&mut self) {
        self.voted.resize((2 * self.voted.len()).max(1024), 0);
    }

    /// Grows the voted-cell list to at least `slots` slots (doubling, so growth stays amortized).
    #[cold]
    fn grow_voted_to(&mut self, slots: usize) {
        self.voted.resize(slots.max(2 * self.voted.len()).max(1024), 0);
    }

    /// Adds `weight` to the cell holding parameters `(v0, v1)`; returns false when outside.
    pub fn add_at(&mut self, v0: f64, v1: f64, weight: f64) -> bool {
        match (self.axes[0].bin(v0), self.axes[1].bin(v1)) {
            (Some(i0), Some(i1)) => {
                self.add(i0, i1, weight);
                true
            }
            _ => false,
        }
    }

    /// Votes along a curve `v0 = f(v1)`: once per axis-1 cell whose centre lies within
    /// `window = (centre, half_width)` (all cells when `None`; distances wrap on an angle axis).
    pub fn vote_curve(&mut self, window: Option<(f64, f64)>, weight: f64, f: impl Fn(f64) -> f64) {
        let axis1 = self.axes[1];
        for i1 in 0..axis1.bins {
            let v1 = axis1.center(i1);
            if let Some((centre, half)) = window {
                let dist = if axis1.wraps { angle_diff(v1, centre).abs() } else { (v1 - centre).abs() };
                if !(dist <= half) {
                    continue;
                }
            }
            if let Some(i0) = self.axes[0].bin(f(v1)) {
                self.add(i0, i1, weight);
            }
        }
    }

    /// Casts the votes of every item with `rule`.
    pub fn vote_all<T>(&mut self, items: &[T], rule: &impl VotingRule<T>) {
        rule.vote_all(items, self);
    }

    /// The peaks: cells with at least `min_votes` that beat every other cell in their
    /// suppression window (the window wraps on an angle axis; ties go to the lower index),
    /// strongest first, at most `max_peaks`.
    ///
    /// Only the voted cells are visited (a cell never voted holds 0 and cannot be a peak).
    pub fn peaks(&self, params: &HoughPeakParams) -> Vec<HoughPeak> {
        let [a0, a1] = self.axes;
        let [r0, r1] = params.suppression_radius.map(|r| r as isize);
        // The voted cells with enough votes, gathered without branches (most have too few).
        let voted = &self.voted[..self.n_voted];
        let mut candidates = vec![0usize; voted.len()];
        let mut count = 0;
        for &flat in voted {
            let v = self.votes[flat];
            candidates[count] = flat;
            count += usize::from((v >= params.min_votes) & (v > 0.0));
        }
        // The window offsets, nearest rings first: most cells that are not peaks lose to a
        // close neighbour, and the order does not change the answer.
        let mut window: Vec<(isize, isize)> =
            (-r0..=r0).flat_map(|d0| (-r1..=r1).map(move |d1| (d0, d1))).filter(|&d| d != (0, 0)).collect();
        window.sort_by_key(|&(d0, d1)| (d0.abs().max(d1.abs()), d0.abs() + d1.abs()));
        let stride = a1.bins as isize;
        let deltas: Vec<isize> = window.iter().map(|&(d0, d1)| d0 * stride + d1).collect();
        let (n0, n1) = (a0.bins as isize, a1.bins as isize);
        let mut peaks = Vec::new();
        for &flat in &candidates[..count] {
            let v = self.votes[flat];
            let (i0, i1) = (flat / a1.bins, flat % a1.bins);
            let beats = |other: usize| {
                let w = self.votes[other];
                w > v || (w == v && other < flat)
            };
            let (s0, s1) = (i0 as isize, i1 as isize);
            let interior = s0 >= r0 && s0 + r0 < n0 && s1 >= r1 && s1 + r1 < n1;
            let beaten = if interior {
                // The whole window is inside the grid: plain offsets of the flat index.
                deltas.iter().any(|&d| beats((flat as isize + d) as usize))
            } else {
                window.iter().any(|&(d0, d1)| match (a0.offset(i0, d0), a1.offset(i1, d1)) {
                    (Some(j0), Some(j1)) => {
                        let other = j0 * a1.bins + j1;
                        other != flat && beats(other)
                    }
                    _ => false,
                })
            };
            if !beaten {
                peaks.push(HoughPeak { index: [i0, i1], value: [a0.center(i0), a1.center(i1)], votes: v });
            }
        }
        peaks.sort_by(|a, b| b.votes.total_cmp(&a.votes).then(a.index.cmp(&b.index)));
        // A cell listed twice (voted, back to zero, voted again) is the same peak.
        peaks.dedup_by_key(|p| p.index);
        peaks.truncate(params.max_peaks);
        peaks
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The peaks by the definition, over every cell of the grid.
    fn peaks_by_full_scan(acc: &HoughAccumulator, params: &HoughPeakParams) -> Vec<HoughPeak> {
        let [a0, a1] = acc.axes;
        let [r0, r1] = params.suppression_radius.map(|r| r as isize);
        let mut peaks = Vec::new();
        for i0 in 0..a0.bins {
            for i1 in 0..a1.bins {
                let (flat, v) = (i0 * a1.bins + i1, acc.get(i0, i1));
                if !(v >= params.min_votes && v > 0.0) {
                    continue;
                }
                let beaten = (-r0..=r0).any(|d0| {
                    (-r1..=r1).any(|d1| match (a0.offset(i0, d0), a1.offset(i1, d1)) {
                        (Some(j0), Some(j1)) => {
                            let (other, w) = (j0 * a1.bins + j1, acc.get(j0, j1));
                            other != flat && (w > v || (w == v && other < flat))
                        }
                        _ => false,
                    })
                });
                if !beaten {
                    peaks.push(HoughPeak { index: [i0, i1], value: [a0.center(i0), a1.center(i1)], votes: v });
                }
            }
        }
        peaks.sort_by(|a, b| b.votes.total_cmp(&a.votes).then(a.index.cmp(&b.index)));
        peaks.truncate(params.max_peaks);
        peaks
    }

    #[test]
    fn reused_accumulator_finds_the_peaks_of_a_full_scan_after_votes_are_removed() {
        // Three lines of points (one across the α = ±π seam), voted, partly unvoted to zero,
        // re-voted, then the accumulator is reset and reshaped for another set.
        let rho_axis = HoughAxis::linear(0.0, 4.0, 80).unwrap();
        let mut acc = HoughAccumulator::new(rho_axis, HoughAxis::angle(90).unwrap());
        let line = |rho: f64, alpha: f64, n: usize| -> Vec<Point2> {
            let (c, s) = (alpha.cos(), alpha.sin());
            (0..n)
                .map(|i| Point2::new(rho * c - s * (i as f64 * 0.07 - 1.0), rho * s + c * (i as f64 * 0.07 - 1.0)))
                .collect()
        };
        let mut pts = line(2.0, PI - 0.01, 25);
        pts.extend(line(1.0, 0.3, 18));
        pts.extend(line(3.0, -1.2, 30));
        let params = HoughPeakParams { min_votes: 5.0, suppression_radius: [3, 2], max_peaks: 10 };
        acc.vote_all(&pts, &PointLineVote);
        assert_eq!(acc.peaks(&params), peaks_by_full_scan(&acc, &params));
        // Remove the votes of the second line: its cells go back to zero, then vote it again.
        let unvote =
            |p: &Point2, a: &mut HoughAccumulator| a.vote_curve(None, -1.0, |al| p.x * al.cos() + p.y * al.sin());
        acc.vote_all(&pts[25..43], &unvote);
        let without = acc.peaks(&params);
        assert_eq!(without, peaks_by_full_scan(&acc, &params));
        acc.vote_all(&pts[25..43], &PointLineVote);
        let peaks = acc.peaks(&params);
        assert_eq!(peaks, peaks_by_full_scan(&acc, &params));
        assert!(peaks.len() > without.len() && peaks.len() >= 3, "{peaks:?}");
        // Reset and reshape: no trace of the old votes.
        acc.reset(HoughAxis::linear(0.0, 5.0, 100).unwrap(), HoughAxis::angle(120).unwrap());
        assert!(acc.votes().iter().all(|&v| v == 0.0) && acc.peaks(&params).is_empty());
        let cells: Vec<(usize, usize)> = (0..40).map(|k| (50 + k % 3, 7)).collect();
        acc.add_cells(cells.iter().copied(), 1.0);
        let peaks = acc.peaks(&params);
        assert_eq!(peaks, peaks_by_full_scan(&acc, &params));
        assert_eq!((peaks.len(), peaks[0].index, peaks[0].votes), (1, [50, 7], 14.0));
    }

    #[test]
    fn flat_votes_equal_cell_votes_and_skip_cells_past_the_grid() {
        let axes = (HoughAxis::linear(0.0, 1.0, 7).unwrap(), HoughAxis::angle(9).unwrap());
        let (mut flat, mut cells) = (HoughAccumulator::new(axes.0, axes.1), HoughAccumulator::new(axes.0, axes.1));
        // More cells than the voted list's first 1024 slots, repeats, and indices past the grid.
        let ks: Vec<usize> = (0..3000).map(|i| (i * 7919) % 70).collect();
        flat.add_flat(&ks, 1.0);
        for &k in &ks {
            cells.add(k / 9, k % 9, 1.0);
        }
        assert_eq!(flat, cells);
        assert_eq!(flat.votes().iter().sum::<f64>(), ks.iter().filter(|&&k| k < 63).count() as f64);
        let params = HoughPeakParams { min_votes: 1.0, suppression_radius: [1, 1], max_peaks: 100 };
        assert_eq!(flat.peaks(&params), peaks_by_full_scan(&flat, &params));
        // Taking the votes back empties the grid; the reset then clears every listed cell.
        flat.add_flat(&ks, -1.0);
        assert!(flat.votes().iter().all(|&v| v == 0.0) && flat.peaks(&params).is_empty());
        flat.add_flat(&[usize::MAX, 5], 2.0);
        flat.reset(axes.0, axes.1);
        assert!(flat.votes().iter().all(|&v| v == 0.0));
    }

    #[test]
    fn angle_axis_bins_wrap_at_plus_and_minus_pi() {
        let axis = HoughAxis::angle(36).unwrap();
        assert_eq!(axis.bin(-PI), Some(0));
        assert_eq!(axis.bin(PI), Some(0)); // π and −π are the same direction
        assert_eq!(axis.bin(PI - 1e-9), Some(35));
        assert_eq!(axis.bin(3.0 * PI + 0.01), Some(0));
        assert_eq!(axis.bin(f64::NAN), None);
        let lin = HoughAxis::linear(0.0, 5.0, 50).unwrap();
        assert_eq!((lin.bin(-0.01), lin.bin(5.0), lin.bin(4.999)), (None, None, Some(49)));
        assert!(HoughAxis::linear(1.0, 1.0, 3).is_err() && HoughAxis::angle(0).is_err());
    }

    #[test]
    fn peak_straddling_alpha_pi_is_found_once_across_the_seam() {
        // Votes on both sides of the seam: cell 35 (just below π) has 5, cell 0 (just above −π)
        // has 7. Without wrap-around both would be local maxima.
        let mut acc = HoughAccumulator::new(HoughAxis::linear(0.0, 1.0, 4).unwrap(), HoughAxis::angle(36).unwrap());
        acc.add(2, 35, 5.0);
        acc.add(2, 0, 7.0);
        acc.add(1, 18, 3.0);
        let peaks = acc.peaks(&HoughPeakParams::default());
        assert_eq!(peaks.len(), 2, "{peaks:?}");
        assert_eq!((peaks[0].index, peaks[0].votes), ([2, 0], 7.0));
        assert_eq!(peaks[1].index, [1, 18]);
        assert!((peaks[0].value[1] - (-PI + PI / 36.0)).abs() < 1e-12);
    }

    #[test]
    fn points_on_a_line_near_alpha_pi_vote_one_peak() {
        // The line x = −2 (ρ = 2, α = π); points along it.
        let rho_axis = HoughAxis::linear(0.0, 4.0, 80).unwrap();
        let mut acc = HoughAccumulator::new(rho_axis, HoughAxis::angle(180).unwrap());
        let pts: Vec<Point2> = (0..30).map(|i| Point2::new(-2.0, -1.5 + 0.1 * i as f64)).collect();
        acc.vote_all(&pts, &PointLineVote);
        let peaks = acc.peaks(&HoughPeakParams { min_votes: 10.0, ..Default::default() });
        assert_eq!(peaks.len(), 1, "{peaks:?}");
        assert!((peaks[0].value[0] - 2.0).abs() <= rho_axis.width());
        assert!(angle_diff(peaks[0].value[1], PI).abs() <= 2.0 * PI / 180.0);
        // A closure is a voting rule too: weight 2, only within ±10° of α = 0.
        let mut acc2 = HoughAccumulator::new(rho_axis, HoughAxis::angle(180).unwrap());
        let rule = |p: &Point2, a: &mut HoughAccumulator| {
            a.vote_curve(Some((0.0, 0.18)), 2.0, |al| p.x * al.cos() + p.y * al.sin())
        };
        acc2.vote_all(&[Point2::new(1.0, 0.0)], &rule);
        assert_eq!(acc2.votes().iter().filter(|&&v| v > 0.0).count(), 10);
        assert_eq!(acc2.votes().iter().sum::<f64>(), 20.0);
    }
}
