//! The assessment cases' reader (`Cases::parse`): any text is a set of cases or an
//! error naming the field. Its cases' relative files are looked for in an empty folder.
#![no_main]

mod common;

use cooperrider_bogie::simulation::assessment::Cases;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let folder = common::empty_folder();
    if let Ok(cases) = Cases::parse(text, &folder) {
        assert!(cases.alpha > 0.0 && cases.alpha <= 1.0);
    }
});
