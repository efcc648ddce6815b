//! Fuzz harnesses of sensorkit's readers and of the entry points that take raw sensor arrays.
//!
//! Each [`Target`] turns arbitrary bytes into one call of a public entry point: a reader gets
//! the bytes as a file (in a scratch folder, `/dev/shm` when there is one), a raw-array entry
//! point gets numbers decoded from them ([`Bytes`]). A target passes when the call returns,
//! `Ok` or `Err`, without a panic, within a second and without a large allocation. The same
//! functions run under libFuzzer (`fuzz_targets/`, feature `libfuzzer`) and in the corpus
//! replay test (`tests/replay.rs`), whose seeds come from [`seeds`].

#![forbid(unsafe_code)]

mod arrays;
mod readers;
pub mod seeds;

use std::path::PathBuf;
use std::sync::OnceLock;

/// One fuzz target: its name (the binary `fuzz_targets/<name>.rs`) and its harness.
#[derive(Clone, Copy)]
pub struct Target {
    /// Name of the target and of its corpus folder.
    pub name: &'static str,
    /// Runs one input.
    pub run: fn(&[u8]),
}

/// Every target, in the order of FUZZING.md.
pub const TARGETS: &[Target] = &[
    Target { name: "jsonl", run: readers::jsonl },
    Target { name: "carmen", run: readers::carmen },
    Target { name: "mrpt", run: readers::mrpt },
    Target { name: "breezyslam", run: readers::breezyslam },
    Target { name: "victoria", run: readers::victoria },
    Target { name: "victoria_graph", run: readers::victoria_graph },
    Target { name: "plaza", run: readers::plaza },
    Target { name: "any_log", run: readers::any_log },
    Target { name: "trajectory", run: readers::trajectory },
    Target { name: "map", run: readers::map },
    Target { name: "pcd", run: readers::pcd },
    Target { name: "ply", run: readers::ply },
    Target { name: "kitti", run: readers::kitti },
    Target { name: "depth_png", run: readers::depth_png },
    Target { name: "pfm", run: readers::pfm },
    Target { name: "image", run: readers::image },
    Target { name: "uci_sonar", run: readers::uci_sonar },
    Target { name: "stereo_calib", run: readers::stereo_calib },
    Target { name: "stereo_match", run: arrays::stereo_match },
    Target { name: "laser_lines", run: arrays::laser_lines },
    Target { name: "planes", run: arrays::planes },
];

/// The target called `name`.
pub fn target(name: &str) -> Option<Target> {
    TARGETS.iter().copied().find(|t| t.name == name)
}

/// A scratch file `<folder>/<file>` for this process; the folder is created once.
pub(crate) fn scratch(file: &str) -> PathBuf {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    let dir = DIR.get_or_init(|| {
        let shm = std::path::Path::new("/dev/shm");
        let base = if shm.is_dir() { shm.to_path_buf() } else { std::env::temp_dir() };
        let dir = base.join(format!("sensorkit-fuzz-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("the scratch folder can be created");
        dir
    });
    dir.join(file)
}

/// Writes `data` to the scratch file `file` and returns its path.
pub(crate) fn write_scratch(file: &str, data: &[u8]) -> PathBuf {
    let path = scratch(file);
    std::fs::write(&path, data).expect("the scratch file can be written");
    path
}

/// gzip of `data` at the fastest level.
pub fn gzip(data: &[u8]) -> Vec<u8> {
    use std::io::Write;
    let mut enc = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::fast());
    enc.write_all(data).expect("writing to memory cannot fail");
    enc.finish().expect("writing to memory cannot fail")
}

/// Reads numbers off the front of a byte string; past its end every read gives zero.
pub struct Bytes<'a> {
    data: &'a [u8],
}

impl<'a> Bytes<'a> {
    /// A reader of `data`.
    pub fn new(data: &'a [u8]) -> Self {
        Bytes { data }
    }

    /// The next byte (0 past the end).
    pub fn u8(&mut self) -> u8 {
        match self.data.split_first() {
            Some((&b, rest)) => {
                self.data = rest;
                b
            }
            None => 0,
        }
    }

    /// The next 4 bytes as a little-endian f32 (any bit pattern: NaN, ±∞, subnormals).
    pub fn f32(&mut self) -> f32 {
        f32::from_le_bytes([self.u8(), self.u8(), self.u8(), self.u8()])
    }

    /// The next 8 bytes as a little-endian f64.
    pub fn f64(&mut self) -> f64 {
        let lo = self.f32().to_bits() as u64;
        let hi = self.f32().to_bits() as u64;
        f64::from_bits(lo | (hi << 32))
    }

    /// The bytes not read yet.
    pub fn rest(&self) -> &'a [u8] {
        self.data
    }
}

/// Encodes a value for [`Bytes::f64`].
pub fn f64_bytes(v: f64) -> [u8; 8] {
    v.to_le_bytes()
}
