//! The corpus replay: every target's seeds, and deterministic structure-aware mutations of
//! them, go through the same harness as the libFuzzer binaries. It is the fuzzers' smoke run in
//! CI (no instrumented build needed) and keeps every input that once crashed a reader
//! (`regressions/<target>/`) passing.
//!
//! Mutations: truncations, byte flips, and numeric tokens replaced by odd numbers (NaN, ±∞,
//! ±1e308, huge integers, negative counts), which is where readers of text formats go wrong.

use std::path::Path;
use std::time::{Duration, Instant};

/// Odd numbers put in place of a numeric token.
const TOKENS: [&[u8]; 12] = [
    b"nan",
    b"inf",
    b"-inf",
    b"1e308",
    b"-1e308",
    b"0",
    b"-1",
    b"4294967296",
    b"99999999999999999999",
    b"1e-320",
    b"",
    b"-0",
];

/// A hang, for the purposes of this replay: more than a second for one input.
const HANG: Duration = Duration::from_secs(1);

/// xorshift64*, so that the mutations are the same on every run.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }

    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
}

/// The byte ranges of the numeric tokens of `s`.
fn numeric_tokens(s: &[u8]) -> Vec<(usize, usize)> {
    let is_num = |b: u8| b.is_ascii_digit() || b == b'.' || b == b'-' || b == b'e' || b == b'+';
    let mut out = Vec::new();
    let mut i = 0;
    while i < s.len() {
        if s[i].is_ascii_digit() {
            let start = if i > 0 && s[i - 1] == b'-' { i - 1 } else { i };
            let mut end = i;
            while end < s.len() && is_num(s[end]) {
                end += 1;
            }
            out.push((start, end));
            i = end;
        } else {
            i += 1;
        }
    }
    out
}

/// Deterministic mutants of `seed`.
fn mutants(seed: &[u8], rng: &mut Rng) -> Vec<Vec<u8>> {
    let mut out = Vec::new();
    let n = seed.len();
    for frac in [0, 1, 3, 5, 7, 9] {
        out.push(seed[..n * frac / 10].to_vec());
    }
    for _ in 0..8 {
        let mut m = seed.to_vec();
        for _ in 0..1 + rng.below(4) {
            if !m.is_empty() {
                let at = rng.below(m.len());
                m[at] ^= 1 << rng.below(8);
            }
        }
        out.push(m);
    }
    // Binary layouts: overwrite aligned words with the bit patterns of odd floats and integers.
    for _ in 0..6 {
        let mut m = seed.to_vec();
        if m.len() >= 4 {
            let at = rng.below(m.len() / 4) * 4;
            let word: [u8; 4] = match rng.below(5) {
                0 => f32::NAN.to_le_bytes(),
                1 => f32::INFINITY.to_le_bytes(),
                2 => f32::MAX.to_le_bytes(),
                3 => u32::MAX.to_le_bytes(),
                _ => (-1e-40f32).to_le_bytes(),
            };
            m[at..at + 4].copy_from_slice(&word);
        }
        out.push(m);
    }
    let tokens = numeric_tokens(seed);
    if !tokens.is_empty() {
        for _ in 0..24 {
            let (a, b) = tokens[rng.below(tokens.len())];
            let t = TOKENS[rng.below(TOKENS.len())];
            out.push([&seed[..a], t, &seed[b..]].concat());
        }
        // One token removed from every line: wrong field counts.
        let mut m = Vec::new();
        let mut last = 0;
        let mut line_start_seen = true;
        for &(a, b) in &tokens {
            if line_start_seen {
                m.extend_from_slice(&seed[last..a]);
                last = b;
                line_start_seen = false;
            }
            if seed[b..].first() == Some(&b'\n') {
                line_start_seen = true;
            }
        }
        m.extend_from_slice(&seed[last..]);
        out.push(m);
    }
    out
}

/// Runs `input` through `target`, failing on a panic (the test fails) or a hang.
fn run_one(target: &sensorkit_fuzz::Target, input: &[u8], what: &str) {
    let start = Instant::now();
    (target.run)(input);
    let took = start.elapsed();
    if took >= HANG {
        let keep = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("hang-{}", target.name));
        let _ = std::fs::write(&keep, input);
        panic!("{}: {what} took {took:?} (input in {})", target.name, keep.display());
    }
}

/// The inputs saved from crashes, beside the harness.
fn regressions(name: &str) -> Vec<(String, Vec<u8>)> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("regressions").join(name);
    let Ok(entries) = std::fs::read_dir(&dir) else { return Vec::new() };
    let mut out: Vec<(String, Vec<u8>)> = entries
        .flatten()
        .filter_map(|e| Some((e.file_name().to_string_lossy().into_owned(), std::fs::read(e.path()).ok()?)))
        .collect();
    out.sort();
    out
}

#[test]
fn every_target_survives_its_seeds_their_mutants_and_its_saved_crashes() {
    let data = sensorkit::testdata::data_root();
    let require = sensorkit::testdata::data_required();
    let mut total = 0usize;
    let mut rng = Rng(0x5eed_f00d_dead_beef);
    for target in sensorkit_fuzz::TARGETS {
        let seeds = sensorkit_fuzz::seeds::seeds(target.name);
        assert!(!seeds.is_empty() || !require, "{}: no seeds (data in {})", target.name, data.display());
        let start = Instant::now();
        let mut runs = 0;
        for (i, seed) in seeds.iter().enumerate() {
            run_one(target, seed, &format!("seed {i}"));
            for (k, m) in mutants(seed, &mut rng).iter().enumerate() {
                run_one(target, m, &format!("mutant {k} of seed {i}"));
                runs += 1;
            }
        }
        for (file, input) in regressions(target.name) {
            run_one(target, &input, &format!("regression {file}"));
            runs += 1;
        }
        println!("{:>14}: {} seeds, {runs} inputs in {:.2?}", target.name, seeds.len(), start.elapsed());
        total += runs;
    }
    assert!(total > 0, "no input ran");
}
