//! The wagon on a curved and canted track (`docs/track.md`, eq. (T10)–(T12)): the car
//! body in the track-following frame at its own distance s_c, the bogies at s_c ± l, and
//! the car body's motion at each bogie taken into that bogie's track system for the
//! secondary suspension.

use crate::bogie::car_body_port::CarBodyMotion;
use crate::bogie::params::Parameters;
use crate::bogie::speed::SpeedProfile;
use crate::bogie::track_following::TrackFollowing;
use crate::track::TrackPoint;

use super::car_body::{BogiePosition, CarBodyParameters, CAR_BODY_STATES};

/// The bogies' tracks of a car body on `track`: the same alignment, their frames at
/// s_c ± l, the car body's share not theirs (it has its own equations).
pub fn bogie_track(track: &TrackFollowing, position: BogiePosition, l: f64) -> TrackFollowing {
    TrackFollowing {
        origin_distance: track.origin_distance + position.sign() * l,
        car_body_share: false,
        ..track.clone()
    }
}

/// The track's terms of the car body at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CarBodyTrack {
    /// The alignment at the car body's centre, s_c.
    pub point: TrackPoint,
    /// At each bogie ([`BogiePosition::index`]): what to add to the car body's motion
    /// there to have it in the bogie's track system, in [`CarBodyMotion`]'s order.
    pub at_bogies: [[f64; 8]; 2],
    speed: f64,
    acceleration: f64,
}

impl CarBodyTrack {
    /// The terms at `time` for the car body on `track` at speed `v` (checked) of
    /// `speed`; `bogie` gives the secondary suspension's height above the rails,
    /// r0 + h1 + h2 (the frame's centre of mass h1 above the wheelsets' centres).
    pub fn at(
        track: &TrackFollowing,
        speed: &SpeedProfile,
        time: f64,
        v: f64,
        car_body: &CarBodyParameters,
        bogie: &Parameters,
    ) -> Self {
        let s = track.distance_at(speed, time);
        let alignment = &track.alignment;
        let point = alignment.at(s);
        let height = bogie.r0 + bogie.h1 + bogie.h2;
        let at_bogies = BogiePosition::BOTH.map(|position| {
            let d = position.sign() * car_body.l;
            let there = alignment.at(s + d);
            let chord = alignment.chord(s, d);
            let roll = there.cant - point.cant;
            // (T11): d/dt at a fixed d is V ∂/∂s; ∂e/∂s = Δθ − d κ(s_c).
            let offset_rate = v * (chord.heading - d * point.curvature);
            let heading_rate = v * (there.curvature - point.curvature);
            let roll_rate = v * (there.cant_rate - point.cant_rate);
            [
                -chord.offset + height * roll,
                -offset_rate + height * roll_rate,
                0.0,
                0.0,
                -chord.heading,
                -heading_rate,
                -roll,
                -roll_rate,
            ]
        });
        Self {
            point,
            at_bogies,
            speed: v,
            acceleration: speed.rate_at(time),
        }
    }

    /// The car body's motion at the bogie in `position` in that bogie's track system.
    pub fn motion_at_bogie(&self, motion: CarBodyMotion, position: BogiePosition) -> CarBodyMotion {
        let mut m = motion;
        for (value, offset) in m.0.iter_mut().zip(&self.at_bogies[position.index()]) {
            *value += offset;
        }
        m
    }

    /// Adds the frame of reference's accelerations to the car body's (eq. (T1)–(T3) for
    /// its centre of mass): lateral, yaw and roll.
    pub fn add_frame_accelerations(&self, g: f64, dx: &mut [f64; CAR_BODY_STATES]) {
        let p = &self.point;
        dx[1] -= self.speed * self.speed * p.curvature - g * p.cant;
        dx[5] -= self.acceleration * p.curvature + self.speed * self.speed * p.curvature_rate;
        dx[7] -= self.acceleration * p.cant_rate;
    }
}
