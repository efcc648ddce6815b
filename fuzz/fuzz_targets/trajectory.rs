#![no_main]
//! libFuzzer target `trajectory`: see `sensorkit_fuzz::TARGETS`.

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    (sensorkit_fuzz::target("trajectory").expect("a known target").run)(data);
});
