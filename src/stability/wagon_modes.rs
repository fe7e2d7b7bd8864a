//! The wagon's linear analysis (`docs/vehicle.md`, "Linear analysis"): its Hopf speed
//! v_H, with the bogies' own machinery ([`crate::stability::linear`]), and the car
//! body's modes (lower and upper sway, bounce, pitch, yaw): frequency and damping, with
//! the eigenvectors that tell them apart.

use nalgebra::{Complex, DMatrix, DVector};

use crate::bogie::speed::SpeedProfile;
use crate::bogie::state::{Body, Coordinate, STATES};
use crate::simulation::wagon_curving::{bogie_alone, wagon_curving_state};
use crate::stability::analysis::StabilitySettings;
use crate::stability::linear::{
    bogie_fd_step, hopf_speed, jacobian_of, state_size, steady_state_of, try_eigenvalues,
    Linearisable, Mode,
};
use crate::support::figure::{Figure, Rounded};

use crate::vehicle::car_body::{BogiePosition, CAR_BODY_STATES};
use crate::vehicle::wagon::{bogie_offset, Wagon, CAR_BODY_OFFSET, WAGON_STATES};

impl Linearisable for Wagon {
    fn states(&self) -> usize {
        WAGON_STATES
    }

    fn steady_unknowns(&self) -> Vec<(usize, usize, f64)> {
        let mut u = Vec::new();
        for position in BogiePosition::BOTH {
            let offset = bogie_offset(position);
            let bogie = self.bogie(position);
            u.extend(
                bogie
                    .steady_unknowns()
                    .into_iter()
                    .map(|(i, row, h)| (offset + i, offset + row, h)),
            );
        }
        u.extend((0..CAR_BODY_STATES / 2).map(|k| {
            let i = CAR_BODY_OFFSET + 2 * k;
            (i, i + 1, 1e-9)
        }));
        u
    }

    fn static_state(&self) -> Result<Vec<f64>, String> {
        if self.track().is_some() {
            // On a curve the steady state is the wagon's curving state (docs/track.md).
            let curving = wagon_curving_state(self, 0.0)
                .map_err(|e| format!("at V = {} m/s: {e}", Figure(self.speed())))?;
            return Ok(curving.to_vec());
        }
        let mut x = vec![0.0; WAGON_STATES];
        for position in BogiePosition::BOTH {
            let offset = bogie_offset(position);
            let own = self.bogie(position).static_state()?;
            x[offset..offset + STATES].copy_from_slice(&own);
        }
        Ok(x)
    }

    fn rhs(&self, x: &[f64], dx: &mut [f64]) -> Result<(), String> {
        let x: &[f64; WAGON_STATES] = x
            .try_into()
            .map_err(|_| state_size(x.len(), WAGON_STATES))?;
        let dx: &mut [f64; WAGON_STATES] =
            dx.try_into().map_err(|_| "dx: wrong size".to_string())?;
        self.derivatives(0.0, x, dx).map_err(|e| e.to_string())
    }

    fn jacobian_step(&self, i: usize) -> f64 {
        if i >= CAR_BODY_OFFSET {
            // The car body's positions as the frames', its velocities as theirs.
            if (i - CAR_BODY_OFFSET) % 2 == 0 {
                1e-8
            } else {
                1e-6
            }
        } else {
            bogie_fd_step(i % STATES)
        }
    }

    fn at_speed(&self, speed: f64) -> Result<Self, String> {
        let mut w = self.clone();
        for position in BogiePosition::BOTH {
            w.bogie_mut(position)
                .set_speed(SpeedProfile::constant(speed))
                .map_err(|e| e.to_string())?;
        }
        Ok(w)
    }

    fn speed(&self) -> f64 {
        self.bogie(BogiePosition::Leading).speed().initial
    }
}

/// The kind of a car-body mode.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum CarBodyModeKind {
    /// Lateral and roll, about a roll centre below the centre of mass.
    LowerSway,
    /// Lateral and roll, about a roll centre above the centre of mass.
    UpperSway,
    Bounce,
    Pitch,
    Yaw,
}

impl CarBodyModeKind {
    pub const ALL: [CarBodyModeKind; 5] = [
        CarBodyModeKind::LowerSway,
        CarBodyModeKind::UpperSway,
        CarBodyModeKind::Bounce,
        CarBodyModeKind::Pitch,
        CarBodyModeKind::Yaw,
    ];

    pub fn name(self) -> &'static str {
        match self {
            CarBodyModeKind::LowerSway => "lower sway",
            CarBodyModeKind::UpperSway => "upper sway",
            CarBodyModeKind::Bounce => "bounce",
            CarBodyModeKind::Pitch => "pitch",
            CarBodyModeKind::Yaw => "yaw",
        }
    }
}

/// One oscillatory mode of the wagon in which the car body moves most.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CarBodyMode {
    pub kind: CarBodyModeKind,
    /// Eigenvalue λ = re + i im [1/s], im > 0.
    pub eigenvalue: (f64, f64),
    /// Damped frequency im / 2π \[Hz\].
    pub frequency: f64,
    /// Damping ratio ζ = −re / |λ|.
    pub damping_ratio: f64,
    /// The car body's share of the mode's kinetic energy (0..1).
    pub car_body_share: f64,
    /// Height of the roll centre above the car body's centre of mass \[m\], Re(y_c / φ_c):
    /// the height at which the mode moves the car body in roll alone. For the sway
    /// modes; NaN for the others.
    pub roll_centre_height: f64,
}

/// Per state, the mass or inertia its velocity carries kinetic energy with (0 for the
/// positions).
fn kinetic_weights(wagon: &Wagon) -> [f64; WAGON_STATES] {
    let mut w = [0.0; WAGON_STATES];
    for position in BogiePosition::BOTH {
        let p = wagon.bogie(position).params();
        let offset = bogie_offset(position);
        for body in Body::ALL {
            let (mass, i_x, i_z) = match body {
                Body::Frame => (p.m_f, p.i_fx, p.i_fz),
                _ => (p.m_w, p.i_wx, p.i_wz),
            };
            for (c, inertia) in Coordinate::ALL.into_iter().zip([mass, mass, i_z, i_x]) {
                w[offset + crate::bogie::state::velocity_index(body, c)] = inertia;
            }
            if let Some(spin) = body.spin_index() {
                w[offset + spin] = p.i_wy;
            }
        }
    }
    let c = wagon.car_body();
    for (k, inertia) in [c.mass, c.mass, c.i_z, c.i_x, c.i_y]
        .into_iter()
        .enumerate()
    {
        w[CAR_BODY_OFFSET + 2 * k + 1] = inertia;
    }
    w
}

/// |z| by libm's hypot: the complex type's own `norm` takes the platform's.
fn modulus(z: Complex<f64>) -> f64 {
    libm::hypot(z.re, z.im)
}

/// The eigenvector of `j` for the eigenvalue `lambda`, by three steps of inverse
/// iteration with a shift just off λ (so that the shifted matrix is invertible).
fn eigenvector(j: &DMatrix<f64>, lambda: Complex<f64>) -> Result<DVector<Complex<f64>>, String> {
    let n = j.nrows();
    let shift = lambda + Complex::new(1.0, 1.0) * (1e-9 * modulus(lambda).max(1.0));
    let a = DMatrix::from_fn(n, n, |r, c| {
        Complex::new(j[(r, c)], 0.0)
            - if r == c {
                shift
            } else {
                Complex::new(0.0, 0.0)
            }
    });
    let lu = a.lu();
    let mut v = DVector::from_fn(n, |k, _| Complex::new(1.0 + 0.01 * k as f64, 0.0));
    for _ in 0..3 {
        v = lu
            .solve(&v)
            .ok_or_else(|| format!("eigenvector for λ = {lambda}: singular shifted matrix"))?;
        let norm = v.iter().map(|z| z.norm_sqr()).sum::<f64>().sqrt();
        v /= Complex::new(norm, 0.0);
    }
    Ok(v)
}

/// Modes in which the car body holds at least this share of the kinetic energy.
pub const CAR_BODY_SHARE: f64 = 0.5;

/// The car body's modes of the wagon linearised at `x`: every oscillatory mode
/// (frequency above 0.05 Hz) in which the car body holds at least [`CAR_BODY_SHARE`] of
/// the kinetic energy, named by the car-body coordinate that holds most of it (lateral
/// and roll together: sway, lower or upper by its roll centre), in order of frequency.
pub fn car_body_modes_at(wagon: &Wagon, x: &[f64]) -> Result<Vec<CarBodyMode>, String> {
    let j = jacobian_of(wagon, x, 1.0)?;
    let weights = kinetic_weights(wagon);
    let mut modes = Vec::new();
    for (re, im) in try_eigenvalues(&j)? {
        if im <= 2.0 * std::f64::consts::PI * 0.05 {
            continue;
        }
        let lambda = Complex::new(re, im);
        let v = eigenvector(&j, lambda)?;
        let energy = |k: usize| weights[k] * v[k].norm_sqr();
        let total: f64 = (0..WAGON_STATES).map(energy).sum();
        let body = |k: usize| energy(CAR_BODY_OFFSET + 2 * k + 1);
        // Car-body coordinates in state order: y, z, ψ, φ, θ.
        let shares = [body(0), body(1), body(2), body(3), body(4)];
        let share = shares.iter().sum::<f64>() / total;
        if !(share >= CAR_BODY_SHARE) {
            continue;
        }
        let largest = (0..5)
            .max_by(|a, b| shares[*a].total_cmp(&shares[*b]))
            .unwrap_or(0);
        let lateral = v[CAR_BODY_OFFSET];
        let roll = v[CAR_BODY_OFFSET + 6];
        let sway = largest == 0 || largest == 3;
        let roll_centre_height = if sway { (lateral / roll).re } else { f64::NAN };
        let kind = match largest {
            1 => CarBodyModeKind::Bounce,
            2 => CarBodyModeKind::Yaw,
            4 => CarBodyModeKind::Pitch,
            _ if roll_centre_height < 0.0 => CarBodyModeKind::LowerSway,
            _ => CarBodyModeKind::UpperSway,
        };
        modes.push(CarBodyMode {
            kind,
            eigenvalue: (re, im),
            frequency: im / (2.0 * std::f64::consts::PI),
            damping_ratio: -re / modulus(lambda),
            car_body_share: share,
            roll_centre_height,
        });
    }
    modes.sort_by(|a, b| a.frequency.total_cmp(&b.frequency));
    Ok(modes)
}

/// The car body's modes at the centred steady state at `speed`.
pub fn car_body_modes(wagon: &Wagon, speed: f64) -> Result<Vec<CarBodyMode>, String> {
    let w = wagon.at_speed(speed)?;
    let x = steady_state_of(&w)?;
    car_body_modes_at(&w, &x)
}

/// The wagon's linear analysis at one speed: its v_H beside the single bogie's, and the
/// car body's modes.
#[derive(Debug, Clone, PartialEq)]
pub struct WagonLinearReport {
    /// The wagon's Hopf speed and hunting frequency.
    pub wagon_hopf: Mode,
    /// The single bogie's (same parameters and table, car body fixed in space).
    pub bogie_hopf: Mode,
    /// The speed of the mode analysis [m/s].
    pub speed: f64,
    pub modes: Vec<CarBodyMode>,
}

/// v_H of the wagon and of its leading bogie alone (under the spec's fixed car body,
/// carrying its share of the car body's load on a curve), over the scan of `s`.
pub fn hopf_speeds(
    wagon: &Wagon,
    s: &StabilitySettings,
) -> (Result<Mode, String>, Result<Mode, String>) {
    fn hopf<M: Linearisable>(model: &M, s: &StabilitySettings) -> Result<Mode, String> {
        hopf_speed(
            model,
            s.scan_low,
            s.scan_high,
            s.scan_steps,
            s.hopf_tolerance,
            s.threads,
        )
        .map(|(mode, _)| mode)
    }
    let wagon_hopf = hopf(wagon, s).map_err(|e| format!("wagon: {e}"));
    let bogie_hopf = bogie_alone(wagon, BogiePosition::Leading)
        .and_then(|bogie| hopf(&bogie, s))
        .map_err(|e| format!("single bogie: {e}"));
    (wagon_hopf, bogie_hopf)
}

/// v_H of the wagon and of its bogie alone ([`hopf_speeds`]), and the car body's modes
/// at `speed`.
pub fn linear_report(
    wagon: &Wagon,
    speed: f64,
    s: &StabilitySettings,
) -> Result<WagonLinearReport, String> {
    let (wagon_hopf, bogie_hopf) = hopf_speeds(wagon, s);
    let (wagon_hopf, bogie_hopf) = (wagon_hopf?, bogie_hopf?);
    let modes = car_body_modes(wagon, speed)?;
    Ok(WagonLinearReport {
        wagon_hopf,
        bogie_hopf,
        speed,
        modes,
    })
}

impl WagonLinearReport {
    pub fn to_json(&self) -> serde_json::Value {
        let finite = |v: f64| {
            if v.is_finite() {
                serde_json::json!(v)
            } else {
                serde_json::Value::Null
            }
        };
        serde_json::json!({
            "v_H": self.wagon_hopf.speed,
            "hunting_frequency_hz": self.wagon_hopf.frequency,
            "bogie_v_H": self.bogie_hopf.speed,
            "bogie_hunting_frequency_hz": self.bogie_hopf.frequency,
            "modes_at_speed": self.speed,
            "car_body_modes": self.modes.iter().map(|m| serde_json::json!({
                "mode": m.kind.name(),
                "frequency_hz": m.frequency,
                "damping_ratio": m.damping_ratio,
                "eigenvalue": [m.eigenvalue.0, m.eigenvalue.1],
                "car_body_share": m.car_body_share,
                "roll_centre_height_m": finite(m.roll_centre_height),
            })).collect::<Vec<_>>(),
        })
    }
}

impl std::fmt::Display for WagonLinearReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(
            f,
            "v_H = {:.2} m/s, hunting at {:.2} Hz (the single bogie: {:.2} m/s, {:.2} Hz)",
            self.wagon_hopf.speed,
            self.wagon_hopf.frequency,
            self.bogie_hopf.speed,
            self.bogie_hopf.frequency
        )?;
        writeln!(f, "car-body modes at {} m/s:", Figure(self.speed))?;
        writeln!(
            f,
            "  {:<11} {:>9} {:>9} {:>10} {:>12}",
            "mode", "f [Hz]", "zeta", "car body", "roll centre"
        )?;
        for m in &self.modes {
            let centre = if m.roll_centre_height.is_finite() {
                format!("{:+} m", Rounded(m.roll_centre_height, 2))
            } else {
                String::new()
            };
            writeln!(
                f,
                "  {:<11} {:>9.3} {:>9.3} {:>9.0}% {:>12}",
                m.kind.name(),
                m.frequency,
                m.damping_ratio,
                100.0 * m.car_body_share,
                centre
            )?;
        }
        Ok(())
    }
}
