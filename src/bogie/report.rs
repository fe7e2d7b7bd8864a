//! What the engine reports at an output time: speed, the 26 states, per wheel the
//! contact quantities of the issue's Names list, and the secondary suspension's loads on
//! the car body. Names are shared by the CSV writer and the FMU.

use crate::bogie::car_body_port::{CarBodyLoads, CarBodyMotion};
use crate::bogie::contact::WheelContact;
use crate::bogie::model::{Bogie, ModelError};
use crate::bogie::state::{state_names, Body, STATES};
use crate::table::Side;

/// Quantities reported per wheel, in output order.
pub const WHEEL_QUANTITIES: [&str; 15] = [
    "N_x", "N_y", "N_z", "F_x", "F_y", "F_z", "qpen", "xi_x", "xi_y", "xi_sp", "delta", "r", "Y",
    "Q", "Y_over_Q",
];

/// Number of reported quantities (everything but time).
pub const QUANTITY_COUNT: usize =
    1 + STATES + 4 * WHEEL_QUANTITIES.len() + 2 + CarBodyLoads::NAMES.len();

/// Where the wheel contacts' quantities lie among the reported ones (after V and the
/// states: every wheel's, then the two Σ Y): the part of a report that costs most.
pub const CONTACT_QUANTITIES: std::ops::Range<usize> =
    1 + STATES..1 + STATES + 4 * WHEEL_QUANTITIES.len() + 2;

/// One wheel's reported contact quantities.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct WheelReport {
    /// Normal force, track system \[N\].
    pub normal: [f64; 3],
    /// Creep force, track system \[N\].
    pub creep: [f64; 3],
    /// Penetration \[m\].
    pub qpen: f64,
    pub xi_x: f64,
    pub xi_y: f64,
    /// Spin creepage [1/m].
    pub xi_sp: f64,
    /// Contact angle, signed \[rad\].
    pub delta: f64,
    /// Rolling radius \[m\].
    pub r: f64,
    /// Lateral wheel/rail force Y = N_y + F_y \[N\].
    pub lateral: f64,
    /// Vertical wheel/rail force Q = N_z + F_z \[N\].
    pub vertical: f64,
    /// Y/Q; 0 when the wheel carries no load (Y and Q both vanish without contact).
    pub derailment_quotient: f64,
}

impl WheelReport {
    fn from_contact(c: &WheelContact) -> Self {
        let t = c.total();
        Self {
            normal: c.normal,
            creep: c.creep,
            qpen: c.penetration,
            xi_x: c.creepages.longitudinal,
            xi_y: c.creepages.lateral,
            xi_sp: c.creepages.spin,
            delta: c.geometry.delta,
            r: -c.geometry.rwz,
            lateral: t[1],
            vertical: t[2],
            derailment_quotient: if t[2] != 0.0 { t[1] / t[2] } else { 0.0 },
        }
    }

    fn values(&self) -> [f64; 15] {
        [
            self.normal[0],
            self.normal[1],
            self.normal[2],
            self.creep[0],
            self.creep[1],
            self.creep[2],
            self.qpen,
            self.xi_x,
            self.xi_y,
            self.xi_sp,
            self.delta,
            self.r,
            self.lateral,
            self.vertical,
            self.derailment_quotient,
        ]
    }
}

/// Everything reported at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Snapshot {
    pub time: f64,
    pub speed: f64,
    pub state: [f64; STATES],
    /// `wheels[w][s]`: wheelset w (front, rear), side s (left, right). With the contact
    /// forces switched off every quantity is zero.
    pub wheels: [[WheelReport; 2]; 2],
    /// Total lateral wheel/rail force per wheelset, Σ Y \[N\].
    pub sum_y: [f64; 2],
    /// What the secondary suspension exerts on the car body.
    pub car_body: CarBodyLoads,
}

impl Snapshot {
    /// Evaluates the report of `bogie` at (t, x).
    pub fn evaluate(bogie: &Bogie, time: f64, x: &[f64; STATES]) -> Result<Self, ModelError> {
        Self::evaluate_with(bogie, time, x, &bogie.car_body().at(time))
    }

    /// Evaluates the report of `bogie` at (t, x) with the car body at `car_body` (a
    /// bogie of the whole wagon).
    pub fn evaluate_with(
        bogie: &Bogie,
        time: f64,
        x: &[f64; STATES],
        car_body: &CarBodyMotion,
    ) -> Result<Self, ModelError> {
        let mut snapshot = Self::without_contacts(bogie, time, x, car_body)?;
        let speed = snapshot.speed;
        let track = bogie.track_terms(time)?;
        let (wheels, sum_y) = (&mut snapshot.wheels, &mut snapshot.sum_y);
        for (w, wheelset) in Body::WHEELSETS.into_iter().enumerate() {
            if let Some(contacts) = bogie.wheelset_contacts(wheelset, x, speed, track.as_ref())? {
                for (s, c) in contacts.iter().enumerate() {
                    wheels[w][s] = WheelReport::from_contact(c);
                }
                sum_y[w] = wheels[w][0].lateral + wheels[w][1].lateral;
            }
        }
        Ok(snapshot)
    }

    /// The report without its wheel contacts (every one of their quantities zero, as
    /// with the contact forces off): speed, states and the loads on the car body, for a
    /// master that reads no contact quantity.
    pub fn without_contacts(
        bogie: &Bogie,
        time: f64,
        x: &[f64; STATES],
        car_body: &CarBodyMotion,
    ) -> Result<Self, ModelError> {
        Ok(Self {
            time,
            speed: bogie.speed_at(time)?,
            state: *x,
            wheels: [[WheelReport::default(); 2]; 2],
            sum_y: [0.0; 2],
            car_body: bogie.car_body_loads_at(x, car_body),
        })
    }

    /// The report of one wheel.
    pub fn wheel(&self, wheelset: Body, side: Side) -> &WheelReport {
        let w = if wheelset == Body::Rear { 1 } else { 0 };
        let s = if side == Side::Right { 1 } else { 0 };
        &self.wheels[w][s]
    }

    /// All quantities in the order of [`quantity_names`].
    pub fn values(&self) -> [f64; QUANTITY_COUNT] {
        let mut out = [0.0; QUANTITY_COUNT];
        out[0] = self.speed;
        out[1..1 + STATES].copy_from_slice(&self.state);
        let mut k = 1 + STATES;
        for wheelset in &self.wheels {
            for wheel in wheelset {
                out[k..k + WHEEL_QUANTITIES.len()].copy_from_slice(&wheel.values());
                k += WHEEL_QUANTITIES.len();
            }
        }
        out[k] = self.sum_y[0];
        out[k + 1] = self.sum_y[1];
        out[k + 2..].copy_from_slice(&self.car_body.values());
        out
    }
}

/// Names of the reported quantities (without `time`): `V`, the states, then per wheel
/// `front.left.N_x` …, then `front.sum_Y`, `rear.sum_Y`, then the loads on the car body
/// `car_body.F_y`, `car_body.F_z`, `car_body.M_z`, `car_body.M_x`.
pub fn quantity_names() -> Vec<String> {
    let mut names = vec!["V".to_string()];
    names.extend(state_names());
    for wheelset in Body::WHEELSETS {
        for side in Side::BOTH {
            for q in WHEEL_QUANTITIES {
                names.push(format!("{}.{}.{q}", wheelset.name(), side.name()));
            }
        }
    }
    for wheelset in Body::WHEELSETS {
        names.push(format!("{}.sum_Y", wheelset.name()));
    }
    names.extend(CarBodyLoads::NAMES.iter().map(|n| format!("car_body.{n}")));
    names
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The contact range holds every wheel quantity and the two Σ Y, and nothing else:
    /// a report without contacts differs from the full one only there.
    #[test]
    fn the_contact_quantities_are_the_wheels_and_their_sums() {
        let names = quantity_names();
        for (k, name) in names.iter().enumerate() {
            let per_wheel = ["front.left.", "front.right.", "rear.left.", "rear.right."]
                .iter()
                .any(|w| name.starts_with(w));
            let sum = name.ends_with(".sum_Y");
            assert_eq!(CONTACT_QUANTITIES.contains(&k), per_wheel || sum, "{name}");
        }
    }

    #[test]
    fn names_match_the_value_layout() {
        let names = quantity_names();
        assert_eq!(names.len(), QUANTITY_COUNT);
        assert_eq!(names[0], "V");
        assert_eq!(names[1], "front.y");
        assert_eq!(names[1 + STATES], "front.left.N_x");
        assert_eq!(names[1 + STATES + 15], "front.right.N_x");
        assert_eq!(names[QUANTITY_COUNT - 7], "rear.right.Y_over_Q");
        assert_eq!(names[QUANTITY_COUNT - 5], "rear.sum_Y");
        assert_eq!(names[QUANTITY_COUNT - 4], "car_body.F_y");
        assert_eq!(names[QUANTITY_COUNT - 1], "car_body.M_x");
        let mut sorted = names.clone();
        sorted.sort();
        sorted.dedup();
        assert_eq!(sorted.len(), names.len(), "names are unique");
    }
}
