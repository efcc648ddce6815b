//! BreezySLAM / CoreSLAM `.dat` logs (Mines ParisTech rover): wheel ticks and URG-04LX scans.
//!
//! One line per scan, space separated: the time in µs, an unused field, the cumulative left
//! and right wheel ticks, 20 status fields, then 682 ranges in mm (0 = no return), and an
//! optional trailing field. Each line becomes an `encoders` record and a `scan` record at the
//! same time. The first record is a `robot` record with BreezySLAM's constants for the rover
//! (`examples/mines.py`): wheel radius 77 mm, half axle 165 mm, 4000 ticks per wheel turn.
//!
//! Scan geometry (Hokuyo URG-04LX as BreezySLAM configures it): 682 beams over 240°,
//! counter-clockwise from −120°, so `angle_increment = 240°/681`; the laser is 145 mm ahead
//! of the axle centre. A range of 0 is no return and becomes +∞ (REP 117); values of 1–19 mm
//! are the URG's error codes and fall below `range_min = 0.02`, so they are invalid. Readings reach
//! 5.6 m, the sensor's reading limit (4 m is its guaranteed range), so `range_max = 5.6`.

use super::jsonl::Log;
use super::real_log::{LogBuilder, ReadOptions};
use super::text::read_bytes;
#[cfg(feature = "parallel")]
use sensorkit_core::error::Error;
use sensorkit_core::error::Result;
use sensorkit_core::geometry::Pose2;
use sensorkit_core::log::{Record, RobotParams};
use sensorkit_core::scan::LaserScan;
#[cfg(feature = "parallel")]
use std::io::Read;
use std::path::Path;

/// Number of laser beams per line.
pub const BEAMS: usize = 682;
/// Index of the first range field.
const FIRST_RANGE: usize = 24;

/// The rover's parameters (BreezySLAM's `Rover`): D = 0.154 m, b = 0.33 m, 4000 ticks per turn.
pub fn breezyslam_robot() -> RobotParams {
    RobotParams {
        wheel_diameter: 0.154,
        encoder_resolution: 4000.0,
        gear_ratio: 1.0,
        wheelbase: 0.33,
        odometry_noise: None,
        encoder_bits: None,
    }
}

/// The scan geometry with empty ranges.
pub fn breezyslam_scan_geometry() -> LaserScan {
    let fov = 240f64.to_radians();
    LaserScan {
        angle_min: -0.5 * fov,
        angle_increment: fov / (BEAMS - 1) as f64,
        range_min: 0.02,
        range_max: 5.6,
        ranges: Vec::new(),
        sensor_pose: Pose2::new(0.145, 0.0, 0.0),
        range_sigma: None,
        bearing_sigma: None,
    }
}

/// Reads a BreezySLAM `.dat` (or `.dat.gz`) file.
///
/// The lines are parsed in place on the bytes: no per-line or per-field strings. Plain digit
/// fields, what the files hold, take an eight-bytes-at-once fast path, and two lines are
/// parsed in one interleaved loop; any other field falls back to the general number parser.
/// The file is read and decompressed whole with [`read_bytes`] (a corrupt gzip stream is
/// [`sensorkit_core::Error::Parse`] at line 0). With the feature `parallel`, a `.gz` file is instead
/// decompressed on a second thread (`std::thread::scope`) in chunks of 128 KiB that the
/// parser takes in order, so that decompression and parsing overlap when two cores are free;
/// the records, warnings and errors are those of the sequential read (a corrupt stream is
/// reported before any malformed line).
pub fn read_breezyslam(path: &Path, options: &ReadOptions) -> Result<Log> {
    let mut reader = Reader::new(path, options);
    #[cfg(feature = "parallel")]
    if path.extension().is_some_and(|e| e == "gz") {
        return read_gz_overlapped(path, reader);
    }
    let bytes = read_bytes(path)?;
    let mut lines = Lines { bytes: &bytes, pos: 0 };
    reader.lines(&mut lines, None)?;
    Ok(reader.b.finish())
}

/// Decompression on a second thread, parsing on this one as the chunks arrive.
#[cfg(feature = "parallel")]
fn read_gz_overlapped(path: &Path, mut reader: Reader<'_>) -> Result<Log> {
    let compressed = std::fs::read(path).map_err(|e| Error::Io { path: path.into(), source: e })?;
    let unreadable =
        |e: std::io::Error| Error::Parse { path: path.into(), line: 0, message: format!("unreadable file: {e}") };
    let (send, receive) = std::sync::mpsc::sync_channel::<std::io::Result<Vec<u8>>>(CHUNKS_IN_FLIGHT);
    std::thread::scope(|scope| {
        scope.spawn(|| gunzip_chunks(&compressed, send));
        let mut carry: Vec<u8> = Vec::new();
        let mut parsed = Ok(());
        for chunk in &receive {
            let chunk = chunk.map_err(unreadable)?;
            parsed = reader.chunk(&mut carry, &chunk);
            if parsed.is_err() {
                break;
            }
        }
        // A corrupt stream is reported as such, even after a malformed line.
        for chunk in &receive {
            chunk.map_err(unreadable)?;
        }
        parsed?;
        let mut last = Lines { bytes: &carry, pos: 0 };
        reader.lines(&mut last, None)?;
        Ok(reader.b.finish())
    })
}

#[cfg(feature = "parallel")]
/// Size of the decompressed chunks handed from the decompressing thread to the parser.
const CHUNK: usize = 128 * 1024;
#[cfg(feature = "parallel")]
/// Chunks the decompressing thread may run ahead.
const CHUNKS_IN_FLIGHT: usize = 16;

#[cfg(feature = "parallel")]
/// Decompresses `compressed` into chunks of [`CHUNK`] bytes sent in order; an error ends it.
fn gunzip_chunks(compressed: &[u8], send: std::sync::mpsc::SyncSender<std::io::Result<Vec<u8>>>) {
    let mut decoder = flate2::bufread::MultiGzDecoder::new(compressed);
    loop {
        let mut chunk = Vec::with_capacity(CHUNK);
        match (&mut decoder).take(CHUNK as u64).read_to_end(&mut chunk) {
            Ok(0) => return,
            Ok(_) => {
                if send.send(Ok(chunk)).is_err() {
                    return;
                }
            }
            Err(e) => {
                let _ = send.send(Err(e));
                return;
            }
        }
    }
}

/// The state of a BreezySLAM parse: the records so far and the line count.
struct Reader<'p> {
    b: LogBuilder<'p>,
    geometry: LaserScan,
    robot_written: bool,
    lineno: usize,
}

impl<'p> Reader<'p> {
    fn new(path: &'p Path, options: &ReadOptions) -> Self {
        Reader {
            b: LogBuilder::new(path, options),
            geometry: breezyslam_scan_geometry(),
            robot_written: false,
            lineno: 0,
        }
    }

    #[cfg(any(test, feature = "parallel"))]
    /// One decompressed chunk: the line begun in `carry` is completed, the whole lines are
    /// parsed, and the unfinished last line goes to `carry`.
    fn chunk(&mut self, carry: &mut Vec<u8>, chunk: &[u8]) -> Result<()> {
        let Some(last_newline) = chunk.iter().rposition(|&c| c == b'\n') else {
            carry.extend_from_slice(chunk);
            return Ok(());
        };
        let first_newline = find_newline(chunk).unwrap_or(last_newline);
        carry.extend_from_slice(&chunk[..first_newline]);
        let mut whole = Lines { bytes: &chunk[..last_newline + 1], pos: first_newline + 1 };
        let first = std::mem::take(carry);
        self.lines(&mut whole, Some(&first))?;
        carry.extend_from_slice(&chunk[last_newline + 1..]);
        Ok(())
    }

    /// Parses `first` (a whole line), then the lines of `lines`.
    fn lines(&mut self, lines: &mut Lines<'_>, first: Option<&[u8]>) -> Result<()> {
        // The data lines with their numbers; blank and `#` lines are skipped.
        let mut data: Vec<(usize, &[u8])> = Vec::new();
        for line in first.into_iter().chain(std::iter::from_fn(|| lines.next_line())) {
            self.lineno += 1;
            match line.iter().position(|c| !is_space(*c)) {
                None => continue,
                Some(i) if line[i] == b'#' => continue,
                Some(_) => data.push((self.lineno, line)),
            }
        }
        // Two lines at a time: their parses are independent chains that the CPU overlaps. A
        // pair with anything unusual is parsed again line by line, for the same records and
        // messages.
        for pair in data.chunks(2) {
            match (pair, parse_pair(pair)) {
                (&[(la, _), (lb, _)], Some([a, b])) => {
                    self.add(la, Ok(a))?;
                    self.add(lb, Ok(b))?;
                }
                _ => {
                    for &(lineno, line) in pair {
                        self.add(lineno, parse_line(line))?;
                    }
                }
            }
        }
        Ok(())
    }

    fn add(&mut self, lineno: usize, parsed: std::result::Result<ParsedLine, String>) -> Result<()> {
        match parsed {
            Ok((t, left, right, ranges)) => {
                if !self.robot_written {
                    self.b.push(lineno, t, Record::Robot(breezyslam_robot()))?;
                    self.robot_written = true;
                }
                self.b.push(lineno, t, Record::Encoders { left, right })?;
                self.b.push(lineno, t, Record::Scan(LaserScan { ranges, ..self.geometry.clone() }))
            }
            Err(m) => self.b.malformed(lineno, m),
        }
    }
}

/// A parsed line: time (s), left and right ticks, ranges (m, no return as +∞).
type ParsedLine = (f64, i64, i64, Vec<f64>);

/// Two lines parsed in one interleaved loop when both are well formed; `None` otherwise (or
/// for a single line).
fn parse_pair(pair: &[(usize, &[u8])]) -> Option<[ParsedLine; 2]> {
    let &[(_, a), (_, b)] = pair else { return None };
    let (mut fa, mut fb) = (Fields { line: a, pos: 0 }, Fields { line: b, pos: 0 });
    let (ha, hb) = (parse_head(&mut fa).ok()?, parse_head(&mut fb).ok()?);
    let (mut ra, mut rb) = (Vec::with_capacity(BEAMS), Vec::with_capacity(BEAMS));
    for _ in 0..BEAMS {
        let va = fa.next_millimetres().ok()?;
        let vb = fb.next_millimetres().ok()?;
        ra.push(metres(va));
        rb.push(metres(vb));
    }
    Some([(ha.0, ha.1, ha.2, ra), (hb.0, hb.1, hb.2, rb)])
}

/// A range in mm as metres, 0 (no return) as +∞.
#[inline(always)]
fn metres(mm: f64) -> f64 {
    if mm == 0.0 {
        f64::INFINITY
    } else {
        mm * 1e-3
    }
}

/// The lines of a buffer, split at `\n` (a trailing `\r` is whitespace to the field parser).
struct Lines<'a> {
    bytes: &'a [u8],
    pos: usize,
}

impl<'a> Lines<'a> {
    fn next_line(&mut self) -> Option<&'a [u8]> {
        let rest = self.bytes.get(self.pos..).filter(|r| !r.is_empty())?;
        let len = find_newline(rest).unwrap_or(rest.len());
        self.pos += len + 1;
        Some(&rest[..len])
    }
}

/// The index of the first `\n` in `bytes`, eight bytes at a time.
fn find_newline(bytes: &[u8]) -> Option<usize> {
    const LO: u64 = 0x0101_0101_0101_0101;
    const HI: u64 = 0x8080_8080_8080_8080;
    let mut chunks = bytes.chunks_exact(8);
    let mut at = 0;
    for chunk in &mut chunks {
        let mut word = [0u8; 8];
        word.copy_from_slice(chunk);
        let x = u64::from_le_bytes(word) ^ (LO * u64::from(b'\n'));
        // A zero byte of x is a newline; this flags the first one exactly.
        let found = x.wrapping_sub(LO) & !x & HI;
        if found != 0 {
            return Some(at + (found.trailing_zeros() / 8) as usize);
        }
        at += 8;
    }
    chunks.remainder().iter().position(|&c| c == b'\n').map(|i| at + i)
}

/// ASCII whitespace as `str::split_ascii_whitespace` has it (the newline ends the line).
fn is_space(c: u8) -> bool {
    matches!(c, b' ' | b'\t' | b'\r' | b'\x0c' | b'\n')
}

/// The whitespace-separated fields of one line.
struct Fields<'a> {
    line: &'a [u8],
    pos: usize,
}

impl<'a> Fields<'a> {
    /// The next field, or `None` at the end of the line.
    fn next_field(&mut self) -> Option<&'a [u8]> {
        let line = self.line;
        let mut i = self.pos;
        while i < line.len() && is_space(line[i]) {
            i += 1;
        }
        if i == line.len() {
            self.pos = i;
            return None;
        }
        let start = i;
        while i < line.len() && !is_space(line[i]) {
            i += 1;
        }
        self.pos = i;
        Some(&line[start..i])
    }

    /// The next range field in mm: plain digits (up to 9) on the fast path, read while the
    /// field is scanned; `Err(field)` when there is none left (`None`) or it is no range.
    #[inline(always)]
    fn next_millimetres(&mut self) -> std::result::Result<f64, Option<&'a [u8]>> {
        match self.next_digits() {
            Some(v) => Ok(f64::from(v)),
            None => self.next_millimetres_general(),
        }
    }

    /// The fast path: a field of 1 to 7 plain digits followed by whitespace, eight bytes at
    /// once; `None` (position unchanged) for anything else.
    #[inline(always)]
    fn next_digits(&mut self) -> Option<u32> {
        let line = self.line;
        let mut i = self.pos;
        while i < line.len() && is_space(line[i]) {
            i += 1;
        }
        let chunk = line.get(i..i + 8)?;
        let mut word = [0u8; 8];
        word.copy_from_slice(chunk);
        let word = u64::from_le_bytes(word);
        let n = leading_digits(word);
        if (1..8).contains(&n) && is_space(chunk[n]) {
            self.pos = i + n;
            Some(eight_digits(word << (8 * (8 - n))))
        } else {
            None
        }
    }

    /// The general path: plain digits at the end of the line, 8 or 9 digits, or any number
    /// syntax of `f64`.
    #[cold]
    #[inline(never)]
    fn next_millimetres_general(&mut self) -> std::result::Result<f64, Option<&'a [u8]>> {
        let field = self.next_field().ok_or(None)?;
        if field.len() <= 9 && field.iter().all(u8::is_ascii_digit) {
            return Ok(f64::from(field.iter().fold(0u32, |acc, d| acc * 10 + u32::from(d - b'0'))));
        }
        parse_millimetres(field).ok_or(Some(field))
    }
}

/// The number of ASCII digits at the start of the eight bytes of `word` (first byte lowest).
///
/// `b − '0'` is a digit's value (< 10) or has its high bit set, or reaches it when 0x76 is
/// added; a borrow or carry only runs towards later bytes, so the first flagged byte is the
/// first non-digit.
fn leading_digits(word: u64) -> usize {
    let v = word.wrapping_sub(0x3030_3030_3030_3030);
    let non_digit = (v | v.wrapping_add(0x7676_7676_7676_7676)) & 0x8080_8080_8080_8080;
    (non_digit.trailing_zeros() / 8) as usize
}

/// The value of eight ASCII digits (first byte most significant; zero bytes count as 0).
fn eight_digits(word: u64) -> u32 {
    let v = (word & 0x0F0F_0F0F_0F0F_0F0F).wrapping_mul(2561) >> 8;
    let v = (v & 0x00FF_00FF_00FF_00FF).wrapping_mul(6_553_601) >> 16;
    ((v & 0x0000_FFFF_0000_FFFF).wrapping_mul(42_949_672_960_001) >> 32) as u32
}

/// A field for messages.
fn shown(field: &[u8]) -> std::borrow::Cow<'_, str> {
    String::from_utf8_lossy(field)
}

/// The head of a line, up to the first range: (time s, left ticks, right ticks).
fn parse_head(fields: &mut Fields<'_>) -> std::result::Result<(f64, i64, i64), String> {
    let mut head = [0i64; 4];
    for (k, h) in head.iter_mut().enumerate() {
        let f = fields.next_field().ok_or_else(|| format!("{k} fields, expected at least {}", FIRST_RANGE + BEAMS))?;
        *h = parse_integer(f).ok_or_else(|| format!("field {} \"{}\" is not an integer", k + 1, shown(f)))?;
    }
    for k in 4..FIRST_RANGE {
        if fields.next_field().is_none() {
            return Err(format!("{k} fields, expected at least {}", FIRST_RANGE + BEAMS));
        }
    }
    Ok((head[0] as f64 * 1e-6, head[2], head[3]))
}

/// One line: (time s, left ticks, right ticks, ranges m with 0 → +∞).
fn parse_line(line: &[u8]) -> std::result::Result<ParsedLine, String> {
    let mut fields = Fields { line, pos: 0 };
    let (t, left, right) = parse_head(&mut fields)?;
    let mut ranges = Vec::with_capacity(BEAMS);
    for k in 0..BEAMS {
        match fields.next_millimetres() {
            Ok(mm) => ranges.push(metres(mm)),
            Err(None) => return Err(format!("{} fields, expected at least {}", FIRST_RANGE + k, FIRST_RANGE + BEAMS)),
            Err(Some(f)) => {
                return Err(format!("field {} \"{}\" is not a range in mm", FIRST_RANGE + k + 1, shown(f)));
            }
        }
    }
    Ok((t, left, right, ranges))
}

/// A decimal `i64` as `str::parse` reads it: an optional sign and digits, no overflow.
fn parse_integer(field: &[u8]) -> Option<i64> {
    let (negative, digits) = match field.split_first()? {
        (b'-', rest) => (true, rest),
        (b'+', rest) => (false, rest),
        _ => (false, field),
    };
    if digits.is_empty() {
        return None;
    }
    let mut value: i64 = 0;
    for &c in digits {
        let d = c.wrapping_sub(b'0');
        if d > 9 {
            return None;
        }
        // Accumulate negatively so that i64::MIN parses.
        value = value.checked_mul(10)?.checked_sub(i64::from(d))?;
    }
    if negative {
        Some(value)
    } else {
        value.checked_neg()
    }
}

/// A non-negative range in mm from any number syntax `f64` parses. Negative or non-finite
/// values, and fields that are no number, are `None`.
fn parse_millimetres(field: &[u8]) -> Option<f64> {
    let text = std::str::from_utf8(field).ok()?;
    text.parse::<f64>().ok().filter(|v| v.is_finite() && *v >= 0.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use sensorkit_core::error::Error;

    #[test]
    fn ranges_parse_as_millimetres_with_zero_as_no_return() {
        let mm = |text: &str| {
            let mut f = Fields { line: text.as_bytes(), pos: 0 };
            f.next_millimetres().map_err(|e| e.map(|_| "bad"))
        };
        assert_eq!(mm("0"), Ok(0.0));
        assert_eq!(mm("  5562 7"), Ok(5562.0));
        assert_eq!(mm("123456789"), Ok(123456789.0));
        assert_eq!(mm("1234567890"), Ok(1234567890.0), "the general path");
        assert_eq!(mm("12.5"), Ok(12.5));
        assert_eq!(mm("\t0012\r"), Ok(12.0));
        assert_eq!(mm("-3"), Err(Some("bad")));
        assert_eq!(mm("nan"), Err(Some("bad")));
        assert_eq!(mm("1e400"), Err(Some("bad")));
        assert_eq!(mm("x1"), Err(Some("bad")));
        assert_eq!(mm("12x"), Err(Some("bad")));
        assert_eq!(mm("   "), Err(None));
        assert_eq!(mm("\u{e9}"), Err(Some("bad")));
    }

    #[test]
    fn digits_are_counted_and_read_eight_bytes_at_a_time() {
        let word = |s: &[u8; 8]| u64::from_le_bytes(*s);
        assert_eq!(leading_digits(word(b"1234 567")), 4);
        assert_eq!(leading_digits(word(b" 1234567")), 0);
        assert_eq!(leading_digits(word(b"12345678")), 8);
        assert_eq!(leading_digits(word(b"9/:0\xff\x00 1")), 1, "'/' and ':' border the digits");
        assert_eq!(leading_digits(word(b"09\xff1234 ")), 2);
        assert_eq!(eight_digits(word(b"12345678")), 12_345_678);
        assert_eq!(eight_digits(word(b"1234 567") << 32), 1234);
        // Every field length on the fast path, against the byte loop's answer.
        for v in [0u32, 7, 42, 905, 5562, 10_000, 654_321, 9_999_999] {
            let text = format!("{v} 1 2 3 4 5 6 7 8");
            let mut f = Fields { line: text.as_bytes(), pos: 0 };
            assert_eq!(f.next_millimetres(), Ok(f64::from(v)));
            assert_eq!(f.next_millimetres(), Ok(1.0));
        }
    }

    #[test]
    fn chunks_split_anywhere_give_the_lines_of_the_whole_text() {
        let mut fields: Vec<String> = ["1000000", "0", "5", "6"].iter().map(|s| s.to_string()).collect();
        fields.extend((0..20 + BEAMS).map(|i| (i % 5).to_string()));
        let good = fields.join(" ");
        let text = format!("# header\n{good}\n\n  \n{good}\r\nbad line\n{good}\n{good}\n\n{}\n{good}", &good[..500]);
        let path = Path::new("split.dat");
        let options = ReadOptions { lenient: true, ..ReadOptions::default() };
        let mut whole = Reader::new(path, &options);
        whole.lines(&mut Lines { bytes: text.as_bytes(), pos: 0 }, None).unwrap();
        let whole = whole.b.finish();
        assert_eq!((whole.records.len(), whole.skipped_lines), (1 + 2 * 5, 2));
        assert!(whole.warnings[0].contains("split.dat:6:") && whole.warnings[1].contains("split.dat:10:"));
        for size in [1, 2, 7, 100, 1400, 1413, 4096, text.len()] {
            let mut split = Reader::new(path, &options);
            let mut carry = Vec::new();
            for chunk in text.as_bytes().chunks(size) {
                split.chunk(&mut carry, chunk).unwrap();
            }
            split.lines(&mut Lines { bytes: &carry, pos: 0 }, None).unwrap();
            let split = split.b.finish();
            assert_eq!((&split.records, &split.warnings), (&whole.records, &whole.warnings), "chunks of {size}");
        }
    }

    #[test]
    fn a_truncated_gzip_file_is_unreadable_even_after_a_malformed_line() {
        use std::io::Write;
        let mut fields: Vec<String> = ["1000000", "0", "5", "6"].iter().map(|s| s.to_string()).collect();
        fields.extend((0..20 + BEAMS).map(|i| (i % 5).to_string()));
        let good = fields.join(" ");
        let mut text = "x y\n".to_string();
        for _ in 0..400 {
            text.push_str(&good);
            text.push('\n');
        }
        let mut e = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::fast());
        e.write_all(text.as_bytes()).unwrap();
        let gz = e.finish().unwrap();
        let dir = std::env::temp_dir();
        let (full, cut) = (
            dir.join(format!("sensorkit-breezy-{}-full.dat.gz", std::process::id())),
            dir.join(format!("sensorkit-breezy-{}-cut.dat.gz", std::process::id())),
        );
        std::fs::write(&full, &gz).unwrap();
        std::fs::write(&cut, &gz[..gz.len() - 100]).unwrap();
        let lenient = ReadOptions { lenient: true, ..ReadOptions::default() };
        let log = read_breezyslam(&full, &lenient).unwrap();
        assert_eq!((log.records.len(), log.skipped_lines), (1 + 2 * 400, 1));
        let err = read_breezyslam(&full, &ReadOptions::default()).unwrap_err().to_string();
        assert!(err.contains("-full.dat.gz:1:"), "{err}");
        for options in [lenient, ReadOptions::default()] {
            let err = read_breezyslam(&cut, &options).unwrap_err();
            assert!(matches!(&err, Error::Parse { line: 0, .. }), "{err}");
        }
        let _ = (std::fs::remove_file(full), std::fs::remove_file(cut));
    }

    #[test]
    fn integers_parse_as_str_parse_does() {
        for text in ["0", "-0", "+7", "123", "-9223372036854775808", "9223372036854775807"] {
            assert_eq!(parse_integer(text.as_bytes()), text.parse::<i64>().ok(), "{text}");
        }
        for text in ["", "-", "+", "9223372036854775808", "-9223372036854775809", "1.0", "1e3", "--1", " 1"] {
            assert_eq!(parse_integer(text.as_bytes()), None, "{text}");
        }
    }

    #[test]
    fn newlines_are_found_at_every_offset() {
        for len in 0..40 {
            for at in 0..len {
                let mut v = vec![b'a'; len];
                v[at] = b'\n';
                if at + 3 < len {
                    v[at + 3] = b'\n';
                }
                assert_eq!(find_newline(&v), Some(at), "{len} {at}");
            }
            assert_eq!(find_newline(&vec![b'\x8a'; len]), None, "{len}");
        }
        let mut lines = Lines { bytes: b"a b\r\n\nc", pos: 0 };
        assert_eq!(lines.next_line(), Some(&b"a b\r"[..]));
        assert_eq!(lines.next_line(), Some(&b""[..]));
        assert_eq!(lines.next_line(), Some(&b"c"[..]));
        assert_eq!(lines.next_line(), None);
    }

    #[test]
    fn a_line_gives_its_ticks_and_ranges_and_a_bad_one_names_its_field() {
        let mut fields: Vec<String> = ["2000000", "9", "-5", "+12"].iter().map(|s| s.to_string()).collect();
        fields.extend((0..20).map(|i| format!("s{i}")));
        fields.extend((0..BEAMS).map(|i| (i % 3).to_string()));
        let line = fields.join(" ");
        let (t, l, r, ranges) = parse_line(line.as_bytes()).unwrap();
        assert_eq!((t, l, r, ranges.len()), (2.0, -5, 12, BEAMS));
        assert_eq!((ranges[0], ranges[1], ranges[2]), (f64::INFINITY, 1e-3, 2e-3));
        fields[30] = "4o".into();
        let err = parse_line(fields.join(" ").as_bytes()).unwrap_err();
        assert_eq!(err, "field 31 \"4o\" is not a range in mm");
        fields[2] = "x".into();
        assert_eq!(parse_line(fields.join(" ").as_bytes()).unwrap_err(), "field 3 \"x\" is not an integer");
        let short = fields[..100].join(" ");
        assert_eq!(parse_line(short.as_bytes()).unwrap_err(), "field 3 \"x\" is not an integer");
        (fields[2], fields[30]) = ("1".into(), "1".into());
        assert_eq!(parse_line(fields[..100].join("\t").as_bytes()).unwrap_err(), "100 fields, expected at least 706");
        assert_eq!(parse_line(fields[..10].join(" ").as_bytes()).unwrap_err(), "10 fields, expected at least 706");
        assert_eq!(parse_line(b"1 2").unwrap_err(), "2 fields, expected at least 706");
    }
}
