//! The lines of an edge image in one call: Hough lines (OpenCV's `HoughLines`) or segments
//! (`HoughLinesP`), and optionally the near-vertical lines as bearings of a calibrated camera
//! ([`vertical_edges`]), with their overlay colours.

use crate::{
    hough_lines, hough_segments, vertical_edges, HoughLinesParams, HoughSegmentsParams, ImageLine, ImageSegment,
    ImageView, PinholeCamera, RgbCanvas, VerticalEdge, VerticalEdgeParams,
};
use sensorkit_core::error::Result;

/// Which Hough transform [`find_image_lines`] runs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum HoughQuery {
    /// Infinite lines `x cos θ + y sin θ = ρ` ([`hough_lines()`]).
    Lines(HoughLinesParams),
    /// Segments ([`hough_segments()`]).
    Segments(HoughSegmentsParams),
}

/// What the Hough transform of a [`HoughQuery`] found.
#[derive(Debug, Clone, PartialEq)]
pub enum HoughFound {
    /// Lines, most votes first.
    Lines(Vec<ImageLine>),
    /// Segments, in the order they were found.
    Segments(Vec<ImageSegment>),
}

/// The lines of an edge image.
#[derive(Debug, Clone, PartialEq)]
pub struct ImageLines {
    /// The Hough lines or segments.
    pub hough: HoughFound,
    /// The near-vertical lines as bearings, when a camera was given.
    pub bearings: Option<Vec<VerticalEdge>>,
}

/// Runs `hough` on the binary edge image `edges` (non-zero = edge) and, with `vertical`, finds
/// the near-vertical lines as bearings of that camera. The vertical parameters are checked
/// before any vote is cast.
///
/// # Errors
/// `InvalidInput` for out-of-range parameters of either transform.
pub fn find_image_lines(
    edges: ImageView<'_, u8>,
    hough: &HoughQuery,
    vertical: Option<(&PinholeCamera, &VerticalEdgeParams)>,
) -> Result<ImageLines> {
    if let Some((_, params)) = vertical {
        params.validate()?;
    }
    let hough = match hough {
        HoughQuery::Lines(p) => HoughFound::Lines(hough_lines(edges, p)?.lines),
        HoughQuery::Segments(p) => HoughFound::Segments(hough_segments(edges, p)?.segments),
    };
    let bearings = match vertical {
        Some((camera, params)) => Some(vertical_edges(edges, camera, params)?.edges),
        None => None,
    };
    Ok(ImageLines { hough, bearings })
}

impl ImageLines {
    /// Draws the result: lines (1 px) or segments (2 px) in green, bearings' polylines (2 px) in
    /// magenta.
    pub fn draw(&self, canvas: &mut RgbCanvas) {
        match &self.hough {
            HoughFound::Lines(lines) => canvas.mark_lines(lines, [40, 255, 40], 1),
            HoughFound::Segments(segments) => canvas.mark_segments(segments, [40, 255, 40], 2),
        }
        if let Some(b) = &self.bearings {
            canvas.mark_vertical_edges(b, [255, 60, 200], 2);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::GrayImage;

    /// A 64 × 48 edge image with one vertical line at column 20 and one horizontal at row 30.
    fn cross() -> GrayImage {
        let mut img = GrayImage::filled(64, 48, 0);
        for y in 0..48 {
            img.set(20, y, 255);
        }
        for x in 0..64 {
            img.set(x, 30, 255);
        }
        img
    }

    #[test]
    fn lines_segments_and_bearings_are_those_of_the_separate_calls() {
        let img = cross();
        let lines = HoughLinesParams { threshold: 30, ..Default::default() };
        let found = find_image_lines(img.view(), &HoughQuery::Lines(lines), None).unwrap();
        assert_eq!(found.hough, HoughFound::Lines(hough_lines(img.view(), &lines).unwrap().lines));
        let HoughFound::Lines(l) = &found.hough else { panic!("lines asked for") };
        // The two lines come first, with all their pixels' votes (side cells of the long line follow).
        let pi_2 = std::f64::consts::FRAC_PI_2;
        assert!(l[0].votes == 64 && l[0].rho == 30.0 && (l[0].theta - pi_2).abs() < 1e-6, "{l:?}");
        assert!(l[1].votes == 48 && l[1].rho == 20.0 && l[1].theta == 0.0, "{l:?}");
        assert!(found.bearings.is_none());

        let segments = HoughSegmentsParams { threshold: 20, ..Default::default() };
        let found = find_image_lines(img.view(), &HoughQuery::Segments(segments), None).unwrap();
        assert_eq!(found.hough, HoughFound::Segments(hough_segments(img.view(), &segments).unwrap().segments));

        let camera = PinholeCamera::new(50.0, 50.0, 32.0, 24.0, [0.0; 5]).unwrap();
        let vp = VerticalEdgeParams { threshold: 30, ..Default::default() };
        let found = find_image_lines(img.view(), &HoughQuery::Lines(lines), Some((&camera, &vp))).unwrap();
        let want = vertical_edges(img.view(), &camera, &vp).unwrap().edges;
        assert_eq!(want.len(), 1, "{want:?}");
        assert_eq!(found.bearings.as_deref(), Some(&want[..]));
        // Column 20 is 12 px left of the principal point: a bearing of atan(12 / 50) to the left.
        assert!((want[0].bearing - (12.0f64 / 50.0).atan()).abs() < 0.02, "{:?}", want[0]);

        let mut canvas = RgbCanvas::from_gray(img.view(), 0.6);
        found.draw(&mut canvas);
    }

    #[test]
    fn bad_vertical_parameters_are_refused_before_the_vote() {
        let img = cross();
        let camera = PinholeCamera::new(50.0, 50.0, 32.0, 24.0, [0.0; 5]).unwrap();
        let vp = VerticalEdgeParams { max_tilt: -1.0, ..Default::default() };
        let q = HoughQuery::Lines(HoughLinesParams::default());
        assert!(find_image_lines(img.view(), &q, Some((&camera, &vp))).is_err());
        let bad = HoughQuery::Segments(HoughSegmentsParams { threshold: 0, ..Default::default() });
        assert!(find_image_lines(img.view(), &bad, None).is_err());
    }
}
