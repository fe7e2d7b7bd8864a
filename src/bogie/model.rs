//! The bogie's equations of motion (spec `bogie-model.md`, "Equations of motion"):
//! the right-hand side of the 26 first-order states, allocation-free.

use std::sync::Arc;

use crate::bogie::car_body_port::{CarBodyInput, CarBodyLoads, CarBodyMotion};
use crate::bogie::contact::{
    evaluate_wheel, gather_motion, ContactConstants, WheelContact, WheelsetMotion,
};
use crate::bogie::dampers::SecondaryDampers;
use crate::bogie::params::{ParameterError, Parameters};
use crate::bogie::rails::{self, Rails};
use crate::bogie::speed::SpeedProfile;
use crate::bogie::state::{Body, STATES};
use crate::bogie::suspension::{
    car_body_loads, suspension_forces, suspension_forces_on_track, SuspensionForces,
};
use crate::bogie::track_following::{TrackFollowing, TrackTerms};
use crate::lanes::{Lanes, Real, WHEELS};
use crate::support::figure::Figure;
use crate::table::{rounded_metres, ContactTable, OutOfTable, Side, WheelGeometry};

/// Why the right-hand side cannot be evaluated.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum ModelError {
    /// A wheel's table lookup fell outside the contact table: flange climbing or
    /// derailment, outside the region the model is valid for.
    #[error(
        "{} {} wheel left the contact table: wheelset lateral displacement {} m \
         needs the table at y = {} m, outside its range [{}, {}] m",
        wheelset.name(), side.name(), Figure(*wheelset_y), Figure(out.lookup_y),
        rounded_metres(out.y_min), rounded_metres(out.y_max)
    )]
    LeftTable {
        wheelset: Body,
        side: Side,
        wheelset_y: f64,
        out: OutOfTable,
    },
    /// The speed profile gave a speed the creepages cannot be computed with.
    #[error(
        "speed V = {} m/s at t = {} s is not positive and finite",
        Figure(*speed),
        Figure(*time)
    )]
    Speed { time: f64, speed: f64 },
    /// A wheelset's lateral displacement is NaN or infinite: the motion overflowed (an
    /// extreme parameter or input), which is no derailment and must not pass for one.
    #[error(
        "{} wheelset's lateral displacement is {wheelset_y} m: the motion is no longer finite (an \
         overflow in the equations of motion; look for an extreme parameter or input)",
        wheelset.name()
    )]
    NotFinite { wheelset: Body, wheelset_y: f64 },
}

/// The error of a lookup off the table for one wheel of `wheelset` displaced by
/// `wheelset_y`: a wheel leaving the table, or a displacement that is no number.
fn left_table(
    wheelset: Body,
    side: Side,
    wheelset_y: f64,
) -> impl FnOnce(OutOfTable) -> ModelError {
    move |out| {
        if wheelset_y.is_finite() {
            ModelError::LeftTable {
                wheelset,
                side,
                wheelset_y,
                out,
            }
        } else {
            ModelError::NotFinite {
                wheelset,
                wheelset_y,
            }
        }
    }
}

/// Switches for the spec's component checks.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ModelOptions {
    /// Normal and creep forces on (the default); off, every wheel force is zero.
    pub contact_forces: bool,
    /// Bodies held fixed at their initial state: front, rear, frame.
    pub fixed: [bool; 3],
}

impl Default for ModelOptions {
    fn default() -> Self {
        Self {
            contact_forces: true,
            fixed: [false; 3],
        }
    }
}

impl ModelOptions {
    pub fn is_fixed(&self, body: Body) -> bool {
        self.fixed[body_slot(body)]
    }

    pub fn set_fixed(&mut self, body: Body, fixed: bool) {
        self.fixed[body_slot(body)] = fixed;
    }
}

fn body_slot(body: Body) -> usize {
    match body {
        Body::Front => 0,
        Body::Rear => 1,
        Body::Frame => 2,
    }
}

/// The model: parameters, contact table, speed, the car body's motion and switches.
#[derive(Debug, Clone)]
pub struct Bogie {
    params: Parameters,
    table: Arc<ContactTable>,
    speed: SpeedProfile,
    car_body: CarBodyInput,
    options: ModelOptions,
    /// The track when it is not the spec's straight one (`None`: the spec's equations,
    /// untouched).
    track: Option<TrackFollowing>,
    /// Curves in place of the spec's linear secondary dampers (`None`: the spec's).
    dampers: Option<Arc<SecondaryDampers>>,
    constants: ContactConstants,
    static_load: f64,
    inverse_inertia: InverseInertia,
    /// The CPU has AVX: the right-hand side runs in code compiled for it.
    avx: bool,
}

/// Reciprocal masses and inertias: the right-hand side multiplies instead of dividing.
#[derive(Debug, Clone, Copy, PartialEq)]
struct InverseInertia {
    m_w: f64,
    i_wx: f64,
    i_wy: f64,
    i_wz: f64,
    m_f: f64,
    i_fx: f64,
    i_fz: f64,
}

impl InverseInertia {
    fn of(p: &Parameters) -> Self {
        Self {
            m_w: 1.0 / p.m_w,
            i_wx: 1.0 / p.i_wx,
            i_wy: 1.0 / p.i_wy,
            i_wz: 1.0 / p.i_wz,
            m_f: 1.0 / p.m_f,
            i_fx: 1.0 / p.i_fx,
            i_fz: 1.0 / p.i_fz,
        }
    }
}

/// Both wheels' contacts of one wheelset, left then right.
pub type WheelsetContacts = [WheelContact; 2];

/// The wheel/rail terms of one wheelset's equations, summed over its two wheels
/// (spec "Equations of motion", the Σ_j terms).
#[derive(Debug, Clone, Copy, Default)]
struct WheelsetLoads {
    /// Σ T_y.
    lateral: f64,
    /// Σ T_z.
    vertical: f64,
    /// Σ Rwy (F_x + ψ T_y).
    yaw: f64,
    /// Σ Rwy (T_z − φ T_y) − Σ Rwz (−ψ F_x + T_y + φ T_z).
    roll: f64,
    /// Σ Rwz (F_x + ψ T_y).
    spin: f64,
}

impl WheelsetLoads {
    /// One wheel's (or, in lanes, each wheel's) terms of the sums, in the fields' order:
    /// T_y, T_z, Rwy (F_x + ψ T_y), Rwy (T_z − φ T_y) − Rwz (−ψ F_x + T_y + φ T_z),
    /// Rwz (F_x + ψ T_y).
    #[inline(always)]
    fn terms<T: Real>(c: &WheelContact<T>, psi: T, phi: T) -> [T; 5] {
        let t = c.total();
        let g = &c.geometry;
        let fx = c.creep[0];
        [
            t[1],
            t[2],
            g.rwy * (fx + psi * t[1]),
            g.rwy * (t[2] - phi * t[1]) - g.rwz * (-psi * fx + t[1] + phi * t[2]),
            g.rwz * (fx + psi * t[1]),
        ]
    }

    /// Each wheelset's loads from the four wheels' `terms` (lanes as arrays), left before
    /// right, as one wheel at a time would sum them.
    #[inline(always)]
    fn summed(terms: [[f64; WHEELS]; 5]) -> [WheelsetLoads; 2] {
        let mut loads = [WheelsetLoads::default(); 2];
        for (w, wheelset_loads) in loads.iter_mut().enumerate() {
            for lane in [2 * w, 2 * w + 1] {
                wheelset_loads.add(terms.map(|t| t[lane]));
            }
        }
        loads
    }

    #[inline(always)]
    fn add(&mut self, [lateral, vertical, yaw, roll, spin]: [f64; 5]) {
        self.lateral += lateral;
        self.vertical += vertical;
        self.yaw += yaw;
        self.roll += roll;
        self.spin += spin;
    }
}

impl Bogie {
    /// Builds the model after validating the parameters and the speed profile.
    pub fn new(
        params: Parameters,
        table: Arc<ContactTable>,
        speed: SpeedProfile,
        options: ModelOptions,
    ) -> Result<Self, ParameterError> {
        params.validate()?;
        let mut bogie = Self {
            params,
            table,
            speed: SpeedProfile::constant(1.0),
            car_body: CarBodyInput::FIXED,
            options,
            track: None,
            dampers: None,
            constants: contact_constants(&params),
            static_load: params.wheelset_static_load(),
            inverse_inertia: InverseInertia::of(&params),
            avx: crate::lanes::has_avx(),
        };
        bogie.set_speed(speed)?;
        Ok(bogie)
    }

    pub fn params(&self) -> &Parameters {
        &self.params
    }

    pub fn table(&self) -> &Arc<ContactTable> {
        &self.table
    }

    pub fn speed(&self) -> &SpeedProfile {
        &self.speed
    }

    pub fn options(&self) -> &ModelOptions {
        &self.options
    }

    /// Replaces the speed profile (e.g. a new input from a co-simulation master).
    pub fn set_speed(&mut self, speed: SpeedProfile) -> Result<(), ParameterError> {
        speed.validate().map_err(|_| ParameterError {
            name: "V",
            value: speed.initial,
            reason: "speed profile must be finite with V > 0",
        })?;
        self.speed = speed;
        Ok(())
    }

    pub fn track(&self) -> Option<&TrackFollowing> {
        self.track.as_ref()
    }

    /// Runs the bogie on `track` (`None`: the spec's straight, perfect track).
    pub fn set_track(&mut self, track: Option<TrackFollowing>) -> Result<(), ParameterError> {
        if let Some(t) = &track {
            for (name, value) in [
                ("track start distance", t.origin_distance),
                ("track start time", t.origin_time),
            ] {
                if !value.is_finite() {
                    return Err(ParameterError {
                        name,
                        value,
                        reason: "must be finite",
                    });
                }
            }
        }
        self.track = track;
        Ok(())
    }

    /// The track's terms at `time` (`None` on the spec's track).
    pub fn track_terms(&self, time: f64) -> Result<Option<TrackTerms>, ModelError> {
        match &self.track {
            None => Ok(None),
            Some(track) => {
                let speed = self.speed_at(time)?;
                Ok(Some(track.terms(&self.speed, time, speed, &self.params)))
            }
        }
    }

    pub fn car_body(&self) -> &CarBodyInput {
        &self.car_body
    }

    /// Replaces the car body's motion (an input of a co-simulation master).
    /// Replaces the spec's linear secondary dampers by `dampers`' curves where given
    /// (`None`: the spec's).
    pub fn set_dampers(&mut self, dampers: Option<Arc<SecondaryDampers>>) {
        self.dampers = dampers;
    }

    /// The curves in place of the spec's dampers, if any.
    pub fn dampers(&self) -> Option<&Arc<SecondaryDampers>> {
        self.dampers.as_ref()
    }

    pub fn set_car_body(&mut self, car_body: CarBodyInput) -> Result<(), String> {
        car_body.validate()?;
        self.car_body = car_body;
        Ok(())
    }

    /// What the secondary suspension exerts on the car body at (t, x).
    pub fn car_body_loads(&self, time: f64, x: &[f64; STATES]) -> CarBodyLoads {
        self.car_body_loads_at(x, &self.car_body.at(time))
    }

    /// Replaces the parameters (e.g. μ tuned between communication steps).
    pub fn set_params(&mut self, params: Parameters) -> Result<(), ParameterError> {
        params.validate()?;
        self.params = params;
        self.constants = contact_constants(&params);
        self.static_load = params.wheelset_static_load();
        self.inverse_inertia = InverseInertia::of(&params);
        Ok(())
    }

    /// V(t), checked.
    #[inline]
    pub fn speed_at(&self, time: f64) -> Result<f64, ModelError> {
        let speed = self.speed.at(time);
        if speed > 0.0 && speed.is_finite() {
            Ok(speed)
        } else {
            Err(ModelError::Speed { time, speed })
        }
    }

    /// The static load per wheelset F_wfc \[N\].
    pub fn static_load(&self) -> f64 {
        self.static_load
    }

    /// The table geometry of one wheel of `wheelset` displaced by `wheelset_y`.
    #[inline(always)]
    pub(crate) fn wheel_geometry(
        &self,
        wheelset: Body,
        side: Side,
        wheelset_y: f64,
    ) -> Result<WheelGeometry, ModelError> {
        self.table
            .wheel(side, wheelset_y)
            .map_err(left_table(wheelset, side, wheelset_y))
    }

    /// The contact of one wheel of `wheelset` in motion `motion`; `roll` is (sin φ, cos φ).
    #[inline(always)]
    fn wheel_contact(
        &self,
        wheelset: Body,
        side: Side,
        motion: &WheelsetMotion,
        roll: (f64, f64),
        speed: f64,
    ) -> Result<WheelContact, ModelError> {
        let geometry = self.wheel_geometry(wheelset, side, motion.y)?;
        Ok(evaluate_wheel(
            geometry,
            motion,
            roll,
            speed,
            &self.constants,
        ))
    }

    /// The wheel/rail terms of both wheelsets' equations: the four wheels' contacts
    /// evaluated side by side ([`crate::lanes::Wheels`]: front left, front right, rear left, rear
    /// right), then summed per wheelset left before right, as one wheel at a time would.
    #[inline(always)]
    fn wheel_loads<L: Lanes>(
        &self,
        motions: &[WheelsetMotion; 2],
        speed: f64,
    ) -> Result<[WheelsetLoads; 2], ModelError> {
        let geometry =
            self.table
                .wheels::<L>(motions[0].y, motions[1].y)
                .map_err(|(lane, out)| {
                    let w = lane / 2;
                    left_table(Body::WHEELSETS[w], Side::BOTH[lane % 2], motions[w].y)(out)
                })?;
        let motion = gather_motion::<L>(&motions[0], &motions[1]);
        let roll = motion.phi.sin_cos();
        let c = evaluate_wheel(geometry, &motion, roll, speed, &self.constants);
        let terms = WheelsetLoads::terms(&c, motion.psi, motion.phi).map(L::to_array);
        Ok(WheelsetLoads::summed(terms))
    }

    /// [`Self::wheel_loads`] on displaced rails (`docs/track.md`, eq. (I2)–(I4)): each
    /// wheel's contact on its wheelset's motion relative to its rail, the forces turned
    /// back into the design track's frame; the moments about the wheelset's centre are
    /// the same in both frames to first order.
    #[inline(always)]
    fn wheel_loads_on_rails<L: Lanes>(
        &self,
        motions: &[WheelsetMotion; 2],
        rails: &[Rails; 2],
        speed: f64,
    ) -> Result<[WheelsetLoads; 2], ModelError> {
        let motion = rails::relative_motions::<L>(motions, rails, self.params.r0);
        let lateral = motion.y.to_array();
        let geometry = self.table.wheels_at::<L>(lateral).map_err(|(lane, out)| {
            left_table(
                Body::WHEELSETS[lane / 2],
                Side::BOTH[lane % 2],
                lateral[lane],
            )(out)
        })?;
        let roll = motion.phi.sin_cos();
        let c = evaluate_wheel(geometry, &motion, roll, speed, &self.constants);
        let (rail_roll, rail_yaw) = rails::rail_angles::<L>(rails);
        let total = rails::to_design_track(c.total(), rail_roll, rail_yaw);
        let mut terms = WheelsetLoads::terms(&c, motion.psi, motion.phi);
        terms[0] = total[1];
        terms[1] = total[2];
        Ok(WheelsetLoads::summed(terms.map(L::to_array)))
    }

    /// Contacts of both wheels of `wheelset` at state `x` and speed `speed` (left,
    /// right), on the track whose terms at that time are `track` ([`Bogie::track_terms`]);
    /// `None` when the contact forces are switched off: then there is no contact and no
    /// table lookup.
    pub fn wheelset_contacts(
        &self,
        wheelset: Body,
        x: &[f64; STATES],
        speed: f64,
        track: Option<&TrackTerms>,
    ) -> Result<Option<WheelsetContacts>, ModelError> {
        if !self.options.contact_forces {
            return Ok(None);
        }
        let mut motion = wheelset_motion(wheelset, x);
        let index = usize::from(wheelset == Body::Rear);
        if let Some(track) = track {
            motion.curvature = track.wheelsets[index].curvature;
        }
        let Some(rails) = track.and_then(|t| t.rails.as_ref()) else {
            let roll = crate::lanes::angles::sin_cos(motion.phi);
            return Ok(Some([
                self.wheel_contact(wheelset, Side::Left, &motion, roll, speed)?,
                self.wheel_contact(wheelset, Side::Right, &motion, roll, speed)?,
            ]));
        };
        // Each wheel against its own rail, its forces in that rail's frame: Y and Q as a
        // measuring wheelset gives them.
        let on_rail = |side: Side| {
            let relative = rails[index].relative(&motion, side, self.params.r0);
            let roll = crate::lanes::angles::sin_cos(relative.phi);
            self.wheel_contact(wheelset, side, &relative, roll, speed)
        };
        Ok(Some([on_rail(Side::Left)?, on_rail(Side::Right)?]))
    }

    /// The right-hand side dx/dt = f(t, x) of the 26 states, with the car body moving as
    /// this model's [`CarBodyInput`] says (fixed in space by default).
    pub fn derivatives(
        &self,
        time: f64,
        x: &[f64; STATES],
        dx: &mut [f64; STATES],
    ) -> Result<(), ModelError> {
        self.accelerations(time, x, &self.car_body.at(time), dx)
            .map(|_| ())
    }

    /// The right-hand side with the car body at `car_body` (a whole vehicle integrated as
    /// one system), and what the secondary suspension then exerts on the car body.
    pub fn coupled_derivatives(
        &self,
        time: f64,
        x: &[f64; STATES],
        car_body: &CarBodyMotion,
        dx: &mut [f64; STATES],
    ) -> Result<CarBodyLoads, ModelError> {
        self.accelerations(time, x, car_body, dx)
            .map(|s| car_body_loads(&s))
    }

    /// What the secondary suspension exerts on the car body at (x, car_body).
    pub fn car_body_loads_at(&self, x: &[f64; STATES], car_body: &CarBodyMotion) -> CarBodyLoads {
        car_body_loads(&suspension_forces(
            &self.params,
            x,
            car_body,
            self.dampers.as_deref(),
        ))
    }

    /// The right-hand side with the car body at `car_body`; returns the suspension
    /// forces it used. Where the CPU has AVX, the same code compiled for it, with the four
    /// wheels' lanes in one AVX register (`lanes::avx`). AVX without FMA leaves every
    /// operation as it is, so both give the same bits (tested).
    #[inline(always)]
    fn accelerations(
        &self,
        time: f64,
        x: &[f64; STATES],
        car_body: &CarBodyMotion,
        dx: &mut [f64; STATES],
    ) -> Result<SuspensionForces, ModelError> {
        // The spec's dampers and the curves are compiled apart: a test of the curves
        // inside the suspension's forces cost the spec's right-hand side 8 % (its code
        // laid out around the call).
        let curves = self.dampers.is_some();
        #[cfg(target_arch = "x86_64")]
        if self.avx {
            // SAFETY: `avx` is set only where the CPU has AVX.
            return unsafe {
                if curves {
                    self.accelerations_avx::<true>(time, x, car_body, dx)
                } else {
                    self.accelerations_avx::<false>(time, x, car_body, dx)
                }
            };
        }
        if curves {
            self.accelerations_in::<crate::lanes::Wheels, true>(time, x, car_body, dx)
        } else {
            self.accelerations_in::<crate::lanes::Wheels, false>(time, x, car_body, dx)
        }
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx")]
    fn accelerations_avx<const CURVES: bool>(
        &self,
        time: f64,
        x: &[f64; STATES],
        car_body: &CarBodyMotion,
        dx: &mut [f64; STATES],
    ) -> Result<SuspensionForces, ModelError> {
        self.accelerations_in::<crate::lanes::avx::WheelsAvx, CURVES>(time, x, car_body, dx)
    }

    /// Switches the AVX build of the right-hand side off or on (on only where the CPU
    /// has AVX), for comparing the two.
    pub fn use_avx(&mut self, on: bool) {
        self.avx = on && crate::lanes::has_avx();
    }

    /// The right-hand side with the four wheels in lanes `L`, and the dampers' curves
    /// where `CURVES`.
    #[inline(always)]
    fn accelerations_in<L: Lanes, const CURVES: bool>(
        &self,
        time: f64,
        x: &[f64; STATES],
        car_body: &CarBodyMotion,
        dx: &mut [f64; STATES],
    ) -> Result<SuspensionForces, ModelError> {
        let speed = self.speed_at(time)?;
        let track = self
            .track
            .as_ref()
            .map(|t| t.terms(&self.speed, time, speed, &self.params));
        let dampers = if CURVES {
            self.dampers.as_deref()
        } else {
            None
        };
        let s = match &track {
            None => suspension_forces(&self.params, x, car_body, dampers),
            Some(track) => {
                suspension_forces_on_track(&self.params, x, &track.primary, car_body, dampers)
            }
        };
        // Kinematic rows: d(position)/dt = velocity.
        for i in (0..24).step_by(2) {
            dx[i] = x[i + 1];
        }
        let mut motions = Body::WHEELSETS.map(|wheelset| wheelset_motion(wheelset, x));
        if let Some(track) = &track {
            for (motion, point) in motions.iter_mut().zip(&track.wheelsets) {
                motion.curvature = point.curvature;
            }
        }
        let rails = track.as_ref().and_then(|t| t.rails.as_ref());
        let loads = if self.options.contact_forces {
            match rails {
                None => self.wheel_loads::<L>(&motions, speed)?,
                Some(rails) => self.wheel_loads_on_rails::<L>(&motions, rails, speed)?,
            }
        } else {
            [WheelsetLoads::default(); 2]
        };
        for (loads, (wheelset, springs)) in loads.iter().zip([
            (Body::Front, [1, 2, 3, 4, 13]),
            (Body::Rear, [5, 6, 7, 8, 14]),
        ]) {
            self.wheelset_accelerations(wheelset, &s, springs, loads, dx);
        }
        self.frame_accelerations(&s, dx);
        if let Some(track) = &track {
            self.add_track_accelerations(track, dx);
        }
        if self.options.fixed.iter().any(|&f| f) {
            for body in Body::ALL {
                if self.options.is_fixed(body) {
                    for i in body.state_indices() {
                        dx[i] = 0.0;
                    }
                }
            }
        }
        Ok(s)
    }

    /// The five wheelset equations of the spec (lateral, vertical, yaw, roll, spin).
    /// `springs` are the spec's indices of A for lateral, vertical, yaw, roll, spin.
    #[inline]
    fn wheelset_accelerations(
        &self,
        wheelset: Body,
        s: &SuspensionForces,
        springs: [usize; 5],
        loads: &WheelsetLoads,
        dx: &mut [f64; STATES],
    ) {
        let base = wheelset.base();
        let [lateral, vertical, yaw_spring, roll_spring, spin_spring] =
            springs.map(|k| s.spring(k));
        let inv = &self.inverse_inertia;
        dx[base + 1] = (-lateral + loads.lateral) * inv.m_w;
        dx[base + 3] = (-vertical + loads.vertical - self.static_load) * inv.m_w;
        dx[base + 5] = (-yaw_spring - loads.yaw) * inv.i_wz;
        dx[base + 7] = (-roll_spring + loads.roll) * inv.i_wx;
        if let Some(spin_index) = wheelset.spin_index() {
            dx[spin_index] = (-spin_spring + loads.spin) * inv.i_wy;
        }
    }

    /// The track's terms of every body's equations (`docs/track.md`, eq. (T1)–(T3), (T8)).
    #[inline]
    fn add_track_accelerations(&self, track: &TrackTerms, dx: &mut [f64; STATES]) {
        let p = &self.params;
        track.add_frame_accelerations(p.g, dx);
        if self.track.as_ref().is_some_and(|t| t.car_body_share) {
            let share = track.car_body_share(p);
            let base = Body::Frame.base();
            dx[base + 1] += share * self.inverse_inertia.m_f;
            dx[base + 7] -= p.h2 * share * self.inverse_inertia.i_fx;
        }
    }

    /// The four frame equations of the spec.
    #[inline]
    fn frame_accelerations(&self, s: &SuspensionForces, dx: &mut [f64; STATES]) {
        let p = &self.params;
        let a = |k: usize| s.spring(k);
        let base = Body::Frame.base();
        let inv = &self.inverse_inertia;
        dx[base + 1] = (a(1) + a(5) + a(9) + s.lateral_damper) * inv.m_f;
        dx[base + 3] = (a(2) + a(6) - a(10) - s.vertical_damper) * inv.m_f;
        dx[base + 5] = (p.b * a(1) + a(3) - p.b * a(5) + a(7) - a(11) - s.yaw_damper) * inv.i_fz;
        dx[base + 7] =
            (p.h1 * a(1) + a(4) + p.h1 * a(5) + a(8) - p.h2 * a(9) - a(12) - s.roll_damper)
                * inv.i_fx;
    }
}

fn contact_constants(p: &Parameters) -> ContactConstants {
    ContactConstants {
        nominal_radius: p.r0,
        material_damping: p.d_m,
        shear_modulus: p.shear_modulus(),
        friction: p.mu,
    }
}

/// The positions and velocities of `wheelset` in state `x`.
#[inline]
pub fn wheelset_motion(wheelset: Body, x: &[f64; STATES]) -> WheelsetMotion {
    let base = wheelset.base();
    WheelsetMotion {
        y: x[base],
        y_dot: x[base + 1],
        z: x[base + 2],
        z_dot: x[base + 3],
        psi: x[base + 4],
        psi_dot: x[base + 5],
        phi: x[base + 6],
        phi_dot: x[base + 7],
        beta_dot: wheelset.spin_index().map_or(0.0, |i| x[i]),
        curvature: 0.0,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::integrator::{IntegratorOptions, Method};
    use crate::simulation::{initial_state, Disturbance, Simulation};

    /// The AVX build of the right-hand side is the portable one bit for bit: 3 s of the
    /// published run on the project's table (flange hunting: the contact angle beyond
    /// the small-angle series, wheels lifting), every state every millisecond.
    #[test]
    #[cfg_attr(
        not(target_arch = "x86_64"),
        ignore = "the AVX build exists on x86-64 only"
    )]
    fn the_avx_right_hand_side_is_the_portable_one_bit_for_bit() {
        assert!(
            crate::lanes::has_avx(),
            "this CPU has no AVX, so the AVX build cannot be compared"
        );
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("resources/rsgeo.dat");
        let table = Arc::new(ContactTable::from_file(&path).expect("the project's table"));
        let run = |avx: bool| {
            let mut bogie = Bogie::new(
                Parameters::default(),
                table.clone(),
                SpeedProfile::constant(135.0),
                ModelOptions::default(),
            )
            .expect("the model");
            bogie.use_avx(avx);
            assert_eq!(bogie.avx, avx);
            let x0 = initial_state(&bogie, &[Disturbance::DEFAULT]).expect("start");
            let mut simulation = Simulation::new(
                bogie,
                x0,
                0.0,
                Method::default(),
                IntegratorOptions::default(),
            )
            .expect("the run");
            let mut states = Vec::new();
            simulation
                .run(3.0, 1e-3, |_, x| {
                    states.push(x.map(f64::to_bits));
                    Ok(())
                })
                .expect("3 s");
            (states, simulation.statistics().rhs_evaluations)
        };
        let (avx, evaluations) = run(true);
        let (portable, _) = run(false);
        assert!(
            evaluations > 100_000,
            "{evaluations}: not the flange hunting"
        );
        assert_eq!(avx.len(), portable.len());
        let first = avx.iter().zip(&portable).position(|(a, b)| a != b);
        assert_eq!(first, None, "the runs part at sample {first:?}");
    }
}
