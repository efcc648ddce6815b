//! Incremental line extraction (line tracking): start a line with the first points of a
//! cluster, add the next point while it lies within the threshold of the line of the points so
//! far (updated in constant time from running sums, and tested without division or
//! trigonometry), and start a new line where it does not.

use super::fit::Moments;
use super::prepare::Prepared;

/// Incremental options.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IncrementalParams {
    /// Points that start a line before the test begins (≥ 2). Default 3.
    pub seed_points: usize,
}

impl Default for IncrementalParams {
    fn default() -> Self {
        IncrementalParams { seed_points: 3 }
    }
}

/// The candidate point sets of the incremental method.
pub fn candidates(prep: &Prepared, method: &IncrementalParams) -> Vec<Vec<usize>> {
    let pts = &prep.points;
    let thr = prep.threshold;
    let seed = method.seed_points.max(2);
    let mut out = Vec::new();
    for cluster in &prep.clusters {
        let mut a = cluster.start;
        while a + 1 < cluster.end {
            let mut m = Moments::default();
            let seed_end = (a + seed).min(cluster.end);
            for p in &pts[a..seed_end] {
                m.add(&p.point);
            }
            // A seed that does not fit a line (a corner inside it) restarts one point later.
            let seed_fits = m.distance_test().is_some_and(|fits| pts[a..seed_end].iter().all(|p| fits(&p.point, thr)));
            if !seed_fits {
                a += 1;
                continue;
            }
            let mut j = seed_end;
            while j < cluster.end && m.distance_test().is_some_and(|fits| fits(&pts[j].point, thr)) {
                m.add(&pts[j].point);
                j += 1;
            }
            out.push((a..j).collect());
            a = j;
        }
    }
    out
}
