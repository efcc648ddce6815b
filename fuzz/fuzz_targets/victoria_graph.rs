#![no_main]
//! libFuzzer target `victoria_graph`: see `sensorkit_fuzz::TARGETS`.

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    (sensorkit_fuzz::target("victoria_graph").expect("a known target").run)(data);
});
