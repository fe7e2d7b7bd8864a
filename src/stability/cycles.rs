//! Periodic solutions from time simulation: running until the motion settles (a decayed
//! disturbance or a repeating cycle), measuring the cycle (amplitude, offset, period,
//! mirror symmetry), and the searches for v_C (the hunting cycle collapses when the
//! speed is lowered) and v_S (the settled cycle becomes asymmetric). Settling and the
//! v_C search run on any [`Settling`] model: the bogie here, the wagon in
//! `vehicle::stability`.

use std::sync::Arc;

use crate::bogie::speed::SpeedProfile;
use crate::bogie::state::{position_index, Body, Coordinate, STATES};
use crate::simulation::{Setup, SimulationError};
use crate::table::ContactTable;

/// The indices, in a bogie's state, of the lateral displacements a cycle is watched by:
/// front wheelset, rear wheelset, frame.
pub const LATERAL: [usize; 3] = [
    position_index(Body::Front, Coordinate::Lateral),
    position_index(Body::Rear, Coordinate::Lateral),
    position_index(Body::Frame, Coordinate::Lateral),
];

/// Changes below this fraction of the amplitude are the sampling's own jitter (a peak
/// sampled 0.5 ms off at 5 Hz is 3e-5 low).
const FLAT: f64 = 5e-5;

/// How settling is detected.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SettleOptions {
    /// Length of the windows compared with each other \[s\].
    pub window: f64,
    /// Settled when the amplitude and offset of three successive windows differ by less
    /// than this fraction of the amplitude (twice in a row: a slow transient near a fold
    /// must not pass for a cycle).
    pub relative_change: f64,
    /// Decayed when the front wheelset's amplitude falls below this \[m\].
    pub decayed: f64,
    /// A cycle counts as hunting above this amplitude \[m\].
    pub hunting: f64,
    /// Give up after this simulated time \[s\].
    pub max_time: f64,
    /// Sampling interval of the lateral motion \[s\].
    pub sample: f64,
}

impl Default for SettleOptions {
    fn default() -> Self {
        Self {
            window: 2.0,
            relative_change: 0.001,
            decayed: 1e-6,
            hunting: 1e-4,
            max_time: 120.0,
            sample: 5e-4,
        }
    }
}

/// One settled (or last) window of motion.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cycle {
    /// (max − min)/2 of the lateral displacement: front, rear, frame \[m\].
    pub amplitude: [f64; 3],
    /// (max + min)/2: the offset of the oscillation \[m\].
    pub offset: [f64; 3],
    /// Period of the front wheelset's motion \[s\] (0 if none is found).
    pub period: f64,
    /// max |x(t + T/2) + x(t)| / amplitude of the front wheelset, x about the centre: 0
    /// for a cycle symmetric about the track centre.
    pub mirror_error: f64,
}

impl Cycle {
    /// Symmetric about the track centre (the spec's symmetric hunting).
    pub fn is_symmetric(&self) -> bool {
        self.offset[0].abs() < 0.02 * self.amplitude[0] && self.mirror_error < 0.05
    }
}

/// How a run ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Outcome {
    /// The disturbance died out: the centred running is reached.
    Decayed,
    /// A cycle repeats.
    Settled(Cycle),
    /// Neither within the time limit; the last window, whether its amplitude grew,
    /// whether its changes were still shrinking (converging to a cycle), and whether the
    /// recent windows' amplitudes rose and fell by turns (irregular flange motion: bursts
    /// that collapse and grow again), with the largest of them \[m\].
    Unsettled {
        last: Cycle,
        growing: bool,
        converging: bool,
        irregular: bool,
        recent_peak: f64,
    },
}

impl Outcome {
    /// Hunting: a settled cycle above the hunting amplitude, an unsettled motion that
    /// still grows or converges above it, or irregular motion whose bursts exceed it.
    /// (The slow passage past a fold's ghost decays steadily: none of these.)
    pub fn is_hunting(&self, options: &SettleOptions) -> bool {
        match self {
            Outcome::Decayed => false,
            Outcome::Settled(c) => c.amplitude[0] > options.hunting,
            Outcome::Unsettled {
                last,
                growing,
                converging,
                irregular,
                recent_peak,
            } => {
                ((*growing || *converging) && last.amplitude[0] > options.hunting)
                    || (*irregular && *recent_peak > options.hunting)
            }
        }
    }
}

/// A settling run's result.
#[derive(Debug, Clone)]
pub struct Settled<const N: usize = STATES> {
    pub outcome: Outcome,
    /// Where a continuation goes on from, and its time: the end of the run, or for
    /// irregular motion the end of the recent window with the largest amplitude (a state
    /// inside a burst, not in a collapse between two).
    pub state: [f64; N],
    pub time: f64,
    /// The (constant) speed of the run [m/s].
    pub speed: f64,
}

impl<const N: usize> Settled<N> {
    /// Where the next run of a continuation starts.
    pub fn as_start(&self) -> Start<N> {
        Start {
            state: self.state,
            time: self.time,
            speed: self.speed,
        }
    }
}

/// A state to continue from, with the time and speed it was reached at.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Start<const N: usize = STATES> {
    pub state: [f64; N],
    pub time: f64,
    pub speed: f64,
}

/// Measures a window of samples (time, front, rear, frame).
pub fn measure(samples: &[(f64, [f64; 3])]) -> Cycle {
    let mut amplitude = [0.0; 3];
    let mut offset = [0.0; 3];
    for k in 0..3 {
        let max = samples
            .iter()
            .map(|s| s.1[k])
            .fold(f64::NEG_INFINITY, f64::max);
        let min = samples.iter().map(|s| s.1[k]).fold(f64::INFINITY, f64::min);
        amplitude[k] = (max - min) / 2.0;
        offset[k] = (max + min) / 2.0;
    }
    // Period from upward crossings of the front wheelset's mean level.
    let mid = offset[0];
    let crossings: Vec<f64> = samples
        .windows(2)
        .filter(|w| w[0].1[0] < mid && w[1].1[0] >= mid)
        .map(|w| {
            let (t0, y0, t1, y1) = (w[0].0, w[0].1[0], w[1].0, w[1].1[0]);
            t0 + (mid - y0) * (t1 - t0) / (y1 - y0)
        })
        .collect();
    let period = if crossings.len() >= 2 {
        (crossings[crossings.len() - 1] - crossings[0]) / (crossings.len() - 1) as f64
    } else {
        0.0
    };
    // Mirror test about the track centre: x(t + T/2) = −x(t).
    let mut mirror_error = f64::INFINITY;
    if period > 0.0 && amplitude[0] > 0.0 {
        let dt = samples[1].0 - samples[0].0;
        let shift = period / 2.0 / dt;
        let (whole, frac) = (shift.floor() as usize, shift.fract());
        let mut worst = 0.0f64;
        for i in 0..samples.len().saturating_sub(whole + 1) {
            let later = samples[i + whole].1[0] * (1.0 - frac) + samples[i + whole + 1].1[0] * frac;
            worst = worst.max((later + samples[i].1[0]).abs());
        }
        mirror_error = worst / amplitude[0];
    }
    Cycle {
        amplitude,
        offset,
        period,
        mirror_error,
    }
}

/// A model the settling runs and the v_C search work on: the bogie, or the wagon
/// watched at one of its bogies.
pub trait Settling<const N: usize>: Sized {
    type Run: SettlingRun<N, Error = Self::Error>;
    type Error: std::fmt::Display + LeavesTable;
    /// The same model at a constant `speed`.
    fn at_speed(&self, speed: f64) -> Self;
    /// Its (constant) speed [m/s].
    fn speed(&self) -> f64;
    /// A run from `from` if given, else from the model's own initial state.
    fn begin(&self, from: Option<Start<N>>) -> Result<Self::Run, Self::Error>;
    /// Told of each settling run of a search (for progress lines); nothing by default.
    fn settled(&self, _speed: f64, _hunting: bool, _amplitude: f64) {}
}

/// A running settling run.
pub trait SettlingRun<const N: usize> {
    type Error;
    fn time(&self) -> f64;
    fn state(&self) -> &[f64; N];
    /// Runs to `t_end`, pushing (t, lateral displacement of the watched front wheelset,
    /// rear wheelset and frame) every `sample` seconds.
    fn sample_lateral(
        &mut self,
        t_end: f64,
        sample: f64,
        out: &mut Vec<(f64, [f64; 3])>,
    ) -> Result<(), Self::Error>;
}

/// Whether a failed run failed because a wheel left the contact table (the model's
/// flange climbing), which the searches treat as a result, not an error.
pub trait LeavesTable {
    fn left_table(&self) -> bool;
}

impl LeavesTable for SimulationError {
    fn left_table(&self) -> bool {
        SimulationError::left_table(self)
    }
}

/// The single bogie of `setup` on `table`.
pub struct BogieSettling<'a> {
    pub setup: Setup,
    pub table: &'a Arc<ContactTable>,
}

impl Settling<STATES> for BogieSettling<'_> {
    type Run = crate::Simulation;
    type Error = SimulationError;

    fn at_speed(&self, speed: f64) -> Self {
        Self {
            setup: at_speed(&self.setup, speed),
            table: self.table,
        }
    }

    fn speed(&self) -> f64 {
        self.setup.speed.initial
    }

    fn begin(&self, from: Option<Start>) -> Result<crate::Simulation, SimulationError> {
        let setup = &self.setup;
        match from {
            Some(s) => {
                // The state is taken over as it is: β̇ is the spin relative to V/r0, so the
                // wheelsets' spin scales with the new speed, the quasi-static continuation.
                // (Keeping the absolute spin instead would be a longitudinal creepage of
                // ΔV/V, a kick that throws the motion off the cycle.)
                setup.build_from(self.table.clone(), s.state, s.time)
            }
            None => setup.build(self.table.clone()),
        }
    }
}

impl SettlingRun<STATES> for crate::Simulation {
    type Error = SimulationError;

    fn time(&self) -> f64 {
        crate::Simulation::time(self)
    }

    fn state(&self) -> &[f64; STATES] {
        crate::Simulation::state(self)
    }

    fn sample_lateral(
        &mut self,
        t_end: f64,
        sample: f64,
        out: &mut Vec<(f64, [f64; 3])>,
    ) -> Result<(), SimulationError> {
        self.run(t_end, sample, |t, x| {
            out.push((t, [x[LATERAL[0]], x[LATERAL[1]], x[LATERAL[2]]]));
            Ok(())
        })
    }
}

/// Runs `setup` (from `start` if given, else its own initial state) until it settles.
pub fn settle(
    setup: &Setup,
    table: &Arc<ContactTable>,
    start: Option<Start>,
    options: &SettleOptions,
) -> Result<Settled, SimulationError> {
    let model = BogieSettling {
        setup: setup.clone(),
        table,
    };
    settle_model(&model, start, options)
}

/// Runs `model` (from `start` if given, else its own initial state) until it settles.
pub fn settle_model<const N: usize, M: Settling<N>>(
    model: &M,
    start: Option<Start<N>>,
    options: &SettleOptions,
) -> Result<Settled<N>, M::Error> {
    let mut simulation = model.begin(start)?;
    let t0 = simulation.time();
    let mut previous: Option<Cycle> = None;
    let mut previous_change: Option<f64> = None;
    let mut steady_windows = 0;
    // The recent windows: front amplitude and offset, end state and time.
    let mut recent: std::collections::VecDeque<Window<N>> =
        std::collections::VecDeque::with_capacity(IRREGULAR_WINDOWS + 1);
    loop {
        let from = simulation.time();
        let mut samples = Vec::with_capacity((options.window / options.sample) as usize + 2);
        simulation.sample_lateral(from + options.window, options.sample, &mut samples)?;
        let cycle = measure(&samples);
        let time = simulation.time();
        if recent.len() == IRREGULAR_WINDOWS {
            recent.pop_front();
        }
        recent.push_back(Window {
            amplitude: cycle.amplitude[0],
            offset: cycle.offset[0],
            state: *simulation.state(),
            time,
        });
        let done = |outcome| Settled {
            outcome,
            state: *simulation.state(),
            time,
            speed: model.speed(),
        };
        if cycle.amplitude[0] < options.decayed {
            return Ok(done(Outcome::Decayed));
        }
        if let Some(p) = previous {
            let scale = cycle.amplitude[0];
            let change = cycle.amplitude[0] - p.amplitude[0];
            // A cycle is approached with shrinking changes; the slow passage past the
            // ghost of a fold (just below v_C) shows steady or growing decay instead, and
            // must not pass for a cycle however small each change is.
            let shrinking = previous_change.is_some_and(|d: f64| change.abs() <= 0.9 * d.abs())
                || change.abs() < FLAT * scale;
            let steady = change.abs() < options.relative_change * scale
                && (cycle.offset[0] - p.offset[0]).abs() < options.relative_change * scale;
            steady_windows = if steady { steady_windows + 1 } else { 0 };
            if steady_windows >= 2 && shrinking && cycle.amplitude[0] > options.hunting {
                return Ok(done(Outcome::Settled(cycle)));
            }
            if time - t0 >= options.max_time {
                let converging =
                    previous_change.is_some_and(|d: f64| change.abs() < 0.95 * d.abs());
                let (irregular, peak) = irregularity(&recent, options.relative_change);
                let mut settled = done(Outcome::Unsettled {
                    last: cycle,
                    growing: change >= 0.0,
                    converging,
                    irregular,
                    recent_peak: peak.amplitude,
                });
                if irregular {
                    (settled.state, settled.time) = (peak.state, peak.time);
                }
                return Ok(settled);
            }
            previous_change = Some(change);
        }
        previous = Some(cycle);
    }
}

/// How many recent windows the irregularity test looks at (20 s of the default 2 s).
const IRREGULAR_WINDOWS: usize = 10;

/// One window of a settling run, for the irregularity test.
#[derive(Debug, Clone, Copy)]
struct Window<const N: usize = STATES> {
    amplitude: f64,
    offset: f64,
    state: [f64; N],
    time: f64,
}

/// Irregular: among the recent windows the amplitude or the offset both rose and fell,
/// from one window to the next, by more than `noise` (the settling tolerance) times the
/// largest amplitude: bursts that collapse and grow again, asymmetric cycles that flip
/// from one rail to the other, a cycle whose amplitude wanders by a fraction of a
/// percent without settling. And the motion does not die out: the later half's largest
/// amplitude is at least half the earlier half's. The decay past a fold's ghost only
/// ever falls. Returns that and the window with the largest amplitude.
fn irregularity<const N: usize>(
    recent: &std::collections::VecDeque<Window<N>>,
    noise: f64,
) -> (bool, Window<N>) {
    let Some(&first) = recent.front() else {
        let none = Window {
            amplitude: 0.0,
            offset: 0.0,
            state: [0.0; N],
            time: 0.0,
        };
        return (false, none);
    };
    let peak = recent.iter().copied().fold(first, |best, w| {
        if w.amplitude > best.amplitude {
            w
        } else {
            best
        }
    });
    let threshold = noise * peak.amplitude;
    let both_ways = |value: fn(&Window<N>) -> f64| {
        let (mut rose, mut fell) = (false, false);
        for (a, b) in recent.iter().zip(recent.iter().skip(1)) {
            rose |= value(b) - value(a) > threshold;
            fell |= value(a) - value(b) > threshold;
        }
        rose && fell
    };
    let half = recent.len() / 2;
    let largest =
        |w: &mut dyn Iterator<Item = &Window<N>>| w.map(|w| w.amplitude).fold(0.0, f64::max);
    let sustained =
        largest(&mut recent.iter().skip(half)) >= 0.5 * largest(&mut recent.iter().take(half));
    let irregular = (both_ways(|w| w.amplitude) || both_ways(|w| w.offset)) && sustained;
    (irregular, peak)
}

fn at_speed(setup: &Setup, speed: f64) -> Setup {
    Setup {
        speed: SpeedProfile::constant(speed),
        ..setup.clone()
    }
}

/// The result of the v_C search.
#[derive(Debug, Clone)]
pub struct CriticalSpeed<const N: usize = STATES> {
    /// v_C lies in [low, high]: at `high` the cycle persists, at `low` it collapses.
    pub low: f64,
    pub high: f64,
    /// The speed the down-sweep started from, and the higher starts given up because
    /// the motion there left the contact table [m/s].
    pub start: f64,
    pub derailed_starts: Vec<f64>,
    /// Every settling run: speed, hunting, amplitude of the front wheelset \[m\].
    pub runs: Vec<(f64, bool, f64)>,
    /// A state on the hunting cycle at `high`, and its time.
    pub cycle_at_high: Start<N>,
}

fn amplitude_of(o: &Outcome) -> f64 {
    match o {
        Outcome::Decayed => 0.0,
        Outcome::Settled(c) | Outcome::Unsettled { last: c, .. } => c.amplitude[0],
    }
}

/// The lowest speed a sweep may start from when the motion at the start speed leaves the
/// contact table: the start disturbance grows into the hunting cycle only above v_H, so
/// the start stays 2 m/s above it, rounded up to whole m/s.
pub fn lowest_sweep_start(v_h: f64) -> f64 {
    (v_h + 2.0).ceil()
}

/// v_C: from the hunting cycle at `start_speed`, lower the speed by `step`, each run
/// starting from the previous end state, until the cycle collapses; then bisect, each
/// run starting on the cycle at the upper end of the bracket, to `tolerance`.
///
/// The first run starts from `from` if given, else from the set-up's own disturbance.
/// Where the motion at the start speed leaves the contact table (the model's flange
/// climbing: soft parameters far above v_C), the start moves down by `step`, not below
/// `lowest_start`; the starts given up are listed in the result.
#[allow(clippy::too_many_arguments)]
pub fn critical_speed(
    setup: &Setup,
    table: &Arc<ContactTable>,
    from: Option<Start>,
    start_speed: f64,
    lowest_start: f64,
    step: f64,
    tolerance: f64,
    options: &SettleOptions,
) -> Result<CriticalSpeed, String> {
    let model = BogieSettling {
        setup: setup.clone(),
        table,
    };
    critical_speed_of(
        &model,
        from,
        start_speed,
        lowest_start,
        step,
        tolerance,
        options,
    )
}

/// [`critical_speed`] of any [`Settling`] model.
pub fn critical_speed_of<const N: usize, M: Settling<N>>(
    model: &M,
    from: Option<Start<N>>,
    start_speed: f64,
    lowest_start: f64,
    step: f64,
    tolerance: f64,
    options: &SettleOptions,
) -> Result<CriticalSpeed<N>, String> {
    let err = |e: M::Error| e.to_string();
    let mut start_speed = start_speed;
    let mut derailed_starts = Vec::new();
    let first = loop {
        match settle_model(&model.at_speed(start_speed), from, options) {
            Ok(first) => break first,
            Err(e) if e.left_table() && start_speed - step >= lowest_start => {
                derailed_starts.push(start_speed);
                start_speed -= step;
            }
            Err(e) if e.left_table() => {
                derailed_starts.push(start_speed);
                return Err(format!(
                    "the motion leaves the contact table at the start speed{} {} m/s, and the sweep starts no lower than {lowest_start} m/s: {e}",
                    if derailed_starts.len() > 1 { "s" } else { "" },
                    list_speeds(&derailed_starts)
                ));
            }
            Err(e) => return Err(err(e)),
        }
    };
    if !first.outcome.is_hunting(options) {
        return Err(format!(
            "no hunting cycle at the start speed {start_speed} m/s"
        ));
    }
    model.settled(start_speed, true, amplitude_of(&first.outcome));
    let mut runs = vec![(start_speed, true, amplitude_of(&first.outcome))];
    let (mut high, mut high_state) = (start_speed, first.as_start());
    // One settling run at `v` from the cycle at the bracket's top; a hunting run moves
    // the top (and the cycle state) down to `v`.
    let mut probe = |v: f64, high: &mut f64, high_state: &mut Start<N>| -> Result<bool, String> {
        let run = settle_model(&model.at_speed(v), Some(*high_state), options).map_err(err)?;
        let hunting = run.outcome.is_hunting(options);
        model.settled(v, hunting, amplitude_of(&run.outcome));
        runs.push((v, hunting, amplitude_of(&run.outcome)));
        if hunting {
            *high = v;
            *high_state = run.as_start();
        }
        Ok(hunting)
    };
    let mut step = step;
    let low;
    // The cycle's basin shrinks towards the fold: a collapse seen after a large speed
    // step may be the loss of the basin, not of the cycle. So every bracket's lower end
    // is verified from the cycle at its upper end, and the sweep resumes with 1 m/s
    // steps when the verification hunts.
    let mut rounds = 0;
    loop {
        rounds += 1;
        if rounds > 50 {
            return Err("v_C: the search did not settle on a bracket".into());
        }
        let mut v = high;
        let mut lo = loop {
            v -= step;
            if v <= 0.0 {
                return Err("the hunting cycle persists down to standstill".into());
            }
            if !probe(v, &mut high, &mut high_state)? {
                break v;
            }
        };
        while high - lo > tolerance {
            let mid = 0.5 * (lo + high);
            if !probe(mid, &mut high, &mut high_state)? {
                lo = mid;
            }
        }
        if !probe(lo, &mut high, &mut high_state)? {
            low = lo;
            break;
        }
        step = step.min(1.0);
    }
    Ok(CriticalSpeed {
        low,
        high,
        start: start_speed,
        derailed_starts,
        runs,
        cycle_at_high: high_state,
    })
}

/// The result of the v_S search.
#[derive(Debug, Clone)]
pub struct SymmetryBreaking {
    /// v_S lies in [low, high]: symmetric cycle at `low`, asymmetric (or the motion
    /// left the contact table) at `high`.
    pub low: f64,
    pub high: f64,
    pub runs: Vec<(f64, Cycle)>,
    /// Speeds of the search where the motion left the contact table (the model's flange
    /// climbing) [m/s]: not symmetric hunting, so they count as above v_S.
    pub derailed: Vec<f64>,
}

/// The settled cycle at `speed` from the set-up's own (small) disturbance; `None` when
/// the motion leaves the contact table.
fn settled_cycle(
    setup: &Setup,
    table: &Arc<ContactTable>,
    speed: f64,
    options: &SettleOptions,
) -> Result<Option<Cycle>, String> {
    let run = match settle(&at_speed(setup, speed), table, None, options) {
        Ok(run) => run,
        Err(e) if e.left_table() => return Ok(None),
        Err(e) => return Err(e.to_string()),
    };
    match run.outcome {
        Outcome::Settled(c) => Ok(Some(c)),
        Outcome::Decayed => Err(format!("the disturbance decays at {speed} m/s: no cycle")),
        Outcome::Unsettled { last, .. } => Ok(Some(last)),
    }
}

/// The highest speed the v_S search widens to [m/s] (the linear scan's top).
pub const HIGHEST_SEARCH_SPEED: f64 = 200.0;

/// v_S: bisection between a speed with a symmetric settled cycle and one with an
/// asymmetric cycle (both from the set-up's own disturbance), to `tolerance`. If the
/// cycle at `asymmetric` is still symmetric, that end moves up in 10 m/s steps. Motion
/// that leaves the contact table is not symmetric hunting: it counts as above v_S, so
/// v_S is where the symmetric cycle is lost, to an asymmetric one or to flange climbing
/// (soft parameters); the result lists those speeds.
pub fn symmetry_breaking_speed(
    setup: &Setup,
    table: &Arc<ContactTable>,
    symmetric: f64,
    asymmetric: f64,
    tolerance: f64,
    options: &SettleOptions,
) -> Result<SymmetryBreaking, String> {
    let symmetric_at = |c: &Option<Cycle>| c.as_ref().is_some_and(Cycle::is_symmetric);
    let describe = |c: &Option<Cycle>| match c {
        None => "the motion leaves the contact table",
        Some(c) if c.is_symmetric() => "symmetric",
        Some(_) => "asymmetric",
    };
    let lo_cycle = settled_cycle(setup, table, symmetric, options)?;
    let mut asymmetric = asymmetric;
    let mut hi_cycle = settled_cycle(setup, table, asymmetric, options)?;
    // Parameters that raise v_H raise v_S with it: widen the search upwards in 10 m/s
    // steps, to the linear scan's top speed.
    while symmetric_at(&hi_cycle) && asymmetric + 10.0 <= HIGHEST_SEARCH_SPEED {
        asymmetric += 10.0;
        hi_cycle = settled_cycle(setup, table, asymmetric, options)?;
    }
    if !symmetric_at(&lo_cycle) || symmetric_at(&hi_cycle) {
        return Err(format!(
            "no symmetry breaking between {symmetric} m/s ({}) and {asymmetric} m/s ({})",
            describe(&lo_cycle),
            describe(&hi_cycle)
        ));
    }
    let (mut runs, mut derailed) = (Vec::new(), Vec::new());
    let mut record = |speed: f64, c: Option<Cycle>| match c {
        Some(c) => runs.push((speed, c)),
        None => derailed.push(speed),
    };
    record(symmetric, lo_cycle);
    record(asymmetric, hi_cycle);
    let (mut low, mut high) = (symmetric, asymmetric);
    while high - low > tolerance {
        let mid = 0.5 * (low + high);
        let c = settled_cycle(setup, table, mid, options)?;
        if symmetric_at(&c) {
            low = mid;
        } else {
            high = mid;
        }
        record(mid, c);
    }
    Ok(SymmetryBreaking {
        low,
        high,
        runs,
        derailed,
    })
}

/// The quick ramp estimates of v_C (see [`ramp_estimate`]) [m/s].
#[derive(Debug, Clone, PartialEq)]
pub struct RampEstimate {
    /// Where the hunting collapses: the speed at which the front wheelset's amplitude per
    /// period falls below half the largest amplitude per period since the end of the
    /// hold, the last time before the motion has decayed (the cycle grows while the
    /// speed falls, 5.5 → 8.2 mm on the reference table, before it collapses): the
    /// middle of the collapse a ramp plot shows.
    pub collapse: f64,
    /// Where the motion has decayed: the speed at which max |y| of the front wheelset
    /// over the last `window` s falls below 10 % of its value at the end of the hold,
    /// and stays there (several m/s below the collapse, as the decay takes time).
    pub decayed: f64,
    /// The speed held before the ramp [m/s] (lower than asked when the motion left the
    /// contact table during the hold at the higher speeds).
    pub speed: f64,
    /// States passed on the way down, one at each multiple of [`RAMP_STATE_SPACING`]
    /// m/s (where the v_C sweep can start on the branch the ramp followed).
    pub states: Vec<Start>,
}

/// Spacing of the states a ramp keeps [m/s].
pub const RAMP_STATE_SPACING: f64 = 5.0;

/// A swing must reverse by this fraction of the hold's amplitude to count as an
/// extremum: the small bumps of flange impacts are not half periods.
const SWING_HYSTERESIS: f64 = 0.1;

/// Amplitudes per period of an oscillation from its extrema: an extremum is confirmed
/// once the signal has moved back from it by `hysteresis`; each half period's swing is
/// half the distance between successive extrema, and the amplitude per period the mean
/// of the last two swings. `scripts/ramp_test.py` implements the same rule.
#[derive(Debug, Clone)]
pub struct SwingTracker {
    hysteresis: f64,
    /// The running extreme since the last confirmed extremum: (time, value), and
    /// whether the signal is rising (looking for a maximum).
    candidate: Option<(f64, f64, bool)>,
    /// (time, value) of the last confirmed extremum.
    last_extremum: Option<(f64, f64)>,
    last_swing: Option<f64>,
}

impl SwingTracker {
    pub fn new(hysteresis: f64) -> Self {
        Self {
            hysteresis,
            candidate: None,
            last_extremum: None,
            last_swing: None,
        }
    }

    /// Feeds one sample. When an extremum is confirmed and two swings are known, returns
    /// the amplitude per period over the last two swings, with the time of their middle
    /// extremum (the centre of that period).
    pub fn push(&mut self, t: f64, y: f64) -> Option<(f64, f64)> {
        let Some((tc, yc, rising)) = self.candidate else {
            self.candidate = Some((t, y, true));
            return None;
        };
        let beyond = if rising { y >= yc } else { y <= yc };
        if beyond {
            self.candidate = Some((t, y, rising));
            return None;
        }
        if (y - yc).abs() < self.hysteresis {
            return None;
        }
        // (tc, yc) is an extremum; the signal now runs the other way from y.
        self.candidate = Some((t, y, !rising));
        let (t_previous, previous) = self.last_extremum.replace((tc, yc))?;
        let swing = 0.5 * (yc - previous).abs();
        let before = self.last_swing.replace(swing)?;
        Some((t_previous, 0.5 * (swing + before)))
    }
}

/// The quick ramp estimates of v_C: hold `speed` for `hold` s (reaching the hunting
/// cycle), then lower it at `deceleration` m/s². The amplitude at the end of the hold
/// is (max − min)/2 of the front wheelset's lateral motion over the last `window` s of
/// it; see [`RampEstimate`] for the two speeds read from the ramp. Where the motion
/// leaves the contact table during the hold, the held speed moves down by `step`, not
/// below `lowest_start`, as for [`critical_speed`]. A collapse or a decay that grows
/// back (irregular flange motion, bursts) is forgotten: both speeds are those of the
/// last fall before the motion stays decayed, and the ramp goes on at least down to
/// `unstable_above` (v_H), above which the centred running is unstable.
#[allow(clippy::too_many_arguments)]
pub fn ramp_estimate(
    setup: &Setup,
    table: &Arc<ContactTable>,
    speed: f64,
    unstable_above: f64,
    lowest_start: f64,
    step: f64,
    hold: f64,
    deceleration: f64,
    window: f64,
) -> Result<RampEstimate, String> {
    let mut speed = speed;
    let mut derailed = Vec::new();
    loop {
        match ramp_from(
            setup,
            table,
            speed,
            unstable_above,
            hold,
            deceleration,
            window,
        ) {
            Err(Derailed::DuringHold(_)) if speed - step >= lowest_start => {
                derailed.push(speed);
                speed -= step;
            }
            Err(Derailed::DuringHold(e)) => {
                derailed.push(speed);
                return Err(format!(
                    "the motion leaves the contact table during the hold at {} m/s, and the ramp starts no lower than {lowest_start} m/s: {e}",
                    list_speeds(&derailed)
                ));
            }
            Err(Derailed::No(e)) => return Err(e),
            Ok(estimate) => return Ok(estimate),
        }
    }
}

/// "135, 130 and 125" [m/s].
fn list_speeds(speeds: &[f64]) -> String {
    let text: Vec<String> = speeds.iter().map(|v| v.to_string()).collect();
    match text.split_last() {
        Some((last, rest)) if !rest.is_empty() => format!("{} and {last}", rest.join(", ")),
        _ => text.join(""),
    }
}

/// Why a ramp failed: the hold left the contact table, or anything else.
enum Derailed {
    DuringHold(String),
    No(String),
}

fn ramp_from(
    setup: &Setup,
    table: &Arc<ContactTable>,
    speed: f64,
    unstable_above: f64,
    hold: f64,
    deceleration: f64,
    window: f64,
) -> Result<RampEstimate, Derailed> {
    let ramp = Setup {
        speed: SpeedProfile::ramp(speed, -deceleration.abs(), hold),
        ..setup.clone()
    };
    let speed_at = |t: f64| speed - deceleration.abs() * (t - hold).max(0.0);
    let mut simulation = ramp
        .build(table.clone())
        .map_err(|e| Derailed::No(e.to_string()))?;
    let t_end = hold + speed / deceleration.abs() * 0.98;
    let dt = 1e-3;
    let mut samples: Vec<(f64, f64)> = Vec::new();
    let (mut collapse, mut decayed) = (None, None);
    // At the end of the hold: max |y| and the swing tracker.
    let mut at_hold: Option<(f64, SwingTracker)> = None;
    let mut largest_per_period = 0.0f64;
    let mut states: Vec<Start> = Vec::new();
    let run = simulation.run(t_end, dt, |t, x| {
        samples.push((t, x[LATERAL[0]]));
        let v = speed_at(t);
        let mark = (v / RAMP_STATE_SPACING).floor() * RAMP_STATE_SPACING;
        let mark_of = |s: &Start| (s.speed / RAMP_STATE_SPACING).floor() * RAMP_STATE_SPACING;
        if t >= hold && states.last().is_none_or(|s| mark_of(s) > mark) && v - mark < 0.01 {
            states.push(Start {
                state: *x,
                time: t,
                speed: v,
            });
        }
        if at_hold.is_none() && t >= hold {
            let w: Vec<f64> = samples
                .iter()
                .filter(|s| s.0 >= hold - window)
                .map(|s| s.1)
                .collect();
            let max = w.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            let min = w.iter().copied().fold(f64::INFINITY, f64::min);
            let amplitude = 0.5 * (max - min);
            let mut tracker = SwingTracker::new(SWING_HYSTERESIS * amplitude);
            for &(ts, ys) in samples.iter().filter(|s| s.0 >= hold - window && s.0 < t) {
                tracker.push(ts, ys);
            }
            let peak = w.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            at_hold = Some((peak, tracker));
        }
        if let Some((peak, tracker)) = at_hold.as_mut() {
            if let Some((centre, per_period)) = tracker.push(t, x[LATERAL[0]]) {
                if centre >= hold - window {
                    largest_per_period = largest_per_period.max(per_period);
                }
                // A dip that grows back (irregular motion, a burst) is no collapse: the
                // collapse is the last fall below half before the motion has decayed.
                if decayed.is_none() && per_period >= 0.5 * largest_per_period {
                    collapse = None;
                }
                if collapse.is_none() && centre > hold && per_period < 0.5 * largest_per_period {
                    collapse = Some(speed_at(centre));
                }
            }
            if t >= hold + window {
                let recent = samples.iter().rev().take_while(|s| s.0 >= t - window);
                let now = recent.fold(0.0f64, |m, s| m.max(s.1.abs()));
                if now < 0.1 * *peak {
                    decayed = decayed.or(Some(speed_at(t)));
                } else {
                    decayed = None;
                }
            }
            if collapse.is_some() && decayed.is_some() && speed_at(t) < unstable_above {
                return Err("collapsed".to_string());
            }
        }
        Ok(())
    });
    match (collapse, decayed, run) {
        (Some(collapse), Some(decayed), _) => Ok(RampEstimate {
            collapse,
            decayed,
            speed,
            states,
        }),
        (_, _, Err(e)) if e.left_table() && simulation.time() < hold => {
            Err(Derailed::DuringHold(e.to_string()))
        }
        (_, _, Err(e)) if !e.to_string().contains("collapsed") => Err(Derailed::No(e.to_string())),
        _ => Err(Derailed::No(
            "the hunting motion did not collapse during the ramp".into(),
        )),
    }
}

/// Growth rate [1/s] of a small lateral disturbance `amplitude` \[m\] of the front
/// wheelset at `speed`: the slope of log(peak |y|) over time, fitted by least squares to
/// the peaks of the last two thirds of `duration` (> 0: growing, < 0: decaying).
pub fn growth_rate(
    setup: &Setup,
    table: &Arc<ContactTable>,
    speed: f64,
    amplitude: f64,
    duration: f64,
) -> Result<f64, String> {
    let run = Setup {
        speed: SpeedProfile::constant(speed),
        disturbances: vec![crate::Disturbance {
            body: Body::Front,
            coordinate: Coordinate::Lateral,
            value: amplitude,
        }],
        ..setup.clone()
    };
    let mut simulation = run.build(table.clone()).map_err(|e| e.to_string())?;
    let mut samples = Vec::new();
    simulation
        .run(duration, 5e-4, |t, x| {
            samples.push((t, x[LATERAL[0]]));
            Ok(())
        })
        .map_err(|e| e.to_string())?;
    let peaks: Vec<(f64, f64)> = samples
        .windows(3)
        .filter(|w| w[1].0 > duration / 3.0)
        .filter(|w| {
            w[1].1.abs() > w[0].1.abs() && w[1].1.abs() >= w[2].1.abs() && w[1].1.abs() > 0.0
        })
        .map(|w| (w[1].0, w[1].1.abs().ln()))
        .collect();
    if peaks.len() < 4 {
        return Err(format!(
            "too few oscillation peaks at {speed} m/s to fit a growth rate"
        ));
    }
    let n = peaks.len() as f64;
    let (st, sl) = peaks
        .iter()
        .fold((0.0, 0.0), |(a, b), p| (a + p.0, b + p.1));
    let (mt, ml) = (st / n, sl / n);
    let (num, den) = peaks.iter().fold((0.0, 0.0), |(a, b), p| {
        (a + (p.0 - mt) * (p.1 - ml), b + (p.0 - mt).powi(2))
    });
    Ok(num / den)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sampled(f: impl Fn(f64) -> f64) -> Vec<(f64, [f64; 3])> {
        (0..4000)
            .map(|k| {
                let t = k as f64 * 5e-4;
                let y = f(t);
                (t, [y, y, y])
            })
            .collect()
    }

    /// A decaying oscillation about an offset with a small ripple: the tracker finds
    /// each half period's swing, ignores the ripple, and the amplitude per period falls
    /// below half where the envelope does.
    #[test]
    fn swing_tracker_measures_amplitude_per_period() {
        let (a0, tau, f) = (5e-3, 2.0, 4.0);
        let y = |t: f64| {
            -6e-4
                + a0 * (-t / tau).exp() * (std::f64::consts::TAU * f * t).cos()
                + 1e-4 * (std::f64::consts::TAU * 60.0 * t).sin()
        };
        let mut tracker = SwingTracker::new(0.1 * a0);
        let mut found = Vec::new();
        // 4 s: the envelope stays above twice the hysteresis (smaller swings are not
        // confirmed, by design).
        for k in 0..=4_000 {
            let t = k as f64 * 1e-3;
            if let Some(e) = tracker.push(t, y(t)) {
                found.push(e);
            }
        }
        // One extremum per half period (8 per second, the first two only start the
        // count), none of the ripple's 120.
        assert!(found.len() >= 29 && found.len() <= 31, "{}", found.len());
        for &(t, a) in &found {
            // Extrema at multiples of 1/8 s (within the ripple's shift).
            let half_periods = t * 2.0 * f;
            assert!(
                (half_periods - half_periods.round()).abs() < 0.05,
                "t = {t}"
            );
            // The mean of two swings centred on t is the envelope at t to within the
            // curvature of the decay over a period (cosh(T/4τ) − 1 ≈ 1e-3) and the
            // ripple, which shifts each extremum by at most its 1e-4 amplitude.
            let envelope = a0 * (-t / tau).exp();
            assert!(
                (a - envelope).abs() < 2e-3 * envelope + 1e-4,
                "t = {t}: {a} vs {envelope}"
            );
        }
        let largest = found[0].1;
        let first_below = found.iter().find(|e| e.1 < 0.5 * largest).unwrap().0;
        let expected = found[0].0 + tau * 2f64.ln();
        assert!(
            (first_below - expected).abs() <= 0.125 + 1e-9,
            "{first_below} vs {expected}"
        );
    }

    #[test]
    fn detects_a_symmetric_cycle() {
        let omega = 2.0 * std::f64::consts::PI * 4.7;
        // A non-sinusoidal cycle that is still mirror-symmetric: x(t + T/2) = −x(t).
        let c = measure(&sampled(|t| {
            3e-3 * (omega * t).sin() + 1e-3 * (3.0 * omega * t).sin()
        }));
        assert!((c.period - 1.0 / 4.7).abs() < 1e-4, "{}", c.period);
        assert!(c.offset[0].abs() < 1e-6 && c.mirror_error < 0.01, "{c:?}");
        assert!(c.is_symmetric());
    }

    #[test]
    fn detects_an_asymmetric_cycle() {
        let omega = 2.0 * std::f64::consts::PI * 4.7;
        // Offset 0.6 mm: asymmetric.
        let c = measure(&sampled(|t| -6e-4 + 5.5e-3 * (omega * t).sin()));
        assert!((c.offset[0] + 6e-4).abs() < 1e-5 && !c.is_symmetric());
        // No offset but a second harmonic: the mean is near zero, yet x(t + T/2) ≠ −x(t).
        let c = measure(&sampled(|t| {
            3e-3 * (omega * t).sin() + 1.5e-3 * (2.0 * omega * t).cos()
        }));
        assert!(c.mirror_error > 0.3 && !c.is_symmetric(), "{c:?}");
    }

    /// Windows of 2 s with the given front amplitudes and offsets [mm].
    fn windows(amplitudes: &[f64], offsets: &[f64]) -> std::collections::VecDeque<Window> {
        amplitudes
            .iter()
            .zip(offsets)
            .enumerate()
            .map(|(k, (&a, &o))| Window {
                amplitude: a * 1e-3,
                offset: o * 1e-3,
                state: [k as f64; STATES],
                time: 2.0 * k as f64,
            })
            .collect()
    }

    #[test]
    fn irregular_flange_motion_is_told_from_a_decay_past_a_fold() {
        let centred = [0.0; 10];
        // The slow passage past the ghost of a fold: a steady decay, never irregular,
        // however slow (0.3 % per window).
        let ghost: Vec<f64> = (0..10).map(|k| 5.0 * 0.997f64.powi(k)).collect();
        let noise = SettleOptions::default().relative_change;
        assert!(!irregularity(&windows(&ghost, &centred), noise).0);
        // Intermittent bursts (the reference table, k1 = 1.64e6 at 135 m/s): collapses to
        // 0.2 mm that grow back to 5.9 mm. Irregular; the continuation starts inside the
        // largest burst.
        let bursts = [5.87, 0.57, 1.2, 2.58, 5.28, 5.88, 0.19, 0.59, 1.34, 3.76];
        let (irregular, peak) = irregularity(&windows(&bursts, &centred), noise);
        assert!(irregular);
        assert_eq!(
            (peak.amplitude, peak.time, peak.state[0]),
            (5.88e-3, 10.0, 5.0)
        );
        // An asymmetric cycle flipping from rail to rail: the amplitude barely changes,
        // the offset swings by ±0.5 mm.
        let flipping = [5.05, 5.04, 4.87, 5.04, 5.05, 4.87, 5.04, 5.04, 4.82, 4.91];
        let offsets = [
            -0.50, 0.50, -0.60, 0.50, -0.50, 0.60, -0.49, 0.49, -0.27, -0.64,
        ];
        assert!(irregularity(&windows(&flipping, &offsets), noise).0);
        // An asymmetric cycle whose amplitude wanders by ±0.5 % and never settles (the
        // reference table, k2 −10 %, D3 +10 % at 135 m/s): sustained, irregular.
        let wandering = [
            5.08, 5.123, 5.079, 5.128, 5.079, 5.123, 5.087, 5.108, 5.105, 5.111,
        ];
        assert!(irregularity(&windows(&wandering, &centred), noise).0);
        // A beat that dies out (the later half's largest below half the earlier
        // half's) is a decay, not sustained motion.
        let dying = [4.0, 2.0, 3.5, 1.5, 3.0, 1.0, 1.6, 0.5, 1.2, 0.3];
        assert!(!irregularity(&windows(&dying, &centred), noise).0);
        // Changes within the settling tolerance (0.1 %) are a settling cycle's noise.
        let settled = [
            5.0, 5.002, 4.999, 5.001, 5.0, 5.002, 4.999, 5.001, 5.0, 5.001,
        ];
        assert!(!irregularity(&windows(&settled, &centred), noise).0);
        assert!(!irregularity::<STATES>(&std::collections::VecDeque::new(), noise).0);
    }

    #[test]
    fn irregular_motion_above_the_hunting_amplitude_counts_as_hunting() {
        let options = SettleOptions::default();
        let last = measure(&sampled(|t| 1e-4 * t.sin()));
        let unsettled = |irregular, recent_peak| Outcome::Unsettled {
            last,
            growing: false,
            converging: false,
            irregular,
            recent_peak,
        };
        assert!(unsettled(true, 5e-3).is_hunting(&options));
        assert!(!unsettled(true, 0.5 * options.hunting).is_hunting(&options));
        assert!(!unsettled(false, 5e-3).is_hunting(&options));
    }

    #[test]
    fn speeds_are_listed_in_words() {
        assert_eq!(list_speeds(&[135.0]), "135");
        assert_eq!(list_speeds(&[135.0, 130.0]), "135 and 130");
        assert_eq!(list_speeds(&[135.0, 130.0, 125.5]), "135, 130 and 125.5");
    }
}
