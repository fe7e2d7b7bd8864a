//! What the bogie FMU's tests share: a variable's value reference by name, and the
//! project's table.

use crate::fmi::description::BOGIE;

/// The value reference of the variable `name` (a test's typo panics, naming it).
pub fn vr(name: &str) -> u32 {
    BOGIE
        .by_name(name)
        .map(|v| v.value_reference)
        .unwrap_or_else(|| panic!("no variable {name}"))
}

/// The project's own table, `resources/rsgeo.dat`.
pub fn project_table() -> String {
    concat!(env!("CARGO_MANIFEST_DIR"), "/resources/rsgeo.dat").to_string()
}
