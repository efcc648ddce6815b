//! Finding the shared real data sets, for tests, benches and examples.
//!
//! The data folder is `$SENSORKIT_DATA`, or `../shared/data` relative to the workspace root.
//! A test asks for a data set with [`dataset`]; when it is missing the test prints that it
//! skipped, unless `SENSORKIT_REQUIRE_DATA=1`, in which case a missing folder is a failure.

use std::path::PathBuf;

/// The data root: `$SENSORKIT_DATA`, or `<workspace>/../shared/data`.
pub fn data_root() -> PathBuf {
    match std::env::var_os("SENSORKIT_DATA") {
        Some(p) if !p.is_empty() => PathBuf::from(p),
        _ => PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/data")),
    }
}

/// True when `SENSORKIT_REQUIRE_DATA=1`.
pub fn data_required() -> bool {
    std::env::var("SENSORKIT_REQUIRE_DATA").map(|v| v == "1").unwrap_or(false)
}

/// The folder of data set `name`, or `None` (after printing why) when it is missing.
///
/// # Panics
/// When the folder is missing and `SENSORKIT_REQUIRE_DATA=1`: in CI a missing data set is a
/// failure, not a skip.
pub fn dataset(name: &str) -> Option<PathBuf> {
    let dir = data_root().join(name);
    if dir.is_dir() {
        return Some(dir);
    }
    let msg = format!("data set {name} not found at {} (set SENSORKIT_DATA)", dir.display());
    if data_required() {
        panic!("{msg}, and SENSORKIT_REQUIRE_DATA=1");
    }
    eprintln!("skipped: {msg}");
    None
}

/// The seed of a Monte Carlo test: `$SENSORKIT_MC_SEED` when it is set and parses as a `u64`,
/// otherwise `default` (the CI seed). The seed is printed, so that a failure can be replayed
/// with `SENSORKIT_MC_SEED=<seed> cargo test --test <name>`.
///
/// # Panics
/// When `SENSORKIT_MC_SEED` is set but is not a `u64`: a typo must not silently rerun the CI
/// seed.
pub fn mc_seed(default: u64) -> u64 {
    let seed = match std::env::var("SENSORKIT_MC_SEED") {
        Ok(s) if !s.trim().is_empty() => {
            s.trim().parse().unwrap_or_else(|_| panic!("SENSORKIT_MC_SEED={s:?} is not an unsigned integer"))
        }
        _ => default,
    };
    println!("Monte Carlo seed {seed} (SENSORKIT_MC_SEED overrides it)");
    seed
}
