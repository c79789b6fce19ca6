//! Any text typed into any parameter: refused with an error, or accepted and in range.
#![no_main]

use libfuzzer_sys::fuzz_target;
use vibrocontact::params::registry;
use vibrocontact::scenario::Scenario;

fuzz_target!(|data: &[u8]| {
    let Some((&selector, rest)) = data.split_first() else {
        return;
    };
    let Ok(text) = std::str::from_utf8(rest) else {
        return;
    };
    let spec = &registry()[selector as usize % registry().len()];
    let mut scenario = Scenario::paper_reference();
    if spec.set_from_text(&mut scenario, text).is_ok() {
        let v = spec.display_value(&scenario);
        assert!(
            v.is_finite() && v >= spec.min && v <= spec.max,
            "{}: {v}",
            spec.key
        );
    }
});
