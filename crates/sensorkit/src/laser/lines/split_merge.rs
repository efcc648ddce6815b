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
        let first = leaves.len();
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
        if params.split_merge.merge {
            merge(pts, &mut leaves, first, thr);
        }
    }
    leaves.into_iter().map(|(a, b)| (a..b).collect()).collect()
}

/// Merges consecutive leaves of one cluster (from `first` on) when their common chord fits.
fn merge(pts: &[ScanPoint], leaves: &mut Vec<(usize, usize)>, first: usize, thr: f64) {
    let mut out = first;
    for i in first..leaves.len() {
        let cur = leaves[i];
        if out > first {
            let prev = leaves[out - 1];
            if prev.1 == cur.0 && farthest_from_chord(pts, prev.0, cur.1).1 <= thr {
                leaves[out - 1] = (prev.0, cur.1);
                continue;
            }
        }
        leaves[out] = cur;
        out += 1;
    }
    leaves.truncate(out);
}
