//! What every layer uses and no domain owns: numbers as messages show them (`figure`),
//! the text files a run is given read as UTF-8 (`text_file`), the fields of the JSON
//! files it is given (`json_fields`), work on threads beside the calling one
//! (`workers`), and how far a long job has got (`progress`).

pub mod figure;
pub mod json_fields;
pub mod progress;
pub mod text_file;
pub mod workers;
