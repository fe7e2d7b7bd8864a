//! The live instances. What an `fmi2Component` or `fmi3Instance` points to, the registry
//! that admits a pointer only while it is one of them, one call at a time per instance,
//! and the run of a call: in the default floating-point environment, a panic caught and
//! made an error, the instance's messages sent to the master's logger (FMI 2.0's as data
//! behind `"%s"`).

use std::cell::UnsafeCell;
use std::collections::HashSet;
use std::ffi::{c_char, c_int, c_void, CStr, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Mutex;

use super::{Fmi2CallbackLogger, Fmi2Component, Fmi2ComponentEnvironment, Fmi2Status};
use crate::fmi::float_env::DefaultFloatingPoint;
use crate::fmi::instance::{LogRecord, Slave, Standard, Status};

const ERROR: Fmi2Status = Status::Error as Fmi2Status;

/// `fmi3LogMessageCallback`: not variadic, and without the instance's name.
pub type Fmi3LogMessageCallback =
    Option<unsafe extern "C" fn(*mut c_void, c_int, *const c_char, *const c_char)>;

/// The master's logger, of either standard.
#[derive(Clone, Copy)]
pub(super) enum Callback {
    Fmi2(Fmi2CallbackLogger),
    Fmi3(Fmi3LogMessageCallback),
}

impl Callback {
    fn standard(self) -> Standard {
        match self {
            Self::Fmi2(_) => Standard::Fmi2,
            Self::Fmi3(_) => Standard::Fmi3,
        }
    }
}

/// Where an instance's messages go, fixed at instantiation: the master's logger, its
/// environment pointer and the instance's name.
#[derive(Clone)]
pub(super) struct Logger {
    pub(super) callback: Callback,
    pub(super) environment: Fmi2ComponentEnvironment,
    pub(super) name: CString,
}

impl Logger {
    fn send(&self, record: &LogRecord) {
        // SAFETY: the callback and environment are the ones the master gave us.
        unsafe { send(self.callback, self.environment, &self.name, record) };
    }
}

/// What an `fmi2Component` points to.
pub(super) struct Entry {
    /// Set while a call runs on the instance. FMI 2.0 admits one call at a time per
    /// instance; another call meanwhile (from a second thread, or from the master's
    /// logger while the instance logs) is refused instead of racing the first for the
    /// instance, or freeing it under the first's feet.
    pub(super) busy: AtomicBool,
    pub(super) logger: Logger,
    pub(super) handle: UnsafeCell<Handle>,
}

/// The instance and what the calls on it keep.
pub(super) struct Handle {
    pub(super) instance: Box<dyn Slave>,
    /// Strings handed out by the last fmi2GetString (valid until the next call).
    pub(super) strings: Vec<CString>,
    /// FMU states created for this instance and not yet freed.
    pub(super) states: HashSet<usize>,
    /// FMI 3.0's earlyReturnAllowed: fmi3DoStep may end a step early when the run ends
    /// within it (a wheel off the table).
    pub(super) early_return_allowed: bool,
}

/// Addresses of the live entries: a pointer that is not one of them is refused instead
/// of being dereferenced. A call marks its entry busy under this lock, and
/// fmi2FreeInstance frees only an entry that is not busy, under this lock too. A
/// constant static (no lazy allocation) whose buffer is freed when the last instance is:
/// a host that unloads the library after freeing its instances finds nothing of ours
/// left on its heap.
static LIVE: Mutex<Vec<usize>> = Mutex::new(Vec::new());

pub(super) fn live() -> std::sync::MutexGuard<'static, Vec<usize>> {
    LIVE.lock().unwrap_or_else(|e| e.into_inner())
}

/// Bytes the registry of live instances holds on the heap (0 when none is live).
pub fn registry_heap_bytes() -> usize {
    live().capacity() * std::mem::size_of::<usize>()
}

pub(super) fn c_string(text: &str) -> CString {
    CString::new(text.replace('\0', "\\0")).unwrap_or_default()
}

/// Sends one message through the master's logger: FMI 2.0's as data behind "%s".
pub(super) unsafe fn send(
    logger: Callback,
    environment: Fmi2ComponentEnvironment,
    name: &CStr,
    record: &LogRecord,
) {
    let category = c_string(record.category);
    let message = c_string(&record.message);
    match logger {
        Callback::Fmi2(Some(logger)) => {
            // SAFETY: the master promised a printf-like logger; every pointer passed is a
            // valid NUL-terminated string that outlives the call, and "%s" consumes
            // exactly one.
            unsafe {
                logger(
                    environment,
                    name.as_ptr(),
                    record.status as Fmi2Status,
                    category.as_ptr(),
                    c"%s".as_ptr(),
                    message.as_ptr(),
                );
            }
        }
        Callback::Fmi3(Some(logger)) => {
            // SAFETY: the master's logger, with valid NUL-terminated strings that outlive
            // the call.
            unsafe {
                logger(
                    environment,
                    record.status as c_int,
                    category.as_ptr(),
                    message.as_ptr(),
                );
            }
        }
        Callback::Fmi2(None) | Callback::Fmi3(None) => {}
    }
}

impl Handle {
    fn flush(&mut self, logger: &Logger) {
        for record in self.instance.take_records() {
            logger.send(&record);
        }
    }
}

/// Why an instance cannot be had for a call.
pub(super) enum Unavailable {
    /// NULL, never instantiated here, or freed.
    NotLive,
    /// Another call on it is running; its logger, to tell the master.
    Busy(Logger),
}

/// Marks the live entry behind `c` busy, and returns it.
///
/// # Safety
/// `c` is any pointer.
pub(super) unsafe fn occupy<'a>(c: Fmi2Component) -> Result<&'a Entry, Unavailable> {
    let live = live();
    if c.is_null() || !live.contains(&(c as usize)) {
        return Err(Unavailable::NotLive);
    }
    // SAFETY: `c` is a live entry made by fmi2Instantiate. It stays valid while the
    // registry's lock is held, and after that while it is busy: fmi2FreeInstance frees
    // no busy entry.
    let entry = unsafe { &*(c as *const Entry) };
    if entry.busy.swap(true, Ordering::Acquire) {
        // A copy: once the lock is released the other call may end and the entry be freed.
        return Err(Unavailable::Busy(entry.logger.clone()));
    }
    Ok(entry)
}

/// The master's message for a call refused because another runs on the instance.
pub(super) fn refuse_concurrent_call(logger: &Logger, call: &str, consequence: &str) {
    logger.send(&LogRecord {
        status: Status::Error,
        category: "logStatusError",
        message: format!(
            "{call}: refused{consequence}: another call on this instance is still running. \
             FMI {} admits one call at a time per instance: from one thread at a time, and \
             none from within the logger while the instance logs",
            match logger.callback.standard() {
                Standard::Fmi2 => "2.0",
                Standard::Fmi3 => "3.0",
            }
        ),
    });
}

/// Runs `body` on the instance behind `c`, catching panics and flushing the log. An
/// instance made by one standard's instantiation is driven by that standard's functions
/// only (`call` names the function, `fmi2…` or `fmi3…`).
pub(super) unsafe fn with_handle(
    c: Fmi2Component,
    call: &str,
    body: impl FnOnce(&mut Handle) -> Status,
) -> Fmi2Status {
    let _environment = DefaultFloatingPoint::enter();
    // SAFETY: any pointer may be passed to `occupy`.
    let entry = match unsafe { occupy(c) } {
        Ok(entry) => entry,
        Err(Unavailable::NotLive) => return ERROR,
        Err(Unavailable::Busy(logger)) => {
            refuse_concurrent_call(&logger, call, "");
            return ERROR;
        }
    };
    let standard = entry.logger.callback.standard();
    let called = if call.starts_with("fmi3") {
        Standard::Fmi3
    } else {
        Standard::Fmi2
    };
    if standard != called {
        entry.logger.send(&LogRecord {
            status: Status::Error,
            category: "logStatusError",
            message: format!(
                "{call}: the instance was made by {}, so it takes that standard's \
                 functions only",
                match standard {
                    Standard::Fmi2 => "fmi2Instantiate (FMI 2.0)",
                    Standard::Fmi3 => "fmi3InstantiateCoSimulation (FMI 3.0)",
                }
            ),
        });
        entry.busy.store(false, Ordering::Release);
        return ERROR;
    }
    // SAFETY: this call has marked the entry busy, so no other reference to the handle
    // exists until it clears the mark.
    let handle = unsafe { &mut *entry.handle.get() };
    let status = match catch_unwind(AssertUnwindSafe(|| body(&mut *handle))) {
        Ok(status) => status,
        Err(panic) => {
            let what = panic
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| panic.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown panic".to_string());
            let record = LogRecord {
                status: Status::Error,
                category: "logStatusError",
                message: format!("{call}: internal error ({what}); the instance must be reset"),
            };
            handle.instance.force_error();
            entry.logger.send(&record);
            Status::Error
        }
    };
    handle.flush(&entry.logger);
    // The last touch of the entry: from here it may be freed.
    entry.busy.store(false, Ordering::Release);
    status as Fmi2Status
}
