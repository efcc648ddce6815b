#![no_main]
//! libFuzzer target `jsonl`: see `sensorkit_fuzz::TARGETS`.

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    (sensorkit_fuzz::target("jsonl").expect("a known target").run)(data);
});
