//! The wagon as a co-simulation, run inside the engine (docs/vehicle.md, "The
//! co-simulation"): the Jacobi master of the Python side's
//! `cooperrider_bogie.cosimulation.fmpy_master` over the pieces the FMUs step — two
//! bogie [`Simulation`]s, each advanced over a communication step with the car body's
//! motion as its input, and the car body's closed-form step (V27) under the bogies'
//! loads. Analyses too long for a Python master (the v_C search) run on it,
//! and a test checks it against the FMPy master over the FMUs themselves.
//!
//! One communication step from t_k to t_k + h, as the FMPy master does it:
//! 1. every output at t_k: each bogie's loads on the car body (with the car body's motion
//!    the bogie last had as its input, extrapolated to t_k), the car body's motion at
//!    each bogie;
//! 2. every input set to the output it is wired to; with extrapolation each input also
//!    gets the derivative (u_k − u_{k−1})/h of its last two values (none on the first
//!    step, which holds them);
//! 3. each part advanced to t_k + h on its own.

use std::sync::Arc;

use crate::bogie::car_body_port::{CarBodyInput, CarBodyLoads, CarBodyMotion};
use crate::bogie::state::STATES;
use crate::simulation::{
    check_point_count, InitialState, OutputStop, Setup, Simulation, SimulationError,
};
use crate::support::figure::Figure;
use crate::table::ContactTable;

use crate::simulation::wagon::{WagonRunError, WagonSetup};
use crate::vehicle::car_body::{
    advance, motion_at, overflow, BogiePosition, CarBodyParameters, CAR_BODY_STATES,
};
use crate::vehicle::track_following::{bogie_track, suspension_height, CarBodyOnTrack};
use crate::vehicle::wagon::{
    bogie_offset, bogie_state, car_body_state, CAR_BODY_OFFSET, WAGON_STATES,
};

/// How the master passes values between communication points.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Coupling {
    /// The communication step h \[s\].
    pub step: f64,
    /// Inputs extrapolated linearly from their last two values (the FMUs'
    /// fmi2SetRealInputDerivatives), else held over the step (as libcosim does).
    pub extrapolate: bool,
}

impl Coupling {
    /// The figures' coupling: 1 ms, extrapolated inputs.
    pub const DEFAULT: Coupling = Coupling {
        step: 1e-3,
        extrapolate: true,
    };

    pub fn validate(&self) -> Result<(), String> {
        if self.step.is_finite() && self.step > 0.0 {
            Ok(())
        } else {
            Err(format!(
                "communication step {} s must be positive and finite",
                Figure(self.step)
            ))
        }
    }
}

impl std::fmt::Display for Coupling {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let inputs = if self.extrapolate {
            "extrapolated"
        } else {
            "held"
        };
        write!(f, "communication step {} s, inputs {inputs}", self.step)
    }
}

/// Values on the connections: each bogie's four loads, then the car body's eight motion
/// values at each bogie (the order of [`BogiePosition::BOTH`]).
const LOADS: usize = 4;
const MOTIONS: usize = 8;
const CONNECTIONS: usize = 2 * (LOADS + MOTIONS);

fn load_slot(position: BogiePosition) -> usize {
    position.index() * LOADS
}

fn motion_slot(position: BogiePosition) -> usize {
    2 * LOADS + position.index() * MOTIONS
}

/// A running co-simulation of the wagon.
#[derive(Debug, Clone)]
pub struct CoSimulation {
    bogies: [Simulation; 2],
    car_body: CarBodyParameters,
    car_body_state: [f64; CAR_BODY_STATES],
    /// The car body's track, as `CarBody.fmu` has it; `None`: the spec's straight.
    car_body_track: Option<CarBodyOnTrack>,
    /// The car body's loads over the current step and their rates.
    car_body_loads: [CarBodyLoads; 2],
    car_body_load_rates: [CarBodyLoads; 2],
    coupling: Coupling,
    /// Communication points are `origin + k·step`, by multiplication.
    origin: f64,
    steps: u64,
    time: f64,
    /// The values last passed, for the extrapolation.
    previous: Option<[f64; CONNECTIONS]>,
    /// The wagon's state vector (leading, trailing bogie, car body) at `time`.
    state: [f64; WAGON_STATES],
}

impl CoSimulation {
    /// The car body's track of `setup`, as `CarBody.fmu` takes it.
    fn car_body_track(setup: &WagonSetup) -> Option<CarBodyOnTrack> {
        setup.track.as_ref().map(|track| CarBodyOnTrack {
            track: track.clone(),
            speed: setup.speed,
            height: suspension_height(&setup.params),
            g: setup.params.g,
        })
    }

    /// The car body's motion at each bogie in the state `x` at `time`: on a track in
    /// that bogie's track system.
    fn car_body_motions(
        car_body: &CarBodyParameters,
        track: Option<&CarBodyOnTrack>,
        x: &[f64; CAR_BODY_STATES],
        time: f64,
    ) -> Result<[CarBodyMotion; 2], WagonRunError> {
        match track {
            Some(track) => track
                .motion_at_bogies(car_body, x, time)
                .map_err(|message| WagonRunError::CarBody { time, message }),
            None => Ok(BogiePosition::BOTH.map(|position| motion_at(car_body, x, position))),
        }
    }

    /// Each bogie's FMU set-up from the wagon's: its own disturbances; its input the
    /// car body's motion at it, `motion`; on a track at ±l from the car body, the car
    /// body's quasi-static load not its own (`CarBody.fmu` has it).
    fn bogie_setup(setup: &WagonSetup, motion: CarBodyMotion, position: BogiePosition) -> Setup {
        Setup {
            params: setup.params,
            speed: setup.speed,
            model: setup.model,
            car_body: CarBodyInput::constant(motion),
            disturbances: setup
                .disturbances
                .iter()
                .filter(|d| d.bogie == position)
                .map(|d| d.disturbance)
                .collect(),
            integrator: setup.integrator,
            method: setup.method,
            start_time: setup.start_time,
            initial_state: setup.initial_state,
            track: setup
                .track
                .as_ref()
                .map(|track| bogie_track(track, position, setup.car_body.l)),
            dampers: setup.dampers.clone(),
        }
    }

    /// The wagon of `setup` from its initial state: each bogie's static equilibrium with
    /// its disturbances, the car body at rest (displaced by `car_body_start`), as the
    /// FMUs start; each bogie's input the car body's motion there.
    pub fn new(
        setup: &WagonSetup,
        table: Arc<ContactTable>,
        coupling: Coupling,
    ) -> Result<Self, WagonRunError> {
        check(setup, coupling)?;
        // On a track the curving start is the whole wagon's (each bogie's alone would
        // not be in balance with the car body): the run starts from that state.
        if setup.track.is_some() && setup.initial_state == InitialState::Curving {
            let x = setup.initial_state(&setup.wagon(table.clone())?)?;
            return Self::from_state(setup, table, coupling, &x, setup.start_time);
        }
        let x_car_body = setup.car_body_state();
        let track = Self::car_body_track(setup);
        let motions = Self::car_body_motions(
            &setup.car_body,
            track.as_ref(),
            &x_car_body,
            setup.start_time,
        )?;
        let [leading, trailing] = BogiePosition::BOTH.map(|position| {
            Self::bogie_setup(setup, motions[position.index()], position)
                .build(table.clone())
                .map_err(|error| bogie_error(position, error))
        });
        Self::assemble([leading?, trailing?], setup, x_car_body, track, coupling)
    }

    /// The wagon of `setup` from the wagon state `x` at `t0`; each bogie's input starts
    /// at the car body's motion there (a consistent initialization).
    pub fn from_state(
        setup: &WagonSetup,
        table: Arc<ContactTable>,
        coupling: Coupling,
        x: &[f64; WAGON_STATES],
        t0: f64,
    ) -> Result<Self, WagonRunError> {
        check(setup, coupling)?;
        let x_car_body = car_body_state(x);
        let track = Self::car_body_track(setup);
        let motions = Self::car_body_motions(&setup.car_body, track.as_ref(), &x_car_body, t0)?;
        let [leading, trailing] = BogiePosition::BOTH.map(|position| {
            Self::bogie_setup(setup, motions[position.index()], position)
                .build_from(table.clone(), bogie_state(x, position), t0)
                .map_err(|error| bogie_error(position, error))
        });
        Self::assemble([leading?, trailing?], setup, x_car_body, track, coupling)
    }

    fn assemble(
        bogies: [Simulation; 2],
        setup: &WagonSetup,
        car_body_state: [f64; CAR_BODY_STATES],
        car_body_track: Option<CarBodyOnTrack>,
        coupling: Coupling,
    ) -> Result<Self, WagonRunError> {
        let time = bogies[0].time();
        let mut run = Self {
            bogies,
            car_body: setup.car_body,
            car_body_state,
            car_body_track,
            car_body_loads: [CarBodyLoads::default(); 2],
            car_body_load_rates: [CarBodyLoads::default(); 2],
            coupling,
            origin: time,
            steps: 0,
            time,
            previous: None,
            state: [0.0; WAGON_STATES],
        };
        run.gather_state();
        Ok(run)
    }

    pub fn time(&self) -> f64 {
        self.time
    }

    /// The wagon's state (leading bogie, trailing bogie, car body) at [`Self::time`].
    pub fn state(&self) -> &[f64; WAGON_STATES] {
        &self.state
    }

    pub fn coupling(&self) -> Coupling {
        self.coupling
    }

    pub fn bogie(&self, position: BogiePosition) -> &Simulation {
        &self.bogies[position.index()]
    }

    fn gather_state(&mut self) {
        for position in BogiePosition::BOTH {
            let offset = bogie_offset(position);
            self.state[offset..offset + STATES]
                .copy_from_slice(self.bogies[position.index()].state());
        }
        self.state[CAR_BODY_OFFSET..].copy_from_slice(&self.car_body_state);
    }

    /// Every output now, in the connections' order.
    fn outputs(&self) -> Result<[f64; CONNECTIONS], WagonRunError> {
        let mut values = [0.0; CONNECTIONS];
        let motions = Self::car_body_motions(
            &self.car_body,
            self.car_body_track.as_ref(),
            &self.car_body_state,
            self.time,
        )?;
        for position in BogiePosition::BOTH {
            let bogie = &self.bogies[position.index()];
            let loads = bogie.bogie().car_body_loads(bogie.time(), bogie.state());
            let at = load_slot(position);
            values[at..at + LOADS].copy_from_slice(&loads.values());
            let at = motion_slot(position);
            values[at..at + MOTIONS].copy_from_slice(&motions[position.index()].0);
        }
        Ok(values)
    }

    /// One communication step; `watch`, if given, sees its bogie's samples within it.
    fn communicate(&mut self, mut watch: Option<Watch<'_>>) -> Result<(), WagonRunError> {
        let h = self.coupling.step;
        let values = self.outputs()?;
        let rates = match (self.coupling.extrapolate, &self.previous) {
            (true, Some(previous)) => {
                let mut rates = [0.0; CONNECTIONS];
                for k in 0..CONNECTIONS {
                    rates[k] = (values[k] - previous[k]) / h;
                }
                rates
            }
            _ => [0.0; CONNECTIONS],
        };
        self.previous = Some(values);
        let now = self.time;
        // As the FMUs compute it: the master's communication point plus the step.
        let target = (self.origin + self.steps as f64 * h) + h;
        for position in BogiePosition::BOTH {
            let at = motion_slot(position);
            let mut motion = [0.0; MOTIONS];
            let mut motion_rates = [0.0; MOTIONS];
            motion.copy_from_slice(&values[at..at + MOTIONS]);
            motion_rates.copy_from_slice(&rates[at..at + MOTIONS]);
            let at = load_slot(position);
            let mut loads = [0.0; LOADS];
            let mut load_rates = [0.0; LOADS];
            loads.copy_from_slice(&values[at..at + LOADS]);
            load_rates.copy_from_slice(&rates[at..at + LOADS]);
            self.car_body_loads[position.index()] = CarBodyLoads::from_values(loads);
            self.car_body_load_rates[position.index()] = CarBodyLoads::from_values(load_rates);
            let bogie = &mut self.bogies[position.index()];
            let advanced = bogie
                .set_car_body(CarBodyInput::linear(
                    CarBodyMotion(motion),
                    motion_rates,
                    now,
                ))
                .and_then(|()| match &mut watch {
                    Some(w) if w.bogie == position => bogie.run(target, w.sample, |t, x| {
                        (w.output)(t, x);
                        Ok(())
                    }),
                    _ => bogie.advance_to(target),
                });
            advanced.map_err(|error| bogie_error(position, error))?;
        }
        let mut x = self.car_body_state;
        match &self.car_body_track {
            Some(track) => track
                .advance(
                    &self.car_body,
                    &mut x,
                    &self.car_body_loads,
                    &self.car_body_load_rates,
                    now,
                    target,
                )
                .map_err(|message| WagonRunError::CarBody { time: now, message })?,
            None => advance(
                &self.car_body,
                &mut x,
                &self.car_body_loads,
                &self.car_body_load_rates,
                target - now,
            ),
        }
        if let Some(message) = overflow(&x, &self.car_body_loads) {
            return Err(WagonRunError::CarBody { time: now, message });
        }
        self.car_body_state = x;
        self.steps += 1;
        self.time = target;
        self.gather_state();
        Ok(())
    }

    /// Whether `t` is (within rounding) the communication point `origin + k·step`, and k.
    fn communication_index(&self, t: f64) -> Result<u64, WagonRunError> {
        let h = self.coupling.step;
        let k = ((t - self.origin) / h).round();
        check_point_count(k, "communication step", h, t - self.origin)
            .map_err(|e| WagonRunError::Setup(format!("co-simulation: {e}")))?;
        let point = self.origin + k * h;
        if k >= 0.0 && (t - point).abs() <= 1e-9 * h {
            Ok(k as u64)
        } else {
            Err(WagonRunError::Setup(format!(
                "co-simulation: t = {} s is not a communication point {} + k·{} s",
                Figure(t),
                Figure(self.origin),
                Figure(h)
            )))
        }
    }

    /// Steps to the communication point `t_end`.
    pub fn advance_to(&mut self, t_end: f64) -> Result<(), WagonRunError> {
        let last = self.communication_index(t_end)?;
        while self.steps < last {
            self.communicate(None)?;
        }
        Ok(())
    }

    /// The number of communication steps from one output to the next, for an output
    /// `interval` that must be a multiple of the step.
    fn output_every(&self, interval: f64) -> Result<u64, WagonRunError> {
        let ratio = interval / self.coupling.step;
        let every = ratio.round();
        if every >= 1.0 && (ratio - every).abs() <= 1e-9 * every {
            Ok(every as u64)
        } else {
            Err(WagonRunError::Setup(format!(
                "output interval {} s is not a multiple of the communication step {} s",
                Figure(interval),
                Figure(self.coupling.step)
            )))
        }
    }

    /// The number of rows [`CoSimulation::run`] would output from now to `t_end`
    /// every `interval`, or the setup error it would stop with.
    pub fn output_points(&self, t_end: f64, interval: f64) -> Result<u64, WagonRunError> {
        let steps = self.communication_index(t_end)?.saturating_sub(self.steps);
        let every = self.output_every(interval)?;
        Ok(steps / every + 1 + u64::from(steps % every != 0))
    }

    /// Steps to the communication point `t_end`, calling `output(t, x)` at every
    /// `interval`th communication point from now (`interval` a multiple of the step),
    /// with x the wagon's state.
    pub fn run<F>(&mut self, t_end: f64, interval: f64, mut output: F) -> Result<(), WagonRunError>
    where
        F: FnMut(f64, &[f64; WAGON_STATES]) -> Result<(), OutputStop>,
    {
        let last = self.communication_index(t_end)?;
        let every = self.output_every(interval)?;
        let first = self.steps;
        loop {
            if (self.steps - first) % every == 0 || self.steps == last {
                output(self.time, &self.state).map_err(|stop| match stop {
                    OutputStop::Done => WagonRunError::Stopped { time: self.time },
                    OutputStop::Failed(message) => WagonRunError::Output {
                        time: self.time,
                        message,
                    },
                })?;
            }
            if self.steps >= last {
                return Ok(());
            }
            self.communicate(None)?;
        }
    }

    /// Steps to the communication point `t_end`, pushing the state of the bogie at
    /// `watched` every `sample` seconds within each step (its dense output) and at the
    /// step's end, from now.
    pub fn watch<F>(
        &mut self,
        t_end: f64,
        watched: BogiePosition,
        sample: f64,
        mut output: F,
    ) -> Result<(), WagonRunError>
    where
        F: FnMut(f64, &[f64; STATES]),
    {
        let last = self.communication_index(t_end)?;
        output(self.time, self.bogies[watched.index()].state());
        while self.steps < last {
            let start = self.time;
            let mut within = |t: f64, x: &[f64; STATES]| {
                if t > start {
                    output(t, x);
                }
            };
            self.communicate(Some(Watch {
                bogie: watched,
                sample,
                output: &mut within,
            }))?;
        }
        Ok(())
    }
}

/// A bogie watched within a communication step: its states from its dense output at
/// `sample` intervals from the step's start, and at the step's end.
struct Watch<'a> {
    bogie: BogiePosition,
    sample: f64,
    output: &'a mut dyn FnMut(f64, &[f64; STATES]),
}

/// The coupling and the car body of `setup` checked before any part is built.
fn check(setup: &WagonSetup, coupling: Coupling) -> Result<(), WagonRunError> {
    coupling.validate().map_err(WagonRunError::Setup)?;
    setup
        .car_body
        .validate()
        .map_err(|e| WagonRunError::Setup(e.to_string()))
}

fn bogie_error(position: BogiePosition, error: SimulationError) -> WagonRunError {
    WagonRunError::CoSimulation {
        bogie: position,
        error: Box::new(error),
    }
}
