#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| shadelab::fuzzing::gltf(data));
