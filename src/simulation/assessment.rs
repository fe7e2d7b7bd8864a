//! A set of track cases run and judged by the running-safety figures (`docs/track.md`,
//! "Assessing a set of track cases"): each case a bogie (or the wagon, whose car body's
//! accelerations are judged too) at a constant speed over a
//! length of track (straight or curved, perfect or irregular), started in equilibrium
//! with the track (the curving rule, centred on a straight) and disturbed as `bogie
//! simulate` disturbs it, and its figures of [`crate::running_safety`] against their
//! limits. A case that exceeds a limit or whose wheel leaves the table is a result; only
//! a case file that cannot be used is an error.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};

use serde_json::Value;

use super::track_setup::{OptionNames, TrackOptions, FMU_PARAMETERS};
use super::wagon::{
    wagon_quantities, wagon_quantity_names, WagonDisturbance, WagonRunError, WagonSetup,
};
use super::{Disturbance, InitialState, OutputStop, Setup, SimulationError};
use crate::bogie::model::ModelError;
use crate::bogie::report::{quantity_names, Snapshot};
use crate::integrator::IntegrationError;
use crate::running_safety::{CarBodyFigures, FigureKind, RowSafety, SafetyFigure};
use crate::support::figure::Figure;
use crate::support::json_fields::{
    known, number, object, optional_count, optional_number, optional_string, FieldError,
};
use crate::support::progress::Progress;
use crate::support::text_file;
use crate::support::workers;
use crate::vehicle::car_body::CarBodyParameters;
use crate::vehicle::BogiePosition;
use crate::{ContactTable, SpeedProfile};

/// A case file's names of the track options, for their messages: the FMU's parameters'
/// names, which are the fields'.
pub const CASE_FIELDS: OptionNames = FMU_PARAMETERS;

/// The fields of one case.
const FIELDS: [&str; 14] = [
    "vehicle",
    "name",
    "speed",
    "length",
    "track",
    "curve_radius",
    "cant",
    "transition",
    "straight",
    "track_start",
    "irregularities",
    "seed",
    "initial_state",
    "disturb",
];

/// The output interval of every case \[s\]: `bogie simulate`'s default, so that a case's
/// figures are those of its run there.
pub const SAMPLE_INTERVAL: f64 = 1e-3;

/// What a case runs: the bogie under the spec's fixed car body, or the whole wagon.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Vehicle {
    Bogie,
    Wagon,
}

/// One track case.
#[derive(Debug, Clone, PartialEq)]
pub struct Case {
    pub name: String,
    pub vehicle: Vehicle,
    /// The constant speed \[m/s\] and the length run \[m\].
    pub speed: f64,
    pub length: f64,
    pub track: TrackOptions,
    /// The start: the curving rule (every position in equilibrium with the track at the
    /// start) unless the case gives another, so that a case judges the running, not a
    /// start far from equilibrium (the spec's rule starts a wheel at 98 kN), the wagon's
    /// its own curving state.
    pub initial_state: InitialState,
    /// The disturbances of the start; `bogie simulate`'s default front.y = 1 mm unless
    /// the case gives its own (an empty list: none).
    pub disturbances: Vec<Disturbance>,
}

/// A case file: its cases and Prud'homme's α for all of them.
#[derive(Debug, Clone, PartialEq)]
pub struct Cases {
    pub alpha: f64,
    pub cases: Vec<Case>,
}

impl Cases {
    /// Reads the case file at `path`; its cases' files (track, irregularities) are taken
    /// from its folder when relative. Every fault names the file and the field.
    pub fn from_file(path: &Path) -> Result<Self, String> {
        let shown = path.display();
        let text = text_file::read_named(path, "cases")?;
        let folder = path.parent().unwrap_or(Path::new("."));
        Self::parse(&text, folder).map_err(|e| format!("cases {shown}: {e}"))
    }

    /// The case file's text, its cases' relative files taken from `folder`
    /// ([`Cases::from_file`]); the faults name the field, not the file.
    pub fn parse(text: &str, folder: &Path) -> Result<Self, String> {
        let value: Value = serde_json::from_str(text).map_err(|e| format!("not JSON: {e}"))?;
        let field = |e: FieldError| e.to_string();
        let top = object(&value, "the file").map_err(field)?;
        known(top, "", &["alpha", "cases"]).map_err(field)?;
        let alpha = optional_number(top, "", "alpha")
            .map_err(field)?
            .unwrap_or(1.0);
        if !(alpha > 0.0 && alpha <= 1.0) {
            return Err(format!(
                "alpha: {} is not Prud'homme's α, within (0, 1] (1 for locomotives and \
                 passenger vehicles, 0.85 for freight wagons)",
                Figure(alpha)
            ));
        }
        let list = top
            .get("cases")
            .ok_or("cases: is missing")?
            .as_array()
            .ok_or("cases: is not a list")?;
        if list.is_empty() {
            return Err("cases: is empty; give at least one case".to_string());
        }
        let mut cases: Vec<Case> = Vec::with_capacity(list.len());
        for (k, value) in list.iter().enumerate() {
            let case = case(value, &format!("cases[{k}]"), folder)?;
            if let Some(j) = cases.iter().position(|c| c.name == case.name) {
                return Err(format!(
                    "cases[{k}].name: \"{}\" is the name of cases[{j}] too; each case needs its own",
                    case.name
                ));
            }
            cases.push(case);
        }
        Ok(Self { alpha, cases })
    }
}

/// One case of the list, at `at` (`cases[2]`).
fn case(value: &Value, at: &str, folder: &Path) -> Result<Case, String> {
    let field = |e: FieldError| e.to_string();
    let map = object(value, at).map_err(field)?;
    let dot = format!("{at}.");
    known(map, &dot, &FIELDS).map_err(field)?;
    let name = optional_string(map, &dot, "name")
        .map_err(field)?
        .ok_or(format!("{at}.name: is missing"))?
        .to_string();
    if name.trim().is_empty() {
        return Err(format!("{at}.name: is empty"));
    }
    let positive = |key: &str| -> Result<f64, String> {
        let v = number(map, &dot, key).map_err(field)?;
        if v.is_finite() && v > 0.0 {
            Ok(v)
        } else {
            Err(format!(
                "{dot}{key}: {} is not a positive number",
                Figure(v)
            ))
        }
    };
    let vehicle = match optional_string(map, &dot, "vehicle").map_err(field)? {
        None | Some("bogie") => Vehicle::Bogie,
        Some("wagon") => Vehicle::Wagon,
        Some(other) => {
            return Err(format!(
                "{dot}vehicle: '{other}' is not a vehicle (bogie, wagon)"
            ))
        }
    };
    let speed = positive("speed")?;
    let length = positive("length")?;
    let file = |key: &str| -> Result<Option<PathBuf>, String> {
        Ok(optional_string(map, &dot, key)
            .map_err(field)?
            .map(|f| folder.join(f)))
    };
    let initial_state = match optional_string(map, &dot, "initial_state").map_err(field)? {
        None => InitialState::Curving,
        Some(rule) => InitialState::from_name(rule).ok_or_else(|| {
            format!(
                "{dot}initial_state: '{rule}' is not an initial-state rule ({})",
                InitialState::NAMES.join(", ")
            )
        })?,
    };
    let disturbances = match map.get("disturb") {
        None => vec![Disturbance::DEFAULT],
        Some(Value::Array(list)) => list
            .iter()
            .enumerate()
            .map(|(k, v)| {
                v.as_str()
                    .ok_or(format!("{dot}disturb[{k}]: is not a string"))
                    .and_then(|text| {
                        Disturbance::parse(text).map_err(|e| format!("{dot}disturb[{k}]: {e}"))
                    })
            })
            .collect::<Result<_, _>>()?,
        Some(_) => {
            return Err(format!(
                "{dot}disturb: is not a list of disturbances (\"front.y=0.001\")"
            ))
        }
    };
    let track = TrackOptions {
        file: file("track")?,
        curve_radius: optional_number(map, &dot, "curve_radius").map_err(field)?,
        cant: optional_number(map, &dot, "cant")
            .map_err(field)?
            .unwrap_or(0.0),
        transition: optional_number(map, &dot, "transition")
            .map_err(field)?
            .unwrap_or(0.0),
        straight: optional_number(map, &dot, "straight")
            .map_err(field)?
            .unwrap_or(0.0),
        start: optional_number(map, &dot, "track_start").map_err(field)?,
        irregularities: file("irregularities")?,
        seed: optional_count(map, &dot, "seed").map_err(field)?,
    };
    Ok(Case {
        name,
        vehicle,
        speed,
        length,
        track,
        initial_state,
        disturbances,
    })
}

/// How a case's run ended.
#[derive(Debug, Clone, PartialEq)]
pub enum Ending {
    /// It ran its whole length.
    Completed,
    /// A wheel left the contact table (the model's derailment) at `distance` \[m\].
    LeftTable { distance: f64, message: String },
    /// The run failed for another reason (a step budget spent, a non-finite state).
    Failed(String),
}

/// A case's figures and how its run ended.
#[derive(Debug, Clone, PartialEq)]
pub struct CaseResult {
    pub name: String,
    pub speed: f64,
    pub length: f64,
    /// The distance run \[m\].
    pub distance: f64,
    pub figures: [SafetyFigure; 6],
    /// The car body's accelerations, for a wagon.
    pub car_body: Option<CarBodyFigures>,
    pub ending: Ending,
}

impl CaseResult {
    /// The figures above their limits.
    pub fn exceeded(&self) -> Vec<FigureKind> {
        self.figures
            .iter()
            .filter(|f| f.exceeds() == Some(true))
            .map(|f| f.kind)
            .collect()
    }

    /// The verdict in a few words: within the limits, which it exceeds, or how the run
    /// ended early, and which limited figures the run was too short for.
    pub fn verdict(&self) -> String {
        let mut parts = Vec::new();
        match &self.ending {
            Ending::Completed => {}
            Ending::LeftTable { distance, .. } => {
                parts.push(format!("a wheel left the table at s = {distance:.1} m"))
            }
            Ending::Failed(message) => parts.push(format!("the run failed: {message}")),
        }
        let exceeded = self.exceeded();
        if !exceeded.is_empty() {
            let names: Vec<&str> = exceeded.iter().map(|k| k.label()).collect();
            parts.push(format!("exceeds {}", names.join(", ")));
        }
        let short: Vec<&str> = self
            .figures
            .iter()
            .filter(|f| f.limit.is_some() && f.largest.is_none())
            .map(|f| f.kind.label())
            .collect();
        if !short.is_empty() {
            parts.push(format!("too short for {}", short.join(", ")));
        }
        if parts.is_empty() {
            "within the limits".to_string()
        } else {
            parts.join("; ")
        }
    }
}

/// Checks every case's set-up before any runs: a bad track or irregularity file is
/// refused at once, naming the case.
pub fn check(setup: &Setup, cases: &Cases) -> Result<(), String> {
    for case in &cases.cases {
        case_setup(setup, case)?;
    }
    Ok(())
}

/// The set-up of `case`: `setup`'s parameters, method and tolerances with the case's
/// speed, track and start.
fn case_setup(setup: &Setup, case: &Case) -> Result<Setup, String> {
    let track = case
        .track
        .following(&CASE_FIELDS, &setup.params, setup.start_time)
        .map_err(|e| format!("case \"{}\": {e}", case.name))?;
    Ok(Setup {
        speed: SpeedProfile::constant(case.speed),
        initial_state: case.initial_state,
        disturbances: case.disturbances.clone(),
        track,
        ..setup.clone()
    })
}

/// Runs `case` on `table` with `setup`'s model and integrator, telling `progress` of
/// each metre run.
pub fn run_case(
    table: &Arc<ContactTable>,
    setup: &Setup,
    case: &Case,
    alpha: f64,
    progress: &dyn Progress,
) -> Result<CaseResult, String> {
    if case.vehicle == Vehicle::Wagon {
        return run_wagon_case(table, setup, case, alpha, progress);
    }
    let setup = case_setup(setup, case)?;
    let names = quantity_names();
    let wheel_load = setup.params.wheelset_static_load() / 2.0;
    let mut safety = RowSafety::new(&names, SAMPLE_INTERVAL, alpha, wheel_load)?;
    let t0 = setup.start_time;
    let t_end = t0 + case.length / case.speed;
    let mut told = 0u64;
    let outcome = setup.build(table.clone()).and_then(|mut simulation| {
        let bogie = simulation.bogie().clone();
        simulation.run(t_end, SAMPLE_INTERVAL, |t, x| {
            let snapshot = Snapshot::evaluate(&bogie, t, x).map_err(|e| e.to_string())?;
            safety.row(t, &snapshot.values());
            tell(progress, &mut told, case, t0, t);
            Ok::<(), OutputStop>(())
        })
    });
    let left_table = |error: &SimulationError| {
        error.left_table().then_some(match error {
            SimulationError::Integration {
                last_accepted_time, ..
            } => *last_accepted_time,
            _ => t0,
        })
    };
    Ok(finish(
        case,
        progress,
        told,
        t0,
        &safety,
        ending(outcome, left_table),
    ))
}

/// How a run ended: `left_table` gives the last accepted time when a wheel left the
/// table.
fn ending<E: std::fmt::Display>(
    outcome: Result<(), E>,
    left_table: impl FnOnce(&E) -> Option<f64>,
) -> Result<(), (String, Option<f64>)> {
    outcome.map_err(|error| {
        let at = left_table(&error);
        (error.to_string(), at)
    })
}

/// The result of `case` from `t0` with `safety`'s figures, the rest of its length told
/// to `progress` (`told` metres so far).
fn finish(
    case: &Case,
    progress: &dyn Progress,
    told: u64,
    t0: f64,
    safety: &RowSafety,
    outcome: Result<(), (String, Option<f64>)>,
) -> CaseResult {
    progress.advance((case.length as u64).saturating_sub(told));
    let ending = match outcome {
        Ok(()) => Ending::Completed,
        Err((message, Some(time))) => Ending::LeftTable {
            distance: (time - t0) * case.speed,
            message,
        },
        Err((message, None)) => Ending::Failed(message),
    };
    CaseResult {
        name: case.name.clone(),
        speed: case.speed,
        length: case.length,
        distance: safety.safety().distance,
        figures: safety.safety().figures(),
        car_body: safety.car_body().map(|c| c.figures()),
        ending,
    }
}

/// Tells `progress` of the metres run up to time `t` of a case from `t0`, `told` so far.
fn tell(progress: &dyn Progress, told: &mut u64, case: &Case, t0: f64, t: f64) {
    let metres = ((t - t0) * case.speed) as u64;
    if metres > *told {
        progress.advance(metres - *told);
        *told = metres;
    }
}

/// A wagon's case: the wagon with `setup`'s bogie parameters, dampers and integrator
/// under the spec's car body, the case's disturbances on its leading bogie.
fn run_wagon_case(
    table: &Arc<ContactTable>,
    setup: &Setup,
    case: &Case,
    alpha: f64,
    progress: &dyn Progress,
) -> Result<CaseResult, String> {
    let bogie = case_setup(setup, case)?;
    let wagon = WagonSetup {
        params: bogie.params,
        car_body: CarBodyParameters::default(),
        speed: bogie.speed,
        model: bogie.model,
        disturbances: case
            .disturbances
            .iter()
            .map(|&disturbance| WagonDisturbance {
                bogie: BogiePosition::Leading,
                disturbance,
            })
            .collect(),
        integrator: bogie.integrator,
        method: bogie.method,
        start_time: bogie.start_time,
        initial_state: case.initial_state,
        track: bogie.track,
        dampers: bogie.dampers,
        ..WagonSetup::default()
    };
    let names = wagon_quantity_names();
    let wheel_load = wagon.params.wheelset_static_load() / 2.0;
    let mut safety = RowSafety::new(&names, SAMPLE_INTERVAL, alpha, wheel_load)?
        .with_car_body(&names, wagon.car_body.l)?;
    let t0 = wagon.start_time;
    let t_end = t0 + case.length / case.speed;
    let mut told = 0u64;
    let outcome = wagon.build(table.clone()).and_then(|mut simulation| {
        let model = simulation.wagon().clone();
        simulation.run(t_end, SAMPLE_INTERVAL, |t, x| {
            let values = wagon_quantities(&model, t, x).map_err(|e| e.to_string())?;
            safety.row(t, &values);
            tell(progress, &mut told, case, t0, t);
            Ok::<(), OutputStop>(())
        })
    });
    let left_table = |error: &WagonRunError| match error {
        WagonRunError::Integration {
            error: IntegrationError::System { error, .. },
            last_accepted_time,
        } if matches!(error.error, ModelError::LeftTable { .. }) => Some(*last_accepted_time),
        _ => None,
    };
    Ok(finish(
        case,
        progress,
        told,
        t0,
        &safety,
        ending(outcome, left_table),
    ))
}

/// Runs every case, `threads` at a time, in the cases' order of results; `progress`
/// counts the metres run of all of them.
pub fn assess(
    table: &Arc<ContactTable>,
    setup: &Setup,
    cases: &Cases,
    threads: usize,
    progress: &dyn Progress,
) -> Result<Vec<CaseResult>, String> {
    check(setup, cases)?;
    progress.begin(cases.cases.iter().map(|c| c.length as u64).sum());
    let next = AtomicUsize::new(0);
    let results: Mutex<Vec<Option<Result<CaseResult, String>>>> =
        Mutex::new(vec![None; cases.cases.len()]);
    let work = || loop {
        let k = next.fetch_add(1, Ordering::Relaxed);
        let Some(case) = cases.cases.get(k) else {
            break;
        };
        let result = run_case(table, setup, case, cases.alpha, progress);
        if let Ok(mut results) = results.lock() {
            results[k] = Some(result);
        }
    };
    std::thread::scope(|scope| {
        let helpers: Vec<_> = (1..threads.clamp(1, cases.cases.len()))
            .map(|_| workers::beside(scope, work))
            .collect();
        work();
        for helper in helpers {
            // A case's panic is the engine's fault; its result stays missing and is
            // reported below.
            let _ = helper.join();
        }
    });
    let results = results
        .into_inner()
        .map_err(|_| "a case's run panicked".to_string())?;
    results
        .into_iter()
        .zip(&cases.cases)
        .map(|(r, case)| {
            r.unwrap_or_else(|| Err(format!("case \"{}\": its run panicked", case.name)))
        })
        .collect()
}
