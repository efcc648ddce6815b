//! Every corner and keypoint detector on every image size from 0×0 to 20×20, on constant
//! images and on out-of-range parameters: no panic, empty in → empty out, bad parameters → errors.

use proptest::prelude::*;
use sensorkit::vision::{
    corner_response, fast, good_features_to_track, orb, refine_corners, sift, CornerMeasure, CornerResponseParams,
    FastParams, GoodFeaturesParams, GrayImage, Keypoint, OrbParams, SiftParams, SubPixParams,
};

/// Every detector on one image; each must succeed with default parameters.
fn all_detectors(img: &GrayImage) -> Vec<(&'static str, Vec<Keypoint>)> {
    let v = img.view();
    let mut out = vec![
        ("fast9", fast(v, &FastParams::default()).unwrap()),
        ("fast12", fast(v, &FastParams { arc_length: 12, ..FastParams::default() }).unwrap()),
        ("shi-tomasi", good_features_to_track(v, &GoodFeaturesParams::default()).unwrap()),
        ("harris", good_features_to_track(v, &GoodFeaturesParams::harris()).unwrap()),
    ];
    for block in [1, 5] {
        let r = corner_response(v, &CornerResponseParams { block_size: block, ..Default::default() }).unwrap();
        assert_eq!((r.width(), r.height()), (img.width(), img.height()));
        assert!(r.as_slice().iter().all(|x| x.is_finite()));
    }
    let st = good_features_to_track(v, &GoodFeaturesParams::default()).unwrap();
    let xy: Vec<[f32; 2]> = st.iter().map(|k| [k.x, k.y]).collect();
    let refined = refine_corners(v, &xy, &SubPixParams::default()).unwrap();
    assert_eq!(refined.len(), xy.len());
    out.extend(extra_detectors(img));
    out
}

fn extra_detectors(img: &GrayImage) -> Vec<(&'static str, Vec<Keypoint>)> {
    let o = orb(img.view(), &OrbParams::default()).unwrap();
    assert_eq!(o.descriptors.len(), o.keypoints.len());
    let s = sift(img.view(), &SiftParams::default()).unwrap();
    assert_eq!(s.descriptors.len(), s.keypoints.len());
    vec![("orb", o.keypoints), ("sift", s.keypoints)]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 200, ..ProptestConfig::default() })]

    #[test]
    fn detectors_never_panic_on_small_images(w in 0usize..=20, h in 0usize..=20, seed in any::<u64>()) {
        let mut state = seed | 1;
        let img = GrayImage::from_fn(w, h, |_, _| {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 56) as u8
        });
        for (name, kps) in all_detectors(&img) {
            for k in &kps {
                prop_assert!(k.x >= 0.0 && k.y >= 0.0 && k.x < w as f32 && k.y < h as f32, "{name}: {k:?} outside {w}×{h}");
            }
        }
    }
}

#[test]
fn every_size_from_0_to_20_and_constant_images_give_no_keypoints() {
    for w in 0..=20 {
        for h in 0..=20 {
            for value in [0u8, 128, 255] {
                let img = GrayImage::filled(w, h, value);
                for (name, kps) in all_detectors(&img) {
                    assert!(kps.is_empty(), "{name} found {} keypoints on a constant {w}×{h} image", kps.len());
                }
            }
        }
    }
}

#[test]
fn an_empty_image_gives_empty_output() {
    let img = GrayImage::new(0, 0);
    for (name, kps) in all_detectors(&img) {
        assert!(kps.is_empty(), "{name}");
    }
    assert!(refine_corners(img.view(), &[[1.0, 1.0]], &SubPixParams::default()).is_ok());
}

#[test]
fn out_of_range_parameters_are_errors_even_on_empty_images() {
    for img in [GrayImage::new(0, 0), GrayImage::filled(30, 30, 9)] {
        let v = img.view();
        assert!(fast(v, &FastParams { threshold: -1, ..FastParams::default() }).is_err());
        let quality = GoodFeaturesParams { quality_level: 1.01, ..GoodFeaturesParams::default() };
        assert!(good_features_to_track(v, &quality).is_err());
        let even =
            CornerResponseParams { block_size: 4, measure: CornerMeasure::Harris { k: 0.04 }, ..Default::default() };
        assert!(corner_response(v, &even).is_err());
        assert!(
            good_features_to_track(v, &GoodFeaturesParams { response: even, ..GoodFeaturesParams::default() }).is_err()
        );
        let negative = GoodFeaturesParams { min_distance: -3.0, ..GoodFeaturesParams::default() };
        assert!(good_features_to_track(v, &negative).is_err());
        assert!(orb(v, &OrbParams { fast_threshold: -1, ..OrbParams::default() }).is_err());
        assert!(sift(v, &SiftParams { contrast_threshold: -0.5, ..SiftParams::default() }).is_err());
    }
}
