//! Sequential RANSAC line extraction (placeholder until the generic engine lands).

use super::prepare::Prepared;
use super::LineExtractionParams;

/// RANSAC line options.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RansacLineParams {
    /// Acceptable probability z of missing a line. Default 0.01.
    pub failure_probability: f64,
    /// Assumed inlier fraction w for the trial count t = ⌈log z / log(1 − w²)⌉. Default 0.1.
    pub inlier_fraction: f64,
    /// Upper bound on trials per line. Default 1000.
    pub max_trials: usize,
    /// Seed of the sampler. Default 0.
    pub seed: u64,
}

impl Default for RansacLineParams {
    fn default() -> Self {
        RansacLineParams { failure_probability: 0.01, inlier_fraction: 0.1, max_trials: 1000, seed: 0 }
    }
}

/// The candidate point sets of sequential RANSAC.
pub fn candidates(_prep: &Prepared, _params: &LineExtractionParams) -> Vec<Vec<usize>> {
    Vec::new()
}
