//! The master's arguments: a C array checked before it is used (not NULL, not longer
//! than memory), the getters' buffers on the stack or on a heap that may refuse, and the
//! error a bad argument makes.

use std::ffi::c_int;

use super::registry::Handle;
use crate::fmi::instance::{Status, StatusKind};

/// Why an argument of a call cannot be used.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum ArgumentFault {
    Null,
    /// An array of this many elements would not fit in the address space: a count gone
    /// negative in the master (`(size_t)-1`), not an array.
    TooLong(usize),
}

/// Whether `n` elements at `ptr` can be a C array: not NULL (unless empty), and no
/// longer than the address space, as slices require.
fn check_array<T>(ptr: *const T, n: usize) -> Result<(), ArgumentFault> {
    if n > 0 && ptr.is_null() {
        Err(ArgumentFault::Null)
    } else if n > isize::MAX as usize / std::mem::size_of::<T>().max(1) {
        Err(ArgumentFault::TooLong(n))
    } else {
        Ok(())
    }
}

/// A C array of `n` elements, or why it cannot be one: NULL, or longer than memory.
pub(super) unsafe fn array<'a, T>(ptr: *const T, n: usize) -> Result<&'a [T], ArgumentFault> {
    check_array(ptr, n)?;
    if n == 0 {
        return Ok(&[]);
    }
    // SAFETY: the master passes an array of n elements (FMI contract), checked above to
    // be non-NULL and to fit in the address space.
    Ok(unsafe { std::slice::from_raw_parts(ptr, n) })
}

pub(super) unsafe fn array_mut<'a, T>(ptr: *mut T, n: usize) -> Result<&'a mut [T], ArgumentFault> {
    check_array(ptr.cast_const(), n)?;
    if n == 0 {
        return Ok(&mut []);
    }
    // SAFETY: as for `array`; the master's array is writable (FMI contract).
    Ok(unsafe { std::slice::from_raw_parts_mut(ptr, n) })
}

pub(super) fn bad_argument(
    h: &mut Handle,
    call: &str,
    argument: &str,
    fault: ArgumentFault,
) -> Status {
    let message = match fault {
        ArgumentFault::Null => format!("{call}: argument {argument} is NULL"),
        ArgumentFault::TooLong(n) => format!(
            "{call}: argument {argument} of {n} elements cannot exist (more bytes than the \
             address space holds; a count gone below zero?)"
        ),
    };
    h.instance.report_error(message)
}

pub(super) fn null_argument(h: &mut Handle, call: &str, argument: &str) -> Status {
    bad_argument(h, call, argument, ArgumentFault::Null)
}

pub(super) fn status_kind(kind: c_int) -> Option<StatusKind> {
    Some(match kind {
        0 => StatusKind::DoStepStatus,
        1 => StatusKind::PendingStatus,
        2 => StatusKind::LastSuccessfulTime,
        3 => StatusKind::Terminated,
        _ => return None,
    })
}

/// Runs `body` on a buffer of `n` values, all `default`: on the stack up to
/// [`ON_STACK`] values, so that a master reading its outputs at every communication
/// step allocates nothing, and on the heap beyond; why not, where the heap has no room.
pub(super) fn with_buffer<T: Copy, R>(
    n: usize,
    default: T,
    body: impl FnOnce(&mut [T]) -> R,
) -> Result<R, String> {
    if n <= ON_STACK {
        let mut buffer = [default; ON_STACK];
        Ok(body(&mut buffer[..n]))
    } else {
        let mut buffer = room(n)?;
        buffer.resize(n, default);
        Ok(body(&mut buffer))
    }
}

/// An empty vector with room for `n` elements, or why the heap has none: a count a
/// master got wrong must not abort the process, as a failed allocation would.
pub(super) fn room<T>(n: usize) -> Result<Vec<T>, String> {
    let mut v = Vec::new();
    v.try_reserve_exact(n).map_err(|_| {
        format!(
            "no memory for {n} values ({e} bytes each)",
            e = std::mem::size_of::<T>()
        )
    })?;
    Ok(v)
}

/// Values a getter's buffer holds on the stack: more than either FMU has variables of
/// one type (2 KiB of Reals).
const ON_STACK: usize = 256;
