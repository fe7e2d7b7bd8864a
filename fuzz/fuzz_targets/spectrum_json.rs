//! The spectrum reader of generated irregularities (`GeneratedIrregularities::parse`):
//! any text is a spectrum or an error naming the field; a small accepted spectrum
//! generates finite rows (a large one is bounded by the reader and timed in the suite).
#![no_main]

use cooperrider_bogie::track::generated::GeneratedIrregularities;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(spectrum) = GeneratedIrregularities::parse(text) else {
        return;
    };
    let (rows, harmonics) = spectrum.harmonics();
    if rows.saturating_mul(harmonics.len()) > 200_000 {
        return;
    }
    let geometry = spectrum.generate();
    for row in geometry.rows() {
        assert!(row.iter().all(|v| v.is_finite()), "{row:?}");
    }
});
