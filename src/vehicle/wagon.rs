//! The whole wagon as one system (`docs/vehicle.md`, "The wagon as one model"): a car
//! body and two bogies, 26 + 26 + 10 = 62 first-order states, for the engine's own
//! integrators. It is the reference the co-simulation is proved against.

use crate::bogie::car_body_port::{CarBodyLoads, CarBodyMotion};
use crate::bogie::model::{Bogie, ModelError};
use crate::bogie::params::ParameterError;
use crate::bogie::state::STATES;
use crate::bogie::track_following::TrackFollowing;

use super::track_following::{bogie_track, suspension_height, CarBodyTrack};

use super::car_body::{
    derivatives as car_body_derivatives, motion_at, BogiePosition, CarBodyParameterError,
    CarBodyParameters, CAR_BODY_STATES, CAR_BODY_STATE_NAMES,
};

/// Number of first-order states of the wagon.
pub const WAGON_STATES: usize = 2 * STATES + CAR_BODY_STATES;

/// Index of the first state of each part: the leading bogie's 26, the trailing bogie's
/// 26, then the car body's 10.
pub const fn bogie_offset(position: BogiePosition) -> usize {
    position.index() * STATES
}
pub const CAR_BODY_OFFSET: usize = 2 * STATES;

/// The name of the wagon's state `index` as the CSV names it (`leading.front.y`,
/// `car_body.psi_dot`); `None` past the last.
pub fn wagon_state_name(index: usize) -> Option<String> {
    if index < CAR_BODY_OFFSET {
        let position = BogiePosition::BOTH[index / STATES];
        let names = crate::bogie::state::state_names();
        Some(format!("{position}.{}", names[index % STATES]))
    } else {
        CAR_BODY_STATE_NAMES
            .get(index - CAR_BODY_OFFSET)
            .map(|name| format!("car_body.{name}"))
    }
}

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
    /// The car body's track (the bogies' follow from it); `None`: the spec's straight.
    track: Option<TrackFollowing>,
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
            track: None,
        })
    }

    /// Runs the wagon on `track`, the car body's centre at its distance, the bogies at
    /// ±l from it (`None`: the spec's straight, perfect track).
    pub fn set_track(&mut self, track: Option<TrackFollowing>) -> Result<(), ParameterError> {
        let l = self.car_body.l;
        for position in BogiePosition::BOTH {
            let own = track.as_ref().map(|t| bogie_track(t, position, l));
            self.bogies[position.index()].set_track(own)?;
        }
        self.track = track;
        Ok(())
    }

    pub fn track(&self) -> Option<&TrackFollowing> {
        self.track.as_ref()
    }

    /// The car body's track terms at `time` (`None` on the spec's track).
    pub fn car_body_track(&self, time: f64) -> Result<Option<CarBodyTrack>, WagonError> {
        let Some(track) = &self.track else {
            return Ok(None);
        };
        let leading = self.bogie(BogiePosition::Leading);
        let v = leading.speed_at(time).map_err(|error| WagonError {
            bogie: BogiePosition::Leading,
            error,
        })?;
        Ok(Some(CarBodyTrack::at(
            track,
            leading.speed(),
            time,
            v,
            &self.car_body,
            suspension_height(leading.params()),
        )))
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
        let (bogie_x, body) = parts(x);
        let (bogie_dx, body_dx) = parts_mut(dx);
        let track = self.car_body_track(time)?;
        let motions = self.car_body_at_bogies(track.as_ref(), body);
        let mut loads = [CarBodyLoads::default(); 2];
        for (position, dx) in BogiePosition::BOTH.into_iter().zip(bogie_dx) {
            let motion = &motions[position.index()];
            loads[position.index()] = self
                .bogie(position)
                .coupled_derivatives(time, bogie_x[position.index()], motion, dx)
                .map_err(|error| WagonError {
                    bogie: position,
                    error,
                })?;
        }
        car_body_derivatives(&self.car_body, body, &loads, body_dx);
        if let Some(track) = &track {
            track.add_frame_accelerations(self.bogie(BogiePosition::Leading).params().g, body_dx);
        }
        Ok(())
    }

    /// What each bogie's secondary suspension exerts on the car body at (time, x).
    pub fn car_body_loads(
        &self,
        time: f64,
        x: &[f64; WAGON_STATES],
    ) -> Result<[CarBodyLoads; 2], WagonError> {
        let (bogie_x, body) = parts(x);
        let motions = self.car_body_at_bogies(self.car_body_track(time)?.as_ref(), body);
        Ok(BogiePosition::BOTH.map(|position| {
            self.bogie(position)
                .car_body_loads_at(bogie_x[position.index()], &motions[position.index()])
        }))
    }

    /// The car body's motion at each bogie's secondary suspension (by
    /// [`BogiePosition::index`]) at its state `body`: on a track in that bogie's track
    /// system (`track`, [`Wagon::car_body_track`]).
    pub fn car_body_at_bogies(
        &self,
        track: Option<&CarBodyTrack>,
        body: &[f64; CAR_BODY_STATES],
    ) -> [CarBodyMotion; 2] {
        BogiePosition::BOTH.map(|position| {
            let motion = motion_at(&self.car_body, body, position);
            match track {
                Some(track) => track.motion_at_bogie(motion, position),
                None => motion,
            }
        })
    }
}

const LAYOUT: &str = "the wagon's states are its two bogies' and then its car body's";

/// The wagon's states in place, without a copy: the two bogies' (by
/// [`BogiePosition::index`]) and the car body's.
fn parts(x: &[f64; WAGON_STATES]) -> ([&[f64; STATES]; 2], &[f64; CAR_BODY_STATES]) {
    // The lengths are constants, so these splits cannot fail.
    let (leading, rest) = x.split_first_chunk::<STATES>().expect(LAYOUT);
    let (trailing, body) = rest.split_first_chunk::<STATES>().expect(LAYOUT);
    ([leading, trailing], body.try_into().expect(LAYOUT))
}

/// [`parts`] for writing.
fn parts_mut(
    x: &mut [f64; WAGON_STATES],
) -> ([&mut [f64; STATES]; 2], &mut [f64; CAR_BODY_STATES]) {
    let (leading, rest) = x.split_first_chunk_mut::<STATES>().expect(LAYOUT);
    let (trailing, body) = rest.split_first_chunk_mut::<STATES>().expect(LAYOUT);
    ([leading, trailing], body.try_into().expect(LAYOUT))
}

/// The 26 states of one bogie within the wagon's.
#[inline]
pub fn bogie_state(x: &[f64; WAGON_STATES], position: BogiePosition) -> [f64; STATES] {
    *parts(x).0[position.index()]
}

/// The car body's 10 states within the wagon's.
#[inline]
pub fn car_body_state(x: &[f64; WAGON_STATES]) -> [f64; CAR_BODY_STATES] {
    *parts(x).1
}
