//! Fuzz target: arbitrary bytes as a scenario file. The parser must return a scenario or an
//! error whose message names the file, never panic, hang or allocate without bound.
#![no_main]

use libfuzzer_sys::fuzz_target;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    if let Err(e) = hopsim::scenario::Scenario::from_str(&text, Path::new("fuzz.toml")) {
        let message = e.to_string();
        assert!(message.starts_with("fuzz.toml: "), "{message}");
        assert!(message.len() < 4000 + 2 * data.len(), "{} chars", message.len());
    }
});
