//! Bad stereo input gives a clear error or an empty result, never a panic: pairs whose sizes
//! differ, maximum disparities of 0 or beyond the width, degenerate rigs, NaN pixels, and every
//! image size from 0×0 to 20×20 (proptest).

use proptest::prelude::*;
use sensorkit::vision::stereo::{
    block_matching, depth_from_disparity, gray_for_matching, semi_global_matching, BlockMatchingParams, MatchingCost,
    SgmParams, SgmPaths, StereoRig,
};
use sensorkit::vision::Image;

proptest! {
    #![proptest_config(ProptestConfig { cases: 300, ..ProptestConfig::default() })]
    #[test]
    fn every_small_size_and_disparity_gives_a_result_or_an_error(
        w in 0usize..=20, h in 0usize..=20, ndisp in 0usize..=24, block in 1usize..=9, seed in any::<u64>(),
        census in any::<bool>(), eight in any::<bool>(), wr in 0usize..=20,
    ) {
        let px = |x: usize, y: usize| (seed.wrapping_mul(31).wrapping_add((x * 7 + y * 13) as u64) % 251) as u8;
        let left = Image::from_fn(w, h, px);
        let right = Image::from_fn(if wr % 5 == 0 { wr } else { w }, h, |x, y| px(x + 1, y));
        let bm = BlockMatchingParams {
            max_disparity: ndisp,
            block_size: block,
            cost: if census { MatchingCost::Census } else { MatchingCost::Sad },
            ..Default::default()
        };
        let sgm = SgmParams { max_disparity: ndisp, paths: if eight { SgmPaths::Eight } else { SgmPaths::Five }, ..Default::default() };
        for result in [block_matching(left.view(), right.view(), &bm), semi_global_matching(left.view(), right.view(), &sgm)] {
            match result {
                Ok(map) => {
                    prop_assert_eq!((map.disparity.width(), map.disparity.height()), (w, h));
                    prop_assert!(map.disparity.as_slice().iter().all(|d| d.is_infinite() || (*d >= 0.0 && *d < ndisp as f32)));
                }
                Err(e) => prop_assert!(!e.to_string().is_empty()),
            }
        }
    }
}

#[test]
fn sizes_that_differ_and_bad_disparity_ranges_are_clear_errors() {
    let a = Image::<u8>::new(32, 16);
    let b = Image::<u8>::new(31, 16);
    let e =
        semi_global_matching(a.view(), b.view(), &SgmParams { max_disparity: 8, ..Default::default() }).unwrap_err();
    assert!(e.to_string().contains("sizes differ"), "{e}");
    let e = block_matching(a.view(), a.view(), &BlockMatchingParams { max_disparity: 0, ..Default::default() })
        .unwrap_err();
    assert!(e.to_string().contains("max disparity is 0"), "{e}");
    let e =
        semi_global_matching(a.view(), a.view(), &SgmParams { max_disparity: 33, ..Default::default() }).unwrap_err();
    assert!(e.to_string().contains("width"), "{e}");
    let empty = Image::<u8>::new(0, 0);
    let m = semi_global_matching(empty.view(), empty.view(), &SgmParams::default()).unwrap();
    assert_eq!(m.valid_pixels, 0);
}

#[test]
fn zero_or_negative_baselines_and_nan_pixels_are_refused() {
    assert!(StereoRig::new(500.0, 320.0, 240.0, 0.0).is_err());
    assert!(StereoRig::new(500.0, 320.0, 240.0, -0.5).is_err());
    let rig = StereoRig::new(500.0, 320.0, 240.0, 0.1).unwrap();
    let bad = StereoRig { baseline: -0.1, ..rig };
    let disp = Image::from_vec(2, 1, vec![10.0, f32::NAN]).unwrap();
    assert!(depth_from_disparity(&disp, &bad, 0.5).is_err());
    let dm = depth_from_disparity(&disp, &rig, 0.5).unwrap();
    assert!(dm.depth.as_slice()[1].is_infinite(), "NaN disparity is an invalid pixel");
    let img = Image::from_vec(3, 1, vec![1.0, f32::NAN, 2.0]).unwrap();
    assert!(gray_for_matching(img.view()).unwrap_err().to_string().contains("(1, 0)"));
}
