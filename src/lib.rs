//! The Cooperrider bogie: a frame and two wheelsets of a four-axle wagon on straight,
//! perfect track (14 degrees of freedom, 26 first-order states), with Hertz normal
//! forces, Kalker creep saturated by Shen–Hedrick–Elkins and wheel/rail geometry from an
//! RSGEO contact table. The reference is `shared/spec/bogie-model.md`.
//!
//! The physics knows nothing of FMI: the FMU layer and the `bogie` command line are
//! thin users of [`simulation::Setup`] and [`simulation::Simulation`].

// `!(x > 0.0)` is the deliberate way to reject NaN together with the out-of-range values.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod bench;
pub mod bogie;
pub mod derailment;
pub mod fmi;
pub mod generator;
pub mod integrator;
pub mod lanes;
pub mod profiles;
pub mod running_safety;
pub mod simulation;
pub mod stability;
pub mod support;
pub mod table;
pub mod track;
pub mod vehicle;

pub use bogie::model::{Bogie, ModelError, ModelOptions};
pub use bogie::params::Parameters;
pub use bogie::speed::SpeedProfile;
pub use simulation::{Disturbance, Setup, Simulation, SimulationError};
pub use table::ContactTable;
