//! The FMI 2.0 Co-Simulation calling sequence as one table: the phases of an instance,
//! the functions whose use depends on the phase and where each is allowed (FMI 2.0,
//! section 4.2.4, the state machine of a co-simulation slave; as the Reference FMUs'
//! `MASK_fmi2…` constants), and which variables may be set in which phase (section
//! 4.2.4's table of `fmi2Set{Real,…}`). [`super::instance::Instance`] checks a call
//! against [`Call::allowed`] before it does anything else.
//!
//! Not in the table, because the standard allows them in every phase: fmi2FreeInstance,
//! fmi2Reset, fmi2SetDebugLogging, fmi2Get/Set/FreeFMUstate and the serialization calls.
//! fmi2CancelStep is refused as not provided (this FMU never returns fmi2Pending), and
//! fmi2GetRealOutputDerivatives and fmi2GetDirectionalDerivative as not supported.

use super::description::{Causality, Variability};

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

impl Phase {
    /// The phase's name in the messages of `standard`: FMI 3.0 calls FMI 2.0's
    /// stepComplete Step Mode.
    pub const fn name(self, standard: Standard) -> &'static str {
        match (self, standard) {
            (Self::Instantiated, _) => "Instantiated",
            (Self::InitializationMode, _) => "InitializationMode",
            (Self::StepComplete, Standard::Fmi2) => "StepComplete",
            (Self::StepComplete, Standard::Fmi3) => "StepMode",
            (Self::StepFailed, Standard::Fmi2) => "StepFailed",
            (Self::StepFailed, Standard::Fmi3) => "StepMode after a discarded step",
            (Self::Terminated, _) => "Terminated",
            (Self::Error, _) => "Error",
        }
    }
}

/// The functions allowed in some phases only.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Call {
    SetupExperiment,
    EnterInitializationMode,
    ExitInitializationMode,
    Terminate,
    SetRealInputDerivatives,
    DoStep,
    GetReal,
    GetInteger,
    GetBoolean,
    GetString,
    GetStatus,
    GetRealStatus,
    GetIntegerStatus,
    GetBooleanStatus,
    GetStringStatus,
}

use Phase::{Error, InitializationMode, Instantiated, StepComplete, StepFailed, Terminated};

/// The version of the standard an instance is driven through. The state machine is the
/// same for both (FMI 3.0's Step Mode is FMI 2.0's stepComplete); the functions' names in
/// the messages differ.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Standard {
    Fmi2,
    Fmi3,
}

/// The functions that messages name and that [`Call`] does not list, because every phase
/// allows them.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Function {
    Instantiate,
    SetDebugLogging,
    SetReal,
    SetInteger,
    SetBoolean,
    SetString,
    SetFmuState,
    SerializeFmuState,
    DeserializeFmuState,
}

impl Function {
    /// The function's name in the C API of `standard`.
    pub const fn name(self, standard: Standard) -> &'static str {
        let fmi3 = matches!(standard, Standard::Fmi3);
        match self {
            Self::Instantiate if fmi3 => "fmi3InstantiateCoSimulation",
            Self::Instantiate => "fmi2Instantiate",
            Self::SetDebugLogging if fmi3 => "fmi3SetDebugLogging",
            Self::SetDebugLogging => "fmi2SetDebugLogging",
            Self::SetReal if fmi3 => "fmi3SetFloat64",
            Self::SetReal => "fmi2SetReal",
            Self::SetInteger if fmi3 => "fmi3SetInt32",
            Self::SetInteger => "fmi2SetInteger",
            Self::SetBoolean if fmi3 => "fmi3SetBoolean",
            Self::SetBoolean => "fmi2SetBoolean",
            Self::SetString if fmi3 => "fmi3SetString",
            Self::SetString => "fmi2SetString",
            Self::SetFmuState if fmi3 => "fmi3SetFMUState",
            Self::SetFmuState => "fmi2SetFMUstate",
            Self::SerializeFmuState if fmi3 => "fmi3SerializeFMUState",
            Self::SerializeFmuState => "fmi2SerializeFMUstate",
            Self::DeserializeFmuState if fmi3 => "fmi3DeserializeFMUState",
            Self::DeserializeFmuState => "fmi2DeSerializeFMUstate",
        }
    }
}

impl Call {
    /// The function's name in the C API of `standard`, as messages give it. FMI 3.0 has
    /// no setup call (fmi3EnterInitializationMode takes its arguments), no input
    /// derivatives and no status queries (fmi3DoStep returns what they told): those keep
    /// their FMI 2.0 names, and the FMI 3.0 layer never makes them.
    pub const fn name(self, standard: Standard) -> &'static str {
        if let Standard::Fmi3 = standard {
            match self {
                Self::SetupExperiment | Self::EnterInitializationMode => {
                    return "fmi3EnterInitializationMode"
                }
                Self::ExitInitializationMode => return "fmi3ExitInitializationMode",
                Self::Terminate => return "fmi3Terminate",
                Self::DoStep => return "fmi3DoStep",
                Self::GetReal => return "fmi3GetFloat64",
                Self::GetInteger => return "fmi3GetInt32",
                Self::GetBoolean => return "fmi3GetBoolean",
                Self::GetString => return "fmi3GetString",
                _ => {}
            }
        }
        match self {
            Self::SetupExperiment => "fmi2SetupExperiment",
            Self::EnterInitializationMode => "fmi2EnterInitializationMode",
            Self::ExitInitializationMode => "fmi2ExitInitializationMode",
            Self::Terminate => "fmi2Terminate",
            Self::SetRealInputDerivatives => "fmi2SetRealInputDerivatives",
            Self::DoStep => "fmi2DoStep",
            Self::GetReal => "fmi2GetReal",
            Self::GetInteger => "fmi2GetInteger",
            Self::GetBoolean => "fmi2GetBoolean",
            Self::GetString => "fmi2GetString",
            Self::GetStatus => "fmi2GetStatus",
            Self::GetRealStatus => "fmi2GetRealStatus",
            Self::GetIntegerStatus => "fmi2GetIntegerStatus",
            Self::GetBooleanStatus => "fmi2GetBooleanStatus",
            Self::GetStringStatus => "fmi2GetStringStatus",
        }
    }

    /// The phases the call is allowed in; in any other it is fmi2Error, and the phase
    /// does not change.
    pub const fn allowed(self) -> &'static [Phase] {
        match self {
            Self::SetupExperiment | Self::EnterInitializationMode => &[Instantiated],
            Self::ExitInitializationMode => &[InitializationMode],
            Self::Terminate => &[StepComplete, StepFailed],
            Self::SetRealInputDerivatives => &[Instantiated, InitializationMode, StepComplete],
            Self::DoStep => &[StepComplete],
            // The values at the failure stay readable, for the master to see why.
            Self::GetReal | Self::GetInteger | Self::GetBoolean | Self::GetString => &[
                InitializationMode,
                StepComplete,
                StepFailed,
                Terminated,
                Error,
            ],
            Self::GetStatus
            | Self::GetRealStatus
            | Self::GetIntegerStatus
            | Self::GetBooleanStatus
            | Self::GetStringStatus => &[StepComplete, StepFailed, Terminated],
        }
    }
}

/// Whether a variable of this causality and variability may be set in `phase`: inputs
/// until the run ends, parameters before the run and tunable ones during it, outputs
/// never (`None`: the variable is not settable at all).
pub fn settable(causality: Causality, variability: Variability, phase: Phase) -> Option<bool> {
    match causality {
        Causality::Input => Some(matches!(
            phase,
            Instantiated | InitializationMode | StepComplete
        )),
        Causality::Parameter => Some(match phase {
            Instantiated | InitializationMode => true,
            StepComplete => variability == Variability::Tunable,
            _ => false,
        }),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const EVERY_PHASE: [Phase; 6] = [
        Instantiated,
        InitializationMode,
        StepComplete,
        StepFailed,
        Terminated,
        Error,
    ];

    /// The standard's state machine, transition by transition: a call that moves the
    /// instance on is allowed only where the arrow starts.
    #[test]
    fn the_transitions_start_where_the_standard_draws_them() {
        assert_eq!(Call::SetupExperiment.allowed(), &[Instantiated]);
        assert_eq!(Call::EnterInitializationMode.allowed(), &[Instantiated]);
        assert_eq!(
            Call::ExitInitializationMode.allowed(),
            &[InitializationMode]
        );
        assert_eq!(Call::DoStep.allowed(), &[StepComplete]);
        assert_eq!(Call::Terminate.allowed(), &[StepComplete, StepFailed]);
        for phase in EVERY_PHASE {
            let outputs = Call::GetReal.allowed().contains(&phase);
            assert_eq!(outputs, phase != Instantiated, "{phase:?}");
            assert_eq!(Call::GetString.allowed(), Call::GetReal.allowed());
        }
    }

    #[test]
    fn outputs_are_never_settable_and_fixed_parameters_not_during_the_run() {
        for phase in EVERY_PHASE {
            assert_eq!(
                settable(Causality::Output, Variability::Continuous, phase),
                None
            );
        }
        assert_eq!(
            settable(Causality::Parameter, Variability::Fixed, StepComplete),
            Some(false)
        );
        assert_eq!(
            settable(Causality::Parameter, Variability::Tunable, StepComplete),
            Some(true)
        );
        assert_eq!(
            settable(Causality::Input, Variability::Continuous, Terminated),
            Some(false)
        );
    }
}
