//! The last stage shared by all extractors: fit, prune, merge at the seam, and diagnostics.

use super::fit::{fit_line, Moments};
use super::prepare::Prepared;
use super::{DropDiagnostics, LineExtraction, LineExtractionParams, LineSegment};
use crate::laser::scan::ScanPoints;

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
    let mut used = vec![false; prep.points.len()];
    for c in &mut candidates {
        c.retain(|&i| i < used.len() && !std::mem::replace(&mut used[i], true));
    }
    dropped.unsupported = used.iter().filter(|u| !**u).count();
    candidates.retain(|c| !c.is_empty());
    candidates.sort_by_key(|c| c[0]);
    if prep.closed_loop && candidates.len() >= 2 {
        merge_across_seam(prep, &mut candidates);
    }
    refine_boundaries(prep, &mut candidates);
    let mut segments = Vec::with_capacity(candidates.len());
    for mut c in candidates {
        let mut trimmed = 0;
        match segment(prep, &mut c, params, &mut trimmed) {
            Some(s) => segments.push(s),
            None => dropped.pruned += c.len(),
        }
        dropped.unsupported += trimmed;
    }
    LineExtraction { segments, dropped }
}

/// Moves the points at the boundary of two touching candidates (consecutive positions) to the
/// line they are nearer to: at a corner, the point of the next wall that a method took in is
/// handed over.
fn refine_boundaries(prep: &Prepared, candidates: &mut [Vec<usize>]) {
    let line = |c: &[usize]| {
        let mut m = Moments::default();
        c.iter().for_each(|&i| m.add(&prep.points[i].point));
        m.normal()
    };
    let dist =
        |l: &(f64, f64, f64), i: usize| (l.0 * prep.points[i].point.x + l.1 * prep.points[i].point.y - l.2).abs();
    let n = prep.points.len();
    let exchange = |a: &mut Vec<usize>, b: &mut Vec<usize>| {
        let (Some(&ea), Some(&sb)) = (a.last(), b.first()) else { return };
        if (ea + 1) % n.max(1) != sb || a.len() < 3 || b.len() < 3 {
            return;
        }
        let (Some(la), Some(lb)) = (line(a), line(b)) else { return };
        while a.len() > 2 && a.last().is_some_and(|&i| dist(&lb, i) < dist(&la, i)) {
            if let Some(i) = a.pop() {
                b.insert(0, i);
            }
        }
        while b.len() > 2 && b.first().is_some_and(|&i| dist(&la, i) < dist(&lb, i)) {
            a.push(b.remove(0));
        }
    };
    for k in 1..candidates.len() {
        let (left, right) = candidates.split_at_mut(k);
        exchange(&mut left[k - 1], &mut right[0]);
    }
    // In a closed 360° loop the last segment also touches the first.
    if prep.closed_loop && candidates.len() >= 2 {
        let (head, tail) = candidates.split_at_mut(1);
        if let Some(last) = tail.last_mut() {
            exchange(last, &mut head[0]);
        }
    }
}

/// Merges the last candidate into the first when they meet across the seam and one line fits.
fn merge_across_seam(prep: &Prepared, candidates: &mut Vec<Vec<usize>>) {
    let n = prep.points.len();
    let (first, last) = (&candidates[0], &candidates[candidates.len() - 1]);
    let touches = first.first() == Some(&0) && last.last() == Some(&(n - 1));
    if !touches || prep.breaks.is_break(&prep.points[n - 1], &prep.points[0]) {
        return;
    }
    let joined: Vec<usize> = last.iter().chain(first.iter()).copied().collect();
    if fit_line(&prep.points, &joined).is_some_and(|f| f.max_residual <= prep.threshold) {
        candidates.pop();
        candidates[0] = joined;
    }
}

/// The segment of one candidate, or `None` when it is pruned. End points farther than
/// `trim_fraction · threshold` from the fitted line (the foot of the next wall at a corner) are
/// trimmed one at a time, worst end first, refitting each time.
fn segment(
    prep: &Prepared,
    c: &mut Vec<usize>,
    params: &LineExtractionParams,
    trimmed: &mut usize,
) -> Option<LineSegment> {
    let min_points = params.min_points.max(2);
    if c.len() < min_points {
        return None;
    }
    let mut fit = fit_line(&prep.points, c)?;
    let limit = params.trim_fraction * prep.threshold;
    while c.len() > min_points {
        let res = |i: usize| fit.line.signed_distance(&prep.points[i].point).abs();
        let (head, tail) = (res(c[0]), res(c[c.len() - 1]));
        if head.max(tail) <= limit {
            break;
        }
        if head > tail {
            c.remove(0);
        } else {
            c.pop();
        }
        *trimmed += 1;
        fit = fit_line(&prep.points, c)?;
    }
    let start = fit.line.project(&prep.points[c[0]].point);
    let end = fit.line.project(&prep.points[c[c.len() - 1]].point);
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
        indices: c.iter().map(|&i| prep.points[i].index).collect(),
        rms_residual: fit.rms_residual,
    })
}
