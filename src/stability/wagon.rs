//! The wagon's v_C from settled cycles (docs/vehicle.md): the single bogie's search
//! (`stability::cycles`: from the hunting cycle at a high speed, lower the speed run by
//! run, each from the previous end state, then bisect) run on the whole wagon, watched at
//! one of its bogies: its front wheelset's motion decides whether a run settles, decays
//! or hunts. On a constant curve every run starts in the wagon's curving state, as the
//! bogie's do on a curve (docs/track.md).

use std::sync::Arc;

use crate::bogie::model::ModelError;
use crate::integrator::IntegrationError;
use crate::simulation::InitialState;
use crate::stability::analysis::{StabilitySettings, CURVE_COLLAPSE};
use crate::stability::critical_speeds::{critical_speed_of, lowest_sweep_start, CriticalSpeed};
use crate::stability::cycles::{
    settle_model, LeavesTable, SettleOptions, Settling, SettlingRun, Start, LATERAL,
};
use crate::table::ContactTable;
use crate::SpeedProfile;

use crate::simulation::cosimulation::{CoSimulation, Coupling};
use crate::simulation::wagon::{WagonRunError, WagonSetup, WagonSimulation};
use crate::vehicle::car_body::BogiePosition;
use crate::vehicle::wagon::{bogie_offset, WagonError, WAGON_STATES};

impl LeavesTable for WagonRunError {
    fn left_table(&self) -> bool {
        if let WagonRunError::CoSimulation { error, .. } = self {
            return error.left_table();
        }
        matches!(
            self,
            WagonRunError::Integration {
                error: IntegrationError::System {
                    error: WagonError {
                        error: ModelError::LeftTable { .. },
                        ..
                    },
                    ..
                },
                ..
            }
        )
    }
}

/// Told of each settling run: the watched bogie, the speed, whether it hunts, the
/// front wheelset's amplitude \[m\].
pub type Progress = Arc<dyn Fn(BogiePosition, f64, bool, f64) + Send + Sync>;

/// The wagon of `setup` on `table`, watched at the bogie `watched`: integrated as one
/// system, or co-simulated with `coupling`.
#[derive(Clone)]
pub struct WagonSettling {
    pub setup: WagonSetup,
    pub table: Arc<ContactTable>,
    pub watched: BogiePosition,
    pub coupling: Option<Coupling>,
    pub progress: Option<Progress>,
}

/// A wagon run and the bogie it is watched at.
pub struct WatchedWagon {
    pub run: WagonRun,
    watched: BogiePosition,
}

/// The wagon integrated as one system, or co-simulated.
pub enum WagonRun {
    Monolithic(Box<WagonSimulation>),
    CoSimulated(Box<CoSimulation>),
}

impl Settling<WAGON_STATES> for WagonSettling {
    type Run = WatchedWagon;
    type Error = WagonRunError;

    fn at_speed(&self, speed: f64) -> Self {
        Self {
            setup: WagonSetup {
                speed: SpeedProfile::constant(speed),
                ..self.setup.clone()
            },
            ..self.clone()
        }
    }

    fn speed(&self) -> f64 {
        self.setup.speed.initial
    }

    /// From `from` the state is taken over as it is, as for the bogie: each wheelset's
    /// β̇ is relative to V/r0, so the spin scales with the new speed.
    fn settled(&self, speed: f64, hunting: bool, amplitude: f64) {
        if let Some(progress) = &self.progress {
            progress(self.watched, speed, hunting, amplitude);
        }
    }

    fn begin(&self, from: Option<Start<WAGON_STATES>>) -> Result<WatchedWagon, WagonRunError> {
        let (setup, table) = (&self.setup, self.table.clone());
        let run = match (self.coupling, from) {
            (None, Some(s)) => WagonRun::Monolithic(Box::new(WagonSimulation::new(
                setup.wagon(table)?,
                s.state,
                s.time,
                setup.method,
                setup.integrator,
            )?)),
            (None, None) => WagonRun::Monolithic(Box::new(own_start(setup, |setup| {
                setup.build(table.clone())
            })?)),
            (Some(coupling), Some(s)) => WagonRun::CoSimulated(Box::new(CoSimulation::from_state(
                setup, table, coupling, &s.state, s.time,
            )?)),
            (Some(coupling), None) => WagonRun::CoSimulated(Box::new(own_start(setup, |setup| {
                CoSimulation::new(setup, table.clone(), coupling)
            })?)),
        };
        Ok(WatchedWagon {
            run,
            watched: self.watched,
        })
    }
}

impl SettlingRun<WAGON_STATES> for WatchedWagon {
    type Error = WagonRunError;

    fn time(&self) -> f64 {
        match &self.run {
            WagonRun::Monolithic(s) => s.time(),
            WagonRun::CoSimulated(c) => c.time(),
        }
    }

    fn state(&self) -> &[f64; WAGON_STATES] {
        match &self.run {
            WagonRun::Monolithic(s) => s.state(),
            WagonRun::CoSimulated(c) => c.state(),
        }
    }

    fn sample_lateral(
        &mut self,
        t_end: f64,
        sample: f64,
        out: &mut Vec<(f64, [f64; 3])>,
    ) -> Result<(), WagonRunError> {
        match &mut self.run {
            WagonRun::Monolithic(s) => {
                let offset = bogie_offset(self.watched);
                s.run(t_end, sample, |t, x| {
                    out.push((t, LATERAL.map(|k| x[offset + k])));
                    Ok(())
                })
            }
            WagonRun::CoSimulated(c) => c.watch(t_end, self.watched, sample, |t, x| {
                out.push((t, LATERAL.map(|k| x[k])));
            }),
        }
    }
}

/// How long the wagon runs at the start speed to reach the flange cycle before the
/// sweep \[s\]: the leading bogie's 1 mm grows to flange hunting within about 15 s, and
/// settling there (up to the 120 s of [`SettleOptions::max_time`]) is no option: the
/// flange hunting at 135 m/s is chaotic near derailment and may leave the table
/// (docs/vehicle.md).
pub const APPROACH_TIME: f64 = 20.0;

/// A run of `setup` from its own initial state, started by `start`; on a curve where
/// that is the curving state and there is none (the wagon hunts, or rides its flange
/// unsteadily, at this speed in this curve), from the centred running with the
/// set-up's disturbances, which runs into that motion: the bogie's rule
/// ([`crate::stability::cycles::begin`]).
fn own_start<T>(
    setup: &WagonSetup,
    start: impl Fn(&WagonSetup) -> Result<T, WagonRunError>,
) -> Result<T, WagonRunError> {
    match start(setup) {
        Err(WagonRunError::Curving(_)) if setup.track.is_some() => start(&WagonSetup {
            initial_state: InitialState::Spec,
            ..setup.clone()
        }),
        run => run,
    }
}

/// The wagon's v_C at one bogie.
#[derive(Debug, Clone)]
pub struct WagonCriticalSpeed {
    /// The lowest fold found: v_C.
    pub critical: CriticalSpeed<WAGON_STATES>,
    /// On a curve, where the first sweep's cycle collapsed above the start of the
    /// second (just above v_H) and that one found a lower fold: the first's bracket, the
    /// fold of a higher branch.
    pub upper_fold: Option<(f64, f64)>,
}

/// The wagon's v_C watched at `watched`, with the search settings of `s`, the lowest
/// start ⌈v_H + 2⌉ (`v_h` the wagon's, `None` where the linear analysis found none: the
/// scan's lowest speed), on the wagon integrated as one system or, with `coupling`,
/// co-simulated; `progress` is told of every run.
///
/// On the straight: the single bogie's search (down by the sweep step from the cycle
/// reached by [`APPROACH_TIME`] at the sweep's start, starts that leave the table given
/// up down to the lowest start, bisection to the bracket), the co-simulation's from the
/// end of the same approach of the wagon as one system.
///
/// On a curve (`setup.track`, a constant curve) the bogie's rules on a curve
/// (`docs/track.md`, "The analyses on a curve"): every run of the first sweep starts in
/// the wagon's curving state at its speed with the set-up's disturbances (or, where
/// there is none, in the centred running); a run hunts only while its amplitude is at
/// least [`CURVE_COLLAPSE`] of the bracket top's; where the sweep's collapse lies above
/// the lowest start, or it found no cycle, a second sweep starts there, on the cycle
/// born at v_H, and its fold, if lower, is v_C.
#[allow(clippy::too_many_arguments)]
pub fn wagon_critical_speed(
    setup: &WagonSetup,
    table: &Arc<ContactTable>,
    watched: BogiePosition,
    coupling: Option<Coupling>,
    v_h: Option<f64>,
    s: &StabilitySettings,
    progress: Option<Progress>,
) -> Result<WagonCriticalSpeed, String> {
    let on_curve = setup.track.is_some();
    let setup = WagonSetup {
        initial_state: if on_curve {
            InitialState::Curving
        } else {
            setup.initial_state
        },
        ..setup.clone()
    };
    let options = SettleOptions {
        collapse: if on_curve {
            Some(CURVE_COLLAPSE)
        } else {
            s.settle.collapse
        },
        ..s.settle
    };
    let model = WagonSettling {
        setup,
        table: table.clone(),
        watched,
        coupling,
        progress,
    };
    let lowest_start = v_h.map_or(s.scan_low, lowest_sweep_start);
    let fail = |e: String| format!("the wagon's v_C at the {watched} bogie: {e}");
    let sweep = |from: Option<Start<WAGON_STATES>>, start: f64, lowest: f64| {
        critical_speed_of(
            &model,
            from,
            start,
            lowest,
            s.sweep_step,
            s.bracket,
            &options,
        )
    };
    if !on_curve {
        // The approach is always the monolithic wagon's: its flange hunting is chaotic,
        // so that no two integrations of it end in the same state, and the coexisting
        // cycles of the two bogies that the sweep then follows depend on that state.
        // Started alike, a co-simulation's search differs from the monolithic one by the
        // coupling alone.
        let monolithic = WagonSettling {
            coupling: None,
            ..model.clone()
        };
        let approach = SettleOptions {
            max_time: APPROACH_TIME,
            ..options
        };
        let reached = settle_model(&monolithic.at_speed(s.sweep_start), None, &approach)
            .map_err(|e| fail(format!("the approach at {} m/s: {e}", s.sweep_start)))?;
        let critical = sweep(
            Some(reached.as_start()),
            s.sweep_start - s.sweep_step,
            lowest_start,
        )
        .map_err(fail)?;
        return Ok(WagonCriticalSpeed {
            critical,
            upper_fold: None,
        });
    }
    let first = sweep(None, s.sweep_start, lowest_start);
    let collapsed_above = first.as_ref().map_or(true, |c| c.low > lowest_start);
    if v_h.is_none() || !collapsed_above {
        return first
            .map(|critical| WagonCriticalSpeed {
                critical,
                upper_fold: None,
            })
            .map_err(fail);
    }
    // The curving state is unstable above v_H: from just above it the disturbance grows
    // into the cycle born there, which a collapse to rest higher up left unvisited.
    let second = sweep(None, lowest_start, lowest_start);
    match (first, second) {
        (Ok(upper), Ok(lower)) if lower.high < upper.low => Ok(WagonCriticalSpeed {
            critical: lower,
            upper_fold: Some((upper.low, upper.high)),
        }),
        (Ok(critical), _) | (Err(_), Ok(critical)) => Ok(WagonCriticalSpeed {
            critical,
            upper_fold: None,
        }),
        (Err(first), Err(again)) => Err(fail(format!("{first}; from {lowest_start} m/s: {again}"))),
    }
}
