//! The whole wagon as one system (`docs/vehicle.md`, "The wagon as one model"): a car
//! body and two bogies, 26 + 26 + 10 = 62 first-order states, for the engine's own
//! integrators. It is the reference the co-simulation is proved against.

use crate::car_body::CarBodyLoads;
use crate::model::{Bogie, ModelError};
use crate::state::STATES;

use super::car_body::{
    derivatives as car_body_derivatives, motion_at, BogiePosition, CarBodyParameterError,
    CarBodyParameters, CAR_BODY_STATES,
};

/// Number of first-order states of the wagon.
pub const WAGON_STATES: usize = 2 * STATES + CAR_BODY_STATES;

/// Index of the first state of each part: the leading bogie's 26, the trailing bogie's
/// 26, then the car body's 10.
pub const fn bogie_offset(position: BogiePosition) -> usize {
    position.index() * STATES
}
pub const CAR_BODY_OFFSET: usize = 2 * STATES;

/// Why the wagon's right-hand side cannot be evaluated: which bogie, and why.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[error("{bogie} bogie: {error}")]
pub struct WagonError {
    pub bogie: BogiePosition,
    pub error: ModelError,
}

/// The wagon: two bogies (each with its own parameters, table and speed) and the car
/// body they carry.
#[derive(Debug, Clone)]
pub struct Wagon {
    bogies: [Bogie; 2],
    car_body: CarBodyParameters,
}

impl Wagon {
    /// The bogies' own car-body inputs are not used: the car body is the wagon's.
    pub fn new(
        leading: Bogie,
        trailing: Bogie,
        car_body: CarBodyParameters,
    ) -> Result<Self, CarBodyParameterError> {
        car_body.validate()?;
        Ok(Self {
            bogies: [leading, trailing],
            car_body,
        })
    }

    pub fn bogie(&self, position: BogiePosition) -> &Bogie {
        &self.bogies[position.index()]
    }

    pub fn bogie_mut(&mut self, position: BogiePosition) -> &mut Bogie {
        &mut self.bogies[position.index()]
    }

    pub fn car_body(&self) -> &CarBodyParameters {
        &self.car_body
    }

    /// The right-hand side of the 62 states.
    pub fn derivatives(
        &self,
        time: f64,
        x: &[f64; WAGON_STATES],
        dx: &mut [f64; WAGON_STATES],
    ) -> Result<(), WagonError> {
        let body = car_body_state(x);
        let mut loads = [CarBodyLoads::default(); 2];
        let mut bogie_dx = [0.0; STATES];
        for position in BogiePosition::BOTH {
            let offset = bogie_offset(position);
            let motion = motion_at(&self.car_body, &body, position);
            loads[position.index()] = self
                .bogie(position)
                .coupled_derivatives(time, &bogie_state(x, position), &motion, &mut bogie_dx)
                .map_err(|error| WagonError {
                    bogie: position,
                    error,
                })?;
            dx[offset..offset + STATES].copy_from_slice(&bogie_dx);
        }
        let mut body_dx = [0.0; CAR_BODY_STATES];
        car_body_derivatives(&self.car_body, &body, &loads, &mut body_dx);
        dx[CAR_BODY_OFFSET..].copy_from_slice(&body_dx);
        Ok(())
    }

    /// What each bogie's secondary suspension exerts on the car body at state x.
    pub fn car_body_loads(&self, x: &[f64; WAGON_STATES]) -> [CarBodyLoads; 2] {
        let body = car_body_state(x);
        BogiePosition::BOTH.map(|position| {
            let motion = motion_at(&self.car_body, &body, position);
            self.bogie(position)
                .car_body_loads_at(&bogie_state(x, position), &motion)
        })
    }
}

/// The 26 states of one bogie within the wagon's.
#[inline]
pub fn bogie_state(x: &[f64; WAGON_STATES], position: BogiePosition) -> [f64; STATES] {
    let offset = bogie_offset(position);
    let mut out = [0.0; STATES];
    out.copy_from_slice(&x[offset..offset + STATES]);
    out
}

/// The car body's 10 states within the wagon's.
#[inline]
pub fn car_body_state(x: &[f64; WAGON_STATES]) -> [f64; CAR_BODY_STATES] {
    let mut out = [0.0; CAR_BODY_STATES];
    out.copy_from_slice(&x[CAR_BODY_OFFSET..]);
    out
}
