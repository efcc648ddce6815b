//! Opening text files, with transparent gzip.

use crate::error::{Error, Result};
use flate2::read::MultiGzDecoder;
use flate2::write::GzEncoder;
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
