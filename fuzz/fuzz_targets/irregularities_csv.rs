//! The measured-geometry reader (`MeasuredGeometry::parse`): any text is a geometry or an
//! error naming its line, and a geometry it accepts gives finite values at every s.
#![no_main]

use cooperrider_bogie::track::irregularities::MeasuredGeometry;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(geometry) = MeasuredGeometry::parse(text) else {
        return;
    };
    let (first, last) = geometry.range();
    assert!(first.is_finite() && last.is_finite() && first <= last);
    for s in [
        first - 1.0,
        first,
        0.5 * (first + last),
        last,
        last + 1.0,
        f64::NAN,
    ] {
        let at = geometry.at(s);
        assert!(
            at.values.iter().chain(&at.rates).all(|v| v.is_finite()),
            "{at:?} at s = {s}"
        );
    }
});
