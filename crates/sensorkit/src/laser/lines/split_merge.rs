//! Split-and-merge, as in the course: recursive split at the farthest point from the chord while
//! its distance exceeds error_max, then merge of consecutive segments whose common line still
//! fits. Pruning and the TLS fit follow in [`super::build`].

use super::prepare::Prepared;
use super::LineExtractionParams;
use crate::laser::scan::ScanPoint;

/// Split-and-merge options.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SplitMergeParams {
    /// Merge consecutive segments whose common chord keeps every point within the threshold.
    /// Default true.
    pub merge: bool,
}

impl Default for SplitMergeParams {
    fn default() -> Self {
        SplitMergeParams { merge: true }
    }
}

/// The index and distance of the point of `pts[a..b]` farthest from the chord `pts[a]`–`pts[b−1]`.
pub(crate) fn farthest_from_chord(pts: &[ScanPoint], a: usize, b: usize) -> (usize, f64) {
    let (p, q) = (pts[a].point, pts[b - 1].point);
    let (ex, ey) = (q.x - p.x, q.y - p.y);
    let len = ex.hypot(ey);
    let (mut best, mut k) = (-1.0, a);
    if len < 1e-12 {
        // Degenerate chord (a closed loop, duplicates): farthest from the first point.
        for (i, s) in pts.iter().enumerate().take(b).skip(a) {
            let d = (s.point - p).norm();
            if d > best {
                best = d;
                k = i;
            }
        }
        return (k, best);
    }
    for (i, s) in pts.iter().enumerate().take(b).skip(a) {
        let d = ((s.point.x - p.x) * ey - (s.point.y - p.y) * ex).abs();
        if d > best {
            best = d;
            k = i;
        }
    }
    (k, best / len)
}

/// The candidate point sets of split-and-merge.
pub fn candidates(prep: &Prepared, params: &LineExtractionParams) -> Vec<Vec<usize>> {
    let pts = &prep.points;
    let thr = prep.threshold;
    let mut leaves: Vec<(usize, usize)> = Vec::new();
    let mut stack = Vec::new();
    for cluster in &prep.clusters {
        if cluster.len() < 2 {
            continue;
        }
        stack.push((cluster.start, cluster.end));
        while let Some((a, b)) = stack.pop() {
            if b - a <= 2 {
                leaves.push((a, b));
                continue;
            }
            let (k, d) = farthest_from_chord(pts, a, b);
            let closed = prep.closed_loop && a == 0 && b == pts.len() && d > thr;
            if d > thr || closed {
                // The farthest point is the corner; it ends the left part. (Pushed right first
                // so that the left part is processed first and leaves come out in order.)
                let k = k.clamp(a + 1, b - 2);
                stack.push((k + 1, b));
                stack.push((a, k + 1));
            } else {
                leaves.push((a, b));
            }
        }
    }
    let mut parts: Vec<Vec<(usize, usize)>> = leaves.into_iter().map(|l| vec![l]).collect();
    if params.split_merge.merge {
        parts = merge(pts, parts, thr, params.max_skipped);
    }
    parts.into_iter().map(|p| p.into_iter().flat_map(|(a, b)| a..b).collect()).collect()
}

/// The farthest distance of the points of `parts` from the chord between their first and last.
fn chord_distance(pts: &[ScanPoint], parts: &[(usize, usize)]) -> f64 {
    let (Some(first), Some(last)) = (parts.first(), parts.last()) else { return 0.0 };
    let (p, q) = (pts[first.0].point, pts[last.1 - 1].point);
    let (ex, ey) = (q.x - p.x, q.y - p.y);
    let len = ex.hypot(ey);
    if len < 1e-12 {
        return f64::INFINITY;
    }
    let mut best = 0.0f64;
    for &(a, b) in parts {
        for s in &pts[a..b] {
            best = best.max(((s.point.x - p.x) * ey - (s.point.y - p.y) * ex).abs());
        }
    }
    best / len
}

/// Merges consecutive segments whose common chord keeps every point within `thr`. Segments
/// separated by at most `max_skipped` points (a spurious return, a breakpoint it caused) are
/// consecutive too; the skipped points stay unsupported.
fn merge(pts: &[ScanPoint], parts: Vec<Vec<(usize, usize)>>, thr: f64, max_skipped: usize) -> Vec<Vec<(usize, usize)>> {
    let mut out: Vec<Vec<(usize, usize)>> = Vec::with_capacity(parts.len());
    for cur in parts {
        if let Some(prev) = out.last_mut() {
            let (pe, cs) = (prev.last().map_or(0, |r| r.1), cur.first().map_or(0, |r| r.0));
            let small = |p: &Vec<(usize, usize)>| p.iter().map(|r| r.1 - r.0).sum::<usize>() <= 2;
            if cs >= pe && cs - pe <= max_skipped && !small(prev) && !small(&cur) {
                let mut joined = prev.clone();
                joined.extend_from_slice(&cur);
                if chord_distance(pts, &joined) <= thr {
                    *prev = joined;
                    continue;
                }
            }
        }
        // A tiny leaf (a spike, a corner point) between two parts of one wall: try to bridge it.
        if out.len() >= 2 {
            let n = out.len();
            let tiny = out[n - 1].iter().map(|r| r.1 - r.0).sum::<usize>() <= max_skipped;
            let (pe, cs) = (out[n - 2].last().map_or(0, |r| r.1), cur.first().map_or(0, |r| r.0));
            if tiny && cs >= pe && cs - pe <= max_skipped {
                let mut joined = out[n - 2].clone();
                joined.extend_from_slice(&cur);
                if chord_distance(pts, &joined) <= thr {
                    out.pop();
                    out[n - 2] = joined;
                    continue;
                }
            }
        }
        out.push(cur);
    }
    out
}
