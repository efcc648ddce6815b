//! Hough-transform line extraction (placeholder until the generic accumulator lands).

use super::prepare::Prepared;
use super::LineExtractionParams;

/// Hough line options.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HoughLineParams {
    /// ρ cell size (m). Default 0.01 m.
    pub rho_resolution: f64,
    /// α cell size (rad). Default 0.9°.
    pub alpha_resolution: f64,
}

impl Default for HoughLineParams {
    fn default() -> Self {
        HoughLineParams { rho_resolution: 0.01, alpha_resolution: 0.9f64.to_radians() }
    }
}

/// The candidate point sets of the Hough transform.
pub fn candidates(_prep: &Prepared, _params: &LineExtractionParams) -> Vec<Vec<usize>> {
    Vec::new()
}
