//! A track described in a JSON file (`docs/track.md`, "A track file"): its sections and,
//! optionally, a file of measured irregularities beside it. Every fault names the file
//! and the field (`sections[2].curve.radius`), and no unknown field passes unread.

use std::path::{Path, PathBuf};

use serde_json::{Map, Value};
use thiserror::Error;

use super::generated::geometry_from_file;
use super::irregularities::MeasuredGeometry;
use super::{Alignment, Section, TrackError};
use crate::support::figure::Figure;
use crate::support::text_file;

/// A track as its file describes it.
#[derive(Debug, Clone, PartialEq)]
pub struct Track {
    pub alignment: Alignment,
    /// The irregularities, measured or generated, if the file names them.
    pub irregularities: Option<MeasuredGeometry>,
}

/// Why a track file cannot be used.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum TrackFileError {
    #[error("track {path}: {problem}")]
    Unreadable { path: String, problem: String },
    #[error("track {path}: {field}: {problem}")]
    Field {
        path: String,
        field: String,
        problem: String,
    },
    #[error("track {path}: {error}")]
    Alignment { path: String, error: TrackError },
    /// The irregularities' file cannot be used: its own message, naming it.
    #[error("{0}")]
    Irregularities(String),
}

impl Track {
    /// Reads the track file at `path`; a relative irregularities path is taken from the
    /// file's folder, and generated irregularities take `seed` where given.
    /// `wheelbase` \[m\] bounds the transitions (`Alignment::new`).
    pub fn from_file(
        path: &Path,
        wheelbase: f64,
        seed: Option<u64>,
    ) -> Result<Self, TrackFileError> {
        let shown = path.display().to_string();
        let text = text_file::read(path).map_err(|e| TrackFileError::Unreadable {
            path: shown.clone(),
            problem: match e.line {
                Some(line) => format!("line {line}: {}", e.problem),
                None => e.problem,
            },
        })?;
        let folder = path.parent().unwrap_or(Path::new("."));
        Self::from_text(&text, &shown, folder, wheelbase, seed)
    }

    /// The track file's `text`, named `shown` in its errors, its relative
    /// irregularities path taken from `folder` ([`Track::from_file`]).
    pub fn from_text(
        text: &str,
        shown: &str,
        folder: &Path,
        wheelbase: f64,
        seed: Option<u64>,
    ) -> Result<Self, TrackFileError> {
        let shown = shown.to_string();
        Self::parse(text, folder, wheelbase, seed).map_err(|fault| match fault {
            Fault::Json(problem) => TrackFileError::Unreadable {
                path: shown.clone(),
                problem,
            },
            Fault::Field(field, problem) => TrackFileError::Field {
                path: shown.clone(),
                field,
                problem,
            },
            Fault::Alignment(error) => TrackFileError::Alignment {
                path: shown.clone(),
                error,
            },
            Fault::Irregularities(error) => TrackFileError::Irregularities(error),
        })
    }

    fn parse(text: &str, folder: &Path, wheelbase: f64, seed: Option<u64>) -> Result<Self, Fault> {
        let value: Value =
            serde_json::from_str(text).map_err(|e| Fault::Json(format!("not JSON: {e}")))?;
        let top = object(&value, "the file")?;
        known(top, "", &["sections", "irregularities"])?;
        let list = top
            .get("sections")
            .ok_or_else(|| Fault::Field("sections".into(), "is missing".into()))?
            .as_array()
            .ok_or_else(|| Fault::Field("sections".into(), "is not a list".into()))?;
        let sections = list
            .iter()
            .enumerate()
            .map(|(k, v)| section(v, &format!("sections[{k}]")))
            .collect::<Result<Vec<_>, _>>()?;
        let alignment =
            Alignment::new(&sections, wheelbase).map_err(|e| in_the_file(e, &sections))?;
        let irregularities = match top.get("irregularities") {
            None => None,
            Some(Value::String(file)) => {
                let path: PathBuf = folder.join(file);
                Some(geometry_from_file(&path, seed).map_err(Fault::Irregularities)?)
            }
            Some(_) => {
                return Err(Fault::Field(
                    "irregularities".into(),
                    "is not the path of a file (a string)".into(),
                ))
            }
        };
        Ok(Self {
            alignment,
            irregularities,
        })
    }
}

/// The alignment's fault with the file's own names: `sections[2].curve.radius` for the
/// third section's radius (the alignment counts sections from 1).
fn in_the_file(error: TrackError, sections: &[Section]) -> Fault {
    let path = |section: usize| {
        let kind = match sections.get(section - 1) {
            Some(Section::Straight { .. }) => "straight",
            Some(Section::Transition { .. }) => "transition",
            _ => "curve",
        };
        format!("sections[{}].{kind}", section - 1)
    };
    match error {
        TrackError::Value {
            section,
            field,
            value,
            reason,
        } => {
            let at = match sections.get(section - 1) {
                Some(Section::Curve { .. }) => format!("{}.{field}", path(section)),
                _ => path(section),
            };
            Fault::Field(at, format!("{} {reason}", Figure(value)))
        }
        TrackError::TransitionAtAnEnd { section }
        | TrackError::TransitionAfterTransition { section }
        | TrackError::TransitionShorterThanWheelbase { section, .. } => {
            let whole = error.to_string();
            let reason = whole.split_once(": ").map_or(whole.as_str(), |(_, r)| r);
            Fault::Field(path(section), reason.to_string())
        }
        TrackError::Empty => Fault::Alignment(error),
    }
}

enum Fault {
    Json(String),
    Field(String, String),
    Alignment(TrackError),
    Irregularities(String),
}

fn object<'a>(value: &'a Value, field: &str) -> Result<&'a Map<String, Value>, Fault> {
    value
        .as_object()
        .ok_or_else(|| Fault::Field(field.to_string(), "is not an object".into()))
}

/// Refuses a field the format does not have (a misspelt "raduis" would be ignored).
fn known(map: &Map<String, Value>, at: &str, names: &[&str]) -> Result<(), Fault> {
    match map.keys().find(|k| !names.contains(&k.as_str())) {
        None => Ok(()),
        Some(unknown) => Err(Fault::Field(
            format!("{at}{unknown}"),
            format!("is not a field here (the fields are {})", names.join(", ")),
        )),
    }
}

fn number(map: &Map<String, Value>, at: &str, name: &str) -> Result<f64, Fault> {
    map.get(name)
        .ok_or_else(|| Fault::Field(format!("{at}{name}"), "is missing".into()))?
        .as_f64()
        .ok_or_else(|| Fault::Field(format!("{at}{name}"), "is not a number".into()))
}

/// One section: `{"straight": LENGTH}`, `{"transition": LENGTH}` or
/// `{"curve": {"length": L, "radius": R, "cant": PHI}}`.
fn section(value: &Value, at: &str) -> Result<Section, Fault> {
    let map = object(value, at)?;
    let [(kind, body)] = map.iter().collect::<Vec<_>>()[..] else {
        return Err(Fault::Field(
            at.to_string(),
            "must have one field: straight, transition or curve".into(),
        ));
    };
    let here = format!("{at}.{kind}");
    let length = |v: &Value| {
        v.as_f64()
            .ok_or_else(|| Fault::Field(here.clone(), "is not a length in metres".into()))
    };
    match kind.as_str() {
        "straight" => Ok(Section::Straight {
            length: length(body)?,
        }),
        "transition" => Ok(Section::Transition {
            length: length(body)?,
        }),
        "curve" => {
            let curve = object(body, &here)?;
            let prefix = format!("{here}.");
            known(curve, &prefix, &["length", "radius", "cant"])?;
            Ok(Section::Curve {
                length: number(curve, &prefix, "length")?,
                radius: number(curve, &prefix, "radius")?,
                cant: match curve.get("cant") {
                    None => 0.0,
                    Some(_) => number(curve, &prefix, "cant")?,
                },
            })
        }
        _ => Err(Fault::Field(
            format!("{at}.{kind}"),
            "is not a section (straight, transition or curve)".into(),
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const WHEELBASE: f64 = 2.148;

    fn folder() -> PathBuf {
        let dir = std::env::temp_dir().join(format!("cooperrider-track-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    #[test]
    fn a_file_gives_its_alignment_and_its_irregularities() {
        let dir = folder().join("good");
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(
            dir.join("measured.csv"),
            "s,lateral,vertical,cross_level,gauge\n0,0,0,0,0\n10,1e-3,0,0,0\n",
        )
        .unwrap();
        let file = dir.join("track.json");
        std::fs::write(
            &file,
            r#"{"sections": [{"straight": 100}, {"transition": 50},
                             {"curve": {"length": 200, "radius": -1600, "cant": -0.0733}}],
                "irregularities": "measured.csv"}"#,
        )
        .unwrap();
        let track = Track::from_file(&file, WHEELBASE, None).unwrap();
        let expected = Alignment::new(
            &[
                Section::Straight { length: 100.0 },
                Section::Transition { length: 50.0 },
                Section::Curve {
                    length: 200.0,
                    radius: -1600.0,
                    cant: -0.0733,
                },
            ],
            WHEELBASE,
        )
        .unwrap();
        assert_eq!(track.alignment, expected);
        assert_eq!(track.irregularities.unwrap().at(5.0).values[0], 5e-4);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn every_fault_names_the_file_and_the_field() {
        let dir = folder().join("bad");
        std::fs::create_dir_all(&dir).unwrap();
        let file = dir.join("t.json");
        let shown = file.display().to_string();
        for (text, message) in [
            ("[1]", "the file: is not an object".to_string()),
            ("{", "not JSON: EOF while parsing an object at line 1 column 1".into()),
            ("{}", "sections: is missing".into()),
            (r#"{"sections": [], "speed": 3}"#, "speed: is not a field here (the fields are sections, irregularities)".into()),
            (r#"{"sections": []}"#, "the track has no section".into()),
            (r#"{"sections": [{"curve": {"length": 10, "raduis": 600}}]}"#,
             "sections[0].curve.raduis: is not a field here (the fields are length, radius, cant)".into()),
            (r#"{"sections": [{"curve": {"length": 10}}]}"#, "sections[0].curve.radius: is missing".into()),
            (r#"{"sections": [{"curve": {"length": 10, "radius": 0.5}}]}"#,
             "sections[0].curve.radius: 0.5 is below 1 m in size".into()),
            (r#"{"sections": [{"straight": -3}]}"#, "sections[0].straight: -3 must be finite and > 0 m".into()),
            (r#"{"sections": [{"straight": 10}, {"transition": 1}, {"curve": {"length": 1, "radius": 600}}]}"#,
             "sections[1].transition: the transition of 1 m is shorter than the wheelbase 2.148 m".into()),
            (r#"{"sections": [{"straight": "long"}]}"#, "sections[0].straight: is not a length in metres".into()),
            (r#"{"sections": [{"spiral": 10}]}"#, "sections[0].spiral: is not a section (straight, transition or curve)".into()),
            (r#"{"sections": [{"straight": 1, "curve": {}}]}"#,
             "sections[0]: must have one field: straight, transition or curve".into()),
            (r#"{"sections": [{"straight": 1}], "irregularities": 3}"#,
             "irregularities: is not the path of a file (a string)".into()),
        ] {
            std::fs::write(&file, text).unwrap();
            let error = Track::from_file(&file, WHEELBASE, None).unwrap_err();
            assert_eq!(error.to_string(), format!("track {shown}: {message}"), "{text}");
        }
        std::fs::write(
            &file,
            r#"{"sections": [{"straight": 1}], "irregularities": "none.csv"}"#,
        )
        .unwrap();
        let error = Track::from_file(&file, WHEELBASE, None)
            .unwrap_err()
            .to_string();
        assert!(
            error.starts_with(&format!(
                "track geometry {}: cannot be read",
                dir.join("none.csv").display()
            )),
            "{error}"
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
