//! Helpers shared by the integration tests.
#![allow(dead_code)]

pub mod fmi;

use std::path::PathBuf;
use std::sync::{Arc, OnceLock};

use cooperrider_bogie::report::Snapshot;
use cooperrider_bogie::state::STATES;
use cooperrider_bogie::{ContactTable, Setup};

/// A plausible synthetic table text (values near the reference table's centre row,
/// varying linearly, ±10 mm): for tests that must never depend on third-party data.
pub fn synthetic_table_text() -> String {
    let mut text = String::from("#\n\"y\"\n");
    for i in 0..=200 {
        let y = -0.01 + 1e-4 * i as f64;
        text.push_str(&format!(
            "{y:e} 66661 {} 5.95e-3 6.65e-3 {} {} 4.12 3.56 1.37 -5.9e-5 7.01e-5 0\n",
            0.0142 + 6.0 * y,
            0.7563 - y,
            0.42488 + 0.05 * y
        ));
    }
    text
}

/// The third-party reference table, read from `../shared/` (never copied here).
pub fn reference_table_path() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../shared/data/reference/RSGEO_DTU_S1002_UIC60_1in40.dat")
}

/// The reference table, or `None` with a message saying why the test is skipped.
pub fn reference_table() -> Option<Arc<ContactTable>> {
    static TABLE: OnceLock<Option<Arc<ContactTable>>> = OnceLock::new();
    let table = TABLE.get_or_init(|| {
        let path = reference_table_path();
        if !path.is_file() {
            return None;
        }
        Some(Arc::new(
            ContactTable::from_file(&path).expect("the reference table must load"),
        ))
    });
    if table.is_none() {
        eprintln!(
            "SKIPPED: reference table {} is absent (third-party data, read from ../shared/)",
            reference_table_path().display()
        );
    }
    table.clone()
}

/// A sampled run: times and states at a fixed interval.
pub struct Run {
    pub times: Vec<f64>,
    pub states: Vec<[f64; STATES]>,
    pub snapshots: Vec<Snapshot>,
}

impl Run {
    /// Samples of state component `i` for t in [from, to].
    pub fn window(&self, i: usize, from: f64, to: f64) -> Vec<f64> {
        self.times
            .iter()
            .zip(&self.states)
            .filter(|(t, _)| **t >= from && **t <= to)
            .map(|(_, x)| x[i])
            .collect()
    }

    /// (max − min)/2 and (max + min)/2 of component `i` over [from, to].
    pub fn amplitude_and_offset(&self, i: usize, from: f64, to: f64) -> (f64, f64) {
        let w = self.window(i, from, to);
        let max = w.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let min = w.iter().copied().fold(f64::INFINITY, f64::min);
        ((max - min) / 2.0, (max + min) / 2.0)
    }

    pub fn max_abs(&self, i: usize, from: f64, to: f64) -> f64 {
        self.window(i, from, to)
            .iter()
            .fold(0.0f64, |m, v| m.max(v.abs()))
    }
}

/// Runs `setup` on `table` to `t_end`, sampling every `interval` s; with `snapshots`
/// the contact report is evaluated at every sample too.
pub fn run(
    setup: &Setup,
    table: &Arc<ContactTable>,
    t_end: f64,
    interval: f64,
    snapshots: bool,
) -> Run {
    let mut simulation = setup.build(table.clone()).expect("set-up");
    let bogie = simulation.bogie().clone();
    let mut out = Run {
        times: Vec::new(),
        states: Vec::new(),
        snapshots: Vec::new(),
    };
    simulation
        .run(t_end, interval, |t, x| {
            out.times.push(t);
            out.states.push(*x);
            if snapshots {
                out.snapshots
                    .push(Snapshot::evaluate(&bogie, t, x).map_err(|e| e.to_string())?);
            }
            Ok(())
        })
        .expect("simulation");
    out
}
