//! What the targets share: an empty folder; for the C ABI the input's decoder, callbacks,
//! resources folders, an instance, its Reals and its serialized states.

#![allow(dead_code)]

use std::ffi::{c_char, CString};
use std::ptr::null_mut;

use cooperrider_bogie::fmi::description::{Kind, ModelDescription};
use cooperrider_bogie::fmi::ffi::*;

pub const OK: i32 = 0;

pub fn callbacks() -> Fmi2CallbackFunctions {
    Fmi2CallbackFunctions {
        logger: None,
        allocate_memory: None,
        free_memory: None,
        step_finished: None,
        component_environment: null_mut(),
    }
}

/// Reads the input a piece at a time; an exhausted input reads zeros.
pub struct Bytes<'a>(pub &'a [u8]);

impl Bytes<'_> {
    pub fn u8(&mut self) -> u8 {
        let Some((&b, rest)) = self.0.split_first() else {
            return 0;
        };
        self.0 = rest;
        b
    }

    pub fn u32(&mut self) -> u32 {
        u32::from_le_bytes([self.u8(), self.u8(), self.u8(), self.u8()])
    }

    pub fn f64(&mut self) -> f64 {
        const AWKWARD: [f64; 15] = [
            0.0,
            -0.0,
            1.0,
            -1.0,
            1e-3,
            0.01,
            40.0,
            135.0,
            1e308,
            -1e308,
            5e-324,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            1e9,
        ];
        let pick = self.u8();
        match AWKWARD.get(usize::from(pick)) {
            Some(&v) => v,
            None if pick < 128 => f64::from(pick) * 0.01,
            None => f64::from_bits(u64::from(self.u32()) << 32 | u64::from(self.u32())),
        }
    }

    /// A value reference of `kind` of `model` (most of the time) or a raw one.
    pub fn vr(&mut self, model: &ModelDescription, kind: Kind) -> u32 {
        let pick = self.u8();
        let known = references(model, kind);
        if pick < 240 && !known.is_empty() {
            known[usize::from(pick) % known.len()]
        } else {
            self.u32()
        }
    }

    /// A communication step from `now`: (its start, its size). Steps of at most 10 ms
    /// keep an input well within the time limit. A raw step that can run (finite, above
    /// 50 ms) runs 50 ms: a step over 1 s of hunting takes 0.7 s in the instrumented
    /// build, too near libFuzzer's 1 s limit on a loaded machine. Long steps and the step
    /// budget have their own tests (tests/step_budget.rs). The start is mostly `now`.
    pub fn step(&mut self, now: f64) -> (f64, f64) {
        let h = match self.u8() {
            0 => match self.f64() {
                raw if raw.is_finite() && raw > 0.05 => 0.05,
                raw => raw,
            },
            k => f64::from(k % 10 + 1) * 1e-3,
        };
        let at = if self.u8() < 250 { now } else { self.f64() };
        (at, h)
    }

    pub fn text(&mut self) -> CString {
        let n = usize::from(self.u8() % 24);
        let bytes: Vec<u8> = (0..n).map(|_| self.u8()).filter(|&b| b != 0).collect();
        CString::new(bytes).unwrap_or_default()
    }
}

/// An empty folder, for the relative files a JSON format may name.
pub fn empty_folder() -> std::path::PathBuf {
    let folder = std::env::temp_dir().join("cooperrider-fuzz-empty");
    let _ = std::fs::create_dir_all(&folder);
    folder
}

/// The project's `resources/` folder as a `file:` URI.
pub fn resources_uri() -> CString {
    let folder = concat!(env!("CARGO_MANIFEST_DIR"), "/../resources");
    let folder = std::fs::canonicalize(folder).expect("the project's resources folder");
    CString::new(format!("file://{}", folder.display())).expect("a path without NUL")
}

/// A resources folder holding a small synthetic table (201 rows, ±10 mm, each column
/// linear in y, as the Rust tests' own): an instance reads it in well under a
/// millisecond, where the project's table of 3401 rows takes tens.
pub fn small_resources_uri() -> CString {
    let folder =
        std::env::temp_dir().join(format!("cooperrider-fuzz-resources-{}", std::process::id()));
    let table = folder.join("rsgeo.dat");
    if !table.exists() {
        std::fs::create_dir_all(&folder).expect("a temporary folder");
        let mut text = String::from("#\n\"y\"\n");
        for i in 0..=200 {
            let y = -0.01 + 1e-4 * f64::from(i);
            text.push_str(&format!(
                "{y:e} 66661 {} 5.95e-3 6.65e-3 {} {} 4.12 3.56 1.37 -5.9e-5 7.01e-5 0\n",
                0.0142 + 6.0 * y,
                0.7563 - y,
                0.42488 + 0.05 * y
            ));
        }
        std::fs::write(&table, text).expect("the synthetic table written");
    }
    CString::new(format!("file://{}", folder.display())).expect("a path without NUL")
}

/// An instance of `model` on the resources of `uri`, or NULL.
///
/// # Safety
/// `callbacks` outlives the instance.
pub unsafe fn instantiate(
    model: &ModelDescription,
    uri: &CString,
    callbacks: &Fmi2CallbackFunctions,
) -> Fmi2Component {
    let guid = CString::new(model.guid).expect("a GUID without NUL");
    unsafe {
        fmi2Instantiate(
            c"fuzz".as_ptr(),
            1,
            guid.as_ptr(),
            uri.as_ptr(),
            callbacks,
            0,
            0,
        )
    }
}

/// The step budget (`max_internal_steps`) of every instance of the calling sequences, and
/// the most a sequence may set it to: a step of hunting at 135 m/s takes a few hundred
/// internal steps, one of 6 ms at V = 0.001 m/s (below the model's valid speeds, a
/// warning) 55 000, 0.6 s under AddressSanitizer, so that a few such steps passed for a
/// hang. With this budget such a step ends in Discard after 5 000, and the instance
/// refuses further steps. The budget's own behaviour has its tests (`tests/step_budget.rs`,
/// `tests/python/test_fmu.py`).
pub const STEP_BUDGET: i32 = 5_000;

/// `model`'s step budget's value reference, if it has one.
pub fn step_budget_reference(model: &ModelDescription) -> Option<u32> {
    model
        .variables
        .iter()
        .find(|v| v.name == "max_internal_steps")
        .map(|v| v.value_reference)
}

/// `value` for the Integer `vr` of `model`, a step budget above [`STEP_BUDGET`] cut to it.
pub fn within_budget(model: &ModelDescription, vr: u32, value: i32) -> i32 {
    if Some(vr) == step_budget_reference(model) && value > STEP_BUDGET {
        STEP_BUDGET
    } else {
        value
    }
}

/// The value references of `model`'s variables of `kind`.
pub fn references(model: &ModelDescription, kind: Kind) -> Vec<u32> {
    model
        .variables
        .iter()
        .filter(|v| v.kind == kind)
        .map(|v| v.value_reference)
        .collect()
}

/// Every Real of `c` (a status other than OK is an answer too).
///
/// # Safety
/// `c` is a live instance of `model`.
pub unsafe fn read_reals(c: Fmi2Component, model: &ModelDescription) {
    let vrs = references(model, Kind::Real);
    let mut values = vec![0.0; vrs.len()];
    unsafe { fmi2GetReal(c, vrs.as_ptr(), vrs.len(), values.as_mut_ptr()) };
}

/// The serialized bytes of `state`, or None.
///
/// # Safety
/// `c` is live and `state` one of its states.
pub unsafe fn serialize(c: Fmi2Component, state: Fmi2FmuState) -> Option<Vec<c_char>> {
    let mut size = 0usize;
    if unsafe { fmi2SerializedFMUstateSize(c, state, &mut size) } != OK {
        return None;
    }
    let mut bytes = vec![0 as c_char; size];
    (unsafe { fmi2SerializeFMUstate(c, state, bytes.as_mut_ptr(), size) } == OK).then_some(bytes)
}
