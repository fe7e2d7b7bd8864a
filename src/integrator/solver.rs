//! The integrator of a run, whichever [`Method`] it chose.

use nalgebra::{Const, DimMin};

use super::{
    Dopri5, IntegrationError, Integrator, IntegratorOptions, IntegratorSnapshot, Method, OdeSystem,
    Ros34pw2, Statistics, Tsit5,
};

/// One of the methods, dispatched per step (not per evaluation).
///
/// The Rosenbrock method is boxed: its N × N Jacobian would make every solver that
/// large (8.5 KB for the bogie, 38 KB for the wagon), and every move of a run, into an
/// FMU instance or an FMU state, a copy of it on the stack of a master's thread.
#[derive(Debug, Clone, PartialEq)]
pub enum Solver<const N: usize> {
    Dopri5(Dopri5<N>),
    Tsit5(Tsit5<N>),
    Ros34pw2(Box<Ros34pw2<N>>),
}

/// `$body` with `$s` bound to the method's integrator.
macro_rules! each {
    ($self:expr, $s:ident => $body:expr) => {
        match $self {
            Solver::Dopri5($s) => $body,
            Solver::Tsit5($s) => $body,
            Solver::Ros34pw2($s) => $body,
        }
    };
}

impl<const N: usize> Solver<N>
where
    Const<N>: DimMin<Const<N>, Output = Const<N>>,
{
    /// A new integrator of `method`; call [`Integrator::start`] before stepping.
    pub fn new(method: Method, options: IntegratorOptions) -> Self {
        match method {
            Method::Dopri5 => Solver::Dopri5(Dopri5::new(options)),
            Method::Tsit5 => Solver::Tsit5(Tsit5::new(options)),
            Method::Ros34pw2 => Solver::Ros34pw2(Box::new(Ros34pw2::new(options))),
        }
    }

    pub fn method(&self) -> Method {
        match self {
            Solver::Dopri5(_) => Method::Dopri5,
            Solver::Tsit5(_) => Method::Tsit5,
            Solver::Ros34pw2(_) => Method::Ros34pw2,
        }
    }

    pub fn options(&self) -> &IntegratorOptions {
        each!(self, s => s.options())
    }

    /// The complete state (an FMU state's).
    pub fn snapshot(&self) -> IntegratorSnapshot<N> {
        each!(self, s => s.snapshot())
    }

    /// The integrator that continues exactly where the snapshot's left off.
    pub fn from_snapshot(snapshot: &IntegratorSnapshot<N>) -> Result<Self, String> {
        Ok(match snapshot.method {
            Method::Dopri5 => Solver::Dopri5(Dopri5::from_snapshot(snapshot)?),
            Method::Tsit5 => Solver::Tsit5(Tsit5::from_snapshot(snapshot)?),
            Method::Ros34pw2 => Solver::Ros34pw2(Ros34pw2::from_snapshot(snapshot)?),
        })
    }

    /// Re-evaluates f(t, y) after the system changed at the current time.
    pub fn refresh<S: OdeSystem<N>>(
        &mut self,
        system: &S,
    ) -> Result<(), IntegrationError<S::Error>> {
        each!(self, s => s.refresh(system))
    }
}

impl<const N: usize> Integrator<N> for Solver<N>
where
    Const<N>: DimMin<Const<N>, Output = Const<N>>,
{
    fn start<S: OdeSystem<N>>(
        &mut self,
        system: &S,
        t0: f64,
        y0: &[f64; N],
    ) -> Result<(), IntegrationError<S::Error>> {
        each!(self, s => s.start(system, t0, y0))
    }

    fn step<S: OdeSystem<N>>(
        &mut self,
        system: &S,
        t_limit: f64,
    ) -> Result<(), IntegrationError<S::Error>> {
        each!(self, s => s.step(system, t_limit))
    }

    fn time(&self) -> f64 {
        each!(self, s => s.time())
    }

    fn state(&self) -> &[f64; N] {
        each!(self, s => s.state())
    }

    fn last_step_interval(&self) -> (f64, f64) {
        each!(self, s => s.last_step_interval())
    }

    fn dense_output(&self, t: f64, out: &mut [f64; N]) -> bool {
        each!(self, s => s.dense_output(t, out))
    }

    fn statistics(&self) -> Statistics {
        each!(self, s => s.statistics())
    }
}
