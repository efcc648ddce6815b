//! Table-plane precision and recall on the mOSD Kinect clouds (per-point labels, table = 1–9),
//! printed as a Markdown table: `cargo run --release --example plane_evaluation [THRESHOLD]`.

use sensorkit::cloud::{extract_planes, PlaneExtractionParams};
use sensorkit::io::pcd::read_pcd;
use sensorkit::testdata::dataset;
use std::time::Instant;

fn main() -> Result<(), sensorkit::Error> {
    let Some(dir) = dataset("mosd-tabletop-segmentation") else { return Ok(()) };
    let threshold: f64 = std::env::args().nth(1).and_then(|s| s.parse().ok()).unwrap_or(0.01);
    let mut names: Vec<_> = std::fs::read_dir(&dir)
        .map_err(|e| sensorkit::Error::Io { path: dir.clone(), source: e })?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.to_string_lossy().ends_with(".pcd.gz"))
        .collect();
    names.sort();
    println!("threshold {threshold} m, largest plane, seed 0");
    println!("| cloud | valid points | table points | plane inliers | precision | recall | ms |");
    println!("|---|---|---|---|---|---|---|");
    for path in names {
        let cloud = read_pcd(&path)?;
        let labels = cloud.label.clone().unwrap_or_default();
        let params = PlaneExtractionParams { threshold, max_planes: 1, ..Default::default() };
        let start = Instant::now();
        let found = extract_planes(&cloud, &params)?;
        let ms = start.elapsed().as_secs_f64() * 1e3;
        let is_table = |i: usize| (1..=9).contains(&labels[i]);
        let table = (0..cloud.len()).filter(|&i| cloud.points[i][2].is_finite() && is_table(i)).count();
        let inliers = found.planes.first().map(|p| p.inliers.clone()).unwrap_or_default();
        let hit = inliers.iter().filter(|&&i| is_table(i)).count();
        let name = path.file_name().map(|n| n.to_string_lossy().replace(".ascii.pcd.gz", "")).unwrap_or_default();
        println!(
            "| {name} | {} | {table} | {} | {:.4} | {:.4} | {ms:.1} |",
            found.valid_points,
            inliers.len(),
            hit as f64 / inliers.len().max(1) as f64,
            hit as f64 / table.max(1) as f64
        );
    }
    Ok(())
}
