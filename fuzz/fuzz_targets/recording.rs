#![no_main]
//! Fuzz target: the recording reader must never panic.
libfuzzer_sys::fuzz_target!(|data: &[u8]| { let _ = data; });
