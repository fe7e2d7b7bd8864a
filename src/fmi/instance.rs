//! One FMU instance in safe Rust: the FMI 2.0 Co-Simulation state machine, variable
//! access, stepping, FMU states. No FFI types here: `ffi` translates the C ABI to these
//! methods and sends [`Instance::take_records`] through the master's logger.

use std::path::PathBuf;
use std::sync::Arc;

use crate::integrator::IntegrationError;
use crate::model::{Bogie, ModelError};
use crate::params::PARAMETERS;
use crate::report::Snapshot;
use crate::simulation::{low_speed_warning, start_warnings, Simulation, SimulationError};
use crate::speed::LOWEST_VALID_SPEED;
use crate::table::{rounded_metres, ContactTable};

use super::bindings::{bind, Binding, Settings, Statistic, Value};
use super::description::{Causality, Kind, Variability, Variable, GUID, LOG_CATEGORIES, VARIABLES};
use super::fmu_state;

/// fmi2Status.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Status {
    Ok = 0,
    Warning = 1,
    Discard = 2,
    Error = 3,
    Fatal = 4,
}

/// Where the instance is in the calling sequence of the standard.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Phase {
    Instantiated,
    InitializationMode,
    StepComplete,
    StepFailed,
    Terminated,
    Error,
}

/// A message for the master's logger.
#[derive(Debug, Clone, PartialEq)]
pub struct LogRecord {
    pub status: Status,
    /// One of the `<LogCategories>` names.
    pub category: &'static str,
    pub message: String,
}

/// fmi2StatusKind.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StatusKind {
    DoStepStatus,
    PendingStatus,
    LastSuccessfulTime,
    Terminated,
}

const EVENTS: &str = "logEvents";
const WARNING: &str = "logStatusWarning";
const DISCARD: &str = "logStatusDiscard";
const ERROR: &str = "logStatusError";
const ALL: &str = "logAll";

/// Everything an FMU state captures: get → step → set → step replays bit-identically.
#[derive(Debug, Clone)]
pub struct Core {
    pub(super) phase: Phase,
    pub(super) settings: Settings,
    pub(super) start_time: f64,
    pub(super) stop_time: Option<f64>,
    /// Derivative of the speed input for the next communication step.
    pub(super) speed_rate: f64,
    /// Derivatives of the car-body inputs for the next communication step.
    pub(super) car_body_rates: [f64; 8],
    pub(super) simulation: Option<Simulation>,
    pub(super) terminated: bool,
    pub(super) last_successful_time: f64,
}

impl Core {
    fn new(settings: Settings) -> Self {
        Self {
            phase: Phase::Instantiated,
            settings,
            start_time: 0.0,
            stop_time: None,
            speed_rate: 0.0,
            car_body_rates: [0.0; 8],
            simulation: None,
            terminated: false,
            last_successful_time: 0.0,
        }
    }

    fn time(&self) -> f64 {
        self.simulation
            .as_ref()
            .map_or(self.start_time, Simulation::time)
    }
}

/// The variable and engine binding behind each value reference, per type.
struct Bindings {
    real: Vec<Option<(&'static Variable, Binding)>>,
    integer: Vec<Option<(&'static Variable, Binding)>>,
    boolean: Vec<Option<(&'static Variable, Binding)>>,
    string: Vec<Option<(&'static Variable, Binding)>>,
}

impl Bindings {
    fn new() -> Result<Self, String> {
        let mut b = Bindings {
            real: Vec::new(),
            integer: Vec::new(),
            boolean: Vec::new(),
            string: Vec::new(),
        };
        for v in VARIABLES {
            let binding = bind(v)?;
            let table = b.table_mut(v.kind);
            let vr = v.value_reference as usize;
            if table.len() <= vr {
                table.resize(vr + 1, None);
            }
            table[vr] = Some((v, binding));
        }
        Ok(b)
    }

    fn table_mut(&mut self, kind: Kind) -> &mut Vec<Option<(&'static Variable, Binding)>> {
        match kind {
            Kind::Real => &mut self.real,
            Kind::Integer => &mut self.integer,
            Kind::Boolean => &mut self.boolean,
            Kind::String => &mut self.string,
        }
    }

    fn get(&self, kind: Kind, vr: u32) -> Option<(&'static Variable, Binding)> {
        let table = match kind {
            Kind::Real => &self.real,
            Kind::Integer => &self.integer,
            Kind::Boolean => &self.boolean,
            Kind::String => &self.string,
        };
        table.get(vr as usize).copied().flatten()
    }
}

/// One instance of the FMU.
pub struct Instance {
    name: String,
    /// The FMU's `resources/` folder, or why it is not known.
    resources: Result<PathBuf, String>,
    bindings: Bindings,
    start_settings: Settings,
    core: Core,
    table_cache: Option<(PathBuf, Arc<ContactTable>)>,
    logging_on: bool,
    enabled: [bool; 5],
    records: Vec<LogRecord>,
}

fn kind_name(kind: Kind) -> &'static str {
    match kind {
        Kind::Real => "Real",
        Kind::Integer => "Integer",
        Kind::Boolean => "Boolean",
        Kind::String => "String",
    }
}

/// The `resources/` folder of a `file:` URI (fmi2Instantiate's fmuResourceLocation).
pub fn resource_folder(location: &str) -> Result<PathBuf, String> {
    let url = url::Url::parse(location)
        .map_err(|e| format!("fmuResourceLocation '{location}' is not a URI: {e}"))?;
    if url.scheme() != "file" {
        return Err(format!(
            "fmuResourceLocation '{location}' is not a file: URI"
        ));
    }
    url.to_file_path()
        .map_err(|()| format!("fmuResourceLocation '{location}' is not a local path"))
}

impl Instance {
    /// fmi2Instantiate: checks the GUID; the resource location is only needed when the
    /// table shipped in `resources/` is used, so a bad one is reported then.
    pub fn new(
        name: &str,
        guid: &str,
        resource_location: Option<&str>,
        logging_on: bool,
    ) -> Result<Self, String> {
        if guid != GUID {
            return Err(format!(
                "fmi2Instantiate: GUID {guid} does not match this FMU's {GUID}; the \
                 modelDescription.xml and the binary come from different builds"
            ));
        }
        let bindings = Bindings::new()?;
        let start_settings = Settings::from_start_values()?;
        let resources = match resource_location {
            Some(loc) if !loc.is_empty() => resource_folder(loc),
            _ => Err("no fmuResourceLocation was given".to_string()),
        };
        let mut instance = Instance {
            name: name.to_string(),
            resources,
            bindings,
            core: Core::new(start_settings.clone()),
            start_settings,
            table_cache: None,
            logging_on,
            enabled: [true; 5],
            records: Vec::new(),
        };
        instance.set_debug_logging(logging_on, &[]);
        Ok(instance)
    }

    pub fn name(&self) -> &str {
        &self.name
    }

    pub fn phase(&self) -> Phase {
        self.core.phase
    }

    /// Messages produced since the last call, for the master's logger.
    pub fn take_records(&mut self) -> Vec<LogRecord> {
        std::mem::take(&mut self.records)
    }

    fn enabled(&self, category: &str) -> bool {
        LOG_CATEGORIES
            .iter()
            .position(|c| *c == category)
            .is_some_and(|i| self.enabled.get(i).copied().unwrap_or(false))
    }

    fn log(&mut self, status: Status, category: &'static str, message: String) {
        if self.enabled(category) {
            self.records.push(LogRecord {
                status,
                category,
                message,
            });
        }
    }

    /// Logs a trace line under logAll (built only when that category is on).
    pub fn trace(&mut self, message: impl FnOnce() -> String) {
        if self.enabled(ALL) {
            let message = message();
            self.log(Status::Ok, ALL, message);
        }
    }

    fn error(&mut self, message: String) -> Status {
        self.log(Status::Error, ERROR, message);
        Status::Error
    }

    /// Logs an error found by the FFI layer (NULL arguments and the like).
    pub fn report_error(&mut self, message: String) -> Status {
        self.error(message)
    }

    /// After an internal failure the instance is unusable until reset.
    pub fn force_error(&mut self) {
        self.core.phase = Phase::Error;
    }

    fn warning(&mut self, message: String) {
        self.log(Status::Warning, WARNING, message);
    }

    fn event(&mut self, message: String) {
        self.log(Status::Ok, EVENTS, message);
    }

    /// fmi2SetDebugLogging. With no categories, all are switched; otherwise the named
    /// ones. Logging off still reports Warning/Discard/Error messages after
    /// fmi2Instantiate (so a failure is never silent) until categories are switched off
    /// explicitly.
    pub fn set_debug_logging(&mut self, on: bool, categories: &[&str]) -> Status {
        if categories.is_empty() {
            self.logging_on = on;
            for (i, c) in LOG_CATEGORIES.iter().enumerate() {
                if let Some(flag) = self.enabled.get_mut(i) {
                    *flag = on || matches!(*c, WARNING | DISCARD | ERROR);
                }
            }
            return Status::Ok;
        }
        for name in categories {
            let Some(i) = LOG_CATEGORIES.iter().position(|c| c == name) else {
                return self.error(format!(
                    "fmi2SetDebugLogging: unknown log category '{name}' (known: {})",
                    LOG_CATEGORIES.join(", ")
                ));
            };
            if let Some(flag) = self.enabled.get_mut(i) {
                *flag = on;
            }
        }
        Status::Ok
    }

    fn require(&mut self, call: &str, allowed: &[Phase]) -> Result<(), Status> {
        if allowed.contains(&self.core.phase) {
            Ok(())
        } else {
            Err(self.error(format!(
                "{call} is not allowed in state {:?} (allowed in {allowed:?})",
                self.core.phase
            )))
        }
    }

    pub fn setup_experiment(
        &mut self,
        tolerance: Option<f64>,
        start_time: f64,
        stop_time: Option<f64>,
    ) -> Status {
        if let Err(s) = self.require("fmi2SetupExperiment", &[Phase::Instantiated]) {
            return s;
        }
        if let Some(tol) = tolerance {
            if !(tol.is_finite() && tol > 0.0) {
                return self.error(format!(
                    "fmi2SetupExperiment: tolerance {tol} must be finite and > 0"
                ));
            }
        }
        if !start_time.is_finite() {
            return self.error(format!(
                "fmi2SetupExperiment: start time {start_time} is not finite"
            ));
        }
        if let Some(stop) = stop_time {
            if !(stop.is_finite() && stop >= start_time) {
                return self.error(format!(
                    "fmi2SetupExperiment: stop time {stop} must be finite and not before the start time {start_time}"
                ));
            }
        }
        if let Some(tol) = tolerance {
            self.core.settings.rel_tol = tol;
        }
        self.core.start_time = start_time;
        self.core.stop_time = stop_time;
        self.core.last_successful_time = start_time;
        Status::Ok
    }

    pub fn enter_initialization_mode(&mut self) -> Status {
        if let Err(s) = self.require("fmi2EnterInitializationMode", &[Phase::Instantiated]) {
            return s;
        }
        self.core.phase = Phase::InitializationMode;
        Status::Ok
    }

    pub fn exit_initialization_mode(&mut self) -> Status {
        if let Err(s) = self.require("fmi2ExitInitializationMode", &[Phase::InitializationMode]) {
            return s;
        }
        if let Err(message) = self.prepare() {
            self.core.phase = Phase::Error;
            return self.error(format!("fmi2ExitInitializationMode: {message}"));
        }
        self.core.phase = Phase::StepComplete;
        let warnings = match &self.core.simulation {
            Some(sim) => start_warnings(sim, self.core.settings.initial_state),
            None => Vec::new(),
        };
        if warnings.is_empty() {
            return Status::Ok;
        }
        for w in warnings {
            self.warning(format!("fmi2ExitInitializationMode: {w}"));
        }
        Status::Warning
    }

    pub fn terminate(&mut self) -> Status {
        if let Err(s) = self.require("fmi2Terminate", &[Phase::StepComplete, Phase::StepFailed]) {
            return s;
        }
        self.core.phase = Phase::Terminated;
        Status::Ok
    }

    /// fmi2Reset: back to the state after fmi2Instantiate. The contact table is read
    /// again at the next initialization: its file may have changed meanwhile.
    pub fn reset(&mut self) -> Status {
        self.core = Core::new(self.start_settings.clone());
        self.table_cache = None;
        Status::Ok
    }

    /// The contact table the settings name: the file given in `contact_table`, or
    /// `resources/rsgeo.dat` when it is empty. Loaded once per path until fmi2Reset.
    fn table(&mut self) -> Result<Arc<ContactTable>, String> {
        let path = if self.core.settings.contact_table.is_empty() {
            let resources = self.resources.clone().map_err(|why| {
                format!("the FMU's own contact table is needed (contact_table is empty) but {why}")
            })?;
            resources.join("rsgeo.dat")
        } else {
            PathBuf::from(&self.core.settings.contact_table)
        };
        if let Some((cached, table)) = &self.table_cache {
            if *cached == path {
                return Ok(table.clone());
            }
        }
        let table = Arc::new(ContactTable::from_file(&path).map_err(|e| e.to_string())?);
        for notice in table.notices().to_vec() {
            self.event(notice);
        }
        self.event(format!(
            "loaded contact table {} ({} rows, y from {} to {} m), SHA-256 {}",
            path.display(),
            table.len(),
            rounded_metres(table.y_min()),
            rounded_metres(table.y_max()),
            table.sha256()
        ));
        self.table_cache = Some((path, table.clone()));
        Ok(table)
    }

    /// Builds the simulation from the settings if it is not built yet.
    fn prepare(&mut self) -> Result<(), String> {
        if self.core.simulation.is_some() {
            return Ok(());
        }
        let table = self.table()?;
        let setup = self.core.settings.setup(self.core.start_time, None);
        let simulation = setup.build(table).map_err(|e| e.to_string())?;
        self.core.simulation = Some(simulation);
        self.core.last_successful_time = self.core.start_time;
        Ok(())
    }

    fn lookup(
        &mut self,
        call: &str,
        kind: Kind,
        vr: u32,
    ) -> Result<(&'static Variable, Binding), Status> {
        match self.bindings.get(kind, vr) {
            Some(found) => Ok(found),
            None => Err(self.error(format!(
                "{call}: there is no {} variable with value reference {vr}",
                kind_name(kind)
            ))),
        }
    }

    /// Whether `variable` may be set in the current phase (the standard's table).
    fn check_settable(&mut self, call: &str, variable: &Variable) -> Result<(), Status> {
        let phase = self.core.phase;
        let ok = match variable.causality {
            Causality::Input => matches!(
                phase,
                Phase::Instantiated | Phase::InitializationMode | Phase::StepComplete
            ),
            Causality::Parameter => match phase {
                Phase::Instantiated | Phase::InitializationMode => true,
                Phase::StepComplete => variable.variability == Variability::Tunable,
                _ => false,
            },
            _ => {
                return Err(self.error(format!(
                    "{call}: '{}' is an output and cannot be set",
                    variable.name
                )))
            }
        };
        if ok {
            Ok(())
        } else {
            Err(self.error(format!(
                "{call}: '{}' ({:?} {:?}) cannot be set in state {phase:?}",
                variable.name, variable.causality, variable.variability
            )))
        }
    }

    /// The value checks of a Real before it is written.
    fn check_real(
        &mut self,
        call: &str,
        variable: &Variable,
        binding: Binding,
        value: f64,
    ) -> Result<(), Status> {
        let name = variable.name;
        let problem = if !value.is_finite() {
            Some("is not finite".to_string())
        } else {
            match binding {
                Binding::Speed if value <= 0.0 => Some("must be > 0 m/s".into()),
                Binding::RelativeTolerance | Binding::AbsoluteTolerance if value <= 0.0 => {
                    Some("must be > 0".into())
                }
                Binding::MaxStep if value < 0.0 => Some("must be >= 0 (0: no limit)".into()),
                // The command line's --set applies the same check (Parameters::assign).
                Binding::ModelParameter(i) => PARAMETERS[i].problem(value).map(str::to_string),
                _ => None,
            }
        };
        match problem {
            Some(p) => Err(self.error(format!("{call}: {name} = {value} {p}"))),
            None => Ok(()),
        }
    }

    pub fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Status {
        self.set_values("fmi2SetReal", Kind::Real, vrs, |i| Value::Real(values[i]))
    }

    pub fn set_boolean(&mut self, vrs: &[u32], values: &[bool]) -> Status {
        self.set_values("fmi2SetBoolean", Kind::Boolean, vrs, |i| {
            Value::Boolean(values[i])
        })
    }

    pub fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> Status {
        self.set_values("fmi2SetInteger", Kind::Integer, vrs, |i| {
            Value::Integer(values[i])
        })
    }

    pub fn set_string(&mut self, vrs: &[u32], values: &[&str]) -> Status {
        self.set_values("fmi2SetString", Kind::String, vrs, |i| {
            Value::String(values[i])
        })
    }

    /// Checks every value first and writes only if all are acceptable.
    fn set_values<'a>(
        &mut self,
        call: &str,
        kind: Kind,
        vrs: &[u32],
        value: impl Fn(usize) -> Value<'a>,
    ) -> Status {
        let mut writes = Vec::with_capacity(vrs.len());
        for (i, &vr) in vrs.iter().enumerate() {
            let (variable, binding) = match self.lookup(call, kind, vr) {
                Ok(found) => found,
                Err(s) => return s,
            };
            if let Err(s) = self.check_settable(call, variable) {
                return s;
            }
            let v = value(i);
            match v {
                Value::Real(x) => {
                    if let Err(s) = self.check_real(call, variable, binding, x) {
                        return s;
                    }
                }
                // The settings' own rules (range, known names), tried on a copy so that
                // a refused value leaves every other one of the call unwritten.
                _ => {
                    if let Err(e) = self.core.settings.clone().write(binding, &v) {
                        return self.error(format!("{call}: {e}"));
                    }
                }
            }
            writes.push((variable, binding, v));
        }
        let mut status = Status::Ok;
        for (variable, binding, v) in writes {
            if let Err(e) = self.core.settings.write(binding, &v) {
                return self.error(format!("{call}: {}: {e}", variable.name));
            }
            if let (Binding::Speed, Value::Real(v)) = (binding, &v) {
                if *v < LOWEST_VALID_SPEED {
                    self.warning(format!("{call}: {}", low_speed_warning(*v)));
                    status = Status::Warning;
                }
            }
            match self.core.phase {
                // Before the first step every change rebuilds the initial state, except
                // the step budget, which only the steps read.
                Phase::Instantiated | Phase::InitializationMode => {
                    if binding != Binding::MaxInternalSteps {
                        self.core.simulation = None
                    }
                }
                // During the run: the speed applies from the next step on; a tuned
                // parameter from now on.
                _ => {
                    if let Binding::ModelParameter(_) = binding {
                        let params = self.core.settings.params;
                        if let Some(sim) = self.core.simulation.as_mut() {
                            if let Err(e) = sim.set_params(params) {
                                self.core.phase = Phase::Error;
                                return self.error(format!("{call}: {}: {e}", variable.name));
                            }
                        }
                    }
                }
            }
        }
        status
    }

    /// fmi2SetRealInputDerivatives: first derivatives of the inputs (the speed and the
    /// car body's motion), applied over the next communication step.
    pub fn set_real_input_derivatives(
        &mut self,
        vrs: &[u32],
        orders: &[i32],
        values: &[f64],
    ) -> Status {
        const CALL: &str = "fmi2SetRealInputDerivatives";
        if let Err(s) = self.require(
            CALL,
            &[
                Phase::Instantiated,
                Phase::InitializationMode,
                Phase::StepComplete,
            ],
        ) {
            return s;
        }
        let mut rate = self.core.speed_rate;
        let mut car_body_rates = self.core.car_body_rates;
        for (i, &vr) in vrs.iter().enumerate() {
            let (variable, binding) = match self.lookup(CALL, Kind::Real, vr) {
                Ok(found) => found,
                Err(s) => return s,
            };
            if !matches!(binding, Binding::Speed | Binding::CarBody(_)) {
                return self.error(format!("{CALL}: '{}' is not an input", variable.name));
            }
            if orders[i] != 1 {
                return self.error(format!(
                    "{CALL}: order {} for '{}': only first derivatives are interpolated",
                    orders[i], variable.name
                ));
            }
            if !values[i].is_finite() {
                return self.error(format!(
                    "{CALL}: derivative of '{}' = {} is not finite",
                    variable.name, values[i]
                ));
            }
            match binding {
                Binding::CarBody(k) => car_body_rates[k] = values[i],
                _ => rate = values[i],
            }
        }
        self.core.speed_rate = rate;
        self.core.car_body_rates = car_body_rates;
        Status::Ok
    }

    fn check_gettable(&mut self, call: &str) -> Result<(), Status> {
        self.require(
            call,
            &[
                Phase::InitializationMode,
                Phase::StepComplete,
                Phase::StepFailed,
                Phase::Terminated,
                Phase::Error,
            ],
        )
    }

    /// The report at the current state, building the initial state if needed.
    fn snapshot(&mut self, call: &str) -> Result<Snapshot, Status> {
        if self.core.phase == Phase::InitializationMode {
            if let Err(message) = self.prepare() {
                return Err(self.error(format!("{call}: {message}")));
            }
        }
        let Some(sim) = self.core.simulation.as_ref() else {
            return Err(self.error(format!(
                "{call}: no simulation state exists (initialization failed)"
            )));
        };
        match Snapshot::evaluate(sim.bogie(), sim.time(), sim.state()) {
            Ok(s) => Ok(s),
            Err(e) => Err(self.error(format!("{call}: outputs at t = {} s: {e}", sim.time()))),
        }
    }

    pub fn get_real(&mut self, vrs: &[u32], out: &mut [f64]) -> Status {
        const CALL: &str = "fmi2GetReal";
        if let Err(s) = self.check_gettable(CALL) {
            return s;
        }
        let mut snapshot: Option<[f64; crate::report::QUANTITY_COUNT]> = None;
        for (i, &vr) in vrs.iter().enumerate() {
            let (_, binding) = match self.lookup(CALL, Kind::Real, vr) {
                Ok(found) => found,
                Err(s) => return s,
            };
            out[i] = match binding {
                Binding::Output(k) => {
                    if snapshot.is_none() {
                        match self.snapshot(CALL) {
                            Ok(s) => snapshot = Some(s.values()),
                            Err(s) => return s,
                        }
                    }
                    snapshot.map_or(f64::NAN, |values| values[k])
                }
                other => match self.core.settings.read(other) {
                    Some(Value::Real(x)) => x,
                    _ => return self.error(format!("{CALL}: value reference {vr} is not Real")),
                },
            };
        }
        Status::Ok
    }

    pub fn get_integer(&mut self, vrs: &[u32], out: &mut [i32]) -> Status {
        const CALL: &str = "fmi2GetInteger";
        if let Err(s) = self.check_gettable(CALL) {
            return s;
        }
        if self.core.phase == Phase::InitializationMode {
            if let Err(message) = self.prepare() {
                return self.error(format!("{CALL}: {message}"));
            }
        }
        let stats = self
            .core
            .simulation
            .as_ref()
            .map(Simulation::statistics)
            .unwrap_or_default();
        for (i, &vr) in vrs.iter().enumerate() {
            let (variable, binding) = match self.lookup(CALL, Kind::Integer, vr) {
                Ok(found) => found,
                Err(s) => return s,
            };
            let which = match binding {
                Binding::Statistic(which) => which,
                other => match self.core.settings.read(other) {
                    Some(Value::Integer(v)) => {
                        out[i] = v;
                        continue;
                    }
                    _ => {
                        return self.error(format!(
                            "{CALL}: '{}' is not an Integer variable",
                            variable.name
                        ))
                    }
                },
            };
            let count = match which {
                Statistic::AcceptedSteps => stats.accepted_steps,
                Statistic::RejectedSteps => stats.rejected_steps,
                Statistic::RhsEvaluations => stats.rhs_evaluations,
            };
            out[i] = match i32::try_from(count) {
                Ok(v) => v,
                Err(_) => {
                    self.warning(format!(
                        "{CALL}: '{}' = {count} exceeds the range of fmi2Integer; reported as {}",
                        variable.name,
                        i32::MAX
                    ));
                    i32::MAX
                }
            };
        }
        Status::Ok
    }

    pub fn get_boolean(&mut self, vrs: &[u32], out: &mut [bool]) -> Status {
        const CALL: &str = "fmi2GetBoolean";
        if let Err(s) = self.check_gettable(CALL) {
            return s;
        }
        for (i, &vr) in vrs.iter().enumerate() {
            let (_, binding) = match self.lookup(CALL, Kind::Boolean, vr) {
                Ok(found) => found,
                Err(s) => return s,
            };
            match self.core.settings.read(binding) {
                Some(Value::Boolean(b)) => out[i] = b,
                _ => return self.error(format!("{CALL}: value reference {vr} is not Boolean")),
            }
        }
        Status::Ok
    }

    /// The strings for `vrs`; the FFI layer keeps them alive until the next call.
    pub fn get_string(&mut self, vrs: &[u32]) -> Result<Vec<String>, Status> {
        const CALL: &str = "fmi2GetString";
        self.check_gettable(CALL)?;
        let mut out = Vec::with_capacity(vrs.len());
        for &vr in vrs {
            let (_, binding) = self.lookup(CALL, Kind::String, vr)?;
            match self.core.settings.read(binding) {
                Some(Value::String(s)) => out.push(s.to_string()),
                _ => return Err(self.error(format!("{CALL}: value reference {vr} is not String"))),
            }
        }
        Ok(out)
    }

    /// fmi2DoStep from `t` (must be the current time) over `h`.
    pub fn do_step(&mut self, t: f64, h: f64) -> Status {
        const CALL: &str = "fmi2DoStep";
        if let Err(s) = self.require(CALL, &[Phase::StepComplete]) {
            return s;
        }
        self.trace(|| {
            format!("{CALL}(currentCommunicationPoint = {t}, communicationStepSize = {h})")
        });
        if !(h.is_finite() && h > 0.0) {
            return self.error(format!(
                "{CALL}: communication step size {h} must be finite and > 0"
            ));
        }
        let now = self.core.time();
        if !(t.is_finite() && (t - now).abs() <= 1e-9 * now.abs().max(1.0)) {
            return self.error(format!(
                "{CALL}: currentCommunicationPoint {t} is not the FMU's current time {now}"
            ));
        }
        let target = t + h;
        if let Some(stop) = self.core.stop_time {
            if target > stop + 1e-9 * stop.abs().max(1.0) {
                return self.error(format!(
                    "{CALL}: the step to t = {target} s passes the stop time {stop} s set by fmi2SetupExperiment"
                ));
            }
        }
        let profile = self.core.settings.speed_profile(self.core.speed_rate, now);
        let car_body = self
            .core
            .settings
            .car_body_input(self.core.car_body_rates, now);
        let budget = self.core.settings.max_internal_steps;
        let Some(sim) = self.core.simulation.as_mut() else {
            return self.error(format!("{CALL}: no simulation state exists"));
        };
        let result = sim
            .set_speed(profile)
            .and_then(|()| sim.set_car_body(car_body))
            .and_then(|()| sim.advance_within(target, budget));
        let reached = sim.time();
        self.core.speed_rate = 0.0;
        self.core.car_body_rates = [0.0; 8];
        let error = match result {
            Ok(()) => {
                self.core.last_successful_time = reached;
                let speed = profile.at(reached);
                if speed < LOWEST_VALID_SPEED && profile.at(now) >= LOWEST_VALID_SPEED {
                    self.warning(format!(
                        "{CALL}: at t = {reached} s: {}",
                        low_speed_warning(speed)
                    ));
                    return Status::Warning;
                }
                return Status::Ok;
            }
            Err(e) => e,
        };
        // The state at the last accepted time is sane in each of these cases: the
        // master learns it through fmi2GetRealStatus(fmi2LastSuccessfulTime).
        let speed_zero = profile.first_non_positive(now, target);
        let (why, ends_the_run) = match (&error, speed_zero) {
            (
                SimulationError::Integration {
                    error:
                        IntegrationError::System {
                            time,
                            error: error @ ModelError::LeftTable { .. },
                        },
                    ..
                },
                _,
            ) => (format!("derailment at t = {time} s: {error}"), true),
            (
                SimulationError::Integration {
                    error:
                        IntegrationError::System { .. } | IntegrationError::StepSizeUnderflow { .. },
                    ..
                }
                | SimulationError::StepBudget { .. },
                Some(zero),
            ) => (
                format!(
                    "the speed V(t) (V = {} m/s, ramp_acceleration = {} m/s² from t = {} s, input \
                     derivative {} m/s²) reaches 0 m/s at t = {zero} s, within this step, and the \
                     model needs V > 0 ({error})",
                    profile.initial, profile.ramp_acceleration, profile.ramp_start, profile.rate
                ),
                true,
            ),
            (
                SimulationError::Integration {
                    error: IntegrationError::StepSizeUnderflow { .. },
                    ..
                },
                None,
            ) => (error.to_string(), false),
            (SimulationError::StepBudget { .. }, None) => (
                format!(
                    "{error}; raise max_internal_steps (now {budget}) or shorten the communication step"
                ),
                false,
            ),
            _ => {
                self.core.phase = Phase::Error;
                self.core.last_successful_time = reached;
                return self.error(format!("{CALL}: from t = {t} s to {target} s: {error}"));
            }
        };
        self.core.phase = Phase::StepFailed;
        self.core.last_successful_time = reached;
        self.core.terminated = ends_the_run;
        let what = if ends_the_run {
            "The simulation ends here"
        } else {
            "The step was not completed"
        };
        self.log(
            Status::Discard,
            DISCARD,
            format!(
                "{CALL}: from t = {t} s to {target} s: {why}. {what}; the last accepted state is at t = {reached} s"
            ),
        );
        if ends_the_run {
            self.event(format!("terminated at t = {reached} s: {why}"));
        }
        Status::Discard
    }

    pub fn real_status(&mut self, kind: StatusKind) -> Result<f64, Status> {
        self.status_query("fmi2GetRealStatus")?;
        match kind {
            StatusKind::LastSuccessfulTime => Ok(self.core.last_successful_time),
            other => Err(self.unsupported_status("fmi2GetRealStatus", other)),
        }
    }

    pub fn boolean_status(&mut self, kind: StatusKind) -> Result<bool, Status> {
        self.status_query("fmi2GetBooleanStatus")?;
        match kind {
            StatusKind::Terminated => Ok(self.core.terminated),
            other => Err(self.unsupported_status("fmi2GetBooleanStatus", other)),
        }
    }

    /// fmi2GetStatus, fmi2GetIntegerStatus, fmi2GetStringStatus: no kind applies to a
    /// slave that never returns fmi2Pending.
    pub fn other_status(&mut self, call: &str, kind: StatusKind) -> Status {
        if let Err(s) = self.status_query(call) {
            return s;
        }
        self.unsupported_status(call, kind)
    }

    fn status_query(&mut self, call: &str) -> Result<(), Status> {
        self.require(
            call,
            &[Phase::StepComplete, Phase::StepFailed, Phase::Terminated],
        )
    }

    fn unsupported_status(&mut self, call: &str, kind: StatusKind) -> Status {
        self.log(
            Status::Discard,
            DISCARD,
            format!(
                "{call}: status kind {kind:?} is not provided (this FMU never returns fmi2Pending)"
            ),
        );
        Status::Discard
    }

    /// fmi2CancelStep, fmi2GetRealOutputDerivatives, fmi2GetDirectionalDerivative:
    /// capabilities the model description does not claim.
    pub fn not_provided(&mut self, call: &str, why: &str) -> Status {
        self.error(format!("{call}: {why}"))
    }

    /// fmi2GetFMUstate: a copy of everything that determines the future.
    pub fn get_state(&mut self) -> Core {
        self.core.clone()
    }

    /// fmi2SetFMUstate.
    pub fn set_state(&mut self, core: &Core) -> Status {
        self.core = core.clone();
        Status::Ok
    }

    pub fn serialize(&self, core: &Core) -> Vec<u8> {
        fmu_state::serialize(core)
    }

    pub fn deserialize(&mut self, bytes: &[u8]) -> Result<Core, Status> {
        let decoded = match fmu_state::deserialize(bytes) {
            Ok(d) => d,
            Err(e) => return Err(self.error(format!("fmi2DeSerializeFMUstate: {e}"))),
        };
        let mut core = decoded.core;
        if let Some(saved) = decoded.simulation {
            // The table is not in the bytes: load the one the state names and make sure
            // it is the table the state was computed with.
            let previous = std::mem::replace(&mut self.core.settings, core.settings.clone());
            let table = self.table();
            self.core.settings = previous;
            let table = match table {
                Ok(t) => t,
                Err(e) => {
                    return Err(self.error(format!(
                    "fmi2DeSerializeFMUstate: the contact table of the state cannot be loaded: {e}"
                )))
                }
            };
            if table.fingerprint() != saved.table_fingerprint {
                return Err(self.error(
                    "fmi2DeSerializeFMUstate: the state was computed with a different contact table".into(),
                ));
            }
            let mut bogie = match Bogie::new(saved.params, table, saved.speed, saved.options) {
                Ok(b) => b,
                Err(e) => return Err(self.error(format!("fmi2DeSerializeFMUstate: {e}"))),
            };
            if let Err(e) = bogie.set_car_body(saved.car_body) {
                return Err(self.error(format!("fmi2DeSerializeFMUstate: {e}")));
            }
            match Simulation::restore(bogie, &saved.integrator) {
                Ok(simulation) => core.simulation = Some(simulation),
                Err(e) => return Err(self.error(format!("fmi2DeSerializeFMUstate: {e}"))),
            }
        }
        Ok(core)
    }
}
