//! The FMI 2.0 Co-Simulation layer: a thin, safe translation between the C ABI and the
//! engine. `description` is generated from `modelDescription.xml`; `bindings` maps each
//! variable to the engine; `instance` is the state machine; `fmu_state` the serialized
//! states; `ffi` the exported C functions.

pub mod bindings;
pub mod description;
pub mod ffi;
pub mod fmu_state;
pub mod instance;
