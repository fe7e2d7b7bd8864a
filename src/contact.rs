//! One wheel's contact with its rail: table geometry, kinematics, normal force and creep
//! force put together. The formulas live in `normal_force` and `creep_force`.

use crate::creep_force::{creep_force, creepages, Creepages};
use crate::normal_force::normal_force;
use crate::table::WheelGeometry;

/// Positions and velocities of one wheelset, as the contact formulas use them.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct WheelsetMotion {
    pub y: f64,
    pub y_dot: f64,
    pub z: f64,
    pub z_dot: f64,
    pub psi: f64,
    pub psi_dot: f64,
    pub phi: f64,
    pub phi_dot: f64,
    /// Spin perturbation β̇ [rad/s].
    pub beta_dot: f64,
}

/// The trigonometric values every contact formula needs, computed once per wheel.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactAngles {
    pub sin_delta: f64,
    pub cos_delta: f64,
    pub sin_phi_delta: f64,
    pub cos_phi_delta: f64,
}

impl ContactAngles {
    #[inline]
    pub fn new(delta: f64, phi: f64) -> Self {
        let (sin_phi, cos_phi) = crate::angles::sin_cos(phi);
        Self::with_roll(delta, sin_phi, cos_phi)
    }

    /// From the roll angle's sine and cosine, computed once per wheelset: sin(φ+δ) and
    /// cos(φ+δ) by the addition theorem.
    #[inline]
    pub fn with_roll(delta: f64, sin_phi: f64, cos_phi: f64) -> Self {
        let (sin_delta, cos_delta) = crate::angles::sin_cos(delta);
        Self {
            sin_delta,
            cos_delta,
            sin_phi_delta: sin_phi * cos_delta + cos_phi * sin_delta,
            cos_phi_delta: cos_phi * cos_delta - sin_phi * sin_delta,
        }
    }
}

/// Everything known about one wheel's contact at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct WheelContact {
    pub geometry: WheelGeometry,
    pub creepages: Creepages,
    /// Penetration qpen [m].
    pub penetration: f64,
    /// Normal force magnitude N [N].
    pub normal_magnitude: f64,
    /// Normal force, track system [N].
    pub normal: [f64; 3],
    /// Creep force, track system [N].
    pub creep: [f64; 3],
}

impl WheelContact {
    /// T = F + N, the total wheel/rail force on the wheel in the track system.
    #[inline]
    pub fn total(&self) -> [f64; 3] {
        [
            self.normal[0] + self.creep[0],
            self.normal[1] + self.creep[1],
            self.normal[2] + self.creep[2],
        ]
    }
}

/// Constants the contact evaluation needs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactConstants {
    pub nominal_radius: f64,
    pub material_damping: f64,
    pub shear_modulus: f64,
    pub friction: f64,
}

/// Evaluates the contact of one wheel with the given table geometry at speed `speed`;
/// `roll` is (sin φ, cos φ) of the wheelset.
#[inline(always)]
pub fn evaluate_wheel(
    geometry: WheelGeometry,
    motion: &WheelsetMotion,
    roll: (f64, f64),
    speed: f64,
    constants: &ContactConstants,
) -> WheelContact {
    let angles = ContactAngles::with_roll(geometry.delta, roll.0, roll.1);
    let normal = normal_force(
        &geometry,
        motion,
        &angles,
        constants.nominal_radius,
        constants.material_damping,
    );
    let creep = creepages(
        &geometry,
        motion,
        &angles,
        speed,
        speed / constants.nominal_radius,
    );
    let force = creep_force(
        &geometry,
        &creep,
        &angles,
        motion.psi,
        normal.magnitude,
        normal.penetration,
        constants.shear_modulus,
        constants.friction,
    );
    WheelContact {
        geometry,
        creepages: creep,
        penetration: normal.penetration,
        normal_magnitude: normal.magnitude,
        normal: normal.track,
        creep: force.track,
    }
}
