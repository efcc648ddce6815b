//! The voxel grid's test reference, shared by the crate's unit tests and the real-data test of
//! the facade (which includes this file through `#[path]`).

/// The voxel grid as a plain hash map of cells in first-met order: cells `⌊x · (1/leaf)⌋` per
/// axis, f64 sums in input order, points without a cell (non-finite, beyond ±2⁶² cells) skipped.
pub(crate) fn plain_voxel_grid(points: &[[f32; 3]], leaf: f64) -> Vec<[f32; 3]> {
    let inv = 1.0 / leaf;
    let mut order: Vec<[i64; 3]> = Vec::new();
    let mut sums: std::collections::HashMap<[i64; 3], [f64; 4]> = std::collections::HashMap::new();
    for p in points.iter().filter(|p| p.iter().all(|v| v.is_finite() && (f64::from(*v) * inv).abs() < 4.6e18)) {
        let key = p.map(|v| (f64::from(v) * inv).floor() as i64);
        let acc = sums.entry(key).or_insert_with(|| {
            order.push(key);
            [0.0; 4]
        });
        for k in 0..3 {
            acc[k] += f64::from(p[k]);
        }
        acc[3] += 1.0;
    }
    order
        .iter()
        .map(|k| {
            let a = sums[k];
            [(a[0] / a[3]) as f32, (a[1] / a[3]) as f32, (a[2] / a[3]) as f32]
        })
        .collect()
}
