//! What each variable of `fmus/CooperriderBogie/modelDescription.xml` means to the engine, and the
//! settings the FMU's parameters and inputs write to.

use std::path::Path;
use std::sync::Arc;

use crate::bogie::car_body_port::{CarBodyInput, CarBodyMotion};
use crate::bogie::dampers::SecondaryDampers;
use crate::bogie::params::{Parameters, PARAMETERS};
use crate::bogie::report::{quantity_names, QUANTITY_COUNT};
use crate::bogie::state::{Body, Coordinate};
use crate::bogie::track_following::{track_quantity_names, GivenRails, TrackFollowing};
use crate::fmi::bogie_fmu::TRACK_OUTPUTS;
use crate::integrator::Method;
use crate::running_safety::{ONLINE_NAMES, PEAK_NAMES};
use crate::simulation::track_setup::{with_given_rails, TrackOptions, FMU_PARAMETERS};
use crate::simulation::InitialState;
use crate::support::figure::Figure;
use crate::{Disturbance, ModelOptions, Setup, SpeedProfile};

use crate::bogie::speed::LOWEST_VALID_SPEED;
use crate::fmi::description::{Causality, Kind, Variability, Variable};
use crate::fmi::model::{FmuSettings, Value};
use crate::simulation::low_speed_warning;

/// The XML name of the reported actual speed (the engine calls it `V`, which the FMU
/// uses for the speed input).
pub const ACTUAL_SPEED: &str = "V_actual";

/// Counters of the internal integrator, as Integer outputs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Statistic {
    AcceptedSteps,
    RejectedSteps,
    RhsEvaluations,
}

/// The engine quantity a variable stands for.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum BogieBinding {
    /// The speed input V.
    Speed,
    /// A car-body input `car_body.<name>`: index into [`CarBodyMotion::NAMES`].
    CarBody(usize),
    /// A model constant: index into [`PARAMETERS`].
    ModelParameter(usize),
    /// An initial displacement `<body>.<y|psi|phi>_start`: body and index 0..3.
    Disturbance(Body, usize),
    RampAcceleration,
    RampStartTime,
    RelativeTolerance,
    AbsoluteTolerance,
    MaxStep,
    /// A reported quantity: index into [`crate::bogie::report::Snapshot::values`].
    Output(usize),
    Statistic(Statistic),
    ContactForces,
    Fixed(Body),
    /// Whether the frame carries the car body's quasi-static load on a curve.
    CarBodyShare,
    ContactTable,
    /// The budget of internal steps of one fmi2DoStep.
    MaxInternalSteps,
    InitialState,
    IntegrationMethod,
    /// A track file, or one of the common case's parameters.
    TrackFile,
    DampersFile,
    Track(TrackParameter),
    /// A track quantity: index into [`track_quantity_names`].
    TrackOutput(usize),
    /// The k-th on-line running-safety figure (`running_safety::ONLINE_NAMES`, then
    /// `PEAK_NAMES`).
    SafetyOutput(usize),
    /// A rail input `<front|rear>.rail.<channel>[_rate]`: the wheelset (0 front, 1 rear)
    /// and the index into [`RAIL_INPUTS`].
    Rail(usize, usize),
}

/// The rail inputs of each wheelset, in [`BogieSettings::rails`]' order: the four
/// channels of a geometry file \[m\] (`docs/track.md`, eq. (I1)), then their rates
/// \[m/s\].
pub const RAIL_INPUTS: [&str; 8] = [
    "lateral",
    "vertical",
    "cross_level",
    "gauge",
    "lateral_rate",
    "vertical_rate",
    "cross_level_rate",
    "gauge_rate",
];

/// The common case's track parameters.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TrackParameter {
    CurveRadius,
    Cant,
    Transition,
    Straight,
    Start,
}

/// The three coordinates that can be disturbed, in `BogieSettings::disturbances` order.
pub const DISTURBED: [Coordinate; 3] = [Coordinate::Lateral, Coordinate::Yaw, Coordinate::Roll];

impl BogieBinding {
    /// The type and causality the variable must be declared with.
    fn declaration(self) -> (Kind, Causality) {
        match self {
            BogieBinding::Speed | BogieBinding::CarBody(_) | BogieBinding::Rail(..) => {
                (Kind::Real, Causality::Input)
            }
            BogieBinding::Output(_)
            | BogieBinding::TrackOutput(_)
            | BogieBinding::SafetyOutput(_) => (Kind::Real, Causality::Output),
            BogieBinding::Statistic(_) => (Kind::Integer, Causality::Output),
            BogieBinding::ContactForces | BogieBinding::Fixed(_) | BogieBinding::CarBodyShare => {
                (Kind::Boolean, Causality::Parameter)
            }
            BogieBinding::ContactTable
            | BogieBinding::TrackFile
            | BogieBinding::DampersFile
            | BogieBinding::InitialState
            | BogieBinding::IntegrationMethod => (Kind::String, Causality::Parameter),
            BogieBinding::MaxInternalSteps => (Kind::Integer, Causality::Parameter),
            _ => (Kind::Real, Causality::Parameter),
        }
    }

    /// Whether the engine can take a new value between communication steps.
    fn can_be_tuned(self) -> bool {
        matches!(
            self,
            BogieBinding::ModelParameter(_) | BogieBinding::MaxInternalSteps
        )
    }
}

fn resolve(name: &str) -> Option<BogieBinding> {
    if name == "V" {
        return Some(BogieBinding::Speed);
    }
    if let Some(k) = name
        .strip_prefix("car_body.")
        .and_then(|n| CarBodyMotion::NAMES.iter().position(|c| *c == n))
    {
        return Some(BogieBinding::CarBody(k));
    }
    if let Some(i) = PARAMETERS.iter().position(|p| p.name == name) {
        return Some(BogieBinding::ModelParameter(i));
    }
    for (w, wheelset) in ["front.rail.", "rear.rail."].into_iter().enumerate() {
        if let Some(k) = name
            .strip_prefix(wheelset)
            .and_then(|n| RAIL_INPUTS.iter().position(|c| *c == n))
        {
            return Some(BogieBinding::Rail(w, k));
        }
    }
    if let Some((body, rest)) = name.split_once('.') {
        if let (Some(body), Some(coord)) = (Body::from_name(body), rest.strip_suffix("_start")) {
            if let Some(i) = DISTURBED.iter().position(|c| c.symbol() == coord) {
                return Some(BogieBinding::Disturbance(body, i));
            }
        }
    }
    let fixed = |body| Some(BogieBinding::Fixed(body));
    match name {
        "ramp_acceleration" => return Some(BogieBinding::RampAcceleration),
        "ramp_start_time" => return Some(BogieBinding::RampStartTime),
        "rel_tol" => return Some(BogieBinding::RelativeTolerance),
        "abs_tol" => return Some(BogieBinding::AbsoluteTolerance),
        "max_step" => return Some(BogieBinding::MaxStep),
        "accepted_steps" => return Some(BogieBinding::Statistic(Statistic::AcceptedSteps)),
        "rejected_steps" => return Some(BogieBinding::Statistic(Statistic::RejectedSteps)),
        "rhs_evaluations" => return Some(BogieBinding::Statistic(Statistic::RhsEvaluations)),
        "contact_forces" => return Some(BogieBinding::ContactForces),
        "car_body_share" => return Some(BogieBinding::CarBodyShare),
        "fix_front" => return fixed(Body::Front),
        "fix_rear" => return fixed(Body::Rear),
        "fix_frame" => return fixed(Body::Frame),
        "contact_table" => return Some(BogieBinding::ContactTable),
        "max_internal_steps" => return Some(BogieBinding::MaxInternalSteps),
        "initial_state" => return Some(BogieBinding::InitialState),
        "integration_method" => return Some(BogieBinding::IntegrationMethod),
        "track" => return Some(BogieBinding::TrackFile),
        "dampers" => return Some(BogieBinding::DampersFile),
        "curve_radius" => return Some(BogieBinding::Track(TrackParameter::CurveRadius)),
        "cant" => return Some(BogieBinding::Track(TrackParameter::Cant)),
        "transition" => return Some(BogieBinding::Track(TrackParameter::Transition)),
        "straight" => return Some(BogieBinding::Track(TrackParameter::Straight)),
        "track_start" => return Some(BogieBinding::Track(TrackParameter::Start)),
        _ => {}
    }
    if let Some(k) = track_quantity_names().iter().position(|n| n == name) {
        return Some(BogieBinding::TrackOutput(k));
    }
    if let Some(k) = ONLINE_NAMES
        .iter()
        .chain(&PEAK_NAMES)
        .position(|n| *n == name)
    {
        return Some(BogieBinding::SafetyOutput(k));
    }
    let engine_name = if name == ACTUAL_SPEED { "V" } else { name };
    quantity_names()
        .iter()
        .position(|n| n == engine_name)
        .map(BogieBinding::Output)
}

/// Everything the FMU's parameters and input set.
#[derive(Debug, Clone, PartialEq)]
pub struct BogieSettings {
    pub speed: f64,
    pub params: Parameters,
    /// `disturbances[body][k]`: body front, rear, frame; k over [`DISTURBED`].
    pub disturbances: [[f64; 3]; 3],
    pub ramp_acceleration: f64,
    pub ramp_start_time: f64,
    pub rel_tol: f64,
    pub abs_tol: f64,
    /// 0 means no limit.
    pub max_step: f64,
    pub contact_forces: bool,
    pub fixed: [bool; 3],
    /// On a track, whether the frame carries the car body's quasi-static lateral load
    /// (eq. (T8)): on for the bogie on its own, off under `CarBody.fmu` on the same
    /// track, which has the car body's own equations.
    pub car_body_share: bool,
    pub contact_table: String,
    /// At least 1.
    pub max_internal_steps: u64,
    pub initial_state: InitialState,
    pub method: Method,
    /// The car body's motion at the secondary suspension (the inputs `car_body.*`).
    pub car_body: CarBodyMotion,
    /// The parameter `track`: a track file; empty, none.
    pub track_file: String,
    /// The dampers file's path (`dampers`); empty: the spec's linear dampers.
    pub dampers_file: String,
    /// `curve_radius` (0: none), `cant`, `transition`, `straight`, `track_start`.
    pub track: [f64; 5],
    /// The rails under the front and the rear wheelset (the inputs `*.rail.*`,
    /// [`RAIL_INPUTS`]); zeros: the design track.
    pub rails: [[f64; 8]; 2],
}

pub fn body_slot(body: Body) -> usize {
    match body {
        Body::Front => 0,
        Body::Rear => 1,
        Body::Frame => 2,
    }
}

impl BogieSettings {
    /// The speed profile for a step starting at `origin` with input derivative `rate`
    /// ([`SpeedProfile::of_input`]).
    pub fn speed_profile(&self, rate: f64, origin: f64) -> SpeedProfile {
        SpeedProfile::of_input(
            self.speed,
            rate,
            origin,
            self.ramp_acceleration,
            self.ramp_start_time,
        )
    }

    /// The car body's motion for a step starting at `origin` with input derivatives
    /// `rates`; as for the speed, without derivatives the origin is left at 0.
    pub fn car_body_input(&self, rates: [f64; 8], origin: f64) -> CarBodyInput {
        CarBodyInput::linear(self.car_body, rates, origin)
    }

    /// The track options these settings describe.
    pub fn track_options(&self) -> TrackOptions {
        TrackOptions::of_fmu(&self.track_file, self.track)
    }

    /// The rails the inputs give for a step from `time`, linear in time at their rates.
    pub fn given_rails(&self, time: f64) -> GivenRails {
        let mut given = GivenRails {
            time,
            ..GivenRails::default()
        };
        for (w, inputs) in self.rails.iter().enumerate() {
            given.values[w].copy_from_slice(&inputs[..4]);
            given.rates[w].copy_from_slice(&inputs[4..]);
        }
        given
    }

    /// The engine set-up these settings describe, its track read and checked.
    pub fn setup_on_track(&self, start_time: f64) -> Result<Setup, String> {
        let mut setup = self.setup(start_time);
        setup.dampers = self.dampers()?;
        setup.track = self
            .track_options()
            .following(&FMU_PARAMETERS, &self.params, start_time)?;
        setup.track = with_given_rails(setup.track, self.given_rails(start_time), &self.params)?
            .map(|track| TrackFollowing {
                car_body_share: self.car_body_share,
                ..track
            });
        Ok(setup)
    }

    /// The curves of the `dampers` file, if one is named. A damper both given a curve
    /// and set away from the spec's value is refused: one of the two would be ignored.
    pub fn dampers(&self) -> Result<Option<Arc<SecondaryDampers>>, String> {
        if self.dampers_file.is_empty() {
            return Ok(None);
        }
        let dampers = SecondaryDampers::from_file(Path::new(&self.dampers_file))
            .map_err(|e| format!("dampers = {}: {e}", self.dampers_file))?;
        let spec = Parameters::default();
        for (name, value, default) in [
            ("D1", self.params.d_1, spec.d_1),
            ("D2", self.params.d_2, spec.d_2),
            ("D3", self.params.d_3, spec.d_3),
        ] {
            if dampers.gives(name) && value != default {
                return Err(format!(
                    "{name} = {}: the dampers file {} gives {name} a curve, which replaces the \
                     linear law; leave {name} at {} or take it out of the file",
                    Figure(value),
                    self.dampers_file,
                    Figure(default)
                ));
            }
        }
        Ok(Some(Arc::new(dampers)))
    }

    /// The engine set-up these settings describe, on the spec's track.
    pub fn setup(&self, start_time: f64) -> Setup {
        let mut model = ModelOptions {
            contact_forces: self.contact_forces,
            ..ModelOptions::default()
        };
        for body in Body::ALL {
            model.set_fixed(body, self.fixed[body_slot(body)]);
        }
        let mut disturbances = Vec::new();
        for body in Body::ALL {
            for (k, coordinate) in DISTURBED.iter().enumerate() {
                let value = self.disturbances[body_slot(body)][k];
                if value != 0.0 {
                    disturbances.push(Disturbance {
                        body,
                        coordinate: *coordinate,
                        value,
                    });
                }
            }
        }
        let mut setup = Setup {
            params: self.params,
            speed: self.speed_profile(0.0, start_time),
            model,
            disturbances,
            start_time,
            initial_state: self.initial_state,
            method: self.method,
            car_body: self.car_body_input([0.0; 8], start_time),
            ..Setup::default()
        };
        setup.integrator.rtol = self.rel_tol;
        setup.integrator.atol = self.abs_tol;
        setup.integrator.max_step = if self.max_step == 0.0 {
            f64::INFINITY
        } else {
            self.max_step
        };
        setup
    }
}

/// The step budget `max_internal_steps` as the engine counts it.
fn step_budget(n: i32) -> Result<u64, String> {
    u64::try_from(n)
        .ok()
        .filter(|&n| n >= 1)
        .ok_or_else(|| format!("max_internal_steps = {n} must be >= 1"))
}

fn initial_state(name: &str) -> Result<InitialState, String> {
    InitialState::from_name(name).ok_or_else(|| {
        format!(
            "initial_state = '{name}' is not one of {}",
            InitialState::NAMES.join(", ")
        )
    })
}

fn integration_method(name: &str) -> Result<Method, String> {
    Method::from_name(name).ok_or_else(|| {
        format!(
            "integration_method = '{name}' is not one of {}",
            Method::NAMES.join(", ")
        )
    })
}

/// Input-derivative slots: the speed, then the eight car-body inputs.
pub const SPEED_SLOT: usize = 0;
pub const CAR_BODY_SLOTS: usize = 1;

impl FmuSettings for BogieSettings {
    type Binding = BogieBinding;

    fn bind(variable: &Variable) -> Result<BogieBinding, String> {
        let name = variable.name;
        let binding = resolve(name).ok_or_else(|| {
            format!("variable '{name}' of modelDescription.xml is not wired to the engine")
        })?;
        let (kind, causality) = binding.declaration();
        if (variable.kind, variable.causality) != (kind, causality) {
            return Err(format!(
                "variable '{name}' is declared {:?} {:?}; the engine serves it as {kind:?} {causality:?}",
                variable.kind, variable.causality
            ));
        }
        if variable.variability == Variability::Tunable && !binding.can_be_tuned() {
            return Err(format!(
                "variable '{name}' is declared tunable; the engine cannot change it during a run"
            ));
        }
        Ok(binding)
    }

    fn blank() -> Self {
        BogieSettings {
            speed: 0.0,
            params: Parameters::default(),
            disturbances: [[0.0; 3]; 3],
            ramp_acceleration: 0.0,
            ramp_start_time: 0.0,
            rel_tol: 1e-6,
            abs_tol: 1e-6,
            max_step: 0.0,
            contact_forces: true,
            car_body_share: true,
            fixed: [false; 3],
            contact_table: String::new(),
            max_internal_steps: 1,
            initial_state: InitialState::Spec,
            method: Method::Dopri5,
            car_body: CarBodyMotion::FIXED,
            track_file: String::new(),
            dampers_file: String::new(),
            track: [0.0; 5],
            rails: [[0.0; 8]; 2],
        }
    }

    fn real_problem(binding: BogieBinding, value: f64) -> Option<String> {
        match binding {
            BogieBinding::Speed if value <= 0.0 => Some("must be > 0 m/s".into()),
            BogieBinding::RelativeTolerance | BogieBinding::AbsoluteTolerance if value <= 0.0 => {
                Some("must be > 0".into())
            }
            BogieBinding::MaxStep if value < 0.0 => Some("must be >= 0 (0: no limit)".into()),
            // The command line's --set applies the same check (Parameters::assign).
            BogieBinding::ModelParameter(i) => PARAMETERS[i].problem(value).map(str::to_string),
            _ => None,
        }
    }

    fn value_problem(binding: BogieBinding, value: &Value) -> Option<String> {
        match (binding, value) {
            (BogieBinding::MaxInternalSteps, Value::Integer(n)) => step_budget(*n).err(),
            (BogieBinding::InitialState, Value::String(t)) => initial_state(t).err(),
            (BogieBinding::IntegrationMethod, Value::String(t)) => integration_method(t).err(),
            _ => None,
        }
    }

    fn write(&mut self, binding: BogieBinding, value: &Value) -> Result<(), String> {
        match (binding, value) {
            (BogieBinding::Speed, Value::Real(x)) => self.speed = *x,
            (BogieBinding::CarBody(k), Value::Real(x)) => self.car_body.0[k] = *x,
            (BogieBinding::ModelParameter(i), Value::Real(x)) => {
                (PARAMETERS[i].set)(&mut self.params, *x)
            }
            (BogieBinding::Disturbance(body, k), Value::Real(x)) => {
                self.disturbances[body_slot(body)][k] = *x
            }
            (BogieBinding::RampAcceleration, Value::Real(x)) => self.ramp_acceleration = *x,
            (BogieBinding::RampStartTime, Value::Real(x)) => self.ramp_start_time = *x,
            (BogieBinding::RelativeTolerance, Value::Real(x)) => self.rel_tol = *x,
            (BogieBinding::AbsoluteTolerance, Value::Real(x)) => self.abs_tol = *x,
            (BogieBinding::MaxStep, Value::Real(x)) => self.max_step = *x,
            (BogieBinding::ContactForces, Value::Boolean(b)) => self.contact_forces = *b,
            (BogieBinding::CarBodyShare, Value::Boolean(b)) => self.car_body_share = *b,
            (BogieBinding::Fixed(body), Value::Boolean(b)) => self.fixed[body_slot(body)] = *b,
            (BogieBinding::ContactTable, Value::String(t)) => self.contact_table = t.to_string(),
            (BogieBinding::MaxInternalSteps, Value::Integer(n)) => {
                self.max_internal_steps = step_budget(*n)?
            }
            (BogieBinding::InitialState, Value::String(t)) => {
                self.initial_state = initial_state(t)?
            }
            (BogieBinding::IntegrationMethod, Value::String(t)) => {
                self.method = integration_method(t)?
            }
            (BogieBinding::TrackFile, Value::String(t)) => self.track_file = t.to_string(),
            (BogieBinding::DampersFile, Value::String(t)) => self.dampers_file = t.to_string(),
            (BogieBinding::Track(p), Value::Real(x)) => self.track[p as usize] = *x,
            (BogieBinding::Rail(w, k), Value::Real(x)) => self.rails[w][k] = *x,
            (b, v) => return Err(format!("{v:?} cannot be written to {b:?}")),
        }
        Ok(())
    }

    fn read(&self, binding: BogieBinding) -> Option<Value<'_>> {
        Some(match binding {
            BogieBinding::Speed => Value::Real(self.speed),
            BogieBinding::CarBody(k) => Value::Real(self.car_body.0[k]),
            BogieBinding::ModelParameter(i) => Value::Real((PARAMETERS[i].get)(&self.params)),
            BogieBinding::Disturbance(body, k) => {
                Value::Real(self.disturbances[body_slot(body)][k])
            }
            BogieBinding::RampAcceleration => Value::Real(self.ramp_acceleration),
            BogieBinding::RampStartTime => Value::Real(self.ramp_start_time),
            BogieBinding::RelativeTolerance => Value::Real(self.rel_tol),
            BogieBinding::AbsoluteTolerance => Value::Real(self.abs_tol),
            BogieBinding::MaxStep => Value::Real(self.max_step),
            BogieBinding::ContactForces => Value::Boolean(self.contact_forces),
            BogieBinding::CarBodyShare => Value::Boolean(self.car_body_share),
            BogieBinding::Fixed(body) => Value::Boolean(self.fixed[body_slot(body)]),
            BogieBinding::ContactTable => Value::String(&self.contact_table),
            BogieBinding::MaxInternalSteps => {
                Value::Integer(i32::try_from(self.max_internal_steps).unwrap_or(i32::MAX))
            }
            BogieBinding::InitialState => Value::String(self.initial_state.name()),
            BogieBinding::IntegrationMethod => Value::String(self.method.name()),
            BogieBinding::TrackFile => Value::String(&self.track_file),
            BogieBinding::DampersFile => Value::String(&self.dampers_file),
            BogieBinding::Track(p) => Value::Real(self.track[p as usize]),
            BogieBinding::Rail(w, k) => Value::Real(self.rails[w][k]),
            BogieBinding::Output(_)
            | BogieBinding::TrackOutput(_)
            | BogieBinding::SafetyOutput(_)
            | BogieBinding::Statistic(_) => return None,
        })
    }

    fn write_warning(binding: BogieBinding, value: &Value) -> Option<String> {
        match (binding, value) {
            (BogieBinding::Speed, Value::Real(v)) if *v < LOWEST_VALID_SPEED => {
                Some(low_speed_warning(*v))
            }
            _ => None,
        }
    }

    fn real_output(binding: BogieBinding) -> Option<usize> {
        match binding {
            BogieBinding::Output(k) => Some(k),
            BogieBinding::TrackOutput(k) => Some(QUANTITY_COUNT + k),
            BogieBinding::SafetyOutput(k) => Some(QUANTITY_COUNT + TRACK_OUTPUTS + k),
            _ => None,
        }
    }

    fn input_slot(binding: BogieBinding) -> Option<usize> {
        match binding {
            BogieBinding::Speed => Some(SPEED_SLOT),
            BogieBinding::CarBody(k) => Some(CAR_BODY_SLOTS + k),
            _ => None,
        }
    }

    /// Every change rebuilds the initial state, except the step budget, which only the
    /// steps read.
    fn rebuilds(binding: BogieBinding) -> bool {
        binding != BogieBinding::MaxInternalSteps
    }

    /// The master's tolerance is the integrator's, relative and absolute alike, as the
    /// spec's published runs have both at 1e-6: with the absolute one left at 1e-6 it
    /// would bound the error of millimetre motions, and a tighter tolerance would change
    /// nothing. A value of `rel_tol` or `abs_tol` set afterwards (a start value) wins.
    fn set_tolerance(&mut self, tolerance: f64) -> Option<String> {
        self.rel_tol = tolerance;
        self.abs_tol = tolerance;
        Some(format!(
            "tolerance {} sets rel_tol and abs_tol",
            Figure(tolerance)
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bogie::report::QUANTITY_COUNT;
    use crate::fmi::description::{Start, BOGIE};
    use crate::fmi::model::start_settings;

    #[test]
    fn every_variable_of_the_model_description_is_wired() {
        for v in BOGIE.model_variables() {
            if let Err(e) = BogieSettings::bind(v) {
                panic!("{e}");
            }
        }
    }

    /// The engine's parameter table and the model description say the same of each model
    /// constant: the unit, the description and the default (the spec's) as start value.
    #[test]
    fn the_parameters_units_descriptions_and_defaults_agree_with_the_model_description() {
        let defaults = Parameters::default();
        for p in PARAMETERS {
            let v = BOGIE
                .by_name(p.name)
                .unwrap_or_else(|| panic!("{} is not in the model description", p.name));
            assert_eq!(v.unit.unwrap_or(""), p.unit, "unit of {}", p.name);
            assert_eq!(v.description, p.description, "description of {}", p.name);
            assert_eq!(
                v.start,
                Start::Real((p.get)(&defaults)),
                "start of {}",
                p.name
            );
        }
    }

    /// The car-body port's variables carry the port's units.
    #[test]
    fn the_car_body_ports_units_agree_with_the_model_description() {
        use crate::bogie::car_body_port::{CarBodyLoads, CarBodyMotion};
        let ports = CarBodyMotion::NAMES
            .iter()
            .zip(CarBodyMotion::UNITS)
            .chain(CarBodyLoads::NAMES.iter().zip(CarBodyLoads::UNITS));
        for (name, unit) in ports {
            let name = format!("car_body.{name}");
            let v = BOGIE.by_name(&name).unwrap_or_else(|| panic!("{name}"));
            assert_eq!(v.unit, Some(unit), "unit of {name}");
        }
    }

    #[test]
    fn every_engine_quantity_and_parameter_is_in_the_model_description() {
        let bindings: Vec<BogieBinding> = BOGIE
            .model_variables()
            .map(|v| BogieSettings::bind(v).unwrap())
            .collect();
        for k in 0..QUANTITY_COUNT {
            assert!(
                bindings.contains(&BogieBinding::Output(k)),
                "output {k} ({}) missing",
                quantity_names()[k]
            );
        }
        for (i, p) in PARAMETERS.iter().enumerate() {
            assert!(
                bindings.contains(&BogieBinding::ModelParameter(i)),
                "parameter {} missing",
                p.name
            );
        }
        for body in Body::ALL {
            assert!(bindings.contains(&BogieBinding::Fixed(body)));
            for k in 0..3 {
                assert!(bindings.contains(&BogieBinding::Disturbance(body, k)));
            }
        }
    }

    #[test]
    fn start_values_are_the_spec_defaults() {
        let s = start_settings::<super::super::BogieFmu>().unwrap();
        assert_eq!(s.params, Parameters::default());
        assert_eq!(s.speed, 135.0);
        assert_eq!(s.disturbances[0], [1e-3, 0.0, 0.0]);
        assert_eq!(s.disturbances[1], [0.0; 3]);
        assert_eq!((s.rel_tol, s.abs_tol, s.max_step), (1e-6, 1e-6, 0.0));
        assert!(s.contact_forces && s.fixed == [false; 3]);
        assert_eq!(s.contact_table, "");
        // The model description's start value is the engine's default budget.
        assert_eq!(s.max_internal_steps, crate::integrator::DEFAULT_MAX_STEPS);
        assert_eq!(s.initial_state, InitialState::Spec);
        let setup = s.setup(0.0);
        assert_eq!(setup.disturbances, vec![Disturbance::DEFAULT]);
        assert_eq!(setup.integrator.max_step, f64::INFINITY);
        let mut tightened = s.clone();
        assert!(tightened.set_tolerance(1e-8).is_some());
        let integrator = tightened.setup(0.0).integrator;
        assert_eq!((integrator.rtol, integrator.atol), (1e-8, 1e-8));
    }

    #[test]
    fn mismatched_declarations_are_refused() {
        let wrong_kind = Variable {
            name: "V",
            value_reference: 0,
            kind: Kind::Integer,
            causality: Causality::Input,
            variability: Variability::Discrete,
            start: Start::None,
            unit: None,
            description: "",
        };
        assert!(BogieSettings::bind(&wrong_kind)
            .unwrap_err()
            .contains("declared Integer"));
        let unknown = Variable {
            name: "front.yaw_rate",
            ..wrong_kind
        };
        assert!(BogieSettings::bind(&unknown)
            .unwrap_err()
            .contains("not wired"));
        let tunable_table = Variable {
            name: "contact_table",
            kind: Kind::String,
            causality: Causality::Parameter,
            variability: Variability::Tunable,
            ..wrong_kind
        };
        assert!(BogieSettings::bind(&tunable_table)
            .unwrap_err()
            .contains("tunable"));
    }
}
