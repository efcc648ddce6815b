//! The last stage shared by all extractors: fit, prune, merge at the seam, and diagnostics.
//!
//! The boundary exchange and the trimming work on running sums ([`Moments`]), updated point by
//! point; the TLS fit with its covariance ([`fit_line`]) runs once, on each final segment.

use super::fit::{fit_line, fit_line_from_moments, Moments};
use super::prepare::Prepared;
use super::{DropDiagnostics, LineExtraction, LineExtractionParams, LineSegment};
use sensorkit_core::geometry::Point2;
use sensorkit_core::scan::{ScanPoint, ScanPoints};

/// Turns a method's candidate point sets (positions in `prep.points`, in working order, disjoint)
/// into segments: TLS fit with covariance, endpoints projected onto the line, pruning of
/// segments shorter than `min_length` or with fewer than `min_points` points, and, in a closed
/// 360° loop, the merge of the last and first segments when one line fits both.
pub fn build(
    points: &ScanPoints,
    prep: &Prepared,
    mut candidates: Vec<Vec<usize>>,
    params: &LineExtractionParams,
) -> LineExtraction {
    let mut dropped = DropDiagnostics {
        invalid: points.counts.invalid,
        no_return: points.counts.no_return,
        too_close: points.counts.too_close,
        isolated: prep.isolated,
        ..Default::default()
    };
    let pts = &prep.points;
    let mut used = vec![false; pts.len()];
    let mut taken = 0;
    let mut moments = Vec::with_capacity(candidates.len());
    for c in &mut candidates {
        let mut m = Moments::default();
        c.retain(|&i| {
            let keep = i < used.len() && !std::mem::replace(&mut used[i], true);
            if keep {
                m.add(&pts[i].point);
            }
            keep
        });
        taken += c.len();
        moments.push(m);
    }
    dropped.unsupported = pts.len() - taken;
    if candidates.iter().any(|c| c.is_empty()) || !candidates.windows(2).all(|w| w[0][0] <= w[1][0]) {
        candidates.retain(|c| !c.is_empty());
        candidates.sort_by_key(|c| c[0]);
        moments = candidates.iter().map(|c| moments_of(pts, c)).collect();
    }
    if prep.closed_loop && candidates.len() >= 2 && merge_across_seam(prep, &mut candidates) {
        moments.pop();
        moments[0] = moments_of(pts, &candidates[0]);
    }
    refine_boundaries(prep, &mut candidates, &mut moments);
    let mut segments = Vec::with_capacity(candidates.len());
    for (mut c, m) in candidates.into_iter().zip(moments) {
        let mut trimmed = 0;
        match segment(prep, &mut c, m, params, &mut trimmed) {
            Some(s) => segments.push(s),
            None => dropped.pruned += c.len(),
        }
        dropped.unsupported += trimmed;
    }
    LineExtraction { segments, dropped }
}

/// The running sums of the points `c` of `pts`.
fn moments_of(pts: &[ScanPoint], c: &[usize]) -> Moments {
    let mut m = Moments::default();
    c.iter().for_each(|&i| m.add(&pts[i].point));
    m
}

/// Moves the points at the boundary of two touching candidates (consecutive positions) to the
/// line they are nearer to: at a corner, the point of the next wall that a method took in is
/// handed over. `moments` holds the running sums of every candidate and follows the exchange.
fn refine_boundaries(prep: &Prepared, candidates: &mut [Vec<usize>], moments: &mut [Moments]) {
    let pts = &prep.points;
    let dist = |l: &(f64, f64, f64), i: usize| (l.0 * pts[i].point.x + l.1 * pts[i].point.y - l.2).abs();
    let n = pts.len();
    let exchange = |a: &mut Vec<usize>, ma: &mut Moments, b: &mut Vec<usize>, mb: &mut Moments| {
        let (Some(&ea), Some(&sb)) = (a.last(), b.first()) else { return };
        if (ea + 1) % n.max(1) != sb || a.len() < 3 || b.len() < 3 {
            return;
        }
        let (Some(la), Some(lb)) = (ma.normal(), mb.normal()) else { return };
        let mut moved = 0;
        while a.len() - moved > 2 && dist(&lb, a[a.len() - 1 - moved]) < dist(&la, a[a.len() - 1 - moved]) {
            moved += 1;
        }
        if moved > 0 {
            let tail = a.split_off(a.len() - moved);
            tail.iter().for_each(|&i| {
                ma.remove(&pts[i].point);
                mb.add(&pts[i].point);
            });
            b.splice(0..0, tail);
            return; // points moved from a to b: none can move back
        }
        let mut taken = 0;
        while b.len() - taken > 2 && dist(&la, b[taken]) < dist(&lb, b[taken]) {
            taken += 1;
        }
        if taken > 0 {
            b.drain(..taken).for_each(|i| {
                mb.remove(&pts[i].point);
                ma.add(&pts[i].point);
                a.push(i);
            });
        }
    };
    for k in 1..candidates.len() {
        let (left, right) = candidates.split_at_mut(k);
        let (ml, mr) = moments.split_at_mut(k);
        exchange(&mut left[k - 1], &mut ml[k - 1], &mut right[0], &mut mr[0]);
    }
    // In a closed 360° loop the last segment also touches the first.
    if prep.closed_loop && candidates.len() >= 2 {
        let (head, tail) = candidates.split_at_mut(1);
        let (mh, mt) = moments.split_at_mut(1);
        if let (Some(last), Some(ml)) = (tail.last_mut(), mt.last_mut()) {
            exchange(last, ml, &mut head[0], &mut mh[0]);
        }
    }
}

/// Merges the last candidate into the first when they meet across the seam and one line fits;
/// true when it did.
fn merge_across_seam(prep: &Prepared, candidates: &mut Vec<Vec<usize>>) -> bool {
    let n = prep.points.len();
    let (first, last) = (&candidates[0], &candidates[candidates.len() - 1]);
    let touches = first.first() == Some(&0) && last.last() == Some(&(n - 1));
    if !touches || prep.breaks.is_break(&prep.points[n - 1], &prep.points[0]) {
        return false;
    }
    let joined: Vec<usize> = last.iter().chain(first.iter()).copied().collect();
    if fit_line(&prep.points, &joined).is_some_and(|f| f.max_residual <= prep.threshold) {
        candidates.pop();
        candidates[0] = joined;
        return true;
    }
    false
}

/// The segment of one candidate with running sums `m`, or `None` when it is pruned. End points
/// farther than `trim_fraction · threshold` from the line (the foot of the next wall at a corner)
/// are trimmed one at a time, worst end first, updating the line each time; the TLS fit with
/// covariance follows once, on what is left.
fn segment(
    prep: &Prepared,
    c: &mut Vec<usize>,
    mut m: Moments,
    params: &LineExtractionParams,
    trimmed: &mut usize,
) -> Option<LineSegment> {
    let pts = &prep.points;
    let min_points = params.min_points.max(2);
    if c.len() < min_points {
        return None;
    }
    let limit = params.trim_fraction * prep.threshold;
    let (mut lo, mut hi) = (0, c.len());
    let mut line = m.normal();
    while let Some((nx, ny, d)) = line {
        if hi - lo <= min_points {
            break;
        }
        let res = |i: usize| (nx * pts[i].point.x + ny * pts[i].point.y - d).abs();
        let (head, tail) = (res(c[lo]), res(c[hi - 1]));
        if head.max(tail) <= limit {
            break;
        }
        if head > tail {
            m.remove(&pts[c[lo]].point);
            lo += 1;
        } else {
            hi -= 1;
            m.remove(&pts[c[hi]].point);
        }
        *trimmed += 1;
        line = m.normal();
    }
    c.truncate(hi);
    c.drain(..lo);
    let (nx, ny, _) = line?;
    // The length along the line from the sums; the exact test on the fitted line follows, so
    // this only skips the fit of segments clearly too short.
    let (p, q) = (pts[c[0]].point, pts[c[c.len() - 1]].point);
    if ((q.x - p.x) * ny - (q.y - p.y) * nx).abs() < params.min_length * (1.0 - 1e-9) {
        return None;
    }
    let (fit, (nx, ny)) = fit_line_from_moments(pts, c, &m)?;
    let project = |p: Point2| {
        let e = nx * p.x + ny * p.y - fit.line.rho;
        Point2::new(p.x - nx * e, p.y - ny * e)
    };
    let (start, end) = (project(p), project(q));
    if !((end - start).norm() >= params.min_length
        && fit.cov[(1, 1)] <= params.max_alpha_sigma.powi(2)
        && fit.cov[(0, 0)] <= params.max_rho_sigma.powi(2))
    {
        return None;
    }
    Some(LineSegment {
        line: fit.line,
        cov: fit.cov,
        start,
        end,
        indices: c.iter().map(|&i| pts[i].index).collect(),
        rms_residual: fit.rms_residual,
    })
}
