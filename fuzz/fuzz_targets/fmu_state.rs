//! FMU states from outside (`fmi2DeSerializeFMUstate`), through the C ABI, on a live
//! bogie FMU: the input's first byte chooses raw bytes (the rest of the input) or a
//! valid state (of a run at 40 m/s) damaged by the input's patches (3 bytes each:
//! offset, XOR mask) and cut to a length; a state the FMU accepts is set and stepped.
//! Every call answers with a status; none may crash or panic.
#![no_main]

mod common;

use std::cell::RefCell;
use std::ffi::c_char;
use std::ptr::null_mut;

use common::*;
use cooperrider_bogie::fmi::description::BOGIE;
use cooperrider_bogie::fmi::ffi::*;
use libfuzzer_sys::fuzz_target;

struct Live {
    c: Fmi2Component,
    /// The valid state's bytes and the state itself, to return to after each input.
    bytes: Vec<c_char>,
    base: Fmi2FmuState,
    _callbacks: Box<Fmi2CallbackFunctions>,
}

const TIME: f64 = 0.05;

fn live() -> Live {
    let callbacks = Box::new(callbacks());
    let uri = resources_uri();
    // SAFETY: the callbacks live as long as the instance (boxed, kept beside it).
    unsafe {
        let c = instantiate(&BOGIE, &uri, &callbacks);
        assert!(!c.is_null(), "the bogie FMU did not instantiate");
        let speed = [40.0];
        let vr = [BOGIE.by_name("V").expect("V").value_reference];
        assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), OK);
        assert_eq!(fmi2SetReal(c, vr.as_ptr(), 1, speed.as_ptr()), OK);
        assert_eq!(fmi2EnterInitializationMode(c), OK);
        assert_eq!(fmi2ExitInitializationMode(c), OK);
        for k in 0..5 {
            assert_eq!(fmi2DoStep(c, f64::from(k) * 0.01, 0.01, 1), OK);
        }
        let mut base: Fmi2FmuState = null_mut();
        assert_eq!(fmi2GetFMUstate(c, &mut base), OK);
        let bytes = serialize(c, base).expect("a serialized state");
        Live {
            c,
            bytes,
            base,
            _callbacks: callbacks,
        }
    }
}

thread_local! {
    static LIVE: RefCell<Option<Live>> = const { RefCell::new(None) };
}

fuzz_target!(|data: &[u8]| {
    let Some((&mode, rest)) = data.split_first() else {
        return;
    };
    LIVE.with(|cell| {
        let mut cell = cell.borrow_mut();
        let live = cell.get_or_insert_with(live);
        let bytes: Vec<c_char> = if mode & 1 == 0 {
            rest.iter().map(|&b| b as c_char).collect()
        } else {
            let mut bytes = live.bytes.clone();
            let (cut, patches) = rest.split_at(rest.len().min(2));
            for patch in patches.chunks_exact(3) {
                let at = usize::from(u16::from_le_bytes([patch[0], patch[1]])) % bytes.len();
                bytes[at] ^= patch[2] as c_char;
            }
            if let [a, b] = cut {
                let keep = usize::from(u16::from_le_bytes([*a, *b]));
                if mode & 2 != 0 && keep < bytes.len() {
                    bytes.truncate(keep);
                }
            }
            bytes
        };
        // SAFETY: a live instance; the state pointers are its own.
        unsafe {
            let c = live.c;
            let mut state: Fmi2FmuState = null_mut();
            if fmi2DeSerializeFMUstate(c, bytes.as_ptr(), bytes.len(), &mut state) == OK {
                if fmi2SetFMUstate(c, state) == OK {
                    fmi2DoStep(c, TIME, 1e-3, 1);
                    read_reals(c, &BOGIE);
                }
                fmi2FreeFMUstate(c, &mut state);
            }
            // A step that failed with Error leaves an instance that can only be freed
            // (FMI 2.0, 4.2.4): the next input gets a new one.
            if fmi2SetFMUstate(c, live.base) != OK {
                fmi2FreeInstance(c);
                *cell = None;
            }
        }
    });
});
