//! The whole wagon (issue 9, `docs/vehicle.md`): a rigid car body carried by two
//! Cooperrider bogies, as one system of 62 states for the engine's integrators.
//!
//! The arrows point one way: the wagon uses the bogie's model ([`crate::bogie::model::Bogie`])
//! through its car-body port; the bogie knows nothing of the wagon.

pub mod car_body;
pub mod track_following;
pub mod wagon;

pub use car_body::{BogiePosition, CarBodyParameters, CAR_BODY_STATES};
pub use wagon::{Wagon, WagonError, WAGON_STATES};
