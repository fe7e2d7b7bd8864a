//! Explicit Dormand–Prince 5(4) with FSAL, PI step-size control (Hairer, Nørsett &
//! Wanner, *Solving ODEs I*, §II.4 and their DOPRI5 code), ode45's error norm and the
//! 4th-order continuous extension of Dormand & Prince for dense output.

// The stage loops index several parallel arrays by component; iterators would hide it.
#![allow(clippy::needless_range_loop)]

use super::{IntegrationError, Integrator, IntegratorOptions, OdeSystem, Statistics};

// Butcher tableau of Dormand & Prince (1980).
const C2: f64 = 1.0 / 5.0;
const C3: f64 = 3.0 / 10.0;
const C4: f64 = 4.0 / 5.0;
const C5: f64 = 8.0 / 9.0;
const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
const A71: f64 = 35.0 / 384.0;
const A73: f64 = 500.0 / 1113.0;
const A74: f64 = 125.0 / 192.0;
const A75: f64 = -2187.0 / 6784.0;
const A76: f64 = 11.0 / 84.0;
// Difference of the 5th- and 4th-order weights (the embedded error estimate).
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;
// Dense output coefficients of the 4th-order continuous extension (Hairer's CONTD5).
const D1: f64 = -12715105075.0 / 11282082432.0;
const D3: f64 = 87487479700.0 / 32700410799.0;
const D4: f64 = -10690763975.0 / 1880347072.0;
const D5: f64 = 701980252875.0 / 199316789632.0;
const D6: f64 = -1453857185.0 / 822651844.0;
const D7: f64 = 69997945.0 / 29380423.0;

// PI controller (Hairer's DOPRI5 defaults): β = 0.04, exponent 1/5 − 0.75 β.
const BETA: f64 = 0.04;
const EXPONENT: f64 = 0.2 - BETA * 0.75;
const SAFETY: f64 = 0.9;
/// Largest step decrease per step: h_new ≥ h / 5.
const MAX_DECREASE: f64 = 5.0;
/// Largest step increase per step: h_new ≤ 10 h.
const MAX_INCREASE: f64 = 10.0;
/// Step reduction after a failed evaluation (the system said no, or non-finite values).
const FAILURE_REDUCTION: f64 = 0.25;

/// out = y + h Σ_j a_j k_j: the input of a stage. `S` is a constant so the sum unrolls.
#[inline(always)]
fn stage_input<const N: usize, const S: usize>(
    out: &mut [f64; N],
    y: &[f64; N],
    h: f64,
    a: [f64; S],
    k: &[[f64; N]; 7],
) {
    for i in 0..N {
        let mut sum = 0.0;
        for j in 0..S {
            sum += a[j] * k[j][i];
        }
        out[i] = y[i] + h * sum;
    }
}

/// Why the last attempt failed, reported if the step size then underflows.
#[derive(Debug, Clone, PartialEq)]
enum Failure<E> {
    None,
    System { time: f64, error: E },
    NonFinite { time: f64, component: usize },
}

/// The Dormand–Prince 5(4) integrator with all its state: solution, FSAL derivative,
/// step-size controller and dense-output coefficients. `Clone` copies everything needed
/// to replay a run bit-identically.
#[derive(Debug, Clone, PartialEq)]
pub struct Dopri5<const N: usize> {
    options: IntegratorOptions,
    t: f64,
    y: [f64; N],
    /// f(t, y) (first stage of the next step, FSAL).
    f: [f64; N],
    /// Proposed next step size.
    h: f64,
    /// Error of the last accepted step (PI controller memory), ≥ 1e-4.
    previous_error: f64,
    last_rejected: bool,
    started: bool,
    t_previous: f64,
    h_previous: f64,
    /// Continuous-extension coefficients of the last accepted step.
    dense: [[f64; N]; 5],
    stats: Statistics,
    // Stage storage kept here so a step does not put seven arrays on the stack.
    k: [[f64; N]; 7],
    y_stage: [f64; N],
    y_new: [f64; N],
}

/// Everything that determines the future of a [`Dopri5`] run (its stage scratch space
/// excluded): what an FMU state stores.
#[derive(Debug, Clone, PartialEq)]
pub struct Dopri5Snapshot<const N: usize> {
    pub options: IntegratorOptions,
    pub t: f64,
    pub y: [f64; N],
    pub f: [f64; N],
    pub h: f64,
    pub previous_error: f64,
    pub last_rejected: bool,
    pub started: bool,
    pub t_previous: f64,
    pub h_previous: f64,
    pub dense: [[f64; N]; 5],
    pub stats: Statistics,
}

impl<const N: usize> Dopri5<N> {
    /// The integrator's complete state.
    pub fn snapshot(&self) -> Dopri5Snapshot<N> {
        Dopri5Snapshot {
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
        }
    }

    /// An integrator that continues exactly where the snapshot's left off.
    pub fn from_snapshot(s: &Dopri5Snapshot<N>) -> Self {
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
            ..Self::new(s.options)
        }
    }

    /// Re-evaluates f(t, y) after the system changed at the current time (a new input
    /// value, a tuned parameter); the step-size controller keeps its state.
    pub fn refresh<S: OdeSystem<N>>(
        &mut self,
        system: &S,
    ) -> Result<(), IntegrationError<S::Error>> {
        if !self.started {
            return Err(IntegrationError::InvalidOptions(
                "refresh before start".to_string(),
            ));
        }
        self.stats.rhs_evaluations += 1;
        let mut f = [0.0; N];
        system
            .rhs(self.t, &self.y, &mut f)
            .map_err(|error| IntegrationError::System {
                time: self.t,
                error,
            })?;
        if let Some(component) = f.iter().position(|v| !v.is_finite()) {
            return Err(IntegrationError::NonFiniteState {
                time: self.t,
                component,
            });
        }
        self.f = f;
        // The old continuous extension belongs to the old system.
        self.t_previous = self.t;
        self.h_previous = 0.0;
        self.dense[0] = self.y;
        Ok(())
    }

    /// A new integrator; call [`Integrator::start`] before stepping.
    pub fn new(options: IntegratorOptions) -> Self {
        Self {
            options,
            t: 0.0,
            y: [0.0; N],
            f: [0.0; N],
            h: 0.0,
            previous_error: 1e-4,
            last_rejected: false,
            started: false,
            t_previous: 0.0,
            h_previous: 0.0,
            dense: [[0.0; N]; 5],
            stats: Statistics::default(),
            k: [[0.0; N]; 7],
            y_stage: [0.0; N],
            y_new: [0.0; N],
        }
    }

    pub fn options(&self) -> &IntegratorOptions {
        &self.options
    }

    /// The step size the controller proposes for the next step.
    pub fn proposed_step(&self) -> f64 {
        self.h
    }

    /// Changes tolerances or limits mid-run; the controller state is kept.
    pub fn set_options(&mut self, options: IntegratorOptions) -> Result<(), String> {
        options.validate()?;
        self.options = options;
        self.h = self.h.min(options.max_step);
        Ok(())
    }

    /// Error weight of component i: max(atol, rtol·max(|y_old|, |y_new|)) (ode45).
    #[inline]
    fn scale(&self, old: f64, new: f64) -> f64 {
        self.options
            .atol
            .max(self.options.rtol * old.abs().max(new.abs()))
    }

    /// Hairer's automatic choice of the first step, in the infinity norm.
    fn initial_step<S: OdeSystem<N>>(&mut self, system: &S) -> Result<f64, S::Error> {
        let mut dnf = 0.0f64;
        let mut dny = 0.0f64;
        for i in 0..N {
            let sk = self.scale(self.y[i], self.y[i]);
            dnf = dnf.max((self.f[i] / sk).abs());
            dny = dny.max((self.y[i] / sk).abs());
        }
        let mut h = if dnf <= 1e-10 || dny <= 1e-10 {
            1e-6
        } else {
            0.01 * dny / dnf
        };
        h = h.min(self.options.max_step);
        // One explicit Euler step estimates the second derivative.
        let mut attempts = 0;
        let f1 = loop {
            for i in 0..N {
                self.y_stage[i] = self.y[i] + h * self.f[i];
            }
            self.stats.rhs_evaluations += 1;
            let mut f1 = [0.0; N];
            match system.rhs(self.t + h, &self.y_stage, &mut f1) {
                Ok(()) => break f1,
                Err(e) if attempts >= 20 => return Err(e),
                Err(_) => {
                    h *= 0.1;
                    attempts += 1;
                }
            }
        };
        let mut der2 = 0.0f64;
        for i in 0..N {
            let sk = self.scale(self.y[i], self.y[i]);
            der2 = der2.max(((f1[i] - self.f[i]) / sk).abs());
        }
        der2 /= h;
        let der12 = der2.max(dnf);
        let h1 = if !(der12 > 1e-15) || !der12.is_finite() {
            (h * 1e-3).max(1e-6)
        } else {
            (0.01 / der12).powf(0.2)
        };
        Ok((100.0 * h).min(h1).min(self.options.max_step))
    }

    /// Runs the seven stages for step `h` from (t, y); the result lands in `y_new` and
    /// `k[6]` = f(t + h, y_new). Returns the error norm, or the failure.
    fn attempt<S: OdeSystem<N>>(&mut self, system: &S, h: f64) -> Result<f64, Failure<S::Error>> {
        let t = self.t;
        self.k[0] = self.f;
        stage_input(&mut self.y_stage, &self.y, h, [A21], &self.k);
        self.evaluate(system, t + C2 * h, 1, true)?;
        stage_input(&mut self.y_stage, &self.y, h, [A31, A32], &self.k);
        self.evaluate(system, t + C3 * h, 2, true)?;
        stage_input(&mut self.y_stage, &self.y, h, [A41, A42, A43], &self.k);
        self.evaluate(system, t + C4 * h, 3, true)?;
        stage_input(&mut self.y_stage, &self.y, h, [A51, A52, A53, A54], &self.k);
        self.evaluate(system, t + C5 * h, 4, true)?;
        stage_input(
            &mut self.y_stage,
            &self.y,
            h,
            [A61, A62, A63, A64, A65],
            &self.k,
        );
        self.evaluate(system, t + h, 5, true)?;
        for i in 0..N {
            self.y_new[i] = self.y[i]
                + h * (A71 * self.k[0][i]
                    + A73 * self.k[2][i]
                    + A74 * self.k[3][i]
                    + A75 * self.k[4][i]
                    + A76 * self.k[5][i]);
        }
        self.evaluate(system, t + h, 6, false)?;
        let mut err = 0.0f64;
        for i in 0..N {
            let e = h
                * (E1 * self.k[0][i]
                    + E3 * self.k[2][i]
                    + E4 * self.k[3][i]
                    + E5 * self.k[4][i]
                    + E6 * self.k[5][i]
                    + E7 * self.k[6][i]);
            let ratio = (e / self.scale(self.y[i], self.y_new[i])).abs();
            if !ratio.is_finite() || !self.y_new[i].is_finite() {
                return Err(Failure::NonFinite {
                    time: t + h,
                    component: i,
                });
            }
            err = err.max(ratio);
        }
        Ok(err)
    }

    /// k[stage] = f(time, y_stage or y_new).
    #[inline]
    fn evaluate<S: OdeSystem<N>>(
        &mut self,
        system: &S,
        time: f64,
        stage: usize,
        from_stage: bool,
    ) -> Result<(), Failure<S::Error>> {
        self.stats.rhs_evaluations += 1;
        let y = if from_stage {
            &self.y_stage
        } else {
            &self.y_new
        };
        let mut k = [0.0; N];
        let result = system.rhs(time, y, &mut k);
        self.k[stage] = k;
        result.map_err(|error| Failure::System { time, error })?;
        if let Some(component) = self.k[stage].iter().position(|v| !v.is_finite()) {
            return Err(Failure::NonFinite { time, component });
        }
        Ok(())
    }

    /// Continuous-extension coefficients for the step just accepted (before y, f move on).
    fn build_dense_output(&mut self, h: f64) {
        for i in 0..N {
            let ydiff = self.y_new[i] - self.y[i];
            let bspl = h * self.k[0][i] - ydiff;
            self.dense[0][i] = self.y[i];
            self.dense[1][i] = ydiff;
            self.dense[2][i] = bspl;
            self.dense[3][i] = ydiff - h * self.k[6][i] - bspl;
            self.dense[4][i] = h
                * (D1 * self.k[0][i]
                    + D3 * self.k[2][i]
                    + D4 * self.k[3][i]
                    + D5 * self.k[4][i]
                    + D6 * self.k[5][i]
                    + D7 * self.k[6][i]);
        }
    }
}

impl<const N: usize> Integrator<N> for Dopri5<N> {
    fn start<S: OdeSystem<N>>(
        &mut self,
        system: &S,
        t0: f64,
        y0: &[f64; N],
    ) -> Result<(), IntegrationError<S::Error>> {
        self.options
            .validate()
            .map_err(IntegrationError::InvalidOptions)?;
        if !t0.is_finite() {
            return Err(IntegrationError::InvalidOptions(format!(
                "start time {t0} is not finite"
            )));
        }
        if let Some(component) = y0.iter().position(|v| !v.is_finite()) {
            return Err(IntegrationError::NonFiniteState {
                time: t0,
                component,
            });
        }
        self.t = t0;
        self.y = *y0;
        self.t_previous = t0;
        self.h_previous = 0.0;
        self.previous_error = 1e-4;
        self.last_rejected = false;
        self.stats = Statistics::default();
        self.stats.rhs_evaluations += 1;
        let mut f = [0.0; N];
        system
            .rhs(t0, y0, &mut f)
            .map_err(|error| IntegrationError::System { time: t0, error })?;
        if let Some(component) = f.iter().position(|v| !v.is_finite()) {
            return Err(IntegrationError::NonFiniteState {
                time: t0,
                component,
            });
        }
        self.f = f;
        self.h = match self.options.initial_step {
            Some(h) => h.min(self.options.max_step),
            None => self
                .initial_step(system)
                .map_err(|error| IntegrationError::System { time: t0, error })?,
        };
        self.dense = [*y0, [0.0; N], [0.0; N], [0.0; N], [0.0; N]];
        self.started = true;
        Ok(())
    }

    fn step<S: OdeSystem<N>>(
        &mut self,
        system: &S,
        t_limit: f64,
    ) -> Result<(), IntegrationError<S::Error>> {
        if !self.started {
            return Err(IntegrationError::InvalidOptions(
                "step before start".to_string(),
            ));
        }
        if !(t_limit > self.t) {
            return Err(IntegrationError::InvalidOptions(format!(
                "step limit t = {t_limit} s is not after the current time {} s",
                self.t
            )));
        }
        let mut failure = Failure::None;
        loop {
            let mut h = self.h.min(self.options.max_step);
            let remaining = t_limit - self.t;
            // Land on the limit rather than leave a sliver of under 1 % of a step.
            let last = self.t + 1.01 * h >= t_limit;
            if last {
                h = remaining;
            }
            let h_min = 16.0 * f64::EPSILON * self.t.abs().max(f64::MIN_POSITIVE);
            if h < h_min {
                return Err(match failure {
                    Failure::System { time, error } => IntegrationError::System { time, error },
                    Failure::NonFinite { time, component } => {
                        IntegrationError::NonFiniteState { time, component }
                    }
                    Failure::None => IntegrationError::StepSizeUnderflow {
                        time: self.t,
                        step: h,
                    },
                });
            }
            match self.attempt(system, h) {
                Err(f) => {
                    // The step ran into a state the system cannot evaluate (or NaN):
                    // retry shorter; only if that fails down to the smallest step is
                    // it an error, reported with its cause.
                    self.stats.rejected_steps += 1;
                    self.h = h * FAILURE_REDUCTION;
                    self.last_rejected = true;
                    failure = f;
                }
                Ok(err) if err <= 1.0 => {
                    let fac11 = err.powf(EXPONENT);
                    let mut factor = fac11 / self.previous_error.powf(BETA);
                    factor = (1.0 / MAX_INCREASE).max(MAX_DECREASE.min(factor / SAFETY));
                    let mut h_new = h / factor;
                    if self.last_rejected {
                        h_new = h_new.min(h);
                    }
                    self.previous_error = err.max(1e-4);
                    self.build_dense_output(h);
                    self.t_previous = self.t;
                    self.h_previous = h;
                    self.t = if last { t_limit } else { self.t + h };
                    self.y = self.y_new;
                    self.f = self.k[6];
                    self.h = h_new.min(self.options.max_step);
                    self.last_rejected = false;
                    self.stats.accepted_steps += 1;
                    return Ok(());
                }
                Ok(err) => {
                    let fac11 = err.powf(EXPONENT);
                    self.h = h / MAX_DECREASE.min(fac11 / SAFETY);
                    self.last_rejected = true;
                    self.stats.rejected_steps += 1;
                    failure = Failure::None;
                }
            }
        }
    }

    fn time(&self) -> f64 {
        self.t
    }

    fn state(&self) -> &[f64; N] {
        &self.y
    }

    fn last_step_interval(&self) -> (f64, f64) {
        (self.t_previous, self.t)
    }

    fn dense_output(&self, t: f64, out: &mut [f64; N]) -> bool {
        if !(t >= self.t_previous && t <= self.t) {
            return false;
        }
        if self.h_previous == 0.0 || t == self.t {
            *out = self.y;
            return true;
        }
        let theta = (t - self.t_previous) / self.h_previous;
        let theta1 = 1.0 - theta;
        let d = &self.dense;
        for i in 0..N {
            out[i] = d[0][i]
                + theta * (d[1][i] + theta1 * (d[2][i] + theta * (d[3][i] + theta1 * d[4][i])));
        }
        true
    }

    fn statistics(&self) -> Statistics {
        self.stats
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// y' = y cos t, y(0) = 1: y = exp(sin t).
    struct ExpSin;
    impl OdeSystem<1> for ExpSin {
        type Error = String;
        fn rhs(&self, t: f64, y: &[f64; 1], d: &mut [f64; 1]) -> Result<(), String> {
            d[0] = y[0] * t.cos();
            Ok(())
        }
    }

    /// Harmonic oscillator y'' = −y.
    struct Oscillator;
    impl OdeSystem<2> for Oscillator {
        type Error = String;
        fn rhs(&self, _t: f64, y: &[f64; 2], d: &mut [f64; 2]) -> Result<(), String> {
            d[0] = y[1];
            d[1] = -y[0];
            Ok(())
        }
    }

    fn fixed_step(h: f64) -> IntegratorOptions {
        // Tolerances so loose that no step is ever rejected or shortened: the method
        // runs at h exactly, which isolates its order of accuracy.
        IntegratorOptions {
            rtol: 1e10,
            atol: 1e10,
            max_step: h,
            initial_step: Some(h),
        }
    }

    fn integrate_to<S: OdeSystem<N>, const N: usize>(
        system: &S,
        options: IntegratorOptions,
        y0: [f64; N],
        t_end: f64,
    ) -> Dopri5<N> {
        let mut solver = Dopri5::new(options);
        solver.start(system, 0.0, &y0).unwrap();
        while solver.time() < t_end {
            solver.step(system, t_end).unwrap();
        }
        solver
    }

    #[test]
    fn fifth_order_convergence_at_fixed_steps() {
        let exact = 2.0f64.sin().exp();
        let errors: Vec<f64> = [0.2, 0.1, 0.05]
            .iter()
            .map(|&h| {
                let s = integrate_to(&ExpSin, fixed_step(h), [1.0], 2.0);
                assert_eq!(s.time(), 2.0);
                (s.state()[0] - exact).abs()
            })
            .collect();
        for pair in errors.windows(2) {
            let order = (pair[0] / pair[1]).log2();
            assert!(
                (4.6..5.6).contains(&order),
                "observed order {order}, errors {errors:?}"
            );
        }
    }

    #[test]
    fn adaptive_error_follows_the_tolerance() {
        let exact = 10.0f64.sin().exp();
        for tol in [1e-6, 1e-9] {
            let opts = IntegratorOptions {
                rtol: tol,
                atol: tol,
                ..IntegratorOptions::default()
            };
            let s = integrate_to(&ExpSin, opts, [1.0], 10.0);
            let err = (s.state()[0] - exact).abs();
            // Local error per step is below tol; over ~ a few dozen steps the global
            // error stays within a small multiple of it.
            assert!(err < 10.0 * tol, "tol {tol}: error {err}");
            let st = s.statistics();
            assert_eq!(
                st.rhs_evaluations,
                2 + 6 * (st.accepted_steps + st.rejected_steps)
            );
        }
    }

    #[test]
    fn dense_output_is_accurate_between_steps() {
        let tol = 1e-8;
        let opts = IntegratorOptions {
            rtol: tol,
            atol: tol,
            ..IntegratorOptions::default()
        };
        let mut s = Dopri5::new(opts);
        s.start(&Oscillator, 0.0, &[1.0, 0.0]).unwrap();
        let error_at = |t: f64, y: &[f64; 2]| (y[0] - t.cos()).abs().max((y[1] + t.sin()).abs());
        let (mut node_error, mut interior_error) = (0.0f64, 0.0f64);
        let mut steps = 0;
        while s.time() < 20.0 {
            s.step(&Oscillator, 20.0).unwrap();
            steps += 1;
            let (t0, t1) = s.last_step_interval();
            node_error = node_error.max(error_at(t1, s.state()));
            for k in 1..10 {
                let t = t0 + (t1 - t0) * k as f64 / 10.0;
                let mut y = [0.0; 2];
                assert!(s.dense_output(t, &mut y));
                interior_error = interior_error.max(error_at(t, &y));
            }
        }
        // The steps are long (mean > 0.05 s: the interpolant bridges real gaps) ...
        assert!(20.0 / (steps as f64) > 0.05, "{steps} steps");
        // ... and between the nodes the 4th-order extension is as accurate as the
        // solution at the nodes (whose error is the accumulated global error).
        assert!(
            interior_error <= 1.5 * node_error.max(tol),
            "interior {interior_error:e}, nodes {node_error:e}"
        );
        let mut y = [0.0; 2];
        assert!(!s.dense_output(s.time() + 1.0, &mut y));
        assert!(!s.dense_output(s.last_step_interval().0 - 1e-3, &mut y));
    }

    #[test]
    fn steps_never_pass_the_limit_and_respect_max_step() {
        let opts = IntegratorOptions {
            max_step: 0.3,
            ..IntegratorOptions::default()
        };
        let mut s = Dopri5::new(opts);
        s.start(&ExpSin, 0.0, &[1.0]).unwrap();
        while s.time() < 1.7 {
            s.step(&ExpSin, 1.7).unwrap();
            let (t0, t1) = s.last_step_interval();
            assert!(t1 - t0 <= 0.3 + 1e-15 && t1 <= 1.7);
        }
        assert_eq!(s.time(), 1.7);
        assert!(
            s.step(&ExpSin, 1.7).is_err(),
            "limit not after current time"
        );
    }

    /// y' = y²: blows up in finite time, so the steps shrink to nothing.
    struct BlowUp;
    impl OdeSystem<1> for BlowUp {
        type Error = String;
        fn rhs(&self, _t: f64, y: &[f64; 1], d: &mut [f64; 1]) -> Result<(), String> {
            d[0] = y[0] * y[0];
            Ok(())
        }
    }

    #[test]
    fn step_size_underflow_is_reported_with_its_time() {
        // y' = y², y(0) = 1: y = 1/(1 − t), singular at t = 1.
        let mut s = Dopri5::new(IntegratorOptions::default());
        s.start(&BlowUp, 0.0, &[1.0]).unwrap();
        let err = loop {
            match s.step(&BlowUp, 2.0) {
                Ok(()) => continue,
                Err(e) => break e,
            }
        };
        match err.clone() {
            IntegrationError::StepSizeUnderflow { time, .. }
            | IntegrationError::NonFiniteState { time, .. } => {
                assert!((time - 1.0).abs() < 1e-3, "failed at {time}");
                assert!(time >= s.time());
            }
            other => panic!("unexpected {other:?}"),
        }
        // The numerical pole sits within the tolerance of the true one at t = 1; the
        // kept state is the last accepted one, finite and huge.
        assert!((s.time() - 1.0).abs() < 1e-3, "{}", s.time());
        assert!(s.state()[0].is_finite() && s.state()[0] > 1e6);
    }

    /// The derivative turns NaN past t = 0.5 (sqrt of a negative number).
    struct NanAfterHalf;
    impl OdeSystem<1> for NanAfterHalf {
        type Error = String;
        fn rhs(&self, t: f64, _y: &[f64; 1], d: &mut [f64; 1]) -> Result<(), String> {
            d[0] = (0.5 - t).sqrt();
            Ok(())
        }
    }

    #[test]
    fn non_finite_state_is_reported_and_last_state_kept() {
        let mut s = Dopri5::new(IntegratorOptions::default());
        s.start(&NanAfterHalf, 0.0, &[0.0]).unwrap();
        let err = loop {
            if let Err(e) = s.step(&NanAfterHalf, 1.0) {
                break e;
            }
        };
        let IntegrationError::NonFiniteState { time, component } = err else {
            panic!("expected NonFiniteState, got {err:?}");
        };
        assert_eq!(component, 0);
        assert!((time - 0.5).abs() < 1e-9, "failed at {time}");
        assert!(s.time() <= 0.5 && s.time() > 0.5 - 1e-9);
        // y = (1 − (1 − 2t)^1.5)/3 ... the kept state is the accepted one, finite.
        assert!(s.state()[0].is_finite());
        // A NaN start is refused at once.
        let mut s = Dopri5::new(IntegratorOptions::default());
        assert!(matches!(
            s.start(&Oscillator, 0.0, &[f64::NAN, 0.0]),
            Err(IntegrationError::NonFiniteState { component: 0, .. })
        ));
    }

    /// The system refuses states beyond y = 1 (like a wheel leaving the table).
    struct Bounded;
    impl OdeSystem<1> for Bounded {
        type Error = String;
        fn rhs(&self, _t: f64, y: &[f64; 1], d: &mut [f64; 1]) -> Result<(), String> {
            if y[0] > 1.0 {
                return Err(format!("y = {} beyond 1", y[0]));
            }
            d[0] = 1.0;
            Ok(())
        }
    }

    #[test]
    fn system_failure_is_reported_with_time_and_last_state_kept() {
        let mut s = Dopri5::new(IntegratorOptions::default());
        s.start(&Bounded, 0.0, &[0.0]).unwrap();
        let err = loop {
            if let Err(e) = s.step(&Bounded, 3.0) {
                break e;
            }
        };
        let IntegrationError::System { time, error } = err else {
            panic!("expected System, got {err:?}");
        };
        assert!(error.contains("beyond 1"));
        // y = t: the boundary is crossed at t = 1; the last accepted state is at it.
        assert!((time - 1.0).abs() < 1e-9, "{time}");
        assert!(s.state()[0] <= 1.0 && s.state()[0] > 1.0 - 1e-9);
        assert!((s.state()[0] - s.time()).abs() < 1e-12);
    }

    #[test]
    fn invalid_options_are_rejected() {
        for bad in [
            IntegratorOptions {
                rtol: 0.0,
                ..IntegratorOptions::default()
            },
            IntegratorOptions {
                atol: f64::NAN,
                ..IntegratorOptions::default()
            },
            IntegratorOptions {
                max_step: -1.0,
                ..IntegratorOptions::default()
            },
        ] {
            let mut s = Dopri5::new(bad);
            assert!(matches!(
                s.start(&ExpSin, 0.0, &[1.0]),
                Err(IntegrationError::InvalidOptions(_))
            ));
        }
    }
}
