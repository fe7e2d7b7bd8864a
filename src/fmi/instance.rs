//! One FMU instance in safe Rust: the FMI 2.0 Co-Simulation state machine, variable
//! access, stepping, FMU states, for any [`FmuModel`]. No FFI types here: `ffi`
//! translates the C ABI to the [`Slave`] methods and sends [`Slave::take_records`]
//! through the master's logger.

use std::any::Any;
use std::ffi::CStr;
use std::path::PathBuf;

use crate::support::figure::Figure;

pub use super::calling_sequence::Phase;
pub use super::calling_sequence::Standard;
use super::calling_sequence::{settable, Call, Function};
use super::description::{Causality, Kind, ModelDescription, Variable, ALL};
use super::fmu_state;
use super::model::{
    start_settings, Binding, FmuModel, FmuSettings, FmuStatePayload, Services, StepOutcome, Value,
};

/// fmi2Status.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Status {
    Ok = 0,
    Warning = 1,
    Discard = 2,
    Error = 3,
    Fatal = 4,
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

/// The log categories every FMU of this crate declares and logs under.
pub const EVENTS: &str = "logEvents";
pub const WARNING: &str = "logStatusWarning";
pub const DISCARD: &str = "logStatusDiscard";
pub const ERROR: &str = "logStatusError";
pub const ALL_MESSAGES: &str = "logAll";
pub const CATEGORIES: [&str; 5] = [EVENTS, WARNING, DISCARD, ERROR, ALL_MESSAGES];

/// The categories whose messages are reported even with logging off (until switched off
/// by name), so that a failure is never silent.
fn reported_without_logging(category: &str) -> bool {
    matches!(category, WARNING | DISCARD | ERROR)
}

/// The messages of one instance, filtered by the categories switched on.
#[derive(Debug)]
pub struct Log {
    categories: &'static [&'static str],
    enabled: Vec<bool>,
    records: Vec<LogRecord>,
}

impl Log {
    /// The categories at fmi2Instantiate: with `logging_on` all but logAll, the trace of
    /// every call, which stays off until fmi2SetDebugLogging asks for it (by name, or with
    /// no names, which means every category). A master that instantiates with logging on
    /// (libcosim does) would otherwise have the FMU format a line per fmi2DoStep for it to
    /// drop: 8 % of the FMU's instructions under libcosim. Without `logging_on`, the
    /// Warning/Discard/Error messages are still on, so that a failure is never silent.
    fn new(categories: &'static [&'static str], logging_on: bool) -> Self {
        let enabled = categories
            .iter()
            .map(|c| reported_without_logging(c) || (logging_on && *c != ALL_MESSAGES))
            .collect();
        Self {
            categories,
            enabled,
            records: Vec::new(),
        }
    }

    fn enabled(&self, category: &str) -> bool {
        self.categories
            .iter()
            .position(|c| *c == category)
            .is_some_and(|i| self.enabled.get(i).copied().unwrap_or(false))
    }

    fn push(&mut self, status: Status, category: &'static str, message: String) {
        if self.enabled(category) {
            self.records.push(LogRecord {
                status,
                category,
                message,
            });
        }
    }

    /// A trace line under logAll, built only when that category is on.
    pub fn trace(&mut self, message: impl FnOnce() -> String) {
        if self.enabled(ALL_MESSAGES) {
            let message = message();
            self.push(Status::Ok, ALL_MESSAGES, message);
        }
    }

    pub fn event(&mut self, message: String) {
        self.push(Status::Ok, EVENTS, message);
    }

    pub fn warning(&mut self, message: String) {
        self.push(Status::Warning, WARNING, message);
    }

    pub fn discard(&mut self, message: String) -> Status {
        self.push(Status::Discard, DISCARD, message);
        Status::Discard
    }

    pub fn error(&mut self, message: String) -> Status {
        self.push(Status::Error, ERROR, message);
        Status::Error
    }
}

/// Everything an FMU state captures: get → step → set → step replays bit-identically.
pub struct Core<M: FmuModel> {
    pub(super) phase: Phase,
    pub(super) settings: M::Settings,
    pub(super) start_time: f64,
    pub(super) stop_time: Option<f64>,
    /// Derivatives of the inputs for the next communication step.
    pub(super) rates: M::Rates,
    pub(super) run: RunSlot<M>,
    pub(super) terminated: bool,
    pub(super) last_successful_time: f64,
}

/// The run, once built, and its Real outputs once asked for. The outputs are a function
/// of the run alone ([`FmuModel::outputs`]), so they are computed once per state of the
/// run: a master that reads its outputs in several fmi2GetReal calls per step (one per
/// variable, say) pays for one evaluation, not one per call. Every change of the run
/// goes through `RunSlot::get_mut` or `RunSlot::set`, which forget the outputs.
///
/// The costly outputs ([`FmuModel::costly_output`]) are computed only once a call asks
/// for one of them; the flag beside the outputs says whether they are in.
///
/// The run is boxed so that an instance, and an FMU state, stays small: each is moved
/// by value on the stack of the master's thread, which a master may have made small.
pub struct RunSlot<M: FmuModel> {
    run: Option<Box<M::Run>>,
    outputs: Option<(M::Outputs, bool)>,
}

impl<M: FmuModel> Clone for RunSlot<M> {
    fn clone(&self) -> Self {
        Self {
            run: self.run.clone(),
            outputs: self.outputs.clone(),
        }
    }
}

impl<M: FmuModel> RunSlot<M> {
    pub(super) const fn empty() -> Self {
        Self {
            run: None,
            outputs: None,
        }
    }

    pub(super) fn get(&self) -> Option<&M::Run> {
        self.run.as_deref()
    }

    /// The run for changing it; its outputs are forgotten.
    pub(super) fn get_mut(&mut self) -> Option<&mut M::Run> {
        self.outputs = None;
        self.run.as_deref_mut()
    }

    pub(super) fn set(&mut self, run: Option<M::Run>) {
        self.outputs = None;
        self.run = run.map(Box::new);
    }

    pub(super) fn is_some(&self) -> bool {
        self.run.is_some()
    }

    /// The outputs of the run, the costly ones among them if `costly` (computed now if
    /// not since its last change); `None` without a run. A failure is not kept: the next
    /// call tries again.
    fn outputs(&mut self, costly: bool) -> Option<Result<&M::Outputs, String>> {
        let run = self.run.as_deref()?;
        let missing = match &self.outputs {
            None => true,
            Some((_, with_costly)) => costly && !with_costly,
        };
        if missing {
            match M::outputs(run, costly) {
                Ok(outputs) => self.outputs = Some((outputs, costly)),
                Err(e) => return Some(Err(e)),
            }
        }
        self.outputs.as_ref().map(|(outputs, _)| Ok(outputs))
    }
}

impl<M: FmuModel> Clone for Core<M> {
    fn clone(&self) -> Self {
        Self {
            phase: self.phase,
            settings: self.settings.clone(),
            start_time: self.start_time,
            stop_time: self.stop_time,
            rates: self.rates.clone(),
            run: self.run.clone(),
            terminated: self.terminated,
            last_successful_time: self.last_successful_time,
        }
    }
}

impl<M: FmuModel> Core<M> {
    fn new(settings: M::Settings) -> Self {
        Self {
            phase: Phase::Instantiated,
            settings,
            start_time: 0.0,
            stop_time: None,
            rates: M::Rates::default(),
            run: RunSlot::empty(),
            terminated: false,
            last_successful_time: 0.0,
        }
    }

    fn time(&self) -> f64 {
        self.run.get().map_or(self.start_time, M::time)
    }

    pub fn settings(&self) -> &M::Settings {
        &self.settings
    }

    /// The run, once initialisation has built it.
    pub fn run(&self) -> Option<&M::Run> {
        self.run.get()
    }
}

/// The variable and binding behind each value reference, per type.
struct Bindings<B> {
    by_kind: [Vec<Option<(&'static Variable, B)>>; 4],
    /// The value reference of the independent variable (`time`), which the instance
    /// serves itself.
    time: Option<u32>,
}

fn kind_slot(kind: Kind) -> usize {
    match kind {
        Kind::Real => 0,
        Kind::Integer => 1,
        Kind::Boolean => 2,
        Kind::String => 3,
    }
}

impl<B: Copy> Bindings<B> {
    fn new(
        description: &'static ModelDescription,
        bind: impl Fn(&Variable) -> Result<B, String>,
    ) -> Result<Self, String> {
        let mut by_kind: [Vec<Option<(&'static Variable, B)>>; 4] = Default::default();
        let mut time = None;
        for v in description.variables {
            if v.causality == Causality::Independent {
                time = Some(v.value_reference);
                continue;
            }
            let binding = bind(v)?;
            let table = &mut by_kind[kind_slot(v.kind)];
            let vr = v.value_reference as usize;
            if table.len() <= vr {
                table.resize(vr + 1, None);
            }
            table[vr] = Some((v, binding));
        }
        Ok(Self { by_kind, time })
    }

    fn get(&self, kind: Kind, vr: u32) -> Option<(&'static Variable, B)> {
        self.by_kind[kind_slot(kind)]
            .get(vr as usize)
            .copied()
            .flatten()
    }
}

/// An FMU state as the C ABI hands it around: a `Core` of the instance's model.
pub type SavedState = Box<dyn Any>;

/// One instance of an FMU, as the C ABI drives it: the FMI 2.0 Co-Simulation calls.
pub trait Slave {
    fn phase(&self) -> Phase;
    /// Messages produced since the last call, for the master's logger.
    fn take_records(&mut self) -> Vec<LogRecord>;
    /// Logs an error found by the FFI layer (NULL arguments and the like).
    fn report_error(&mut self, message: String) -> Status;
    /// After an internal failure the instance is unusable until reset.
    fn force_error(&mut self);
    fn set_debug_logging(&mut self, on: bool, categories: &[&str]) -> Status;
    fn setup_experiment(
        &mut self,
        tolerance: Option<f64>,
        start_time: f64,
        stop_time: Option<f64>,
    ) -> Status;
    fn enter_initialization_mode(&mut self) -> Status;
    fn exit_initialization_mode(&mut self) -> Status;
    fn terminate(&mut self) -> Status;
    fn reset(&mut self) -> Status;
    fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Status;
    fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> Status;
    fn set_boolean(&mut self, vrs: &[u32], values: &[bool]) -> Status;
    /// The master's C strings as it passed them: FMI 2.0's strings are UTF-8, and one that
    /// is not is refused by the name of the variable it was meant for.
    fn set_string(&mut self, vrs: &[u32], values: &[&CStr]) -> Status;
    fn set_real_input_derivatives(&mut self, vrs: &[u32], orders: &[i32], values: &[f64])
        -> Status;
    fn get_real(&mut self, vrs: &[u32], out: &mut [f64]) -> Status;
    fn get_integer(&mut self, vrs: &[u32], out: &mut [i32]) -> Status;
    fn get_boolean(&mut self, vrs: &[u32], out: &mut [bool]) -> Status;
    /// The strings for `vrs`; the FFI layer keeps them alive until the next call.
    fn get_string(&mut self, vrs: &[u32]) -> Result<Vec<String>, Status>;
    fn do_step(&mut self, t: f64, h: f64) -> Status;
    fn real_status(&mut self, kind: StatusKind) -> Result<f64, Status>;
    /// What fmi3DoStep reports beside its status, in any phase: whether the run has
    /// ended (terminateSimulation) and the time of its last accepted state
    /// (lastSuccessfulTime).
    fn step_report(&self) -> (bool, f64);
    fn boolean_status(&mut self, kind: StatusKind) -> Result<bool, Status>;
    /// fmi2GetStatus, fmi2GetIntegerStatus, fmi2GetStringStatus: no kind applies to a
    /// slave that never returns fmi2Pending.
    fn other_status(&mut self, call: Call, kind: StatusKind) -> Status;
    /// fmi2CancelStep, fmi2GetRealOutputDerivatives, fmi2GetDirectionalDerivative:
    /// capabilities the model description does not claim.
    fn not_provided(&mut self, call: &str, why: &str) -> Status;
    /// fmi2GetFMUstate: a copy of everything that determines the future.
    fn get_state(&mut self) -> SavedState;
    /// fmi2SetFMUstate.
    fn set_state(&mut self, state: &SavedState) -> Status;
    fn serialize(&mut self, state: &SavedState) -> Result<Vec<u8>, Status>;
    fn deserialize(&mut self, bytes: &[u8]) -> Result<SavedState, Status>;
}

/// One instance of the FMU of model `M`.
pub struct Instance<M: FmuModel> {
    /// Which functions drive it: the names its messages give.
    standard: Standard,
    /// The FMU's `resources/` folder, or why it is not known.
    resources: Result<PathBuf, String>,
    bindings: Bindings<Binding<M>>,
    start_settings: M::Settings,
    core: Core<M>,
    cache: M::Cache,
    log: Log,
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

/// Where the FMU's `resources/` folder is, as the master said it: FMI 2.0 gives a URI
/// (fmuResourceLocation), FMI 3.0 a path (resourcePath); either may be missing.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ResourceLocation<'a> {
    Uri(&'a str),
    Path(&'a str),
    Missing,
}

impl ResourceLocation<'_> {
    /// The folder, or why it is not known (reported when a resource is needed).
    fn folder(self) -> Result<PathBuf, String> {
        match self {
            Self::Uri(uri) if !uri.is_empty() => resource_folder(uri),
            Self::Path(path) if !path.is_empty() => Ok(PathBuf::from(path)),
            Self::Uri(_) | Self::Missing => Err("no fmuResourceLocation was given".to_string()),
            Self::Path(_) => Err("no resourcePath was given".to_string()),
        }
    }
}

/// The token that identifies an FMU's build: FMI 2.0's GUID, FMI 3.0's instantiationToken.
const fn token_name(standard: Standard) -> &'static str {
    match standard {
        Standard::Fmi2 => "GUID",
        Standard::Fmi3 => "instantiationToken",
    }
}

/// fmi2Instantiate or fmi3InstantiateCoSimulation: the instance of the FMU whose GUID
/// (instantiation token) is `guid`.
pub fn instantiate(
    standard: Standard,
    guid: &str,
    resources: ResourceLocation,
    logging_on: bool,
) -> Result<Box<dyn Slave>, String> {
    use super::{bogie_fmu::BogieFmu, car_body_fmu::CarBodyFmu};
    if guid == BogieFmu::DESCRIPTION.guid {
        Ok(Box::new(Instance::<BogieFmu>::with_standard(
            standard, guid, resources, logging_on,
        )?))
    } else if guid == CarBodyFmu::DESCRIPTION.guid {
        Ok(Box::new(Instance::<CarBodyFmu>::with_standard(
            standard, guid, resources, logging_on,
        )?))
    } else {
        let known: Vec<String> = ALL
            .iter()
            .map(|d| format!("{} {}", d.model_identifier, d.guid))
            .collect();
        Err(format!(
            "{}: {} {guid} is none of this binary's FMUs ({}); the \
             modelDescription.xml and the binary come from different builds",
            Function::Instantiate.name(standard),
            token_name(standard),
            known.join(", ")
        ))
    }
}

impl<M: FmuModel> Instance<M> {
    /// fmi2Instantiate: checks the GUID; the resource location is only needed when a
    /// resource is used, so a bad one is reported then.
    pub fn new(
        guid: &str,
        resource_location: Option<&str>,
        logging_on: bool,
    ) -> Result<Self, String> {
        let resources = resource_location.map_or(ResourceLocation::Missing, ResourceLocation::Uri);
        Self::with_standard(Standard::Fmi2, guid, resources, logging_on)
    }

    /// An instance driven through `standard`'s functions.
    pub fn with_standard(
        standard: Standard,
        guid: &str,
        resources: ResourceLocation,
        logging_on: bool,
    ) -> Result<Self, String> {
        let description = M::DESCRIPTION;
        if guid != description.guid {
            return Err(format!(
                "{}: {} {guid} does not match {}'s {}; the \
                 modelDescription.xml and the binary come from different builds",
                Function::Instantiate.name(standard),
                token_name(standard),
                description.model_identifier,
                description.guid
            ));
        }
        let bindings = Bindings::new(description, M::Settings::bind)?;
        let start_settings = start_settings::<M>()?;
        let instance = Instance {
            standard,
            resources: resources.folder(),
            bindings,
            core: Core::new(start_settings.clone()),
            start_settings,
            cache: M::Cache::default(),
            log: Log::new(description.log_categories, logging_on),
        };
        Ok(instance)
    }

    /// The FMU state as it is now (for the crate's tests).
    pub fn core(&self) -> &Core<M> {
        &self.core
    }

    fn error(&mut self, message: String) -> Status {
        self.log.error(message)
    }

    /// The call's check against the calling sequence ([`Call::allowed`]).
    fn require(&mut self, call: Call) -> Result<(), Status> {
        let allowed = call.allowed();
        if allowed.contains(&self.core.phase) {
            Ok(())
        } else {
            let names: Vec<&str> = allowed.iter().map(|p| p.name(self.standard)).collect();
            Err(self.error(format!(
                "{} is not allowed in state {} (allowed in {})",
                call.name(self.standard),
                self.core.phase.name(self.standard),
                names.join(", ")
            )))
        }
    }

    /// Builds the run from the settings if it is not built yet.
    fn prepare(&mut self) -> Result<(), String> {
        if self.core.run.is_some() {
            return Ok(());
        }
        let services = Services {
            resources: &self.resources,
            cache: &mut self.cache,
            log: &mut self.log,
        };
        let run = M::build(services, &self.core.settings, self.core.start_time)?;
        self.core.run.set(Some(run));
        self.core.last_successful_time = self.core.start_time;
        Ok(())
    }

    /// The variable and binding of `vr`: a table lookup on the master's every call, its
    /// error kept out of line.
    #[inline]
    fn lookup(
        &mut self,
        call: &str,
        kind: Kind,
        vr: u32,
    ) -> Result<(&'static Variable, Binding<M>), Status> {
        match self.bindings.get(kind, vr) {
            Some(found) => Ok(found),
            None => Err(self.unknown_reference(call, kind, vr)),
        }
    }

    #[cold]
    #[inline(never)]
    fn unknown_reference(&mut self, call: &str, kind: Kind, vr: u32) -> Status {
        if kind == Kind::Real && self.bindings.time == Some(vr) {
            return self.error(format!(
                "{call}: value reference {vr} is the independent variable 'time', which only \
                 the FMU advances"
            ));
        }
        self.error(format!(
            "{call}: there is no {} variable with value reference {vr}",
            kind.name()
        ))
    }

    /// Whether `variable` may be set in the current phase (the standard's table).
    fn check_settable(&mut self, call: &str, variable: &Variable) -> Result<(), Status> {
        let phase = self.core.phase;
        let Some(ok) = settable(variable.causality, variable.variability, phase) else {
            return Err(self.error(format!(
                "{call}: '{}' is an output and cannot be set",
                variable.name
            )));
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

    /// Why `value` may not be written to `variable`, if it may not.
    fn value_problem(
        &self,
        variable: &Variable,
        binding: Binding<M>,
        value: &Value,
    ) -> Option<String> {
        match value {
            Value::Real(x) => {
                let problem = if x.is_finite() {
                    M::Settings::real_problem(binding, *x)?
                } else {
                    "is not finite".to_string()
                };
                Some(format!("{} = {} {problem}", variable.name, Figure(*x)))
            }
            // The settings' own rules (range, known names), checked without writing, so
            // that a refused value leaves every other one of the call unwritten.
            _ => M::Settings::value_problem(binding, value),
        }
    }

    /// Checks every value first and writes only if all are acceptable.
    fn set_values<'a>(
        &mut self,
        call: &str,
        kind: Kind,
        vrs: &[u32],
        value: impl Fn(usize) -> Value<'a>,
    ) -> Status {
        for (i, &vr) in vrs.iter().enumerate() {
            let (variable, binding) = match self.lookup(call, kind, vr) {
                Ok(found) => found,
                Err(s) => return s,
            };
            if let Err(s) = self.check_settable(call, variable) {
                return s;
            }
            if let Some(problem) = self.value_problem(variable, binding, &value(i)) {
                return self.error(format!("{call}: {problem}"));
            }
        }
        // Every value is acceptable: write them, looked up once more rather than kept
        // in a list, so that a master's inputs at each step allocate nothing.
        let mut status = Status::Ok;
        for (i, &vr) in vrs.iter().enumerate() {
            let (variable, binding) = match self.lookup(call, kind, vr) {
                Ok(found) => found,
                Err(s) => return s,
            };
            let v = value(i);
            if let Err(e) = self.core.settings.write(binding, &v) {
                return self.error(format!("{call}: {}: {e}", variable.name));
            }
            if let Some(warning) = M::Settings::write_warning(binding, &v) {
                self.log.warning(format!("{call}: {warning}"));
                status = Status::Warning;
            }
            match self.core.phase {
                // Before the first step a change rebuilds the initial state.
                Phase::Instantiated | Phase::InitializationMode => {
                    if M::Settings::rebuilds(binding) {
                        self.core.run.set(None)
                    }
                }
                // During the run: an input applies from the next step on; a tuned
                // parameter from now on.
                _ => {
                    if variable.causality == Causality::Parameter {
                        if let Some(run) = self.core.run.get_mut() {
                            if let Err(e) = M::tune(run, &self.core.settings) {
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

    /// In initialization mode, the outputs are those of the initial state: build it.
    fn prepare_for_outputs(&mut self, call: &str) -> Result<(), Status> {
        if self.core.phase == Phase::InitializationMode {
            if let Err(message) = self.prepare() {
                return Err(self.error(format!("{call}: {message}")));
            }
        }
        Ok(())
    }

    /// The Real outputs at the current state, the costly ones among them if `costly`,
    /// building the initial state if needed.
    fn outputs(&mut self, call: &str, costly: bool) -> Result<M::Outputs, Status> {
        self.prepare_for_outputs(call)?;
        let time = self.core.time();
        let failure = match self.core.run.outputs(costly) {
            Some(Ok(outputs)) => return Ok(outputs.clone()),
            Some(Err(e)) => format!("{call}: outputs at t = {} s: {e}", Figure(time)),
            None => format!("{call}: no simulation state exists (initialization failed)"),
        };
        Err(self.error(failure))
    }

    /// The value of a parameter or input.
    fn setting(
        &mut self,
        call: &str,
        variable: &Variable,
        binding: Binding<M>,
    ) -> Result<Value<'_>, Status> {
        match self.core.settings.read(binding) {
            Some(v) => Ok(v),
            None => Err(self.log.error(format!(
                "{call}: '{}' is not a {} variable",
                variable.name,
                variable.kind.name()
            ))),
        }
    }

    fn unsupported_status(&mut self, call: &str, kind: StatusKind) -> Status {
        self.log.discard(format!(
            "{call}: status kind {kind:?} is not provided (this FMU never returns fmi2Pending)"
        ))
    }

    fn own_state<'s>(&mut self, call: &str, state: &'s SavedState) -> Result<&'s Core<M>, Status> {
        match state.downcast_ref::<Core<M>>() {
            Some(core) => Ok(core),
            None => Err(self.error(format!(
                "{call}: the FMU state belongs to another model than {}",
                M::DESCRIPTION.model_identifier
            ))),
        }
    }
}

impl<M: FmuModel> Slave for Instance<M> {
    fn phase(&self) -> Phase {
        self.core.phase
    }

    fn take_records(&mut self) -> Vec<LogRecord> {
        std::mem::take(&mut self.log.records)
    }

    fn report_error(&mut self, message: String) -> Status {
        self.error(message)
    }

    fn force_error(&mut self) {
        self.core.phase = Phase::Error;
    }

    /// With no categories, all are switched; otherwise the named ones. Logging off still
    /// reports Warning/Discard/Error messages after fmi2Instantiate (so a failure is
    /// never silent) until categories are switched off explicitly.
    fn set_debug_logging(&mut self, on: bool, categories: &[&str]) -> Status {
        let known = self.log.categories;
        if categories.is_empty() {
            for (flag, c) in self.log.enabled.iter_mut().zip(known) {
                *flag = on || reported_without_logging(c);
            }
            return Status::Ok;
        }
        // All names are checked before any flag changes: a call naming an unknown
        // category changes nothing, so its error is never muted by the same call.
        if let Some(name) = categories.iter().find(|name| !known.contains(name)) {
            return self.error(format!(
                "{}: unknown log category '{name}' (known: {}); no category \
                 was switched",
                Function::SetDebugLogging.name(self.standard),
                known.join(", ")
            ));
        }
        for (flag, c) in self.log.enabled.iter_mut().zip(known) {
            if categories.contains(c) {
                *flag = on;
            }
        }
        Status::Ok
    }

    fn setup_experiment(
        &mut self,
        tolerance: Option<f64>,
        start_time: f64,
        stop_time: Option<f64>,
    ) -> Status {
        if let Err(s) = self.require(Call::SetupExperiment) {
            return s;
        }
        let setup = Call::SetupExperiment.name(self.standard);
        if let Some(tol) = tolerance {
            if !(tol.is_finite() && tol > 0.0) {
                return self.error(format!(
                    "{setup}: tolerance {} must be finite and > 0",
                    Figure(tol)
                ));
            }
        }
        if !start_time.is_finite() {
            return self.error(format!(
                "{setup}: start time {} is not finite",
                Figure(start_time)
            ));
        }
        if let Some(stop) = stop_time {
            if !(stop.is_finite() && stop >= start_time) {
                return self.error(format!(
                    "{setup}: stop time {} must be finite and not before the start time {}",
                    Figure(stop),
                    Figure(start_time)
                ));
            }
        }
        if let Some(tol) = tolerance {
            if let Some(note) = self.core.settings.set_tolerance(tol) {
                self.log.event(format!("{setup}: {note}"));
            }
        }
        self.core.start_time = start_time;
        self.core.stop_time = stop_time;
        self.core.last_successful_time = start_time;
        Status::Ok
    }

    fn enter_initialization_mode(&mut self) -> Status {
        if let Err(s) = self.require(Call::EnterInitializationMode) {
            return s;
        }
        self.core.phase = Phase::InitializationMode;
        Status::Ok
    }

    fn exit_initialization_mode(&mut self) -> Status {
        if let Err(s) = self.require(Call::ExitInitializationMode) {
            return s;
        }
        let exit = Call::ExitInitializationMode.name(self.standard);
        if let Err(message) = self.prepare() {
            self.core.phase = Phase::Error;
            return self.error(format!("{exit}: {message}"));
        }
        self.core.phase = Phase::StepComplete;
        let warnings = match self.core.run.get() {
            Some(run) => M::start_warnings(run, &self.core.settings),
            None => Vec::new(),
        };
        if warnings.is_empty() {
            return Status::Ok;
        }
        for w in warnings {
            self.log.warning(format!("{exit}: {w}"));
        }
        Status::Warning
    }

    fn terminate(&mut self) -> Status {
        if let Err(s) = self.require(Call::Terminate) {
            return s;
        }
        self.core.phase = Phase::Terminated;
        Status::Ok
    }

    /// Back to the state after fmi2Instantiate. Resources (the contact table) are read
    /// again at the next initialization: their files may have changed meanwhile.
    fn reset(&mut self) -> Status {
        self.core = Core::new(self.start_settings.clone());
        self.cache = M::Cache::default();
        Status::Ok
    }

    fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Status {
        self.set_values(
            Function::SetReal.name(self.standard),
            Kind::Real,
            vrs,
            |i| Value::Real(values[i]),
        )
    }

    fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> Status {
        self.set_values(
            Function::SetInteger.name(self.standard),
            Kind::Integer,
            vrs,
            |i| Value::Integer(values[i]),
        )
    }

    fn set_boolean(&mut self, vrs: &[u32], values: &[bool]) -> Status {
        self.set_values(
            Function::SetBoolean.name(self.standard),
            Kind::Boolean,
            vrs,
            |i| Value::Boolean(values[i]),
        )
    }

    fn set_string(&mut self, vrs: &[u32], values: &[&CStr]) -> Status {
        let call = Function::SetString.name(self.standard);
        // Grown, not reserved: `values` has the length the master claimed.
        let mut texts = Vec::new();
        for (&vr, value) in vrs.iter().zip(values) {
            match value.to_str() {
                Ok(text) => texts.push(text),
                Err(e) => {
                    let (variable, _) = match self.lookup(call, Kind::String, vr) {
                        Ok(found) => found,
                        Err(s) => return s,
                    };
                    let bytes = value.to_bytes();
                    let at = e.valid_up_to();
                    // An invalid sequence starts at `at`, so the byte is there.
                    let byte = bytes.get(at).copied().unwrap_or_default();
                    return self.error(format!(
                        "{call}: {} = \"{}\" is not UTF-8, as FMI's strings must be: \
                         byte {} (0x{:02x}) is not valid",
                        variable.name,
                        bytes.escape_ascii(),
                        at + 1,
                        byte
                    ));
                }
            }
        }
        self.set_values(call, Kind::String, vrs, |i| Value::String(texts[i]))
    }

    /// First derivatives of the inputs, applied over the next communication step.
    fn set_real_input_derivatives(
        &mut self,
        vrs: &[u32],
        orders: &[i32],
        values: &[f64],
    ) -> Status {
        const CALL: &str = "fmi2SetRealInputDerivatives";
        if let Err(s) = self.require(Call::SetRealInputDerivatives) {
            return s;
        }
        let mut rates = self.core.rates.clone();
        for (i, &vr) in vrs.iter().enumerate() {
            let (variable, binding) = match self.lookup(CALL, Kind::Real, vr) {
                Ok(found) => found,
                Err(s) => return s,
            };
            let Some(slot) = M::Settings::input_slot(binding) else {
                return self.error(format!("{CALL}: '{}' is not an input", variable.name));
            };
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
            rates.as_mut()[slot] = values[i];
        }
        self.core.rates = rates;
        Status::Ok
    }

    fn get_real(&mut self, vrs: &[u32], out: &mut [f64]) -> Status {
        let call = Call::GetReal.name(self.standard);
        if let Err(s) = self.require(Call::GetReal) {
            return s;
        }
        let costly = vrs.iter().any(|&vr| {
            self.bindings
                .get(Kind::Real, vr)
                .and_then(|(_, binding)| M::Settings::real_output(binding))
                .is_some_and(M::costly_output)
        });
        let mut outputs: Option<M::Outputs> = None;
        for (i, &vr) in vrs.iter().enumerate() {
            let (variable, binding) = match self.bindings.get(Kind::Real, vr) {
                Some(found) => found,
                None if self.bindings.time == Some(vr) => {
                    out[i] = self.core.time();
                    continue;
                }
                None => return self.unknown_reference(call, Kind::Real, vr),
            };
            out[i] = match M::Settings::real_output(binding) {
                Some(k) => {
                    if outputs.is_none() {
                        match self.outputs(call, costly) {
                            Ok(o) => outputs = Some(o),
                            Err(s) => return s,
                        }
                    }
                    outputs
                        .as_ref()
                        .and_then(|o| o.as_ref().get(k).copied())
                        .unwrap_or(f64::NAN)
                }
                None => match self.setting(call, variable, binding) {
                    Ok(Value::Real(x)) => x,
                    Ok(_) => {
                        return self.error(format!("{call}: value reference {vr} is not Real"))
                    }
                    Err(s) => return s,
                },
            };
        }
        Status::Ok
    }

    fn get_integer(&mut self, vrs: &[u32], out: &mut [i32]) -> Status {
        let call = Call::GetInteger.name(self.standard);
        if let Err(s) = self.require(Call::GetInteger) {
            return s;
        }
        if let Err(s) = self.prepare_for_outputs(call) {
            return s;
        }
        for (i, &vr) in vrs.iter().enumerate() {
            let (variable, binding) = match self.lookup(call, Kind::Integer, vr) {
                Ok(found) => found,
                Err(s) => return s,
            };
            let Some(count) = M::integer_output(self.core.run.get(), binding) else {
                match self.setting(call, variable, binding) {
                    Ok(Value::Integer(v)) => {
                        out[i] = v;
                        continue;
                    }
                    Ok(_) => {
                        return self.error(format!(
                            "{call}: '{}' is not an Integer variable",
                            variable.name
                        ))
                    }
                    Err(s) => return s,
                }
            };
            out[i] = match i32::try_from(count) {
                Ok(v) => v,
                Err(_) => {
                    self.log.warning(format!(
                        "{call}: '{}' = {count} exceeds the range of a 32-bit Integer; reported as {}",
                        variable.name,
                        i32::MAX
                    ));
                    i32::MAX
                }
            };
        }
        Status::Ok
    }

    fn get_boolean(&mut self, vrs: &[u32], out: &mut [bool]) -> Status {
        let call = Call::GetBoolean.name(self.standard);
        if let Err(s) = self.require(Call::GetBoolean) {
            return s;
        }
        for (i, &vr) in vrs.iter().enumerate() {
            let (variable, binding) = match self.lookup(call, Kind::Boolean, vr) {
                Ok(found) => found,
                Err(s) => return s,
            };
            match self.setting(call, variable, binding) {
                Ok(Value::Boolean(b)) => out[i] = b,
                Ok(_) => return self.error(format!("{call}: value reference {vr} is not Boolean")),
                Err(s) => return s,
            }
        }
        Status::Ok
    }

    fn get_string(&mut self, vrs: &[u32]) -> Result<Vec<String>, Status> {
        let call = Call::GetString.name(self.standard);
        self.require(Call::GetString)?;
        // Grown, not reserved: `vrs` has the length the master claimed.
        let mut out = Vec::new();
        for &vr in vrs {
            let (variable, binding) = self.lookup(call, Kind::String, vr)?;
            match self.setting(call, variable, binding)? {
                Value::String(s) => out.push(s.to_string()),
                _ => return Err(self.error(format!("{call}: value reference {vr} is not String"))),
            }
        }
        Ok(out)
    }

    /// fmi2DoStep from `t` (must be the current time) over `h`.
    fn do_step(&mut self, t: f64, h: f64) -> Status {
        let call = Call::DoStep.name(self.standard);
        if let Err(s) = self.require(Call::DoStep) {
            return s;
        }
        self.log.trace(|| {
            format!(
                "{call}(currentCommunicationPoint = {}, communicationStepSize = {})",
                Figure(t),
                Figure(h)
            )
        });
        if !(h.is_finite() && h > 0.0) {
            return self.error(format!(
                "{call}: communication step size {} must be finite and > 0",
                Figure(h)
            ));
        }
        let now = self.core.time();
        if !(t.is_finite() && (t - now).abs() <= 1e-9 * now.abs().max(1.0)) {
            return self.error(format!(
                "{call}: currentCommunicationPoint {} is not the FMU's current time {}",
                Figure(t),
                Figure(now)
            ));
        }
        let target = t + h;
        if let Some(stop) = self.core.stop_time {
            if target > stop + 1e-9 * stop.abs().max(1.0) {
                return self.error(format!(
                    "{call}: the step to t = {} s passes the stop time {} s set by {}",
                    Figure(target),
                    Figure(stop),
                    Call::SetupExperiment.name(self.standard)
                ));
            }
        }
        let rates = std::mem::take(&mut self.core.rates);
        let Some(run) = self.core.run.get_mut() else {
            return self.error(format!("{call}: no simulation state exists"));
        };
        let outcome = M::step(run, &self.core.settings, &rates, now, target);
        let reached = M::time(run);
        self.core.last_successful_time = reached;
        match outcome {
            StepOutcome::Ok => Status::Ok,
            StepOutcome::Warning(message) => {
                self.log.warning(format!("{call}: {message}"));
                Status::Warning
            }
            StepOutcome::Error(message) => {
                self.core.phase = Phase::Error;
                self.error(format!(
                    "{call}: from t = {} s to {} s: {message}",
                    Figure(t),
                    Figure(target)
                ))
            }
            // The state at the last accepted time is sane: the master learns it through
            // fmi2GetRealStatus(fmi2LastSuccessfulTime).
            StepOutcome::Discard { why, ends_the_run } => {
                self.core.phase = Phase::StepFailed;
                self.core.terminated = ends_the_run;
                let what = if ends_the_run {
                    "The simulation ends here"
                } else {
                    "The step was not completed"
                };
                self.log.discard(format!(
                    "{call}: from t = {} s to {} s: {why}. {what}; the last accepted state is at t = {} s",
                    Figure(t),
                    Figure(target),
                    Figure(reached)
                ));
                if ends_the_run {
                    self.log
                        .event(format!("terminated at t = {} s: {why}", Figure(reached)));
                }
                Status::Discard
            }
        }
    }

    fn real_status(&mut self, kind: StatusKind) -> Result<f64, Status> {
        self.require(Call::GetRealStatus)?;
        match kind {
            StatusKind::LastSuccessfulTime => Ok(self.core.last_successful_time),
            other => Err(self.unsupported_status(Call::GetRealStatus.name(self.standard), other)),
        }
    }

    fn step_report(&self) -> (bool, f64) {
        (self.core.terminated, self.core.last_successful_time)
    }

    fn boolean_status(&mut self, kind: StatusKind) -> Result<bool, Status> {
        self.require(Call::GetBooleanStatus)?;
        match kind {
            StatusKind::Terminated => Ok(self.core.terminated),
            other => {
                Err(self.unsupported_status(Call::GetBooleanStatus.name(self.standard), other))
            }
        }
    }

    fn other_status(&mut self, call: Call, kind: StatusKind) -> Status {
        if let Err(s) = self.require(call) {
            return s;
        }
        self.unsupported_status(call.name(self.standard), kind)
    }

    fn not_provided(&mut self, call: &str, why: &str) -> Status {
        self.error(format!("{call}: {why}"))
    }

    fn get_state(&mut self) -> SavedState {
        Box::new(self.core.clone())
    }

    fn set_state(&mut self, state: &SavedState) -> Status {
        match self.own_state(Function::SetFmuState.name(self.standard), state) {
            Ok(core) => {
                self.core = core.clone();
                Status::Ok
            }
            Err(s) => s,
        }
    }

    fn serialize(&mut self, state: &SavedState) -> Result<Vec<u8>, Status> {
        let core = self.own_state(Function::SerializeFmuState.name(self.standard), state)?;
        Ok(fmu_state::serialize(core))
    }

    fn deserialize(&mut self, bytes: &[u8]) -> Result<SavedState, Status> {
        let call = Function::DeserializeFmuState.name(self.standard);
        let (mut core, saved) = match fmu_state::deserialize::<M>(bytes) {
            Ok(d) => d,
            Err(e) => return Err(self.error(format!("{call}: {e}"))),
        };
        if let Some(saved) = saved {
            let services = Services {
                resources: &self.resources,
                cache: &mut self.cache,
                log: &mut self.log,
            };
            match M::State::restore(services, &core.settings, saved) {
                Ok(run) => core.run.set(Some(run)),
                Err(e) => return Err(self.error(format!("{call}: {e}"))),
            }
        }
        Ok(Box::new(core))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every FMU declares the categories the instance logs under, so that no message
    /// is dropped for want of its category.
    #[test]
    fn every_description_declares_the_log_categories() {
        for description in ALL {
            for c in CATEGORIES {
                assert!(
                    description.log_categories.contains(&c),
                    "{} does not declare {c}",
                    description.model_identifier
                );
            }
        }
    }

    #[test]
    fn an_unknown_guid_names_the_known_ones() {
        let err = instantiate(Standard::Fmi2, "{0}", ResourceLocation::Missing, false)
            .err()
            .unwrap_or_default();
        assert!(
            err.contains("CooperriderBogie") && err.contains("CarBody"),
            "{err}"
        );
        let err = instantiate(Standard::Fmi3, "{0}", ResourceLocation::Missing, false)
            .err()
            .unwrap_or_default();
        assert!(
            err.starts_with("fmi3InstantiateCoSimulation: instantiationToken {0}"),
            "{err}"
        );
    }

    /// The messages name the functions of the standard the instance is driven by, and
    /// the independent variable reads the run's time in both.
    #[test]
    fn messages_name_the_functions_of_the_instances_standard() {
        use super::super::bogie_fmu::BogieFmu;
        use super::super::description::BOGIE;
        let v = BOGIE.by_name("V").map(|v| v.value_reference).unwrap_or(0);
        let time = BOGIE
            .by_name("time")
            .map(|v| v.value_reference)
            .unwrap_or(0);
        for (standard, set, step, get) in [
            (Standard::Fmi2, "fmi2SetReal", "fmi2DoStep", "fmi2GetReal"),
            (
                Standard::Fmi3,
                "fmi3SetFloat64",
                "fmi3DoStep",
                "fmi3GetFloat64",
            ),
        ] {
            let mut instance = Instance::<BogieFmu>::with_standard(
                standard,
                BOGIE.guid,
                ResourceLocation::Missing,
                false,
            )
            .unwrap_or_else(|e| panic!("{e}"));
            assert_eq!(instance.set_real(&[v], &[-1.0]), Status::Error);
            assert_eq!(instance.do_step(0.0, 0.01), Status::Error);
            assert_eq!(instance.get_real(&[time], &mut [0.0]), Status::Error);
            assert_eq!(instance.set_real(&[time], &[1.0]), Status::Error);
            let messages: Vec<String> = instance
                .take_records()
                .into_iter()
                .map(|r| r.message)
                .collect();
            assert!(
                messages[0].starts_with(&format!("{set}: V = -1")),
                "{messages:?}"
            );
            assert!(
                messages[1].starts_with(&format!("{step} is not allowed")),
                "{messages:?}"
            );
            assert!(
                messages[2].starts_with(&format!("{get} is not allowed")),
                "{messages:?}"
            );
            assert!(
                messages[3]
                    .starts_with(&format!("{set}: value reference {time} is the independent")),
                "{messages:?}"
            );
        }
    }
}
