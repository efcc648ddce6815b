//! The BreezySLAM exp1 pipeline stage by stage, the least disturbed of N timed iterations (what a
//! free machine gives when the shared one is loaded):
//! `cargo run --release --example breezyslam_exp1_timing [N]` (add `--features parallel` for the
//! overlapped reader).

use sensorkit::io::{read_any_log, read_bytes, ReadOptions};
use sensorkit::odometry::{dead_reckon_log, DeadReckoningParams};
use sensorkit::testdata::dataset;
use std::time::Instant;

fn main() -> Result<(), sensorkit::Error> {
    let Some(dir) = dataset("mines-paristech-breezyslam") else { return Ok(()) };
    let path = dir.join("exp1.dat.gz");
    let n: usize = std::env::args().nth(1).and_then(|s| s.parse().ok()).unwrap_or(500).max(1);
    let mut times = [Vec::new(), Vec::new(), Vec::new()];
    for _ in 0..n {
        let a = Instant::now();
        let bytes = read_bytes(&path)?;
        let b = Instant::now();
        let log = read_any_log(&path, &ReadOptions::default())?;
        let c = Instant::now();
        let dr = dead_reckon_log(&log.records, &DeadReckoningParams::default())?;
        let d = Instant::now();
        std::hint::black_box((bytes.len(), dr.steps));
        for (t, (from, to)) in times.iter_mut().zip([(a, b), (b, c), (c, d)]) {
            t.push((to - from).as_secs_f64() * 1e3);
        }
    }
    for (name, t) in ["decompress (read_bytes)", "read (decompress + parse)", "integrate"].iter().zip(&mut times) {
        t.sort_by(f64::total_cmp);
        println!("{name}: min {:.3} ms, median {:.3} ms over {n}", t[0], t[t.len() / 2]);
    }
    Ok(())
}
