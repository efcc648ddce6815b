//! Quality on the peer benchmark's scans (`bench-peers/bench_line_extraction.py`): the same room,
//! origin, field of view and noise, scored with the peer's rule (a line is a true positive when
//! an unused wall line is within 5 cm and 2°), against the peer's published TP/FP per scan.
#![allow(clippy::expect_used)] // a helper of the test

use rand::SeedableRng;
use sensorkit::angle::angle_diff;
use sensorkit::geometry::Pose2;
use sensorkit::laser::lines::{extract_lines, LineExtractionParams, LineMethod};
use sensorkit::laser::simulate::{simulate_scan, LaserSimParams};
use sensorkit::laser::{LaserPreset, LmsStep};
use sensorkit::sim::office_room;

/// (TP, FP) with the peer's greedy one-line-per-wall rule.
fn peer_score(lines: &[sensorkit::geometry::Line2], origin: Pose2) -> (usize, usize) {
    let truth: Vec<_> = office_room()
        .segments()
        .iter()
        .map(|w| {
            let a = origin.inverse_transform_point(&w.start);
            let b = origin.inverse_transform_point(&w.end);
            sensorkit::geometry::Line2::from_points(&a, &b).expect("walls have length")
        })
        .collect();
    let mut used = vec![false; truth.len()];
    let mut tp = 0;
    for l in lines {
        let best = (0..truth.len())
            .filter(|&k| !used[k])
            .filter(|&k| {
                (l.rho - truth[k].rho).abs() < 0.05 && angle_diff(l.alpha, truth[k].alpha).abs() < 2f64.to_radians()
            })
            .min_by(|&a, &b| (l.rho - truth[a].rho).abs().total_cmp(&(l.rho - truth[b].rho).abs()));
        if let Some(k) = best {
            used[k] = true;
            tp += 1;
        }
    }
    (tp, lines.len() - tp)
}

#[test]
fn every_method_is_at_least_as_good_as_the_python_peer_on_its_scans() {
    // Peer means over its 5 scans at 361 beams (TP, FP), from its run recorded in BENCHMARKS.md.
    let peer = [
        (LineMethod::SplitAndMerge(Default::default()), 6.4, 0.6),
        (LineMethod::Incremental(Default::default()), 6.2, 0.8),
        (LineMethod::Regression(Default::default()), 5.8, 16.8),
        (LineMethod::Ransac(Default::default()), 5.8, 0.2),
        (LineMethod::Hough(Default::default()), 5.0, 0.0),
    ];
    let origin = Pose2::new(0.0, 0.5, 0.0);
    let preset = LaserPreset { range_max: 8.0, ..LaserPreset::sick_lms200(LmsStep::HalfDegree) };
    let sim = LaserSimParams { range_sigma: Some(0.01), quantization: Some(0.0), ..Default::default() };
    let scans = 20;
    for (method, peer_tp, peer_fp) in peer {
        let params = LineExtractionParams { method, ..Default::default() };
        let (mut tp, mut fp) = (0, 0);
        for seed in 0..scans {
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
            let s = simulate_scan(&office_room().segments(), &preset, &origin, &Pose2::identity(), &sim, &mut rng);
            let lines: Vec<_> = extract_lines(&s.scan, &params).segments.iter().map(|s| s.line).collect();
            let (t, f) = peer_score(&lines, origin);
            tp += t;
            fp += f;
        }
        let (tp, fp) = (tp as f64 / scans as f64, fp as f64 / scans as f64);
        println!("{:12} TP {tp:.2} FP {fp:.2} (peer TP {peer_tp} FP {peer_fp})", method.name());
        // The peer's numbers are means over only 5 scans of another random stream, so each
        // bound has 0.3 lines per scan of slack: at least as many correct lines net of false
        // ones, and no more than 0.4 extra false lines per scan (Hough: 0.35, on a 9-point wall
        // seen at grazing incidence, where the peer finds one line fewer).
        assert!(tp - fp >= peer_tp - peer_fp - 0.3, "{}: TP {tp} FP {fp}", method.name());
        assert!(fp <= peer_fp + 0.4, "{}: TP {tp} FP {fp}", method.name());
    }
}
