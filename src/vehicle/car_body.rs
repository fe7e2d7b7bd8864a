//! The rigid car body of the wagon (`docs/vehicle.md`, eq. (V13)-(V22)): lateral,
//! vertical, yaw, roll and pitch about its centre of mass, carried by two bogies at ±l.
//! The bogies' secondary suspensions act on it at their reference points P, h_c below
//! its centre of mass.

use crate::bogie::car_body_port::{CarBodyLoads, CarBodyMotion};
use crate::support::figure::Figure;

/// Number of first-order states of the car body.
pub const CAR_BODY_STATES: usize = 10;

/// The car body's states, in order: y, ẏ, z, ż, ψ, ψ̇, φ, φ̇, θ, θ̇ of its centre of mass.
pub const CAR_BODY_STATE_NAMES: [&str; CAR_BODY_STATES] = [
    "y",
    "y_dot",
    "z",
    "z_dot",
    "psi",
    "psi_dot",
    "phi",
    "phi_dot",
    "theta",
    "theta_dot",
];

/// Where a bogie sits under the car body.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum BogiePosition {
    /// At x = +l, ahead of the centre in the direction of travel.
    Leading,
    /// At x = −l.
    Trailing,
}

impl BogiePosition {
    pub const BOTH: [BogiePosition; 2] = [BogiePosition::Leading, BogiePosition::Trailing];

    pub const fn name(self) -> &'static str {
        match self {
            BogiePosition::Leading => "leading",
            BogiePosition::Trailing => "trailing",
        }
    }

    pub fn from_name(name: &str) -> Option<Self> {
        Self::BOTH.into_iter().find(|b| b.name() == name)
    }

    /// +1 leading, −1 trailing: x_i = sign · l.
    pub const fn sign(self) -> f64 {
        match self {
            BogiePosition::Leading => 1.0,
            BogiePosition::Trailing => -1.0,
        }
    }

    pub const fn index(self) -> usize {
        match self {
            BogiePosition::Leading => 0,
            BogiePosition::Trailing => 1,
        }
    }
}

impl std::fmt::Display for BogiePosition {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// A car-body parameter that is not acceptable.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("car-body parameter {name} = {}: {reason}", Figure(*value))]
pub struct CarBodyParameterError {
    pub name: String,
    pub value: f64,
    pub reason: &'static str,
}

/// The car body's mass properties and geometry. Defaults: DYTSI's full Cooperrider wagon
/// (`CooperriderOrthogonalModel`), as issue 9 gives them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CarBodyParameters {
    /// Mass m_c \[kg\].
    pub mass: f64,
    /// Roll inertia I_cx [kg·m²].
    pub i_x: f64,
    /// Pitch inertia I_cy [kg·m²].
    pub i_y: f64,
    /// Yaw inertia I_cz [kg·m²].
    pub i_z: f64,
    /// Half the bogie distance l \[m\]: the bogies' reference points are at x = ±l.
    pub l: f64,
    /// Height h_c of the centre of mass above the bogies' reference points P \[m\] (1.5584 m
    /// above the frames' centres of mass less h2 = 0.6584 m).
    pub h_c: f64,
}

impl Default for CarBodyParameters {
    fn default() -> Self {
        Self {
            mass: 44_388.0,
            i_x: 2.80e5,
            i_y: 5.0e5,
            i_z: 5.0e5,
            l: 7.5,
            h_c: 0.9,
        }
    }
}

impl CarBodyParameters {
    /// The names a user assigns them by (CLI `--car-body-set`, the FMU's parameters).
    pub const NAMES: [&'static str; 6] = ["m_c", "I_cx", "I_cy", "I_cz", "l", "h_c"];

    fn slot(&mut self, name: &str) -> Option<&mut f64> {
        Some(match name {
            "m_c" => &mut self.mass,
            "I_cx" => &mut self.i_x,
            "I_cy" => &mut self.i_y,
            "I_cz" => &mut self.i_z,
            "l" => &mut self.l,
            "h_c" => &mut self.h_c,
            _ => return None,
        })
    }

    /// The same car body with its mass and inertias `factor` times larger (the check
    /// that a heavy car body leaves each bogie standalone).
    pub fn with_inertia_scaled(&self, factor: f64) -> Self {
        Self {
            mass: self.mass * factor,
            i_x: self.i_x * factor,
            i_y: self.i_y * factor,
            i_z: self.i_z * factor,
            ..*self
        }
    }

    pub fn values(&self) -> [f64; 6] {
        [self.mass, self.i_x, self.i_y, self.i_z, self.l, self.h_c]
    }

    /// Sets one parameter by name, checked.
    pub fn assign(&mut self, name: &str, value: f64) -> Result<(), CarBodyParameterError> {
        let mut trial = *self;
        let Some(slot) = trial.slot(name) else {
            return Err(CarBodyParameterError {
                name: name.to_string(),
                value,
                reason: "no such car-body parameter (m_c, I_cx, I_cy, I_cz, l, h_c)",
            });
        };
        *slot = value;
        trial.validate()?;
        *self = trial;
        Ok(())
    }

    /// Mass, inertias and l finite and > 0; h_c finite (either sign).
    pub fn validate(&self) -> Result<(), CarBodyParameterError> {
        for (name, value) in Self::NAMES.iter().zip(self.values()) {
            let error = |reason| CarBodyParameterError {
                name: name.to_string(),
                value,
                reason,
            };
            if *name == "h_c" {
                if !value.is_finite() {
                    return Err(error("must be finite"));
                }
            } else if !(value > 0.0 && value.is_finite()) {
                return Err(error("must be finite and > 0"));
            }
        }
        Ok(())
    }
}

/// Why the car body cannot take the state `x` its loads drove it to (a component no
/// longer finite), naming the loads of both bogies; `None` when every component is
/// finite. `loads` indexed by [`BogiePosition::index`].
pub fn overflow(x: &[f64; CAR_BODY_STATES], loads: &[CarBodyLoads; 2]) -> Option<String> {
    let k = x.iter().position(|v| !v.is_finite())?;
    let of_each = BogiePosition::BOTH.map(|position| {
        let load = loads[position.index()].values();
        let parts: Vec<String> = (0..4)
            .map(|i| {
                format!(
                    "{} = {} {}",
                    CarBodyLoads::NAMES[i],
                    Figure(load[i]),
                    CarBodyLoads::UNITS[i]
                )
            })
            .collect();
        format!("the {position} bogie's {}", parts.join(", "))
    });
    Some(format!(
        "the car body's {} would become {} under the loads of {} and of {}",
        CAR_BODY_STATE_NAMES[k], x[k], of_each[0], of_each[1]
    ))
}

/// Why the car body's motion at a bogie's reference point is out of range although its
/// state `x` is finite: the lever arms l and h_c of eq. (V13)-(V16) take a state near
/// f64's limit past it. Names the component, the point and the state; `None` when the
/// motion at both points is finite.
pub fn motion_overflow(p: &CarBodyParameters, x: &[f64; CAR_BODY_STATES]) -> Option<String> {
    BogiePosition::BOTH.into_iter().find_map(|position| {
        let motion = motion_at(p, x, position).0;
        let k = motion.iter().position(|v| !v.is_finite())?;
        let state: Vec<String> = CAR_BODY_STATE_NAMES
            .iter()
            .zip(x)
            .map(|(name, value)| format!("{name} = {}", Figure(*value)))
            .collect();
        Some(format!(
            "the car body's motion at the {position} bogie's reference point would be {} = {} \
             {}, from its centre of mass's {} (l = {} m, h_c = {} m)",
            CarBodyMotion::NAMES[k],
            motion[k],
            CarBodyMotion::UNITS[k],
            state.join(", "),
            Figure(p.l),
            Figure(p.h_c)
        ))
    })
}

/// The car body's motion at the reference point P of the bogie at `position`
/// (docs/vehicle.md, eq. (V13)-(V16)): P is at x_i = ±l, h_c below the centre of mass.
#[inline]
pub fn motion_at(
    p: &CarBodyParameters,
    x: &[f64; CAR_BODY_STATES],
    position: BogiePosition,
) -> CarBodyMotion {
    let x_i = position.sign() * p.l;
    let [y, y_dot, z, z_dot, psi, psi_dot, phi, phi_dot, theta, theta_dot] = *x;
    CarBodyMotion([
        y + x_i * psi + p.h_c * phi,
        y_dot + x_i * psi_dot + p.h_c * phi_dot,
        z - x_i * theta,
        z_dot - x_i * theta_dot,
        psi,
        psi_dot,
        phi,
        phi_dot,
    ])
}

/// The car body's accelerations (ÿ, z̈, ψ̈, φ̈, θ̈ of its centre of mass) under the two
/// bogies' loads at their reference points (docs/vehicle.md, eq. (V17)-(V21)), `loads`
/// indexed by [`BogiePosition::index`]. Linear in the loads.
#[inline]
pub fn accelerations(p: &CarBodyParameters, loads: &[CarBodyLoads; 2]) -> [f64; 5] {
    let (mut f_y, mut f_z, mut m_z, mut m_x, mut m_y) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for position in BogiePosition::BOTH {
        let x_i = position.sign() * p.l;
        let load = &loads[position.index()];
        f_y += load.lateral;
        f_z += load.vertical;
        m_z += load.yaw + x_i * load.lateral;
        m_x += load.roll + p.h_c * load.lateral;
        m_y -= x_i * load.vertical;
    }
    [
        f_y / p.mass,
        f_z / p.mass,
        m_z / p.i_z,
        m_x / p.i_x,
        m_y / p.i_y,
    ]
}

/// dx/dt of the car body under the two bogies' loads at their reference points
/// (docs/vehicle.md, eq. (V17)-(V22)), `loads` indexed by [`BogiePosition::index`].
#[inline]
pub fn derivatives(
    p: &CarBodyParameters,
    x: &[f64; CAR_BODY_STATES],
    loads: &[CarBodyLoads; 2],
    dx: &mut [f64; CAR_BODY_STATES],
) {
    let a = accelerations(p, loads);
    for k in 0..5 {
        dx[2 * k] = x[2 * k + 1];
        dx[2 * k + 1] = a[k];
    }
}

/// Advances the car body by `h` under loads that vary linearly over the step,
/// `loads + rates·τ` for τ in [0, h] (docs/vehicle.md, eq. (V27)). Given the loads the
/// car body's equations are five double integrators, so this is their exact solution:
/// q(h) = q + q̇ h + a h²/2 + ȧ h³/6, q̇(h) = q̇ + a h + ȧ h²/2.
pub fn advance(
    p: &CarBodyParameters,
    x: &mut [f64; CAR_BODY_STATES],
    loads: &[CarBodyLoads; 2],
    rates: &[CarBodyLoads; 2],
    h: f64,
) {
    advance_under(x, &accelerations(p, loads), &accelerations(p, rates), h);
}

/// Advances the car body by `h` under the accelerations `a + a_dot·τ` of its centre of
/// mass (ÿ, z̈, ψ̈, φ̈, θ̈), τ in [0, h]: [`advance`]'s closed form.
pub fn advance_under(x: &mut [f64; CAR_BODY_STATES], a: &[f64; 5], a_dot: &[f64; 5], h: f64) {
    for k in 0..5 {
        let (q, q_dot) = (x[2 * k], x[2 * k + 1]);
        x[2 * k] = q + h * (q_dot + h * (a[k] / 2.0 + h * a_dot[k] / 6.0));
        x[2 * k + 1] = q_dot + h * (a[k] + h * a_dot[k] / 2.0);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn load(lateral: f64, vertical: f64, yaw: f64, roll: f64) -> CarBodyLoads {
        CarBodyLoads {
            lateral,
            vertical,
            yaw,
            roll,
        }
    }

    /// The generalised forces of eq. (V17)-(V22) are the ones the kinematics of
    /// (V13)-(V16) make: for any loads and any velocity of the car body, the power the
    /// loads deliver at the two points P equals Σ generalised force × generalised
    /// velocity of the centre of mass (the principle of virtual power).
    #[test]
    fn loads_and_point_motion_are_power_conjugate() {
        let p = CarBodyParameters {
            h_c: 0.7,
            ..CarBodyParameters::default()
        };
        let x = [0.0, 0.3, 0.0, -0.2, 0.0, 0.05, 0.0, -0.07, 0.0, 0.02];
        let loads = [load(1e4, -3e4, 2e3, -5e3), load(-7e3, 4e4, -1e3, 6e3)];
        let mut power_at_points = 0.0;
        for position in BogiePosition::BOTH {
            let m = motion_at(&p, &x, position);
            let l = &loads[position.index()];
            power_at_points += l.lateral * m.y_dot()
                + l.vertical * m.z_dot()
                + l.yaw * m.psi_dot()
                + l.roll * m.phi_dot();
        }
        let mut dx = [0.0; CAR_BODY_STATES];
        derivatives(&p, &x, &loads, &mut dx);
        let inertia = [p.mass, p.mass, p.i_z, p.i_x, p.i_y];
        let power_at_centre: f64 = (0..5)
            .map(|k| dx[2 * k + 1] * inertia[k] * x[2 * k + 1])
            .sum();
        assert!(
            (power_at_points - power_at_centre).abs() < 1e-12 * power_at_points.abs().max(1.0),
            "{power_at_points} vs {power_at_centre}"
        );
        // Not trivially equal: every generalised force is non-zero.
        assert!(dx.iter().skip(1).step_by(2).all(|a| *a != 0.0), "{dx:?}");
    }

    #[test]
    fn points_follow_the_rigid_body() {
        let p = CarBodyParameters::default();
        // Yaw 1 mrad: the leading point moves +7.5 mm, the trailing −7.5 mm laterally.
        let mut x = [0.0; CAR_BODY_STATES];
        x[4] = 1e-3;
        assert!((motion_at(&p, &x, BogiePosition::Leading).y() - 7.5e-3).abs() < 1e-15);
        assert!((motion_at(&p, &x, BogiePosition::Trailing).y() + 7.5e-3).abs() < 1e-15);
        // Roll 1 mrad: both points, 0.9 m below the centre, move +0.9 mm.
        let mut x = [0.0; CAR_BODY_STATES];
        x[6] = 1e-3;
        for position in BogiePosition::BOTH {
            let m = motion_at(&p, &x, position);
            assert!((m.y() - 0.9e-3).abs() < 1e-15);
            assert_eq!(m.phi(), 1e-3);
        }
        // Pitch 1 mrad (nose down for z up): the leading point drops 7.5 mm.
        let mut x = [0.0; CAR_BODY_STATES];
        x[8] = 1e-3;
        assert!((motion_at(&p, &x, BogiePosition::Leading).z() + 7.5e-3).abs() < 1e-15);
        assert!((motion_at(&p, &x, BogiePosition::Trailing).z() - 7.5e-3).abs() < 1e-15);
    }

    #[test]
    fn equal_vertical_loads_lift_without_pitch() {
        let p = CarBodyParameters::default();
        let x = [0.0; CAR_BODY_STATES];
        let loads = [load(0.0, 1e4, 0.0, 0.0), load(0.0, 1e4, 0.0, 0.0)];
        let mut dx = [0.0; CAR_BODY_STATES];
        derivatives(&p, &x, &loads, &mut dx);
        assert_eq!(dx[3], 2e4 / 44_388.0);
        assert_eq!(dx[9], 0.0);
        // Opposite lateral loads: pure yaw 2 l F / I_z, no lateral, no roll.
        let loads = [load(1e3, 0.0, 0.0, 0.0), load(-1e3, 0.0, 0.0, 0.0)];
        derivatives(&p, &x, &loads, &mut dx);
        assert_eq!(dx[1], 0.0);
        assert_eq!(dx[7], 0.0);
        assert!((dx[5] - 2.0 * 7.5 * 1e3 / 5.0e5).abs() < 1e-15);
    }

    #[test]
    fn bad_parameters_are_refused_and_named() {
        let mut p = CarBodyParameters::default();
        for (name, value) in [
            ("m_c", 0.0),
            ("I_cx", f64::NAN),
            ("l", -1.0),
            ("h_c", f64::INFINITY),
        ] {
            let e = p.assign(name, value).unwrap_err();
            assert_eq!(e.name, name);
            assert!(e.to_string().contains(name), "{e}");
        }
        assert!(p
            .assign("mass", 1.0)
            .unwrap_err()
            .to_string()
            .contains("no such"));
        assert_eq!(
            p,
            CarBodyParameters::default(),
            "refused values change nothing"
        );
        p.assign("h_c", -0.2).unwrap();
        assert_eq!(p.h_c, -0.2);
    }

    /// The closed form is the solution of (V17)-(V22): DOPRI5 at rtol 1e-12 on the same
    /// equations, loads linear in time, ends at the same state.
    #[test]
    fn the_closed_form_advance_solves_the_equations() {
        use crate::integrator::{Integrator, IntegratorOptions, Method, OdeSystem, Solver};
        struct Driven {
            p: CarBodyParameters,
            loads: [CarBodyLoads; 2],
            rates: [CarBodyLoads; 2],
        }
        impl OdeSystem<CAR_BODY_STATES> for Driven {
            type Error = String;
            fn rhs(
                &self,
                t: f64,
                x: &[f64; CAR_BODY_STATES],
                dx: &mut [f64; CAR_BODY_STATES],
            ) -> Result<(), String> {
                let at = |l: &CarBodyLoads, r: &CarBodyLoads| {
                    load(
                        l.lateral + r.lateral * t,
                        l.vertical + r.vertical * t,
                        l.yaw + r.yaw * t,
                        l.roll + r.roll * t,
                    )
                };
                let loads = [
                    at(&self.loads[0], &self.rates[0]),
                    at(&self.loads[1], &self.rates[1]),
                ];
                derivatives(&self.p, x, &loads, dx);
                Ok(())
            }
        }
        let driven = Driven {
            p: CarBodyParameters::default(),
            loads: [load(1e4, -3e4, 2e3, -5e3), load(-7e3, 4e4, -1e3, 6e3)],
            rates: [load(-2e4, 1e4, 3e3, 2e3), load(5e3, -6e4, 4e3, -1e3)],
        };
        let x0 = [
            1e-3, 0.01, -2e-3, 0.02, 1e-4, -1e-3, 2e-4, 3e-3, -1e-4, 2e-3,
        ];
        let h = 0.37;
        let mut exact = x0;
        advance(&driven.p, &mut exact, &driven.loads, &driven.rates, h);
        let options = IntegratorOptions {
            rtol: 1e-12,
            atol: 1e-14,
            ..IntegratorOptions::default()
        };
        let mut solver = Solver::new(Method::Dopri5, options);
        solver.start(&driven, 0.0, &x0).unwrap();
        while solver.time() < h {
            solver.step(&driven, h).unwrap();
        }
        for (k, (a, b)) in exact.iter().zip(solver.state()).enumerate() {
            assert!(
                (a - b).abs() <= 1e-11 * (1.0 + a.abs()),
                "{}: closed form {a}, DOPRI5 {b}",
                CAR_BODY_STATE_NAMES[k]
            );
        }
        // The motion is not trivial: every state moved.
        assert!(exact.iter().zip(&x0).all(|(a, b)| (a - b).abs() > 1e-6));
    }
}
