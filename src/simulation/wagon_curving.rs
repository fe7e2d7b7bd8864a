//! The wagon's steady curving state (`docs/track.md`, "Quasi-static curving"): its 62
//! states at which, with every velocity zero, every acceleration vanishes on the track
//! frozen at a time, as the bogie's (`simulation::curving`), and found the same three
//! ways in turn: Newton's method on the wagon from a start built of its parts (each
//! bogie's own steady curving state on its track, carrying its share of the car body's
//! centrifugal load as a bogie alone does, and the car body's positions in balance on
//! those bogies); where flange contact defeats it, Newton's method along the curve's
//! continuation from the straight; where that fails, the motion let settle on the same
//! curve and Newton's method finishing from there.

use crate::bogie::equilibrium::{wheelset_position, Newton};
use crate::bogie::model::Bogie;
use crate::bogie::state::{position_index, velocity_index, Body, Coordinate, STATES};
use crate::bogie::track_following::TrackFollowing;
use crate::integrator::{IntegratorOptions, Method};
use crate::simulation::curving::{frozen_track, steady_curving, SettlingWatch, SETTLING_TIME};
use crate::simulation::initial_state;
use crate::simulation::wagon::WagonSimulation;
use crate::support::figure::Figure;
use crate::vehicle::wagon::{bogie_offset, Wagon, CAR_BODY_OFFSET, WAGON_STATES};
use crate::vehicle::BogiePosition;

/// The car body's unknowns: its five positions (y, z, ψ, φ, θ), each with its rate.
fn car_body_unknowns() -> impl Iterator<Item = (usize, usize)> {
    (0..5).map(|k| (CAR_BODY_OFFSET + 2 * k, CAR_BODY_OFFSET + 2 * k + 1))
}

/// The steady curving state of `wagon` on its track at `time`. Its errors say which
/// part failed and why.
pub fn wagon_curving_state(wagon: &Wagon, time: f64) -> Result<[f64; WAGON_STATES], String> {
    let Some(track) = wagon.track() else {
        return Err("the wagon's curving state needs a track".to_string());
    };
    let mut x = [0.0; WAGON_STATES];
    let mut unknowns = Vec::new();
    let mut without_own = Vec::new();
    for position in BogiePosition::BOTH {
        let bogie = wagon.bogie(position);
        let failed = |e: &dyn std::fmt::Display| format!("the {position} bogie: {e}");
        let alone = bogie_alone(wagon, position).map_err(|e| failed(&e))?;
        let centred = initial_state(&alone, &[]).map_err(|e| failed(&e))?;
        // A bogie alone may hunt where the wagon does not (under the fixed car body its
        // v_H may lie far lower): its centred state is its part of the start then.
        let start = steady_curving(&alone, time, &centred).unwrap_or_else(|_| {
            without_own.push(position.to_string());
            centred
        });
        let offset = bogie_offset(position);
        x[offset..offset + STATES].copy_from_slice(&start);
        let free = Body::ALL
            .into_iter()
            .filter(|b| !bogie.options().is_fixed(*b));
        for body in free {
            for c in Coordinate::ALL {
                unknowns.push((
                    offset + position_index(body, c),
                    offset + velocity_index(body, c),
                ));
            }
            if let Some(spin) = body.spin_index() {
                unknowns.push((offset + spin, offset + spin));
            }
        }
    }
    let failed = |e: &dyn std::fmt::Display| {
        format!(
            "the wagon's curving state on the track at {} m: {e}",
            Figure(track.distance_at(wagon.bogie(BogiePosition::Leading).speed(), time))
        )
    };
    // The car body on those bogies: its equations are linear in its positions, and no
    // contact is on its way, so a Newton step without a stride finds it.
    let car_body: Vec<(usize, usize)> = car_body_unknowns().collect();
    let free = Newton {
        iterations: 20,
        stride: None,
        strided: |i| i < CAR_BODY_OFFSET && wheelset_position(i),
    };
    x = free
        .solve_system(&rhs_of(wagon, time), x, &car_body)
        .map_err(|e| failed(&e))?;
    unknowns.extend(car_body);
    let newton = Newton {
        iterations: 100,
        stride: Some(1e-3),
        strided: |i| i < CAR_BODY_OFFSET && wheelset_position(i),
    };
    let first = match newton.solve_system(&rhs_of(wagon, time), x, &unknowns) {
        Ok(state) => return Ok(state),
        Err(e) if without_own.is_empty() => e.to_string(),
        Err(e) if without_own.len() == 1 => format!(
            "{e} (from the {} bogie's centred state: it has no curving state alone)",
            without_own[0]
        ),
        Err(e) => {
            format!("{e} (from both bogies' centred states: neither has a curving state alone)")
        }
    };
    let not_on_one_curve = || {
        failed(&format!(
            "{first}; the wagon is not on one constant curve at t = {} s (a transition or a \
             section's end lies under it), where a steady curving state would exist",
            Figure(time)
        ))
    };
    let Some(frozen) = frozen_curve(wagon, time, 1.0) else {
        return Err(not_on_one_curve());
    };
    // Along the continuation from the straight's rest: each step's state the next one's
    // start, the step halved where Newton's method fails.
    let (mut state, mut lambda, mut step) = ([0.0; WAGON_STATES], 0.0, 0.125);
    for position in BogiePosition::BOTH {
        let offset = bogie_offset(position);
        let centred = initial_state(wagon.bogie(position), &[]).map_err(|e| failed(&e))?;
        state[offset..offset + STATES].copy_from_slice(&centred);
    }
    while lambda < 1.0 {
        let next = f64::min(1.0, lambda + step);
        let Some(scaled) = frozen_curve(wagon, time, next) else {
            return Err(not_on_one_curve());
        };
        let solved = newton.solve_system(&rhs_of(&scaled, time), state, &unknowns);
        match solved {
            Ok(s) => {
                (state, lambda) = (s, next);
                step = f64::min(2.0 * step, 0.25);
            }
            Err(_) if step > 1e-3 => step *= 0.5,
            Err(_) => break,
        }
    }
    if lambda == 1.0 {
        return Ok(state);
    }
    let reached = || {
        format!(
            "{first}; along the continuation from the straight the curve's scale reached \
             only {} of 1",
            Figure(lambda)
        )
    };
    // The motion settles from the continuation's last state, the steady state of a
    // curve a little milder, where it got that far, else from the parts' start.
    let from = if lambda > 0.0 { &state } else { &x };
    let (end, unsettled) =
        settle(frozen, from, time).map_err(|e| failed(&format!("{}; {e}", reached())))?;
    // The motion of a wagon that rides a flange in the table's contact jumps may keep
    // oscillating by micrometres about its curving state: Newton's method finishes from
    // its end whether it settled or not, and only a failure there is the wagon hunting.
    newton
        .solve_system(&rhs_of(wagon, time), end, &unknowns)
        .map_err(|e| match unsettled {
            None => failed(&format!("from the settled motion: {e}")),
            Some(largest) => failed(&format!(
                "{}; none found, and the motion did not settle within {} s on this curve \
                 (largest velocity {} at the end; from there: {e}): the wagon hunts at this \
                 speed here, it has no steady curving state",
                reached(),
                Figure(SETTLING_TIME),
                Figure(largest)
            )),
        })
}

/// The bogie at `position` of `wagon` on its own track, under the spec's fixed car body:
/// on a track carrying its half of the car body's unbalanced load, the load the car body
/// in balance puts on its frame through the secondary suspension.
pub fn bogie_alone(wagon: &Wagon, position: BogiePosition) -> Result<Bogie, String> {
    let bogie = wagon.bogie(position);
    let mut alone = bogie.clone();
    let own = bogie.track().map(|t| TrackFollowing {
        car_body_share: true,
        ..t.clone()
    });
    alone.set_track(own).map_err(|e| e.to_string())?;
    Ok(alone)
}

/// The wagon's right-hand side at `time`, its bogies' errors the model's.
fn rhs_of(
    wagon: &Wagon,
    time: f64,
) -> impl Fn(
    &[f64; WAGON_STATES],
    &mut [f64; WAGON_STATES],
) -> Result<(), crate::bogie::model::ModelError>
       + '_ {
    move |s, dx| wagon.derivatives(time, s, dx).map_err(|e| e.error)
}

/// `wagon` on a constant curve that goes on for ever, the one it is on at `time`, its
/// curvature and cant scaled by `scale`; `None` when its bodies (the car body, the
/// frames and the wheelsets) are not all on one constant curve or one straight.
fn frozen_curve(wagon: &Wagon, time: f64, scale: f64) -> Option<Wagon> {
    let car_body = wagon.car_body_track(time).ok()??.point;
    for position in BogiePosition::BOTH {
        let terms = wagon.bogie(position).track_terms(time).ok()??;
        let points = [terms.frame, terms.wheelsets[0], terms.wheelsets[1]];
        let constant = points.iter().all(|p| {
            p.curvature == car_body.curvature
                && p.cant == car_body.cant
                && p.curvature_rate == 0.0
                && p.cant_rate == 0.0
        });
        if !constant {
            return None;
        }
    }
    if car_body.curvature_rate != 0.0 || car_body.cant_rate != 0.0 {
        return None;
    }
    let wheelbase = 2.0 * wagon.bogie(BogiePosition::Leading).params().b;
    let track = frozen_track(wagon.track()?, &car_body, scale, wheelbase)?;
    let mut frozen = wagon.clone();
    frozen.set_track(Some(track)).ok()?;
    Some(frozen)
}

/// Integrates `wagon` from `x` at `time` until it has settled ([`SettlingWatch`]), as
/// the bogie's settling does, or for [`SETTLING_TIME`]: the state at the end, and where
/// it did not settle the largest velocity there.
fn settle(
    wagon: Wagon,
    x: &[f64; WAGON_STATES],
    time: f64,
) -> Result<([f64; WAGON_STATES], Option<f64>), String> {
    let options = IntegratorOptions {
        rtol: 1e-9,
        atol: 1e-9,
        ..IntegratorOptions::default()
    };
    let mut simulation = WagonSimulation::new(wagon, *x, time, Method::default(), options)
        .map_err(|e| format!("while the motion settled: {e}"))?;
    let largest = |x: &[f64; WAGON_STATES]| {
        let bogies = BogiePosition::BOTH.into_iter().flat_map(|p| {
            Body::ALL
                .into_iter()
                .flat_map(move |b| Coordinate::ALL.map(|c| bogie_offset(p) + velocity_index(b, c)))
        });
        bogies
            .chain(car_body_unknowns().map(|(_, rate)| rate))
            .map(|k| x[k].abs())
            .fold(0.0f64, f64::max)
    };
    let mut watch = SettlingWatch::from(time);
    let result = simulation.run(time + SETTLING_TIME, 0.1, |t, x| {
        watch.sample(t, largest(x))
    });
    match result {
        Err(crate::simulation::wagon::WagonRunError::Stopped { .. }) => {
            Ok((*simulation.state(), None))
        }
        Ok(()) => Ok((*simulation.state(), Some(watch.last))),
        Err(e) => Err(format!("none found, and while the motion settled {e}")),
    }
}
