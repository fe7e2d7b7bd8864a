//! The wagon on a curved and canted track (`docs/track.md`, eq. (T10)–(T12)): the car
//! body in the track-following frame at its own distance s_c, the bogies at s_c ± l, and
//! the car body's motion at each bogie taken into that bogie's track system for the
//! secondary suspension.

use crate::bogie::car_body_port::{CarBodyLoads, CarBodyMotion};
use crate::bogie::params::Parameters;
use crate::bogie::speed::SpeedProfile;
use crate::bogie::track_following::TrackFollowing;
use crate::support::figure::Figure;
use crate::track::TrackPoint;

use super::car_body::{
    accelerations, advance_under, motion_at, BogiePosition, CarBodyParameters, CAR_BODY_STATES,
};

/// The height above the rails of a bogie's secondary suspension, where the car body's
/// motion is handed over: r0 + h1 + h2 (the frame's centre of mass h1 above the
/// wheelsets' centres, the suspension h2 above that).
pub fn suspension_height(bogie: &Parameters) -> f64 {
    bogie.r0 + bogie.h1 + bogie.h2
}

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
    /// `speed`; `height` is the secondary suspension's above the rails
    /// ([`suspension_height`]).
    pub fn at(
        track: &TrackFollowing,
        speed: &SpeedProfile,
        time: f64,
        v: f64,
        car_body: &CarBodyParameters,
        height: f64,
    ) -> Self {
        let s = track.distance_at(speed, time);
        let alignment = &track.alignment;
        let point = alignment.at(s);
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

    /// The frame of reference's accelerations of the car body's centre of mass (eq.
    /// (T1)–(T3)), in the order of [`accelerations`]: ÿ, z̈, ψ̈, φ̈, θ̈; the vertical and
    /// the pitch are zero.
    pub fn frame_accelerations(&self, g: f64) -> [f64; 5] {
        let p = &self.point;
        [
            -(self.speed * self.speed * p.curvature - g * p.cant),
            0.0,
            -(self.acceleration * p.curvature + self.speed * self.speed * p.curvature_rate),
            -(self.acceleration * p.cant_rate),
            0.0,
        ]
    }

    /// Adds the frame of reference's accelerations to the car body's
    /// ([`Self::frame_accelerations`]): lateral, yaw and roll.
    pub fn add_frame_accelerations(&self, g: f64, dx: &mut [f64; CAR_BODY_STATES]) {
        let [lateral, _, yaw, roll, _] = self.frame_accelerations(g);
        // x + (−y) is x − y to the bit: the wagon's right-hand side is unchanged.
        dx[1] += lateral;
        dx[5] += yaw;
        dx[7] += roll;
    }
}

/// The car body on a track when it is stepped on its own, as the co-simulation's car
/// body and `CarBody.fmu` step it: its terms from its own distance along the track and
/// its own copy of the speed, the bogies' states being the other parts'.
#[derive(Debug, Clone, PartialEq)]
pub struct CarBodyOnTrack {
    /// The track of the car body's centre (the bogies at ±l on it).
    pub track: TrackFollowing,
    pub speed: SpeedProfile,
    /// The bogies' [`suspension_height`] \[m\].
    pub height: f64,
    /// \[m/s²\].
    pub g: f64,
}

impl CarBodyOnTrack {
    /// The track's terms at `time`; the speed there must be finite and > 0, as the
    /// bogies' model needs it.
    pub fn terms(&self, time: f64, car_body: &CarBodyParameters) -> Result<CarBodyTrack, String> {
        let v = self.speed.at(time);
        if !(v > 0.0 && v.is_finite()) {
            return Err(format!(
                "the speed V = {} m/s at t = {} s: the car body on a track runs at V > 0, as the \
                 bogies do",
                Figure(v),
                Figure(time)
            ));
        }
        Ok(CarBodyTrack::at(
            &self.track,
            &self.speed,
            time,
            v,
            car_body,
            self.height,
        ))
    }

    /// Changes the speed from `now` on; the distance run so far is the old speed's
    /// (as [`crate::simulation::Simulation::set_speed`] does for a bogie).
    pub fn set_speed(&mut self, speed: SpeedProfile, now: f64) {
        if self.speed == speed {
            return;
        }
        self.track.origin_distance = self.track.distance_at(&self.speed, now);
        self.track.origin_time = now;
        self.speed = speed;
    }

    /// The car body's motion at each bogie (by [`BogiePosition::index`]) in that bogie's
    /// track system, at `time` in the state `x`.
    pub fn motion_at_bogies(
        &self,
        car_body: &CarBodyParameters,
        x: &[f64; CAR_BODY_STATES],
        time: f64,
    ) -> Result<[CarBodyMotion; 2], String> {
        let terms = self.terms(time, car_body)?;
        Ok(BogiePosition::BOTH
            .map(|position| terms.motion_at_bogie(motion_at(car_body, x, position), position)))
    }

    /// Advances the car body from `now` to `target` under the bogies' loads, linear over
    /// the step (`loads + rates·τ`), and the frame of reference's accelerations (eq.
    /// (V27) with them added). Those are linear in s between the alignment's corners,
    /// where κ' and φ_t' jump: the step is cut at each corner the centre crosses, and on
    /// each piece they are taken linear through their values at its quarter points, so
    /// that at a constant speed the whole step is exact.
    pub fn advance(
        &self,
        car_body: &CarBodyParameters,
        x: &mut [f64; CAR_BODY_STATES],
        loads: &[CarBodyLoads; 2],
        rates: &[CarBodyLoads; 2],
        now: f64,
        target: f64,
    ) -> Result<(), String> {
        let a_loads = accelerations(car_body, loads);
        let a_dot = accelerations(car_body, rates);
        let from = self.track.distance_at(&self.speed, now);
        let to = self.track.distance_at(&self.speed, target);
        let mut cuts = self
            .track
            .alignment
            .corners()
            .iter()
            .map(|c| c[0])
            .filter(|&s| from < s && s < to)
            .map(|s| self.time_at_distance(s, now, target));
        let mut start = now;
        loop {
            let end = cuts.next().unwrap_or(target);
            let h = end - start;
            if h > 0.0 {
                let quarter = self.terms(start + 0.25 * h, car_body)?;
                let three_quarters = self.terms(start + 0.75 * h, car_body)?;
                let (q1, q3) = (
                    quarter.frame_accelerations(self.g),
                    three_quarters.frame_accelerations(self.g),
                );
                let mut a = [0.0; 5];
                let mut rate = a_dot;
                for k in 0..5 {
                    let slope = (q3[k] - q1[k]) / (0.5 * h);
                    a[k] = a_loads[k] + a_dot[k] * (start - now) + q1[k] - 0.25 * h * slope;
                    rate[k] += slope;
                }
                advance_under(x, &a, &rate, h);
            }
            if end >= target {
                return Ok(());
            }
            start = end;
        }
    }

    /// The time between `now` and `target` at which the centre is at `s` (between its
    /// distances then): the speed is > 0 there, so the distance rises monotonically;
    /// bisection to the last bit.
    fn time_at_distance(&self, s: f64, now: f64, target: f64) -> f64 {
        let (mut low, mut high) = (now, target);
        for _ in 0..128 {
            let middle = 0.5 * (low + high);
            if middle <= low || middle >= high {
                break;
            }
            if self.track.distance_at(&self.speed, middle) < s {
                low = middle;
            } else {
                high = middle;
            }
        }
        high
    }
}

#[cfg(test)]
mod tests {
    use std::sync::Arc;

    use super::*;
    use crate::integrator::{Integrator, IntegratorOptions, Method, OdeSystem, Solver};
    use crate::track::{Alignment, Section};

    /// The car body on a straight of 5 m, a transition of 40 m and a 600 m curve with
    /// 0.1 rad of cant, its centre at s = 3 m at t = 0, at 30 m/s.
    fn on_the_track(speed: SpeedProfile) -> CarBodyOnTrack {
        let alignment = Alignment::new(
            &[
                Section::Straight { length: 5.0 },
                Section::Transition { length: 40.0 },
                Section::Curve {
                    length: 500.0,
                    radius: 600.0,
                    cant: 0.1,
                },
            ],
            2.0,
        )
        .expect("a valid track");
        CarBodyOnTrack {
            track: TrackFollowing {
                alignment: Arc::new(alignment),
                origin_distance: 3.0,
                origin_time: 0.0,
                car_body_share: false,
                rails: None,
            },
            speed,
            height: suspension_height(&Parameters::default()),
            g: 9.81,
        }
    }

    /// The car body's equations with the frame's accelerations, as the wagon's
    /// right-hand side has them (eq. (V17)–(V22), (T1)–(T3)), under loads linear in time.
    struct Driven {
        on_track: CarBodyOnTrack,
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
                let (l, r) = (l.values(), r.values());
                CarBodyLoads::from_values(std::array::from_fn(|k| l[k] + r[k] * t))
            };
            let loads = [
                at(&self.loads[0], &self.rates[0]),
                at(&self.loads[1], &self.rates[1]),
            ];
            super::super::car_body::derivatives(&self.p, x, &loads, dx);
            self.on_track
                .terms(t, &self.p)?
                .add_frame_accelerations(self.on_track.g, dx);
            Ok(())
        }
    }

    /// Over steps that cross the transition's start (at 1/15 s) and its end, the car
    /// body's closed form on a track ends where DOPRI5 at rtol 1e-13 on the wagon's
    /// equations of the car body does: the jumps of κ' and φ_t' within a step are
    /// integrated exactly; and the steps are not trivial, the frame's accelerations move
    /// the body by far more than the tolerance.
    #[test]
    fn the_closed_form_on_a_track_solves_the_equations() {
        let p = CarBodyParameters::default();
        let driven = Driven {
            on_track: on_the_track(SpeedProfile::constant(30.0)),
            p,
            loads: [
                CarBodyLoads::from_values([1e3, -2e3, 5e2, -1e3]),
                CarBodyLoads::from_values([-7e2, 4e3, -1e2, 6e2]),
            ],
            rates: [
                CarBodyLoads::from_values([-2e3, 1e3, 3e2, 2e2]),
                CarBodyLoads::from_values([5e2, -6e3, 4e2, -1e2]),
            ],
        };
        let x0 = [0.0; CAR_BODY_STATES];
        for (now, target) in [(0.0, 0.1), (1.3, 1.45)] {
            let mut closed = x0;
            driven
                .on_track
                .advance(&p, &mut closed, &driven.loads, &driven.rates, now, target)
                .unwrap();
            let options = IntegratorOptions {
                rtol: 1e-13,
                atol: 1e-17,
                ..IntegratorOptions::default()
            };
            let mut solver = Solver::new(Method::Dopri5, options);
            // The closed form's loads are linear from `now`, the system's from t = 0.
            let from_now = Driven {
                on_track: driven.on_track.clone(),
                p,
                loads: std::array::from_fn(|i| {
                    let (l, r) = (driven.loads[i].values(), driven.rates[i].values());
                    CarBodyLoads::from_values(std::array::from_fn(|k| l[k] - r[k] * now))
                }),
                rates: driven.rates,
            };
            solver.start(&from_now, now, &x0).unwrap();
            while solver.time() < target {
                solver.step(&from_now, target).unwrap();
            }
            let crossed = driven
                .on_track
                .track
                .distance_at(&driven.on_track.speed, now)
                < 5.0
                || driven
                    .on_track
                    .track
                    .distance_at(&driven.on_track.speed, target)
                    > 45.0;
            assert!(crossed, "the step from {now} s crosses a corner");
            for (k, (a, b)) in closed.iter().zip(solver.state()).enumerate() {
                // At rtol 1e-12 DOPRI5's own error across the jump was 1e-12 in 2e-4; taking the
                // accelerations linear across it instead errs by 1e-7.
                assert!(
                    (a - b).abs() <= 1e-13 + 1e-9 * a.abs(),
                    "from {now} s, {}: closed form {a:e}, DOPRI5 {b:e}",
                    super::super::car_body::CAR_BODY_STATE_NAMES[k]
                );
            }
            // The frame's accelerations alone: the yaw from V² κ' is not zero.
            assert!(closed[4].abs() > 1e-6, "{closed:?}");
        }
    }
}
