//! What a model supplies to become an FMU. The FMI layer's state machine, variable access,
//! logging, step checks and FMU states ([`super::instance::Instance`]) are the same for
//! every FMU of this crate; each model implements [`FmuModel`]: what its variables mean,
//! its settings, how it is built, stepped and saved.

use std::fmt::Debug;
use std::path::PathBuf;

use super::description::{ModelDescription, Start, Variable};
use super::fmu_state::{Reader, Writer};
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

/// One FMU's model. The associated types are plain data; the FMI layer clones `Settings`
/// and `Run` into FMU states.
pub trait FmuModel: 'static {
    const DESCRIPTION: &'static ModelDescription;
    /// The first bytes of a serialized state and the payload's format version, bumped
    /// whenever the layout changes.
    const STATE_MAGIC: &'static [u8; 8];
    const STATE_FORMAT: u32;

    /// The engine quantity a variable stands for.
    type Binding: Copy + PartialEq + Debug;
    /// Everything the parameters and inputs set.
    type Settings: Clone + PartialEq + Debug;
    /// The running model, built at fmi2ExitInitializationMode.
    type Run: Clone;
    /// The first derivatives of the inputs for the next communication step, one slot per
    /// input ([`FmuModel::input_slot`]).
    type Rates: Clone + Debug + Default + PartialEq + AsRef<[f64]> + AsMut<[f64]>;
    /// Every Real output at the current time, indexed by [`FmuModel::real_output`].
    type Outputs: Clone + AsRef<[f64]>;
    /// What a serialized `Run` decodes to before [`FmuModel::restore`] rebuilds it.
    type Saved;
    /// Instance data outside the FMU state (e.g. a loaded contact table).
    type Cache: Default;

    /// The binding of `variable`, or why the engine cannot serve it as declared.
    fn bind(variable: &Variable) -> Result<Self::Binding, String>;
    /// The settings before any start value is applied.
    fn blank_settings() -> Self::Settings;
    /// Writes a value; a value of the wrong type or out of range is refused with the
    /// reason.
    fn write(
        settings: &mut Self::Settings,
        binding: Self::Binding,
        value: &Value,
    ) -> Result<(), String>;
    /// The value of a parameter or input (`None` for outputs).
    fn read(settings: &Self::Settings, binding: Self::Binding) -> Option<Value<'_>>;
    /// Why a finite Real is not acceptable for `binding`, if it is not.
    fn real_problem(binding: Self::Binding, value: f64) -> Option<String>;
    /// A warning to give when `value` is written (e.g. a speed below the model's range).
    fn write_warning(binding: Self::Binding, value: &Value) -> Option<String>;
    /// The index of a Real output in [`FmuModel::Outputs`].
    fn real_output(binding: Self::Binding) -> Option<usize>;
    /// An Integer output's value (a counter of the run), `None` if not an output.
    fn integer_output(run: Option<&Self::Run>, binding: Self::Binding) -> Option<u64>;
    /// The slot in [`FmuModel::Rates`] of an input that takes a derivative.
    fn input_slot(binding: Self::Binding) -> Option<usize>;
    /// Whether a change before the first step invalidates the initial state.
    fn rebuilds(binding: Self::Binding) -> bool;
    /// fmi2SetupExperiment's tolerance. Returns a note for the log when the model does
    /// not use it.
    fn set_tolerance(settings: &mut Self::Settings, tolerance: f64) -> Option<String>;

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
    /// Advances from `now` to `target` with the inputs' derivatives `rates`.
    fn step(
        run: &mut Self::Run,
        settings: &Self::Settings,
        rates: &Self::Rates,
        now: f64,
        target: f64,
    ) -> StepOutcome;

    fn write_settings(w: &mut Writer, settings: &Self::Settings);
    fn read_settings(r: &mut Reader) -> Result<Self::Settings, String>;
    fn save(w: &mut Writer, run: &Self::Run);
    fn read_saved(r: &mut Reader) -> Result<Self::Saved, String>;
    /// Rebuilds a run from its decoded parts and the state's settings.
    fn restore(
        services: Services<Self::Cache>,
        settings: &Self::Settings,
        saved: Self::Saved,
    ) -> Result<Self::Run, String>;
}

/// The settings as the model description's start values define them.
pub fn start_settings<M: FmuModel>() -> Result<M::Settings, String> {
    let mut settings = M::blank_settings();
    for v in M::DESCRIPTION.variables {
        let binding = M::bind(v)?;
        let value = match v.start {
            Start::Real(x) => Value::Real(x),
            Start::Boolean(b) => Value::Boolean(b),
            Start::String(t) => Value::String(t),
            Start::Integer(i) => Value::Integer(i),
            Start::None => continue,
        };
        M::write(&mut settings, binding, &value)
            .map_err(|e| format!("start value of '{}': {e}", v.name))?;
    }
    Ok(settings)
}
