//! Static equilibrium of the centred bogie (spec `bogie-model.md`, "Initial state"): the
//! wheelset height z0 at which the two normal forces minus the primary vertical springs
//! carry the static load F_wfc, derived from the contact table in use.

use crate::contact::{ContactAngles, WheelsetMotion};
use crate::model::ModelError;
use crate::normal_force::normal_force;
use crate::state::Body;
use crate::table::Side;
use crate::Bogie;

/// Why no equilibrium height was found.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EquilibriumError {
    #[error("static equilibrium: {0}")]
    Table(#[from] ModelError),
    #[error("static equilibrium: no wheelset height carries the static load {load} N (searched down to z = {lowest} m)")]
    NoBracket { load: f64, lowest: f64 },
}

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
        let geometry = bogie
            .table()
            .wheel(side, 0.0)
            .map_err(|out| ModelError::LeftTable {
                wheelset: Body::Front,
                side,
                wheelset_y: 0.0,
                out,
            })?;
        let angles = ContactAngles::new(geometry.delta, 0.0);
        normal_z += normal_force(&geometry, &motion, &angles, p.r0, p.d_m).track[2];
    }
    Ok(normal_z - 2.0 * p.k3 * z - bogie.static_load())
}

/// The equilibrium height z0 of both wheelsets, by bracketing and bisection to the
/// resolution of f64 (the balance is strictly decreasing in z).
pub fn static_wheelset_height(bogie: &Bogie) -> Result<f64, EquilibriumError> {
    let table = bogie.table();
    let p = bogie.params();
    let centre = table
        .wheel(Side::Left, 0.0)
        .map_err(|out| ModelError::LeftTable {
            wheelset: Body::Front,
            side: Side::Left,
            wheelset_y: 0.0,
            out,
        })?;
    // Height at which the wheel just touches (qpen = 0 at y = 0, φ = 0): above it there
    // is no normal force and the balance is −2 k3 z − F_wfc.
    let touch = centre.rrz - p.r0 - centre.rwz - (centre.rry - centre.rwy) * centre.delta.tan();
    let mut high = touch + centre.qpen0;
    while vertical_force_balance(bogie, high)? >= 0.0 {
        high += centre.qpen0;
        if high > 1.0 {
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
        if depth > 1.0 {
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
    Ok(0.5 * (low + high))
}
