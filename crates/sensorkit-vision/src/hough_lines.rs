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
//! OpenCV's few ms. Here an angle row of i32 counts (9 KB) stays in L1 while every edge pixel
//! votes into it, the ρ of all pixels for one angle is computed in a vectorised f32 loop, and
//! the counts are integers as in OpenCV. [`HoughLinesResult::to_accumulator`] hands the votes
//! to the generic accumulator for plotting and for its peak finder.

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
    /// Votes, `votes[n · numrho + r]` for angle cell n and ρ cell r.
    pub votes: Vec<u32>,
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
            for r in 0..self.numrho {
                let v = self.votes[n * self.numrho + r];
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

/// `round_half_even(v)` for |v| < 2²², exact and branch-free (adding 1.5·2²³ makes the f32
/// unit in the last place 1, so the hardware's round-to-nearest-even does the rounding).
#[inline(always)]
pub(crate) fn round_even(v: f32) -> i32 {
    const MAGIC: f32 = 12_582_912.0; // 1.5 · 2²³
    ((v + MAGIC).to_bits() as i32) - 0x4B40_0000
}

/// The (x, y) of the non-zero pixels, row by row, as f32.
pub(crate) fn edge_points(edges: ImageView<'_, u8>) -> (Vec<f32>, Vec<f32>) {
    let (mut xs, mut ys) = (Vec::new(), Vec::new());
    for y in 0..edges.height() {
        for (x, &v) in edges.row(y).iter().enumerate() {
            if v != 0 {
                xs.push(x as f32);
                ys.push(y as f32);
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
    // Votes with a frame of one cell on every side (angle rows −1 and numangle, ρ cells −1 and
    // numrho), as OpenCV keeps, so that the maximum test needs no bounds checks.
    let stride = numrho + 2;
    let mut acc = vec![0u32; (numangle + 2) * stride];
    let offset = ((numrho - 1) / 2) as i32 + 1;
    let mut rs = vec![0u32; xs.len()];
    let max_r = (numrho + 1) as i32; // framed index range is 1..=numrho, frame cells 0 and numrho + 1
                                     // Consecutive edge pixels often vote in the same cell; counting into four interleaved
                                     // sub-rows breaks that store-to-load chain. u16 sub-rows are exact below 2¹⁶ points.
    let small = xs.len() < usize::from(u16::MAX);
    let mut sub = vec![0u16; if small { 4 * stride } else { 0 }];
    for n in 0..numangle {
        let (c, s) = (cos[n], sin[n]);
        for ((r, &x), &y) in rs.iter_mut().zip(&xs).zip(&ys) {
            // Points far outside the image would fall off the grid: clamp into the frame cells,
            // which are never reported.
            *r = (round_even(x * c + y * s) + offset).clamp(0, max_r) as u32;
        }
        let row = &mut acc[(n + 1) * stride..(n + 2) * stride];
        if small {
            sub.iter_mut().for_each(|v| *v = 0);
            let (s0, rest) = sub.split_at_mut(stride);
            let (s1, rest) = rest.split_at_mut(stride);
            let (s2, s3) = rest.split_at_mut(stride);
            let chunks = rs.chunks_exact(4);
            for &r in chunks.remainder() {
                s0[r as usize] += 1;
            }
            for q in chunks {
                s0[q[0] as usize] += 1;
                s1[q[1] as usize] += 1;
                s2[q[2] as usize] += 1;
                s3[q[3] as usize] += 1;
            }
            for (i, o) in row.iter_mut().enumerate() {
                *o = u32::from(s0[i]) + u32::from(s1[i]) + u32::from(s2[i]) + u32::from(s3[i]);
            }
        } else {
            for &r in &rs {
                row[r as usize] += 1;
            }
        }
    }
    let mut found: Vec<(u32, usize)> = Vec::new();
    let threshold = u32::try_from(threshold).unwrap_or(u32::MAX);
    for n in 0..numangle {
        for r in 0..numrho {
            let base = (n + 1) * stride + r + 1;
            let v = acc[base];
            if v > threshold
                && v > acc[base - 1]
                && v >= acc[base + 1]
                && v > acc[base - stride]
                && v >= acc[base + stride]
            {
                found.push((v, base));
            }
        }
    }
    found.sort_unstable_by(|a, b| b.0.cmp(&a.0).then(a.1.cmp(&b.1)));
    found.truncate(max_lines);
    let half = (numrho as f32 - 1.0) * 0.5;
    let lines = found
        .into_iter()
        .map(|(v, base)| {
            let n = base / stride - 1;
            let r = base - (n + 1) * stride - 1;
            ImageLine {
                rho: f64::from((r as f32 - half) * rho as f32),
                theta: f64::from(min_theta as f32 + n as f32 * theta as f32),
                votes: v,
            }
        })
        .collect();
    let mut votes = Vec::with_capacity(numangle * numrho);
    for n in 0..numangle {
        votes.extend_from_slice(&acc[(n + 1) * stride + 1..(n + 1) * stride + 1 + numrho]);
    }
    Ok(HoughLinesResult { lines, votes, numangle, numrho, theta_min: min_theta, theta_step: theta, rho_step: rho })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{GrayImage, Image};
    use std::f64::consts::PI;

    #[test]
    fn round_even_rounds_half_to_even() {
        for (v, want) in [(0.5f32, 0), (1.5, 2), (2.5, 2), (-0.5, 0), (-1.5, -2), (3.2, 3), (-3.7, -4), (1000.49, 1000)]
        {
            assert_eq!(round_even(v), want, "{v}");
        }
    }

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
