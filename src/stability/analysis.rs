//! `bogie stability`: the three characteristic speeds with their settings and timings,
//! and `bogie bifurcation`: settled amplitudes against speed on an up- and a down-sweep.

use std::sync::Arc;
use std::time::Instant;

use crate::bogie::model::Bogie;
use crate::bogie::params::{Parameters, PARAMETERS};
use crate::bogie::speed::SpeedProfile;
use crate::integrator::{IntegratorOptions, Method};
use crate::simulation::Setup;
use crate::support::progress::Progress;
use crate::support::workers;
use crate::table::ContactTable;

use super::critical_speeds::{
    critical_speed, lowest_sweep_start, symmetry_breaking_speed, CriticalSpeed, NoSymmetryBreaking,
    SymmetryBreaking, LEAVES_AT_START, NO_CYCLE_AT_START,
};
use super::cycles::{growth_rate, settle, Outcome, SettleOptions, Start};
use super::linear::{hopf_speed, Mode};
use super::ramp::{ramp_estimate, RampEstimate, RAMP_STATE_SPACING};

/// Settings of the analysis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StabilitySettings {
    /// Linear scan range and its number of intervals [m/s].
    pub scan_low: f64,
    pub scan_high: f64,
    pub scan_steps: usize,
    /// Bracket widths [m/s].
    pub hopf_tolerance: f64,
    pub bracket: f64,
    /// Start of the down-sweep for v_C and its step [m/s].
    pub sweep_start: f64,
    pub sweep_step: f64,
    /// Highest speed searched for v_S [m/s].
    pub asymmetric_speed: f64,
    /// The quick ramp: held speed, hold time, deceleration.
    pub ramp_speed: f64,
    pub ramp_hold: f64,
    pub ramp_deceleration: f64,
    pub settle: SettleOptions,
    /// Threads the analysis may use (1: each part in turn, for a study whose samples
    /// run in parallel already). The results do not depend on it.
    pub threads: usize,
}

impl Default for StabilitySettings {
    fn default() -> Self {
        Self {
            scan_low: 20.0,
            scan_high: 200.0,
            scan_steps: 36,
            hopf_tolerance: 0.01,
            bracket: 0.05,
            sweep_start: 135.0,
            sweep_step: 5.0,
            asymmetric_speed: 140.0,
            ramp_speed: 135.0,
            ramp_hold: 15.0,
            ramp_deceleration: 3.0,
            settle: SettleOptions::default(),
            threads: std::thread::available_parallelism().map_or(1, |n| n.get()),
        }
    }
}

/// Everything `bogie stability` reports. The nonlinear parts fail one by one: a part
/// that fails (the motion leaves the contact table, a search that finds no cycle) holds
/// its error, and the others are still reported.
#[derive(Debug, Clone)]
pub struct StabilityReport {
    /// v_H and the hunting frequency. Only on a curve can it fail with the rest still
    /// run (the curving state lost before any crossing, `docs/track.md`); on the
    /// straight a failed linear analysis fails the whole.
    pub hopf: Result<Mode, String>,
    /// The least-damped oscillatory mode on the linear scan.
    pub modes: Vec<Mode>,
    /// Growth rates [1/s] of a 1e-5 m disturbance 1 m/s below and above v_H.
    pub growth: Result<(f64, f64), String>,
    pub critical: Result<CriticalSpeed, String>,
    /// The fold of another branch of cycles the first down-sweep followed, above v_C
    /// (see [`analyse`]) [m/s].
    pub upper_fold: Option<(f64, f64)>,
    /// Below v_C, the branches of cycles the down-sweep's cycle does not reach, each
    /// below the one before (see [`lower_branches`]), and why the search for a further
    /// one failed, if it did. On the straight only (empty on a curve).
    pub lower_branches: (Vec<LowerBranch>, Option<String>),
    pub ramp: Result<RampEstimate, String>,
    /// v_S; `None` on a curve, which breaks the symmetry itself (every cycle there is
    /// asymmetric, about the curving state). A cycle symmetric up to the search's top
    /// speed is a result (v_S lies above it), not a failure.
    pub symmetry: Option<Result<SymmetryBreaking, NoSymmetryBreaking>>,
    /// Wall times \[s\]: linear analysis, v_C, ramp, v_S, total.
    pub seconds: [f64; 5],
    /// The integration method and its options of every simulation of the analysis.
    pub method: Method,
    pub integrator: IntegratorOptions,
    /// The v_C search's [`SettleOptions::collapse`] (on a curve).
    pub collapse: Option<f64>,
}

impl StabilityReport {
    /// The failed parts, by the name of their quantity, with their errors.
    pub fn errors(&self) -> Vec<(&'static str, &str)> {
        let mut errors = Vec::new();
        if let Err(e) = &self.hopf {
            errors.push(("v_H", e.as_str()));
        }
        if let Err(e) = &self.critical {
            errors.push(("v_C", e.as_str()));
        }
        if let Err(e) = &self.ramp {
            errors.push(("v_C_ramp", e.as_str()));
        }
        if let Some(e) = &self.lower_branches.1 {
            errors.push(("v_C_lower_branches", e.as_str()));
        }
        if let Some(Err(NoSymmetryBreaking::Failed(e))) = &self.symmetry {
            errors.push(("v_S", e.as_str()));
        }
        // Without v_H the growth rates have no speeds: one reason, said once.
        if let (Err(e), Ok(_)) = (&self.growth, &self.hopf) {
            errors.push(("growth_rate", e.as_str()));
        }
        errors
    }
}

/// The linear part alone: v_H with its hunting frequency, and the least-damped mode on
/// the scan (milliseconds; what a study of v_H needs).
pub fn linear_analysis(
    setup: &Setup,
    table: &Arc<ContactTable>,
    s: &StabilitySettings,
) -> Result<(Mode, Vec<Mode>), String> {
    let mut bogie = Bogie::new(
        setup.params,
        table.clone(),
        SpeedProfile::constant(100.0),
        setup.model,
    )
    .map_err(|e| e.to_string())?;
    bogie
        .set_track(setup.track.clone())
        .map_err(|e| e.to_string())?;
    bogie.set_dampers(setup.dampers.clone());
    hopf_speed(
        &bogie,
        s.scan_low,
        s.scan_high,
        s.scan_steps,
        s.hopf_tolerance,
        s.threads,
    )
}

/// The `--linear-only --json` object: the linear part of [`StabilityReport::to_json`]
/// (`hopf` `None` where it failed, on a curve).
pub fn linear_json(
    hopf: Option<&Mode>,
    modes: &[Mode],
    table: &ContactTable,
    s: &StabilitySettings,
    params: &Parameters,
    seconds: f64,
) -> serde_json::Value {
    serde_json::json!({
        "v_H": hopf.map(|m| m.speed),
        "hunting_frequency_hz": hopf.map(|m| m.frequency),
        "table": table.source_name(),
        "table_sha256": table.sha256(),
        "parameters": parameter_values(params),
        "settings": {
            "linear_scan": [s.scan_low, s.scan_high, s.scan_steps],
            "v_H_tolerance": s.hopf_tolerance,
        },
        "least_damped_mode": modes.iter().map(|m| serde_json::json!({"V": m.speed, "real": m.real, "frequency_hz": m.frequency})).collect::<Vec<_>>(),
        "seconds": {"linear": seconds, "total": seconds}
    })
}

/// `f()` and its wall time [s].
fn timed<R>(f: impl FnOnce() -> R) -> (R, f64) {
    let start = Instant::now();
    let result = f();
    (result, start.elapsed().as_secs_f64())
}

/// How far above the ramp's collapse a v_C means another branch [m/s]: the ramp's lag
/// behind the settled cycle is 4.2 m/s on the reference table.
pub const BRANCH_GAP: f64 = 10.0;

/// On a curve, the fraction of the bracket top's amplitude below which the v_C search
/// counts the cycle as collapsed ([`SettleOptions::collapse`]): the ramp's half.
pub const CURVE_COLLAPSE: f64 = 0.5;

/// Runs the analysis; v_C, the ramp and v_S run in parallel with each other.
///
/// v_C and the ramp start on the flange cycle, which exists from v_S on: a start below
/// v_S + 2 m/s finds the small cycle born at v_H instead, and its collapse is not v_C.
/// Both start at the settings' speeds and move down in sweep steps where the motion
/// leaves the contact table, not below v_H + 2 m/s; a part whose start ends up below
/// v_S + 2 m/s (parameters that raised v_H and v_S, or a lowered start) runs again from
/// ⌈v_S + 2⌉ (just above v_S: far above it the flange motion may not settle at all).
/// Without v_S, v_C and the ramp are not reported: their start cannot be checked.
///
/// On a curve (`setup.track`, a constant curve) every part runs about the curving state:
/// the linear analysis linearises about it, and every run starts in it at its own speed,
/// disturbed by the set-up's disturbances, or where it has none (the bogie hunts there)
/// in the centred running ([`begin`](super::cycles::begin)). There is no v_S (the curve
/// breaks the symmetry), so no start is checked against it; the branch check against
/// the ramp stays. v_C is where the hunting cycle collapses, to rest or to less than
/// [`CURVE_COLLAPSE`] of its amplitude: on a curve a small oscillation about the curving
/// state may remain below it (on the project's table an irregular one of 0.1 to 0.3 mm
/// at about 14 Hz, in the table's contact jumps), which is not hunting. Where v_C lies
/// above ⌈v_H + 2⌉, or where the sweep found no cycle at its start, another down-sweep
/// starts there, on the cycle born at v_H; its fold, if lower, is v_C and the first the
/// upper fold. A ramp that failed runs again from there too. Where the linear analysis
/// finds no v_H (the curving state lost before any crossing), the rest still runs: the
/// starts may move down to the scan's lowest speed, and the ramp goes on until the
/// motion has decayed.
pub fn analyse(
    setup: &Setup,
    table: &Arc<ContactTable>,
    s: &StabilitySettings,
) -> Result<StabilityReport, String> {
    let start = Instant::now();
    let on_curve = setup.track.is_some();
    let on_a_curve;
    let s = if on_curve {
        on_a_curve = StabilitySettings {
            settle: SettleOptions {
                collapse: Some(CURVE_COLLAPSE),
                ..s.settle
            },
            ..*s
        };
        &on_a_curve
    } else {
        s
    };
    let curving;
    let setup = if on_curve {
        curving = Setup {
            initial_state: crate::simulation::InitialState::Curving,
            ..setup.clone()
        };
        &curving
    } else {
        setup
    };
    let (hopf, modes) = match linear_analysis(setup, table, s) {
        Ok((hopf, modes)) => (Ok(hopf), modes),
        Err(e) if on_curve => (Err(e), Vec::new()),
        Err(e) => return Err(e),
    };
    let linear_time = start.elapsed().as_secs_f64();
    let v_h = hopf.as_ref().ok().map(|m| m.speed);
    let critical_from = |start: f64, lowest: f64| {
        timed(|| {
            critical_speed(
                setup,
                table,
                None,
                start,
                lowest,
                s.sweep_step,
                s.bracket,
                &s.settle,
            )
        })
    };
    let ramp_from = |start: f64, lowest: f64| {
        timed(|| {
            ramp_estimate(
                setup,
                table,
                start,
                // Without v_H (on a curve) the ramp goes on until the motion has decayed.
                v_h.unwrap_or(0.0),
                lowest,
                s.sweep_step,
                s.ramp_hold,
                s.ramp_deceleration,
                0.5,
            )
        })
    };
    // Without v_H (on a curve) the starts may move down to the linear scan's lowest
    // speed.
    let lowest_start = v_h.map_or(s.scan_low, lowest_sweep_start);
    let critical_part = || critical_from(s.sweep_start, lowest_start);
    let ramp_part = || ramp_from(s.ramp_speed, lowest_start);
    let growth_part = || -> Result<(f64, f64), String> {
        let v_h = v_h.ok_or("no v_H to take them about")?;
        Ok((
            growth_rate(setup, table, v_h - 1.0, 1e-5, 6.0)?,
            growth_rate(setup, table, v_h + 1.0, 1e-5, 6.0)?,
        ))
    };
    let symmetry_part = || {
        let (true, Some(v_h)) = (!on_curve, v_h) else {
            return (None, 0.0);
        };
        let (v_s, seconds) = timed(|| {
            symmetry_breaking_speed(
                setup,
                table,
                v_h + 1.0,
                s.asymmetric_speed,
                s.bracket,
                &s.settle,
            )
        });
        (Some(v_s), seconds)
    };
    // v_C, the ramp and the growth rates in parallel with v_S, or each in turn.
    let (critical, ramp, growth, symmetry) = if s.threads > 1 {
        std::thread::scope(|scope| {
            let c = workers::beside(scope, critical_part);
            let r = workers::beside(scope, ramp_part);
            let g = workers::beside(scope, growth_part);
            let sym = symmetry_part();
            let failed = |_| "an analysis thread failed".to_string();
            Ok::<_, String>((
                c.join().map_err(failed)?,
                r.join().map_err(failed)?,
                g.join().map_err(failed)?,
                sym,
            ))
        })?
    } else {
        (critical_part(), ramp_part(), growth_part(), symmetry_part())
    };
    let (symmetry, v_time) = symmetry;
    let (mut critical, mut ramp) = (critical, ramp);
    if let Some(Err(NoSymmetryBreaking::Failed(_))) = &symmetry {
        // Without v_S there is no telling the flange cycle from the small one born at
        // v_H (see above): a v_C from an unchecked start is not reported. (A cycle
        // symmetric up to the search's top has no other cycle to be told from.)
        // v_S's reason is its own error, said once there.
        let unchecked =
            "not reported: its start cannot be checked to lie above v_S, which failed".to_string();
        critical.0 = Err(unchecked.clone());
        ramp.0 = Err(unchecked);
    }
    if let Some(Ok(v_s)) = &symmetry {
        let above_v_s = (v_s.high + 2.0).ceil();
        let critical_start = critical.0.as_ref().map_or(s.sweep_start, |c| c.start);
        let ramp_start = ramp.0.as_ref().map_or(s.ramp_speed, |r| r.speed);
        if critical_start < v_s.high + 2.0 {
            critical = critical_from(above_v_s, above_v_s);
        }
        if ramp_start < v_s.high + 2.0 {
            ramp = ramp_from(above_v_s, above_v_s);
        }
    }
    let mut lower = (Vec::new(), None);
    let mut upper_fold = None;
    if let (Ok(c), Ok(r)) = (&critical.0, &ramp.0) {
        let (lower, seconds) = timed(|| on_the_ramps_branch(setup, table, s, c, r));
        if let Some(lower) = lower {
            upper_fold = Some((c.low, c.high));
            critical.0 = Ok(lower);
        }
        critical.1 += seconds;
    }
    if on_curve {
        // A collapse to rest above v_H, or a start whose motion decays, leaves the cycle
        // born at v_H unvisited: the curving state is unstable above v_H, so a sweep
        // from just above it starts on that cycle, and its fold, if lower, is v_C. The
        // ramp the same where it failed.
        let above_v_h =
            |c: &Result<CriticalSpeed, String>| c.as_ref().map_or(true, |c| c.low > lowest_start);
        if v_h.is_some() && above_v_h(&critical.0) {
            let (lower, seconds) = critical_from(lowest_start, lowest_start);
            critical.1 += seconds;
            match (lower, &critical.0) {
                (Ok(lower), Ok(c)) if lower.high < c.low => {
                    upper_fold = Some((c.low, c.high));
                    critical.0 = Ok(lower);
                }
                (Ok(lower), Err(_)) => critical.0 = Ok(lower),
                (Err(again), Err(first)) => {
                    critical.0 = Err(format!("{first}; from {lowest_start} m/s: {again}"))
                }
                _ => {}
            }
        }
        if let (Some(_), Err(first)) = (v_h, &ramp.0) {
            let first = first.clone();
            let (again, seconds) = ramp_from(lowest_start, lowest_start);
            ramp.1 += seconds;
            ramp.0 = again.map_err(|again| format!("{first}; from {lowest_start} m/s: {again}"));
        }
    }
    if let (false, Ok(c)) = (on_curve, &critical.0) {
        let (found, seconds) = timed(|| lower_branches(setup, table, s, c));
        critical.1 += seconds;
        lower = found;
    }
    Ok(StabilityReport {
        method: setup.method,
        integrator: setup.integrator,
        collapse: s.settle.collapse,
        lower_branches: lower,
        hopf,
        modes,
        growth,
        upper_fold,
        critical: critical.0,
        ramp: ramp.0,
        symmetry,
        seconds: [
            linear_time,
            critical.1,
            ramp.1,
            v_time,
            start.elapsed().as_secs_f64(),
        ],
    })
}

/// How far below v_C [`lower_branches`] starts \[m/s\].
pub const LOWER_BRANCH_GAP: f64 = 1.0;

/// The most lower branches [`lower_branches`] looks for.
pub const MAX_LOWER_BRANCHES: usize = 4;

/// How much larger than the set-up's disturbance [`lower_branches`]'s second start is:
/// on the project's table at the spec's parameters the 1 mm start at 33.78 m/s decays,
/// where 3 mm reaches the tread-jump cycle (0.57 mm) whose fold is the lowest v_C.
pub const LARGER_START: f64 = 3.0;

/// A branch of cycles below v_C, and the start it was found from.
#[derive(Debug, Clone)]
pub struct LowerBranch {
    pub critical: CriticalSpeed,
    /// The start's disturbance as a multiple of the set-up's: 1, or [`LARGER_START`].
    pub disturbance_scale: f64,
}

/// The sweep follows one form of the cycle down, and its v_C is where that form stops
/// hunting. Another form may hunt below it, unreached from the sweep's states: on the
/// project's table the tread-jump cycle's (`docs/stability.md`, "Three branches of v_C").
/// So a further search starts [`LOWER_BRANCH_GAP`] below v_C from the setup's own start
/// (its disturbance, 1 mm by default), and where that does not hunt from a start
/// [`LARGER_START`] times larger (a cycle's basin may lie beyond 1 mm): where a start
/// hunts it is on a lower branch, whose v_C the search gives, and the next search starts
/// below that one; where neither does (it decays, stays below the hunting threshold, or
/// the larger one leaves the table), the search ends. The branches found, highest
/// first, and why a search failed, if one did.
pub fn lower_branches(
    setup: &Setup,
    table: &Arc<ContactTable>,
    s: &StabilitySettings,
    critical: &CriticalSpeed,
) -> (Vec<LowerBranch>, Option<String>) {
    let larger = Setup {
        disturbances: setup
            .disturbances
            .iter()
            .map(|d| crate::simulation::Disturbance {
                value: LARGER_START * d.value,
                ..*d
            })
            .collect(),
        ..setup.clone()
    };
    let search = |setup: &Setup, start: f64| {
        critical_speed(
            setup,
            table,
            None,
            start,
            start,
            s.sweep_step,
            s.bracket,
            &s.settle,
        )
    };
    let mut found: Vec<LowerBranch> = Vec::new();
    while found.len() < MAX_LOWER_BRANCHES {
        let above = found.last().map_or(critical, |b| &b.critical);
        let start = above.low - LOWER_BRANCH_GAP;
        if start <= s.scan_low {
            break;
        }
        let own = match search(setup, start) {
            Ok(lower) => {
                found.push(LowerBranch {
                    critical: lower,
                    disturbance_scale: 1.0,
                });
                continue;
            }
            Err(e) if e.starts_with(NO_CYCLE_AT_START) => e,
            Err(e) => return (found, Some(format!("from {start} m/s: {e}"))),
        };
        if setup.disturbances.is_empty() {
            break;
        }
        match search(&larger, start) {
            Ok(lower) => found.push(LowerBranch {
                critical: lower,
                disturbance_scale: LARGER_START,
            }),
            // Neither start hunts: no lower branch from there.
            Err(e) if e.starts_with(NO_CYCLE_AT_START) || e.starts_with(LEAVES_AT_START) => break,
            Err(e) => {
                return (
                    found,
                    Some(format!(
                        "from {start} m/s ({own}), with the disturbance {LARGER_START} times \
                         larger: {e}"
                    )),
                )
            }
        }
    }
    (found, None)
}

/// The sweep follows one branch of cycles. Its fold far above the ramp's collapse (more
/// than [`BRANCH_GAP`]) means it followed another branch than the ramp did (the small
/// cycle born at v_H, after irregular flange motion at the start). v_C is the lowest
/// speed with a hunting cycle, so the sweep runs again on the ramp's branch, from the
/// state the ramp passed [`BRANCH_GAP`] above its collapse; its result if it finds a
/// lower fold, `None` if the sweep needs no second run or the second finds none.
pub fn on_the_ramps_branch(
    setup: &Setup,
    table: &Arc<ContactTable>,
    s: &StabilitySettings,
    critical: &CriticalSpeed,
    ramp: &RampEstimate,
) -> Option<CriticalSpeed> {
    if critical.low <= ramp.collapse + BRANCH_GAP {
        return None;
    }
    let restart = ramp
        .states
        .iter()
        .filter(|x| x.speed >= ramp.collapse + BRANCH_GAP)
        .min_by(|a, b| a.speed.total_cmp(&b.speed))?;
    let v = (restart.speed / RAMP_STATE_SPACING).floor() * RAMP_STATE_SPACING;
    critical_speed(
        setup,
        table,
        Some(*restart),
        v,
        v,
        s.sweep_step,
        s.bracket,
        &s.settle,
    )
    .ok()
    .filter(|lower| lower.low < critical.low)
}

impl StabilityReport {
    /// The `--json` object.
    pub fn to_json(
        &self,
        table: &ContactTable,
        s: &StabilitySettings,
        params: &Parameters,
    ) -> serde_json::Value {
        // The linear part's object, extended by the rest of the analysis.
        let hopf = self.hopf.as_ref().ok();
        let mut json = linear_json(hopf, &self.modes, table, s, params, self.seconds[0]);
        let critical = self.critical.as_ref().ok();
        let ramp = self.ramp.as_ref().ok();
        let symmetry = self.symmetry.as_ref().and_then(|v| v.as_ref().ok());
        let growth = self.growth.as_ref().ok();
        let rest = serde_json::json!({
            "v_C": critical.map(|c| [c.low, c.high]),
            "v_C_upper_branch_fold": self.upper_fold.map(|f| [f.0, f.1]),
            "v_C_lower_branches": self.lower_branches.0.iter().map(|l| serde_json::json!({"v_C": [l.critical.low, l.critical.high], "start": l.critical.start, "start_disturbance_scale": l.disturbance_scale})).collect::<Vec<_>>(),
            "v_C_lowest": critical.map(|c| { let l = self.lower_branches.0.last().map_or(c, |b| &b.critical); [l.low, l.high] }),
            "v_C_ramp": ramp.map(|r| r.collapse),
            "v_C_ramp_decayed": ramp.map(|r| r.decayed),
            "v_S": symmetry.map(|v| [v.low, v.high]),
            "v_S_not_defined": self.symmetry.is_none().then_some("on a curve, which breaks the symmetry itself"),
            "v_S_above": match &self.symmetry {
                Some(Err(NoSymmetryBreaking::SymmetricUpTo(v))) => Some(*v),
                _ => None,
            },
            "growth_rate_below_v_H": growth.map(|g| g.0),
            "growth_rate_above_v_H": growth.map(|g| g.1),
            "errors": serde_json::Value::Object(self.errors().into_iter().map(|(q, e)| (q.to_string(), e.into())).collect()),
            "runs": {
                "v_C": critical.map(|c| c.runs.iter().map(|(v, h, a)| serde_json::json!([v, h, a])).collect::<Vec<_>>()),
                "v_C_derailed_starts": critical.map(|c| c.derailed_starts.clone()),
                "v_S_derailed": symmetry.map(|v| v.derailed.clone()),
            },
            "seconds": {"linear": self.seconds[0], "v_C": self.seconds[1], "ramp": self.seconds[2], "v_S": self.seconds[3], "total": self.seconds[4]}
        });
        let settings = serde_json::json!({
            "bracket": s.bracket,
            "v_C_sweep_start": critical.map_or(s.sweep_start, |c| c.start),
            "v_C_sweep_step": s.sweep_step,
            "v_S_search": hopf.map(|m| [m.speed + 1.0, s.asymmetric_speed]),
            "ramp": {"speed": ramp.map_or(s.ramp_speed, |r| r.speed), "hold": s.ramp_hold, "deceleration": s.ramp_deceleration,
                     "v_C_ramp": "speed where the front wheelset's amplitude per period (mean of two half-period swings, dated at their middle extremum) falls below half the largest amplitude per period since the end of the hold, the last time before the motion has decayed",
                     "v_C_ramp_decayed": "speed where max |front.y| (on a curve (max - min)/2 of front.y) over the last 0.5 s falls below 10 % of its value over the last 0.5 s of the hold and stays there"},
            "settling": {"window_s": s.settle.window, "relative_change": s.settle.relative_change,
                         "decayed_m": s.settle.decayed, "hunting_m": s.settle.hunting, "max_time_s": s.settle.max_time,
                         "v_C_collapse_fraction": self.collapse},
            "method": self.method.name(), "rtol": self.integrator.rtol, "atol": self.integrator.atol
        });
        if let (Some(object), serde_json::Value::Object(rest)) = (json.as_object_mut(), rest) {
            object.extend(rest);
            if let (Some(target), serde_json::Value::Object(more)) = (
                object.get_mut("settings").and_then(|v| v.as_object_mut()),
                settings,
            ) {
                target.extend(more);
            }
        }
        json
    }
}

/// Every model parameter by name, for the JSON reports.
pub fn parameter_values(params: &Parameters) -> serde_json::Value {
    serde_json::Value::Object(
        PARAMETERS
            .iter()
            .map(|p| (p.name.to_string(), serde_json::json!((p.get)(params))))
            .collect(),
    )
}

/// One point of the bifurcation diagram.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DiagramPoint {
    pub speed: f64,
    /// "up" (from the stable state) or "down" (from the hunting state).
    pub up: bool,
    pub amplitude: [f64; 3],
    pub offset: [f64; 3],
    /// A wheel left the contact table (flange climbing): no settled motion.
    pub derailed: bool,
}

/// Lateral nudge of the front wheelset at each speed of the up-sweep \[m\].
pub const UP_SWEEP_NUDGE: f64 = 1e-5;

/// Settled amplitudes at `speeds` (ascending) on an up-sweep from the disturbed centred
/// running and a down-sweep from the hunting cycle at the top speed, each run starting
/// from the previous end state; the two sweeps run in parallel. `progress` is told of
/// each point.
pub fn bifurcation(
    setup: &Setup,
    table: &Arc<ContactTable>,
    speeds: &[f64],
    options: &SettleOptions,
    progress: &dyn Progress,
) -> Result<Vec<DiagramPoint>, String> {
    progress.begin(2 * speeds.len() as u64);
    let sweep = |order: Vec<f64>, up: bool| -> Result<Vec<DiagramPoint>, String> {
        let mut state = None;
        let mut out = Vec::new();
        for v in order {
            let run_setup = Setup {
                speed: SpeedProfile::constant(v),
                ..setup.clone()
            };
            let run = match settle(&run_setup, table, state, options) {
                Ok(run) => run,
                Err(e) if e.left_table() => {
                    // Derailed: recorded, and the next speed starts afresh from the
                    // set-up's own disturbance.
                    out.push(DiagramPoint {
                        speed: v,
                        up,
                        amplitude: [f64::NAN; 3],
                        offset: [f64::NAN; 3],
                        derailed: true,
                    });
                    progress.advance(1);
                    state = None;
                    continue;
                }
                Err(e) => return Err(e.to_string()),
            };
            let (amplitude, offset) = match run.outcome {
                // On the straight the decayed motion is centred; on a curve it rests in
                // the curving state, whose offsets the diagram keeps.
                Outcome::Decayed if setup.track.is_some() => (
                    [0.0; 3],
                    crate::stability::cycles::LATERAL.map(|i| run.state[i]),
                ),
                Outcome::Decayed => ([0.0; 3], [0.0; 3]),
                Outcome::Settled(c) | Outcome::Unsettled { last: c, .. } => (c.amplitude, c.offset),
            };
            out.push(DiagramPoint {
                speed: v,
                up,
                amplitude,
                offset,
                derailed: false,
            });
            progress.advance(1);
            let mut next = run.state;
            if up {
                // The up-sweep continues the stable state; a decayed state is centred to
                // rounding, so it gets a small lateral nudge that an unstable centred
                // running amplifies.
                next[crate::bogie::state::position_index(
                    crate::bogie::state::Body::Front,
                    crate::bogie::state::Coordinate::Lateral,
                )] += UP_SWEEP_NUDGE;
            }
            state = Some(Start {
                state: next,
                time: run.time,
                speed: v,
            });
        }
        Ok(out)
    };
    let up_speeds = speeds.to_vec();
    let down_speeds: Vec<f64> = speeds.iter().rev().copied().collect();
    let (up, down) = std::thread::scope(|scope| {
        let u = workers::beside(scope, || sweep(up_speeds, true));
        let d = sweep(down_speeds, false);
        (
            u.join()
                .map_err(|_| "the up-sweep thread failed".to_string()),
            d,
        )
    });
    let mut all = up??;
    let mut down = down?;
    down.reverse();
    all.extend(down);
    Ok(all)
}
