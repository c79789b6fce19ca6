//! Any text as a preset: parsing and validation never panic.
#![no_main]

use libfuzzer_sys::fuzz_target;
use std::path::Path;
use vibrocontact::scenario::Scenario;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        if let Ok(scenario) = Scenario::from_ron(text, Path::new("fuzz.ron")) {
            // A valid scenario must survive its own round trip.
            let again = Scenario::from_ron(&scenario.to_ron(), Path::new("again.ron"));
            assert!(again.is_ok(), "{again:?}");
        }
    }
});
