//! A run of the whole wagon: set-up (each bogie's static equilibrium plus disturbances
//! per bogie and body, the car body at rest), stepping with dense output, and the
//! reported quantities: every bogie quantity of `bogie simulate` prefixed `leading.` or
//! `trailing.`, then the car body's states `car_body.*`.

use std::fmt;
use std::sync::Arc;

use crate::bogie::dampers::SecondaryDampers;
use crate::bogie::model::{Bogie, ModelOptions};
use crate::bogie::params::Parameters;
use crate::bogie::report::{quantity_names, Snapshot, QUANTITY_COUNT};
use crate::bogie::speed::SpeedProfile;
use crate::bogie::state::{Body, Coordinate, STATES};
use crate::bogie::track_following::{
    rail_quantity_names, track_quantity_names, TrackFollowing, TRACK_QUANTITIES,
};
use crate::integrator::{
    IntegrationError, Integrator, IntegratorOptions, Method, OdeSystem, Solver, Statistics,
};
use crate::simulation::wagon_curving::wagon_curving_state;
use crate::simulation::{
    add_disturbances, advance_within, integrate_on_grid, start_state, Disturbance, GridError,
    InitialState, OutputGrid, OutputStop, SimulationError, StepBudget,
};
use crate::support::figure::Figure;
use crate::table::ContactTable;

use crate::vehicle::car_body::{
    BogiePosition, CarBodyParameters, CAR_BODY_STATES, CAR_BODY_STATE_NAMES,
};
use crate::vehicle::wagon::{
    bogie_offset, bogie_state, car_body_state, wagon_state_name, Wagon, WagonError,
    CAR_BODY_OFFSET, WAGON_STATES,
};

impl OdeSystem<WAGON_STATES> for Wagon {
    type Error = WagonError;
    #[inline]
    fn rhs(
        &self,
        t: f64,
        y: &[f64; WAGON_STATES],
        dydt: &mut [f64; WAGON_STATES],
    ) -> Result<(), WagonError> {
        self.derivatives(t, y, dydt)
    }
}

/// An initial displacement of one body of one bogie: `leading.front.y=1e-3`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WagonDisturbance {
    pub bogie: BogiePosition,
    pub disturbance: Disturbance,
}

impl WagonDisturbance {
    /// The published disturbance on the leading bogie: its front wheelset 1e-3 m
    /// laterally.
    pub const DEFAULT: WagonDisturbance = WagonDisturbance {
        bogie: BogiePosition::Leading,
        disturbance: Disturbance::DEFAULT,
    };

    /// Parses `leading.front.y=1e-3` (bogie `leading` or `trailing`, then a bogie
    /// disturbance as `bogie simulate --disturb` takes it).
    pub fn parse(text: &str) -> Result<Self, String> {
        let (bogie, rest) = text.split_once('.').ok_or_else(|| {
            format!("disturbance '{text}' is not of the form bogie.body.coordinate=value")
        })?;
        let bogie = BogiePosition::from_name(bogie.trim()).ok_or_else(|| {
            format!("disturbance '{text}': unknown bogie '{bogie}' (leading, trailing)")
        })?;
        let disturbance =
            Disturbance::parse(rest).map_err(|e| format!("disturbance '{text}': {e}"))?;
        Ok(Self { bogie, disturbance })
    }
}

impl fmt::Display for WagonDisturbance {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}.{}", self.bogie, self.disturbance)
    }
}

/// Why a wagon run could not be set up or did not reach its end.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum WagonRunError {
    #[error("{0}")]
    Setup(String),
    /// No steady curving state to start from ([`InitialState::Curving`] on a track): the
    /// wagon hunts, or rides its flange unsteadily, at this speed in this curve.
    #[error("{0}")]
    Curving(String),
    #[error(
        "integration failed: {}; last accepted state at t = {} s",
        error.describe(wagon_state_name),
        Figure(*last_accepted_time)
    )]
    Integration {
        error: IntegrationError<WagonError>,
        last_accepted_time: f64,
    },
    #[error("output failed at t = {} s: {message}", Figure(*time))]
    Output { time: f64, message: String },
    /// The output callback ended the run ([`OutputStop::Done`]).
    #[error("the run was ended by its observer at t = {} s", Figure(*time))]
    Stopped { time: f64 },
    /// More than the integrator options' `max_steps` between two outputs; the last
    /// accepted state is kept.
    #[error("{0}")]
    StepBudget(StepBudget),
    /// A bogie of the co-simulation could not be set up or failed its step.
    #[error("co-simulation, {bogie} bogie: {error}")]
    CoSimulation {
        bogie: BogiePosition,
        error: Box<SimulationError>,
    },
    /// The co-simulation's car body left the finite numbers in a step from `time`.
    #[error("co-simulation at t = {} s: {message}", Figure(*time))]
    CarBody { time: f64, message: String },
}

/// Everything that defines a wagon run apart from the contact table. Both bogies have
/// the same parameters and model options, and run at the same speed.
///
/// The bogies' `params.m_c` is the mass whose weight their wheelsets carry (the spec's
/// static load); `car_body.mass` is the mass the car body moves with. They are one mass
/// and equal by default (the command line sets both); the heavy-car-body check scales
/// the second alone.
#[derive(Debug, Clone, PartialEq)]
pub struct WagonSetup {
    pub params: Parameters,
    pub car_body: CarBodyParameters,
    pub speed: SpeedProfile,
    pub model: ModelOptions,
    pub disturbances: Vec<WagonDisturbance>,
    pub integrator: IntegratorOptions,
    pub method: Method,
    pub start_time: f64,
    /// The car body's centre of mass displaced at the start: y, z \[m\], ψ, φ, θ \[rad\]
    /// (the car-body FMU's `*_start`), its rates 0; all 0, the default, is at rest in its
    /// static equilibrium.
    pub car_body_start: [f64; 5],
    /// Each bogie's start: the spec's rule, or its quasi-static state at its
    /// disturbances (heights and rolls in equilibrium) under the car body at rest.
    pub initial_state: InitialState,
    /// The car body's track, the bogies at ±l from it; `None`: the spec's straight.
    pub track: Option<TrackFollowing>,
    /// Curves in place of both bogies' linear secondary dampers.
    pub dampers: Option<Arc<SecondaryDampers>>,
}

impl Default for WagonSetup {
    /// 135 m/s, the leading bogie's front wheelset disturbed 1e-3 m, DOPRI5 at
    /// rtol = atol = 1e-6: the published bogie run, under the wagon.
    fn default() -> Self {
        Self {
            params: Parameters::default(),
            car_body: CarBodyParameters::default(),
            speed: SpeedProfile::constant(135.0),
            model: ModelOptions::default(),
            disturbances: vec![WagonDisturbance::DEFAULT],
            integrator: IntegratorOptions::default(),
            method: Method::default(),
            start_time: 0.0,
            car_body_start: [0.0; 5],
            initial_state: InitialState::Spec,
            track: None,
            dampers: None,
        }
    }
}

impl WagonSetup {
    /// The wagon model (both bogies on `table`).
    pub fn wagon(&self, table: Arc<ContactTable>) -> Result<Wagon, WagonRunError> {
        let setup = |e: &dyn fmt::Display| WagonRunError::Setup(e.to_string());
        let mut bogie =
            Bogie::new(self.params, table, self.speed, self.model).map_err(|e| setup(&e))?;
        bogie.set_dampers(self.dampers.clone());
        let mut wagon = Wagon::new(bogie.clone(), bogie, self.car_body).map_err(|e| setup(&e))?;
        wagon.set_track(self.track.clone()).map_err(|e| setup(&e))?;
        Ok(wagon)
    }

    /// The initial state: each bogie's spec initial state (wheelsets at the static
    /// height) with its disturbances, the car body at rest in its static equilibrium
    /// displaced by `car_body_start`; on a track with [`InitialState::Curving`], the
    /// wagon's steady curving state, the disturbances and the car body's displacements
    /// added to it.
    pub fn initial_state(&self, wagon: &Wagon) -> Result<[f64; WAGON_STATES], WagonRunError> {
        let curving = self.initial_state == InitialState::Curving && wagon.track().is_some();
        let mut x = if curving {
            wagon_curving_state(wagon, self.start_time).map_err(WagonRunError::Curving)?
        } else {
            [0.0; WAGON_STATES]
        };
        for position in BogiePosition::BOTH {
            let own: Vec<Disturbance> = self
                .disturbances
                .iter()
                .filter(|d| d.bogie == position)
                .map(|d| d.disturbance)
                .collect();
            let bogie = wagon.bogie(position);
            let failed =
                |e: &dyn fmt::Display| WagonRunError::Setup(format!("{position} bogie: {e}"));
            let offset = bogie_offset(position);
            let part: &mut [f64; STATES] = (&mut x[offset..offset + STATES])
                .try_into()
                .expect("a bogie's 26 states");
            if curving {
                add_disturbances(part, &own).map_err(|e| failed(&e))?;
            } else {
                *part = start_state(bogie, self.initial_state, self.start_time, &own)
                    .map_err(|e| failed(&e))?;
            }
        }
        for (value, start) in x[CAR_BODY_OFFSET..].iter_mut().zip(self.car_body_state()) {
            *value += start;
        }
        Ok(x)
    }

    /// The car body's ten states at the start: `car_body_start`'s displacements, rates 0.
    pub fn car_body_state(&self) -> [f64; CAR_BODY_STATES] {
        let mut x = [0.0; CAR_BODY_STATES];
        for (k, value) in self.car_body_start.iter().enumerate() {
            x[2 * k] = *value;
        }
        x
    }

    /// Builds the wagon and its initial state and starts the integrator.
    pub fn build(&self, table: Arc<ContactTable>) -> Result<WagonSimulation, WagonRunError> {
        let wagon = self.wagon(table)?;
        let x0 = self.initial_state(&wagon)?;
        WagonSimulation::new(wagon, x0, self.start_time, self.method, self.integrator)
    }
}

/// A running wagon simulation: the model and its integrator.
#[derive(Debug, Clone)]
pub struct WagonSimulation {
    wagon: Wagon,
    solver: Solver<WAGON_STATES>,
}

impl WagonSimulation {
    pub fn new(
        wagon: Wagon,
        x0: [f64; WAGON_STATES],
        t0: f64,
        method: Method,
        options: IntegratorOptions,
    ) -> Result<Self, WagonRunError> {
        options.validate().map_err(WagonRunError::Setup)?;
        let mut solver = Solver::new(method, options);
        solver
            .start(&wagon, t0, &x0)
            .map_err(|error| WagonRunError::Integration {
                error,
                last_accepted_time: t0,
            })?;
        Ok(Self { wagon, solver })
    }

    pub fn wagon(&self) -> &Wagon {
        &self.wagon
    }

    pub fn time(&self) -> f64 {
        self.solver.time()
    }

    pub fn state(&self) -> &[f64; WAGON_STATES] {
        self.solver.state()
    }

    pub fn statistics(&self) -> Statistics {
        self.solver.statistics()
    }

    pub fn method(&self) -> Method {
        self.solver.method()
    }

    /// Integrates until the state is exactly at `t`, within the step budget of the
    /// integrator's options.
    pub fn advance_to(&mut self, t: f64) -> Result<(), WagonRunError> {
        let budget = self.solver.options().max_steps;
        advance_within(&mut self.solver, &self.wagon, t, budget).map_err(|e| self.grid_failed(e))
    }

    /// The number of rows [`WagonSimulation::run`] would output (as
    /// [`crate::Simulation::output_points`]).
    pub fn output_points(&self, t_end: f64, interval: f64) -> Result<u64, WagonRunError> {
        OutputGrid::new(self.time(), t_end, interval)
            .map(|grid| grid.points())
            .map_err(WagonRunError::Setup)
    }

    /// Integrates to `t_end` with outputs on the grid `t0 + k·interval` and at `t_end`
    /// (as [`crate::Simulation::run`]).
    pub fn run<F>(&mut self, t_end: f64, interval: f64, output: F) -> Result<(), WagonRunError>
    where
        F: FnMut(f64, &[f64; WAGON_STATES]) -> Result<(), OutputStop>,
    {
        integrate_on_grid(&mut self.solver, &self.wagon, t_end, interval, output)
            .map_err(|e| self.grid_failed(e))
    }

    fn grid_failed(&self, error: GridError<WagonError>) -> WagonRunError {
        match error {
            GridError::Setup(message) => WagonRunError::Setup(message),
            GridError::Output { time, message } => WagonRunError::Output { time, message },
            GridError::Stopped { time } => WagonRunError::Stopped { time },
            GridError::StepBudget(budget) => WagonRunError::StepBudget(budget),
            GridError::Integration(error) => WagonRunError::Integration {
                error,
                last_accepted_time: self.solver.time(),
            },
        }
    }
}

/// Number of reported wagon quantities (everything but time).
pub const WAGON_QUANTITY_COUNT: usize = 1 + 2 * (QUANTITY_COUNT - 1) + CAR_BODY_STATES;

/// Names of the reported wagon quantities (without `time`): `V`, each bogie's
/// quantities of [`quantity_names`] but `V`, prefixed `leading.` and `trailing.` (its
/// `car_body.F_y` … are its loads on the car body), then `car_body.y` … `car_body.theta_dot`.
pub fn wagon_quantity_names() -> Vec<String> {
    let bogie_names = quantity_names();
    let mut names = vec!["V".to_string()];
    for position in BogiePosition::BOTH {
        names.extend(bogie_names[1..].iter().map(|n| format!("{position}.{n}")));
    }
    names.extend(CAR_BODY_STATE_NAMES.iter().map(|n| format!("car_body.{n}")));
    names
}

/// On a track, the quantities that follow [`wagon_quantity_names`]: each bogie's
/// `front.s` … `frame.cant`, prefixed, then `car_body.s`, `car_body.kappa`,
/// `car_body.cant`.
pub fn wagon_track_names() -> Vec<String> {
    let mut names: Vec<String> = BogiePosition::BOTH
        .iter()
        .flat_map(|p| {
            track_quantity_names()
                .into_iter()
                .map(move |n| format!("{p}.{n}"))
        })
        .collect();
    names.extend(TRACK_QUANTITIES.iter().map(|q| format!("car_body.{q}")));
    names
}

/// On irregular rails, after [`wagon_track_names`]: each bogie's wheelsets' rails
/// (`leading.front.rail.lateral` …).
pub fn wagon_rail_names() -> Vec<String> {
    BogiePosition::BOTH
        .iter()
        .flat_map(|p| {
            rail_quantity_names()
                .into_iter()
                .map(move |n| format!("{p}.{n}"))
        })
        .collect()
}

/// The reported wagon quantities at (t, x), in the order of [`wagon_quantity_names`],
/// and on a track those of [`wagon_track_names`] after them, on irregular rails those
/// of [`wagon_rail_names`] last.
pub fn wagon_quantities(
    wagon: &Wagon,
    time: f64,
    x: &[f64; WAGON_STATES],
) -> Result<Vec<f64>, WagonError> {
    let body = car_body_state(x);
    let mut out = Vec::with_capacity(WAGON_QUANTITY_COUNT);
    let track = wagon.car_body_track(time)?;
    let motions = wagon.car_body_at_bogies(track.as_ref(), &body);
    for position in BogiePosition::BOTH {
        let bogie = wagon.bogie(position);
        let motion = &motions[position.index()];
        let snapshot = Snapshot::evaluate_with(bogie, time, &bogie_state(x, position), motion)
            .map_err(|error| WagonError {
                bogie: position,
                error,
            })?;
        let values = snapshot.values();
        if out.is_empty() {
            out.push(values[0]);
        }
        out.extend_from_slice(&values[1..]);
    }
    out.extend_from_slice(&body);
    if let (Some(track), Some(own)) = (&track, wagon.track()) {
        let mut terms = Vec::with_capacity(2);
        for position in BogiePosition::BOTH {
            let bogie = wagon.bogie(position);
            let own_terms = bogie.track_terms(time).map_err(|error| WagonError {
                bogie: position,
                error,
            })?;
            out.extend_from_slice(&own_terms.map_or([0.0; 9], |t| t.values()));
            terms.push((own_terms, bogie.params().a));
        }
        let leading = wagon.bogie(BogiePosition::Leading);
        out.extend_from_slice(&[
            own.distance_at(leading.speed(), time),
            track.point.curvature,
            track.point.cant,
        ]);
        if own.rails.is_some() {
            for (own_terms, a) in terms {
                out.extend_from_slice(&own_terms.map_or([0.0; 8], |t| t.rail_values(a)));
            }
        }
    }
    Ok(out)
}

/// The state index of `coordinate`'s position of `body` of the bogie at `position`.
pub fn wagon_position_index(position: BogiePosition, body: Body, coordinate: Coordinate) -> usize {
    bogie_offset(position) + crate::bogie::state::position_index(body, coordinate)
}
