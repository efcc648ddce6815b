#![no_main]
//! libFuzzer target `mrpt`: see `sensorkit_fuzz::TARGETS`.

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    (sensorkit_fuzz::target("mrpt").expect("a known target").run)(data);
});
