//! The last stage shared by all extractors: fit, prune, merge at the seam, and diagnostics.

use super::fit::fit_line;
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
    let mut segments = Vec::with_capacity(candidates.len());
    for c in candidates {
        match segment(prep, &c, params) {
            Some(s) => segments.push(s),
            None => dropped.pruned += c.len(),
        }
    }
    LineExtraction { segments, dropped }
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

/// The segment of one candidate, or `None` when it is pruned.
fn segment(prep: &Prepared, c: &[usize], params: &LineExtractionParams) -> Option<LineSegment> {
    if c.len() < params.min_points.max(2) {
        return None;
    }
    let fit = fit_line(&prep.points, c)?;
    let start = fit.line.project(&prep.points[c[0]].point);
    let end = fit.line.project(&prep.points[c[c.len() - 1]].point);
    if !((end - start).norm() >= params.min_length) {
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
