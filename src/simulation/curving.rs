//! The steady curving state (`docs/track.md`, "Quasi-static curving"): Newton's method on
//! the equations with every rate zero; where it fails (flange contact, whose stiffening
//! and kinks defeat the linearisation), Newton's method along the curve's continuation
//! from the straight (κ and φ_t scaled up from zero in steps, each step's state the next
//! one's start: unstable states too, above v_H); where that fails, the motion itself let
//! settle on the same curve (or run for 30 s, where it keeps oscillating by micrometres
//! in the table's contact jumps) and Newton's method finishing from there.

use std::sync::Arc;

use crate::bogie::equilibrium::{curving_state, QuasiStaticError};
use crate::bogie::model::Bogie;
use crate::bogie::state::{velocity_index, Body, Coordinate, STATES};
use crate::bogie::track_following::TrackFollowing;
use crate::integrator::{IntegratorOptions, Method};
use crate::simulation::{OutputStop, Simulation, SimulationError};
use crate::support::figure::Figure;
use crate::track::{Alignment, Section, TrackPoint};

/// How long the motion may take to settle \[s\].
pub const SETTLING_TIME: f64 = 30.0;
/// Settled: every velocity below this (m/s, rad/s).
pub(crate) const SETTLED_RATE: f64 = 1e-6;

/// Why there is no steady curving state.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CurvingError {
    /// Newton's method failed and the bodies are not on one constant curve, the only
    /// place where the motion can settle to compare.
    #[error("{newton}; the bogie is not on one constant curve at t = {} s (a transition or a section's end lies under it), where a steady curving state would exist", Figure(*time))]
    NotOnOneCurve { newton: QuasiStaticError, time: f64 },
    /// The motion did not settle: the bogie hunts, or creeps on, at this speed in
    /// this curve.
    #[error("quasi-static curving state: none found, and the motion did not settle within {} s on this curve (largest velocity {} at the end; from there: {newton}): the bogie hunts at this speed here, it has no steady curving state", Figure(SETTLING_TIME), Figure(*largest_rate))]
    NotSettled {
        largest_rate: f64,
        newton: QuasiStaticError,
    },
    /// A wheel left the table while the motion settled: the curve is too tight for the
    /// table, or the speed too high for it.
    #[error("quasi-static curving state: none found, and while the motion settled {0}")]
    Derailed(String),
    /// Newton's method failed from the settled state too.
    #[error("quasi-static curving state, from the settled motion: {0}")]
    Newton(QuasiStaticError),
}

/// The steady curving state of `bogie` on the track at `time`, from `x`.
pub fn steady_curving(
    bogie: &Bogie,
    time: f64,
    x: &[f64; STATES],
) -> Result<[f64; STATES], CurvingError> {
    let newton = match curving_state(bogie, time, x) {
        Ok(state) => return Ok(state),
        Err(QuasiStaticError::NoContact) => {
            return Err(CurvingError::Newton(QuasiStaticError::NoContact))
        }
        Err(e) => e,
    };
    let Some(frozen) = frozen_curve(bogie, time, 1.0) else {
        return Err(CurvingError::NotOnOneCurve { newton, time });
    };
    if let Some(state) = continued(bogie, time, x) {
        return Ok(state);
    }
    // A bogie that rides a flange in the table's contact jumps may keep oscillating by
    // micrometres about its curving state: Newton's method finishes from the motion's
    // end whether it settled or not, and only a failure there is the bogie hunting.
    let (end, unsettled) = settle(frozen, x, time)?;
    curving_state(bogie, time, &end).map_err(|newton| match unsettled {
        None => CurvingError::Newton(newton),
        Some(largest_rate) => CurvingError::NotSettled {
            largest_rate,
            newton,
        },
    })
}

/// The curving state by continuation from `x` on the straight: the curve's κ and φ_t
/// scaled by λ from 0 to 1, in steps halved where Newton's method fails and doubled (up
/// to a quarter) where it converges; `None` when a step falls below 1e-3.
fn continued(bogie: &Bogie, time: f64, x: &[f64; STATES]) -> Option<[f64; STATES]> {
    let (mut state, mut lambda, mut step) = (*x, 0.0, 0.125);
    while lambda < 1.0 {
        let next = f64::min(1.0, lambda + step);
        let scaled = frozen_curve(bogie, time, next)?;
        match curving_state(&scaled, time, &state) {
            Ok(s) => {
                (state, lambda) = (s, next);
                step = f64::min(2.0 * step, 0.25);
            }
            Err(_) if step > 1e-3 => step *= 0.5,
            Err(_) => return None,
        }
    }
    curving_state(bogie, time, &state).ok()
}

/// `bogie` on a constant curve that goes on for ever, the one it is on at `time`, its
/// curvature and cant scaled by `scale`; `None` when its bodies are not all on one
/// constant curve (or on one straight).
fn frozen_curve(bogie: &Bogie, time: f64, scale: f64) -> Option<Bogie> {
    let terms = bogie.track_terms(time).ok()??;
    let points = [terms.frame, terms.wheelsets[0], terms.wheelsets[1]];
    let constant = points.iter().all(|p| {
        p.curvature == terms.frame.curvature
            && p.cant == terms.frame.cant
            && p.curvature_rate == 0.0
            && p.cant_rate == 0.0
    });
    if !constant {
        return None;
    }
    let track = frozen_track(bogie.track()?, &terms.frame, scale, 2.0 * bogie.params().b)?;
    let mut frozen = bogie.clone();
    frozen.set_track(Some(track)).ok()?;
    Some(frozen)
}

/// Whether a motion sampled every 0.1 s from `start` has settled: the start is at rest,
/// so settled once at rest again (every velocity below [`SETTLED_RATE`]) after the
/// motion has had a second, over a whole second of samples.
pub(crate) struct SettlingWatch {
    start: f64,
    quiet: u32,
    /// The largest velocity of the last sample.
    pub last: f64,
}

impl SettlingWatch {
    pub(crate) fn from(start: f64) -> Self {
        Self {
            start,
            quiet: 0,
            last: f64::INFINITY,
        }
    }

    /// The sample at `t` whose largest velocity is `largest`: done once settled.
    pub(crate) fn sample(&mut self, t: f64, largest: f64) -> Result<(), OutputStop> {
        self.last = largest;
        self.quiet = if largest < SETTLED_RATE && t > self.start + 1.0 {
            self.quiet + 1
        } else {
            0
        };
        if self.quiet > 10 {
            Err(OutputStop::Done)
        } else {
            Ok(())
        }
    }
}

/// `track` with its alignment replaced by a constant curve that goes on for ever, of the
/// curvature and cant at `point` scaled by `scale`, and no irregularities (the curving
/// state is the design track's); `None` where no such alignment is valid.
pub(crate) fn frozen_track(
    track: &TrackFollowing,
    point: &TrackPoint,
    scale: f64,
    wheelbase: f64,
) -> Option<TrackFollowing> {
    let curvature = scale * point.curvature;
    let section = if curvature == 0.0 {
        Section::Straight { length: 1.0 }
    } else {
        Section::Curve {
            length: 1.0,
            radius: 1.0 / curvature,
            cant: scale * point.cant,
        }
    };
    let alignment = Alignment::new(&[section], wheelbase).ok()?;
    Some(TrackFollowing {
        alignment: Arc::new(alignment),
        rails: None,
        ..track.clone()
    })
}

/// Integrates `bogie` from `x` at `time` until every velocity is below [`SETTLED_RATE`],
/// or for [`SETTLING_TIME`]: the state at the end, and where it did not settle the
/// largest velocity there.
fn settle(
    bogie: Bogie,
    x: &[f64; STATES],
    time: f64,
) -> Result<([f64; STATES], Option<f64>), CurvingError> {
    let mut simulation = Simulation::new(
        bogie,
        *x,
        time,
        Method::default(),
        IntegratorOptions {
            rtol: 1e-9,
            atol: 1e-9,
            ..IntegratorOptions::default()
        },
    )
    .map_err(|e| CurvingError::Derailed(e.to_string()))?;
    let largest = |x: &[f64; STATES]| {
        Body::ALL
            .iter()
            .flat_map(|&b| Coordinate::ALL.map(|c| x[velocity_index(b, c)].abs()))
            .fold(0.0f64, f64::max)
    };
    let mut watch = SettlingWatch::from(time);
    let result = simulation.run(time + SETTLING_TIME, 0.1, |t, x| {
        watch.sample(t, largest(x))
    });
    match result {
        Err(SimulationError::Stopped { .. }) => Ok((*simulation.state(), None)),
        Ok(()) => Ok((*simulation.state(), Some(watch.last))),
        Err(e) => Err(CurvingError::Derailed(e.to_string())),
    }
}
