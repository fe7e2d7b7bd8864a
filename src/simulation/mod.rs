//! The runs: the bogie's here (model set-up, the initial state, static equilibrium plus
//! disturbance, stepping with dense output at a fixed output interval), the wagon's as one
//! system in `wagon`, and the wagon co-simulated by the FMUs' master loop in
//! `cosimulation`, and a set of track cases judged by their running-safety figures in
//! `assessment`.

pub mod assessment;
pub mod cosimulation;
pub mod curving;
pub mod track_setup;
pub mod wagon;
pub mod wagon_curving;

pub use wagon::{WagonDisturbance, WagonRunError, WagonSetup, WagonSimulation};

use std::fmt;
use std::sync::Arc;

use nalgebra::{Const, DimMin};

use crate::bogie::car_body_port::CarBodyInput;
use crate::bogie::dampers::SecondaryDampers;
use crate::bogie::equilibrium::{
    quasi_static_state, static_wheelset_height, EquilibriumError, QuasiStaticError,
};
use crate::bogie::model::{Bogie, ModelError, ModelOptions};
use crate::bogie::params::{ParameterError, Parameters};
use crate::bogie::report::Snapshot;
use crate::bogie::speed::{SpeedProfile, LOWEST_VALID_SPEED};
use crate::bogie::state::{position_index, Body, Coordinate, STATES};
use crate::bogie::track_following::{GivenRails, RailSource, TrackFollowing};
use crate::integrator::{
    IntegrationError, Integrator, IntegratorOptions, IntegratorSnapshot, Method, OdeSystem, Solver,
    Statistics,
};
use crate::running_safety::OnlineFigures;
use crate::support::figure::{Figure, Rounded};
use crate::table::ContactTable;

impl OdeSystem<STATES> for Bogie {
    type Error = ModelError;
    #[inline]
    fn rhs(&self, t: f64, y: &[f64; STATES], dydt: &mut [f64; STATES]) -> Result<(), ModelError> {
        self.derivatives(t, y, dydt)
    }
}

/// An initial displacement of one body's lateral, yaw or roll coordinate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Disturbance {
    pub body: Body,
    pub coordinate: Coordinate,
    pub value: f64,
}

impl Disturbance {
    /// The published runs' disturbance: front wheelset 1e-3 m laterally.
    pub const DEFAULT: Disturbance = Disturbance {
        body: Body::Front,
        coordinate: Coordinate::Lateral,
        value: 1e-3,
    };

    /// Parses `front.y=1e-3` (body `front`, `rear` or `frame`; coordinate `y`, `psi` or
    /// `phi`).
    pub fn parse(text: &str) -> Result<Self, String> {
        let (target, value) = text.split_once('=').ok_or_else(|| {
            format!("disturbance '{text}' is not of the form body.coordinate=value")
        })?;
        let (body, coordinate) = target
            .split_once('.')
            .ok_or_else(|| format!("disturbance '{text}': '{target}' is not body.coordinate"))?;
        let body = Body::from_name(body.trim()).ok_or_else(|| {
            format!("disturbance '{text}': unknown body '{body}' (front, rear, frame)")
        })?;
        let coordinate = match Coordinate::from_symbol(coordinate.trim()) {
            Some(c @ (Coordinate::Lateral | Coordinate::Yaw | Coordinate::Roll)) => c,
            _ => {
                let why = "cannot be disturbed (y, psi, phi)";
                return Err(format!(
                    "disturbance '{text}': coordinate '{coordinate}' {why}"
                ));
            }
        };
        let value: f64 = value
            .trim()
            .parse()
            .map_err(|_| format!("disturbance '{text}': '{value}' is not a number"))?;
        if !value.is_finite() {
            return Err(format!("disturbance '{text}': value must be finite"));
        }
        Ok(Self {
            body,
            coordinate,
            value,
        })
    }
}

impl fmt::Display for Disturbance {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{}.{}={}",
            self.body.name(),
            self.coordinate.symbol(),
            self.value
        )
    }
}

/// How the initial state is built from the disturbances.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum InitialState {
    /// The spec's rule ("Initial state"): both wheelsets at the centred static height
    /// z0, everything else zero, plus the disturbances. The default: it is the state the
    /// published results start from, and the one the spec's expected behaviour is stated
    /// for. Consistent for small disturbances (the 1 mm of the published runs).
    #[default]
    Spec,
    /// The spec's state, then the heights and rolls of the free bodies moved to
    /// quasi-static equilibrium for the disturbed lateral positions and yaws
    /// ([`quasi_static_state`]): a large disturbance then starts on loaded, not
    /// overloaded, wheels.
    QuasiStatic,
    /// The quasi-static curving state at the start
    /// ([`crate::bogie::equilibrium::curving_state`]): every position and spin in
    /// equilibrium with the track there (on a constant curve the bogie's
    /// steady curving), then the disturbances added. On the straight, the centred
    /// static state.
    Curving,
}

impl InitialState {
    pub const NAMES: [&'static str; 3] = ["spec", "quasi-static", "curving"];

    pub fn name(self) -> &'static str {
        match self {
            Self::Spec => Self::NAMES[0],
            Self::QuasiStatic => Self::NAMES[1],
            Self::Curving => Self::NAMES[2],
        }
    }

    pub fn from_name(name: &str) -> Option<Self> {
        match name {
            "spec" => Some(Self::Spec),
            "quasi-static" => Some(Self::QuasiStatic),
            "curving" => Some(Self::Curving),
            _ => None,
        }
    }
}

/// A wheel starting with more than this multiple of its static load is reported: the
/// start is far from equilibrium (a large disturbance under the spec's rule).
pub const OVERLOAD_WARNING: f64 = 3.0;

/// Why a simulation could not be set up or did not reach its end.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SimulationError {
    #[error(transparent)]
    Parameter(#[from] ParameterError),
    #[error(transparent)]
    Equilibrium(#[from] EquilibriumError),
    #[error(transparent)]
    QuasiStatic(#[from] QuasiStaticError),
    /// The curving state was not found.
    #[error("the curving initial state: {0}")]
    Curving(#[from] curving::CurvingError),
    #[error("{0}")]
    Setup(String),
    /// Integration failed; the simulation holds the last accepted state at
    /// `last_accepted_time`.
    #[error(
        "integration failed: {}; last accepted state at t = {} s",
        named(error),
        Figure(*last_accepted_time)
    )]
    Integration {
        error: IntegrationError<ModelError>,
        last_accepted_time: f64,
    },
    /// The run took its whole budget of steps (`advance_within`'s, or
    /// [`IntegratorOptions::max_steps`] between two outputs) without reaching its target;
    /// the simulation holds the last accepted state at `reached`.
    #[error("{0}")]
    StepBudget(StepBudget),
    /// The output callback refused a row (e.g. a write error).
    #[error("output failed at t = {} s: {message}", Figure(*time))]
    Output { time: f64, message: String },
    /// The initial state puts a wheel off the contact table (a disturbance too large for
    /// the table's range): the start's fault, found before any step.
    #[error(
        "the initial state is outside the contact table ({0}): a smaller disturbance, or a \
         table of a wider range"
    )]
    StartOffTheTable(ModelError),
    /// The output callback ended the run at `time` ([`OutputStop::Done`]): it had what it
    /// needed. The simulation holds the state there.
    #[error("the run was ended by its observer at t = {} s", Figure(*time))]
    Stopped { time: f64 },
}

/// Why an output callback ends a run before its end time.
#[derive(Debug, Clone, PartialEq)]
pub enum OutputStop {
    /// The callback has what it needs (an analysis that has seen enough); the run's
    /// [`SimulationError::Stopped`] says when.
    Done,
    /// The row could not be taken (e.g. a write error): why.
    Failed(String),
}

impl From<String> for OutputStop {
    fn from(message: String) -> Self {
        Self::Failed(message)
    }
}

/// The integrator's error with a non-finite state component named as the CSV and the
/// FMU name it.
fn named(error: &IntegrationError<ModelError>) -> String {
    error.describe(|i| crate::bogie::state::state_names().get(i).cloned())
}

impl SimulationError {
    /// A wheel left the contact table (the model's flange climbing), or the start put
    /// one off it.
    pub fn left_table(&self) -> bool {
        matches!(
            self,
            SimulationError::Integration {
                error: IntegrationError::System {
                    error: ModelError::LeftTable { .. },
                    ..
                },
                ..
            } | SimulationError::StartOffTheTable(ModelError::LeftTable { .. })
        )
    }
}

/// Everything that defines a run apart from the contact table.
#[derive(Debug, Clone, PartialEq)]
pub struct Setup {
    pub params: Parameters,
    pub speed: SpeedProfile,
    pub model: ModelOptions,
    pub disturbances: Vec<Disturbance>,
    pub integrator: IntegratorOptions,
    pub method: Method,
    pub start_time: f64,
    pub initial_state: InitialState,
    /// The car body's motion at the secondary suspension; fixed in space by default.
    pub car_body: CarBodyInput,
    /// The track when it is not the spec's straight, perfect one.
    pub track: Option<TrackFollowing>,
    /// Curves in place of the spec's linear secondary dampers.
    pub dampers: Option<Arc<SecondaryDampers>>,
}

impl Default for Setup {
    /// The published run: 135 m/s, front wheelset disturbed 1e-3 m, DOPRI5 at
    /// rtol = atol = 1e-6.
    fn default() -> Self {
        Self {
            params: Parameters::default(),
            speed: SpeedProfile::constant(135.0),
            model: ModelOptions::default(),
            disturbances: vec![Disturbance::DEFAULT],
            integrator: IntegratorOptions::default(),
            method: Method::default(),
            start_time: 0.0,
            initial_state: InitialState::default(),
            car_body: CarBodyInput::FIXED,
            track: None,
            dampers: None,
        }
    }
}

impl Setup {
    /// Builds the model and its initial state and starts the integrator.
    pub fn build(&self, table: Arc<ContactTable>) -> Result<Simulation, SimulationError> {
        let bogie = self.bogie(table)?;
        let x0 = start_state(
            &bogie,
            self.initial_state,
            self.start_time,
            &self.disturbances,
        )?;
        // A start whose wheel is off the table is the start's fault, said so, not an
        // integration failure at its first step.
        if let Err(error @ ModelError::LeftTable { .. }) =
            bogie.rhs(self.start_time, &x0, &mut [0.0; STATES])
        {
            return Err(SimulationError::StartOffTheTable(error));
        }
        Simulation::new(bogie, x0, self.start_time, self.method, self.integrator)
    }

    /// Builds the model and starts the integrator from state `x` at time `t0` (the
    /// disturbances, initial-state rule and start time of the set-up are not used).
    pub fn build_from(
        &self,
        table: Arc<ContactTable>,
        x: [f64; STATES],
        t0: f64,
    ) -> Result<Simulation, SimulationError> {
        Simulation::new(self.bogie(table)?, x, t0, self.method, self.integrator)
    }

    /// The model of this set-up: parameters, speed, options, dampers and car-body motion.
    fn bogie(&self, table: Arc<ContactTable>) -> Result<Bogie, SimulationError> {
        let mut bogie = Bogie::new(self.params, table, self.speed, self.model)?;
        bogie.set_dampers(self.dampers.clone());
        bogie
            .set_car_body(self.car_body)
            .map_err(SimulationError::Setup)?;
        bogie.set_track(self.track.clone())?;
        Ok(bogie)
    }
}

/// What a user should know about a start that the model accepts: wheels loaded beyond
/// [`OVERLOAD_WARNING`] times their static load, a speed below the valid range.
pub fn start_warnings(simulation: &Simulation, initial_state: InitialState) -> Vec<String> {
    let bogie = simulation.bogie();
    let mut warnings = Vec::new();
    let speed = bogie.speed().at(simulation.time());
    if speed < LOWEST_VALID_SPEED {
        warnings.push(low_speed_warning(speed));
    }
    let Ok(snapshot) = Snapshot::evaluate(bogie, simulation.time(), simulation.state()) else {
        return warnings;
    };
    let static_load = bogie.static_load() / 2.0;
    if let Some(warning) = radius_warning(bogie, &snapshot, static_load) {
        warnings.push(warning);
    }
    for wheelset in Body::WHEELSETS {
        for side in crate::table::Side::BOTH {
            let load = snapshot.wheel(wheelset, side).normal[2];
            if load > OVERLOAD_WARNING * static_load {
                let hint = match initial_state {
                    InitialState::Spec => {
                        "; the quasi-static initial state starts the disturbed bodies in equilibrium"
                    }
                    InitialState::QuasiStatic | InitialState::Curving => "",
                };
                warnings.push(format!(
                    "the {} {} wheel starts with a vertical normal force of {} MN, {} times its static load of {} MN{hint}",
                    wheelset.name(),
                    side.name(),
                    Rounded(load * 1e-6, 4),
                    Rounded(load / static_load, 1),
                    Rounded(static_load * 1e-6, 4)
                ));
            }
        }
    }
    warnings
}

/// An r0 further than this from the table's rolling radius at the centre \[m\] is
/// reported: the spec's r0 (0.425 m) is within 0.12 mm of both the project's and the
/// reference table's.
pub const RADIUS_WARNING: f64 = 1e-3;

/// The warning for an r0 off the table's wheel: r0 is also the height of the wheelset's
/// centre in the contact geometry (spec, "Normal force"), so the static heights and the
/// wheel loads shift with it.
fn radius_warning(bogie: &Bogie, snapshot: &Snapshot, static_load: f64) -> Option<String> {
    let radius = -bogie
        .wheel_geometry(Body::Front, crate::table::Side::Left, 0.0)
        .ok()?
        .rwz;
    let r0 = bogie.params().r0;
    if !((r0 - radius).abs() > RADIUS_WARNING) {
        return None;
    }
    let loads = Body::WHEELSETS
        .iter()
        .flat_map(|&w| crate::table::Side::BOTH.map(|side| snapshot.wheel(w, side).normal[2]));
    let (low, high) = loads.fold((f64::INFINITY, 0.0f64), |(lo, hi), n| {
        (lo.min(n), hi.max(n))
    });
    Some(format!(
        "r0 = {} m is {} mm {} than the contact table's rolling radius at the centre, {} m; \
         r0 is also the height of the wheelset's centre in the contact geometry, so the static \
         heights and wheel loads shift with it: the wheels start with {} to {} kN \
         (static {} kN)",
        Figure(r0),
        Rounded((r0 - radius).abs() * 1e3, 2),
        if r0 > radius { "larger" } else { "smaller" },
        Rounded(radius, 5),
        Rounded(low * 1e-3, 1),
        Rounded(high * 1e-3, 1),
        Rounded(static_load * 1e-3, 1)
    ))
}

/// The notice for a speed below [`LOWEST_VALID_SPEED`].
pub fn low_speed_warning(speed: f64) -> String {
    format!(
        "speed V = {} m/s is below the model's valid range (V >= {LOWEST_VALID_SPEED} m/s): \
         the creepages divide by V, so the creep forces act as dampers growing as 1/V and the \
         steps shrink in proportion to V",
        Figure(speed)
    )
}

/// The spec's initial state: all zero except both wheelsets at the static equilibrium
/// height z0 derived from the table, plus the disturbances.
pub fn initial_state(
    bogie: &Bogie,
    disturbances: &[Disturbance],
) -> Result<[f64; STATES], SimulationError> {
    let z0 = static_wheelset_height(bogie)?;
    let mut x = [0.0; STATES];
    for wheelset in Body::WHEELSETS {
        x[position_index(wheelset, Coordinate::Vertical)] = z0;
    }
    add_disturbances(&mut x, disturbances)?;
    Ok(x)
}

/// The initial state of `bogie` at `time` by `rule`, with `disturbances`.
pub(crate) fn start_state(
    bogie: &Bogie,
    rule: InitialState,
    time: f64,
    disturbances: &[Disturbance],
) -> Result<[f64; STATES], SimulationError> {
    match rule {
        InitialState::Spec => initial_state(bogie, disturbances),
        InitialState::QuasiStatic => Ok(quasi_static_state(
            bogie,
            &initial_state(bogie, disturbances)?,
        )?),
        InitialState::Curving => {
            let mut x = curving::steady_curving(bogie, time, &initial_state(bogie, &[])?)?;
            add_disturbances(&mut x, disturbances)?;
            Ok(x)
        }
    }
}

/// Adds each disturbance to its coordinate of `x`.
pub(crate) fn add_disturbances(
    x: &mut [f64; STATES],
    disturbances: &[Disturbance],
) -> Result<(), SimulationError> {
    for d in disturbances {
        if d.coordinate == Coordinate::Vertical || !d.value.is_finite() {
            return Err(SimulationError::Setup(format!(
                "disturbance {d} is not allowed (lateral, yaw or roll; finite)"
            )));
        }
        x[position_index(d.body, d.coordinate)] += d.value;
    }
    Ok(())
}

/// A running simulation: the model and its integrator.
#[derive(Debug, Clone)]
pub struct Simulation {
    bogie: Bogie,
    solver: Solver<STATES>,
}

impl Simulation {
    /// Starts integrating `bogie` from (t0, x0).
    pub fn new(
        bogie: Bogie,
        x0: [f64; STATES],
        t0: f64,
        method: Method,
        options: IntegratorOptions,
    ) -> Result<Self, SimulationError> {
        options.validate().map_err(SimulationError::Setup)?;
        let mut solver = Solver::new(method, options);
        solver
            .start(&bogie, t0, &x0)
            .map_err(|error| SimulationError::Integration {
                error,
                last_accepted_time: t0,
            })?;
        Ok(Self { bogie, solver })
    }

    pub fn bogie(&self) -> &Bogie {
        &self.bogie
    }

    pub fn time(&self) -> f64 {
        self.solver.time()
    }

    pub fn state(&self) -> &[f64; STATES] {
        self.solver.state()
    }

    pub fn statistics(&self) -> Statistics {
        self.solver.statistics()
    }

    pub fn integrator(&self) -> &Solver<STATES> {
        &self.solver
    }

    /// Continues a run from an integrator snapshot (an FMU state).
    pub fn restore(bogie: Bogie, snapshot: &IntegratorSnapshot<STATES>) -> Result<Self, String> {
        Ok(Self {
            bogie,
            solver: Solver::from_snapshot(snapshot)?,
        })
    }

    /// Changes the speed profile from the current time on.
    pub fn set_speed(&mut self, speed: SpeedProfile) -> Result<(), SimulationError> {
        if *self.bogie.speed() == speed {
            return Ok(());
        }
        // On a track the distance run so far is the old profile's: the new one counts on
        // from here.
        if let Some(track) = self.bogie.track() {
            let now = self.time();
            let moved = TrackFollowing {
                origin_distance: track.distance_at(self.bogie.speed(), now),
                origin_time: now,
                ..track.clone()
            };
            self.bogie.set_track(Some(moved))?;
        }
        self.bogie.set_speed(speed)?;
        self.solver.refresh(&self.bogie).map_err(|e| self.failed(e))
    }

    /// Changes the car body's motion from the current time on.
    pub fn set_car_body(&mut self, car_body: CarBodyInput) -> Result<(), SimulationError> {
        if *self.bogie.car_body() == car_body {
            return Ok(());
        }
        self.bogie
            .set_car_body(car_body)
            .map_err(SimulationError::Setup)?;
        self.solver.refresh(&self.bogie).map_err(|e| self.failed(e))
    }

    /// Sets the rails a master gives from the current time on (`docs/track.md`,
    /// eq. (I1)); all zero, the design track's.
    pub fn set_rails(&mut self, given: GivenRails) -> Result<(), SimulationError> {
        // Perfect rails where the master gave none are no change: the FMU's every step
        // on the design track or a file's rails, without cloning and comparing the track.
        let given_before = matches!(
            self.bogie.track().and_then(|t| t.rails.as_ref()),
            Some(RailSource::Given(_))
        );
        if given.is_perfect() && !given_before {
            return Ok(());
        }
        let track = self.bogie.track().cloned();
        let new = track_setup::with_given_rails(track, given, self.bogie.params())
            .map_err(SimulationError::Setup)?;
        if new.as_ref() == self.bogie.track() {
            return Ok(());
        }
        self.bogie.set_track(new)?;
        self.solver.refresh(&self.bogie).map_err(|e| self.failed(e))
    }

    /// Changes the model parameters from the current time on.
    pub fn set_params(&mut self, params: Parameters) -> Result<(), SimulationError> {
        if *self.bogie.params() == params {
            return Ok(());
        }
        self.bogie.set_params(params)?;
        self.solver.refresh(&self.bogie).map_err(|e| self.failed(e))
    }

    fn failed(&self, error: IntegrationError<ModelError>) -> SimulationError {
        SimulationError::Integration {
            error,
            last_accepted_time: self.solver.time(),
        }
    }

    /// One accepted step, not past `t_limit`.
    pub fn step(&mut self, t_limit: f64) -> Result<(), SimulationError> {
        self.solver
            .step(&self.bogie, t_limit)
            .map_err(|e| self.failed(e))
    }

    /// Integrates until the state is exactly at `t` (the last step lands on it), within
    /// the step budget of the integrator's options.
    pub fn advance_to(&mut self, t: f64) -> Result<(), SimulationError> {
        self.advance_within(t, self.solver.options().max_steps)
    }

    /// As [`Simulation::advance_to`], in at most `max_steps` accepted steps; beyond,
    /// [`SimulationError::StepBudget`] with the last accepted state kept.
    pub fn advance_within(&mut self, t: f64, max_steps: u64) -> Result<(), SimulationError> {
        advance_within(&mut self.solver, &self.bogie, t, max_steps).map_err(|e| self.grid_failed(e))
    }

    /// As [`Simulation::advance_within`], and after each accepted step `sampler` takes
    /// its samples that the step passed, from the integrator's dense output: the steps
    /// are the same as without it. A sample's failure ends the advance with
    /// [`SimulationError::Output`] at its time.
    pub fn advance_sampled(
        &mut self,
        t: f64,
        max_steps: u64,
        sampler: &mut dyn StepSampler,
    ) -> Result<(), SimulationError> {
        let from = self.solver.time();
        let mut x = [0.0; STATES];
        let mut steps = 0u64;
        self.take_samples(sampler, &mut x)?;
        while self.solver.time() < t {
            if steps >= max_steps {
                return Err(SimulationError::StepBudget(StepBudget {
                    steps,
                    from,
                    reached: self.solver.time(),
                    target: t,
                }));
            }
            self.step(t)?;
            steps += 1;
            self.take_samples(sampler, &mut x)?;
        }
        Ok(())
    }

    /// The samples of `sampler` due by now, `x` their scratch state.
    fn take_samples(
        &self,
        sampler: &mut dyn StepSampler,
        x: &mut [f64; STATES],
    ) -> Result<(), SimulationError> {
        // A sample due within SAMPLE_SLACK after now is taken now: a master's
        // communication points, summed in floating point, fall an ulp or so short of
        // the samples' grid, and the sample at a communication point would otherwise
        // wait for the next step and the figures lag a sample behind.
        // Such a sample is the state at now, evaluated at now: the model is not
        // evaluated past the integrator's time (a speed ramp may end there).
        let now = self.solver.time();
        while sampler.next_time() <= now + SAMPLE_SLACK {
            let time = sampler.next_time().min(now);
            if !self.solver.dense_output(time, x) {
                *x = *self.solver.state();
            }
            sampler
                .take(&self.bogie, time, x)
                .map_err(|message| SimulationError::Output { time, message })?;
        }
        Ok(())
    }

    /// The number of rows [`Simulation::run`] would output from now to `t_end` every
    /// `interval`, or the setup error it would stop with: for a caller to check the
    /// plan before it makes anything.
    pub fn output_points(&self, t_end: f64, interval: f64) -> Result<u64, SimulationError> {
        OutputGrid::new(self.time(), t_end, interval)
            .map(|grid| grid.points())
            .map_err(SimulationError::Setup)
    }

    /// Integrates to `t_end`, calling `output(t, x)` at `t0 + k·interval` (computed by
    /// multiplication, never by accumulation) and at `t_end`, with x from the
    /// integrator's dense output: outputs never shorten the steps.
    pub fn run<F>(&mut self, t_end: f64, interval: f64, output: F) -> Result<(), SimulationError>
    where
        F: FnMut(f64, &[f64; STATES]) -> Result<(), OutputStop>,
    {
        integrate_on_grid(&mut self.solver, &self.bogie, t_end, interval, output)
            .map_err(|e| self.grid_failed(e))
    }

    fn grid_failed(&self, error: GridError<ModelError>) -> SimulationError {
        match error {
            GridError::Setup(message) => SimulationError::Setup(message),
            GridError::Output { time, message } => SimulationError::Output { time, message },
            GridError::Stopped { time } => SimulationError::Stopped { time },
            GridError::StepBudget(budget) => SimulationError::StepBudget(budget),
            GridError::Integration(error) => self.failed(error),
        }
    }
}

/// How far past the integrator's time a sample is taken from its state \[s\]: 1 ns, far
/// below any sampling interval and far above the rounding of summed times.
pub const SAMPLE_SLACK: f64 = 1e-9;

/// What takes samples of a run within its steps, at times of its own
/// ([`Simulation::advance_sampled`]): the FMU's on-line running-safety figures.
pub trait StepSampler {
    /// The time of the next sample \[s\].
    fn next_time(&self) -> f64;
    /// The sample of the state `x` at `time` (the next time, or the integrator's time
    /// when that is a rounding short of it); it moves the next time on.
    fn take(&mut self, bogie: &Bogie, time: f64, x: &[f64; STATES]) -> Result<(), String>;
}

/// The on-line running-safety figures sample each wheel's Y/Q and each wheelset's Σ Y.
impl StepSampler for OnlineFigures {
    fn next_time(&self) -> f64 {
        OnlineFigures::next_time(self)
    }

    fn take(&mut self, bogie: &Bogie, time: f64, x: &[f64; STATES]) -> Result<(), String> {
        let snapshot = Snapshot::evaluate(bogie, time, x)
            .map_err(|e| format!("the running-safety sample at t = {} s: {e}", Figure(time)))?;
        let quotient = |w: usize, s: usize| snapshot.wheels[w][s].derailment_quotient;
        self.sample(
            snapshot.speed,
            [
                quotient(0, 0),
                quotient(0, 1),
                quotient(1, 0),
                quotient(1, 1),
                snapshot.sum_y[0],
                snapshot.sum_y[1],
            ],
        );
        Ok(())
    }
}

/// Integrates `system` with `solver` until the state is exactly at `t`, in at most
/// `max_steps` accepted steps; beyond, [`GridError::StepBudget`] with the last accepted
/// state kept.
pub fn advance_within<const N: usize, S: OdeSystem<N>>(
    solver: &mut Solver<N>,
    system: &S,
    t: f64,
    max_steps: u64,
) -> Result<(), GridError<S::Error>>
where
    Const<N>: DimMin<Const<N>, Output = Const<N>>,
{
    let from = solver.time();
    let mut steps = 0u64;
    while solver.time() < t {
        if steps >= max_steps {
            return Err(GridError::StepBudget(StepBudget {
                steps,
                from,
                reached: solver.time(),
                target: t,
            }));
        }
        solver.step(system, t).map_err(GridError::Integration)?;
        steps += 1;
    }
    Ok(())
}

/// The most points a grid t0 + k·interval may have: up to 2^53 every index k is exact
/// in f64. Beyond it `k as u64` would saturate and the last point's index overflow, so
/// a run would stop at its first sample and label it t_end.
pub const MAX_GRID_POINTS: f64 = 9_007_199_254_740_992.0;

/// The error naming `points` (of a grid of `what` = `interval` over `span` seconds) if
/// they are more than [`MAX_GRID_POINTS`]; a NaN is left to the caller's own checks.
pub fn check_point_count(points: f64, what: &str, interval: f64, span: f64) -> Result<(), String> {
    if !(points > MAX_GRID_POINTS) {
        Ok(())
    } else {
        Err(format!(
            "{what} {interval:e} s over {} s makes {points:.3e} points, more than the \
             2^53 = {MAX_GRID_POINTS:.3e} a run can count exactly",
            Figure(span)
        ))
    }
}

/// A run that took its whole budget of accepted steps from `from` without reaching
/// `target` (the next output point, or the end of an advance); its last accepted state
/// is at `reached`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepBudget {
    pub steps: u64,
    pub from: f64,
    pub reached: f64,
    pub target: f64,
}

impl StepBudget {
    /// The mean accepted step \[s\] of the budget taken.
    pub fn mean_step(&self) -> f64 {
        (self.reached - self.from) / self.steps.max(1) as f64
    }
}

impl fmt::Display for StepBudget {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} internal steps from t = {} s reached only t = {} s of the target {} s, a mean \
             step of {} s (the step budget)",
            self.steps,
            Figure(self.from),
            Figure(self.reached),
            Figure(self.target),
            Figure(self.mean_step())
        )
    }
}

/// Why [`integrate_on_grid`] stopped short.
#[derive(Debug, Clone, PartialEq)]
pub enum GridError<E> {
    /// The end time or the interval is not acceptable.
    Setup(String),
    Integration(IntegrationError<E>),
    /// More than the options' `max_steps` accepted steps between two output points.
    StepBudget(StepBudget),
    /// The output callback refused a row.
    Output {
        time: f64,
        message: String,
    },
    /// The output callback ended the run ([`OutputStop::Done`]).
    Stopped {
        time: f64,
    },
}

/// The output points of a run from `t0` to `t_end` every `interval`: t0 + k·interval
/// (by multiplication, never by accumulation), closed by `t_end` unless the grid lands
/// on it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OutputGrid {
    t0: f64,
    t_end: f64,
    interval: f64,
    /// The index of the closing point, t_end.
    last: u64,
}

impl OutputGrid {
    /// The grid, or why there is none: an end time that is not finite or not after
    /// `t0`, an interval that is not finite and positive, more points than f64 counts.
    pub fn new(t0: f64, t_end: f64, interval: f64) -> Result<Self, String> {
        if !(t_end.is_finite() && t_end > t0) {
            return Err(format!(
                "end time {} s must be finite and after the start time {} s",
                Figure(t_end),
                Figure(t0)
            ));
        }
        if !(interval.is_finite() && interval > 0.0) {
            return Err(format!(
                "output interval {} s must be finite and > 0",
                Figure(interval)
            ));
        }
        // The last grid point within the run, up to a billionth of an interval beyond
        // t_end for the rounding of t_end − t0 and of the quotient (25 / 0.001 is
        // 24999.999999999996). Not a relative slack on the quotient: on a grid of 10^15
        // points that put a thousand points after t_end.
        let mut samples = ((t_end - t0) / interval).round();
        if t0 + samples * interval > t_end + 1e-9 * interval {
            samples -= 1.0;
        }
        check_point_count(samples, "output interval", interval, t_end - t0)?;
        let count = samples as u64;
        // t_end closes the series unless the grid already lands on it.
        let last = if t_end - (t0 + count as f64 * interval) > 1e-9 * interval {
            count + 1
        } else {
            count
        };
        Ok(Self {
            t0,
            t_end,
            interval,
            last,
        })
    }

    /// The number of output points, t0 and t_end included.
    pub fn points(&self) -> u64 {
        self.last + 1
    }

    /// The time of point `k` (0 ..= points − 1).
    pub fn time(&self, k: u64) -> f64 {
        if k >= self.last {
            self.t_end
        } else {
            self.t0 + k as f64 * self.interval
        }
    }
}

/// Integrates `system` with `solver` to `t_end`, calling `output(t, x)` at
/// `t0 + k·interval` (computed by multiplication, never by accumulation) and at `t_end`,
/// with x from the integrator's dense output: outputs never shorten the steps.
pub fn integrate_on_grid<const N: usize, S, F>(
    solver: &mut Solver<N>,
    system: &S,
    t_end: f64,
    interval: f64,
    mut output: F,
) -> Result<(), GridError<S::Error>>
where
    Const<N>: DimMin<Const<N>, Output = Const<N>>,
    S: OdeSystem<N>,
    F: FnMut(f64, &[f64; N]) -> Result<(), OutputStop>,
{
    let t0 = solver.time();
    let grid = OutputGrid::new(t0, t_end, interval).map_err(GridError::Setup)?;
    let last = grid.last;
    let time_of = |k: u64| grid.time(k);
    let mut emit = |k: u64, x: &[f64; N]| {
        let time = time_of(k);
        output(time, x).map_err(|stop| match stop {
            OutputStop::Done => GridError::Stopped { time },
            OutputStop::Failed(message) => GridError::Output { time, message },
        })
    };
    let mut next = 0u64;
    emit(next, &solver.state().clone())?;
    next += 1;
    let mut x = [0.0; N];
    let budget = solver.options().max_steps;
    // Accepted steps since the last output point, and that point's time.
    let mut steps = 0u64;
    let mut from = t0;
    while next <= last {
        if steps >= budget {
            return Err(GridError::StepBudget(StepBudget {
                steps,
                from,
                reached: solver.time(),
                target: time_of(next),
            }));
        }
        solver.step(system, t_end).map_err(GridError::Integration)?;
        steps += 1;
        let t_now = solver.time();
        while next <= last && time_of(next) <= t_now {
            if !solver.dense_output(time_of(next), &mut x) {
                x = *solver.state();
            }
            emit(next, &x)?;
            from = time_of(next);
            steps = 0;
            next += 1;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A speed of 3e-77 m/s is shown as such in the warning, not as 77 zeros.
    #[test]
    fn the_low_speed_warning_names_a_tiny_speed_in_exponent_form() {
        let warning = low_speed_warning(3e-77);
        assert!(
            warning.starts_with("speed V = 3e-77 m/s is below the model's valid range"),
            "{warning}"
        );
        assert!(low_speed_warning(0.5).starts_with("speed V = 0.5 m/s is below"));
    }

    #[test]
    fn a_grid_may_have_as_many_points_as_f64_counts_exactly() {
        assert!(check_point_count(MAX_GRID_POINTS, "output interval", 1e-3, 1.0).is_ok());
        assert_eq!(MAX_GRID_POINTS, 2f64.powi(53));
        // The next f64 above 2^53 is 2^53 + 2: the first count f64 cannot hold.
        let error = check_point_count(MAX_GRID_POINTS + 2.0, "output interval", 1e-3, 1.0)
            .expect_err("more than 2^53 points");
        assert!(error.contains("9.007e15 points"), "{error}");
        assert!(check_point_count(f64::INFINITY, "output interval", 1e-3, 1.0).is_err());
        // A NaN is for the caller's own checks, which name its cause.
        assert!(check_point_count(f64::NAN, "output interval", 1e-3, 1.0).is_ok());
    }

    #[test]
    fn the_output_grid_counts_its_points_at_any_size() {
        let points = |t_end: f64, interval: f64| OutputGrid::new(0.0, t_end, interval).unwrap();
        // 25 / 0.001 is 24999.999999999996: the point at 25 s is the grid's own.
        assert_eq!(points(25.0, 1e-3).points(), 25_001);
        assert_eq!(points(25.0, 1e-3).time(25_000), 25.0);
        // Off the grid, t_end closes it.
        let grid = points(0.0105, 1e-3);
        assert_eq!(grid.points(), 12);
        assert_eq!(grid.time(10), 10.0 * 1e-3);
        assert_eq!(grid.time(11), 0.0105);
        // Within a billionth of an interval of a grid point, t_end is that point.
        let grid = points(0.01 - 1e-15, 1e-3);
        assert_eq!(grid.points(), 11);
        assert_eq!(grid.time(10), 0.01 - 1e-15);
        // A relative slack on the quotient put 1000 points past t_end here.
        let grid = points(1e12, 1e-3);
        assert_eq!(grid.points(), 1_000_000_000_000_001);
        assert!(grid.time(grid.points() - 2) < 1e12);
        // From a start time other than 0.
        let grid = OutputGrid::new(2.5, 3.0, 0.1).unwrap();
        assert_eq!(grid.points(), 6);
        assert_eq!(grid.time(5), 3.0);
        for (t_end, interval) in [(1.0, 0.0), (1.0, -1.0), (f64::INFINITY, 1.0), (0.0, 1.0)] {
            assert!(
                OutputGrid::new(0.0, t_end, interval).is_err(),
                "{t_end} {interval}"
            );
        }
        let error = OutputGrid::new(0.0, 1e308, 1e-3).expect_err("too many points");
        assert!(error.contains("over 1e308 s makes inf points"), "{error}");
    }

    #[test]
    fn parses_disturbances() {
        let d = Disturbance::parse("rear.psi=-2.5e-4").unwrap();
        assert_eq!(d.body, Body::Rear);
        assert_eq!(d.coordinate, Coordinate::Yaw);
        assert_eq!(d.value, -2.5e-4);
        assert_eq!(d.to_string(), "rear.psi=-0.00025");
        for bad in [
            "front.y",
            "front=1",
            "car.y=1",
            "front.z=1e-3",
            "front.y=abc",
            "front.y=NaN",
        ] {
            assert!(Disturbance::parse(bad).is_err(), "{bad}");
        }
    }
}
