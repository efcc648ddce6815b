//! One entry point for the dense matchers, chosen by name (`bm`, `sgm`) as the command line does.

use super::bm::{block_matching, BlockMatchingParams};
use super::disparity::{DisparityMap, MatchingCost};
use super::sgm::{semi_global_matching, SgmParams, SgmPaths};
use crate::ImageView;
use sensorkit_core::error::{Error, Result};

/// Which dense matcher.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StereoMethod {
    /// Block matching ([`block_matching`]).
    BlockMatching,
    /// Semi-global matching ([`semi_global_matching`]).
    SemiGlobal,
}

impl StereoMethod {
    /// The names [`StereoMethod::from_name`] accepts: `bm`, `sgm`.
    pub const NAMES: [&'static str; 2] = ["bm", "sgm"];

    /// The method of a name of [`StereoMethod::NAMES`].
    pub fn from_name(name: &str) -> Option<Self> {
        match name {
            "bm" => Some(StereoMethod::BlockMatching),
            "sgm" => Some(StereoMethod::SemiGlobal),
            _ => None,
        }
    }

    /// Its name.
    pub fn name(&self) -> &'static str {
        match self {
            StereoMethod::BlockMatching => "bm",
            StereoMethod::SemiGlobal => "sgm",
        }
    }
}

/// A dense matcher with its parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum DenseMatcher {
    /// Block matching.
    BlockMatching(BlockMatchingParams),
    /// Semi-global matching.
    SemiGlobal(SgmParams),
}

impl DenseMatcher {
    /// The matcher of `method` with the library defaults and `max_disparity`; `block` and `cost`
    /// (block matching only) and `paths` (SGM only: 5 or 8) override them. An option given to the
    /// other method, or another number of paths, is an error.
    pub fn new(
        method: StereoMethod,
        max_disparity: usize,
        block: Option<usize>,
        cost: Option<MatchingCost>,
        paths: Option<usize>,
    ) -> Result<Self> {
        match method {
            StereoMethod::BlockMatching => {
                if paths.is_some() {
                    return Err(Error::invalid("paths apply to SGM, not to block matching"));
                }
                let d = BlockMatchingParams::default();
                Ok(DenseMatcher::BlockMatching(BlockMatchingParams {
                    max_disparity,
                    block_size: block.unwrap_or(d.block_size),
                    cost: cost.unwrap_or(d.cost),
                    ..d
                }))
            }
            StereoMethod::SemiGlobal => {
                if block.is_some() || cost.is_some() {
                    return Err(Error::invalid("block size and cost apply to block matching (SGM uses 5×5 census)"));
                }
                let paths = match paths {
                    None | Some(5) => SgmPaths::Five,
                    Some(8) => SgmPaths::Eight,
                    Some(n) => return Err(Error::invalid(format!("SGM paths {n} must be 5 or 8"))),
                };
                Ok(DenseMatcher::SemiGlobal(SgmParams { max_disparity, paths, ..SgmParams::default() }))
            }
        }
    }

    /// The method.
    pub fn method(&self) -> StereoMethod {
        match self {
            DenseMatcher::BlockMatching(_) => StereoMethod::BlockMatching,
            DenseMatcher::SemiGlobal(_) => StereoMethod::SemiGlobal,
        }
    }

    /// The number of disparities searched.
    pub fn max_disparity(&self) -> usize {
        match self {
            DenseMatcher::BlockMatching(p) => p.max_disparity,
            DenseMatcher::SemiGlobal(p) => p.max_disparity,
        }
    }

    /// The disparity map of a rectified pair.
    pub fn compute(&self, left: ImageView<'_, u8>, right: ImageView<'_, u8>) -> Result<DisparityMap> {
        match self {
            DenseMatcher::BlockMatching(p) => block_matching(left, right, p),
            DenseMatcher::SemiGlobal(p) => semi_global_matching(left, right, p),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn options_build_the_matcher_or_name_the_conflict() {
        let bm = DenseMatcher::new(StereoMethod::BlockMatching, 32, Some(9), Some(MatchingCost::Census), None).unwrap();
        assert_eq!(
            bm,
            DenseMatcher::BlockMatching(BlockMatchingParams {
                max_disparity: 32,
                block_size: 9,
                cost: MatchingCost::Census,
                ..Default::default()
            })
        );
        let sgm = DenseMatcher::new(StereoMethod::SemiGlobal, 16, None, None, Some(8)).unwrap();
        assert_eq!(sgm.max_disparity(), 16);
        assert!(matches!(sgm, DenseMatcher::SemiGlobal(SgmParams { paths: SgmPaths::Eight, .. })));
        assert!(DenseMatcher::new(StereoMethod::SemiGlobal, 16, Some(5), None, None).is_err());
        assert!(DenseMatcher::new(StereoMethod::SemiGlobal, 16, None, None, Some(6)).is_err());
        assert!(DenseMatcher::new(StereoMethod::BlockMatching, 16, None, None, Some(5)).is_err());
        for name in StereoMethod::NAMES {
            assert_eq!(StereoMethod::from_name(name).map(|m| m.name()), Some(name));
        }
    }
}
