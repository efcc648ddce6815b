//! Writes the seeded office-room scans of the line-extraction benchmark as a JSON Lines log:
//! per scan a `truth` pose and a `scan` (722 beams over 180°, σ = 1 cm, 5% spurious returns).
//!
//! ```text
//! cargo run --release -p sensorkit --example laser_office_log -- office.jsonl 1000 2026
//! sensorkit lines office.jsonl --evaluate --scenario office-room
//! ```

use rand::SeedableRng;
use sensorkit::geometry::Pose2;
use sensorkit::laser::simulate::{simulate_scan, LaserSimParams};
use sensorkit::laser::{LaserPreset, LmsStep};
use sensorkit::log::{Record, Stamped};
use sensorkit::sim::{office_room, office_room_poses};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let out = args.get(1).ok_or("usage: laser_office_log OUT.jsonl [SCANS] [SEED]")?;
    let scans: usize = args.get(2).map_or(Ok(1000), |s| s.parse())?;
    let seed: u64 = args.get(3).map_or(Ok(2026), |s| s.parse())?;
    let preset = LaserPreset::sick_lms200(LmsStep::HalfDegree).with_beams(722);
    let sim = LaserSimParams { range_sigma: Some(0.01), quantization: Some(0.0), miss_rate: 0.0, spurious_rate: 0.05 };
    let walls = office_room().segments();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let mut records = Vec::with_capacity(2 * scans);
    for (k, pose) in office_room_poses(scans, seed).iter().enumerate() {
        let t = k as f64 * 0.1;
        let s = simulate_scan(&walls, &preset, pose, &Pose2::identity(), &sim, &mut rng);
        records.push(Stamped::new(t, Record::Truth { pose: *pose }));
        records.push(Stamped::new(t, Record::Scan(s.scan)));
    }
    sensorkit::io::jsonl::write_log(std::path::Path::new(out), &records)?;
    println!("wrote {} scans to {out}", scans);
    Ok(())
}
