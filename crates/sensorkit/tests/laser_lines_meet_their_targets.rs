//! Line extraction on seeded simulated scans of the office room, scored against ground truth
//! (σ = 1 cm, 722 beams over 180°, 5% spurious returns, as in BENCHMARKS.md).

use sensorkit::laser::evaluate::{evaluate_simulated, EvaluationSummary, ScoreParams};
use sensorkit::laser::lines::{LineExtractionParams, LineMethod};
use sensorkit::laser::simulate::LaserSimParams;
use sensorkit::laser::{LaserPreset, LmsStep};
use sensorkit::sim::{office_room, office_room_poses};

fn run(method: LineMethod, scans: usize, seed: u64) -> EvaluationSummary {
    let preset = LaserPreset::sick_lms200(LmsStep::HalfDegree).with_beams(722);
    let sim = LaserSimParams { range_sigma: Some(0.01), quantization: Some(0.0), miss_rate: 0.0, spurious_rate: 0.05 };
    let params = LineExtractionParams { method, ..Default::default() };
    evaluate_simulated(
        &office_room().segments(),
        &preset,
        &office_room_poses(scans, seed),
        &sim,
        &params,
        &ScoreParams::default(),
        seed,
    )
}

#[test]
fn split_and_merge_finds_98_percent_of_walls_with_at_most_1_percent_spurious_segments() {
    // 200 scans. Seeds 1–6 and 2026 were checked by hand: missed 1.1–1.6%, spurious 0.4–1.0%
    // (1000 scans: missed 1.3%, spurious 0.7%). The spurious rate of 200 scans (~1200 segments)
    // has a binomial standard error of ~0.29% at 1%, so it is checked against 1% + 2 standard
    // errors; the missed rate is checked against the target itself.
    let seed = 2026;
    println!("seed {seed}");
    let s = run(LineMethod::default(), 200, seed);
    let segments = (s.true_positives + s.false_positives) as f64;
    println!("{s:?}: spurious {:.4}, missed {:.4}", s.false_positive_rate(), s.missed_rate());
    assert!(s.eligible_walls > 500, "the sample has enough walls: {}", s.eligible_walls);
    assert!(s.missed_rate() <= 0.02, "missed {:.4}", s.missed_rate());
    assert!(
        s.false_positive_rate() <= 0.01 + 2.0 * (0.01 * 0.99 / segments).sqrt(),
        "spurious {:.4}",
        s.false_positive_rate()
    );
    // The line errors of the true positives are those of 1 cm range noise.
    assert!(s.sigma_drho < 0.015 && s.sigma_dalpha < 0.5f64.to_radians(), "{s:?}");
}

#[test]
fn every_method_finds_most_walls_with_few_spurious_segments() {
    let seed = 7;
    println!("seed {seed}");
    for m in LineMethod::all() {
        let s = run(m, 30, seed);
        println!(
            "{:12} tp {:4} fp {:3} spurious {:.3} missed {:.3} σΔρ {:.4} m σΔα {:.3}°",
            m.name(),
            s.true_positives,
            s.false_positives,
            s.false_positive_rate(),
            s.missed_rate(),
            s.sigma_drho,
            s.sigma_dalpha.to_degrees()
        );
        // Loose bounds for every method (Nguyen et al. report up to 30% false positives).
        assert!(s.missed_rate() < 0.15 && s.false_positive_rate() < 0.3, "{}: {s:?}", m.name());
    }
}
