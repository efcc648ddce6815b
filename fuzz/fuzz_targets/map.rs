#![no_main]
//! libFuzzer target `map`: see `sensorkit_fuzz::TARGETS`.

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    (sensorkit_fuzz::target("map").expect("a known target").run)(data);
});
