#![no_main]
//! libFuzzer target `pfm`: see `sensorkit_fuzz::TARGETS`.

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    (sensorkit_fuzz::target("pfm").expect("a known target").run)(data);
});
