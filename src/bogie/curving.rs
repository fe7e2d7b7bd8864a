//! The quasi-static curving state as a report (`docs/track.md`, "Quasi-static curving"):
//! each wheelset's lateral offset, yaw and angle of attack, each wheel's Y, Q, Y/Q and
//! contact angle, and whether it runs on its flange.

use std::fmt;

use crate::bogie::model::{Bogie, ModelError};
use crate::bogie::report::Snapshot;
use crate::bogie::state::{position_index, Body, Coordinate, STATES};
use crate::support::figure::Rounded;
use crate::table::Side;

/// A wheel in contact on its flange: its contact angle beyond this share of the table's
/// steepest (the flange flank, 70° for S1002 on UIC60, whose tread is below 10°).
pub const FLANGE_SHARE: f64 = 0.5;

/// One wheel in the curving state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CurvingWheel {
    /// Y, Q \[N\].
    pub lateral: f64,
    pub vertical: f64,
    pub derailment_quotient: f64,
    /// Contact angle δ, signed \[rad\].
    pub contact_angle: f64,
    pub on_flange: bool,
}

/// The bogie's curving state, as a report.
#[derive(Debug, Clone, PartialEq)]
pub struct CurvingReport {
    pub speed: f64,
    /// κ, φ_t at the frame.
    pub curvature: f64,
    pub cant: f64,
    /// V² κ − g φ_t at the frame \[m/s²\].
    pub unbalanced_acceleration: f64,
    /// [front, rear, frame]: lateral offset y \[m\] and yaw ψ against the track \[rad\].
    pub offsets: [[f64; 2]; 3],
    /// Each wheelset's angle of attack \[rad\]: its yaw against the track tangent,
    /// positive when its leading side points towards the outer rail (−ψ sign κ).
    pub angles_of_attack: [f64; 2],
    /// `wheels[w][s]`: wheelset w (front, rear), side s (left, right).
    pub wheels: [[CurvingWheel; 2]; 2],
    pub sum_y: [f64; 2],
}

impl CurvingReport {
    /// The report of `bogie` at (time, x).
    pub fn evaluate(bogie: &Bogie, time: f64, x: &[f64; STATES]) -> Result<Self, ModelError> {
        let snapshot = Snapshot::evaluate(bogie, time, x)?;
        let terms = bogie.track_terms(time)?;
        let (curvature, cant, unbalanced) = match &terms {
            Some(t) => (
                t.frame.curvature,
                t.frame.cant,
                t.unbalanced_acceleration(&t.frame, bogie.params().g),
            ),
            None => (0.0, 0.0, 0.0),
        };
        let flange = FLANGE_SHARE * bogie.table().steepest_contact_angle();
        let offsets = Body::ALL
            .map(|b| [Coordinate::Lateral, Coordinate::Yaw].map(|c| x[position_index(b, c)]));
        let wheels = [0, 1].map(|w| {
            [0, 1].map(|s| {
                let r = &snapshot.wheels[w][s];
                CurvingWheel {
                    lateral: r.lateral,
                    vertical: r.vertical,
                    derailment_quotient: r.derailment_quotient,
                    contact_angle: r.delta,
                    on_flange: r.delta.abs() > flange && r.vertical > 0.0,
                }
            })
        });
        let towards_outer = -curvature.signum();
        Ok(Self {
            speed: snapshot.speed,
            curvature,
            cant,
            unbalanced_acceleration: unbalanced,
            offsets,
            angles_of_attack: [0, 1].map(|w| towards_outer * offsets[w][1]),
            wheels,
            sum_y: snapshot.sum_y,
        })
    }
}

impl fmt::Display for CurvingReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let radius = if self.curvature == 0.0 {
            "straight".to_string()
        } else {
            format!("R = {} m", Rounded(1.0 / self.curvature, 1))
        };
        writeln!(
            f,
            "quasi-static curving at V = {} m/s, {radius}, cant {} rad: unbalanced lateral \
             acceleration {} m/s²",
            Rounded(self.speed, 3),
            Rounded(self.cant, 5),
            Rounded(self.unbalanced_acceleration, 4)
        )?;
        writeln!(f, "body    y [mm]   psi [mrad]  angle of attack [mrad]")?;
        for (k, body) in Body::ALL.into_iter().enumerate() {
            let [y, psi] = self.offsets[k];
            let attack = match body {
                Body::Frame => String::new(),
                _ => format!("{:>10.4}", self.angles_of_attack[k] * 1e3),
            };
            writeln!(
                f,
                "{:<6}{:>9.4}{:>12.4}  {attack}",
                body.name(),
                y * 1e3,
                psi * 1e3
            )?;
        }
        writeln!(
            f,
            "wheel          Y [kN]    Q [kN]     Y/Q   delta [deg]  contact"
        )?;
        for (w, wheelset) in Body::WHEELSETS.into_iter().enumerate() {
            for (s, side) in Side::BOTH.into_iter().enumerate() {
                let wheel = &self.wheels[w][s];
                writeln!(
                    f,
                    "{:<12}{:>9.3}{:>10.3}{:>8.4}{:>12.3}  {}",
                    format!("{} {}", wheelset.name(), side.name()),
                    wheel.lateral * 1e-3,
                    wheel.vertical * 1e-3,
                    wheel.derailment_quotient,
                    wheel.contact_angle.to_degrees(),
                    if wheel.on_flange { "flange" } else { "tread" }
                )?;
            }
        }
        write!(
            f,
            "sum Y: front {} kN, rear {} kN",
            Rounded(self.sum_y[0] * 1e-3, 3),
            Rounded(self.sum_y[1] * 1e-3, 3)
        )
    }
}
