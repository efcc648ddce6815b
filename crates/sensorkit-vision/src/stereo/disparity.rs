//! The dense disparity result, input checks shared by the matchers, and the speckle filter.

use crate::{Image, ImageView};
use sensorkit_core::error::{Error, Result};

/// A dense disparity map of the left image, with counts of why pixels were left out.
#[derive(Clone, Debug, PartialEq)]
pub struct DisparityMap {
    /// Disparity `u_L − u_R` in pixels per left pixel; `+inf` where there is none.
    pub disparity: Image<f32>,
    /// Pixels with a finite disparity.
    pub valid_pixels: usize,
    /// Pixels without a complete matching window or any admissible disparity (image borders).
    pub border_pixels: usize,
    /// Pixels rejected by the uniqueness ratio.
    pub ambiguous_pixels: usize,
    /// Pixels rejected by the left-right check.
    pub inconsistent_pixels: usize,
    /// Pixels removed as speckles.
    pub speckle_pixels: usize,
}

impl DisparityMap {
    /// An all-invalid map of the given size.
    pub(super) fn empty(width: usize, height: usize) -> Self {
        Self {
            disparity: Image::filled(width, height, f32::INFINITY),
            valid_pixels: 0,
            border_pixels: width * height,
            ambiguous_pixels: 0,
            inconsistent_pixels: 0,
            speckle_pixels: 0,
        }
    }

    /// Fraction of pixels with a disparity (0 for an empty image).
    pub fn density(&self) -> f64 {
        let n = self.disparity.width() * self.disparity.height();
        if n == 0 {
            0.0
        } else {
            self.valid_pixels as f64 / n as f64
        }
    }

    pub(super) fn recount(&mut self) {
        self.valid_pixels = self.disparity.as_slice().iter().filter(|d| d.is_finite()).count();
    }
}

/// The matching cost of one pixel.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MatchingCost {
    /// Sum of absolute differences of OpenCV's x-Sobel pre-filter (cap 31), as `StereoBM`.
    Sad,
    /// Hamming distance of 5×5 census codes: robust to brightness and contrast changes.
    Census,
}

/// Checks the arguments every matcher shares (a pair, a disparity range and the speckle
/// filter's step); returns `Ok(false)` when the images are empty (an empty result, not an error).
pub(super) fn check_pair(
    left: &ImageView<'_, u8>,
    right: &ImageView<'_, u8>,
    max_disparity: usize,
    speckle_range: f32,
) -> Result<bool> {
    if !(speckle_range >= 0.0) {
        return Err(Error::invalid(format!("speckle range {speckle_range} must be ≥ 0")));
    }
    if (left.width(), left.height()) != (right.width(), right.height()) {
        return Err(Error::invalid(format!(
            "stereo pair sizes differ: left {}×{}, right {}×{}",
            left.width(),
            left.height(),
            right.width(),
            right.height()
        )));
    }
    if max_disparity == 0 {
        return Err(Error::invalid("max disparity is 0, expected at least 1"));
    }
    if max_disparity > 1024 {
        return Err(Error::invalid(format!("max disparity {max_disparity} exceeds the supported 1024")));
    }
    if left.is_empty() {
        return Ok(false);
    }
    if max_disparity > left.width() {
        return Err(Error::invalid(format!("max disparity {max_disparity} exceeds the image width {}", left.width())));
    }
    Ok(true)
}

/// Converts a floating-point image in 0…255 to 8 bits for matching; NaN or infinite pixels are
/// an error naming the first one.
pub fn gray_for_matching(img: ImageView<'_, f32>) -> Result<Image<u8>> {
    let mut out = Image::<u8>::new(img.width(), img.height());
    for y in 0..img.height() {
        for (x, (&v, o)) in img.row(y).iter().zip(out.row_mut(y)).enumerate() {
            if !v.is_finite() {
                return Err(Error::invalid(format!("image pixel ({x}, {y}) is {v}, expected a finite intensity")));
            }
            *o = v.round().clamp(0.0, 255.0) as u8;
        }
    }
    Ok(out)
}

/// Marks connected regions (4-neighbours whose disparities differ by ≤ `max_diff`) smaller
/// than `max_size` pixels as invalid; returns how many pixels it removed.
///
/// Small islands of disparity are usually mismatches in low texture or at occlusions.
pub fn filter_speckles(disp: &mut Image<f32>, max_size: usize, max_diff: f32) -> usize {
    let (w, h) = (disp.width(), disp.height());
    if max_size == 0 || w == 0 || h == 0 {
        return 0;
    }
    let data = disp.as_mut_slice();
    let mut label = vec![0u32; w * h];
    let mut stack = Vec::new();
    let mut members = Vec::new();
    let mut next = 1u32;
    let mut removed = 0;
    for start in 0..w * h {
        if label[start] != 0 || !data[start].is_finite() {
            continue;
        }
        label[start] = next;
        stack.push(start);
        members.clear();
        while let Some(p) = stack.pop() {
            members.push(p);
            let (x, y) = (p % w, p / w);
            let v = data[p];
            let mut visit = |q: usize| {
                if label[q] == 0 && data[q].is_finite() && (data[q] - v).abs() <= max_diff {
                    label[q] = next;
                    stack.push(q);
                }
            };
            if x > 0 {
                visit(p - 1);
            }
            if x + 1 < w {
                visit(p + 1);
            }
            if y > 0 {
                visit(p - w);
            }
            if y + 1 < h {
                visit(p + w);
            }
        }
        if members.len() < max_size {
            for &p in &members {
                data[p] = f32::INFINITY;
            }
            removed += members.len();
        }
        next += 1;
    }
    removed
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn speckles_smaller_than_the_window_are_removed() {
        let mut d = Image::from_fn(10, 10, |x, y| if (4..6).contains(&x) && (4..6).contains(&y) { 30.0 } else { 10.0 });
        let removed = filter_speckles(&mut d, 5, 1.0);
        assert_eq!(removed, 4);
        assert!(d.get(4, 4).unwrap().is_infinite());
        assert_eq!(d.get(0, 0), Some(10.0));
        // A tolerance spanning both levels keeps one region of 100 pixels.
        let mut d2 = Image::from_fn(10, 10, |x, _| x as f32 * 0.5);
        assert_eq!(filter_speckles(&mut d2, 50, 0.6), 0);
    }

    #[test]
    fn pair_checks_name_the_problem() {
        let a = Image::<u8>::new(10, 5);
        let b = Image::<u8>::new(9, 5);
        let e = check_pair(&a.view(), &b.view(), 4, 1.0).unwrap_err().to_string();
        assert!(e.contains("sizes differ"), "{e}");
        assert!(check_pair(&a.view(), &a.view(), 0, 1.0).unwrap_err().to_string().contains("is 0"));
        assert!(check_pair(&a.view(), &a.view(), 11, 1.0).unwrap_err().to_string().contains("width"));
        assert!(check_pair(&a.view(), &a.view(), 10, 1.0).unwrap());
        assert!(check_pair(&a.view(), &a.view(), 10, f32::NAN).unwrap_err().to_string().contains("speckle"));
        let e0 = Image::<u8>::new(0, 0);
        assert!(!check_pair(&e0.view(), &e0.view(), 4, 1.0).unwrap());
    }

    #[test]
    fn nan_pixels_in_float_images_are_refused() {
        let img = Image::from_vec(2, 1, vec![1.0, f32::NAN]).unwrap();
        let e = gray_for_matching(img.view()).unwrap_err().to_string();
        assert!(e.contains("(1, 0)"), "{e}");
        let ok = Image::from_vec(2, 1, vec![-3.0, 300.0]).unwrap();
        assert_eq!(gray_for_matching(ok.view()).unwrap().as_slice(), &[0, 255]);
    }
}
