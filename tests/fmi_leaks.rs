//! Instantiating and freeing the FMU many times leaves no memory behind. Alone in its
//! test binary: the allocation counter must not see other tests' threads.

mod common;

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use common::fmi::{callbacks, instantiate, resources, run_a_little};
use cooperrider_bogie::fmi::ffi::{fmi2FreeInstance, registry_heap_bytes};

struct NetBytes;

thread_local! {
    static NET: Cell<isize> = const { Cell::new(0) };
}

fn count(bytes: isize) {
    NET.with(|n| n.set(n.get() + bytes));
}

fn net() -> isize {
    NET.with(|n| n.get())
}

unsafe impl GlobalAlloc for NetBytes {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count(layout.size() as isize);
        // SAFETY: forwarded to the system allocator.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        count(-(layout.size() as isize));
        // SAFETY: as above.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count(new_size as isize - layout.size() as isize);
        // SAFETY: as above.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static ALLOCATOR: NetBytes = NetBytes;

#[test]
fn instantiate_and_free_many_times_leaves_no_memory_behind() {
    let cb = callbacks();
    let uri = resources();
    // No warm-up: whatever the library keeps after its last instance is freed (a lazy
    // registry, a cache) is what a host that unloads it loses for good.
    let before = net();
    let first = instantiate(&cb);
    assert!(registry_heap_bytes() > 0);
    // SAFETY: a live component.
    unsafe {
        run_a_little(first.c);
        fmi2FreeInstance(first.c);
    }
    drop(first);
    assert_eq!(
        registry_heap_bytes(),
        0,
        "the registry is freed with its last instance"
    );
    let after_one = net();
    assert_eq!(
        after_one - before,
        0,
        "{} bytes left by one cycle",
        after_one - before
    );
    for _ in 0..300 {
        let fmu = instantiate(&cb);
        // SAFETY: a live component.
        unsafe {
            run_a_little(fmu.c);
            fmi2FreeInstance(fmu.c);
        }
    }
    let after = net();
    drop(uri);
    assert_eq!(
        after - before,
        0,
        "{} bytes left behind by 301 cycles",
        after - before
    );
}
