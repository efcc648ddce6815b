//! The table of a beam's arc directions, shared by the returns of one beam width and step.

use super::arc_lanes::LANES;
use super::arc_vote::{arc_sampling, ArcSampling};

/// The unit directions of a beam's arc samples in the sensor frame, `(cos θ_k, sin θ_k)`,
/// computed once per beam width and step and shared by every return that has them.
///
/// A sample's direction in the grid frame is the sensor's heading h rotated by θ_k,
/// `(cos h cos θ_k − sin h sin θ_k, sin h cos θ_k + cos h sin θ_k)`: one rotation per
/// return, then two products per sample and no recurrence, so the samples are independent
/// (the loops vectorize) and the rounding does not grow along the arc. The columns are padded
/// to a multiple of the vector width with direction (0, 0) (the padding's cells are computed
/// and never voted).
#[derive(Debug, Clone, PartialEq)]
pub struct ArcTable {
    /// The sampling the table was built for.
    pub sampling: ArcSampling,
    /// The beam width and step it was built from (the cache key).
    pub(crate) key: (f64, f64),
    /// cos θ_k.
    pub(crate) cos: Vec<f64>,
    /// sin θ_k.
    pub(crate) sin: Vec<f64>,
    /// k as a float (exact), so that a vectorized loop needs no integer-to-float conversion.
    pub(crate) index: Vec<f64>,
}

impl ArcTable {
    /// The table of a beam of width `beam_width` sampled at about `arc_step` ([`arc_sampling`]).
    pub fn new(beam_width: f64, arc_step: f64) -> Self {
        let sampling = arc_sampling(beam_width, arc_step);
        let padded = sampling.count.div_ceil(LANES) * LANES;
        let direction = |k: usize| {
            if k < sampling.count {
                (sampling.first + k as f64 * sampling.step).sin_cos()
            } else {
                (0.0, 0.0)
            }
        };
        let (sin, cos) = (0..padded).map(direction).unzip();
        let index = (0..padded).map(|k| k as f64).collect();
        ArcTable { sampling, key: (beam_width, arc_step), cos, sin, index }
    }

    /// Whether the table is the one of `beam_width` and `arc_step` (bit for bit).
    #[inline(always)]
    fn fits(&self, beam_width: f64, arc_step: f64) -> bool {
        self.key.0.to_bits() == beam_width.to_bits() && self.key.1.to_bits() == arc_step.to_bits()
    }

    /// Rebuilds the table unless it already fits.
    #[inline(always)]
    pub(crate) fn refit(&mut self, beam_width: f64, arc_step: f64) {
        if !self.fits(beam_width, arc_step) {
            self.rebuild(beam_width, arc_step);
        }
    }

    #[cold]
    fn rebuild(&mut self, beam_width: f64, arc_step: f64) {
        *self = ArcTable::new(beam_width, arc_step);
    }
}
