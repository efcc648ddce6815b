//! Hough lines on edge pixels, in OpenCV's `HoughLines` convention: `x cos θ + y sin θ = ρ`,
//! θ in [θ_min, θ_max) (default [0, π)), ρ in pixels and possibly negative.
//!
//! The vote is OpenCV's: `numangle` angle cells `θ_n = θ_min + n Δθ` (the angle accumulated in
//! f32 as OpenCV does), `numrho = round((2(w + h) + 1)/Δρ)` ρ cells, and an edge pixel (x, y)
//! votes in every angle row at `r = round_half_even(x cos θ_n/Δρ + y sin θ_n/Δρ) + (numrho − 1)/2`,
//! in f32. A line is a cell with more than `threshold` votes that beats its four neighbours
//! (strictly on the left/top, `≥` on the right/bottom); lines are sorted by votes, ties by cell.
//!
//! # Why a specialised kernel and not [`sensorkit_robust::HoughAccumulator`]
//! The generic accumulator stores f64 votes and calls a closure with `cos`/`sin` per cell: about
//! 10 ns a vote. A VGA edge map casts 2–10 million votes, so it would take 20–100 ms against
//! OpenCV's few ms. Here the votes are u32 counts as in OpenCV, cast eight angle rows at a time,
//! in AVX2 lanes where the CPU has them (the private `hough_vote` module), straight into the result's
//! grid, and the peak test skips 16 cells below the threshold at a time.
//! [`HoughLinesResult::to_accumulator`] hands the votes to the generic accumulator for plotting
//! and for its peak finder.

use super::hough_vote::{vote_points, VoteTables};
use super::image::ImageView;
use sensorkit_core::error::{Error, Result};
use sensorkit_robust::{HoughAccumulator, HoughAxis};

/// Parameters of [`hough_lines`] (OpenCV's `HoughLines(edges, rho, theta, threshold)`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HoughLinesParams {
    /// ρ resolution in pixels (> 0). Default 1.
    pub rho: f64,
    /// θ resolution in radians (> 0). Default π/180.
    pub theta: f64,
    /// A line needs more than this many votes (≥ 0). Default 100.
    pub threshold: usize,
    /// Smallest θ (radians). Default 0.
    pub min_theta: f64,
    /// Largest θ (radians, > `min_theta`, at most `min_theta + π`). Default π.
    pub max_theta: f64,
    /// At most this many lines, strongest first. Default `usize::MAX` (all).
    pub max_lines: usize,
}

impl Default for HoughLinesParams {
    fn default() -> Self {
        HoughLinesParams {
            rho: 1.0,
            theta: std::f64::consts::PI / 180.0,
            threshold: 100,
            min_theta: 0.0,
            max_theta: std::f64::consts::PI,
            max_lines: usize::MAX,
        }
    }
}

/// One line `x cos θ + y sin θ = ρ`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ImageLine {
    /// Signed distance from the origin (pixels), OpenCV's `rho` (computed in f32 like OpenCV).
    pub rho: f64,
    /// Angle of the normal (radians).
    pub theta: f64,
    /// Edge pixels that voted for the cell.
    pub votes: u32,
}

/// The output of [`hough_lines`]: the lines and the whole vote grid.
#[derive(Debug, Clone, PartialEq)]
pub struct HoughLinesResult {
    /// Lines, most votes first.
    pub lines: Vec<ImageLine>,
    /// Votes, `grid[n · (numrho + 2) + r + 1]` for angle cell n and ρ cell r: each row has a
    /// frame cell on either side (the votes of points beyond the ρ range), see [`Self::vote_row`].
    grid: Vec<u32>,
    /// Number of angle cells.
    pub numangle: usize,
    /// Number of ρ cells; cell r has `ρ = (r − (numrho − 1)/2) Δρ`.
    pub numrho: usize,
    /// The θ of angle cell 0 and the step.
    pub theta_min: f64,
    /// θ step (radians).
    pub theta_step: f64,
    /// ρ step (pixels).
    pub rho_step: f64,
}

impl HoughLinesResult {
    /// The votes of angle cell `n`, one per ρ cell.
    ///
    /// # Panics
    /// If `n ≥ numangle`.
    pub fn vote_row(&self, n: usize) -> &[u32] {
        let start = n * (self.numrho + 2) + 1;
        &self.grid[start..start + self.numrho]
    }

    /// The votes as a generic [`HoughAccumulator`] over (θ, ρ), for plots and its peak finder.
    /// Cell centres are the (θ, ρ) of the cells (the axes start half a cell below).
    pub fn to_accumulator(&self) -> Result<HoughAccumulator> {
        let half_rho = (self.numrho as f64 - 1.0) / 2.0;
        let theta_axis = HoughAxis::linear(
            self.theta_min - 0.5 * self.theta_step,
            self.theta_min + (self.numangle as f64 - 0.5) * self.theta_step,
            self.numangle,
        )?;
        let rho_axis = HoughAxis::linear(
            (-half_rho - 0.5) * self.rho_step,
            (self.numrho as f64 - half_rho - 0.5) * self.rho_step,
            self.numrho,
        )?;
        let mut acc = HoughAccumulator::new(theta_axis, rho_axis);
        for n in 0..self.numangle {
            for (r, &v) in self.vote_row(n).iter().enumerate() {
                if v > 0 {
                    acc.add(n, r, f64::from(v));
                }
            }
        }
        Ok(acc)
    }
}

/// The trigonometric table of OpenCV's Hough: `(cos θ_n / Δρ, sin θ_n / Δρ)` in f32, with θ_n
/// accumulated in f32 from `min_theta`.
pub(crate) fn trig_table(min_theta: f64, theta: f64, numangle: usize, irho: f64) -> (Vec<f32>, Vec<f32>) {
    let mut cos = Vec::with_capacity(numangle);
    let mut sin = Vec::with_capacity(numangle);
    let mut ang = min_theta as f32;
    for _ in 0..numangle {
        cos.push((f64::from(ang).cos() * irho) as f32);
        sin.push((f64::from(ang).sin() * irho) as f32);
        ang += theta as f32;
    }
    (cos, sin)
}

/// The (x, y) of the non-zero pixels, row by row, as f32.
pub(crate) fn edge_points(edges: ImageView<'_, u8>) -> (Vec<f32>, Vec<f32>) {
    let (mut xs, mut ys) = (Vec::new(), Vec::new());
    for y in 0..edges.height() {
        // Edges are sparse: 32 pixels at a time are tested for zero (a vectorised OR).
        for (k, chunk) in edges.row(y).chunks(32).enumerate() {
            if chunk.iter().fold(0, |a, &v| a | v) == 0 {
                continue;
            }
            for (i, &v) in chunk.iter().enumerate() {
                if v != 0 {
                    xs.push((32 * k + i) as f32);
                    ys.push(y as f32);
                }
            }
        }
    }
    (xs, ys)
}

/// Checks the common parameters and returns `numangle`.
pub(crate) fn check_resolution(rho: f64, theta: f64, min_theta: f64, max_theta: f64) -> Result<usize> {
    if !(rho.is_finite() && rho > 0.0 && theta.is_finite() && theta > 0.0) {
        return Err(Error::invalid(format!("Hough resolutions ρ = {rho}, θ = {theta} must be finite and > 0")));
    }
    if !(min_theta.is_finite() && max_theta.is_finite() && min_theta < max_theta)
        || max_theta - min_theta > std::f64::consts::PI + 1e-9
    {
        return Err(Error::invalid(format!("Hough θ range [{min_theta}, {max_theta}) must be non-empty and ≤ π")));
    }
    // OpenCV's computeNumangle: ⌊range/Δθ⌋ + 1, minus one when the last cell would repeat θ + π.
    let mut numangle = ((max_theta - min_theta) / theta).floor() as usize + 1;
    if numangle > 1 && (std::f64::consts::PI - (numangle - 1) as f64 * theta).abs() < theta / 2.0 {
        numangle -= 1;
    }
    if numangle > 100_000 {
        return Err(Error::invalid(format!("Hough θ step {theta} gives {numangle} angle cells (> 100000)")));
    }
    Ok(numangle)
}

/// The number of ρ cells for an image of `w × h`: OpenCV's `round((2(w + h) + 1)/Δρ)`.
pub(crate) fn num_rho(w: usize, h: usize, rho: f64) -> Result<usize> {
    let n = ((2.0 * (w + h) as f64 + 1.0) / rho).round();
    if !(n.is_finite() && n <= 50_000_000.0) {
        return Err(Error::invalid(format!("Hough ρ step {rho} gives too many ρ cells")));
    }
    Ok((n as usize).max(1))
}

/// The cells of a ρ-framed grid (`numangle` rows of `stride` cells, the first and last of a
/// row being frame cells) with more than `threshold` votes that beat their four neighbours,
/// strictly on the left and top, `≥` on the right and bottom (rows above the first and below
/// the last count as zero), as (votes, index), in index order.
fn local_maxima(acc: &[u32], numangle: usize, stride: usize, threshold: u32) -> Vec<(u32, usize)> {
    const LANES: usize = 16;
    let mut found = Vec::new();
    for n in 0..numangle {
        let row = &acc[n * stride..(n + 1) * stride];
        let up = n.checked_sub(1).map(|m| &acc[m * stride..(m + 1) * stride]);
        let down = acc.get((n + 1) * stride..(n + 2) * stride);
        let mut r = 1;
        while r + 1 < stride {
            // Most cells are below the threshold: skip 16 at a time (a vectorised maximum).
            let end = (r + LANES).min(stride - 1);
            if row[r..end].iter().fold(0, |m, &v| m.max(v)) <= threshold {
                r = end;
                continue;
            }
            for c in r..end {
                let v = row[c];
                if v > threshold
                    && v > row[c - 1]
                    && v >= row[c + 1]
                    && up.is_none_or(|u| v > u[c])
                    && down.is_none_or(|d| v >= d[c])
                {
                    found.push((v, n * stride + c));
                }
            }
            r = end;
        }
    }
    found
}

/// Standard Hough lines of a binary edge image (non-zero = edge), OpenCV's `HoughLines`.
///
/// An empty image or one without edges gives no lines; bad resolutions or θ range are
/// [`Error::InvalidInput`].
pub fn hough_lines(edges: ImageView<'_, u8>, params: &HoughLinesParams) -> Result<HoughLinesResult> {
    let (xs, ys) = edge_points(edges);
    hough_lines_points(&xs, &ys, edges.width(), edges.height(), params)
}

/// Standard Hough lines of a set of points (x, y) in the frame of a `w × h` image (the image
/// size fixes the ρ range, as in [`hough_lines`]). Points may be non-integer, e.g. undistorted
/// edge pixels; non-finite points and points outside ±2²⁰ are skipped.
pub fn hough_lines_points(
    xs: &[f32],
    ys: &[f32],
    w: usize,
    h: usize,
    params: &HoughLinesParams,
) -> Result<HoughLinesResult> {
    let HoughLinesParams { rho, theta, threshold, min_theta, max_theta, max_lines } = *params;
    let numangle = check_resolution(rho, theta, min_theta, max_theta)?;
    if xs.len() != ys.len() {
        return Err(Error::invalid("Hough points: x and y have different lengths"));
    }
    let numrho = num_rho(w, h, rho)?;
    let (cos, sin) = trig_table(min_theta, theta, numangle, 1.0 / rho);
    let (xs, ys): (Vec<f32>, Vec<f32>) =
        xs.iter().zip(ys).filter(|(x, y)| x.abs() < 1.0e6 && y.abs() < 1.0e6).map(|(&x, &y)| (x, y)).unzip();
    // Votes with a frame cell on either side of each angle row (ρ cells −1 and numrho), as
    // OpenCV keeps: points far outside the image would fall off the grid, so their ρ is clamped
    // into the frame cells, which are never reported.
    let stride = numrho + 2;
    let cells = numangle * stride;
    if i32::try_from(cells).is_err() {
        return Err(Error::invalid(format!("Hough grid of {numangle} × {numrho} cells is too large")));
    }
    let mut acc = vec![0u32; cells];
    let row_start: Vec<i32> = (0..numangle).map(|n| (n * stride) as i32).collect();
    let tables = VoteTables {
        cos: &cos,
        sin: &sin,
        row_start: &row_start,
        offset: ((numrho - 1) / 2) as i32 + 1,
        max_r: (numrho + 1) as i32,
    };
    vote_points(&xs, &ys, &tables, &mut acc);
    let threshold = u32::try_from(threshold).unwrap_or(u32::MAX);
    let mut found = local_maxima(&acc, numangle, stride, threshold);
    found.sort_unstable_by(|a, b| b.0.cmp(&a.0).then(a.1.cmp(&b.1)));
    found.truncate(max_lines);
    let half = (numrho as f32 - 1.0) * 0.5;
    let lines = found
        .into_iter()
        .map(|(v, base)| {
            let (n, r) = (base / stride, base % stride - 1);
            ImageLine {
                rho: f64::from((r as f32 - half) * rho as f32),
                theta: f64::from(min_theta as f32 + n as f32 * theta as f32),
                votes: v,
            }
        })
        .collect();
    Ok(HoughLinesResult { lines, grid: acc, numangle, numrho, theta_min: min_theta, theta_step: theta, rho_step: rho })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{GrayImage, Image};
    use std::f64::consts::PI;

    #[test]
    fn a_vertical_and_a_horizontal_line_are_found_with_their_votes() {
        let mut img = GrayImage::new(60, 40);
        for y in 0..40 {
            img.set(17, y, 255);
        }
        for x in 5..55 {
            img.set(x, 30, 255);
        }
        let r = hough_lines(img.view(), &HoughLinesParams { threshold: 30, ..Default::default() }).unwrap();
        assert_eq!(r.lines.len(), 2, "{:?}", r.lines);
        // The horizontal one has 50 pixels: θ = π/2, ρ = 30.
        assert_eq!(r.lines[0].votes, 50);
        assert!((r.lines[0].theta - PI / 2.0).abs() < 1e-6 && (r.lines[0].rho - 30.0).abs() < 1e-6);
        assert_eq!(r.lines[1].votes, 40);
        assert!(r.lines[1].theta.abs() < 1e-6 && (r.lines[1].rho - 17.0).abs() < 1e-6);
        assert_eq!(r.numangle, 180);
        assert_eq!(r.numrho, 2 * (60 + 40) + 1);
        let acc = r.to_accumulator().unwrap();
        // 89 pixels (the lines cross at (17, 30)), one vote per angle each.
        assert_eq!(acc.votes().iter().sum::<f64>(), (89 * 180) as f64);
        let peaks = acc.peaks(&sensorkit_robust::HoughPeakParams { min_votes: 45.0, ..Default::default() });
        assert_eq!(peaks.len(), 1);
        assert!((peaks[0].value[1] - 30.0).abs() < 1e-9);
    }

    #[test]
    fn empty_images_give_no_lines_and_bad_resolutions_are_errors() {
        let img = GrayImage::new(0, 0);
        assert!(hough_lines(img.view(), &HoughLinesParams::default()).unwrap().lines.is_empty());
        let img = GrayImage::filled(5, 5, 0);
        assert!(hough_lines(img.view(), &HoughLinesParams { threshold: 0, ..Default::default() })
            .unwrap()
            .lines
            .is_empty());
        for p in [
            HoughLinesParams { rho: 0.0, ..Default::default() },
            HoughLinesParams { theta: -1.0, ..Default::default() },
            HoughLinesParams { rho: f64::NAN, ..Default::default() },
            HoughLinesParams { min_theta: 1.0, max_theta: 0.5, ..Default::default() },
            HoughLinesParams { theta: 1e-9, ..Default::default() },
        ] {
            assert!(hough_lines(img.view(), &p).is_err(), "{p:?}");
        }
        let full: GrayImage = Image::filled(3, 3, 255);
        let r = hough_lines(full.view(), &HoughLinesParams { threshold: 1, ..Default::default() }).unwrap();
        assert!(!r.lines.is_empty());
    }
}
