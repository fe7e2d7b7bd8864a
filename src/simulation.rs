//! A simulation run: model set-up, the initial state (static equilibrium plus
//! disturbance), stepping with dense output at a fixed output interval.

use std::fmt;
use std::sync::Arc;

use crate::equilibrium::{static_wheelset_height, EquilibriumError};
use crate::integrator::{
    Dopri5, Dopri5Snapshot, IntegrationError, Integrator, IntegratorOptions, OdeSystem, Statistics,
};
use crate::model::{Bogie, ModelError, ModelOptions};
use crate::params::{ParameterError, Parameters};
use crate::speed::SpeedProfile;
use crate::state::{position_index, Body, Coordinate, STATES};
use crate::table::ContactTable;

impl OdeSystem<STATES> for Bogie {
    type Error = ModelError;
    #[inline]
    fn rhs(&self, t: f64, y: &[f64; STATES], dydt: &mut [f64; STATES]) -> Result<(), ModelError> {
        self.derivatives(t, y, dydt)
    }
}

/// An initial displacement of one body's lateral, yaw or roll coordinate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Disturbance {
    pub body: Body,
    pub coordinate: Coordinate,
    pub value: f64,
}

impl Disturbance {
    /// The published runs' disturbance: front wheelset 1e-3 m laterally.
    pub const DEFAULT: Disturbance = Disturbance {
        body: Body::Front,
        coordinate: Coordinate::Lateral,
        value: 1e-3,
    };

    /// Parses `front.y=1e-3` (body `front`, `rear` or `frame`; coordinate `y`, `psi` or
    /// `phi`).
    pub fn parse(text: &str) -> Result<Self, String> {
        let (target, value) = text.split_once('=').ok_or_else(|| {
            format!("disturbance '{text}' is not of the form body.coordinate=value")
        })?;
        let (body, coordinate) = target
            .split_once('.')
            .ok_or_else(|| format!("disturbance '{text}': '{target}' is not body.coordinate"))?;
        let body = Body::from_name(body.trim()).ok_or_else(|| {
            format!("disturbance '{text}': unknown body '{body}' (front, rear, frame)")
        })?;
        let coordinate = match Coordinate::from_symbol(coordinate.trim()) {
            Some(c @ (Coordinate::Lateral | Coordinate::Yaw | Coordinate::Roll)) => c,
            _ => {
                let why = "cannot be disturbed (y, psi, phi)";
                return Err(format!(
                    "disturbance '{text}': coordinate '{coordinate}' {why}"
                ));
            }
        };
        let value: f64 = value
            .trim()
            .parse()
            .map_err(|_| format!("disturbance '{text}': '{value}' is not a number"))?;
        if !value.is_finite() {
            return Err(format!("disturbance '{text}': value must be finite"));
        }
        Ok(Self {
            body,
            coordinate,
            value,
        })
    }
}

impl fmt::Display for Disturbance {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{}.{}={}",
            self.body.name(),
            self.coordinate.symbol(),
            self.value
        )
    }
}

/// Why a simulation could not be set up or did not reach its end.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SimulationError {
    #[error(transparent)]
    Parameter(#[from] ParameterError),
    #[error(transparent)]
    Equilibrium(#[from] EquilibriumError),
    #[error("{0}")]
    Setup(String),
    /// Integration failed; the simulation holds the last accepted state at
    /// `last_accepted_time`.
    #[error("integration failed {error}; last accepted state at t = {last_accepted_time} s")]
    Integration {
        error: IntegrationError<ModelError>,
        last_accepted_time: f64,
    },
    /// The output callback refused a row (e.g. a write error).
    #[error("output failed at t = {time} s: {message}")]
    Output { time: f64, message: String },
}

/// Everything that defines a run apart from the contact table.
#[derive(Debug, Clone, PartialEq)]
pub struct Setup {
    pub params: Parameters,
    pub speed: SpeedProfile,
    pub model: ModelOptions,
    pub disturbances: Vec<Disturbance>,
    pub integrator: IntegratorOptions,
    pub start_time: f64,
}

impl Default for Setup {
    /// The published run: 135 m/s, front wheelset disturbed 1e-3 m, rtol = atol = 1e-6.
    fn default() -> Self {
        Self {
            params: Parameters::default(),
            speed: SpeedProfile::constant(135.0),
            model: ModelOptions::default(),
            disturbances: vec![Disturbance::DEFAULT],
            integrator: IntegratorOptions::default(),
            start_time: 0.0,
        }
    }
}

impl Setup {
    /// Builds the model and its initial state and starts the integrator.
    pub fn build(&self, table: Arc<ContactTable>) -> Result<Simulation, SimulationError> {
        let bogie = Bogie::new(self.params, table, self.speed, self.model)?;
        let x0 = initial_state(&bogie, &self.disturbances)?;
        Simulation::new(bogie, x0, self.start_time, self.integrator)
    }
}

/// The spec's initial state: all zero except both wheelsets at the static equilibrium
/// height z0 derived from the table, plus the disturbances.
pub fn initial_state(
    bogie: &Bogie,
    disturbances: &[Disturbance],
) -> Result<[f64; STATES], SimulationError> {
    let z0 = static_wheelset_height(bogie)?;
    let mut x = [0.0; STATES];
    for wheelset in Body::WHEELSETS {
        x[position_index(wheelset, Coordinate::Vertical)] = z0;
    }
    for d in disturbances {
        if d.coordinate == Coordinate::Vertical || !d.value.is_finite() {
            return Err(SimulationError::Setup(format!(
                "disturbance {d} is not allowed (lateral, yaw or roll; finite)"
            )));
        }
        x[position_index(d.body, d.coordinate)] += d.value;
    }
    Ok(x)
}

/// A running simulation: the model and its integrator.
#[derive(Debug, Clone)]
pub struct Simulation {
    bogie: Bogie,
    solver: Dopri5<STATES>,
}

impl Simulation {
    /// Starts integrating `bogie` from (t0, x0).
    pub fn new(
        bogie: Bogie,
        x0: [f64; STATES],
        t0: f64,
        options: IntegratorOptions,
    ) -> Result<Self, SimulationError> {
        options.validate().map_err(SimulationError::Setup)?;
        let mut solver = Dopri5::new(options);
        solver
            .start(&bogie, t0, &x0)
            .map_err(|error| SimulationError::Integration {
                error,
                last_accepted_time: t0,
            })?;
        Ok(Self { bogie, solver })
    }

    pub fn bogie(&self) -> &Bogie {
        &self.bogie
    }

    pub fn time(&self) -> f64 {
        self.solver.time()
    }

    pub fn state(&self) -> &[f64; STATES] {
        self.solver.state()
    }

    pub fn statistics(&self) -> Statistics {
        self.solver.statistics()
    }

    pub fn integrator(&self) -> &Dopri5<STATES> {
        &self.solver
    }

    /// Continues a run from an integrator snapshot (an FMU state).
    pub fn restore(bogie: Bogie, snapshot: &Dopri5Snapshot<STATES>) -> Self {
        Self {
            bogie,
            solver: Dopri5::from_snapshot(snapshot),
        }
    }

    /// Changes the speed profile from the current time on.
    pub fn set_speed(&mut self, speed: SpeedProfile) -> Result<(), SimulationError> {
        if *self.bogie.speed() == speed {
            return Ok(());
        }
        self.bogie.set_speed(speed)?;
        self.solver.refresh(&self.bogie).map_err(|e| self.failed(e))
    }

    /// Changes the model parameters from the current time on.
    pub fn set_params(&mut self, params: Parameters) -> Result<(), SimulationError> {
        if *self.bogie.params() == params {
            return Ok(());
        }
        self.bogie.set_params(params)?;
        self.solver.refresh(&self.bogie).map_err(|e| self.failed(e))
    }

    fn failed(&self, error: IntegrationError<ModelError>) -> SimulationError {
        SimulationError::Integration {
            error,
            last_accepted_time: self.solver.time(),
        }
    }

    /// One accepted step, not past `t_limit`.
    pub fn step(&mut self, t_limit: f64) -> Result<(), SimulationError> {
        self.solver
            .step(&self.bogie, t_limit)
            .map_err(|e| self.failed(e))
    }

    /// Integrates until the state is exactly at `t` (the last step lands on it).
    pub fn advance_to(&mut self, t: f64) -> Result<(), SimulationError> {
        while self.solver.time() < t {
            self.step(t)?;
        }
        Ok(())
    }

    /// Integrates to `t_end`, calling `output(t, x)` at `t0 + k·interval` (computed by
    /// multiplication, never by accumulation) and at `t_end`, with x from the
    /// integrator's dense output: outputs never shorten the steps.
    pub fn run<F>(
        &mut self,
        t_end: f64,
        interval: f64,
        mut output: F,
    ) -> Result<(), SimulationError>
    where
        F: FnMut(f64, &[f64; STATES]) -> Result<(), String>,
    {
        let t0 = self.solver.time();
        if !(t_end.is_finite() && t_end > t0) {
            return Err(SimulationError::Setup(format!(
                "end time {t_end} s must be finite and after the start time {t0} s"
            )));
        }
        if !(interval.is_finite() && interval > 0.0) {
            return Err(SimulationError::Setup(format!(
                "output interval {interval} s must be finite and > 0"
            )));
        }
        let count = ((t_end - t0) / interval * (1.0 + 1e-12)).floor() as u64;
        let output_time = |k: u64| {
            if k > count {
                t_end
            } else {
                t0 + k as f64 * interval
            }
        };
        // t_end closes the series unless the grid already lands on it.
        let last = if t_end - output_time(count) > 1e-9 * interval {
            count + 1
        } else {
            count
        };
        let emit = |k: u64, x: &[f64; STATES], output: &mut F| {
            let t = if k == last { t_end } else { output_time(k) };
            output(t, x).map_err(|message| SimulationError::Output { time: t, message })
        };
        let mut next = 0u64;
        emit(next, &self.solver.state().clone(), &mut output)?;
        next += 1;
        let mut x = [0.0; STATES];
        while next <= last {
            self.step(t_end)?;
            let t_now = self.solver.time();
            while next <= last {
                let t = if next == last {
                    t_end
                } else {
                    output_time(next)
                };
                if t > t_now {
                    break;
                }
                if !self.solver.dense_output(t, &mut x) {
                    x = *self.solver.state();
                }
                emit(next, &x, &mut output)?;
                next += 1;
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_disturbances() {
        let d = Disturbance::parse("rear.psi=-2.5e-4").unwrap();
        assert_eq!(d.body, Body::Rear);
        assert_eq!(d.coordinate, Coordinate::Yaw);
        assert_eq!(d.value, -2.5e-4);
        assert_eq!(d.to_string(), "rear.psi=-0.00025");
        for bad in [
            "front.y",
            "front=1",
            "car.y=1",
            "front.z=1e-3",
            "front.y=abc",
            "front.y=NaN",
        ] {
            assert!(Disturbance::parse(bad).is_err(), "{bad}");
        }
    }
}
