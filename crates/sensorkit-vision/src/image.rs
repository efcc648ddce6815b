//! Grayscale images: an owned buffer [`Image`] and a borrowed [`ImageView`], for `u8` and `f32`.
//!
//! Pixels are stored row-major with a row stride (`stride ≥ width`), so a view can name a
//! sub-rectangle of a larger image without copying. `x` is the column and `y` the row, with
//! pixel centres at integer coordinates and (0, 0) the top-left pixel (INTERFACES.md).
//! A 0×0 image is valid and every detector returns an empty result for it.

use sensorkit_core::error::{Error, Result};

/// An owned grayscale image with pixels of type `T` (`u8` or `f32`), row-major.
#[derive(Clone, Debug, PartialEq)]
pub struct Image<T> {
    width: usize,
    height: usize,
    data: Vec<T>,
}

/// An 8-bit grayscale image.
pub type GrayImage = Image<u8>;
/// A floating-point grayscale image.
pub type GrayImageF32 = Image<f32>;

/// A borrowed, possibly strided, view of an image.
#[derive(Clone, Copy, Debug)]
pub struct ImageView<'a, T> {
    width: usize,
    height: usize,
    stride: usize,
    data: &'a [T],
}

impl<T: Copy + Default> Image<T> {
    /// A `width × height` image filled with `T::default()` (0).
    pub fn new(width: usize, height: usize) -> Self {
        Self { width, height, data: vec![T::default(); width * height] }
    }
}

impl<T: Copy> Image<T> {
    /// A `width × height` image filled with `value`.
    pub fn filled(width: usize, height: usize, value: T) -> Self {
        Self { width, height, data: vec![value; width * height] }
    }

    /// Wraps a row-major pixel buffer; fails unless `data.len() == width · height`.
    pub fn from_vec(width: usize, height: usize, data: Vec<T>) -> Result<Self> {
        if width.checked_mul(height) != Some(data.len()) {
            return Err(Error::invalid(format!("image buffer has {} pixels, expected {width} × {height}", data.len())));
        }
        Ok(Self { width, height, data })
    }

    /// An image whose pixel (x, y) is `f(x, y)`.
    pub fn from_fn(width: usize, height: usize, mut f: impl FnMut(usize, usize) -> T) -> Self {
        let mut data = Vec::with_capacity(width * height);
        for y in 0..height {
            for x in 0..width {
                data.push(f(x, y));
            }
        }
        Self { width, height, data }
    }

    /// Width in pixels (columns).
    pub fn width(&self) -> usize {
        self.width
    }

    /// Height in pixels (rows).
    pub fn height(&self) -> usize {
        self.height
    }

    /// True when the image has no pixels.
    pub fn is_empty(&self) -> bool {
        self.data.is_empty()
    }

    /// The pixels, row-major without padding.
    pub fn as_slice(&self) -> &[T] {
        &self.data
    }

    /// The pixels, mutable.
    pub fn as_mut_slice(&mut self) -> &mut [T] {
        &mut self.data
    }

    /// The pixel buffer, consumed.
    pub fn into_vec(self) -> Vec<T> {
        self.data
    }

    /// Row `y`.
    ///
    /// # Panics
    /// If `y ≥ height`.
    pub fn row(&self, y: usize) -> &[T] {
        &self.data[y * self.width..(y + 1) * self.width]
    }

    /// Row `y`, mutable.
    ///
    /// # Panics
    /// If `y ≥ height`.
    pub fn row_mut(&mut self, y: usize) -> &mut [T] {
        &mut self.data[y * self.width..(y + 1) * self.width]
    }

    /// The pixel at column `x`, row `y`, or `None` outside the image.
    pub fn get(&self, x: usize, y: usize) -> Option<T> {
        (x < self.width && y < self.height).then(|| self.data[y * self.width + x])
    }

    /// Sets the pixel at (x, y).
    ///
    /// # Panics
    /// If (x, y) is outside the image.
    pub fn set(&mut self, x: usize, y: usize, value: T) {
        assert!(x < self.width && y < self.height, "pixel ({x}, {y}) outside the image");
        self.data[y * self.width + x] = value;
    }

    /// A view of the whole image.
    pub fn view(&self) -> ImageView<'_, T> {
        ImageView { width: self.width, height: self.height, stride: self.width, data: &self.data }
    }

    /// A view of the rectangle with top-left (x, y) and the given size, or `None` when it does
    /// not fit inside the image.
    pub fn sub_view(&self, x: usize, y: usize, width: usize, height: usize) -> Option<ImageView<'_, T>> {
        self.view().sub_view(x, y, width, height)
    }

    /// The image with every pixel mapped through `f`.
    pub fn map<U: Copy>(&self, f: impl FnMut(T) -> U) -> Image<U> {
        Image { width: self.width, height: self.height, data: self.data.iter().copied().map(f).collect() }
    }
}

impl<'a, T: Copy> ImageView<'a, T> {
    /// A view over a strided buffer: row `y` starts at `y · stride`.
    pub fn from_slice(width: usize, height: usize, stride: usize, data: &'a [T]) -> Result<Self> {
        let needed =
            if height == 0 { Some(0) } else { stride.checked_mul(height - 1).and_then(|n| n.checked_add(width)) };
        if stride < width || needed.is_none_or(|n| n > data.len()) {
            return Err(Error::invalid(format!(
                "image view {width} × {height} with stride {stride} does not fit a buffer of {}",
                data.len()
            )));
        }
        Ok(Self { width, height, stride, data })
    }

    /// Width in pixels.
    pub fn width(&self) -> usize {
        self.width
    }

    /// Height in pixels.
    pub fn height(&self) -> usize {
        self.height
    }

    /// Elements between the starts of two rows.
    pub fn stride(&self) -> usize {
        self.stride
    }

    /// True when the view has no pixels.
    pub fn is_empty(&self) -> bool {
        self.width == 0 || self.height == 0
    }

    /// Row `y`.
    ///
    /// # Panics
    /// If `y ≥ height`.
    pub fn row(&self, y: usize) -> &'a [T] {
        assert!(y < self.height, "row {y} outside the image");
        &self.data[y * self.stride..y * self.stride + self.width]
    }

    /// The pixel at (x, y), or `None` outside the view.
    pub fn get(&self, x: usize, y: usize) -> Option<T> {
        (x < self.width && y < self.height).then(|| self.data[y * self.stride + x])
    }

    /// A sub-rectangle of this view, or `None` when it does not fit.
    pub fn sub_view(&self, x: usize, y: usize, width: usize, height: usize) -> Option<ImageView<'a, T>> {
        let fits = x.checked_add(width).is_some_and(|r| r <= self.width)
            && y.checked_add(height).is_some_and(|b| b <= self.height);
        if !fits {
            return None;
        }
        let start = if width == 0 || height == 0 { 0 } else { y * self.stride + x };
        let data = if width == 0 || height == 0 { &self.data[..0] } else { &self.data[start..] };
        Some(ImageView { width, height, stride: self.stride, data })
    }

    /// A contiguous owned copy.
    pub fn to_image(&self) -> Image<T> {
        let mut data = Vec::with_capacity(self.width * self.height);
        for y in 0..self.height {
            data.extend_from_slice(self.row(y));
        }
        Image { width: self.width, height: self.height, data }
    }
}

impl Image<u8> {
    /// The image as `f32` in 0…255.
    pub fn to_f32(&self) -> Image<f32> {
        self.map(f32::from)
    }
}

impl Image<f32> {
    /// The image rounded and saturated to `u8` (NaN becomes 0).
    pub fn to_u8(&self) -> Image<u8> {
        // `as` saturates and maps NaN to 0, which is the documented behaviour.
        self.map(|v| round_f32(v) as u8)
    }
}

/// Makes `v` hold at least `n` values, for a scratch buffer whose values are all written before
/// they are read: kept when it is long enough (never shrunk, so that a smaller image in between
/// does not make the next large one grow it again), otherwise replaced by a zeroed allocation,
/// which the allocator can hand out as fresh zero pages instead of filling it as `resize` does.
pub(crate) fn grow_scratch(v: &mut Vec<f32>, n: usize) {
    if v.len() < n {
        *v = vec![0.0; n];
    }
}

/// `v.floor()` without the library call of the baseline x86-64 target: truncate through an
/// integer and step down when that went up. The same value for every input, up to the sign of
/// a zero result; |v| ≥ 2²³, infinities and NaN come back unchanged.
#[inline]
pub(crate) fn floor_f32(v: f32) -> f32 {
    if !(v.abs() < 8_388_608.0) {
        return v;
    }
    let t = v as i32 as f32;
    t - f32::from(u8::from(t > v))
}

/// `v.round()` (half away from zero) without the library call that `f32::round` becomes on
/// the baseline x86-64 target (no SSE4.1 `roundss`): truncate through an integer, then step
/// by the exact remainder `v − trunc(v)`. The same value for every input, up to the sign of a
/// zero result; |v| ≥ 2²³ (already an integer), infinities and NaN come back unchanged.
#[inline]
pub(crate) fn round_f32(v: f32) -> f32 {
    if !(v.abs() < 8_388_608.0) {
        return v;
    }
    let t = v as i32 as f32;
    let f = v - t;
    // Branch-free: the remainder's side is data, and a mispredicted branch costs more than both steps.
    t + f32::from(u8::from(f >= 0.5)) - f32::from(u8::from(f <= -0.5))
}

/// OpenCV's gray conversion of one RGB pixel: `0.299 R + 0.587 G + 0.114 B`, rounded, computed
/// in fixed point as `cv::cvtColor(COLOR_RGB2GRAY)` does (weights 4899, 9617, 1868 over 2¹⁴).
pub fn rgb_to_gray(r: u8, g: u8, b: u8) -> u8 {
    let v = 4899 * u32::from(r) + 9617 * u32::from(g) + 1868 * u32::from(b);
    ((v + (1 << 13)) >> 14) as u8
}

#[cfg(test)]
mod tests {
    #[test]
    fn round_f32_and_floor_f32_are_f32_round_and_floor_on_halves_neighbours_and_extremes() {
        let mut values = vec![0.5f32, 1.5, 2.5, -0.5, -1.5, 0.49999997, -0.49999997, 8388607.5, 8388608.0, 1e30];
        values.extend([f32::INFINITY, f32::NEG_INFINITY, f32::MAX, f32::MIN_POSITIVE, 254.5, 255.49998]);
        let mut x = -300.0f32;
        while x < 300.0 {
            values.extend([x, f32::from_bits(x.to_bits() + 1), f32::from_bits(x.to_bits().saturating_sub(1))]);
            x += 0.125;
        }
        for v in values {
            assert_eq!(super::round_f32(v), v.round(), "{v}");
            assert_eq!(super::floor_f32(v), v.floor(), "{v}");
        }
        assert!(super::round_f32(f32::NAN).is_nan());
        assert!(super::floor_f32(f32::NAN).is_nan());
    }

    use super::*;

    #[test]
    fn views_index_the_right_pixels() {
        let img = Image::from_fn(5, 4, |x, y| (10 * y + x) as u8);
        assert_eq!(img.get(3, 2), Some(23));
        assert_eq!(img.get(5, 0), None);
        let v = img.sub_view(1, 1, 3, 2).unwrap();
        assert_eq!(v.row(1), &[21, 22, 23]);
        assert_eq!(v.to_image().as_slice(), &[11, 12, 13, 21, 22, 23]);
        assert!(img.sub_view(3, 0, 3, 1).is_none());
        assert!(img.sub_view(5, 4, 0, 0).unwrap().is_empty());
    }

    #[test]
    fn zero_sized_images_are_valid() {
        let img: GrayImage = Image::new(0, 0);
        assert!(img.is_empty());
        assert!(img.view().is_empty());
        assert!(Image::<u8>::from_vec(2, 2, vec![0; 3]).is_err());
        assert!(ImageView::from_slice(3, 2, 2, &[0u8; 8]).is_err());
    }

    #[test]
    fn gray_conversion_uses_opencv_weights() {
        assert_eq!(rgb_to_gray(255, 255, 255), 255);
        assert_eq!(rgb_to_gray(0, 0, 0), 0);
        // 0.299 · 100 + 0.587 · 150 + 0.114 · 200 = 140.75 → 141.
        assert_eq!(rgb_to_gray(100, 150, 200), 141);
        assert_eq!(rgb_to_gray(255, 0, 0), 76);
    }
}
