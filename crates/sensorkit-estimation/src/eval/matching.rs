//! Time matching of two trajectories.

use sensorkit_core::trajectory::Trajectory;

/// Pairs `(i_reference, i_estimate)`: each reference pose with the estimated pose nearest in
/// time, if it is within `max_dt`; on a tie the earlier estimate wins. An estimate may serve
/// several reference poses. Stamps of both must be non-decreasing (as [`Trajectory`] ensures).
pub fn match_by_time(reference: &Trajectory, estimate: &Trajectory, max_dt: f64) -> Vec<(usize, usize)> {
    let est = &estimate.points;
    let mut pairs = Vec::new();
    if est.is_empty() {
        return pairs;
    }
    let (first, last) = (est[0].t, est[est.len() - 1].t);
    for (i, p) in reference.points.iter().enumerate() {
        let t = p.t;
        if t < first - max_dt || t > last + max_dt {
            continue;
        }
        // The first estimate strictly after t (evo's searchsorted(..., side="right")), clamped.
        let j = est.partition_point(|q| q.t <= t).min(est.len() - 1);
        let after = est[j].t - t;
        let before = if j > 0 { t - est[j - 1].t } else { f64::INFINITY };
        if after <= max_dt && after < before {
            pairs.push((i, j));
        } else if before <= max_dt && before <= after {
            pairs.push((i, j - 1));
        }
    }
    pairs
}

#[cfg(test)]
mod tests {
    use super::*;
    use sensorkit_core::geometry::Pose2;
    use sensorkit_core::trajectory::TrajectoryPoint;

    fn traj(ts: &[f64]) -> Trajectory {
        Trajectory::new(ts.iter().map(|&t| TrajectoryPoint { t, pose: Pose2::identity(), cov: None }).collect())
            .unwrap()
    }

    #[test]
    fn each_reference_pose_takes_the_nearest_estimate_within_max_dt() {
        let reference = traj(&[0.0, 1.0, 2.0, 3.0, 4.0]);
        let estimate = traj(&[0.125, 0.75, 1.25, 2.5, 4.25]);
        // 1.0 is 0.25 from both neighbours (exact in binary): the earlier wins. 2.0 and 3.0 have
        // nothing within 0.3 s.
        assert_eq!(match_by_time(&reference, &estimate, 0.3), vec![(0, 0), (1, 1), (4, 4)]);
        assert!(match_by_time(&reference, &traj(&[]), 0.3).is_empty());
    }
}
