//! The fields of a JSON object in the project's file formats (track files, spectra,
//! assessment cases): every fault names its field (`cases[2].speed`), and a field the
//! format does not have is refused, so that a misspelt one is not silently ignored.

use serde_json::{Map, Value};

/// A field's fault: which field (its path from the file's top) and what is wrong.
#[derive(Debug, Clone, PartialEq)]
pub struct FieldError {
    pub field: String,
    pub problem: String,
}

impl FieldError {
    pub fn new(field: impl Into<String>, problem: impl Into<String>) -> Self {
        Self {
            field: field.into(),
            problem: problem.into(),
        }
    }
}

impl std::fmt::Display for FieldError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}: {}", self.field, self.problem)
    }
}

/// `value` as an object; `field` names it.
pub fn object<'a>(value: &'a Value, field: &str) -> Result<&'a Map<String, Value>, FieldError> {
    value
        .as_object()
        .ok_or_else(|| FieldError::new(field, "is not an object"))
}

/// Refuses a field of `map` (at `at`, a path ending in `.` or empty) that is not one of
/// `names`.
pub fn known(map: &Map<String, Value>, at: &str, names: &[&str]) -> Result<(), FieldError> {
    match map.keys().find(|k| !names.contains(&k.as_str())) {
        None => Ok(()),
        Some(unknown) => Err(FieldError::new(
            format!("{at}{unknown}"),
            format!("is not a field here (the fields are {})", names.join(", ")),
        )),
    }
}

/// The number `name` of `map`, which must be there.
pub fn number(map: &Map<String, Value>, at: &str, name: &str) -> Result<f64, FieldError> {
    optional_number(map, at, name)?
        .ok_or_else(|| FieldError::new(format!("{at}{name}"), "is missing"))
}

/// The number `name` of `map`, if it is there.
pub fn optional_number(
    map: &Map<String, Value>,
    at: &str,
    name: &str,
) -> Result<Option<f64>, FieldError> {
    map.get(name)
        .map(|v| {
            v.as_f64()
                .ok_or_else(|| FieldError::new(format!("{at}{name}"), "is not a number"))
        })
        .transpose()
}

/// The whole number `name` of `map` (at least 0), if it is there.
pub fn optional_count(
    map: &Map<String, Value>,
    at: &str,
    name: &str,
) -> Result<Option<u64>, FieldError> {
    map.get(name)
        .map(|v| {
            v.as_u64().ok_or_else(|| {
                FieldError::new(format!("{at}{name}"), "is not a whole number of at least 0")
            })
        })
        .transpose()
}

/// The string `name` of `map`, if it is there.
pub fn optional_string<'a>(
    map: &'a Map<String, Value>,
    at: &str,
    name: &str,
) -> Result<Option<&'a str>, FieldError> {
    map.get(name)
        .map(|v| {
            v.as_str()
                .ok_or_else(|| FieldError::new(format!("{at}{name}"), "is not a string"))
        })
        .transpose()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_fault_names_its_field() {
        let value: Value =
            serde_json::from_str(r#"{"speed": "fast", "seed": -1, "name": 3, "raduis": 1}"#)
                .unwrap();
        let map = object(&value, "cases[0]").unwrap();
        let fault = known(map, "cases[0].", &["speed", "seed", "name"]).unwrap_err();
        assert_eq!(fault.field, "cases[0].raduis");
        assert!(fault.problem.contains("speed, seed, name"), "{fault}");
        let at = "cases[0].";
        assert_eq!(
            number(map, at, "speed").unwrap_err().to_string(),
            "cases[0].speed: is not a number"
        );
        assert_eq!(
            number(map, at, "length").unwrap_err().to_string(),
            "cases[0].length: is missing"
        );
        assert_eq!(optional_number(map, at, "length"), Ok(None));
        assert_eq!(
            optional_count(map, at, "seed").unwrap_err().field,
            "cases[0].seed"
        );
        assert_eq!(
            optional_string(map, at, "name").unwrap_err().field,
            "cases[0].name"
        );
        assert_eq!(
            object(&Value::Null, "x").unwrap_err().problem,
            "is not an object"
        );
    }
}
