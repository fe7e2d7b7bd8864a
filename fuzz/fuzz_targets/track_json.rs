//! The track file reader (`Track::from_text`): any text is a track or an error naming
//! the field; an accepted track answers at every distance with finite values. Its
//! relative irregularities paths are looked for in an empty folder.
#![no_main]

mod common;

use cooperrider_bogie::track::description::Track;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let folder = common::empty_folder();
    let Ok(track) = Track::from_text(text, "fuzz.json", &folder, 2.5, None) else {
        return;
    };
    for s in [-1e3, -1.0, 0.0, 1.0, 10.0, 100.0, 1e3, 1e5] {
        let p = track.alignment.at(s);
        assert!(
            [p.curvature, p.cant, p.curvature_rate, p.cant_rate]
                .iter()
                .all(|v| v.is_finite()),
            "{p:?} at s = {s}"
        );
        let chord = track.alignment.chord(s, 2.5);
        assert!(
            chord.heading.is_finite() && chord.offset.is_finite(),
            "{chord:?} at s = {s}"
        );
    }
});
