//! Imaging-sonar scans added to a simulated log: what `sensorkit simulate --imaging-sonar`
//! writes, so that `sensorkit sonar-image` has a log to read.
//!
//! The head turns continuously: one scan every `scan_period` seconds along the log's `truth`
//! path (each beam at the true pose of its time), each written as a `sonar_image` record at the
//! time its turn ends, after the log's records of that time.

use super::imaging::{simulate_scan, ImagingSonarParams};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use sensorkit_core::error::Result;
use sensorkit_core::log::{Record, Stamped};
use sensorkit_core::trajectory::truth_trajectory;
use sensorkit_sim::World;

/// `log` with a `sonar_image` record for every whole turn of the head along its truth path
/// (speckle from `seed`). A log without `truth` records is returned as it is.
pub fn with_imaging_scans(
    log: &[Stamped],
    world: &World,
    params: &ImagingSonarParams,
    seed: u64,
) -> Result<Vec<Stamped>> {
    let truth = truth_trajectory(log);
    let (Some(first), Some(last)) = (truth.points.first(), truth.points.last()) else { return Ok(log.to_vec()) };
    let (t_first, t_last, end_pose) = (first.t, last.t, last.pose);
    let path = |t: f64| truth.pose_at(t).unwrap_or(end_pose);
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x50a4_1a6e);
    let mut out = log.to_vec();
    let mut t0 = t_first;
    while params.scan_period > 0.0 && t0 + params.scan_period <= t_last {
        let scan = simulate_scan(world, &path, t0, params, &mut rng)?;
        let t = t0 + params.scan_period;
        let at = out.partition_point(|s| s.t <= t);
        out.insert(at, Stamped::new(t, Record::SonarImage(scan)));
        t0 = t;
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use sensorkit_sim::{scenario, simulate, SimParams};

    #[test]
    fn a_minute_of_office_gets_three_scans_in_time_order_and_the_same_seed_the_same_bytes() {
        let sc = scenario("office").unwrap();
        let log = simulate(&sc, 1, &SimParams { duration: Some(60.0), ..Default::default() }).unwrap();
        let out = with_imaging_scans(&log, &sc.world, &ImagingSonarParams::default(), 1).unwrap();
        let scans: Vec<f64> = out.iter().filter(|s| matches!(s.record, Record::SonarImage(_))).map(|s| s.t).collect();
        assert_eq!(scans.len(), 3, "{scans:?}");
        assert!(out.windows(2).all(|w| w[0].t <= w[1].t));
        assert_eq!(out, with_imaging_scans(&log, &sc.world, &ImagingSonarParams::default(), 1).unwrap());
        assert_eq!(with_imaging_scans(&[], &sc.world, &ImagingSonarParams::default(), 1).unwrap(), vec![]);
    }
}
