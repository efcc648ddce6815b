//! Opening text files, with transparent gzip.
//!
//! gzip goes through `flate2` with the pure-Rust `zlib-rs` backend. Readers that want the
//! whole file at once ([`read_bytes`]) get it decompressed in one buffer sized from the gzip
//! trailer, without the copies of a streaming reader.

use flate2::bufread::MultiGzDecoder as SliceGzDecoder;
use flate2::read::MultiGzDecoder;
use flate2::write::GzEncoder;
use sensorkit_core::error::{Error, Result};
use std::fs::File;
use std::io::{BufRead, BufReader, BufWriter, Read, Write};
use std::path::Path;

fn io_err(path: &Path, source: std::io::Error) -> Error {
    Error::Io { path: path.to_path_buf(), source }
}

/// Opens a file for buffered reading; `.gz` files are decompressed.
pub fn open_text(path: &Path) -> Result<Box<dyn BufRead>> {
    let file = File::open(path).map_err(|e| io_err(path, e))?;
    let is_gz = path.extension().is_some_and(|e| e == "gz");
    Ok(if is_gz { Box::new(BufReader::new(MultiGzDecoder::new(file))) } else { Box::new(BufReader::new(file)) })
}

/// The lines of a (possibly gzipped) text file with their 1-based numbers; an unreadable line is
/// an [`Error::Parse`] naming the file and the line.
pub fn numbered_lines(path: &Path) -> Result<impl Iterator<Item = Result<(usize, String)>> + '_> {
    Ok(open_text(path)?.lines().enumerate().map(move |(i, line)| {
        line.map(|l| (i + 1, l)).map_err(|e| Error::Parse {
            path: path.to_path_buf(),
            line: i + 1,
            message: format!("unreadable line: {e}"),
        })
    }))
}

/// Reads a whole (possibly gzipped) file into lines.
pub fn read_text_lines(path: &Path) -> Result<Vec<String>> {
    let mut s = String::new();
    open_text(path)?.read_to_string(&mut s).map_err(|e| io_err(path, e))?;
    Ok(s.lines().map(str::to_owned).collect())
}

/// The whole content of a (possibly gzipped) file as bytes: `.gz` files are decompressed in
/// one pass into a buffer preallocated from the gzip trailer's ISIZE (the uncompressed size
/// modulo 2³² of the last member; a hint only, capped at 1032 times the compressed size, the
/// most that deflate can expand).
///
/// # Errors
/// [`Error::Io`] when the file cannot be read, [`Error::Parse`] at line 0 when its gzip stream
/// is corrupt or truncated.
pub fn read_bytes(path: &Path) -> Result<Vec<u8>> {
    let raw = std::fs::read(path).map_err(|e| io_err(path, e))?;
    if path.extension().is_none_or(|e| e != "gz") {
        return Ok(raw);
    }
    gunzip(&raw).map_err(|e| Error::Parse { path: path.into(), line: 0, message: format!("unreadable file: {e}") })
}

/// Decompresses a whole gzip buffer (all members) into one preallocated buffer.
pub(crate) fn gunzip(compressed: &[u8]) -> std::io::Result<Vec<u8>> {
    let size_hint = match compressed.len().checked_sub(4).and_then(|at| compressed.get(at..)) {
        Some(&[a, b, c, d]) => u32::from_le_bytes([a, b, c, d]) as usize,
        _ => 0,
    };
    let mut out = Vec::with_capacity(size_hint.min(compressed.len().saturating_mul(1032)) + 1);
    SliceGzDecoder::new(compressed).read_to_end(&mut out)?;
    Ok(out)
}

/// Creates a file for buffered writing; `.gz` files are compressed.
pub fn create_text(path: &Path) -> Result<Box<dyn Write>> {
    if let Some(parent) = path.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(parent).map_err(|e| io_err(parent, e))?;
    }
    let file = File::create(path).map_err(|e| io_err(path, e))?;
    let is_gz = path.extension().is_some_and(|e| e == "gz");
    Ok(if is_gz {
        Box::new(GzEncoder::new(BufWriter::new(file), flate2::Compression::default()))
    } else {
        Box::new(BufWriter::new(file))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gunzip_reads_every_member_and_rejects_a_truncated_stream() {
        let gz = |text: &[u8]| {
            let mut e = GzEncoder::new(Vec::new(), flate2::Compression::default());
            e.write_all(text).unwrap();
            e.finish().unwrap()
        };
        let mut two = gz(b"first line\n");
        two.extend(gz(b"second line\n"));
        assert_eq!(gunzip(&two).unwrap(), b"first line\nsecond line\n");
        assert_eq!(gunzip(&gz(b"")).unwrap(), b"");
        assert!(gunzip(&two[..two.len() / 2 - 3]).is_err());
        assert!(gunzip(b"not gzip").is_err());
    }
}
