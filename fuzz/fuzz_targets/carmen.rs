#![no_main]
//! libFuzzer target `carmen`: see `sensorkit_fuzz::TARGETS`.

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    (sensorkit_fuzz::target("carmen").expect("a known target").run)(data);
});
