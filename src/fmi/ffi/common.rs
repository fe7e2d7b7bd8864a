//! The bodies that the FMI 2.0 and FMI 3.0 functions share, each named by the calling
//! function (`call`) for its messages: freeing an instance, the log categories, the
//! variables' getters and setters, and the FMU states. A function of either standard is
//! a line that calls one of these with its own name and arguments.

use std::cell::UnsafeCell;
use std::collections::HashSet;
use std::ffi::{c_char, c_void, CStr, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::atomic::{AtomicBool, Ordering};

use super::arguments::{array, array_mut, bad_argument, null_argument, room, with_buffer};
use super::registry::{
    c_string, live, refuse_concurrent_call, send, with_handle, Callback, Entry, Handle, Logger,
};
use crate::fmi::float_env::DefaultFloatingPoint;
use crate::fmi::instance::{LogRecord, SavedState, Slave, Status};

/// fmi2Status and fmi3Status: the same five values.
pub type FmiStatus = std::ffi::c_int;

/// Frees the instance behind `c`, unless another call runs on it.
///
/// # Safety
/// `c` is any pointer; if it is a live instance, it is not used afterwards.
pub(super) unsafe fn free_instance(c: *mut c_void, call: &str) {
    let _environment = DefaultFloatingPoint::enter();
    {
        let mut set = live();
        let Some(i) = set.iter().position(|&p| !c.is_null() && p == c as usize) else {
            return;
        };
        // SAFETY: `c` is a live entry (found above, the lock held).
        let entry = unsafe { &*(c as *const Entry) };
        if entry.busy.load(Ordering::Acquire) {
            let logger = entry.logger.clone();
            drop(set);
            refuse_concurrent_call(&logger, call, " (the instance is not freed)");
            return;
        }
        set.swap_remove(i);
        if set.is_empty() {
            *set = Vec::new();
        }
    }
    // SAFETY: `c` was created by Box::into_raw at instantiation, was live and not busy,
    // and is live no more: no call can reach it now.
    let handle = unsafe { Box::from_raw(c as *mut Entry) }
        .handle
        .into_inner();
    for state in &handle.states {
        // SAFETY: every registered state is a Box<SavedState> made by this layer.
        drop(unsafe { Box::from_raw(*state as *mut SavedState) });
    }
    let _ = catch_unwind(AssertUnwindSafe(|| drop(handle)));
}

/// Switches logging on or off for the named categories (all when none is named).
///
/// # Safety
/// The standard's contract: `categories` holds `n_categories` C strings.
pub(super) unsafe fn set_debug_logging(
    c: *mut c_void,
    call: &str,
    logging_on: bool,
    n_categories: usize,
    categories: *const *const c_char,
) -> FmiStatus {
    unsafe {
        with_handle(c, call, |h| {
            let list = match array(categories, n_categories) {
                Ok(list) => list,
                Err(fault) => return bad_argument(h, call, "categories[]", fault),
            };
            let mut names = match room(list.len()) {
                Ok(names) => names,
                Err(why) => return h.instance.report_error(format!("{call}: {why}")),
            };
            for &p in list {
                if p.is_null() {
                    return null_argument(h, call, "a category");
                }
                // SAFETY: a non-NULL C string from the master.
                match CStr::from_ptr(p).to_str() {
                    Ok(s) => names.push(s),
                    Err(_) => {
                        return h.instance.report_error(format!(
                            "{call}: a category is not UTF-8 (known: {})",
                            crate::fmi::instance::CATEGORIES.join(", ")
                        ))
                    }
                }
            }
            h.instance.set_debug_logging(logging_on, &names)
        })
    }
}

/// FMI 3.0's nValues against nvr: every variable of these FMUs is a scalar, so the two
/// are equal (FMI 2.0 passes nvr for both).
fn scalars(h: &mut Handle, call: &str, nvr: usize, n_values: usize) -> Result<(), Status> {
    if n_values == nvr {
        Ok(())
    } else {
        Err(h.instance.report_error(format!(
            "{call}: nValues = {n_values} for {nvr} value references; every variable of \
             this FMU is a scalar, so they must be equal"
        )))
    }
}

/// The value references and the master's array to fill, checked: `nValues`, NULL and
/// impossible lengths are errors with their message.
///
/// # Safety
/// `vr` holds `nvr` references and `value` room for `nvr` values (when `n_values` is nvr).
unsafe fn output_arrays<'a, C>(
    h: &mut Handle,
    call: &str,
    (vr, nvr): (*const u32, usize),
    value: *mut C,
    n_values: usize,
) -> Result<(&'a [u32], &'a mut [C]), Status> {
    scalars(h, call, nvr, n_values)?;
    // SAFETY: as the function's contract says.
    let vrs = unsafe { array(vr, nvr) }.map_err(|fault| bad_argument(h, call, "vr[]", fault))?;
    // SAFETY: as above.
    let out = unsafe { array_mut(value, nvr) }
        .map_err(|fault| bad_argument(h, call, "value[]", fault))?;
    Ok((vrs, out))
}

/// The value references and the master's values, checked as [`output_arrays`].
///
/// # Safety
/// `vr` and `value` hold `nvr` elements (when `n_values` is nvr).
unsafe fn input_arrays<'a, C>(
    h: &mut Handle,
    call: &str,
    (vr, nvr): (*const u32, usize),
    value: *const C,
    n_values: usize,
) -> Result<(&'a [u32], &'a [C]), Status> {
    scalars(h, call, nvr, n_values)?;
    // SAFETY: as the function's contract says.
    unsafe { array(vr, nvr).and_then(|vrs| Ok((vrs, array(value, nvr)?))) }
        .map_err(|fault| bad_argument(h, call, "vr[] or value[]", fault))
}

/// A getter: fills a buffer first and copies it out only on success, so that a failed
/// call leaves the master's array as it was.
///
/// # Safety
/// The standard's contract: `vr` holds `nvr` references and `value` room for `n_values`.
#[allow(clippy::too_many_arguments)]
pub(super) unsafe fn get_values<C, R: Copy>(
    c: *mut c_void,
    call: &str,
    vr: *const u32,
    nvr: usize,
    value: *mut C,
    n_values: usize,
    default: R,
    get: fn(&mut dyn Slave, &[u32], &mut [R]) -> Status,
    convert: fn(R) -> C,
) -> FmiStatus {
    unsafe {
        with_handle(c, call, |h| {
            let (vrs, out) = match output_arrays(h, call, (vr, nvr), value, n_values) {
                Ok(arrays) => arrays,
                Err(s) => return s,
            };
            let done = with_buffer(nvr, default, |buffer: &mut [R]| {
                let status = get(h.instance.as_mut(), vrs, buffer);
                if status <= Status::Warning {
                    for (o, &v) in out.iter_mut().zip(buffer.iter()) {
                        *o = convert(v);
                    }
                }
                status
            });
            done.unwrap_or_else(|why| h.instance.report_error(format!("{call}: {why}")))
        })
    }
}

/// A setter: the arrays checked, then `set` (the instance's setter, or [`set_booleans`]) on them.
///
/// # Safety
/// The standard's contract: `vr` holds `nvr` references and `value` `n_values` values.
pub(super) unsafe fn set_values<C>(
    c: *mut c_void,
    call: &str,
    vr: *const u32,
    nvr: usize,
    value: *const C,
    n_values: usize,
    set: fn(&mut dyn Slave, &[u32], &[C]) -> Status,
) -> FmiStatus {
    unsafe {
        with_handle(c, call, |h| {
            let (vrs, values) = match input_arrays(h, call, (vr, nvr), value, n_values) {
                Ok(arrays) => arrays,
                Err(s) => return s,
            };
            set(h.instance.as_mut(), vrs, values)
        })
    }
}

/// The setter of Booleans, for `set_values`, whatever their C type: any value but 0 is
/// true.
pub(super) fn set_booleans<C: Copy + Default + PartialEq>(
    instance: &mut dyn Slave,
    vrs: &[u32],
    values: &[C],
) -> Status {
    let values: Vec<bool> = values.iter().map(|&v| v != C::default()).collect();
    instance.set_boolean(vrs, &values)
}

/// The strings of `vr`, valid until the next call on the instance.
///
/// # Safety
/// As [`get_values`].
pub(super) unsafe fn get_strings(
    c: *mut c_void,
    call: &str,
    vr: *const u32,
    nvr: usize,
    value: *mut *const c_char,
    n_values: usize,
) -> FmiStatus {
    unsafe {
        with_handle(c, call, |h| {
            let (vrs, out) = match output_arrays(h, call, (vr, nvr), value, n_values) {
                Ok(arrays) => arrays,
                Err(s) => return s,
            };
            match h.instance.get_string(vrs) {
                Ok(strings) => {
                    h.strings = strings.iter().map(|s| c_string(s)).collect();
                    for (o, s) in out.iter_mut().zip(&h.strings) {
                        *o = s.as_ptr();
                    }
                    Status::Ok
                }
                Err(status) => status,
            }
        })
    }
}

/// # Safety
/// As [`set_values`]; each string is NULL (refused) or NUL-terminated.
pub(super) unsafe fn set_strings(
    c: *mut c_void,
    call: &str,
    vr: *const u32,
    nvr: usize,
    value: *const *const c_char,
    n_values: usize,
) -> FmiStatus {
    unsafe {
        with_handle(c, call, |h| {
            let (vrs, values) = match input_arrays(h, call, (vr, nvr), value, n_values) {
                Ok(arrays) => arrays,
                Err(s) => return s,
            };
            let mut strings = match room(nvr) {
                Ok(strings) => strings,
                Err(why) => return h.instance.report_error(format!("{call}: {why}")),
            };
            for &p in values {
                if p.is_null() {
                    return null_argument(h, call, "a string in value[]");
                }
                // SAFETY: a non-NULL C string from the master.
                strings.push(CStr::from_ptr(p));
            }
            h.instance.set_string(vrs, &strings)
        })
    }
}

/// A function for a capability the model description does not claim: an error that
/// says so.
///
/// # Safety
/// `c` is any pointer.
pub(super) unsafe fn not_provided(c: *mut c_void, call: &str, why: &str) -> FmiStatus {
    unsafe { with_handle(c, call, |h| h.instance.not_provided(call, why)) }
}

/// A C string argument of `call` as UTF-8, `None` if NULL.
///
/// # Safety
/// `p` is NULL or a NUL-terminated string.
pub(super) unsafe fn utf8<'a>(
    p: *const c_char,
    call: &str,
    argument: &str,
) -> Result<Option<&'a str>, String> {
    if p.is_null() {
        return Ok(None);
    }
    // SAFETY: a non-NULL C string from the master.
    let text = unsafe { CStr::from_ptr(p) };
    text.to_str()
        .map(Some)
        .map_err(|_| format!("{call}: {argument} is not UTF-8"))
}

/// The instantiation both standards share: the instance that `make` builds, registered
/// as live and returned as the master's pointer; or NULL, with why sent to the master's
/// logger, when the name is missing or `make` fails.
///
/// # Safety
/// `instance_name` is NULL or a NUL-terminated string; `logger` and `environment` are the
/// master's.
pub(super) unsafe fn register(
    call: &str,
    logger: Callback,
    environment: *mut c_void,
    instance_name: *const c_char,
    early_return_allowed: bool,
    make: impl FnOnce() -> Result<Box<dyn Slave>, String>,
) -> *mut c_void {
    let _environment = DefaultFloatingPoint::enter();
    let name_c = if instance_name.is_null() {
        CString::default()
    } else {
        // SAFETY: a non-NULL C string from the master.
        unsafe { CStr::from_ptr(instance_name) }.to_owned()
    };
    let fail = |message: String| {
        let record = LogRecord {
            status: Status::Error,
            category: "logStatusError",
            message,
        };
        // SAFETY: logger and environment come from the master.
        unsafe { send(logger, environment, &name_c, &record) };
        std::ptr::null_mut()
    };
    let result = catch_unwind(AssertUnwindSafe(|| -> Result<Entry, String> {
        // SAFETY: as the function's contract says.
        let name = unsafe { utf8(instance_name, call, "instanceName") }?
            .ok_or_else(|| format!("{call}: instanceName is NULL"))?;
        let instance = make()?;
        Ok(Entry {
            busy: AtomicBool::new(false),
            logger: Logger {
                callback: logger,
                environment,
                name: c_string(name),
            },
            handle: UnsafeCell::new(Handle {
                instance,
                strings: Vec::new(),
                states: HashSet::new(),
                early_return_allowed,
            }),
        })
    }));
    match result {
        Ok(Ok(entry)) => {
            let ptr = Box::into_raw(Box::new(entry));
            live().push(ptr as usize);
            ptr.cast()
        }
        Ok(Err(message)) => fail(message),
        Err(_) => fail(format!("{call}: internal error")),
    }
}

// ---------------------------------------------------------------------------------
// FMU states: boxes of the instance's `SavedState`, registered with it, so that a
// pointer the instance did not make (or has freed) is refused instead of used.
// ---------------------------------------------------------------------------------

fn registered(h: &Handle, state: *mut c_void) -> bool {
    !state.is_null() && h.states.contains(&(state as usize))
}

/// Stores `core` in `*slot`: overwrites a state of this instance, or makes a new one.
unsafe fn store_state(h: &mut Handle, slot: *mut *mut c_void, core: SavedState) {
    // SAFETY: `slot` is non-NULL (checked by callers).
    let current = unsafe { *slot };
    if registered(h, current) {
        // SAFETY: registered states are live Box<SavedState> of this instance.
        unsafe { *(current as *mut SavedState) = core };
    } else {
        let ptr = Box::into_raw(Box::new(core)).cast::<c_void>();
        h.states.insert(ptr as usize);
        // SAFETY: as above.
        unsafe { *slot = ptr };
    }
}

fn foreign_state(h: &mut Handle, call: &str) -> Status {
    h.instance.report_error(format!(
        "{call}: the FMU state pointer was not created by this instance (or was freed)"
    ))
}

/// # Safety
/// The standard's contract for its GetFMUstate.
pub(super) unsafe fn get_state(c: *mut c_void, call: &str, state: *mut *mut c_void) -> FmiStatus {
    unsafe {
        with_handle(c, call, |h| {
            if state.is_null() {
                return null_argument(h, call, "FMUstate");
            }
            let core = h.instance.get_state();
            store_state(h, state, core);
            Status::Ok
        })
    }
}

/// # Safety
/// The standard's contract for its SetFMUstate.
pub(super) unsafe fn set_state(c: *mut c_void, call: &str, state: *mut c_void) -> FmiStatus {
    unsafe {
        with_handle(c, call, |h| {
            if !registered(h, state) {
                return foreign_state(h, call);
            }
            // SAFETY: a registered state of this instance.
            let core = &*(state as *const SavedState);
            h.instance.set_state(core)
        })
    }
}

/// # Safety
/// The standard's contract for its FreeFMUstate.
pub(super) unsafe fn free_state(c: *mut c_void, call: &str, state: *mut *mut c_void) -> FmiStatus {
    unsafe {
        with_handle(c, call, |h| {
            if state.is_null() {
                return null_argument(h, call, "FMUstate");
            }
            let current = *state;
            if current.is_null() {
                return Status::Ok;
            }
            if !h.states.remove(&(current as usize)) {
                return foreign_state(h, call);
            }
            // SAFETY: it was registered, hence a Box<SavedState> made here.
            drop(Box::from_raw(current as *mut SavedState));
            *state = std::ptr::null_mut();
            Status::Ok
        })
    }
}

/// # Safety
/// The standard's contract for its SerializedFMUstateSize.
pub(super) unsafe fn serialized_size(
    c: *mut c_void,
    call: &str,
    state: *mut c_void,
    size: *mut usize,
) -> FmiStatus {
    unsafe {
        with_handle(c, call, |h| {
            if size.is_null() {
                return null_argument(h, call, "size");
            }
            if !registered(h, state) {
                return foreign_state(h, call);
            }
            // SAFETY: a registered state of this instance.
            match h.instance.serialize(&*(state as *const SavedState)) {
                Ok(data) => {
                    *size = data.len();
                    Status::Ok
                }
                Err(status) => status,
            }
        })
    }
}

/// # Safety
/// The standard's contract for its SerializeFMUstate: `bytes` has room for `size`.
pub(super) unsafe fn serialize(
    c: *mut c_void,
    call: &str,
    size_call: &str,
    state: *mut c_void,
    bytes: *mut u8,
    size: usize,
) -> FmiStatus {
    unsafe {
        with_handle(c, call, |h| {
            if !registered(h, state) {
                return foreign_state(h, call);
            }
            // SAFETY: a registered state of this instance.
            let data = match h.instance.serialize(&*(state as *const SavedState)) {
                Ok(data) => data,
                Err(status) => return status,
            };
            if size < data.len() {
                return h.instance.report_error(format!(
                    "{call}: buffer of {size} bytes given, the state needs {} ({size_call})",
                    data.len()
                ));
            }
            let out = match array_mut(bytes, data.len()) {
                Ok(out) => out,
                Err(fault) => return bad_argument(h, call, "serializedState[]", fault),
            };
            out.copy_from_slice(&data);
            Status::Ok
        })
    }
}

/// # Safety
/// The standard's contract for its DeSerializeFMUstate: `bytes` holds `size` bytes.
pub(super) unsafe fn deserialize(
    c: *mut c_void,
    call: &str,
    bytes: *const u8,
    size: usize,
    state: *mut *mut c_void,
) -> FmiStatus {
    unsafe {
        with_handle(c, call, |h| {
            if state.is_null() {
                return null_argument(h, call, "FMUstate");
            }
            let data = match array(bytes, size) {
                Ok(data) => data,
                Err(fault) => return bad_argument(h, call, "serializedState[]", fault),
            };
            match h.instance.deserialize(data) {
                Ok(core) => {
                    store_state(h, state, core);
                    Status::Ok
                }
                Err(status) => status,
            }
        })
    }
}
