#![no_main]
//! libFuzzer target `planes`: see `sensorkit_fuzz::TARGETS`.

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    (sensorkit_fuzz::target("planes").expect("a known target").run)(data);
});
