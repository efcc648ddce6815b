//! One entry point for the keypoint detectors: a [`Detector`] value carries the chosen detector
//! with its parameters, and [`detect_keypoints`] runs it.
//!
//! Commands, examples and pipelines that let the user pick a detector by name go through here
//! instead of each matching over the five detectors; descriptors come back tagged by kind, so
//! that matching picks the right distance ([`match_descriptors`]).

use crate::{
    fast, good_features_to_track, match_binary_descriptors, match_float_descriptors, orb, refine_corners, sift_with,
    CornerMeasure, DescriptorMatch, FastParams, GoodFeaturesParams, ImageView, Keypoint, OrbParams, SiftParams,
    SiftWorkspace, SubPixParams,
};
use sensorkit_core::error::{Error, Result};

/// The detectors by name, as OpenCV names them.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DetectorKind {
    /// `goodFeaturesToTrack` with the Harris measure.
    Harris,
    /// `goodFeaturesToTrack` with the minimum-eigenvalue measure.
    ShiTomasi,
    /// FAST with non-maximum suppression.
    Fast,
    /// Oriented FAST and rotated BRIEF.
    Orb,
    /// SIFT.
    Sift,
}

impl DetectorKind {
    /// The names [`DetectorKind::from_name`] accepts, in order.
    pub const NAMES: [&'static str; 5] = ["harris", "shi-tomasi", "fast", "orb", "sift"];

    /// The kind of a name of [`DetectorKind::NAMES`].
    pub fn from_name(name: &str) -> Option<Self> {
        use DetectorKind::*;
        [Harris, ShiTomasi, Fast, Orb, Sift].into_iter().find(|k| k.name() == name)
    }

    /// The name (`shi-tomasi`, …).
    pub fn name(self) -> &'static str {
        Self::NAMES[self as usize]
    }

    /// Whether the detector computes descriptors (ORB and SIFT).
    pub fn has_descriptors(self) -> bool {
        matches!(self, DetectorKind::Orb | DetectorKind::Sift)
    }
}

/// A detector with its parameters.
#[derive(Debug, Clone, PartialEq)]
pub enum Detector {
    /// `goodFeaturesToTrack` (the measure is in `params.response`), each corner refined to
    /// sub-pixel when `subpix` is given.
    GoodFeatures {
        /// Detection parameters.
        params: GoodFeaturesParams,
        /// Sub-pixel refinement, if wanted.
        subpix: Option<SubPixParams>,
    },
    /// FAST, keeping the `max` strongest keypoints (all when `None` or 0).
    Fast {
        /// Detection parameters.
        params: FastParams,
        /// At most this many keypoints.
        max: Option<usize>,
    },
    /// ORB with descriptors.
    Orb(OrbParams),
    /// SIFT with descriptors.
    Sift(SiftParams),
}

impl Detector {
    /// The detector of `kind` with OpenCV's defaults (Harris k = 0.04).
    pub fn with_defaults(kind: DetectorKind) -> Self {
        let good = |params| Detector::GoodFeatures { params, subpix: None };
        match kind {
            DetectorKind::Harris => good(GoodFeaturesParams::harris()),
            DetectorKind::ShiTomasi => good(GoodFeaturesParams::default()),
            DetectorKind::Fast => Detector::Fast { params: FastParams::default(), max: None },
            DetectorKind::Orb => Detector::Orb(OrbParams::default()),
            DetectorKind::Sift => Detector::Sift(SiftParams::default()),
        }
    }
}

/// Changes to a detector's defaults, as a command line gives them; `None` keeps the default,
/// and an option the detector does not have is ignored.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct DetectorOptions {
    /// At most this many keypoints (`goodFeaturesToTrack`'s `max_corners`, ORB's and SIFT's
    /// `max_features`, FAST's `max`).
    pub max: Option<usize>,
    /// `goodFeaturesToTrack` quality level.
    pub quality: Option<f64>,
    /// `goodFeaturesToTrack` minimum distance (pixels).
    pub min_distance: Option<f64>,
    /// Corner window of `goodFeaturesToTrack` (odd).
    pub block_size: Option<usize>,
    /// Harris k.
    pub k: Option<f64>,
    /// FAST and ORB intensity threshold (an integer), SIFT contrast threshold.
    pub threshold: Option<f64>,
    /// FAST arc length.
    pub arc: Option<usize>,
    /// Sub-pixel refinement of `goodFeaturesToTrack` corners on a (2W+1)² window.
    pub subpix: Option<usize>,
}

impl Detector {
    /// The detector of `kind` with OpenCV's defaults changed by `options`. Values are not
    /// checked here; the detectors refuse out-of-range ones when they run.
    pub fn with_options(kind: DetectorKind, options: &DetectorOptions) -> Self {
        let o = options;
        let mut d = Detector::with_defaults(kind);
        match &mut d {
            Detector::GoodFeatures { params, subpix } => {
                params.max_corners = o.max.unwrap_or(params.max_corners);
                params.quality_level = o.quality.unwrap_or(params.quality_level);
                params.min_distance = o.min_distance.unwrap_or(params.min_distance);
                params.response.block_size = o.block_size.unwrap_or(params.response.block_size);
                if let (CornerMeasure::Harris { k }, Some(new_k)) = (&mut params.response.measure, o.k) {
                    *k = new_k;
                }
                *subpix = o.subpix.map(|half_window| SubPixParams { half_window, ..SubPixParams::default() });
            }
            Detector::Fast { params, max } => {
                params.threshold = o.threshold.map_or(params.threshold, |t| t as i32);
                params.arc_length = o.arc.unwrap_or(params.arc_length);
                *max = o.max;
            }
            Detector::Orb(p) => {
                p.max_features = o.max.unwrap_or(p.max_features);
                p.fast_threshold = o.threshold.map_or(p.fast_threshold, |t| t as i32);
            }
            Detector::Sift(p) => {
                p.max_features = o.max.unwrap_or(p.max_features);
                p.contrast_threshold = o.threshold.unwrap_or(p.contrast_threshold);
            }
        }
        d
    }
}

/// Descriptors of one image, one per keypoint.
#[derive(Debug, Clone, PartialEq)]
pub enum Descriptors {
    /// ORB's 256-bit strings, compared by Hamming distance.
    Binary(Vec<[u8; 32]>),
    /// SIFT's 128 floats, compared by Euclidean distance.
    Float(Vec<[f32; 128]>),
}

/// What [`detect_keypoints`] found.
#[derive(Debug, Clone, PartialEq)]
pub struct Detection {
    /// The keypoints, strongest first.
    pub keypoints: Vec<Keypoint>,
    /// `descriptors[i]` describes `keypoints[i]`, for detectors that have them.
    pub descriptors: Option<Descriptors>,
}

/// Runs `detector` on `image`.
///
/// ```
/// use sensorkit::vision::{detect_keypoints, Detector, DetectorKind, GrayImage};
/// let mut img = GrayImage::filled(40, 40, 0);
/// for y in 10..30 {
///     for x in 10..30 {
///         img.set(x, y, 255);
///     }
/// }
/// let found = detect_keypoints(img.view(), &Detector::with_defaults(DetectorKind::ShiTomasi)).unwrap();
/// assert!(found.keypoints.len() >= 4); // the square's corners
/// assert!(found.descriptors.is_none());
/// ```
pub fn detect_keypoints(image: ImageView<'_, u8>, detector: &Detector) -> Result<Detection> {
    detect_keypoints_with(image, detector, &mut DetectorWorkspace::default())
}

/// The buffers that [`detect_keypoints_with`] keeps across images (SIFT's pyramid and scratch),
/// so that a loop over images allocates them once.
#[derive(Default)]
pub struct DetectorWorkspace {
    sift: SiftWorkspace,
}

/// [`detect_keypoints`] with the buffers of `workspace`; the same result.
///
/// # Errors
/// As [`detect_keypoints`].
pub fn detect_keypoints_with(
    image: ImageView<'_, u8>,
    detector: &Detector,
    workspace: &mut DetectorWorkspace,
) -> Result<Detection> {
    let (keypoints, descriptors) = match detector {
        Detector::GoodFeatures { params, subpix } => {
            let mut kps = good_features_to_track(image, params)?;
            if let Some(subpix) = subpix {
                let xy: Vec<[f32; 2]> = kps.iter().map(|k| [k.x, k.y]).collect();
                for (k, r) in kps.iter_mut().zip(refine_corners(image, &xy, subpix)?) {
                    (k.x, k.y) = (r[0], r[1]);
                }
            }
            (kps, None)
        }
        Detector::Fast { params, max } => {
            let mut kps = fast(image, params)?;
            if let Some(m) = max.filter(|&m| m > 0) {
                kps.truncate(m);
            }
            (kps, None)
        }
        Detector::Orb(params) => {
            let f = orb(image, params)?;
            (f.keypoints, Some(Descriptors::Binary(f.descriptors)))
        }
        Detector::Sift(params) => {
            let f = sift_with(image, params, &mut workspace.sift)?;
            (f.keypoints, Some(Descriptors::Float(f.descriptors)))
        }
    };
    Ok(Detection { keypoints, descriptors })
}

/// Ratio-test matches from `a` to `b` with the distance of their kind; descriptors of different
/// kinds are [`Error::InvalidInput`].
pub fn match_descriptors(a: &Descriptors, b: &Descriptors, ratio: f64) -> Result<Vec<DescriptorMatch>> {
    match (a, b) {
        (Descriptors::Binary(a), Descriptors::Binary(b)) => match_binary_descriptors(a, b, ratio),
        (Descriptors::Float(a), Descriptors::Float(b)) => match_float_descriptors(a, b, ratio),
        _ => Err(Error::invalid("descriptors of different kinds (binary and float) cannot be matched")),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::GrayImage;

    #[test]
    fn options_change_only_what_they_name_and_what_the_detector_has() {
        for kind in DetectorKind::NAMES.iter().filter_map(|n| DetectorKind::from_name(n)) {
            assert_eq!(Detector::with_options(kind, &DetectorOptions::default()), Detector::with_defaults(kind));
        }
        let o = DetectorOptions {
            max: Some(7),
            quality: Some(0.2),
            k: Some(0.06),
            threshold: Some(33.0),
            subpix: Some(2),
            ..Default::default()
        };
        let Detector::GoodFeatures { params, subpix } = Detector::with_options(DetectorKind::Harris, &o) else {
            panic!("not goodFeaturesToTrack")
        };
        assert_eq!((params.max_corners, params.quality_level, params.min_distance), (7, 0.2, 10.0));
        assert_eq!(params.response.measure, CornerMeasure::Harris { k: 0.06 });
        assert_eq!(subpix.map(|s| s.half_window), Some(2));
        let Detector::GoodFeatures { params, .. } = Detector::with_options(DetectorKind::ShiTomasi, &o) else {
            panic!("not goodFeaturesToTrack")
        };
        assert_eq!(params.response.measure, GoodFeaturesParams::default().response.measure, "k is Harris's only");
        let Detector::Fast { params, max } = Detector::with_options(DetectorKind::Fast, &o) else { panic!("not FAST") };
        assert_eq!((params.threshold, params.arc_length, max), (33, FastParams::default().arc_length, Some(7)));
        let Detector::Orb(p) = Detector::with_options(DetectorKind::Orb, &o) else { panic!("not ORB") };
        assert_eq!((p.max_features, p.fast_threshold), (7, 33));
        let Detector::Sift(p) = Detector::with_options(DetectorKind::Sift, &o) else { panic!("not SIFT") };
        assert_eq!((p.max_features, p.contrast_threshold), (7, 33.0));
    }

    #[test]
    fn names_round_trip_and_only_orb_and_sift_have_descriptors() {
        for name in DetectorKind::NAMES {
            let kind = DetectorKind::from_name(name).unwrap();
            assert_eq!(kind.name(), name);
            let img = GrayImage::filled(64, 64, 7);
            let found = detect_keypoints(img.view(), &Detector::with_defaults(kind)).unwrap();
            assert_eq!(found.descriptors.is_some(), kind.has_descriptors(), "{name}");
        }
        assert_eq!(DetectorKind::from_name("surf"), None);
    }

    #[test]
    fn a_kept_workspace_gives_the_same_detections_over_images_of_several_sizes() {
        let blob = |w: usize, h: usize, cx: f64, cy: f64| {
            GrayImage::from_fn(w, h, |x, y| {
                let d2 = (x as f64 - cx).powi(2) + (y as f64 - cy).powi(2);
                (40.0 + 180.0 * (-d2 / 32.0).exp()).round() as u8
            })
        };
        let images = [blob(96, 96, 47.3, 50.6), blob(71, 83, 30.0, 40.0), blob(96, 96, 47.3, 50.6)];
        let mut ws = DetectorWorkspace::default();
        for kind in [DetectorKind::Sift, DetectorKind::Orb] {
            let d = Detector::with_defaults(kind);
            for img in &images {
                let once = detect_keypoints(img.view(), &d).unwrap();
                assert!(kind == DetectorKind::Orb || !once.keypoints.is_empty());
                assert_eq!(detect_keypoints_with(img.view(), &d, &mut ws).unwrap(), once);
            }
        }
    }

    #[test]
    fn descriptors_of_different_kinds_do_not_match() {
        let a = Descriptors::Binary(vec![[0; 32]]);
        let b = Descriptors::Float(vec![[0.0; 128]]);
        assert!(match_descriptors(&a, &b, 0.8).is_err());
        let two = Descriptors::Binary(vec![[0; 32], [255; 32]]);
        let m = match_descriptors(&two, &two, 0.8).unwrap();
        assert_eq!(m.len(), 2, "each descriptor matches itself at distance 0 against 256");
        assert!(m.iter().all(|m| m.query == m.train && m.distance == 0.0));
    }
}
