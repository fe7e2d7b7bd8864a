//! Linear stability of the centred running: the steady state at a speed (Newton on the
//! right-hand side with all velocities zero), its Jacobian by central finite
//! differences, the eigenvalues (nalgebra's real Schur form), the least-damped
//! oscillatory mode, and the Hopf speed v_H where that mode's real part crosses zero.

use nalgebra::{DMatrix, DVector};

use crate::model::Bogie;
use crate::simulation::initial_state;
use crate::speed::SpeedProfile;
use crate::state::STATES;

/// State indices that are unknowns of the steady state: the 12 positions and 2 spins.
fn unknowns() -> [usize; 14] {
    let mut u = [0; 14];
    for (k, slot) in u.iter_mut().take(12).enumerate() {
        *slot = 2 * k;
    }
    u[12] = 24;
    u[13] = 25;
    u
}

/// The residual of the steady state: accelerations and spin derivatives.
fn residual(bogie: &Bogie, x: &[f64; STATES]) -> Result<DVector<f64>, String> {
    let mut dx = [0.0; STATES];
    bogie
        .derivatives(0.0, x, &mut dx)
        .map_err(|e| e.to_string())?;
    let rows: Vec<f64> = (0..12)
        .map(|k| dx[2 * k + 1])
        .chain([dx[24], dx[25]])
        .collect();
    Ok(DVector::from_vec(rows))
}

/// The centred steady state of `bogie` at its (constant) speed: positions and spin
/// perturbations at which every acceleration vanishes, velocities zero. Newton's method
/// from the static equilibrium, with a finite-difference Jacobian.
pub fn steady_state(bogie: &Bogie) -> Result<[f64; STATES], String> {
    let mut x = initial_state(bogie, &[]).map_err(|e| e.to_string())?;
    let u = unknowns();
    for _ in 0..50 {
        let r = residual(bogie, &x)?;
        if r.amax() < 1e-9 {
            return Ok(x);
        }
        let mut j = DMatrix::zeros(14, 14);
        for (col, &i) in u.iter().enumerate() {
            let h = if i >= 24 { 1e-6 } else { 1e-9 };
            let mut plus = x;
            let mut minus = x;
            plus[i] += h;
            minus[i] -= h;
            let column = (residual(bogie, &plus)? - residual(bogie, &minus)?) / (2.0 * h);
            j.set_column(col, &column);
        }
        let step = j
            .lu()
            .solve(&(-r))
            .ok_or("steady state: singular Jacobian")?;
        for (k, &i) in u.iter().enumerate() {
            x[i] += step[k];
        }
    }
    Err(format!(
        "steady state: Newton did not converge at V = {} m/s",
        bogie.speed().initial
    ))
}

/// Finite-difference steps per state: lateral positions stay well inside one cell
/// (1e-5 m) of the contact table so the central difference sees its two adjacent cells.
fn fd_step(i: usize, scale: f64) -> f64 {
    let base = if i >= 24 || i % 2 == 1 { 1e-6 } else { 1e-8 };
    base * scale
}

/// The Jacobian ∂f/∂x of the right-hand side at `x` by central differences (steps
/// scaled by `scale`, 1 by default).
pub fn jacobian(bogie: &Bogie, x: &[f64; STATES], scale: f64) -> Result<DMatrix<f64>, String> {
    let mut j = DMatrix::zeros(STATES, STATES);
    let mut f_plus = [0.0; STATES];
    let mut f_minus = [0.0; STATES];
    for i in 0..STATES {
        let h = fd_step(i, scale);
        let mut plus = *x;
        let mut minus = *x;
        plus[i] += h;
        minus[i] -= h;
        bogie
            .derivatives(0.0, &plus, &mut f_plus)
            .map_err(|e| e.to_string())?;
        bogie
            .derivatives(0.0, &minus, &mut f_minus)
            .map_err(|e| e.to_string())?;
        for r in 0..STATES {
            j[(r, i)] = (f_plus[r] - f_minus[r]) / (2.0 * h);
        }
    }
    Ok(j)
}

/// Eigenvalues (re, im) of a real square matrix.
pub fn eigenvalues(m: &DMatrix<f64>) -> Vec<(f64, f64)> {
    m.clone()
        .complex_eigenvalues()
        .iter()
        .map(|c| (c.re, c.im))
        .collect()
}

/// The least-damped oscillatory mode at one speed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mode {
    pub speed: f64,
    /// Real part [1/s] (> 0: the centred running is unstable).
    pub real: f64,
    /// Frequency [Hz].
    pub frequency: f64,
}

/// Oscillatory means at least this frequency [Hz] (excludes real pairs split by rounding).
const MIN_FREQUENCY: f64 = 0.05;

/// The least-damped oscillatory mode of `bogie` (a copy is set to `speed`).
pub fn least_damped_mode(bogie: &Bogie, speed: f64) -> Result<Mode, String> {
    let mut b = bogie.clone();
    b.set_speed(SpeedProfile::constant(speed))
        .map_err(|e| e.to_string())?;
    let x = steady_state(&b)?;
    let j = jacobian(&b, &x, 1.0)?;
    eigenvalues(&j)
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
pub fn hopf_speed(
    bogie: &Bogie,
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
    let modes: Result<Vec<Mode>, String> = std::thread::scope(|scope| {
        let handles: Vec<_> = speeds
            .chunks(chunk)
            .map(|part| {
                scope.spawn(move || {
                    part.iter()
                        .map(|&v| least_damped_mode(bogie, v))
                        .collect::<Result<Vec<_>, _>>()
                })
            })
            .collect();
        let mut all = Vec::new();
        for h in handles {
            all.extend(h.join().map_err(|_| "a scan thread failed".to_string())??);
        }
        Ok(all)
    });
    let modes = modes?;
    let bracket = modes
        .windows(2)
        .find(|w| w[0].real < 0.0 && w[1].real >= 0.0)
        .ok_or_else(|| {
            format!("the centred running does not lose stability between {low} and {high} m/s")
        })?;
    let (mut lo, mut hi) = (bracket[0], bracket[1]);
    while hi.speed - lo.speed > tolerance {
        let mid = least_damped_mode(bogie, 0.5 * (lo.speed + hi.speed))?;
        if mid.real < 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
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

#[cfg(test)]
mod tests {
    use super::*;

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
            ((i * 4 + j) as f64 * 0.7).sin() + if i == j { 2.0 } else { 0.0 }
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
