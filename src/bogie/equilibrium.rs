//! Static equilibrium of the centred bogie (spec `bogie-model.md`, "Initial state"): the
//! wheelset height z0 at which the two normal forces minus the primary vertical springs
//! carry the static load F_wfc, derived from the contact table in use.

use crate::bogie::contact::{ContactAngles, WheelsetMotion};
use crate::bogie::model::ModelError;
use crate::bogie::normal_force::normal_force;
use crate::bogie::state::{position_index, velocity_index, Body, Coordinate, STATES};
use crate::support::figure::Figure;
use crate::table::Side;
use crate::Bogie;
use nalgebra::{DMatrix, DVector};

/// Why no equilibrium height was found.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EquilibriumError {
    #[error("static equilibrium: {0}")]
    Table(#[from] ModelError),
    #[error("static equilibrium: no wheelset height carries the static load {} N (searched down to z = {} m)", Figure(*load), Figure(*lowest))]
    NoBracket { load: f64, lowest: f64 },
    /// The wheels reach the rails only far from the frame: `r0` does not fit the table.
    #[error(
        "static equilibrium: with r0 = {} m the wheels reach the rails only with the \
         wheelset at z = {} m, more than {} m from the frame (the contact table's wheel \
         touches with its centre {} m above its rail's contact point)",
        Figure(*r0), Figure(*touch), Figure(REACH), Figure(*table_radius)
    )]
    OutOfReach {
        r0: f64,
        touch: f64,
        table_radius: f64,
    },
    /// The primary springs alone carry the load, the wheels above the rails: `r0` is
    /// larger than the table's wheel by more than the springs' static deflection.
    #[error(
        "static equilibrium: with r0 = {} m the primary springs alone carry the static \
         load, at z = {} m, and the wheels hang {} mm above the rails there (the contact \
         table's wheel touches with its centre {} m above its rail's contact point)",
        Figure(*r0), Figure(*z0), Figure(*gap * 1e3), Figure(*table_radius)
    )]
    Airborne {
        r0: f64,
        z0: f64,
        gap: f64,
        table_radius: f64,
    },
}

/// How far from the frame's height \[m\] the wheelset's equilibrium is searched for: the
/// primary springs' static deflection is about 18 mm.
pub const REACH: f64 = 1.0;

/// Vertical force on a centred wheelset at rest at height `z` with the frame at rest at
/// z = 0: Σ N_z − A2 − F_wfc (A2 = 2 k3 z). Creep forces are not part of the static
/// balance (the spec's definition: "the two normal forces minus the primary vertical
/// springs carry F_wfc").
pub fn vertical_force_balance(bogie: &Bogie, z: f64) -> Result<f64, ModelError> {
    let p = bogie.params();
    let motion = WheelsetMotion {
        z,
        ..WheelsetMotion::default()
    };
    let mut normal_z = 0.0;
    for side in Side::BOTH {
        let geometry = bogie.wheel_geometry(Body::Front, side, 0.0)?;
        let angles = ContactAngles::new(geometry.delta, 0.0);
        normal_z += normal_force(&geometry, &motion, &angles, p.r0, p.d_m).track[2];
    }
    Ok(normal_z - 2.0 * p.k3 * z - bogie.static_load())
}

/// The equilibrium height z0 of both wheelsets, by bracketing and bisection to the
/// resolution of f64 (the balance is strictly decreasing in z).
pub fn static_wheelset_height(bogie: &Bogie) -> Result<f64, EquilibriumError> {
    let p = bogie.params();
    let centre = bogie.wheel_geometry(Body::Front, Side::Left, 0.0)?;
    // Height at which the wheel just touches (qpen = 0 at y = 0, φ = 0): above it there
    // is no normal force and the balance is −2 k3 z − F_wfc.
    let touch =
        centre.rrz - p.r0 - centre.rwz - (centre.rry - centre.rwy) * libm::tan(centre.delta);
    // The same height without r0, for the messages: `touch + r0` loses it to rounding
    // where r0 is huge (r0 = 1e300 gave 0 m).
    let table_radius =
        centre.rrz - centre.rwz - (centre.rry - centre.rwy) * libm::tan(centre.delta);
    // Beyond REACH the walk up from `touch` in steps of qpen0 would take for ever
    // (r0 = 4.25e11 m: 1e16 steps), and no equilibrium there would be physical.
    if !(touch.abs() <= REACH) {
        return Err(EquilibriumError::OutOfReach {
            r0: p.r0,
            touch,
            table_radius,
        });
    }
    let mut high = touch + centre.qpen0;
    while vertical_force_balance(bogie, high)? >= 0.0 {
        high += centre.qpen0;
        if high > REACH {
            return Err(EquilibriumError::NoBracket {
                load: bogie.static_load(),
                lowest: high,
            });
        }
    }
    let mut depth = centre.qpen0;
    let mut low = touch - depth;
    while vertical_force_balance(bogie, low)? <= 0.0 {
        depth *= 2.0;
        low = touch - depth;
        if depth > REACH {
            return Err(EquilibriumError::NoBracket {
                load: bogie.static_load(),
                lowest: low,
            });
        }
    }
    for _ in 0..200 {
        let mid = 0.5 * (low + high);
        if mid <= low || mid >= high {
            break;
        }
        if vertical_force_balance(bogie, mid)? > 0.0 {
            low = mid;
        } else {
            high = mid;
        }
    }
    let z0 = 0.5 * (low + high);
    // Above `touch` the balance is the primary springs' alone: not the spec's
    // equilibrium, in which the normal forces carry the load.
    if !(z0 < touch) {
        return Err(EquilibriumError::Airborne {
            r0: p.r0,
            z0,
            gap: z0 - touch,
            table_radius,
        });
    }
    Ok(z0)
}

/// The spin perturbation β̇ [rad/s] at which the centred wheelset rolls without
/// longitudinal creep on balance: with y, ψ and every rate zero the spec's creepage is
/// ξx = 1 + Rwz (ω + β̇) / V at each wheel, and ξx,left + ξx,right = 0 gives
/// ω + β̇ = −2V / (Rwz,left + Rwz,right), ω = V / r0. It is not zero where the table's
/// rolling radius at the centre differs from r0.
pub fn rolling_spin(bogie: &Bogie) -> Result<f64, ModelError> {
    let speed = bogie.speed().initial;
    let left = bogie.wheel_geometry(Body::Front, Side::Left, 0.0)?;
    let right = bogie.wheel_geometry(Body::Front, Side::Right, 0.0)?;
    Ok(-2.0 * speed / (left.rwz + right.rwz) - speed / bogie.params().r0)
}

/// Why no quasi-static initial state was found.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum QuasiStaticError {
    #[error("quasi-static initial state: {0}")]
    Model(#[from] ModelError),
    #[error("quasi-static initial state: the contact forces are switched off, so nothing carries the wheelsets")]
    NoContact,
    #[error("quasi-static initial state: singular Jacobian at iteration {0}")]
    Singular(usize),
    #[error("quasi-static initial state: Newton's method did not converge (largest residual acceleration {residual:e} after {iterations} iterations)")]
    NotConverged { residual: f64, iterations: usize },
}

/// The heights and rolls of the free bodies (both wheelsets and the frame, those not
/// held fixed) at which, with the lateral displacements and yaws of `x` kept and every
/// velocity zero, their vertical and roll accelerations vanish: every force of the model
/// (normal, creep, suspension, load) balanced in those directions. Newton's method from
/// `x` with a central-difference Jacobian; the lateral and yaw accelerations are left
/// as they are (they set the motion off).
pub fn quasi_static_state(
    bogie: &Bogie,
    x: &[f64; STATES],
) -> Result<[f64; STATES], QuasiStaticError> {
    if !bogie.options().contact_forces {
        return Err(QuasiStaticError::NoContact);
    }
    let unknowns: Vec<(usize, usize)> = Body::ALL
        .iter()
        .filter(|b| !bogie.options().is_fixed(**b))
        .flat_map(|b| {
            [Coordinate::Vertical, Coordinate::Roll]
                .map(|c| (position_index(*b, c), velocity_index(*b, c)))
        })
        .collect();
    let newton = Newton {
        iterations: 50,
        stride: None,
        strided: every_position,
    };
    newton.solve(bogie, 0.0, *x, &unknowns)
}

/// The quasi-static curving state (`docs/track.md`, "Quasi-static curving"): every
/// position of the free bodies (lateral, vertical, yaw, roll) and both wheelsets' spin
/// perturbations at which, with every velocity zero, every acceleration vanishes, the
/// track frozen at `time`. On a constant curve this is the steady state the bogie rolls
/// in; on the straight, the centred static state. Newton's method from `x` (its velocities
/// set to zero) as [`quasi_static_state`]'s, no position moving more than 1 mm an
/// iteration.
pub fn curving_state(
    bogie: &Bogie,
    time: f64,
    x: &[f64; STATES],
) -> Result<[f64; STATES], QuasiStaticError> {
    if !bogie.options().contact_forces {
        return Err(QuasiStaticError::NoContact);
    }
    let free: Vec<Body> = Body::ALL
        .into_iter()
        .filter(|b| !bogie.options().is_fixed(*b))
        .collect();
    // (the unknown's index, the index of the rate that must vanish)
    let unknowns: Vec<(usize, usize)> = free
        .iter()
        .flat_map(|&b| Coordinate::ALL.map(|c| (position_index(b, c), velocity_index(b, c))))
        .chain(free.iter().filter_map(|b| b.spin_index().map(|i| (i, i))))
        .collect();
    let mut state = *x;
    for body in Body::ALL {
        for c in Coordinate::ALL {
            state[velocity_index(body, c)] = 0.0;
        }
    }
    // Beyond a millimetre the flange's stiffening makes the linearisation meaningless (a
    // step of metres at a near-singular Jacobian).
    let newton = Newton {
        iterations: 100,
        stride: Some(1e-3),
        strided: every_position,
    };
    newton.solve(bogie, time, state, &unknowns)
}

/// A system's right-hand side dx = f(x), at a time fixed by the caller.
pub(crate) type RightHandSide<'a, const N: usize> =
    dyn Fn(&[f64; N], &mut [f64; N]) -> Result<(), ModelError> + 'a;

/// Every state index: the bogie's stride limits each of its positions.
pub(crate) fn every_position(_: usize) -> bool {
    true
}

/// Whether state `index` of a bogie, or of a bogie in the wagon (its state at a multiple
/// of [`STATES`]), is a wheelset's.
pub(crate) fn wheelset_position(index: usize) -> bool {
    index % STATES < Body::Frame.base()
}

/// Damped Newton's method on chosen rows of the right-hand side.
pub(crate) struct Newton {
    pub iterations: usize,
    /// The largest change of a position (an unknown that is not its own rate) in one
    /// iteration; with a stride a trial off the table is a step too long, not the end.
    pub stride: Option<f64>,
    /// Whether the stride limits the position of a state index: a bogie's every
    /// position ([`every_position`]); in the wagon only the wheelsets', whose flanges
    /// stiffen ([`wheelset_position`]), not the frames' and the car body's, whose springs
    /// are linear and whose balance in a curve lies many strides away (the car body's a
    /// hundred millimetres out on its soft secondary springs).
    pub strided: fn(usize) -> bool,
}

impl Newton {
    /// The state from `state` at which the rates `unknowns[k].1` vanish, solving for the
    /// states `unknowns[k].0`, the model at `time`.
    fn solve(
        &self,
        bogie: &Bogie,
        time: f64,
        state: [f64; STATES],
        unknowns: &[(usize, usize)],
    ) -> Result<[f64; STATES], QuasiStaticError> {
        self.solve_system(&|s, dx| bogie.derivatives(time, s, dx), state, unknowns)
    }

    /// [`Self::solve`] for any system of `N` states with the right-hand side `rhs`
    /// (the wagon's: its bogies' errors are the model's).
    pub(crate) fn solve_system<const N: usize>(
        &self,
        rhs: &RightHandSide<N>,
        mut state: [f64; N],
        unknowns: &[(usize, usize)],
    ) -> Result<[f64; N], QuasiStaticError> {
        let n = unknowns.len();
        let residual = |s: &[f64; N]| -> Result<DVector<f64>, ModelError> {
            let mut dx = [0.0; N];
            rhs(s, &mut dx)?;
            Ok(DVector::from_iterator(
                n,
                unknowns.iter().map(|&(_, r)| dx[r]),
            ))
        };
        // Accelerations of 1e-9 m/s² (rad/s²): forces of micro-newtons on the wheelsets.
        const TOLERANCE: f64 = 1e-9;
        let mut r = residual(&state)?;
        for iteration in 0..self.iterations {
            if r.amax() < TOLERANCE {
                return Ok(state);
            }
            let mut j = DMatrix::zeros(n, n);
            for (col, &(unknown, _)) in unknowns.iter().enumerate() {
                // Well inside one table cell (1e-5 m) of the lateral lookups.
                let h = 1e-9;
                let (mut plus, mut minus) = (state, state);
                plus[unknown] += h;
                minus[unknown] -= h;
                j.set_column(col, &((residual(&plus)? - residual(&minus)?) / (2.0 * h)));
            }
            let step = j
                .lu()
                .solve(&(-&r))
                .ok_or(QuasiStaticError::Singular(iteration))?;
            let longest = unknowns
                .iter()
                .zip(step.iter())
                .filter(|((unknown, rate), _)| unknown != rate && (self.strided)(*unknown))
                .fold(0.0f64, |m, (_, s)| m.max(s.abs()));
            let first = match self.stride {
                Some(stride) if longest > stride => stride / longest,
                _ => 1.0,
            };
            // Damped: halve the step until the residual falls (the normal force's kink at
            // qpen = 0 and the table's cells make the residual only piecewise smooth).
            let mut scale = first;
            loop {
                let mut trial = state;
                for (k, &(unknown, _)) in unknowns.iter().enumerate() {
                    trial[unknown] += scale * step[k];
                }
                let r_trial = match residual(&trial) {
                    Ok(r) => r,
                    Err(ModelError::LeftTable { .. })
                        if self.stride.is_some() && scale >= 1e-3 * first =>
                    {
                        scale *= 0.5;
                        continue;
                    }
                    Err(e) => return Err(e.into()),
                };
                if r_trial.amax() < r.amax() || scale < 1e-3 * first {
                    state = trial;
                    r = r_trial;
                    break;
                }
                scale *= 0.5;
            }
        }
        if r.amax() < TOLERANCE {
            return Ok(state);
        }
        Err(QuasiStaticError::NotConverged {
            residual: r.amax(),
            iterations: self.iterations,
        })
    }
}
