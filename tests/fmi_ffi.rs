//! The FMI C ABI called from Rust, as a C master would: bad pointers and arguments are
//! errors, never crashes.

mod common;

use std::ffi::{c_void, CStr, CString};
use std::ptr::{null, null_mut};

use common::fmi::{callbacks, instantiate, resources, vr, ERROR, OK};
use cooperrider_bogie::fmi::description::BOGIE;
use cooperrider_bogie::fmi::ffi::*;
use cooperrider_bogie::fmi::instance::Phase;

#[test]
fn bad_component_pointers_and_arguments_are_errors() {
    let cb = callbacks();
    let fmu = instantiate(&cb);
    let c = fmu.c;
    let mut junk = [0u64; 16];
    let bogus = junk.as_mut_ptr() as *mut c_void;
    // SAFETY: the calls under test must cope with these pointers.
    unsafe {
        assert_eq!(fmi2DoStep(null_mut(), 0.0, 0.1, 0), ERROR);
        assert_eq!(fmi2DoStep(bogus, 0.0, 0.1, 0), ERROR);
        assert_eq!(fmi2Reset(bogus), ERROR);
        fmi2FreeInstance(bogus); // ignored
        fmi2FreeInstance(null_mut());
        let mut v = [0.0];
        assert_eq!(fmi2GetReal(c, null(), 1, v.as_mut_ptr()), ERROR);
        assert_eq!(fmi2SetReal(c, [vr("k1")].as_ptr(), 1, null()), ERROR);
        assert_eq!(fmi2SetReal(c, null(), 0, null()), OK, "nothing to set");
        assert_eq!(
            fmi2SetString(c, [vr("contact_table")].as_ptr(), 1, [null()].as_ptr()),
            ERROR
        );
        assert_eq!(fmi2SetDebugLogging(c, 1, 1, null()), ERROR);
        assert_eq!(fmi2GetFMUstate(c, null_mut()), ERROR);
        assert_eq!(
            fmi2SetFMUstate(c, bogus),
            ERROR,
            "a state not made by this instance"
        );
        let mut foreign = bogus;
        assert_eq!(fmi2FreeFMUstate(c, &mut foreign), ERROR);
        assert_eq!(fmi2DeSerializeFMUstate(c, null(), 10, &mut foreign), ERROR);
        let mut status = 0;
        assert_eq!(
            fmi2GetBooleanStatus(c, 99, &mut status),
            ERROR,
            "unknown status kind"
        );
        assert_eq!(
            phase_of(c),
            Some(Phase::Instantiated),
            "no error changed the state"
        );
        assert_eq!(CStr::from_ptr(fmi2GetVersion()).to_str().unwrap(), "2.0");
        assert_eq!(
            CStr::from_ptr(fmi2GetTypesPlatform()).to_str().unwrap(),
            "default"
        );
        fmi2FreeInstance(c);
        assert_eq!(fmi2DoStep(c, 0.0, 0.1, 0), ERROR, "a freed instance");
        assert_eq!(phase_of(c), None);
    }
}

/// A count gone below zero in the master (`(size_t)-1`) is refused before any array is
/// made of it: a slice longer than the address space is undefined behaviour, and a
/// buffer of that size would abort the process.
#[test]
fn a_count_no_array_can_have_is_an_error() {
    let cb = callbacks();
    let fmu = instantiate(&cb);
    let c = fmu.c;
    let huge = usize::MAX;
    let vrs = [vr("k1")];
    let mut reals = [0.0];
    let mut ints = [0];
    let mut strings = [null::<std::ffi::c_char>()];
    let table = c"x.dat";
    // SAFETY: the calls under test must refuse the count before using the arrays.
    unsafe {
        assert_eq!(
            fmi2GetReal(c, vrs.as_ptr(), huge, reals.as_mut_ptr()),
            ERROR
        );
        assert_eq!(
            fmi2GetInteger(c, vrs.as_ptr(), huge, ints.as_mut_ptr()),
            ERROR
        );
        assert_eq!(
            fmi2GetBoolean(c, vrs.as_ptr(), huge, ints.as_mut_ptr()),
            ERROR
        );
        assert_eq!(
            fmi2GetString(c, vrs.as_ptr(), huge, strings.as_mut_ptr()),
            ERROR
        );
        assert_eq!(fmi2SetReal(c, vrs.as_ptr(), huge, reals.as_ptr()), ERROR);
        assert_eq!(fmi2SetInteger(c, vrs.as_ptr(), huge, ints.as_ptr()), ERROR);
        assert_eq!(fmi2SetBoolean(c, vrs.as_ptr(), huge, ints.as_ptr()), ERROR);
        assert_eq!(
            fmi2SetString(
                c,
                [vr("contact_table")].as_ptr(),
                huge,
                [table.as_ptr()].as_ptr()
            ),
            ERROR
        );
        assert_eq!(
            fmi2SetRealInputDerivatives(c, [vr("V")].as_ptr(), huge, [1].as_ptr(), reals.as_ptr()),
            ERROR
        );
        assert_eq!(
            fmi2SetDebugLogging(c, 1, huge, [c"logAll".as_ptr()].as_ptr()),
            ERROR
        );
        let mut state = null_mut();
        assert_eq!(
            fmi2DeSerializeFMUstate(c, table.as_ptr(), huge, &mut state),
            ERROR
        );
        assert!(
            reals == [0.0] && ints == [0] && strings[0].is_null(),
            "nothing was written"
        );
        assert_eq!(
            phase_of(c),
            Some(Phase::Instantiated),
            "the instance lives on"
        );
        assert_eq!(fmi2SetReal(c, vrs.as_ptr(), 1, [1.9e6].as_ptr()), OK);
        fmi2FreeInstance(c);
    }
}

#[test]
fn instantiate_refuses_wrong_guid_type_and_null_arguments() {
    let cb = callbacks();
    let uri = CString::new(format!("file://{}", resources().display())).unwrap();
    let guid = CString::new(BOGIE.guid).unwrap();
    // SAFETY: the calls under test must cope with these arguments.
    unsafe {
        assert!(fmi2Instantiate(
            c"x".as_ptr(),
            1,
            c"{wrong}".as_ptr(),
            uri.as_ptr(),
            &cb,
            0,
            0
        )
        .is_null());
        assert!(
            fmi2Instantiate(c"x".as_ptr(), 0, guid.as_ptr(), uri.as_ptr(), &cb, 0, 0).is_null(),
            "Model Exchange"
        );
        assert!(fmi2Instantiate(null(), 1, guid.as_ptr(), uri.as_ptr(), &cb, 0, 0).is_null());
        assert!(fmi2Instantiate(c"x".as_ptr(), 1, null(), uri.as_ptr(), &cb, 0, 0).is_null());
        assert!(
            fmi2Instantiate(c"x".as_ptr(), 1, guid.as_ptr(), uri.as_ptr(), null(), 0, 0).is_null()
        );
        // A missing resource location is only an error once the shipped table is needed.
        let c = fmi2Instantiate(c"x".as_ptr(), 1, guid.as_ptr(), null(), &cb, 0, 0);
        assert!(!c.is_null());
        assert_eq!(fmi2EnterInitializationMode(c), OK);
        assert_eq!(fmi2ExitInitializationMode(c), ERROR);
        fmi2FreeInstance(c);
    }
}

#[test]
fn resource_locations_in_every_spelling() {
    use cooperrider_bogie::fmi::instance::resource_folder;
    for uri in [
        "file:///tmp/a b/resources",
        "file:/tmp/a%20b/resources",
        "file:///tmp/a%20b/resources/",
    ] {
        let path = resource_folder(uri).unwrap();
        assert!(
            path.starts_with("/tmp/a b/resources"),
            "{uri} -> {}",
            path.display()
        );
    }
    assert!(resource_folder("http://example.invalid/x").is_err());
    assert!(resource_folder("not a uri").is_err());
}

/// One binary, two FMUs: the car body's GUID instantiates the car body, beside a bogie in
/// the same process; a state made by one instance is refused by the other, and the bytes
/// of one model's state are refused by the other model, by name.
#[test]
fn the_car_body_and_the_bogie_live_in_one_binary() {
    use cooperrider_bogie::fmi::description::CAR_BODY;
    let cb = callbacks();
    let bogie = instantiate(&cb);
    let guid = CString::new(CAR_BODY.guid).unwrap();
    let car_body_vr = |name: &str| CAR_BODY.by_name(name).unwrap().value_reference;
    // SAFETY: valid arguments, and the calls under test must cope with foreign states.
    unsafe {
        let body = fmi2Instantiate(c"body".as_ptr(), 1, guid.as_ptr(), null(), &cb, 0, 0);
        assert!(!body.is_null(), "the car body needs no resources");
        assert_eq!(fmi2SetupExperiment(body, 0, 0.0, 0.0, 0, 0.0), OK);
        assert_eq!(fmi2EnterInitializationMode(body), OK);
        assert_eq!(fmi2ExitInitializationMode(body), OK);
        let force = [2.0e4];
        assert_eq!(
            fmi2SetReal(
                body,
                [car_body_vr("leading.F_z")].as_ptr(),
                1,
                force.as_ptr()
            ),
            OK
        );
        assert_eq!(fmi2DoStep(body, 0.0, 0.1, 1), OK);
        let mut z = [0.0];
        assert_eq!(
            fmi2GetReal(
                body,
                [car_body_vr("centre_of_mass.z")].as_ptr(),
                1,
                z.as_mut_ptr()
            ),
            OK
        );
        let expected = 2.0e4 / 44_388.0 * 0.1 * 0.1 / 2.0; // F/m h²/2
        assert!(
            (z[0] - expected).abs() <= 1e-15 * expected,
            "{} against {expected}",
            z[0]
        );
        // The bogie's state is not the car body's, as a pointer or as bytes.
        let mut state: Fmi2FmuState = null_mut();
        assert_eq!(fmi2GetFMUstate(bogie.c, &mut state), OK);
        assert_eq!(fmi2SetFMUstate(body, state), ERROR);
        let mut size = 0usize;
        assert_eq!(fmi2SerializedFMUstateSize(bogie.c, state, &mut size), OK);
        let mut bytes = vec![0 as std::ffi::c_char; size];
        assert_eq!(
            fmi2SerializeFMUstate(bogie.c, state, bytes.as_mut_ptr(), size),
            OK
        );
        let mut decoded: Fmi2FmuState = null_mut();
        assert_eq!(
            fmi2DeSerializeFMUstate(body, bytes.as_ptr(), size, &mut decoded),
            ERROR
        );
        assert!(decoded.is_null());
        assert_eq!(fmi2FreeFMUstate(bogie.c, &mut state), OK);
        assert_eq!(
            phase_of(body),
            Some(Phase::StepComplete),
            "refusals change nothing"
        );
        fmi2FreeInstance(body);
        fmi2FreeInstance(bogie.c);
    }
}

/// The getters copy into the master's array only on success: a call that names one
/// value reference that does not exist leaves every value as it was, whatever the
/// number of values (held on the stack up to 256, beyond on the heap); a call with
/// more values than that reads each correctly.
#[test]
fn failed_getters_leave_the_masters_array_as_it_was() {
    let cb = callbacks();
    let fmu = instantiate(&cb);
    let c = fmu.c;
    let k1 = vr("k1");
    let budget = BOGIE.by_name("max_internal_steps").unwrap().value_reference;
    let contact = BOGIE.by_name("contact_forces").unwrap().value_reference;
    // SAFETY: a live component and arrays of the lengths passed.
    unsafe {
        assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), OK);
        assert_eq!(fmi2EnterInitializationMode(c), OK);
        for n in [1, 4, 256, 257, 600] {
            // Every value reference k1's, the last one unknown.
            let mut vrs = vec![k1; n];
            let mut reals = vec![-7.0; n];
            assert_eq!(fmi2GetReal(c, vrs.as_ptr(), n, reals.as_mut_ptr()), OK);
            assert!(reals.iter().all(|&v| v == 1.823e6), "{n} values of k1");
            vrs[n - 1] = 999_999;
            let mut reals = vec![-7.0; n];
            assert_eq!(fmi2GetReal(c, vrs.as_ptr(), n, reals.as_mut_ptr()), ERROR);
            assert!(reals.iter().all(|&v| v == -7.0), "{n} Reals, one unknown");

            let mut vrs = vec![budget; n];
            let mut integers = vec![-7; n];
            assert_eq!(
                fmi2GetInteger(c, vrs.as_ptr(), n, integers.as_mut_ptr()),
                OK
            );
            assert!(integers.iter().all(|&v| v == 500_000), "{n} budgets");
            vrs[n - 1] = 999_999;
            let mut integers = vec![-7; n];
            assert_eq!(
                fmi2GetInteger(c, vrs.as_ptr(), n, integers.as_mut_ptr()),
                ERROR
            );
            assert!(
                integers.iter().all(|&v| v == -7),
                "{n} Integers, one unknown"
            );

            let mut vrs = vec![contact; n];
            let mut booleans = vec![7; n];
            assert_eq!(
                fmi2GetBoolean(c, vrs.as_ptr(), n, booleans.as_mut_ptr()),
                OK
            );
            assert!(booleans.iter().all(|&v| v == 1), "{n} contact_forces");
            vrs[n - 1] = 999_999;
            let mut booleans = vec![7; n];
            assert_eq!(
                fmi2GetBoolean(c, vrs.as_ptr(), n, booleans.as_mut_ptr()),
                ERROR
            );
            assert!(
                booleans.iter().all(|&v| v == 7),
                "{n} Booleans, one unknown"
            );
        }
        fmi2FreeInstance(c);
    }
}

/// The wheel contacts' outputs are computed only when a call reads one of them: a call
/// for the car body's loads alone, then one for a contact quantity, then one for all
/// give every value bit for bit as a twin instance's single call for all, in either
/// order, step after step.
#[test]
fn contact_outputs_computed_on_demand_agree_with_one_call_for_all() {
    use cooperrider_bogie::fmi::description::{Causality, Kind};
    let cb = callbacks();
    let (one_call, by_parts) = (instantiate(&cb), instantiate(&cb));
    let outputs: Vec<u32> = BOGIE
        .variables
        .iter()
        .filter(|v| v.kind == Kind::Real && v.causality == Causality::Output)
        .map(|v| v.value_reference)
        .collect();
    let index = |name: &str| {
        let vr = vr(name);
        outputs.iter().position(|&o| o == vr).unwrap()
    };
    let loads = [
        "car_body.F_y",
        "car_body.F_z",
        "car_body.M_z",
        "car_body.M_x",
    ];
    let contacts = ["front.left.N_z", "rear.right.Y_over_Q", "front.sum_Y"];
    let read_vrs = |c: Fmi2Component, vrs: &[u32]| {
        let mut values = vec![f64::NAN; vrs.len()];
        // SAFETY: a live component and arrays of the lengths passed.
        let status = unsafe { fmi2GetReal(c, vrs.as_ptr(), vrs.len(), values.as_mut_ptr()) };
        assert_eq!(status, OK, "{vrs:?}");
        values
    };
    let read = |c: Fmi2Component, names: &[&str]| {
        read_vrs(c, &names.iter().map(|n| vr(n)).collect::<Vec<_>>())
    };
    // SAFETY: live components and arrays of the lengths passed.
    unsafe {
        for c in [one_call.c, by_parts.c] {
            assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), OK);
            // A lateral start, so that the contact quantities move.
            let y0 = [5e-4];
            assert_eq!(
                fmi2SetReal(c, [vr("front.y_start")].as_ptr(), 1, y0.as_ptr()),
                OK
            );
            assert_eq!(fmi2EnterInitializationMode(c), OK);
            assert_eq!(fmi2ExitInitializationMode(c), OK);
        }
        let mut moved = false;
        for k in 0..6 {
            for c in [one_call.c, by_parts.c] {
                assert_eq!(fmi2DoStep(c, k as f64 * 0.01, 0.01, 1), OK);
            }
            let all = read_vrs(one_call.c, &outputs);
            let expect = |names: &[&str], got: &[f64]| {
                for (name, value) in names.iter().zip(got) {
                    assert_eq!(
                        value.to_bits(),
                        all[index(name)].to_bits(),
                        "{name} at step {k}"
                    );
                }
            };
            // Even steps: the loads first; odd steps: a contact quantity first.
            let order = if k % 2 == 0 {
                [&loads[..], &contacts[..]]
            } else {
                [&contacts[..], &loads[..]]
            };
            for names in order {
                expect(names, &read(by_parts.c, names));
            }
            let parts_all = read_vrs(by_parts.c, &outputs);
            assert_eq!(
                parts_all.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
                all.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
                "step {k}"
            );
            moved |= all[index("front.left.N_z")] != 0.0 && all[index("front.sum_Y")] != 0.0;
        }
        assert!(moved, "the contact quantities were never non-zero");
        fmi2FreeInstance(one_call.c);
        fmi2FreeInstance(by_parts.c);
    }
}

/// The master's floating-point environment (x86-64's MXCSR), for the test of a master that
/// runs in its own.
#[cfg(target_arch = "x86_64")]
mod master_environment {
    use std::arch::asm;

    /// Traps on invalid operations, division by zero and overflow (their mask bits 7, 9
    /// and 10 clear), rounding upward, flush-to-zero, denormals-are-zero, and an inexact
    /// flag of the master's own raised.
    pub const TRAPS_UPWARD_FLUSHING: u32 = 0x1900 | 0x4000 | 0x8000 | 0x0040 | 0x0020;
    pub const DEFAULT: u32 = 0x1F80;

    pub fn read() -> u32 {
        let mut value: u32 = 0;
        // SAFETY: stmxcsr stores the register into the u32 it is given.
        unsafe { asm!("stmxcsr [{}]", in(reg) &mut value, options(nostack)) };
        value
    }

    pub fn write(value: u32) {
        // SAFETY: both values above are valid MXCSR contents.
        unsafe { asm!("ldmxcsr [{}]", in(reg) &value, options(nostack, readonly)) };
    }

    /// `call` entered in `environment`; asserts that it is what the call leaves, and
    /// comes back to the default for the test's own code.
    pub fn within<R>(environment: u32, call: impl FnOnce() -> R) -> R {
        write(environment);
        let result = call();
        let after = read();
        write(DEFAULT);
        assert_eq!(after, environment, "MXCSR after the call: {after:#x}");
        result
    }
}

/// Under traps a lane's arithmetic for a lifted wheel (0/0, then a select) would end the
/// master's process with SIGFPE, on the project's table at 135 m/s within 0.2 s; under
/// upward rounding and flush-to-zero the results would drift from the engine's.
#[cfg(target_arch = "x86_64")]
#[test]
fn calls_run_in_the_default_floating_point_environment_whatever_the_masters() {
    use master_environment::{within, DEFAULT, TRAPS_UPWARD_FLUSHING};
    let table = CString::new(common::project_table_path().to_str().unwrap()).unwrap();
    let names: Vec<String> = ["front", "rear", "frame"]
        .iter()
        .flat_map(|body| {
            [
                "y", "y_dot", "z", "z_dot", "psi", "psi_dot", "phi", "phi_dot",
            ]
            .iter()
            .map(move |q| format!("{body}.{q}"))
        })
        .chain(
            [
                "front.beta_dot",
                "rear.beta_dot",
                "front.left.qpen",
                "rear.right.xi_y",
            ]
            .map(String::from),
        )
        .collect();
    let outputs: Vec<u32> = names.iter().map(|n| vr(n)).collect();
    let run = |environment: u32| -> Vec<f64> {
        let fmu = within(environment, || instantiate(&callbacks()));
        let c = fmu.c;
        let mut samples = Vec::new();
        // SAFETY: a live instance, valid arrays.
        unsafe {
            let call = |f: &dyn Fn() -> i32| within(environment, f);
            assert_eq!(
                call(&|| fmi2SetString(
                    c,
                    [vr("contact_table")].as_ptr(),
                    1,
                    [table.as_ptr()].as_ptr()
                )),
                OK
            );
            assert_eq!(call(&|| fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0)), OK);
            assert_eq!(call(&|| fmi2EnterInitializationMode(c)), OK);
            assert_eq!(call(&|| fmi2ExitInitializationMode(c)), OK);
            for k in 0..50 {
                // Reckoned outside the calls: the test's own arithmetic raises flags too.
                let t = k as f64 * 0.01;
                assert_eq!(call(&|| fmi2DoStep(c, t, 0.01, 1)), OK);
                let mut values = vec![0.0; outputs.len()];
                let into = values.as_mut_ptr();
                assert_eq!(
                    call(&|| fmi2GetReal(c, outputs.as_ptr(), outputs.len(), into)),
                    OK
                );
                samples.extend(values);
            }
            within(environment, || fmi2FreeInstance(c));
        }
        samples
    };
    // The synthetic table of the instances' resources is written (and its figures
    // formatted) before any call runs within an environment.
    resources();
    let default = run(DEFAULT);
    let masters = run(TRAPS_UPWARD_FLUSHING);
    assert!(default.iter().all(|v| v.is_finite()));
    // The bogie moves: the front wheelset's lateral displacement of the last sample is
    // not its first's (the comparison below is of a run, not of a state at rest).
    let front_y: Vec<f64> = default.iter().step_by(names.len()).copied().collect();
    assert!(
        (front_y[front_y.len() - 1] - front_y[0]).abs() > 1e-6,
        "{front_y:?}"
    );
    assert!(
        default
            .iter()
            .map(|v| v.to_bits())
            .eq(masters.iter().map(|v| v.to_bits())),
        "the master's environment changed the results"
    );
}
