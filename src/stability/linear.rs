//! Linear stability of the centred running: the steady state at a speed (Newton on the
//! right-hand side with all velocities zero), its Jacobian by central finite
//! differences, the eigenvalues (nalgebra's real Schur form), the least-damped
//! oscillatory mode, and the Hopf speed v_H where that mode's real part crosses zero.

use nalgebra::{DMatrix, DVector};

use crate::bogie::equilibrium::rolling_spin;
use crate::bogie::model::Bogie;
use crate::bogie::speed::SpeedProfile;
use crate::bogie::state::{Body, STATES};
use crate::simulation::initial_state;
use crate::support::figure::Figure;

/// A model the linear analysis can linearise about its centred steady state: the bogie,
/// and the whole wagon built of two.
pub trait Linearisable: Sync + Sized {
    /// Number of first-order states.
    fn states(&self) -> usize;
    /// The steady state's unknowns: (state index, residual row, Newton's
    /// finite-difference step). The positions with their accelerations; the spins with
    /// their own derivatives.
    fn steady_unknowns(&self) -> Vec<(usize, usize, f64)>;
    /// Newton's start: the static equilibrium.
    fn static_state(&self) -> Result<Vec<f64>, String>;
    /// dx/dt at t = 0.
    fn rhs(&self, x: &[f64], dx: &mut [f64]) -> Result<(), String>;
    /// The Jacobian's central-difference step for state `i` (scale 1).
    fn jacobian_step(&self, i: usize) -> f64;
    /// A copy running at the constant `speed`.
    fn at_speed(&self, speed: f64) -> Result<Self, String>;
    /// The (initial) speed, for messages.
    fn speed(&self) -> f64;
}

/// The bogie's finite-difference steps: lateral positions stay well inside one cell
/// (1e-5 m) of the contact table so the central difference sees its two adjacent cells.
pub fn bogie_fd_step(i: usize) -> f64 {
    if i >= 24 || i % 2 == 1 {
        1e-6
    } else {
        1e-8
    }
}

impl Linearisable for Bogie {
    fn states(&self) -> usize {
        STATES
    }

    fn steady_unknowns(&self) -> Vec<(usize, usize, f64)> {
        (0..12)
            .map(|k| (2 * k, 2 * k + 1, 1e-9))
            .chain([(24, 24, 1e-6), (25, 25, 1e-6)])
            .collect()
    }

    fn static_state(&self) -> Result<Vec<f64>, String> {
        let mut x = initial_state(self, &[]).map_err(|e| e.to_string())?;
        if self.track().is_some() {
            // On a curve the steady state is the curving state (docs/track.md).
            let curving = crate::simulation::curving::steady_curving(self, 0.0, &x)
                .map_err(|e| format!("at V = {} m/s: {e}", Figure(Bogie::speed(self).initial)))?;
            return Ok(curving.to_vec());
        }
        // The spins start rolling: at β̇ = 0 an r0 a few millimetres from the table's
        // radius (0.42 or 0.43 m) saturates the longitudinal creep, the spins' rows of
        // Newton's Jacobian vanish, and the steady state was "singular".
        let spin = rolling_spin(self).map_err(|e| e.to_string())?;
        for i in Body::WHEELSETS.iter().filter_map(|w| w.spin_index()) {
            x[i] = spin;
        }
        Ok(x.to_vec())
    }

    fn rhs(&self, x: &[f64], dx: &mut [f64]) -> Result<(), String> {
        let x: &[f64; STATES] = x.try_into().map_err(|_| state_size(x.len(), STATES))?;
        let dx: &mut [f64; STATES] = dx.try_into().map_err(|_| "dx: wrong size".to_string())?;
        self.derivatives(0.0, x, dx).map_err(|e| e.to_string())
    }

    fn jacobian_step(&self, i: usize) -> f64 {
        bogie_fd_step(i)
    }

    fn at_speed(&self, speed: f64) -> Result<Self, String> {
        let mut b = self.clone();
        b.set_speed(SpeedProfile::constant(speed))
            .map_err(|e| e.to_string())?;
        Ok(b)
    }

    fn speed(&self) -> f64 {
        Bogie::speed(self).initial
    }
}

/// The message for a state vector of the wrong length.
pub fn state_size(got: usize, expected: usize) -> String {
    format!("a state of {got} components where the model has {expected}")
}

/// The residual of the steady state: the rows of the unknowns.
fn residual<M: Linearisable>(
    model: &M,
    unknowns: &[(usize, usize, f64)],
    x: &[f64],
) -> Result<DVector<f64>, String> {
    let mut dx = vec![0.0; model.states()];
    model.rhs(x, &mut dx)?;
    Ok(DVector::from_iterator(
        unknowns.len(),
        unknowns.iter().map(|&(_, row, _)| dx[row]),
    ))
}

/// The centred steady state of `model` at its (constant) speed: positions and spin
/// perturbations at which every acceleration vanishes, velocities zero. Newton's method
/// from the static equilibrium, with a finite-difference Jacobian.
pub fn steady_state_of<M: Linearisable>(model: &M) -> Result<Vec<f64>, String> {
    let mut x = model.static_state()?;
    let u = model.steady_unknowns();
    for _ in 0..50 {
        let r = residual(model, &u, &x)?;
        if r.amax() < 1e-9 {
            return Ok(x);
        }
        let mut j = DMatrix::zeros(u.len(), u.len());
        for (col, &(i, _, h)) in u.iter().enumerate() {
            let mut plus = x.clone();
            let mut minus = x.clone();
            plus[i] += h;
            minus[i] -= h;
            let column = (residual(model, &u, &plus)? - residual(model, &u, &minus)?) / (2.0 * h);
            j.set_column(col, &column);
        }
        let step = j
            .lu()
            .solve(&(-r))
            .ok_or("steady state: singular Jacobian")?;
        for (k, &(i, _, _)) in u.iter().enumerate() {
            x[i] += step[k];
        }
    }
    Err(format!(
        "steady state: Newton did not converge at V = {} m/s",
        model.speed()
    ))
}

/// The bogie's centred steady state ([`steady_state_of`]).
pub fn steady_state(bogie: &Bogie) -> Result<[f64; STATES], String> {
    let x = steady_state_of(bogie)?;
    x.as_slice()
        .try_into()
        .map_err(|_| state_size(x.len(), STATES))
}

/// The Jacobian ∂f/∂x of `model`'s right-hand side at `x` by central differences
/// (steps scaled by `scale`, 1 by default).
pub fn jacobian_of<M: Linearisable>(
    model: &M,
    x: &[f64],
    scale: f64,
) -> Result<DMatrix<f64>, String> {
    let n = model.states();
    if x.len() != n {
        return Err(state_size(x.len(), n));
    }
    let mut j = DMatrix::zeros(n, n);
    let mut f_plus = vec![0.0; n];
    let mut f_minus = vec![0.0; n];
    let mut plus = x.to_vec();
    let mut minus = x.to_vec();
    for i in 0..n {
        let h = model.jacobian_step(i) * scale;
        plus[i] = x[i] + h;
        minus[i] = x[i] - h;
        model.rhs(&plus, &mut f_plus)?;
        model.rhs(&minus, &mut f_minus)?;
        plus[i] = x[i];
        minus[i] = x[i];
        for r in 0..n {
            j[(r, i)] = (f_plus[r] - f_minus[r]) / (2.0 * h);
        }
    }
    Ok(j)
}

/// The bogie's Jacobian ([`jacobian_of`]).
pub fn jacobian(bogie: &Bogie, x: &[f64; STATES], scale: f64) -> Result<DMatrix<f64>, String> {
    jacobian_of(bogie, x, scale)
}

/// Eigenvalues (re, im) of a real square matrix, by nalgebra's real Schur form; empty
/// if that does not converge ([`try_eigenvalues`]).
pub fn eigenvalues(m: &DMatrix<f64>) -> Vec<(f64, f64)> {
    try_eigenvalues(m).unwrap_or_default()
}

/// Schur iterations allowed per eigenvalue.
const SCHUR_ITERATIONS_PER_EIGENVALUE: usize = 100;

/// The eigenvalues (re, im) of `m`, or an error when nalgebra's real Schur iteration
/// does not converge on it.
///
/// nalgebra's Francis iteration has no exceptional shifts and, without a limit, can
/// loop for ever (nalgebra issues #611, #764, #1528). It does so on the wagon's 62 × 62
/// Jacobian at some speeds: at 50, 70, 120 m/s … of a 5 m/s scan on the project's
/// table. So it runs with an iteration limit, on `m` first (the bogie's figures stay as
/// they were), then on exact similarity transforms of it, which have the same
/// eigenvalues but lead the iteration another way: `m` balanced (Parlett & Reinsch,
/// by powers of two), and both with the states in reverse order (a permutation).
pub fn try_eigenvalues(m: &DMatrix<f64>) -> Result<Vec<(f64, f64)>, String> {
    first_converged(similar_matrices(m))
}

/// The eigenvalues of `m` computed another way than [`try_eigenvalues`]'s: on `m`
/// balanced and with its states in reverse order first, so that the rounding of the
/// Schur iteration takes another course. Where `m`'s entries span many orders of
/// magnitude (a parameter far out of range), an eigenvalue far below eps·‖m‖ is only
/// rounding, and the two ways part.
fn eigenvalues_another_way(m: &DMatrix<f64>) -> Result<Vec<(f64, f64)>, String> {
    let [direct, balanced, balanced_reversed, reversed] = similar_matrices(m);
    first_converged([balanced_reversed, reversed, balanced, direct])
}

/// `m`, balanced, balanced in reverse state order, and in reverse order: exact
/// similarity transforms with `m`'s eigenvalues.
fn similar_matrices(m: &DMatrix<f64>) -> [DMatrix<f64>; 4] {
    let n = m.nrows();
    let reversed = DMatrix::from_fn(n, n, |r, c| m[(n - 1 - r, n - 1 - c)]);
    [
        m.clone(),
        balance(m.clone()),
        balance(reversed.clone()),
        reversed,
    ]
}

/// The eigenvalues of the first of `candidates` (similar matrices) on which nalgebra's
/// Schur iteration converges within its limit.
fn first_converged(candidates: [DMatrix<f64>; 4]) -> Result<Vec<(f64, f64)>, String> {
    let n = candidates[0].nrows();
    for candidate in candidates {
        let limit = SCHUR_ITERATIONS_PER_EIGENVALUE * n.max(1);
        if let Some(schur) = nalgebra::linalg::Schur::try_new(candidate, f64::EPSILON, limit) {
            return Ok(schur
                .complex_eigenvalues()
                .iter()
                .map(|c| (c.re, c.im))
                .collect());
        }
    }
    Err(format!(
        "the eigenvalues of a {n} x {n} Jacobian did not converge (nalgebra's Schur \
         iteration, also on the balanced and the permuted matrix)"
    ))
}

/// Parlett & Reinsch's balancing (as LAPACK's dgebal without permutation): scales row
/// and column i by a power of two until their off-diagonal 1-norms are within a factor
/// of two; the eigenvalues are those of `m`.
fn balance(mut m: DMatrix<f64>) -> DMatrix<f64> {
    let n = m.nrows();
    let radix = 2.0f64;
    let mut converged = false;
    while !converged {
        converged = true;
        for i in 0..n {
            let mut c = 0.0;
            let mut r = 0.0;
            for j in 0..n {
                if j != i {
                    c += m[(j, i)].abs();
                    r += m[(i, j)].abs();
                }
            }
            if c == 0.0 || r == 0.0 {
                continue;
            }
            let s = c + r;
            let mut f = 1.0;
            while c < r / radix {
                f *= radix;
                c *= radix * radix;
            }
            while c > r * radix {
                f /= radix;
                c /= radix * radix;
            }
            // (c + r) / f: the new column norm c0·f plus the new row norm r/f.
            if (c + r) / f < 0.95 * s {
                converged = false;
                for j in 0..n {
                    m[(i, j)] /= f;
                }
                for j in 0..n {
                    m[(j, i)] *= f;
                }
            }
        }
    }
    m
}

/// The least-damped oscillatory mode at one speed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mode {
    pub speed: f64,
    /// Real part [1/s] (> 0: the centred running is unstable).
    pub real: f64,
    /// Frequency \[Hz\].
    pub frequency: f64,
}

/// Oscillatory means at least this frequency [Hz] (excludes real pairs split by rounding).
const MIN_FREQUENCY: f64 = 0.05;

/// The eigenvalues of a Jacobian, as [`try_eigenvalues`] computes them or another way.
type Eigenvalues = fn(&DMatrix<f64>) -> Result<Vec<(f64, f64)>, String>;

/// The least-damped oscillatory mode of `model` (a copy is set to `speed`).
pub fn least_damped_mode<M: Linearisable>(model: &M, speed: f64) -> Result<Mode, String> {
    least_damped_mode_by(model, speed, 1.0, try_eigenvalues)
}

/// [`least_damped_mode`] computed another way: the Jacobian's finite-difference steps
/// halved, its eigenvalues by [`eigenvalues_another_way`].
fn least_damped_mode_checked<M: Linearisable>(model: &M, speed: f64) -> Result<Mode, String> {
    least_damped_mode_by(model, speed, CHECK_STEP_SCALE, eigenvalues_another_way)
}

/// The least damped of the oscillatory eigenvalues at `speed`, of the Jacobian with its
/// finite-difference steps scaled by `step_scale`, by `eigenvalues`.
fn least_damped_mode_by<M: Linearisable>(
    model: &M,
    speed: f64,
    step_scale: f64,
    eigenvalues: Eigenvalues,
) -> Result<Mode, String> {
    let b = model.at_speed(speed)?;
    let x = steady_state_of(&b)?;
    eigenvalues(&jacobian_of(&b, &x, step_scale)?)?
        .into_iter()
        .filter(|(_, im)| *im > 2.0 * std::f64::consts::PI * MIN_FREQUENCY)
        .map(|(re, im)| Mode {
            speed,
            real: re,
            frequency: im / (2.0 * std::f64::consts::PI),
        })
        .max_by(|a, b| a.real.total_cmp(&b.real))
        .ok_or_else(|| format!("no oscillatory mode at V = {speed} m/s"))
}

/// v_H: the speed in [low, high] where the least-damped oscillatory mode's real part
/// crosses zero, bracketed on a scan of `scan` steps and bisected to `tolerance`. The
/// scan's speeds are independent and are shared among `threads` threads.
pub fn hopf_speed<M: Linearisable>(
    bogie: &M,
    low: f64,
    high: f64,
    scan: usize,
    tolerance: f64,
    threads: usize,
) -> Result<(Mode, Vec<Mode>), String> {
    let speeds: Vec<f64> = (0..=scan)
        .map(|k| low + (high - low) * k as f64 / scan as f64)
        .collect();
    let chunk = speeds.len().div_ceil(threads.max(1));
    let scanned: Result<Vec<Result<Mode, String>>, String> = std::thread::scope(|scope| {
        let handles: Vec<_> = speeds
            .chunks(chunk)
            .map(|part| {
                crate::support::workers::beside(scope, move || {
                    part.iter()
                        .map(|&v| least_damped_mode(bogie, v))
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        let mut all = Vec::new();
        for h in handles {
            all.extend(h.join().map_err(|_| "a scan thread failed".to_string())?);
        }
        Ok(all)
    });
    // The scan up to its first failure: a steady state lost above the crossing (on a
    // curve, the curving state of a speed whose cant deficiency the wheels cannot carry)
    // does not hide v_H below it; lost below the crossing, it is the error.
    let mut modes = Vec::new();
    let mut failure = None;
    for result in scanned? {
        match result {
            Ok(mode) => modes.push(mode),
            Err(e) => {
                failure = Some((speeds[modes.len()], e));
                break;
            }
        }
    }
    let crossed = |modes: &[Mode]| {
        modes
            .windows(2)
            .any(|w| w[0].real < 0.0 && w[1].real >= 0.0)
    };
    if let (false, Some((lost, e))) = (crossed(&modes), failure) {
        // Lost before any crossing: the gap from the last speed the steady state was
        // found at is scanned again, in tenths, up to where it is lost. A crossing in
        // it is v_H: on a curve the curving state may be lost, at the flange, a little
        // above a crossing that the scan's steps would otherwise step over.
        let Some(&last) = modes.last() else {
            return Err(e);
        };
        let mut lost_at = (lost, e);
        for k in 1..GAP_STEPS {
            let v = last.speed + (lost - last.speed) * k as f64 / GAP_STEPS as f64;
            match least_damped_mode(bogie, v) {
                Ok(mode) => modes.push(mode),
                Err(e) => {
                    lost_at = (v, e);
                    break;
                }
            }
            if crossed(&modes) {
                break;
            }
        }
        if !crossed(&modes) {
            let (v, e) = lost_at;
            return Err(format!(
                "the steady state is lost at {} m/s before any crossing (found up to {} \
                 m/s): {e}",
                Figure(v),
                Figure(modes.last().map_or(low, |m| m.speed))
            ));
        }
    }
    let bracket = modes
        .windows(2)
        .find(|w| w[0].real < 0.0 && w[1].real >= 0.0)
        .ok_or_else(|| {
            format!("the centred running does not lose stability between {low} and {high} m/s")
        })?;
    let (mut lo, mut hi) = (bracket[0], bracket[1]);
    while hi.speed - lo.speed > tolerance {
        let mid = least_damped_mode(bogie, 0.5 * (lo.speed + hi.speed)).map_err(|e| {
            format!(
                "the least damped mode crosses between {} and {} m/s, where the steady state \
                 is lost: {e}",
                Figure(lo.speed),
                Figure(hi.speed)
            )
        })?;
        if mid.real < 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    check_resolved(bogie, &lo, &hi)?;
    // Linear interpolation of the real part's zero inside the final bracket.
    let t = -lo.real / (hi.real - lo.real);
    let speed = lo.speed + t * (hi.speed - lo.speed);
    let frequency = lo.frequency + t * (hi.frequency - lo.frequency);
    Ok((
        Mode {
            speed,
            real: 0.0,
            frequency,
        },
        modes,
    ))
}

/// The steps in which [`hopf_speed`] scans again the gap of its scan where the steady
/// state was lost before any crossing.
const GAP_STEPS: usize = 10;

/// Jacobian steps of the check in [`check_resolved`], relative to the analysis's.
const CHECK_STEP_SCALE: f64 = 0.5;

/// How far the check may move each real part at the final bracket's ends, as a
/// fraction of the real part's change across the bracket: v_H then moves by at most
/// about this fraction of the bracket, well inside the tolerance.
const CHECK_FRACTION: f64 = 0.25;

/// v_H only where the linearisation resolves it: the final bracket's modes computed
/// another way ([`least_damped_mode_checked`]) must bracket the crossing too, each real
/// part within [`CHECK_FRACTION`] of the change across the bracket from the analysis's.
/// Each of the two ways the linearisation can fail moves the real parts:
/// - the differences: halving the steps doubles the rounding's share of a central
///   difference's error and quarters the truncation's;
/// - the eigenvalues: where a parameter makes the Jacobian's entries span many orders
///   of magnitude, the hunting mode's real part (1e-3 1/s near v_H) lies below the
///   rounding of the Schur iteration, eps·‖J‖, which another course of the iteration
///   rounds otherwise.
///
/// At the spec's parameters the check moves the real parts by 4e-8 1/s, 3e-5 of their
/// change across the bracket. A primary lateral spring k1 from 1e9 to 1e15 N/m (near
/// rigid) gives v_H = 56.45 m/s and passes. The analysis before this check reported
/// v_H = 40.99 m/s at 1e20 N/m, 55.00 at 1e25 and 20.00 at 1e30: rounding.
fn check_resolved<M: Linearisable>(model: &M, lo: &Mode, hi: &Mode) -> Result<(), String> {
    let lo_check = least_damped_mode_checked(model, lo.speed)?;
    let hi_check = least_damped_mode_checked(model, hi.speed)?;
    let allowed = CHECK_FRACTION * (hi.real - lo.real);
    let moved = (lo_check.real - lo.real)
        .abs()
        .max((hi_check.real - hi.real).abs());
    // Every comparison fails on a NaN, so a NaN anywhere fails the check.
    if moved <= allowed && lo_check.real < 0.0 && hi_check.real >= 0.0 {
        return Ok(());
    }
    Err(format!(
        "the linearisation does not resolve v_H: the least-damped mode's real part at V = {} \
         and {} m/s is {} and {} 1/s as computed, and {} and {} 1/s with the Jacobian's \
         finite-difference steps halved and its eigenvalues computed another way; the \
         right-hand side is too stiff or too rough here to be linearised (an extreme \
         parameter?)",
        Figure(lo.speed),
        Figure(hi.speed),
        Figure(lo.real),
        Figure(hi.real),
        Figure(lo_check.real),
        Figure(hi_check.real),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An oscillator of 2 Hz whose damping changes sign at `crossing` m/s, and whose
    /// steady state (the origin) is "lost" above `lost` m/s, as a curving state is.
    #[derive(Clone, Copy)]
    struct LostAbove {
        speed: f64,
        crossing: f64,
        lost: f64,
    }

    impl Linearisable for LostAbove {
        fn states(&self) -> usize {
            2
        }
        fn steady_unknowns(&self) -> Vec<(usize, usize, f64)> {
            vec![(0, 0, 1e-6), (1, 1, 1e-6)]
        }
        fn static_state(&self) -> Result<Vec<f64>, String> {
            if self.speed > self.lost {
                return Err(format!("no steady state at {} m/s", self.speed));
            }
            Ok(vec![0.0; 2])
        }
        fn rhs(&self, x: &[f64], dx: &mut [f64]) -> Result<(), String> {
            let (sigma, omega) = (
                0.1 * (self.speed - self.crossing),
                4.0 * std::f64::consts::PI,
            );
            dx[0] = sigma * x[0] - omega * x[1];
            dx[1] = omega * x[0] + sigma * x[1];
            Ok(())
        }
        fn jacobian_step(&self, _: usize) -> f64 {
            1e-6
        }
        fn at_speed(&self, speed: f64) -> Result<Self, String> {
            Ok(Self { speed, ..*self })
        }
        fn speed(&self) -> f64 {
            self.speed
        }
    }

    #[test]
    fn a_crossing_just_below_where_the_steady_state_is_lost_is_found() {
        // The scan's speeds are 5 m/s apart (20, 25, … 200): 55 is stable, 60 is lost.
        let model = LostAbove {
            speed: 20.0,
            crossing: 57.3,
            lost: 59.8,
        };
        let (mode, _) = hopf_speed(&model, 20.0, 200.0, 36, 1e-3, 1).expect("v_H in the gap");
        assert!((mode.speed - 57.3).abs() < 1e-3, "{mode:?}");
        assert!((mode.frequency - 2.0).abs() < 1e-6, "{mode:?}");
    }

    #[test]
    fn a_steady_state_lost_before_any_crossing_says_where() {
        let model = LostAbove {
            speed: 20.0,
            crossing: 59.9,
            lost: 59.8,
        };
        let e = hopf_speed(&model, 20.0, 200.0, 36, 1e-3, 1).expect_err("lost before crossing");
        // The gap 55–60 m/s in tenths: found up to 59.5, lost at 60.
        assert!(
            e.starts_with("the steady state is lost at 60 m/s before any crossing (found up to 59.5 m/s): no steady state at 60 m/s"),
            "{e}"
        );
    }

    #[test]
    fn eigenvalues_of_a_matrix_with_known_spectrum() {
        // Block diagonal: a damped oscillator (−0.5 ± 3i), a real −2 and a real 1.5,
        // then rotated by a fixed orthogonal similarity so no entry is trivially zero.
        let mut d = DMatrix::zeros(4, 4);
        d[(0, 0)] = -0.5;
        d[(0, 1)] = 3.0;
        d[(1, 0)] = -3.0;
        d[(1, 1)] = -0.5;
        d[(2, 2)] = -2.0;
        d[(3, 3)] = 1.5;
        let q = DMatrix::from_fn(4, 4, |i, j| {
            libm::sin((i * 4 + j) as f64 * 0.7) + if i == j { 2.0 } else { 0.0 }
        });
        let m = &q * &d * q.clone().try_inverse().unwrap();
        let mut ev = eigenvalues(&m);
        ev.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
        let expected = [(-2.0, 0.0), (-0.5, -3.0), (-0.5, 3.0), (1.5, 0.0)];
        for ((re, im), (er, ei)) in ev.iter().zip(expected) {
            assert!((re - er).abs() < 1e-10 && (im - ei).abs() < 1e-10, "{ev:?}");
        }
    }
}
