//! What a model supplies to become an FMU. The FMI layer's state machine, variable access,
//! logging, step checks and FMU states ([`super::instance::Instance`]) are the same for
//! every FMU of this crate; each model supplies three parts, one job each: its settings
//! ([`FmuSettings`]: what its variables mean and what they set), its run ([`FmuModel`]:
//! built, stepped, tuned, read) and its part of an FMU state ([`FmuStatePayload`]).

use std::fmt::Debug;
use std::path::PathBuf;

use super::description::{ModelDescription, Start, Variable};
use super::fmu_state::{Reader, StateError, Writer};
use super::instance::Log;

/// A value to write into the settings.
#[derive(Debug, Clone, PartialEq)]
pub enum Value<'a> {
    Real(f64),
    Integer(i32),
    Boolean(bool),
    String(&'a str),
}

/// How one communication step ended.
#[derive(Debug, Clone, PartialEq)]
pub enum StepOutcome {
    Ok,
    /// Completed, with a warning for the master.
    Warning(String),
    /// Not completed (fmi2Discard); the run keeps its last accepted state. When
    /// `ends_the_run`, fmi2Terminated becomes true.
    Discard {
        why: String,
        ends_the_run: bool,
    },
    /// The instance is unusable until reset.
    Error(String),
}

/// What a model may use of its instance while it is built or restored: the FMU's
/// `resources/` folder, its own caches and the log.
pub struct Services<'a, C> {
    /// The FMU's `resources/` folder, or why it is not known.
    pub resources: &'a Result<PathBuf, String>,
    /// Kept across FMU states and dropped by fmi2Reset.
    pub cache: &'a mut C,
    pub log: &'a mut Log,
}

/// What one FMU's variables mean to the model and what its parameters and inputs set:
/// implemented by the model's settings type, which the FMI layer clones into FMU states.
pub trait FmuSettings: Clone + PartialEq + Debug + 'static {
    /// The engine quantity a variable stands for.
    type Binding: Copy + PartialEq + Debug;

    /// The binding of `variable`, or why the engine cannot serve it as declared.
    fn bind(variable: &Variable) -> Result<Self::Binding, String>;
    /// The settings before any start value is applied.
    fn blank() -> Self;
    /// Why a finite Real is not acceptable for `binding`, if it is not: a phrase such as
    /// "must be > 0", which the FMI layer puts after the variable's name and value.
    fn real_problem(binding: Self::Binding, value: f64) -> Option<String>;
    /// Why an Integer, Boolean or String value is not acceptable for `binding`, if it is
    /// not: the whole message. Checked without writing, so that a call whose values are
    /// not all acceptable writes none.
    fn value_problem(binding: Self::Binding, value: &Value) -> Option<String>;
    /// Writes a value that the checks above accept; one of another type is refused.
    fn write(&mut self, binding: Self::Binding, value: &Value) -> Result<(), String>;
    /// The value of a parameter or input (`None` for outputs).
    fn read(&self, binding: Self::Binding) -> Option<Value<'_>>;
    /// A warning to give when `value` is written (e.g. a speed below the model's range).
    fn write_warning(_binding: Self::Binding, _value: &Value) -> Option<String> {
        None
    }
    /// The index of a Real output in the run's outputs ([`FmuModel::Outputs`]).
    fn real_output(binding: Self::Binding) -> Option<usize>;
    /// The slot in [`FmuModel::Rates`] of an input that takes a derivative.
    fn input_slot(binding: Self::Binding) -> Option<usize>;
    /// Whether a change before the first step invalidates the initial state.
    fn rebuilds(binding: Self::Binding) -> bool;
    /// fmi2SetupExperiment's tolerance. Returns a note for the log when the model does
    /// not use it.
    fn set_tolerance(&mut self, tolerance: f64) -> Option<String>;
}

/// How one FMU's settings and run are written into a serialized FMU state and read back
/// (the FMI layer adds the header, the phase, the time and the checksum:
/// [`super::fmu_state`]).
pub trait FmuStatePayload {
    /// The first bytes of a serialized state, and the payload's format version, bumped
    /// whenever the layout changes.
    const MAGIC: &'static [u8; 8];
    const FORMAT: u32;
    type Settings;
    type Run;
    type Cache;
    /// What a serialized run decodes to before [`FmuStatePayload::restore`] rebuilds it.
    type Saved;

    fn write_settings(w: &mut Writer, settings: &Self::Settings);
    fn read_settings(r: &mut Reader) -> Result<Self::Settings, StateError>;
    fn save(w: &mut Writer, run: &Self::Run);
    fn read_saved(r: &mut Reader) -> Result<Self::Saved, StateError>;
    /// Rebuilds a run from its decoded parts and the state's settings.
    fn restore(
        services: Services<Self::Cache>,
        settings: &Self::Settings,
        saved: Self::Saved,
    ) -> Result<Self::Run, String>;
}

/// One FMU's model: its interface ([`FmuModel::DESCRIPTION`]), its settings
/// ([`FmuSettings`]), its run — built, stepped, tuned and read here — and how both are
/// saved ([`FmuModel::State`]). The associated types are plain data; the FMI layer
/// clones `Settings` and `Run` into FMU states.
pub trait FmuModel: 'static {
    const DESCRIPTION: &'static ModelDescription;

    /// Everything the parameters and inputs set.
    type Settings: FmuSettings;
    /// The running model, built at fmi2ExitInitializationMode.
    type Run: Clone;
    /// The first derivatives of the inputs for the next communication step, one slot per
    /// input ([`FmuSettings::input_slot`]).
    type Rates: Clone + Debug + Default + PartialEq + AsRef<[f64]> + AsMut<[f64]>;
    /// Every Real output at the current time, indexed by [`FmuSettings::real_output`].
    type Outputs: Clone + AsRef<[f64]>;
    /// Instance data outside the FMU state (e.g. a loaded contact table).
    type Cache: Default;
    /// How the settings and the run go into a serialized FMU state.
    type State: FmuStatePayload<Settings = Self::Settings, Run = Self::Run, Cache = Self::Cache>;

    /// Builds the run at `start_time` from the settings.
    fn build(
        services: Services<Self::Cache>,
        settings: &Self::Settings,
        start_time: f64,
    ) -> Result<Self::Run, String>;
    /// Warnings about the initial state.
    fn start_warnings(run: &Self::Run, settings: &Self::Settings) -> Vec<String>;
    /// A tunable parameter changed during the run.
    fn tune(run: &mut Self::Run, settings: &Self::Settings) -> Result<(), String>;
    fn time(run: &Self::Run) -> f64;
    /// The Real outputs at the run's time; the costly ones ([`FmuModel::costly_output`])
    /// only when `costly`, else 0.
    fn outputs(run: &Self::Run, costly: bool) -> Result<Self::Outputs, String>;
    /// Whether Real output `k` costs more than the others to compute (the bogie's wheel
    /// contacts): a call that reads none of them does not compute them.
    fn costly_output(_k: usize) -> bool {
        false
    }
    /// An Integer output's value (a counter of the run), `None` if not an output.
    fn integer_output(run: Option<&Self::Run>, binding: Binding<Self>) -> Option<u64>;
    /// Advances from `now` to `target` with the inputs' derivatives `rates`.
    fn step(
        run: &mut Self::Run,
        settings: &Self::Settings,
        rates: &Self::Rates,
        now: f64,
        target: f64,
    ) -> StepOutcome;
}

/// The binding type of a model's variables.
pub type Binding<M> = <<M as FmuModel>::Settings as FmuSettings>::Binding;

/// The settings as the model description's start values define them.
pub fn start_settings<M: FmuModel>() -> Result<M::Settings, String> {
    let mut settings = M::Settings::blank();
    for v in M::DESCRIPTION.model_variables() {
        let binding = M::Settings::bind(v)?;
        let value = match v.start {
            Start::Real(x) => Value::Real(x),
            Start::Boolean(b) => Value::Boolean(b),
            Start::String(t) => Value::String(t),
            Start::Integer(i) => Value::Integer(i),
            Start::None => continue,
        };
        settings
            .write(binding, &value)
            .map_err(|e| format!("start value of '{}': {e}", v.name))?;
    }
    Ok(settings)
}
