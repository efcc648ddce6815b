//! The dense-stereo workload, shared by `benches/stereo.rs` and `examples/kernel_timing.rs`
//! (each includes this file with `#[path]`).

use rand::{Rng, SeedableRng};
use rand_distr::{Distribution, Normal};
use sensorkit::vision::Image;

/// A 640×480 random-dot pair: a seeded, lightly smoothed random texture shifted by a
/// piecewise-constant disparity of 12…40 px (background, a floor ramp by rows, two boxes), with
/// noise σ = 2.
pub fn pair() -> (Image<u8>, Image<u8>) {
    let (w, h, pad) = (640usize, 480usize, 48usize);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(0);
    let tw = w + pad + 2;
    let raw: Vec<f32> = (0..tw * h).map(|_| rng.random::<u8>() as f32).collect();
    let tex = |x: usize, y: usize| 0.25 * raw[y * tw + x] + 0.5 * raw[y * tw + x + 1] + 0.25 * raw[y * tw + x + 2];
    let disp = |x: usize, y: usize| -> usize {
        if (100..250).contains(&y) && (80..260).contains(&x) {
            30
        } else if (180..330).contains(&y) && (380..560).contains(&x) {
            40
        } else if y as f64 > 0.55 * h as f64 {
            12 + ((y as f64 - 0.55 * h as f64) / (0.45 * h as f64) * 28.0) as usize
        } else {
            12
        }
    };
    let noise = Normal::new(0.0f32, 2.0).expect("σ = 2 is a valid normal");
    let mut n = |v: f32| (v + noise.sample(&mut rng)).clamp(0.0, 255.0) as u8;
    let left = Image::from_fn(w, h, |x, y| n(tex(x + pad - disp(x, y), y)));
    let right = Image::from_fn(w, h, |x, y| n(tex(x + pad, y)));
    (left, right)
}
