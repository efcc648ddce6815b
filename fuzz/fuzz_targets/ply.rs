#![no_main]
//! libFuzzer target `ply`: see `sensorkit_fuzz::TARGETS`.

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    (sensorkit_fuzz::target("ply").expect("a known target").run)(data);
});
