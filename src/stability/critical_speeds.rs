//! The searches for the critical speeds from settled motion: v_C, where the hunting cycle
//! collapses as the speed is lowered (on any [`Settling`] model: the bogie here, the
//! wagon in `stability::wagon`), and v_S, where the settled cycle becomes asymmetric.

use std::sync::Arc;

use crate::bogie::state::STATES;
use crate::simulation::Setup;
use crate::table::ContactTable;

use super::cycles::{
    at_speed, list_speeds, settle, settle_model, BogieSettling, Cycle, LeavesTable, Outcome,
    SettleOptions, Settling, Start,
};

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

/// How [`critical_speed_of`]'s error begins when its start's motion does not hunt.
pub const NO_CYCLE_AT_START: &str = "no hunting cycle at the start speed";

/// How [`critical_speed_of`]'s error begins when every start's motion leaves the table.
pub const LEAVES_AT_START: &str = "the motion leaves the contact table at the start speed";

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
                    "{LEAVES_AT_START}{} {} m/s, and the sweep starts no lower than {lowest_start} m/s: {e}",
                    if derailed_starts.len() > 1 { "s" } else { "" },
                    list_speeds(&derailed_starts)
                ));
            }
            Err(e) => return Err(err(e)),
        }
    };
    if !first.outcome.is_hunting(options) {
        let higher = if derailed_starts.is_empty() {
            String::new()
        } else {
            format!(
                ", the highest whose motion stays on the contact table ({} m/s leave it)",
                list_speeds(&derailed_starts)
            )
        };
        let motion = match first.outcome {
            Outcome::Decayed => "decays to rest".to_string(),
            _ => format!(
                "stays at an amplitude of {:.4} mm, not hunting",
                amplitude_of(&first.outcome) * 1e3
            ),
        };
        return Err(format!(
            "{NO_CYCLE_AT_START} {start_speed} m/s{higher}: the start's motion {motion}"
        ));
    }
    model.settled(start_speed, true, amplitude_of(&first.outcome));
    let mut runs = vec![(start_speed, true, amplitude_of(&first.outcome))];
    let (mut high, mut high_state) = (start_speed, first.as_start());
    let mut high_amplitude = amplitude_of(&first.outcome);
    // One settling run at `v` from the cycle at the bracket's top; a hunting run moves
    // the top (and the cycle state) down to `v`.
    let mut probe = |v: f64, high: &mut f64, high_state: &mut Start<N>| -> Result<bool, String> {
        let run = settle_model(&model.at_speed(v), Some(*high_state), options).map_err(err)?;
        let amplitude = amplitude_of(&run.outcome);
        let hunting = run.outcome.is_hunting(options)
            && options
                .collapse
                .is_none_or(|fraction| amplitude >= fraction * high_amplitude);
        model.settled(v, hunting, amplitude);
        runs.push((v, hunting, amplitude));
        if hunting {
            *high = v;
            *high_state = run.as_start();
            high_amplitude = amplitude;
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

/// Why the v_S search gives no bracket.
#[derive(Debug, Clone, PartialEq)]
pub enum NoSymmetryBreaking {
    /// The settled cycle is symmetric at every speed searched, up to this one [m/s]: v_S
    /// lies above it, and the symmetric cycle is the flange cycle v_C starts on.
    SymmetricUpTo(f64),
    /// Anything else (no symmetric cycle at the lower end, a run that failed).
    Failed(String),
}

impl std::fmt::Display for NoSymmetryBreaking {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::SymmetricUpTo(v) => write!(
                f,
                "above {v} m/s: the settled cycle is symmetric at every speed of the search"
            ),
            Self::Failed(e) => f.write_str(e),
        }
    }
}

impl From<String> for NoSymmetryBreaking {
    fn from(e: String) -> Self {
        Self::Failed(e)
    }
}

/// v_S: bisection between a speed with a symmetric settled cycle and one with an
/// asymmetric cycle (both from the set-up's own disturbance), to `tolerance`. If the
/// cycle at `asymmetric` is still symmetric, that end moves up in 10 m/s steps. Motion
/// that leaves the contact table is not symmetric hunting: it counts as above v_S, so
/// v_S is where the symmetric cycle is lost, to an asymmetric one or to flange climbing
/// (soft parameters); the result lists those speeds. A cycle still symmetric at
/// [`HIGHEST_SEARCH_SPEED`] is [`NoSymmetryBreaking::SymmetricUpTo`] that speed.
pub fn symmetry_breaking_speed(
    setup: &Setup,
    table: &Arc<ContactTable>,
    symmetric: f64,
    asymmetric: f64,
    tolerance: f64,
    options: &SettleOptions,
) -> Result<SymmetryBreaking, NoSymmetryBreaking> {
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
    if symmetric_at(&lo_cycle) && symmetric_at(&hi_cycle) {
        return Err(NoSymmetryBreaking::SymmetricUpTo(asymmetric));
    }
    if !symmetric_at(&lo_cycle) {
        return Err(NoSymmetryBreaking::Failed(format!(
            "no symmetric cycle at the search's lower end, {symmetric:.2} m/s ({})",
            describe(&lo_cycle)
        )));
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
