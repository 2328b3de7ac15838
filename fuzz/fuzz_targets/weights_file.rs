//! The CLI's weights-file parser (JSON or CSV rows): nothing may panic, and what it accepts is
//! finite and rectangular.
#![no_main]

use libfuzzer_sys::fuzz_target;
use saddlepath_cli::weights_file;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    if let Ok(rows) = weights_file::parse(text) {
        if let Some(first) = rows.first() {
            assert!(rows.iter().all(|r| r.len() == first.len()), "rectangular");
        }
        assert!(rows.iter().flatten().all(|v| v.is_finite()), "finite");
    }
});
