//! FMI helpers for the Rust tests of the C ABI.

use std::ffi::{c_char, CStr, CString};
use std::path::PathBuf;
use std::ptr::{null, null_mut};
use std::sync::OnceLock;

use cooperrider_bogie::fmi::description::BOGIE;
use cooperrider_bogie::fmi::ffi::*;

pub const OK: i32 = 0;
pub const ERROR: i32 = 3;

/// A resources folder holding a small synthetic table (never third-party data). Written
/// once per test process, and by a rename, so that no FMU of a test running beside it
/// ever reads it half-written (`fs::write` truncates first: an instance initialising at
/// that moment failed to parse the table).
pub fn resources() -> PathBuf {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let dir = super::scratch_dir("fmi_ffi_resources");
        let draft = dir.join(format!("rsgeo.dat.{}", std::process::id()));
        std::fs::write(&draft, super::synthetic_table_text()).unwrap();
        std::fs::rename(&draft, dir.join("rsgeo.dat")).unwrap();
        dir
    })
    .clone()
}

pub fn callbacks() -> Fmi2CallbackFunctions {
    Fmi2CallbackFunctions {
        logger: None,
        allocate_memory: None,
        free_memory: None,
        step_finished: None,
        component_environment: null_mut(),
    }
}

pub fn vr(name: &str) -> u32 {
    BOGIE.by_name(name).unwrap().value_reference
}

pub struct Fmu {
    pub c: Fmi2Component,
    _uri: CString,
}

pub fn instantiate(callbacks: &Fmi2CallbackFunctions) -> Fmu {
    let uri = CString::new(format!("file://{}", resources().display())).unwrap();
    let guid = CString::new(BOGIE.guid).unwrap();
    // SAFETY: valid C strings and callbacks.
    let c = unsafe {
        fmi2Instantiate(
            c"test".as_ptr(),
            1,
            guid.as_ptr(),
            uri.as_ptr(),
            callbacks,
            0,
            0,
        )
    };
    assert!(!c.is_null());
    Fmu { c, _uri: uri }
}

/// # Safety
/// `c` is a live, freshly instantiated component.
pub unsafe fn run_a_little(c: Fmi2Component) {
    unsafe {
        assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), OK);
        let speed = [40.0];
        assert_eq!(fmi2SetReal(c, [vr("V")].as_ptr(), 1, speed.as_ptr()), OK);
        assert_eq!(fmi2EnterInitializationMode(c), OK);
        assert_eq!(fmi2ExitInitializationMode(c), OK);
        for k in 0..5 {
            assert_eq!(fmi2DoStep(c, k as f64 * 0.01, 0.01, 1), OK);
        }
        let mut state: Fmi2FmuState = null_mut();
        assert_eq!(fmi2GetFMUstate(c, &mut state), OK);
        let mut size = 0usize;
        assert_eq!(fmi2SerializedFMUstateSize(c, state, &mut size), OK);
        let mut bytes = vec![0 as c_char; size];
        assert_eq!(
            fmi2SerializeFMUstate(c, state, bytes.as_mut_ptr(), size),
            OK
        );
        let mut copy: Fmi2FmuState = null_mut();
        assert_eq!(
            fmi2DeSerializeFMUstate(c, bytes.as_ptr(), size, &mut copy),
            OK
        );
        assert_eq!(fmi2SetFMUstate(c, copy), OK);
        assert_eq!(fmi2FreeFMUstate(c, &mut copy), OK);
        assert!(copy.is_null());
        // `state` is deliberately left for fmi2FreeInstance to reclaim.
        let mut name: *const c_char = null();
        assert_eq!(
            fmi2GetString(c, [vr("contact_table")].as_ptr(), 1, &mut name),
            OK
        );
        assert_eq!(CStr::from_ptr(name).to_str().unwrap(), "");
        assert_eq!(fmi2Terminate(c), OK);
    }
}
