//! Imaging-sonar scans added to a simulated log.
//!
//! A simulated sensor sees one pose per record, but a mechanically scanned head turns for a
//! whole scan period (20 s by default) while the vehicle moves. So the scans are simulated
//! after the drive, along the log's `truth` trajectory: one [`simulate_scan`] per full turn
//! that fits in the log, each written as a `sonar_image` record at the time of its last beam.

use crate::imaging::{simulate_scan, ImagingSonarParams};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use sensorkit_core::error::{Error, Result};
use sensorkit_core::log::{Record, Stamped};
use sensorkit_core::trajectory::truth_trajectory;
use sensorkit_sim::World;

/// The records of `log` with a `sonar_image` scan after every full turn of the head along its
/// `truth` poses (scans start at the first truth time, one after the other), in time order. The
/// scans draw their speckle from their own stream seeded with `seed`; the other records are
/// unchanged. A log shorter than one turn gets no scan.
///
/// # Errors
/// `InvalidInput` when the log has no `truth` records or the sonar parameters are invalid.
pub fn add_imaging_scans(
    world: &World,
    log: &[Stamped],
    params: &ImagingSonarParams,
    seed: u64,
) -> Result<Vec<Stamped>> {
    let truth = truth_trajectory(log);
    let (Some(first), Some(last)) = (truth.points.first(), truth.points.last()) else {
        return Err(Error::invalid("imaging-sonar scans need a log with truth records"));
    };
    let (t_first, t_last, first_pose) = (first.t, last.t, first.pose);
    let pose_at = |t: f64| truth.pose_at(t).unwrap_or(first_pose);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let beams = params.beams.max(1) as f64;
    // The last beam of a scan starting at t0 fires at t0 + period (beams − 1) / beams.
    let span = params.scan_period * (beams - 1.0) / beams;
    let mut scans = Vec::new();
    let mut t0 = t_first;
    while params.scan_period > 0.0 && t0 + span <= t_last {
        let scan = simulate_scan(world, &pose_at, t0, params, &mut rng)?;
        let t_end = scan.beams.last().map_or(t0, |b| b.t);
        scans.push(Stamped::new(t_end, Record::SonarImage(scan)));
        t0 += params.scan_period;
    }
    if scans.is_empty() && !(params.scan_period > 0.0) {
        // Let the simulator give its error for the bad parameters.
        simulate_scan(world, &pose_at, t0, params, &mut rng)?;
    }
    let mut out = Vec::with_capacity(log.len() + scans.len());
    let mut scans = scans.into_iter().peekable();
    for s in log {
        while let Some(scan) = scans.next_if(|scan| scan.t < s.t) {
            out.push(scan);
        }
        out.push(s.clone());
    }
    out.extend(scans);
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use sensorkit_core::geometry::{Point2, Pose2};
    use sensorkit_sim::Polygon;

    fn tank() -> World {
        let room = Polygon::room(
            vec![Point2::new(-8.0, -5.0), Point2::new(8.0, -5.0), Point2::new(8.0, 5.0), Point2::new(-8.0, 5.0)],
            None,
        );
        World { polygons: vec![room], landmarks: vec![], ceiling_height: None }
    }

    fn drive(seconds: usize) -> Vec<Stamped> {
        (0..=seconds * 10)
            .map(|k| {
                let t = k as f64 * 0.1;
                Stamped::new(t, Record::Truth { pose: Pose2::new(0.1 * t, 0.0, 0.0) })
            })
            .collect()
    }

    #[test]
    fn a_scan_follows_every_full_turn_in_time_order_and_the_other_records_stay() {
        let log = drive(45);
        let out = add_imaging_scans(&tank(), &log, &ImagingSonarParams::default(), 1).unwrap();
        let scans: Vec<&Stamped> = out.iter().filter(|s| matches!(s.record, Record::SonarImage(_))).collect();
        // 45 s of truth hold two 20 s turns.
        assert_eq!(scans.len(), 2);
        assert!(out.windows(2).all(|w| w[0].t <= w[1].t));
        let kept: Vec<&Stamped> = out.iter().filter(|s| !matches!(s.record, Record::SonarImage(_))).collect();
        assert_eq!(kept.len(), log.len());
        assert!(kept.iter().zip(&log).all(|(a, b)| *a == b));
        let Record::SonarImage(scan) = &scans[1].record else { unreachable!() };
        assert!((scan.beams[0].t - 20.0).abs() < 1e-9);
        assert_eq!(scan.beams.len(), 200);
        // The same seed gives the same scans, another seed other speckle.
        assert_eq!(out, add_imaging_scans(&tank(), &log, &ImagingSonarParams::default(), 1).unwrap());
        assert_ne!(out, add_imaging_scans(&tank(), &log, &ImagingSonarParams::default(), 2).unwrap());
    }

    #[test]
    fn short_logs_get_no_scan_and_logs_without_truth_or_bad_parameters_are_errors() {
        let short = add_imaging_scans(&tank(), &drive(10), &ImagingSonarParams::default(), 1).unwrap();
        assert_eq!(short.len(), drive(10).len());
        assert!(add_imaging_scans(&tank(), &[], &ImagingSonarParams::default(), 1).is_err());
        let bad = ImagingSonarParams { scan_period: 0.0, ..ImagingSonarParams::default() };
        assert!(add_imaging_scans(&tank(), &drive(45), &bad, 1).is_err());
    }
}
