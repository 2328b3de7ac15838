//! The app's document import (versioned JSON): nothing may panic, and a document it accepts
//! validates and survives a save/load round trip unchanged.
#![no_main]

use libfuzzer_sys::fuzz_target;
use saddlepath_app::document::Document;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let Ok(doc) = Document::from_json(text) else { return };
    assert!(doc.validate().is_ok(), "an accepted document is valid");
    let saved = doc.to_json().expect("a valid document saves");
    let again = Document::from_json(&saved).expect("a saved document loads");
    assert_eq!(again.to_json().expect("saves again"), saved, "round trip is exact");
});
