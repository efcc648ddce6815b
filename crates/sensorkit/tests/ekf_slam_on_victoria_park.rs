//! EKF-SLAM over the Victoria Park graph (GTSAM's `victoria_park.txt`: 6969 poses, 151 trees,
//! 3640 sightings), against GTSAM's batch optimum of the same graph
//! (`tests/data/victoria_gtsam_reference.txt`, from `scripts/victoria_gtsam_reference.py`).
//!
//! The map is compared after the SE(2) alignment of its trees to the optimum's (Umeyama). With
//! `known` association a correct EKF-SLAM lands within a few metres RMS (dead reckoning's
//! trees, placed from the chained odometry, are about 100 m off); JCBB, which never reads the
//! file's ids, is compared by its pairings with the file's (it does not reach the target yet).

use nalgebra::Matrix3;
use sensorkit::eval::align_se2;
use sensorkit::geometry::{Point2, Pose2};
use sensorkit::io::g2o::{write_g2o, G2oGraph};
use sensorkit::io::victoria_graph::read_victoria_graph;
use sensorkit::slam::{slam_run, Association, SlamInput, SlamParams, SlamRun};
use std::collections::HashMap;

fn reference() -> HashMap<u64, Point2> {
    let text = include_str!("data/victoria_gtsam_reference.txt");
    text.lines()
        .filter(|l| l.starts_with("tree "))
        .map(|l| {
            let f: Vec<&str> = l.split_whitespace().collect();
            (f[1].parse().unwrap(), Point2::new(f[2].parse().unwrap(), f[3].parse().unwrap()))
        })
        .collect()
}

/// RMS distance of the mapped trees to the reference after the best SE(2) alignment, and the count.
fn aligned_rms(trees: &HashMap<u64, Point2>, reference: &HashMap<u64, Point2>) -> (f64, usize) {
    let ids: Vec<u64> = trees.keys().filter(|id| reference.contains_key(id)).copied().collect();
    let est: Vec<Point2> = ids.iter().map(|id| trees[id]).collect();
    let refp: Vec<Point2> = ids.iter().map(|id| reference[id]).collect();
    let t = align_se2(&est, &refp).unwrap();
    let s: f64 = est.iter().zip(&refp).map(|(e, r)| (t.transform_point(e) - r).norm_squared()).sum();
    ((s / ids.len() as f64).sqrt(), ids.len())
}

fn run(assoc: Association) -> Option<(SlamRun, Vec<u64>, Vec<SlamInput>)> {
    run_with(SlamParams { association: assoc, ..Default::default() })
}

fn run_with(params: SlamParams) -> Option<(SlamRun, Vec<u64>, Vec<SlamInput>)> {
    let assoc = params.association;
    let dir = sensorkit::testdata::dataset("victoria-park")?;
    let g = read_victoria_graph(&dir.join("victoria_park_gtsam_graph.txt.gz")).unwrap();
    assert_eq!(g.pose_count(), 6969);
    assert_eq!(g.sightings.len(), 3640);
    assert_eq!(g.landmark_ids().len(), 151);
    let inputs = g.slam_inputs().unwrap();
    let t = std::time::Instant::now();
    let out = slam_run(&Pose2::identity(), &Matrix3::zeros(), &inputs, &params, 160).unwrap();
    println!("{assoc:?}: {} steps in {:.3} s (this build profile)", inputs.len(), t.elapsed().as_secs_f64());
    // The file's ids in the order the run saw them (never read by JCBB itself).
    let truth: Vec<u64> = inputs.iter().flat_map(|i| i.observations.iter().filter_map(|o| o.id)).collect();
    Some((out, truth, inputs))
}

#[test]
fn known_association_maps_the_trees_within_5_m_of_gtsams_optimum() {
    let Some((out, _, inputs)) = run(Association::Known) else { return };
    let trees: HashMap<u64, Point2> = (0..out.state.landmarks.len())
        .map(|k| {
            let m = out.state.landmark_mean(k);
            (out.state.landmarks[k].id, Point2::new(m[0], m[1]))
        })
        .collect();
    let reference = reference();
    assert_eq!(reference.len(), 151);
    let (rms, n) = aligned_rms(&trees, &reference);
    println!("known association: {n} trees, RMS {rms:.2} m after SE(2) alignment");
    assert_eq!(n, 151);
    assert!(rms < 5.0, "RMS {rms}");
    // The same run as a g2o graph: every pose, tree, odometry edge and sighting.
    let g = G2oGraph::from_slam_run(&out, &inputs);
    assert_eq!((g.poses.len(), g.points.len(), g.odometry.len(), g.sightings.len()), (6969, 151, 6968, 3640));
    let path = std::env::temp_dir().join(format!("sensorkit_victoria_{}.g2o", std::process::id()));
    write_g2o(&path, &g).unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    assert_eq!(text.lines().filter(|l| l.starts_with("EDGE_SE2_XY ")).count(), 3640);
    std::fs::remove_file(path).ok();
}

#[test]
fn jcbb_on_victoria_park_agrees_with_the_files_association() {
    let tentative: u64 = std::env::var("SLAM_TENTATIVE_STEPS").ok().and_then(|s| s.parse().ok()).unwrap_or(20);
    let gate: f64 = std::env::var("SLAM_GATE").ok().and_then(|s| s.parse().ok()).unwrap_or(0.99);
    let mut params = SlamParams {
        association: Association::Jcbb,
        tentative_steps: tentative,
        gate_probability: gate,
        ..Default::default()
    };
    params.jcbb.joint_probability = gate;
    let Some((out, truth, _)) = run_with(params) else { return };
    // Each map landmark's file id: the id of the sighting that created it.
    let mut created: HashMap<u64, u64> = HashMap::new();
    let mut pairs = Vec::new();
    let mut k = 0;
    for rep in &out.reports {
        for (i, p) in rep.pairing.iter().enumerate() {
            let file_id = truth[k + i];
            if let Some(id) = p {
                if rep.created[i] {
                    created.insert(*id, file_id);
                } else {
                    pairs.push((*id, file_id));
                }
            }
        }
        k += rep.pairing.len();
    }
    let correct = pairs.iter().filter(|(m, f)| created.get(m) == Some(f)).count();
    let precision = correct as f64 / pairs.len() as f64;
    let trees: HashMap<u64, Point2> = (0..out.state.landmarks.len())
        .filter_map(|k| {
            let lm = &out.state.landmarks[k];
            let m = out.state.landmark_mean(k);
            created.get(&lm.id).map(|f| (*f, Point2::new(m[0], m[1])))
        })
        .collect();
    let (rms, n) = aligned_rms(&trees, &reference());
    println!(
        "JCBB: {} pairings with existing trees, {correct} as the file's ({precision:.4}); {} landmarks kept, {n} matched to file trees, RMS {rms:.2} m",
        pairs.len(),
        out.state.landmarks.len()
    );
    // Measured: 0.7925 of the pairings as the file's (0.787 before JCBB's ambiguity and spread
    // rules), 283 landmarks (290 before; duplicates of trees removed
    // while tentative and added again), and a map far from the optimum (RMS > 100 m): with
    // σ_b = 0.2 rad the gates span several trees, and the defaults' tentative window (20 steps)
    // is short for a tree seen every few steps. A regression guard, below the target.
    // Tried by hand: SLAM_TENTATIVE_STEPS=300 gives 0.731 (295 landmarks, RMS 97 m) and
    // SLAM_GATE=0.99999 gives 0.642 (248 landmarks, RMS 45 m): neither window nor gate is the
    // cause; the graph's optimistic odometry covariance (σ_θ = 0.002 rad per step) is the suspect.
    assert!(precision > 0.7, "precision {precision}");
    assert!(n > 50, "{n} trees");
}

/// The graph read as a log (`io::read_any_log`) through the log driver (`slam::slam_log`, the
/// `sensorkit slam` command's library call) gives the state of `slam_run` over the graph's
/// inputs with known association, and with JCBB the driver's own scoring against the file's ids
/// (which JCBB never reads) matches the golden run: precision 0.792, recall 0.811, 254
/// duplicated trees, 281 landmarks in the map (the causes: see the test above and
/// docs/benchmarks/slam.md; before JCBB's ambiguity and spread rules: 0.787, 0.805, 259, 288).
#[test]
fn the_graph_read_as_a_log_gives_the_same_run_and_the_golden_jcbb_summary() {
    use sensorkit::io::{read_any_log, ReadOptions};
    use sensorkit::slam::{slam_log, SlamLogParams};
    let Some((direct, _, _)) = run(Association::Known) else { return };
    let dir = sensorkit::testdata::dataset("victoria-park").unwrap();
    let log = read_any_log(&dir.join("victoria_park_gtsam_graph.txt.gz"), &ReadOptions::default()).unwrap();
    let mut p = SlamLogParams::default();
    p.slam.association = Association::Known;
    let known = slam_log(&log.records, &p).unwrap();
    assert_eq!(known.trajectory.len(), 6969);
    assert_eq!(known.run.state.landmarks.len(), 151);
    let worst = direct.state.mean.iter().zip(&known.run.state.mean).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    println!("known: largest state difference between slam_run and slam_log {worst:.2e}");
    assert!(worst < 1e-6, "{worst}");
    p.slam.association = Association::Jcbb;
    let jc = slam_log(&log.records, &p).unwrap();
    let a = jc.association.unwrap();
    let map = jc.run.state.landmark_map(false).unwrap();
    println!(
        "JCBB via the log: {a:?}, precision {:?}, recall {:?}, {} landmarks in the map",
        a.precision(),
        a.recall(),
        map.len()
    );
    assert!((a.precision().unwrap() - 0.792).abs() < 0.03, "{a:?}");
    assert!((a.recall().unwrap() - 0.811).abs() < 0.03, "{a:?}");
    assert!((map.len() as f64 - 281.0).abs() < 30.0, "{}", map.len());
}

/// The raw speed-and-steering log, its dead reckoning (motion front-end defaults), and the time
/// of each graph pose: the time at which the raw dead reckoning has driven the same fraction of
/// its path length as the graph's odometry chain (the graph has no times). Also the chain.
struct Timing {
    raw: Vec<sensorkit::log::Stamped>,
    dr: sensorkit::trajectory::Trajectory,
    chain: Vec<Pose2>,
    times: Vec<f64>,
}

fn timing(inputs: &[SlamInput]) -> Timing {
    use sensorkit::io::{read_any_log, ReadOptions};
    use sensorkit::odometry::{dead_reckon_log, DeadReckoningParams};
    let dir = sensorkit::testdata::dataset("victoria-park").unwrap();
    let raw = read_any_log(&dir.join("dead_reckoning_speed_steering.txt.gz"), &ReadOptions::default()).unwrap();
    let dr = dead_reckon_log(&raw.records, &DeadReckoningParams::default()).unwrap().trajectory;
    let cumulative = |poses: &[Pose2]| {
        let mut c = vec![0.0];
        for w in poses.windows(2) {
            c.push(c[c.len() - 1] + (w[1].translation() - w[0].translation()).norm());
        }
        let total = c[c.len() - 1];
        c.into_iter().map(|v| v / total).collect::<Vec<f64>>()
    };
    let raw_poses: Vec<Pose2> = dr.points.iter().map(|p| p.pose).collect();
    let raw_frac = cumulative(&raw_poses);
    let mut chain = vec![Pose2::identity()];
    for i in &inputs[1..] {
        if let sensorkit::slam::StepMotion::Increment { delta, .. } = i.motion {
            chain.push(chain[chain.len() - 1].compose(&delta));
        }
    }
    let times: Vec<f64> = cumulative(&chain)
        .iter()
        .map(|f| {
            let j = raw_frac.partition_point(|v| v < f).min(raw_frac.len() - 1);
            dr.points[j].t
        })
        .collect();
    Timing { raw: raw.records, dr, chain, times }
}

/// The GPS fixes as a trajectory (heading 0: only positions are compared).
fn gps() -> sensorkit::trajectory::Trajectory {
    use sensorkit::trajectory::{Trajectory, TrajectoryPoint};
    let dir = sensorkit::testdata::dataset("victoria-park").unwrap();
    let bytes = std::fs::read(dir.join("gps_local_m.txt.gz")).unwrap();
    let mut text = String::new();
    std::io::Read::read_to_string(&mut flate2::read::GzDecoder::new(&bytes[..]), &mut text).unwrap();
    let points = text
        .lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
        .map(|l| {
            let f: Vec<f64> = l.split_whitespace().map(|v| v.parse().unwrap()).collect();
            TrajectoryPoint { t: f[0] / 1000.0, pose: Pose2::new(f[1], f[2], 0.0), cov: None }
        })
        .collect();
    Trajectory::new(points).unwrap()
}

/// The GPS of the data set (`gps_local_m.txt.gz`, noisy, with jumps and gaps) against the
/// EKF-SLAM path. The graph has no times, so each graph pose gets the time at which the raw
/// speed-and-steering dead reckoning (`dead_reckoning_speed_steering.txt.gz`, through the
/// motion front-end) has driven the same fraction of its path length as the graph's odometry
/// chain; a GPS fix is then matched to the pose nearest in time within 0.2 s, and the ATE is
/// taken after the best SE(2) alignment (Umeyama, no scale) of the matched positions, as
/// `sensorkit eval ate --align` does.
#[test]
fn the_slam_path_is_closer_to_gps_than_dead_reckoning() {
    use sensorkit::eval::{ate, AteParams};
    use sensorkit::trajectory::{Trajectory, TrajectoryPoint};
    let Some((known, _, inputs)) = run(Association::Known) else { return };
    let (jc, _, _) = run(Association::Jcbb).unwrap();
    let Timing { dr, chain, times, .. } = timing(&inputs);
    let traj = |poses: &[Pose2]| {
        let pts = poses.iter().zip(&times).map(|(p, t)| TrajectoryPoint { t: *t, pose: *p, cov: None }).collect();
        Trajectory::new(pts).unwrap()
    };
    let gps = gps();
    let params = AteParams { max_dt: 0.2, align: true };
    let score = |name: &str, t: &Trajectory| {
        let a = ate(&gps, t, &params).unwrap();
        println!(
            "{name}: ATE vs GPS {:.2} m (median {:.2} m) over {} fixes",
            a.translation.rmse, a.translation.median, a.matched
        );
        a
    };
    let k = score("EKF-SLAM known", &traj(&known.poses));
    let j = score("EKF-SLAM JCBB", &traj(&jc.poses));
    let g = score("graph odometry chained", &traj(&chain));
    let r = score("raw speed-steering dead reckoning", &dr);
    // Golden: known 6.60 m (median 5.21 m) over 4053 fixes; JCBB 95.1 m (it diverges, see
    // above); the graph's chained odometry 92.2 m; the raw dead reckoning 92.8 m.
    assert!(k.matched > 4000, "{}", k.matched);
    assert!(k.translation.rmse < 8.0, "{}", k.translation.rmse);
    assert!(k.translation.rmse < 0.2 * g.translation.rmse && k.translation.rmse < 0.2 * r.translation.rmse);
    assert!(j.matched == k.matched);
}

/// EKF-SLAM from the raw speed and steering (Ackermann, the motion front-end's control noise)
/// with the graph's sightings placed at the times of their poses (see [`timing`]), known
/// association: one log with both, through `slam_log`. Compared with GTSAM's trees and with GPS;
/// then JCBB on the same log.
#[test]
fn raw_speed_and_steering_with_the_graphs_sightings_maps_the_trees() {
    use sensorkit::eval::{ate, AteParams};
    use sensorkit::log::{LandmarkObservation, Record, Stamped};
    use sensorkit::slam::{slam_log, SlamLogParams};
    let Some((_, _, inputs)) = run(Association::Known) else { return };
    let Timing { raw, times, .. } = timing(&inputs);
    let mut records = raw;
    for (input, t) in inputs.iter().zip(&times) {
        for o in &input.observations {
            let obs = LandmarkObservation { range: o.z[0], bearing: o.z[1], id: o.id };
            let (sr, sb) = (o.cov[(0, 0)].sqrt(), o.cov[(1, 1)].sqrt());
            let record = Record::Landmarks { observations: vec![obs], range_sigma: Some(sr), bearing_sigma: Some(sb) };
            records.push(Stamped::new(*t, record));
        }
    }
    records.sort_by(|a, b| a.t.total_cmp(&b.t));
    let mut p = SlamLogParams::default();
    p.slam.association = Association::Known;
    let out = slam_log(&records, &p).unwrap();
    let s = &out.run.state;
    let trees: HashMap<u64, Point2> = (0..s.landmarks.len())
        .map(|k| (s.landmarks[k].id, Point2::new(s.landmark_mean(k)[0], s.landmark_mean(k)[1])))
        .collect();
    let (rms, n) = aligned_rms(&trees, &reference());
    let params = AteParams { max_dt: 0.2, align: true };
    let a = ate(&gps(), &out.trajectory, &params).unwrap();
    let d = ate(&gps(), &out.dead_reckoning, &params).unwrap();
    println!(
        "raw speed-steering + sightings, known: {n} trees, RMS {rms:.2} m from GTSAM's; ATE vs GPS {:.2} m (dead reckoning {:.2} m) over {} fixes; {:.2} s",
        a.translation.rmse, d.translation.rmse, a.matched, out.timings.total
    );
    assert_eq!(n, 151);
    assert!(rms < 5.0 && a.translation.rmse < 8.0, "{rms} {}", a.translation.rmse);
    // JCBB on the same log.
    p.slam.association = Association::Jcbb;
    let jc = slam_log(&records, &p).unwrap();
    let aj = ate(&gps(), &jc.trajectory, &params).unwrap();
    let st = jc.association.unwrap();
    println!(
        "raw speed-steering + sightings, JCBB: {st:?}, precision {:?}, recall {:?}, {} landmarks in the map; ATE vs GPS {:.2} m",
        st.precision(),
        st.recall(),
        jc.run.state.landmark_map(false).unwrap().len(),
        aj.translation.rmse
    );
    // Golden: known 4.47 m from GTSAM's trees and 6.49 m from GPS; JCBB precision 0.775,
    // recall 0.813, 288 landmarks, 92.9 m from GPS (the same failure as from the graph's odometry).
    assert!((st.precision().unwrap() - 0.775).abs() < 0.04, "{st:?}");
}
