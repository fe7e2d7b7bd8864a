//! Any sequence of FMI 3.0 calls with any arguments, through the C ABI, as
//! `calling_sequence` does for FMI 2.0: the input is decoded into at most 64 calls on up
//! to two instances of either FMU (with or without early return), their value references
//! from the model description or raw, their numbers awkward or raw, `nValues` right or
//! wrong, Booleans any byte; also the types no variable has, and FMI 2.0 functions on an
//! FMI 3.0 instance. Every call answers with a status; none may crash, panic, hang or
//! leak past its instance.
#![no_main]

mod common;

use std::ffi::{c_char, CString};
use std::ptr::{null, null_mut};

use common::*;
use cooperrider_bogie::fmi::description::{Kind, ModelDescription, BOGIE, CAR_BODY};
use cooperrider_bogie::fmi::ffi::fmi3::*;
use cooperrider_bogie::fmi::ffi::{fmi2DoStep, fmi2GetReal};
use libfuzzer_sys::fuzz_target;

struct Instance {
    c: Fmi3Instance,
    model: &'static ModelDescription,
    time: f64,
    states: Vec<Fmi3FmuState>,
}

/// The resources folder of `small_resources_uri`, as FMI 3.0's path.
fn small_resources_path() -> CString {
    let uri = small_resources_uri();
    let text = uri.to_str().unwrap_or_default();
    CString::new(format!("{}/", text.trim_start_matches("file://"))).unwrap_or_default()
}

/// A count for the values of `n` references: mostly right, sometimes not.
fn n_values(input: &mut Bytes, n: usize) -> usize {
    match input.u8() {
        250 => 0,
        251 => n + 1,
        252 => usize::MAX,
        _ => n,
    }
}

/// # Safety
/// The instance's states are its own; it is not used afterwards.
unsafe fn serialized(c: Fmi3Instance, state: Fmi3FmuState) -> Option<Vec<u8>> {
    let mut size = 0usize;
    if unsafe { fmi3SerializedFMUStateSize(c, state, &mut size) } != OK {
        return None;
    }
    let mut bytes = vec![0u8; size];
    (unsafe { fmi3SerializeFMUState(c, state, bytes.as_mut_ptr(), size) } == OK).then_some(bytes)
}

fuzz_target!(|data: &[u8]| {
    let path = small_resources_path();
    let mut input = Bytes(data);
    let mut live: Vec<Instance> = Vec::new();
    for _ in 0..64 {
        if input.0.is_empty() {
            break;
        }
        let op = input.u8();
        if op % 16 == 0 || live.is_empty() {
            if live.len() < 2 {
                let model = if input.u8() & 1 == 0 {
                    &BOGIE
                } else {
                    &CAR_BODY
                };
                let token = CString::new(model.guid).unwrap_or_default();
                let early = input.u8() & 1;
                // SAFETY: valid C strings; no logger (NULL is allowed).
                let c = unsafe {
                    fmi3InstantiateCoSimulation(
                        c"fuzz".as_ptr(),
                        token.as_ptr(),
                        path.as_ptr(),
                        0,
                        0,
                        0,
                        early,
                        null(),
                        0,
                        null_mut(),
                        None,
                        null(),
                    )
                };
                if !c.is_null() {
                    if let Some(budget) = step_budget_reference(model) {
                        // SAFETY: a live instance; one value for one reference.
                        unsafe { fmi3SetInt32(c, [budget].as_ptr(), 1, [STEP_BUDGET].as_ptr(), 1) };
                    }
                    live.push(Instance {
                        c,
                        model,
                        time: 0.0,
                        states: Vec::new(),
                    });
                }
            }
            continue;
        }
        let which = usize::from(input.u8()) % live.len();
        let i = &mut live[which];
        let (c, model) = (i.c, i.model);
        // SAFETY: `c` is a live instance of `model`; every array passed holds at least
        // the count passed with it, except where `n_values` claims more on purpose (the
        // FMU refuses a count that differs from nvr before it reads the array); the states
        // are the instance's own.
        unsafe {
            match op % 16 {
                1 => {
                    let tolerance = input.f64();
                    let defined = input.u8();
                    let start = input.f64();
                    let stop = input.f64();
                    fmi3EnterInitializationMode(c, defined, tolerance, start, input.u8(), stop);
                }
                2 => {
                    fmi3ExitInitializationMode(c);
                }
                3 => {
                    let vr = [input.vr(model, Kind::Real)];
                    let value = [input.f64()];
                    let n = n_values(&mut input, 1);
                    fmi3SetFloat64(c, vr.as_ptr(), 1, value.as_ptr(), n.min(1));
                    if n != 1 {
                        let mut out = [0.0; 2];
                        fmi3GetFloat64(c, vr.as_ptr(), 1, out.as_mut_ptr(), n);
                    }
                }
                4 => {
                    let vrs: Vec<u32> = model
                        .variables
                        .iter()
                        .filter(|v| v.kind == Kind::Real)
                        .map(|v| v.value_reference)
                        .collect();
                    let mut values = vec![0.0; vrs.len()];
                    fmi3GetFloat64(c, vrs.as_ptr(), vrs.len(), values.as_mut_ptr(), vrs.len());
                    let vr = [input.vr(model, Kind::Integer)];
                    let mut value = [0i32];
                    fmi3GetInt32(c, vr.as_ptr(), 1, value.as_mut_ptr(), 1);
                }
                5 => {
                    let vr = [input.vr(model, Kind::Integer)];
                    let value = [within_budget(model, vr[0], input.u32() as i32)];
                    fmi3SetInt32(c, vr.as_ptr(), 1, value.as_ptr(), 1);
                    let vr = [input.vr(model, Kind::Boolean)];
                    let value = [input.u8()];
                    fmi3SetBoolean(c, vr.as_ptr(), 1, value.as_ptr(), 1);
                    let mut out = [7u8];
                    fmi3GetBoolean(c, vr.as_ptr(), 1, out.as_mut_ptr(), 1);
                }
                6 => {
                    let vr = [input.vr(model, Kind::String)];
                    let text = input.text();
                    fmi3SetString(c, vr.as_ptr(), 1, [text.as_ptr()].as_ptr(), 1);
                    let mut value: [*const c_char; 1] = [null()];
                    fmi3GetString(c, vr.as_ptr(), 1, value.as_mut_ptr(), 1);
                }
                7 | 8 => {
                    let (at, h) = input.step(i.time);
                    let (mut event, mut terminate, mut early) = (0u8, 0u8, 0u8);
                    let mut last = 0.0;
                    let status = if input.u8() == 255 {
                        fmi3DoStep(c, at, h, 1, null_mut(), null_mut(), null_mut(), null_mut())
                    } else {
                        fmi3DoStep(
                            c,
                            at,
                            h,
                            1,
                            &mut event,
                            &mut terminate,
                            &mut early,
                            &mut last,
                        )
                    };
                    if status == OK {
                        i.time = last;
                    }
                }
                9 => {
                    let mut state: Fmi3FmuState = null_mut();
                    if fmi3GetFMUState(c, &mut state) == OK {
                        i.states.push(state);
                    }
                }
                10 => {
                    if let Some(&state) = i.states.last() {
                        fmi3SetFMUState(c, state);
                        if let Some(mut bytes) = serialized(c, state) {
                            if let (Some(at), flip) = (input.u8().checked_sub(200), input.u8()) {
                                let len = bytes.len().max(1);
                                if let Some(b) = bytes.get_mut(usize::from(at) * len / 56) {
                                    *b ^= flip;
                                }
                            }
                            let mut copy: Fmi3FmuState = null_mut();
                            if fmi3DeserializeFMUState(c, bytes.as_ptr(), bytes.len(), &mut copy)
                                == OK
                            {
                                fmi3FreeFMUState(c, &mut copy);
                            }
                        }
                    }
                }
                11 => {
                    fmi3Terminate(c);
                }
                12 => {
                    fmi3Reset(c);
                    i.time = 0.0;
                }
                13 => {
                    // The types no variable has: an empty call, and a value reference.
                    let vr = [input.u32()];
                    let nvr = usize::from(input.u8() & 1);
                    let mut bytes = [0u8; 8];
                    let out = bytes.as_mut_ptr();
                    fmi3GetInt8(c, vr.as_ptr(), nvr, out.cast(), nvr);
                    fmi3GetUInt64(c, vr.as_ptr(), nvr, out.cast(), nvr);
                    fmi3SetFloat32(c, vr.as_ptr(), nvr, out.cast_const().cast(), nvr);
                    fmi3GetClock(c, vr.as_ptr(), nvr, out);
                    let mut sizes = [0usize];
                    let mut binaries: [*const u8; 1] = [null()];
                    fmi3GetBinary(
                        c,
                        vr.as_ptr(),
                        nvr,
                        sizes.as_mut_ptr(),
                        binaries.as_mut_ptr(),
                        nvr,
                    );
                }
                14 => {
                    // Calls of a capability the FMU lacks, and FMI 2.0's on this instance.
                    fmi3EnterEventMode(c);
                    fmi3EnterStepMode(c);
                    let vr = [input.vr(model, Kind::Real)];
                    let mut out = [0.0];
                    fmi2GetReal(c, vr.as_ptr(), 1, out.as_mut_ptr());
                    fmi2DoStep(c, i.time, 1e-3, 1);
                }
                _ => {
                    let categories = [c"logAll".as_ptr(), c"logEvents".as_ptr()];
                    let n = usize::from(input.u8() % 3);
                    fmi3SetDebugLogging(c, input.u8(), n, categories.as_ptr());
                }
            }
        }
    }
    for i in live {
        // SAFETY: each instance freed once, its states with it.
        unsafe {
            for mut state in i.states {
                fmi3FreeFMUState(i.c, &mut state);
            }
            fmi3FreeInstance(i.c);
        }
    }
});
