//! Trajectory metrics: absolute trajectory error (ATE) and relative pose error (RPE).
//!
//! Poses are matched by time as in `INTERFACES.md` (and as `evo` does when the reference is the
//! shorter trajectory): each reference pose goes to the nearest estimated pose within
//! `max_dt`, without interpolation, and unmatched reference poses are skipped
//! ([`match_by_time`]). ATE can first apply the best rigid SE(2) alignment (Umeyama without
//! scale, [`align_se2`]). Both report the statistics of the translation errors (RMSE, mean,
//! median, standard deviation, min, max).

mod align;
mod ate;
mod matching;
mod rpe;
mod stats;

pub use align::align_se2;
pub use ate::{ate, AteParams, AteResult};
pub use matching::match_by_time;
pub use rpe::{rpe, DeltaUnit, RpeParams, RpeResult};
pub use stats::ErrorStats;
