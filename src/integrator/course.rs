//! What every method keeps of a run besides its stage storage: the solution and its
//! derivative, the step-size controller's memory, the last step's continuous extension
//! and the counts. An FMU state stores exactly this ([`IntegratorSnapshot`]), plus the
//! Jacobian of the Rosenbrock method.

use super::{
    check_start, dense_position, evaluate, initial_step, IntegrationError, IntegratorOptions,
    IntegratorSnapshot, JacobianSnapshot, Method, OdeSystem, Statistics,
};

#[derive(Debug, Clone, PartialEq)]
pub(super) struct Course<const N: usize> {
    pub(super) options: IntegratorOptions,
    pub(super) t: f64,
    pub(super) y: [f64; N],
    /// f(t, y): the next step's first stage.
    pub(super) f: [f64; N],
    /// Proposed next step size.
    pub(super) h: f64,
    /// Error norm of the last accepted step (the controller's memory).
    pub(super) previous_error: f64,
    pub(super) last_rejected: bool,
    pub(super) started: bool,
    pub(super) t_previous: f64,
    pub(super) h_previous: f64,
    /// Continuous-extension coefficients of the last accepted step, in DOPRI5's layout.
    pub(super) dense: [[f64; N]; 5],
    pub(super) stats: Statistics,
}

impl<const N: usize> Course<N> {
    /// A run not yet started; `previous_error` is the controller's memory at the start.
    pub(super) fn new(options: IntegratorOptions, previous_error: f64) -> Self {
        Self {
            options,
            t: 0.0,
            y: [0.0; N],
            f: [0.0; N],
            h: 0.0,
            previous_error,
            last_rejected: false,
            started: false,
            t_previous: 0.0,
            h_previous: 0.0,
            dense: [[0.0; N]; 5],
            stats: Statistics::default(),
        }
    }

    pub(super) fn snapshot(
        &self,
        method: Method,
        jacobian: Option<JacobianSnapshot>,
    ) -> IntegratorSnapshot<N> {
        IntegratorSnapshot {
            method,
            options: self.options,
            t: self.t,
            y: self.y,
            f: self.f,
            h: self.h,
            previous_error: self.previous_error,
            last_rejected: self.last_rejected,
            started: self.started,
            t_previous: self.t_previous,
            h_previous: self.h_previous,
            dense: self.dense,
            stats: self.stats,
            jacobian,
        }
    }

    /// The run a snapshot left (its method is the caller's to check).
    pub(super) fn from_snapshot(s: &IntegratorSnapshot<N>) -> Self {
        Self {
            options: s.options,
            t: s.t,
            y: s.y,
            f: s.f,
            h: s.h,
            previous_error: s.previous_error,
            last_rejected: s.last_rejected,
            started: s.started,
            t_previous: s.t_previous,
            h_previous: s.h_previous,
            dense: s.dense,
            stats: s.stats,
        }
    }

    /// Starts at (t0, y0): f evaluated, the first step the options' or one estimated for
    /// an error of order `1 / exponent` (Hairer's starting step), the controller's memory
    /// `previous_error`.
    pub(super) fn start<S: OdeSystem<N>>(
        &mut self,
        system: &S,
        t0: f64,
        y0: &[f64; N],
        previous_error: f64,
        exponent: f64,
    ) -> Result<(), IntegrationError<S::Error>> {
        check_start(&self.options, t0, y0)?;
        self.t = t0;
        self.y = *y0;
        self.t_previous = t0;
        self.h_previous = 0.0;
        self.previous_error = previous_error;
        self.last_rejected = false;
        self.stats = Statistics::default();
        self.f = evaluate(system, t0, y0, &mut self.stats).map_err(|f| f.into_error(t0, 0.0))?;
        self.h = match self.options.initial_step {
            Some(h) => h.min(self.options.max_step),
            None => initial_step(
                system,
                t0,
                y0,
                &self.f,
                &self.options,
                exponent,
                &mut self.stats,
            )
            .map_err(|error| IntegrationError::System { time: t0, error })?,
        };
        self.dense = [*y0, [0.0; N], [0.0; N], [0.0; N], [0.0; N]];
        self.started = true;
        Ok(())
    }

    /// Re-evaluates f(t, y) after the system changed at the current time (a new input
    /// value, a tuned parameter); the step-size controller keeps its state, and the old
    /// continuous extension, which belongs to the old system, is dropped.
    pub(super) fn refresh<S: OdeSystem<N>>(
        &mut self,
        system: &S,
    ) -> Result<(), IntegrationError<S::Error>> {
        if !self.started {
            return Err(IntegrationError::InvalidOptions(
                "refresh before start".to_string(),
            ));
        }
        self.f = evaluate(system, self.t, &self.y, &mut self.stats)
            .map_err(|f| f.into_error(self.t, 0.0))?;
        self.t_previous = self.t;
        self.h_previous = 0.0;
        self.dense[0] = self.y;
        Ok(())
    }

    /// The solution at `t` within the last step, by the method's `interpolate` of the
    /// dense coefficients at θ ∈ (0, 1]; false outside the step.
    pub(super) fn dense_output(
        &self,
        t: f64,
        out: &mut [f64; N],
        interpolate: impl FnOnce(&[[f64; N]; 5], f64, &mut [f64; N]),
    ) -> bool {
        match dense_position(t, self.t_previous, self.h_previous, self.t) {
            None => return false,
            Some(None) => *out = self.y,
            Some(Some(theta)) => interpolate(&self.dense, theta, out),
        }
        true
    }
}
