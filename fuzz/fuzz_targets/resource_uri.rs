//! The resource location (`fmi2Instantiate`'s fmuResourceLocation) and the
//! `contact_table` String parameter from outside: the input's first NUL splits it into
//! the URI and the parameter. The URI goes to `resource_folder` and to both FMUs'
//! fmi2Instantiate; the bogie FMU, given the parameter where it is not empty, is
//! initialised, which reads the table. Every call answers with a status or an error;
//! none may crash or panic.
#![no_main]

mod common;

use std::ffi::CString;

use common::*;
use cooperrider_bogie::fmi::description::{BOGIE, CAR_BODY};
use cooperrider_bogie::fmi::ffi::*;
use cooperrider_bogie::fmi::instance::resource_folder;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let (uri, table) = match data.iter().position(|&b| b == 0) {
        Some(at) => (&data[..at], &data[at + 1..]),
        None => (data, &[][..]),
    };
    if let Ok(text) = std::str::from_utf8(uri) {
        let _ = resource_folder(text);
    }
    let Ok(uri) = CString::new(uri) else {
        return;
    };
    let callbacks = callbacks();
    // SAFETY: the callbacks outlive each instance, freed below.
    unsafe {
        let car_body = instantiate(&CAR_BODY, &uri, &callbacks);
        if !car_body.is_null() {
            fmi2FreeInstance(car_body);
        }
        let c = instantiate(&BOGIE, &uri, &callbacks);
        if c.is_null() {
            return;
        }
        if let (false, Ok(table)) = (table.is_empty(), CString::new(table)) {
            let vr = [BOGIE
                .by_name("contact_table")
                .expect("contact_table")
                .value_reference];
            fmi2SetString(c, vr.as_ptr(), 1, [table.as_ptr()].as_ptr());
        }
        fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0);
        if fmi2EnterInitializationMode(c) == OK && fmi2ExitInitializationMode(c) == OK {
            fmi2DoStep(c, 0.0, 1e-3, 1);
        }
        fmi2FreeInstance(c);
    }
});
