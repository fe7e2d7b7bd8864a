//! The 34 functions of the FMI 2.0 Co-Simulation C ABI (`fmi2Functions.h`), unprefixed.
//!
//! Each is a thin, defensive translation to [`Instance`](super::instance::Instance): the
//! component pointer is checked against the live instances, one call at a time is
//! admitted per instance, it runs in the default floating-point environment whatever the
//! master's, NULL arrays and strings are errors, nothing unwinds into the host (a panic
//! becomes fmi2Error and a log line), and the instance's messages go to the master's
//! logger as data behind a `"%s"` format. How a call gets at its instance is
//! `registry`'s; how it reads the master's arrays, `arguments`'.

#![allow(non_snake_case)]

mod arguments;
mod common;
pub mod fmi3;
mod registry;

use std::ffi::{c_char, c_int, c_uint, c_void};
use std::sync::atomic::Ordering;

use super::calling_sequence::Call;
use super::instance::{instantiate, Phase, ResourceLocation, Slave, Standard, Status, StatusKind};

use arguments::{array, bad_argument, null_argument, status_kind};
use common::{register, utf8};
pub use registry::registry_heap_bytes;
use registry::{occupy, with_handle, Callback};

pub type Fmi2Component = *mut c_void;
pub type Fmi2ComponentEnvironment = *mut c_void;
pub type Fmi2FmuState = *mut c_void;
pub type Fmi2ValueReference = c_uint;
pub type Fmi2Status = c_int;
pub type Fmi2Boolean = c_int;

/// `fmi2CallbackLogger`: printf-like, variadic.
pub type Fmi2CallbackLogger = Option<
    unsafe extern "C" fn(
        Fmi2ComponentEnvironment,
        *const c_char,
        Fmi2Status,
        *const c_char,
        *const c_char,
        ...
    ),
>;

/// `fmi2CallbackFunctions`: five pointers, in this order.
#[repr(C)]
pub struct Fmi2CallbackFunctions {
    pub logger: Fmi2CallbackLogger,
    pub allocate_memory: Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>,
    pub free_memory: Option<unsafe extern "C" fn(*mut c_void)>,
    pub step_finished: Option<unsafe extern "C" fn(Fmi2ComponentEnvironment, Fmi2Status)>,
    pub component_environment: Fmi2ComponentEnvironment,
}

const FMI2_COSIMULATION: c_int = 1;

// ---------------------------------------------------------------------------------
// Inquire platform and version
// ---------------------------------------------------------------------------------

#[no_mangle]
pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    c"default".as_ptr()
}

#[no_mangle]
pub extern "C" fn fmi2GetVersion() -> *const c_char {
    c"2.0".as_ptr()
}

// ---------------------------------------------------------------------------------
// Creation and destruction
// ---------------------------------------------------------------------------------

/// # Safety
/// Arguments as in the FMI 2.0 standard; NULL pointers are tolerated.
#[no_mangle]
pub unsafe extern "C" fn fmi2Instantiate(
    instance_name: *const c_char,
    fmu_type: c_int,
    fmu_guid: *const c_char,
    fmu_resource_location: *const c_char,
    functions: *const Fmi2CallbackFunctions,
    _visible: Fmi2Boolean,
    logging_on: Fmi2Boolean,
) -> Fmi2Component {
    const CALL: &str = "fmi2Instantiate";
    if functions.is_null() {
        return std::ptr::null_mut();
    }
    // SAFETY: non-NULL, and the master passes a valid callback struct.
    let functions = unsafe { &*functions };
    let logger = Callback::Fmi2(functions.logger);
    // SAFETY: the master's arguments, as the FMI 2.0 standard has them.
    unsafe {
        register(
            CALL,
            logger,
            functions.component_environment,
            instance_name,
            false,
            || {
                if fmu_type != FMI2_COSIMULATION {
                    return Err(format!(
                        "{CALL}: fmuType {fmu_type} requested; this FMU implements \
                     Co-Simulation (fmi2CoSimulation = 1) only"
                    ));
                }
                let guid =
                    utf8(fmu_guid, CALL, "fmuGUID")?.ok_or("fmi2Instantiate: fmuGUID is NULL")?;
                let resources = utf8(fmu_resource_location, CALL, "fmuResourceLocation")?
                    .map_or(ResourceLocation::Missing, ResourceLocation::Uri);
                instantiate(Standard::Fmi2, guid, resources, logging_on != 0)
            },
        )
    }
}

/// # Safety
/// `c` from fmi2Instantiate (or NULL); not used afterwards.
#[no_mangle]
pub unsafe extern "C" fn fmi2FreeInstance(c: Fmi2Component) {
    unsafe { common::free_instance(c, "fmi2FreeInstance") }
}

/// # Safety
/// FMI 2.0 contract.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetDebugLogging(
    c: Fmi2Component,
    logging_on: Fmi2Boolean,
    n_categories: usize,
    categories: *const *const c_char,
) -> Fmi2Status {
    unsafe {
        common::set_debug_logging(
            c,
            "fmi2SetDebugLogging",
            logging_on != 0,
            n_categories,
            categories,
        )
    }
}

// ---------------------------------------------------------------------------------
// Initialization, termination, reset
// ---------------------------------------------------------------------------------

/// # Safety
/// FMI 2.0 contract.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetupExperiment(
    c: Fmi2Component,
    tolerance_defined: Fmi2Boolean,
    tolerance: f64,
    start_time: f64,
    stop_time_defined: Fmi2Boolean,
    stop_time: f64,
) -> Fmi2Status {
    unsafe {
        with_handle(c, "fmi2SetupExperiment", |h| {
            h.instance.setup_experiment(
                (tolerance_defined != 0).then_some(tolerance),
                start_time,
                (stop_time_defined != 0).then_some(stop_time),
            )
        })
    }
}

/// # Safety
/// FMI 2.0 contract.
#[no_mangle]
pub unsafe extern "C" fn fmi2EnterInitializationMode(c: Fmi2Component) -> Fmi2Status {
    unsafe {
        with_handle(c, "fmi2EnterInitializationMode", |h| {
            h.instance.enter_initialization_mode()
        })
    }
}

/// # Safety
/// FMI 2.0 contract.
#[no_mangle]
pub unsafe extern "C" fn fmi2ExitInitializationMode(c: Fmi2Component) -> Fmi2Status {
    unsafe {
        with_handle(c, "fmi2ExitInitializationMode", |h| {
            h.instance.exit_initialization_mode()
        })
    }
}

/// # Safety
/// FMI 2.0 contract.
#[no_mangle]
pub unsafe extern "C" fn fmi2Terminate(c: Fmi2Component) -> Fmi2Status {
    unsafe { with_handle(c, "fmi2Terminate", |h| h.instance.terminate()) }
}

/// # Safety
/// FMI 2.0 contract.
#[no_mangle]
pub unsafe extern "C" fn fmi2Reset(c: Fmi2Component) -> Fmi2Status {
    unsafe { with_handle(c, "fmi2Reset", |h| h.instance.reset()) }
}

// ---------------------------------------------------------------------------------
// Getting and setting variables
// ---------------------------------------------------------------------------------

/// # Safety
/// FMI 2.0 contract.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetReal(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    value: *mut f64,
) -> Fmi2Status {
    let get = |i: &mut dyn Slave, v: &[u32], o: &mut [f64]| i.get_real(v, o);
    unsafe { common::get_values(c, "fmi2GetReal", vr, nvr, value, nvr, 0.0, get, |v| v) }
}

/// # Safety
/// FMI 2.0 contract.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetInteger(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    value: *mut c_int,
) -> Fmi2Status {
    let get = |i: &mut dyn Slave, v: &[u32], o: &mut [i32]| i.get_integer(v, o);
    unsafe { common::get_values(c, "fmi2GetInteger", vr, nvr, value, nvr, 0, get, |v| v) }
}

/// # Safety
/// FMI 2.0 contract.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetBoolean(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    value: *mut Fmi2Boolean,
) -> Fmi2Status {
    let get = |i: &mut dyn Slave, v: &[u32], o: &mut [bool]| i.get_boolean(v, o);
    let convert = |v: bool| c_int::from(v);
    unsafe {
        common::get_values(
            c,
            "fmi2GetBoolean",
            vr,
            nvr,
            value,
            nvr,
            false,
            get,
            convert,
        )
    }
}

/// # Safety
/// FMI 2.0 contract. The returned strings stay valid until the next call on `c`.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetString(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    value: *mut *const c_char,
) -> Fmi2Status {
    unsafe { common::get_strings(c, "fmi2GetString", vr, nvr, value, nvr) }
}

/// # Safety
/// FMI 2.0 contract.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetReal(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    value: *const f64,
) -> Fmi2Status {
    let set = |i: &mut dyn Slave, v: &[u32], x: &[f64]| i.set_real(v, x);
    unsafe { common::set_values(c, "fmi2SetReal", vr, nvr, value, nvr, set) }
}

/// # Safety
/// FMI 2.0 contract.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetInteger(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    value: *const c_int,
) -> Fmi2Status {
    let set = |i: &mut dyn Slave, v: &[u32], x: &[i32]| i.set_integer(v, x);
    unsafe { common::set_values(c, "fmi2SetInteger", vr, nvr, value, nvr, set) }
}

/// # Safety
/// FMI 2.0 contract.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetBoolean(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    value: *const Fmi2Boolean,
) -> Fmi2Status {
    unsafe {
        common::set_values(
            c,
            "fmi2SetBoolean",
            vr,
            nvr,
            value,
            nvr,
            common::set_booleans,
        )
    }
}

/// # Safety
/// FMI 2.0 contract.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetString(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    value: *const *const c_char,
) -> Fmi2Status {
    unsafe { common::set_strings(c, "fmi2SetString", vr, nvr, value, nvr) }
}

// ---------------------------------------------------------------------------------
// FMU state
// ---------------------------------------------------------------------------------

/// # Safety
/// FMI 2.0 contract.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetFMUstate(c: Fmi2Component, state: *mut Fmi2FmuState) -> Fmi2Status {
    unsafe { common::get_state(c, "fmi2GetFMUstate", state) }
}

/// # Safety
/// FMI 2.0 contract.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetFMUstate(c: Fmi2Component, state: Fmi2FmuState) -> Fmi2Status {
    unsafe { common::set_state(c, "fmi2SetFMUstate", state) }
}

/// # Safety
/// FMI 2.0 contract.
#[no_mangle]
pub unsafe extern "C" fn fmi2FreeFMUstate(
    c: Fmi2Component,
    state: *mut Fmi2FmuState,
) -> Fmi2Status {
    unsafe { common::free_state(c, "fmi2FreeFMUstate", state) }
}

/// # Safety
/// FMI 2.0 contract.
#[no_mangle]
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
    c: Fmi2Component,
    state: Fmi2FmuState,
    size: *mut usize,
) -> Fmi2Status {
    unsafe { common::serialized_size(c, "fmi2SerializedFMUstateSize", state, size) }
}

/// # Safety
/// FMI 2.0 contract.
#[no_mangle]
pub unsafe extern "C" fn fmi2SerializeFMUstate(
    c: Fmi2Component,
    state: Fmi2FmuState,
    bytes: *mut c_char,
    size: usize,
) -> Fmi2Status {
    const CALL: &str = "fmi2SerializeFMUstate";
    const SIZE: &str = "fmi2SerializedFMUstateSize";
    unsafe { common::serialize(c, CALL, SIZE, state, bytes.cast(), size) }
}

/// # Safety
/// FMI 2.0 contract.
#[no_mangle]
pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
    c: Fmi2Component,
    bytes: *const c_char,
    size: usize,
    state: *mut Fmi2FmuState,
) -> Fmi2Status {
    unsafe { common::deserialize(c, "fmi2DeSerializeFMUstate", bytes.cast(), size, state) }
}

/// # Safety
/// FMI 2.0 contract.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
    c: Fmi2Component,
    _v_unknown_ref: *const Fmi2ValueReference,
    _n_unknown: usize,
    _v_known_ref: *const Fmi2ValueReference,
    _n_known: usize,
    _dv_known: *const f64,
    _dv_unknown: *mut f64,
) -> Fmi2Status {
    unsafe {
        common::not_provided(
            c,
            "fmi2GetDirectionalDerivative",
            "directional derivatives are not provided (providesDirectionalDerivative=\"false\")",
        )
    }
}

// ---------------------------------------------------------------------------------
// Co-Simulation
// ---------------------------------------------------------------------------------

/// # Safety
/// FMI 2.0 contract.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    order: *const c_int,
    value: *const f64,
) -> Fmi2Status {
    const CALL: &str = "fmi2SetRealInputDerivatives";
    unsafe {
        with_handle(c, CALL, |h| {
            let arrays = array(vr, nvr)
                .and_then(|vrs| Ok((vrs, array(order, nvr)?)))
                .and_then(|(vrs, orders)| Ok((vrs, orders, array(value, nvr)?)));
            let (vrs, orders, values) = match arrays {
                Ok(arrays) => arrays,
                Err(fault) => return bad_argument(h, CALL, "vr[], order[] or value[]", fault),
            };
            h.instance.set_real_input_derivatives(vrs, orders, values)
        })
    }
}

/// # Safety
/// FMI 2.0 contract.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
    c: Fmi2Component,
    _vr: *const Fmi2ValueReference,
    _nvr: usize,
    _order: *const c_int,
    _value: *mut f64,
) -> Fmi2Status {
    unsafe {
        with_handle(c, "fmi2GetRealOutputDerivatives", |h| {
            h.instance.not_provided(
                "fmi2GetRealOutputDerivatives",
                "output derivatives are not provided (maxOutputDerivativeOrder=\"0\")",
            )
        })
    }
}

/// # Safety
/// FMI 2.0 contract.
#[no_mangle]
pub unsafe extern "C" fn fmi2DoStep(
    c: Fmi2Component,
    current_communication_point: f64,
    communication_step_size: f64,
    _no_set_fmu_state_prior_to_current_point: Fmi2Boolean,
) -> Fmi2Status {
    unsafe {
        with_handle(c, "fmi2DoStep", |h| {
            h.instance
                .do_step(current_communication_point, communication_step_size)
        })
    }
}

/// # Safety
/// FMI 2.0 contract.
#[no_mangle]
pub unsafe extern "C" fn fmi2CancelStep(c: Fmi2Component) -> Fmi2Status {
    unsafe {
        with_handle(c, "fmi2CancelStep", |h| {
            h.instance.not_provided(
                "fmi2CancelStep",
                "no asynchronous step to cancel: fmi2DoStep never returns fmi2Pending",
            )
        })
    }
}

unsafe fn status_call<T>(
    c: Fmi2Component,
    call: &'static str,
    kind: c_int,
    value: *mut T,
    query: impl FnOnce(&mut dyn Slave, StatusKind, &mut T) -> Status,
) -> Fmi2Status {
    unsafe {
        with_handle(c, call, |h| {
            let Some(kind) = status_kind(kind) else {
                return h
                    .instance
                    .report_error(format!("{call}: unknown fmi2StatusKind {kind}"));
            };
            if value.is_null() {
                return null_argument(h, call, "value");
            }
            query(h.instance.as_mut(), kind, &mut *value)
        })
    }
}

/// # Safety
/// FMI 2.0 contract.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetStatus(
    c: Fmi2Component,
    kind: c_int,
    value: *mut Fmi2Status,
) -> Fmi2Status {
    unsafe {
        status_call(c, "fmi2GetStatus", kind, value, |i, k, _| {
            i.other_status(Call::GetStatus, k)
        })
    }
}

/// # Safety
/// FMI 2.0 contract.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealStatus(
    c: Fmi2Component,
    kind: c_int,
    value: *mut f64,
) -> Fmi2Status {
    unsafe {
        status_call(c, "fmi2GetRealStatus", kind, value, |i, k, out| {
            match i.real_status(k) {
                Ok(v) => {
                    *out = v;
                    Status::Ok
                }
                Err(s) => s,
            }
        })
    }
}

/// # Safety
/// FMI 2.0 contract.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetIntegerStatus(
    c: Fmi2Component,
    kind: c_int,
    value: *mut c_int,
) -> Fmi2Status {
    unsafe {
        status_call(c, "fmi2GetIntegerStatus", kind, value, |i, k, _| {
            i.other_status(Call::GetIntegerStatus, k)
        })
    }
}

/// # Safety
/// FMI 2.0 contract.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetBooleanStatus(
    c: Fmi2Component,
    kind: c_int,
    value: *mut Fmi2Boolean,
) -> Fmi2Status {
    unsafe {
        status_call(
            c,
            "fmi2GetBooleanStatus",
            kind,
            value,
            |i, k, out| match i.boolean_status(k) {
                Ok(v) => {
                    *out = c_int::from(v);
                    Status::Ok
                }
                Err(s) => s,
            },
        )
    }
}

/// # Safety
/// FMI 2.0 contract.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetStringStatus(
    c: Fmi2Component,
    kind: c_int,
    value: *mut *const c_char,
) -> Fmi2Status {
    unsafe {
        status_call(c, "fmi2GetStringStatus", kind, value, |i, k, _| {
            i.other_status(Call::GetStringStatus, k)
        })
    }
}

/// The phase of a live instance, for the Rust tests of this layer.
///
/// # Safety
/// `c` from fmi2Instantiate or NULL.
pub unsafe fn phase_of(c: Fmi2Component) -> Option<Phase> {
    // SAFETY: any pointer may be passed to `occupy`.
    let entry = unsafe { occupy(c) }.ok()?;
    // SAFETY: marked busy by this call.
    let phase = unsafe { &*entry.handle.get() }.instance.phase();
    entry.busy.store(false, Ordering::Release);
    Some(phase)
}
