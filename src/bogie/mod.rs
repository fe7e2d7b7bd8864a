//! The bogie's physics (spec `bogie-model.md`): its parameters and states, the running
//! speed, the suspension, one wheel's contact (normal and creep force), the equations of
//! motion and the static equilibrium. It stands on the contact table
//! ([`crate::table`]) and on the arithmetic of the four wheels side by side
//! ([`crate::lanes`]). The car-body port is the one way in from a wagon
//! ([`crate::vehicle`]); nothing here knows the wagon, the runs or the FMU.

pub mod car_body_port;
pub mod contact;
pub mod creep_force;
pub mod curving;
pub mod dampers;
pub mod equilibrium;
pub mod model;
pub mod normal_force;
pub mod params;
pub mod rails;
pub mod report;
pub mod speed;
pub mod state;
pub mod suspension;
pub mod track_following;
