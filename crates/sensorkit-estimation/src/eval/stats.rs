//! Summary statistics of error magnitudes.

/// Statistics of a list of error magnitudes (as `evo` reports them).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ErrorStats {
    /// `√(mean e²)`.
    pub rmse: f64,
    /// Mean.
    pub mean: f64,
    /// Median (mean of the two middle values for an even count).
    pub median: f64,
    /// Population standard deviation.
    pub std: f64,
    /// Smallest.
    pub min: f64,
    /// Largest.
    pub max: f64,
}

impl ErrorStats {
    /// The statistics of `errors`, or `None` when empty.
    pub fn of(errors: &[f64]) -> Option<Self> {
        if errors.is_empty() {
            return None;
        }
        let n = errors.len() as f64;
        let mean = errors.iter().sum::<f64>() / n;
        let rmse = (errors.iter().map(|e| e * e).sum::<f64>() / n).sqrt();
        let std = (errors.iter().map(|e| (e - mean).powi(2)).sum::<f64>() / n).sqrt();
        let mut sorted = errors.to_vec();
        sorted.sort_by(f64::total_cmp);
        let m = sorted.len() / 2;
        let median = if sorted.len() % 2 == 0 { 0.5 * (sorted[m - 1] + sorted[m]) } else { sorted[m] };
        Some(ErrorStats { rmse, mean, median, std, min: sorted[0], max: sorted[sorted.len() - 1] })
    }
}
