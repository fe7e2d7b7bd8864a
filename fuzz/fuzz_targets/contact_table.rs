//! The RSGEO table reader (`ContactTable::parse`): any text is a table or an error, and a
//! table it accepts answers every lookup within its range with finite values.
#![no_main]

use cooperrider_bogie::table::{ContactTable, Side};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(table) = ContactTable::parse(text, "fuzz") else {
        return;
    };
    let (low, high) = (table.y_min(), table.y_max());
    assert!(
        low.is_finite() && high.is_finite() && low < high,
        "[{low}, {high}]"
    );
    for k in 0..=16 {
        let y = low + (high - low) * f64::from(k) / 16.0;
        let row = table
            .interpolate(y)
            .expect("a lookup within the table's range");
        assert!(
            [row.n0, row.delta, row.a0, row.b0, row.r, row.c11, row.c22, row.c23]
                .iter()
                .all(|v| v.is_finite()),
            "{row:?} at y = {y}"
        );
        for side in [Side::Left, Side::Right] {
            let _ = table.wheel(side, y);
        }
    }
    for y in [
        f64::NAN,
        f64::INFINITY,
        -f64::INFINITY,
        high + 1.0,
        low - 1.0,
    ] {
        assert!(table.interpolate(y).is_err(), "{y} answered");
    }
});
