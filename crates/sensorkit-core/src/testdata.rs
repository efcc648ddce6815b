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
