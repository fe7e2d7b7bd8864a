//! Any sequence of FMI calls with any arguments, through the C ABI (the Hypothesis
//! model of `tests/python/test_random_calls.py`, at libFuzzer's speed): the input is
//! decoded into at most 64 calls on up to two instances of either FMU, their value
//! references drawn from the model description or raw, their numbers from a list of
//! awkward values or raw bits. Every call answers with a status; none may crash, panic,
//! hang or leak past its instance.
#![no_main]

mod common;

use std::ffi::c_char;
use std::ptr::{null, null_mut};

use common::*;
use cooperrider_bogie::fmi::description::{Kind, ModelDescription, BOGIE, CAR_BODY};
use cooperrider_bogie::fmi::ffi::*;
use libfuzzer_sys::fuzz_target;

struct Instance {
    c: Fmi2Component,
    model: &'static ModelDescription,
    time: f64,
    states: Vec<Fmi2FmuState>,
}

fuzz_target!(|data: &[u8]| {
    let callbacks = callbacks();
    let uri = small_resources_uri();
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
                // SAFETY: the callbacks outlive every instance (freed below).
                let c = unsafe { instantiate(model, &uri, &callbacks) };
                if !c.is_null() {
                    if let Some(budget) = step_budget_reference(model) {
                        // SAFETY: a live instance; one value for one reference.
                        unsafe { fmi2SetInteger(c, [budget].as_ptr(), 1, [STEP_BUDGET].as_ptr()) };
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
        // SAFETY: `c` is a live instance of `model`; every pointer passed is valid
        // for the count passed with it; the states are the instance's own.
        unsafe {
            match op % 16 {
                1 => {
                    let tolerance = input.f64();
                    fmi2SetupExperiment(
                        c,
                        i32::from(input.u8() & 1),
                        tolerance,
                        input.f64(),
                        0,
                        0.0,
                    );
                }
                2 => {
                    fmi2EnterInitializationMode(c);
                }
                3 => {
                    fmi2ExitInitializationMode(c);
                }
                4 => {
                    let vr = [input.vr(model, Kind::Real)];
                    let value = [input.f64()];
                    fmi2SetReal(c, vr.as_ptr(), 1, value.as_ptr());
                }
                5 => {
                    read_reals(c, model);
                    let vr = [input.vr(model, Kind::Integer)];
                    let mut value = [0i32];
                    fmi2GetInteger(c, vr.as_ptr(), 1, value.as_mut_ptr());
                }
                6 => {
                    let vr = [input.vr(model, Kind::Integer)];
                    let value = [within_budget(model, vr[0], input.u32() as i32)];
                    fmi2SetInteger(c, vr.as_ptr(), 1, value.as_ptr());
                    let vr = [input.vr(model, Kind::Boolean)];
                    let value = [i32::from(input.u8() & 1)];
                    fmi2SetBoolean(c, vr.as_ptr(), 1, value.as_ptr());
                }
                7 => {
                    let vr = [input.vr(model, Kind::String)];
                    let text = input.text();
                    fmi2SetString(c, vr.as_ptr(), 1, [text.as_ptr()].as_ptr());
                }
                8 => {
                    let vr = [input.vr(model, Kind::String)];
                    let mut value: [*const c_char; 1] = [null()];
                    fmi2GetString(c, vr.as_ptr(), 1, value.as_mut_ptr());
                }
                9 | 10 => {
                    let (at, h) = input.step(i.time);
                    if fmi2DoStep(c, at, h, 1) == OK {
                        i.time = at + h;
                    }
                }
                11 => {
                    let mut state: Fmi2FmuState = null_mut();
                    if fmi2GetFMUstate(c, &mut state) == OK {
                        i.states.push(state);
                    }
                }
                12 => {
                    if let Some(&state) = i.states.last() {
                        fmi2SetFMUstate(c, state);
                        if let Some(bytes) = serialize(c, state) {
                            let mut copy: Fmi2FmuState = null_mut();
                            if fmi2DeSerializeFMUstate(c, bytes.as_ptr(), bytes.len(), &mut copy)
                                == OK
                            {
                                fmi2FreeFMUstate(c, &mut copy);
                            }
                        }
                    }
                }
                13 => {
                    fmi2Terminate(c);
                }
                14 => {
                    fmi2Reset(c);
                    i.time = 0.0;
                }
                _ => {
                    let vr = [input.vr(model, Kind::Real)];
                    let order = [input.u8() as i32 % 4];
                    let value = [input.f64()];
                    fmi2SetRealInputDerivatives(c, vr.as_ptr(), 1, order.as_ptr(), value.as_ptr());
                    let mut out = [0.0];
                    fmi2GetRealOutputDerivatives(
                        c,
                        vr.as_ptr(),
                        1,
                        order.as_ptr(),
                        out.as_mut_ptr(),
                    );
                    let mut status = 0;
                    fmi2GetStatus(c, 0, &mut status);
                    if input.u8() == 255 {
                        fmi2CancelStep(c);
                    }
                }
            }
        }
    }
    for i in live {
        // SAFETY: each instance freed once, its states with it.
        unsafe {
            for mut state in i.states {
                fmi2FreeFMUstate(i.c, &mut state);
            }
            fmi2FreeInstance(i.c);
        }
    }
});
