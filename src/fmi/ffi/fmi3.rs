//! The FMI 3.0 Co-Simulation C ABI (`fmi3Functions.h`, unprefixed): the common functions
//! and those of Co-Simulation, over the same instances as FMI 2.0's
//! ([`crate::fmi::instance`]), with the same checks: the instance pointer against the
//! live instances, one call at a time, the default floating-point environment, NULL and
//! impossible arrays refused, no unwinding into the host. What FMI 3.0 changes:
//! - fmi3EnterInitializationMode takes fmi2SetupExperiment's arguments;
//! - resourcePath is a path, not a URI;
//! - the getters and setters take nValues (equal to nvr: every variable is a scalar),
//!   and the types the FMUs do not have (Float32, the other integers, Binary, Clock)
//!   know no value reference;
//! - fmi3DoStep reports terminateSimulation and lastSuccessfulTime itself, and, where the
//!   master allowed an early return, ends a step at the last accepted state when a wheel
//!   leaves the table, with fmi3OK, instead of discarding it;
//! - Booleans are one byte, any value but 0 true.
//!
//! Model Exchange and Scheduled Execution are not provided: their instantiation returns
//! NULL and says why, and their functions (exported, since importers load them all) are
//! refused.

use std::ffi::{c_char, c_int, c_void};

use super::common::{self, register, utf8, FmiStatus};
use super::registry::{with_handle, Callback, Fmi3LogMessageCallback};
use crate::fmi::instance::{instantiate, ResourceLocation, Slave, Standard, Status};

pub type Fmi3Instance = *mut c_void;
pub type Fmi3FmuState = *mut c_void;
pub type Fmi3ValueReference = u32;
/// `fmi3Boolean` is C's `bool`: read as a byte, so that a master's stray value is not
/// undefined behaviour here.
pub type Fmi3Boolean = u8;

const DISCARD: FmiStatus = Status::Discard as FmiStatus;

#[no_mangle]
pub extern "C" fn fmi3GetVersion() -> *const c_char {
    c"3.0".as_ptr()
}

/// # Safety
/// FMI 3.0 contract.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetDebugLogging(
    instance: Fmi3Instance,
    logging_on: Fmi3Boolean,
    n_categories: usize,
    categories: *const *const c_char,
) -> FmiStatus {
    const CALL: &str = "fmi3SetDebugLogging";
    unsafe { common::set_debug_logging(instance, CALL, logging_on != 0, n_categories, categories) }
}

// ---------------------------------------------------------------------------------
// Creation and destruction
// ---------------------------------------------------------------------------------

/// Tells the master, through its logger, that an interface type is not provided.
///
/// # Safety
/// `logger` and `environment` are the master's; `name` NULL or a C string.
unsafe fn refuse_interface(
    call: &str,
    name: *const c_char,
    environment: *mut c_void,
    logger: Fmi3LogMessageCallback,
    what: &str,
) -> Fmi3Instance {
    let message = format!("{call}: {what} is not provided; this FMU implements Co-Simulation");
    // SAFETY: as the function's contract says.
    unsafe {
        register(
            call,
            Callback::Fmi3(logger),
            environment,
            name,
            false,
            || Err(message),
        )
    }
}

/// # Safety
/// FMI 3.0 contract. Returns NULL: this FMU implements Co-Simulation only.
#[no_mangle]
pub unsafe extern "C" fn fmi3InstantiateModelExchange(
    instance_name: *const c_char,
    _instantiation_token: *const c_char,
    _resource_path: *const c_char,
    _visible: Fmi3Boolean,
    _logging_on: Fmi3Boolean,
    instance_environment: *mut c_void,
    log_message: Fmi3LogMessageCallback,
) -> Fmi3Instance {
    const CALL: &str = "fmi3InstantiateModelExchange";
    unsafe {
        refuse_interface(
            CALL,
            instance_name,
            instance_environment,
            log_message,
            "Model Exchange",
        )
    }
}

/// # Safety
/// FMI 3.0 contract; NULL pointers are tolerated (NULL is returned where they matter).
#[no_mangle]
pub unsafe extern "C" fn fmi3InstantiateCoSimulation(
    instance_name: *const c_char,
    instantiation_token: *const c_char,
    resource_path: *const c_char,
    _visible: Fmi3Boolean,
    logging_on: Fmi3Boolean,
    _event_mode_used: Fmi3Boolean,
    early_return_allowed: Fmi3Boolean,
    _required_intermediate_variables: *const Fmi3ValueReference,
    _n_required_intermediate_variables: usize,
    instance_environment: *mut c_void,
    log_message: Fmi3LogMessageCallback,
    _intermediate_update: *const c_void,
) -> Fmi3Instance {
    const CALL: &str = "fmi3InstantiateCoSimulation";
    let logger = Callback::Fmi3(log_message);
    let early = early_return_allowed != 0;
    // SAFETY: the master's arguments, as the FMI 3.0 standard has them.
    unsafe {
        register(
            CALL,
            logger,
            instance_environment,
            instance_name,
            early,
            || {
                let token = utf8(instantiation_token, CALL, "instantiationToken")?
                    .ok_or_else(|| format!("{CALL}: instantiationToken is NULL"))?;
                let resources = utf8(resource_path, CALL, "resourcePath")?
                    .map_or(ResourceLocation::Missing, ResourceLocation::Path);
                instantiate(Standard::Fmi3, token, resources, logging_on != 0)
            },
        )
    }
}

/// # Safety
/// FMI 3.0 contract. Returns NULL: this FMU implements Co-Simulation only.
#[no_mangle]
pub unsafe extern "C" fn fmi3InstantiateScheduledExecution(
    instance_name: *const c_char,
    _instantiation_token: *const c_char,
    _resource_path: *const c_char,
    _visible: Fmi3Boolean,
    _logging_on: Fmi3Boolean,
    instance_environment: *mut c_void,
    log_message: Fmi3LogMessageCallback,
    _clock_update: *const c_void,
    _lock_preemption: *const c_void,
    _unlock_preemption: *const c_void,
) -> Fmi3Instance {
    const CALL: &str = "fmi3InstantiateScheduledExecution";
    unsafe {
        refuse_interface(
            CALL,
            instance_name,
            instance_environment,
            log_message,
            "Scheduled Execution",
        )
    }
}

/// # Safety
/// `instance` from fmi3InstantiateCoSimulation (or NULL); not used afterwards.
#[no_mangle]
pub unsafe extern "C" fn fmi3FreeInstance(instance: Fmi3Instance) {
    unsafe { common::free_instance(instance, "fmi3FreeInstance") }
}

// ---------------------------------------------------------------------------------
// Initialization, termination, reset
// ---------------------------------------------------------------------------------

/// # Safety
/// FMI 3.0 contract.
#[no_mangle]
pub unsafe extern "C" fn fmi3EnterInitializationMode(
    instance: Fmi3Instance,
    tolerance_defined: Fmi3Boolean,
    tolerance: f64,
    start_time: f64,
    stop_time_defined: Fmi3Boolean,
    stop_time: f64,
) -> FmiStatus {
    unsafe {
        with_handle(instance, "fmi3EnterInitializationMode", |h| {
            let setup = h.instance.setup_experiment(
                (tolerance_defined != 0).then_some(tolerance),
                start_time,
                (stop_time_defined != 0).then_some(stop_time),
            );
            if setup > Status::Warning {
                return setup;
            }
            setup.max(h.instance.enter_initialization_mode())
        })
    }
}

/// # Safety
/// FMI 3.0 contract.
#[no_mangle]
pub unsafe extern "C" fn fmi3ExitInitializationMode(instance: Fmi3Instance) -> FmiStatus {
    unsafe {
        with_handle(instance, "fmi3ExitInitializationMode", |h| {
            h.instance.exit_initialization_mode()
        })
    }
}

/// # Safety
/// FMI 3.0 contract.
#[no_mangle]
pub unsafe extern "C" fn fmi3EnterEventMode(instance: Fmi3Instance) -> FmiStatus {
    const WHY: &str = "Event Mode is not provided (hasEventMode=\"false\")";
    unsafe { common::not_provided(instance, "fmi3EnterEventMode", WHY) }
}

/// # Safety
/// FMI 3.0 contract.
#[no_mangle]
pub unsafe extern "C" fn fmi3Terminate(instance: Fmi3Instance) -> FmiStatus {
    unsafe { with_handle(instance, "fmi3Terminate", |h| h.instance.terminate()) }
}

/// # Safety
/// FMI 3.0 contract.
#[no_mangle]
pub unsafe extern "C" fn fmi3Reset(instance: Fmi3Instance) -> FmiStatus {
    unsafe { with_handle(instance, "fmi3Reset", |h| h.instance.reset()) }
}

// ---------------------------------------------------------------------------------
// Getting and setting variables
// ---------------------------------------------------------------------------------

/// # Safety
/// FMI 3.0 contract.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetFloat64(
    instance: Fmi3Instance,
    vr: *const Fmi3ValueReference,
    nvr: usize,
    values: *mut f64,
    n_values: usize,
) -> FmiStatus {
    let get = |i: &mut dyn Slave, v: &[u32], o: &mut [f64]| i.get_real(v, o);
    const CALL: &str = "fmi3GetFloat64";
    unsafe { common::get_values(instance, CALL, vr, nvr, values, n_values, 0.0, get, |v| v) }
}

/// # Safety
/// FMI 3.0 contract.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetInt32(
    instance: Fmi3Instance,
    vr: *const Fmi3ValueReference,
    nvr: usize,
    values: *mut i32,
    n_values: usize,
) -> FmiStatus {
    let get = |i: &mut dyn Slave, v: &[u32], o: &mut [i32]| i.get_integer(v, o);
    const CALL: &str = "fmi3GetInt32";
    unsafe { common::get_values(instance, CALL, vr, nvr, values, n_values, 0, get, |v| v) }
}

/// # Safety
/// FMI 3.0 contract.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetBoolean(
    instance: Fmi3Instance,
    vr: *const Fmi3ValueReference,
    nvr: usize,
    values: *mut Fmi3Boolean,
    n_values: usize,
) -> FmiStatus {
    let get = |i: &mut dyn Slave, v: &[u32], o: &mut [bool]| i.get_boolean(v, o);
    const CALL: &str = "fmi3GetBoolean";
    unsafe {
        common::get_values(
            instance,
            CALL,
            vr,
            nvr,
            values,
            n_values,
            false,
            get,
            u8::from,
        )
    }
}

/// # Safety
/// FMI 3.0 contract. The returned strings stay valid until the next call on `instance`.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetString(
    instance: Fmi3Instance,
    vr: *const Fmi3ValueReference,
    nvr: usize,
    values: *mut *const c_char,
    n_values: usize,
) -> FmiStatus {
    unsafe { common::get_strings(instance, "fmi3GetString", vr, nvr, values, n_values) }
}

/// # Safety
/// FMI 3.0 contract.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetFloat64(
    instance: Fmi3Instance,
    vr: *const Fmi3ValueReference,
    nvr: usize,
    values: *const f64,
    n_values: usize,
) -> FmiStatus {
    let set = |i: &mut dyn Slave, v: &[u32], x: &[f64]| i.set_real(v, x);
    unsafe { common::set_values(instance, "fmi3SetFloat64", vr, nvr, values, n_values, set) }
}

/// # Safety
/// FMI 3.0 contract.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetInt32(
    instance: Fmi3Instance,
    vr: *const Fmi3ValueReference,
    nvr: usize,
    values: *const i32,
    n_values: usize,
) -> FmiStatus {
    let set = |i: &mut dyn Slave, v: &[u32], x: &[i32]| i.set_integer(v, x);
    unsafe { common::set_values(instance, "fmi3SetInt32", vr, nvr, values, n_values, set) }
}

/// # Safety
/// FMI 3.0 contract.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetBoolean(
    instance: Fmi3Instance,
    vr: *const Fmi3ValueReference,
    nvr: usize,
    values: *const Fmi3Boolean,
    n_values: usize,
) -> FmiStatus {
    unsafe {
        common::set_values(
            instance,
            "fmi3SetBoolean",
            vr,
            nvr,
            values,
            n_values,
            common::set_booleans,
        )
    }
}

/// # Safety
/// FMI 3.0 contract.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetString(
    instance: Fmi3Instance,
    vr: *const Fmi3ValueReference,
    nvr: usize,
    values: *const *const c_char,
    n_values: usize,
) -> FmiStatus {
    unsafe { common::set_strings(instance, "fmi3SetString", vr, nvr, values, n_values) }
}

/// A getter or setter of a type no variable of these FMUs has: an empty call is fine,
/// any value reference is unknown.
///
/// # Safety
/// `vr` holds `nvr` references.
unsafe fn no_such_type(
    instance: Fmi3Instance,
    call: &str,
    type_name: &str,
    vr: *const Fmi3ValueReference,
    nvr: usize,
) -> FmiStatus {
    unsafe {
        with_handle(instance, call, |h| {
            let vrs = match super::arguments::array(vr, nvr) {
                Ok(vrs) => vrs,
                Err(fault) => return super::arguments::bad_argument(h, call, "vr[]", fault),
            };
            match vrs.first() {
                None => Status::Ok,
                Some(first) => h.instance.report_error(format!(
                    "{call}: there is no {type_name} variable with value reference {first} \
                     (this FMU's variables are Float64, Int32, Boolean and String)"
                )),
            }
        })
    }
}

/// The getters and setters of the types no variable has, with the standard's signatures.
macro_rules! no_variables_of_type {
    ($($get:ident, $set:ident, $c_type:ty, $type_name:literal;)*) => {$(
        /// # Safety
        /// FMI 3.0 contract.
        #[no_mangle]
        pub unsafe extern "C" fn $get(
            instance: Fmi3Instance,
            vr: *const Fmi3ValueReference,
            nvr: usize,
            _values: *mut $c_type,
            _n_values: usize,
        ) -> FmiStatus {
            unsafe { no_such_type(instance, stringify!($get), $type_name, vr, nvr) }
        }

        /// # Safety
        /// FMI 3.0 contract.
        #[no_mangle]
        pub unsafe extern "C" fn $set(
            instance: Fmi3Instance,
            vr: *const Fmi3ValueReference,
            nvr: usize,
            _values: *const $c_type,
            _n_values: usize,
        ) -> FmiStatus {
            unsafe { no_such_type(instance, stringify!($set), $type_name, vr, nvr) }
        }
    )*};
}

no_variables_of_type! {
    fmi3GetFloat32, fmi3SetFloat32, f32, "Float32";
    fmi3GetInt8, fmi3SetInt8, i8, "Int8";
    fmi3GetUInt8, fmi3SetUInt8, u8, "UInt8";
    fmi3GetInt16, fmi3SetInt16, i16, "Int16";
    fmi3GetUInt16, fmi3SetUInt16, u16, "UInt16";
    fmi3GetUInt32, fmi3SetUInt32, u32, "UInt32";
    fmi3GetInt64, fmi3SetInt64, i64, "Int64";
    fmi3GetUInt64, fmi3SetUInt64, u64, "UInt64";
}

/// # Safety
/// FMI 3.0 contract.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetBinary(
    instance: Fmi3Instance,
    vr: *const Fmi3ValueReference,
    nvr: usize,
    _value_sizes: *mut usize,
    _values: *mut *const u8,
    _n_values: usize,
) -> FmiStatus {
    unsafe { no_such_type(instance, "fmi3GetBinary", "Binary", vr, nvr) }
}

/// # Safety
/// FMI 3.0 contract.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetBinary(
    instance: Fmi3Instance,
    vr: *const Fmi3ValueReference,
    nvr: usize,
    _value_sizes: *const usize,
    _values: *const *const u8,
    _n_values: usize,
) -> FmiStatus {
    unsafe { no_such_type(instance, "fmi3SetBinary", "Binary", vr, nvr) }
}

/// # Safety
/// FMI 3.0 contract.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetClock(
    instance: Fmi3Instance,
    vr: *const Fmi3ValueReference,
    nvr: usize,
    _values: *mut Fmi3Boolean,
) -> FmiStatus {
    unsafe { no_such_type(instance, "fmi3GetClock", "Clock", vr, nvr) }
}

/// # Safety
/// FMI 3.0 contract.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetClock(
    instance: Fmi3Instance,
    vr: *const Fmi3ValueReference,
    nvr: usize,
    _values: *const Fmi3Boolean,
) -> FmiStatus {
    unsafe { no_such_type(instance, "fmi3SetClock", "Clock", vr, nvr) }
}

// ---------------------------------------------------------------------------------
// Variable dependencies, FMU state, derivatives
// ---------------------------------------------------------------------------------

const NO_DEPENDENCIES: &str = "the dependencies are declared in the model description's \
    ModelStructure only (providesPerElementDependencies=\"false\")";

/// # Safety
/// FMI 3.0 contract.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetNumberOfVariableDependencies(
    instance: Fmi3Instance,
    _vr: Fmi3ValueReference,
    _n_dependencies: *mut usize,
) -> FmiStatus {
    const CALL: &str = "fmi3GetNumberOfVariableDependencies";
    unsafe { common::not_provided(instance, CALL, NO_DEPENDENCIES) }
}

/// # Safety
/// FMI 3.0 contract.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetVariableDependencies(
    instance: Fmi3Instance,
    _dependent: Fmi3ValueReference,
    _element_indices_of_dependent: *mut usize,
    _independents: *mut Fmi3ValueReference,
    _element_indices_of_independents: *mut usize,
    _dependency_kinds: *mut c_int,
    _n_dependencies: usize,
) -> FmiStatus {
    const CALL: &str = "fmi3GetVariableDependencies";
    unsafe { common::not_provided(instance, CALL, NO_DEPENDENCIES) }
}

/// # Safety
/// FMI 3.0 contract.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetFMUState(
    instance: Fmi3Instance,
    state: *mut Fmi3FmuState,
) -> FmiStatus {
    unsafe { common::get_state(instance, "fmi3GetFMUState", state) }
}

/// # Safety
/// FMI 3.0 contract.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetFMUState(instance: Fmi3Instance, state: Fmi3FmuState) -> FmiStatus {
    unsafe { common::set_state(instance, "fmi3SetFMUState", state) }
}

/// # Safety
/// FMI 3.0 contract.
#[no_mangle]
pub unsafe extern "C" fn fmi3FreeFMUState(
    instance: Fmi3Instance,
    state: *mut Fmi3FmuState,
) -> FmiStatus {
    unsafe { common::free_state(instance, "fmi3FreeFMUState", state) }
}

/// # Safety
/// FMI 3.0 contract.
#[no_mangle]
pub unsafe extern "C" fn fmi3SerializedFMUStateSize(
    instance: Fmi3Instance,
    state: Fmi3FmuState,
    size: *mut usize,
) -> FmiStatus {
    unsafe { common::serialized_size(instance, "fmi3SerializedFMUStateSize", state, size) }
}

/// # Safety
/// FMI 3.0 contract.
#[no_mangle]
pub unsafe extern "C" fn fmi3SerializeFMUState(
    instance: Fmi3Instance,
    state: Fmi3FmuState,
    serialized_state: *mut u8,
    size: usize,
) -> FmiStatus {
    const CALL: &str = "fmi3SerializeFMUState";
    const SIZE: &str = "fmi3SerializedFMUStateSize";
    unsafe { common::serialize(instance, CALL, SIZE, state, serialized_state, size) }
}

/// # Safety
/// FMI 3.0 contract.
#[no_mangle]
pub unsafe extern "C" fn fmi3DeserializeFMUState(
    instance: Fmi3Instance,
    serialized_state: *const u8,
    size: usize,
    state: *mut Fmi3FmuState,
) -> FmiStatus {
    const CALL: &str = "fmi3DeserializeFMUState";
    unsafe { common::deserialize(instance, CALL, serialized_state, size, state) }
}

/// The functions for capabilities the model description does not claim, with the
/// standard's signatures: each an error that says what is not provided.
macro_rules! not_provided {
    ($($name:ident ($($arg:ident: $ty:ty),*) => $why:expr;)*) => {$(
        /// # Safety
        /// FMI 3.0 contract.
        #[no_mangle]
        pub unsafe extern "C" fn $name(instance: Fmi3Instance, $($arg: $ty),*) -> FmiStatus {
            $(let _ = $arg;)*
            unsafe { common::not_provided(instance, stringify!($name), $why) }
        }
    )*};
}

not_provided! {
    fmi3GetDirectionalDerivative(
        _unknowns: *const Fmi3ValueReference, _n_unknowns: usize,
        _knowns: *const Fmi3ValueReference, _n_knowns: usize,
        _seed: *const f64, _n_seed: usize, _sensitivity: *mut f64, _n_sensitivity: usize
    ) => "directional derivatives are not provided (providesDirectionalDerivatives=\"false\")";
    fmi3GetAdjointDerivative(
        _unknowns: *const Fmi3ValueReference, _n_unknowns: usize,
        _knowns: *const Fmi3ValueReference, _n_knowns: usize,
        _seed: *const f64, _n_seed: usize, _sensitivity: *mut f64, _n_sensitivity: usize
    ) => "adjoint derivatives are not provided (providesAdjointDerivatives=\"false\")";
    fmi3EnterConfigurationMode() => "there are no structural parameters to configure";
    fmi3ExitConfigurationMode() => "there are no structural parameters to configure";
    fmi3GetIntervalDecimal(
        _vr: *const Fmi3ValueReference, _nvr: usize, _intervals: *mut f64, _qualifiers: *mut c_int
    ) => "there are no clocks";
    fmi3GetIntervalFraction(
        _vr: *const Fmi3ValueReference, _nvr: usize, _counters: *mut u64,
        _resolutions: *mut u64, _qualifiers: *mut c_int
    ) => "there are no clocks";
    fmi3GetShiftDecimal(
        _vr: *const Fmi3ValueReference, _nvr: usize, _shifts: *mut f64
    ) => "there are no clocks";
    fmi3GetShiftFraction(
        _vr: *const Fmi3ValueReference, _nvr: usize, _counters: *mut u64, _resolutions: *mut u64
    ) => "there are no clocks";
    fmi3SetIntervalDecimal(
        _vr: *const Fmi3ValueReference, _nvr: usize, _intervals: *const f64
    ) => "there are no clocks";
    fmi3SetIntervalFraction(
        _vr: *const Fmi3ValueReference, _nvr: usize, _counters: *const u64,
        _resolutions: *const u64
    ) => "there are no clocks";
    fmi3SetShiftDecimal(
        _vr: *const Fmi3ValueReference, _nvr: usize, _shifts: *const f64
    ) => "there are no clocks";
    fmi3SetShiftFraction(
        _vr: *const Fmi3ValueReference, _nvr: usize, _counters: *const u64,
        _resolutions: *const u64
    ) => "there are no clocks";
    fmi3EvaluateDiscreteStates() => "Event Mode is not provided (hasEventMode=\"false\")";
    fmi3UpdateDiscreteStates(
        _discrete_states_need_update: *mut Fmi3Boolean, _terminate_simulation: *mut Fmi3Boolean,
        _nominals_changed: *mut Fmi3Boolean, _values_changed: *mut Fmi3Boolean,
        _next_event_time_defined: *mut Fmi3Boolean, _next_event_time: *mut f64
    ) => "Event Mode is not provided (hasEventMode=\"false\")";
    fmi3EnterStepMode() => "Event Mode is not provided (hasEventMode=\"false\"): \
        fmi3ExitInitializationMode enters Step Mode";
    fmi3GetOutputDerivatives(
        _vr: *const Fmi3ValueReference, _nvr: usize, _orders: *const i32, _values: *mut f64,
        _n_values: usize
    ) => "output derivatives are not provided (maxOutputDerivativeOrder=\"0\")";
    fmi3ActivateModelPartition(
        _clock_reference: Fmi3ValueReference, _activation_time: f64
    ) => "Scheduled Execution is not provided";
}

// Model Exchange's functions: exported, as importers load every function of the
// standard, and refused (no Model Exchange instance exists).
const NO_MODEL_EXCHANGE: &str = "Model Exchange is not provided; this FMU implements \
    Co-Simulation";

not_provided! {
    fmi3EnterContinuousTimeMode() => NO_MODEL_EXCHANGE;
    fmi3CompletedIntegratorStep(
        _no_set_fmu_state_prior_to_current_point: Fmi3Boolean,
        _enter_event_mode: *mut Fmi3Boolean, _terminate_simulation: *mut Fmi3Boolean
    ) => NO_MODEL_EXCHANGE;
    fmi3SetTime(_time: f64) => NO_MODEL_EXCHANGE;
    fmi3SetContinuousStates(_states: *const f64, _n: usize) => NO_MODEL_EXCHANGE;
    fmi3GetContinuousStateDerivatives(_derivatives: *mut f64, _n: usize) => NO_MODEL_EXCHANGE;
    fmi3GetEventIndicators(_indicators: *mut f64, _n: usize) => NO_MODEL_EXCHANGE;
    fmi3GetContinuousStates(_states: *mut f64, _n: usize) => NO_MODEL_EXCHANGE;
    fmi3GetNominalsOfContinuousStates(_nominals: *mut f64, _n: usize) => NO_MODEL_EXCHANGE;
    fmi3GetNumberOfEventIndicators(_n: *mut usize) => NO_MODEL_EXCHANGE;
    fmi3GetNumberOfContinuousStates(_n: *mut usize) => NO_MODEL_EXCHANGE;
}

// ---------------------------------------------------------------------------------
// Co-Simulation
// ---------------------------------------------------------------------------------

/// # Safety
/// FMI 3.0 contract: the four out-pointers are valid.
#[no_mangle]
pub unsafe extern "C" fn fmi3DoStep(
    instance: Fmi3Instance,
    current_communication_point: f64,
    communication_step_size: f64,
    _no_set_fmu_state_prior_to_current_point: Fmi3Boolean,
    event_handling_needed: *mut Fmi3Boolean,
    terminate_simulation: *mut Fmi3Boolean,
    early_return: *mut Fmi3Boolean,
    last_successful_time: *mut f64,
) -> FmiStatus {
    const CALL: &str = "fmi3DoStep";
    unsafe {
        with_handle(instance, CALL, |h| {
            let outs = [event_handling_needed, terminate_simulation, early_return];
            if outs.iter().any(|p| p.is_null()) || last_successful_time.is_null() {
                return super::arguments::null_argument(
                    h,
                    CALL,
                    "eventHandlingNeeded, terminateSimulation, earlyReturn or lastSuccessfulTime",
                );
            }
            let mut status = h
                .instance
                .do_step(current_communication_point, communication_step_size);
            let (terminated, reached) = h.instance.step_report();
            // The run ended within the step (a wheel off the table): where the master
            // allowed it, the step returns early at the last accepted state, which is
            // what it is, rather than being discarded.
            let returns_early =
                h.early_return_allowed && terminated && status as FmiStatus == DISCARD;
            if returns_early {
                status = Status::Ok;
            }
            *event_handling_needed = 0;
            *terminate_simulation = u8::from(terminated);
            *early_return = u8::from(returns_early);
            *last_successful_time = reached;
            status
        })
    }
}
