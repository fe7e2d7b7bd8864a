//! Time integration of a first-order system y' = f(t, y) of fixed dimension N.
//!
//! The model only implements [`OdeSystem`]; methods implement [`Integrator`], so a
//! second method (an implicit one for stiff variants) can be added without touching the
//! model. [`Dopri5`] is the explicit Dormand–Prince 5(4) pair of the published results.

mod dopri5;

pub use dopri5::{Dopri5, Dopri5Snapshot};

use std::fmt;

/// A system y' = f(t, y) whose evaluation may fail with `Self::Error`.
pub trait OdeSystem<const N: usize> {
    type Error: Clone + fmt::Debug + fmt::Display;
    fn rhs(&self, t: f64, y: &[f64; N], dydt: &mut [f64; N]) -> Result<(), Self::Error>;
}

/// Error control and step limits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IntegratorOptions {
    /// Relative tolerance rtol.
    pub rtol: f64,
    /// Absolute tolerance atol.
    pub atol: f64,
    /// Largest step allowed [s] (infinite: none).
    pub max_step: f64,
    /// First step; `None` chooses it automatically.
    pub initial_step: Option<f64>,
}

impl Default for IntegratorOptions {
    /// rtol = atol = 1e-6 as in the published results.
    fn default() -> Self {
        Self {
            rtol: 1e-6,
            atol: 1e-6,
            max_step: f64::INFINITY,
            initial_step: None,
        }
    }
}

impl IntegratorOptions {
    /// Tolerances positive and finite, max_step positive (may be infinite), initial step
    /// positive and finite if given.
    pub fn validate(&self) -> Result<(), String> {
        for (name, value) in [("rtol", self.rtol), ("atol", self.atol)] {
            if !(value.is_finite() && value > 0.0) {
                return Err(format!("{name} = {value} must be finite and > 0"));
            }
        }
        if !(self.max_step > 0.0) {
            return Err(format!("max_step = {} must be > 0", self.max_step));
        }
        if let Some(h) = self.initial_step {
            if !(h.is_finite() && h > 0.0) {
                return Err(format!("initial step = {h} must be finite and > 0"));
            }
        }
        Ok(())
    }
}

/// Work counters.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Statistics {
    pub accepted_steps: u64,
    pub rejected_steps: u64,
    pub rhs_evaluations: u64,
}

/// Why integration stopped. Every variant carries the time it happened; the
/// integrator keeps the last accepted state.
#[derive(Debug, Clone, PartialEq)]
pub enum IntegrationError<E> {
    /// The step size fell below what f64 can resolve at t (16 ulp of t).
    StepSizeUnderflow { time: f64, step: f64 },
    /// The state or its derivative became NaN or infinite (component index given).
    NonFiniteState { time: f64, component: usize },
    /// The system could not be evaluated at `time` (for the bogie: a wheel left the
    /// contact table) even with the smallest step.
    System { time: f64, error: E },
    /// The options are unusable.
    InvalidOptions(String),
}

impl<E: fmt::Display> fmt::Display for IntegrationError<E> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::StepSizeUnderflow { time, step } => {
                write!(f, "step size underflow at t = {time} s (step {step:e} s)")
            }
            Self::NonFiniteState { time, component } => write!(
                f,
                "state component {component} became non-finite at t = {time} s"
            ),
            Self::System { time, error } => write!(f, "at t = {time} s: {error}"),
            Self::InvalidOptions(why) => write!(f, "invalid integrator options: {why}"),
        }
    }
}

impl<E: fmt::Debug + fmt::Display> std::error::Error for IntegrationError<E> {}

impl<E> IntegrationError<E> {
    /// The time of the failure, if it happened during integration.
    pub fn time(&self) -> Option<f64> {
        match self {
            Self::StepSizeUnderflow { time, .. }
            | Self::NonFiniteState { time, .. }
            | Self::System { time, .. } => Some(*time),
            Self::InvalidOptions(_) => None,
        }
    }
}

/// A one-step method with error control and dense output.
pub trait Integrator<const N: usize> {
    /// Starts at (t0, y0); evaluates f(t0, y0) and chooses the first step.
    fn start<S: OdeSystem<N>>(
        &mut self,
        system: &S,
        t0: f64,
        y0: &[f64; N],
    ) -> Result<(), IntegrationError<S::Error>>;

    /// Takes one accepted step that ends at `t_limit` or before it (never after). The
    /// step is shortened only to land on `t_limit`.
    fn step<S: OdeSystem<N>>(
        &mut self,
        system: &S,
        t_limit: f64,
    ) -> Result<(), IntegrationError<S::Error>>;

    /// Time of the last accepted state.
    fn time(&self) -> f64;

    /// The last accepted state.
    fn state(&self) -> &[f64; N];

    /// Start and end time of the last accepted step (equal before the first step).
    fn last_step_interval(&self) -> (f64, f64);

    /// The solution at `t` inside the last accepted step, from the method's continuous
    /// extension; `false` (and `out` untouched) if `t` lies outside that step.
    fn dense_output(&self, t: f64, out: &mut [f64; N]) -> bool;

    fn statistics(&self) -> Statistics;
}
