//! Split-and-merge, as in the course: recursive split at the farthest point from the chord while
//! its distance exceeds error_max, then merge of consecutive segments whose common line still
//! fits. Pruning and the TLS fit follow in [`super::build`].

use super::prepare::Prepared;
use super::LineExtractionParams;
use sensorkit_core::scan::ScanPoint;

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
    let len = (ex * ex + ey * ey).sqrt();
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
pub fn candidates(prep: &Prepared, params: &LineExtractionParams, method: &SplitMergeParams) -> Vec<Vec<usize>> {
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
    if !method.merge {
        return leaves.into_iter().map(|(a, b)| (a..b).collect()).collect();
    }
    let (flat, starts) = merge(pts, &leaves, thr, params.max_skipped);
    (0..starts.len())
        .map(|k| {
            let part = &flat[starts[k]..starts.get(k + 1).copied().unwrap_or(flat.len())];
            let mut c = Vec::with_capacity(points_in(part));
            part.iter().for_each(|&(a, b)| c.extend(a..b));
            c
        })
        .collect()
}

/// Number of points of the leaves `part`.
fn points_in(part: &[(usize, usize)]) -> usize {
    part.iter().map(|r| r.1 - r.0).sum()
}

/// True when every point of the leaves `part` and of the leaf `next` lies within `thr` of the
/// chord from the first point of `part` to the last point of `next` (and the chord has a length).
fn chord_fits(pts: &[ScanPoint], part: &[(usize, usize)], next: (usize, usize), thr: f64) -> bool {
    let Some(first) = part.first() else { return false };
    let (p, q) = (pts[first.0].point, pts[next.1 - 1].point);
    let (ex, ey) = (q.x - p.x, q.y - p.y);
    let len = (ex * ex + ey * ey).sqrt();
    if !(len >= 1e-12) {
        return false;
    }
    let limit = thr * len;
    part.iter()
        .chain(std::iter::once(&next))
        .all(|&(a, b)| pts[a..b].iter().all(|s| ((s.point.x - p.x) * ey - (s.point.y - p.y) * ex).abs() <= limit))
}

/// Merges consecutive leaves whose common chord keeps every point within `thr`. Leaves
/// separated by at most `max_skipped` points (a spurious return, a breakpoint it caused) are
/// consecutive too; the skipped points stay unsupported. The parts come out as one list of
/// leaves, `flat`, and the position in it where each part starts.
fn merge(
    pts: &[ScanPoint],
    leaves: &[(usize, usize)],
    thr: f64,
    max_skipped: usize,
) -> (Vec<(usize, usize)>, Vec<usize>) {
    let mut flat: Vec<(usize, usize)> = Vec::with_capacity(leaves.len());
    let mut starts: Vec<usize> = Vec::with_capacity(leaves.len());
    for &cur in leaves {
        let parts = starts.len();
        let near = |part: &[(usize, usize)]| part.last().is_some_and(|r| cur.0 >= r.1 && cur.0 - r.1 <= max_skipped);
        if parts >= 1 {
            let prev = &flat[starts[parts - 1]..];
            if near(prev) && points_in(prev) > 2 && cur.1 - cur.0 > 2 && chord_fits(pts, prev, cur, thr) {
                flat.push(cur);
                continue;
            }
        }
        // A tiny leaf (a spike, a corner point) between two parts of one wall: try to bridge it.
        if parts >= 2 {
            let tiny = points_in(&flat[starts[parts - 1]..]) <= max_skipped;
            let before = &flat[starts[parts - 2]..starts[parts - 1]];
            if tiny && near(before) && chord_fits(pts, before, cur, thr) {
                flat.truncate(starts[parts - 1]);
                starts.pop();
                flat.push(cur);
                continue;
            }
        }
        starts.push(flat.len());
        flat.push(cur);
    }
    (flat, starts)
}
