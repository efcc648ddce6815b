//! Helpers shared by the point-cloud readers and writers.

use sensorkit_core::error::{Error, Result};
use std::io::Read;
use std::path::Path;

/// The whole (possibly gzipped) file as bytes.
pub(crate) fn read_bytes(path: &Path) -> Result<Vec<u8>> {
    let mut bytes = Vec::new();
    super::open_text(path)?.read_to_end(&mut bytes).map_err(|e| Error::Io { path: path.to_path_buf(), source: e })?;
    Ok(bytes)
}

/// A parse error at a 1-based line.
pub(crate) fn parse_err(path: &Path, line: usize, message: impl Into<String>) -> Error {
    Error::Parse { path: path.to_path_buf(), line, message: message.into() }
}

/// A parse error in binary data, at a byte offset (line 0: not tied to a line).
pub(crate) fn binary_err(path: &Path, offset: usize, message: impl std::fmt::Display) -> Error {
    Error::Parse { path: path.to_path_buf(), line: 0, message: format!("{message} (at byte offset {offset})") }
}

/// Splits off the next `\n`-terminated line from `bytes[*pos..]`, advancing `pos`.
/// `None` at the end of the data.
pub(crate) fn next_line<'a>(bytes: &'a [u8], pos: &mut usize) -> Option<&'a [u8]> {
    if *pos >= bytes.len() {
        return None;
    }
    let rest = &bytes[*pos..];
    let end = rest.iter().position(|&b| b == b'\n').unwrap_or(rest.len());
    *pos += (end + 1).min(rest.len());
    let line = &rest[..end];
    Some(line.strip_suffix(b"\r").unwrap_or(line))
}

/// The colour of plane `label` (−1 and other negatives: grey), packed `0x00RRGGBB`.
pub(crate) fn label_colour(label: i32) -> u32 {
    const PALETTE: [u32; 10] =
        [0xE6194B, 0x3CB44B, 0x4363D8, 0xF58231, 0x911EB4, 0x42D4F4, 0xF032E6, 0xBFEF45, 0xFABED4, 0x469990];
    if label < 0 {
        0x808080
    } else {
        PALETTE[label as usize % PALETTE.len()]
    }
}

/// The colours to write: by label when labels are given, else the cloud's own, else none.
pub(crate) fn colours(
    cloud: &sensorkit_sensors::cloud::PointCloud,
    labels: Option<&[i32]>,
) -> Result<Option<Vec<u32>>> {
    match labels {
        Some(l) if l.len() != cloud.len() => {
            Err(Error::invalid(format!("{} labels for a cloud of {} points", l.len(), cloud.len())))
        }
        Some(l) => Ok(Some(l.iter().map(|&k| label_colour(k)).collect())),
        None => Ok(cloud.rgb.clone()),
    }
}
