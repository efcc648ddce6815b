//! The keypoint type shared by every detector, in OpenCV's `KeyPoint` terms.

/// A detected point of interest.
///
/// `x` is the column and `y` the row, with pixel centres at integer coordinates. `size` is the
/// diameter of the meaningful neighbourhood in pixels, `angle` the orientation in degrees in
/// [0, 360) measured as OpenCV does (clockwise on screen, since y points down), or −1 when
/// the detector gives none; `octave` is the pyramid level (0 for single-scale detectors).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Keypoint {
    /// Column, pixels.
    pub x: f32,
    /// Row, pixels.
    pub y: f32,
    /// Detector response: larger is stronger.
    pub score: f32,
    /// Neighbourhood diameter, pixels.
    pub size: f32,
    /// Orientation in degrees, or −1 when there is none.
    pub angle: f32,
    /// Pyramid octave (0 for single-scale detectors).
    pub octave: i32,
}

impl Keypoint {
    /// A single-scale keypoint without orientation.
    pub fn new(x: f32, y: f32, score: f32, size: f32) -> Self {
        Self { x, y, score, size, angle: -1.0, octave: 0 }
    }
}

/// Sorts keypoints strongest first; equal scores keep their order (raster order for the
/// single-scale detectors), so the output is deterministic.
pub fn sort_strongest_first(keypoints: &mut [Keypoint]) {
    keypoints.sort_by(|a, b| b.score.total_cmp(&a.score));
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sorting_puts_the_strongest_first_and_keeps_ties_in_order() {
        let mut k = vec![Keypoint::new(0.0, 0.0, 1.0, 7.0), Keypoint::new(1.0, 0.0, 3.0, 7.0)];
        k.push(Keypoint::new(2.0, 0.0, 1.0, 7.0));
        sort_strongest_first(&mut k);
        let xs: Vec<f32> = k.iter().map(|p| p.x).collect();
        assert_eq!(xs, vec![1.0, 0.0, 2.0]);
    }
}
