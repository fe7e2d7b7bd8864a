//! The wagon's stability analysis on a constant curve (`docs/track.md`, "The analyses on
//! a curve"): its linear analysis about the wagon's curving state, and each bogie's v_C
//! from runs that start there; a right curve gives the left one's figures; bad curves
//! are refused, named.

mod common;

use std::sync::Arc;

use common::{project_table, reference_table};
use cooperrider_bogie::bogie::track_following::TrackFollowing;
use cooperrider_bogie::simulation::wagon_curving::wagon_curving_state;
use cooperrider_bogie::simulation::{WagonDisturbance, WagonSetup};
use cooperrider_bogie::stability::analysis::{StabilitySettings, CURVE_COLLAPSE};
use cooperrider_bogie::stability::wagon::wagon_critical_speed;
use cooperrider_bogie::stability::wagon_modes::hopf_speeds;
use cooperrider_bogie::track::Alignment;
use cooperrider_bogie::vehicle::wagon::CAR_BODY_OFFSET;
use cooperrider_bogie::vehicle::{BogiePosition, WAGON_STATES};
use cooperrider_bogie::{ContactTable, Disturbance, Parameters, SpeedProfile};

/// A constant curve from s = 0 on, turning left for `sign` 1 and right for −1, as
/// `--curve-radius` gives it; the leading bogie's front wheelset disturbed 1 mm
/// outwards-mirrored (+1 mm in the left curve, −1 mm in the right).
fn on_curve(sign: f64, radius: f64, cant: f64, speed: f64) -> WagonSetup {
    let alignment = Alignment::curve(
        0.0,
        0.0,
        sign * radius,
        sign * cant,
        2.0 * Parameters::default().b,
    )
    .expect("the curve");
    WagonSetup {
        speed: SpeedProfile::constant(speed),
        track: Some(TrackFollowing {
            alignment: Arc::new(alignment),
            origin_distance: 0.0,
            origin_time: 0.0,
            car_body_share: false,
            rails: None,
        }),
        disturbances: vec![WagonDisturbance {
            bogie: BogiePosition::Leading,
            disturbance: Disturbance {
                value: sign * 1e-3,
                ..Disturbance::DEFAULT
            },
        }],
        ..WagonSetup::default()
    }
}

fn settings() -> StabilitySettings {
    StabilitySettings {
        threads: 2,
        ..StabilitySettings::default()
    }
}

/// v_H of the wagon and of its bogie alone about their curving states: a right curve's
/// are the left one's (to the search's tolerance: the eigenvalues of the mirrored
/// Jacobian may round otherwise), and both lie far from the straight track's, since
/// about the curving state the wheelsets run off the centre.
#[test]
fn v_h_about_the_wagons_curving_state_is_a_right_curves_too() {
    let table = project_table();
    let s = settings();
    let speeds = |setup: &WagonSetup| {
        let (wagon, bogie) = hopf_speeds(&setup.wagon(table.clone()).expect("the wagon"), &s);
        (
            wagon.expect("the wagon's v_H").speed,
            bogie.expect("the bogie's v_H").speed,
        )
    };
    let left = speeds(&on_curve(1.0, 600.0, 0.0733, 40.0));
    let right = speeds(&on_curve(-1.0, 600.0, 0.0733, 40.0));
    assert!(
        (left.0 - right.0).abs() <= s.hopf_tolerance,
        "{left:?} {right:?}"
    );
    assert!(
        (left.1 - right.1).abs() <= s.hopf_tolerance,
        "{left:?} {right:?}"
    );
    let straight = speeds(&WagonSetup::default());
    assert!(
        (left.0 - straight.0).abs() > 10.0,
        "{left:?} against the straight's {straight:?}"
    );
    // The state linearised about is the wagon's curving state: its car body out of the
    // curve on its soft secondary springs, every acceleration zero.
    let setup = on_curve(1.0, 600.0, 0.0733, left.0);
    let wagon = setup.wagon(table.clone()).expect("the wagon");
    let x = wagon_curving_state(&wagon, 0.0).expect("the curving state at v_H");
    assert!(
        x[CAR_BODY_OFFSET] < -1e-2,
        "car body y {}",
        x[CAR_BODY_OFFSET]
    );
    let mut dx = [0.0; WAGON_STATES];
    wagon
        .derivatives(0.0, &x, &mut dx)
        .expect("the right-hand side");
    // The accelerations and the spins' rates: a bogie's odd states and its two spins,
    // the car body's odd states.
    let solved = |i: usize| {
        i >= CAR_BODY_OFFSET && (i - CAR_BODY_OFFSET) % 2 == 1
            || i < CAR_BODY_OFFSET && (i % 26 >= 24 || i % 2 == 1)
    };
    let largest = (0..WAGON_STATES)
        .filter(|&i| solved(i))
        .fold(0.0f64, |m, i| m.max(dx[i].abs()));
    assert!(largest < 1e-8, "largest acceleration {largest}");
}

/// Each bogie's v_C about the wagon's curving state on the reference table, 3000 m with
/// 110 mm of cant: the right curve's search is the left one's bit for bit (every run's
/// speed, verdict and amplitude), the bracket is the search's, the cycle at its top hunts
/// about the curving state's outward offset, and the motion at its foot has fallen below
/// half the top's amplitude.
#[test]
#[cfg_attr(
    not(reference_data),
    ignore = "needs the reference table in ../shared/data/reference/"
)]
fn v_c_about_the_wagons_curving_state_is_a_right_curves_too() {
    let table = reference_table();
    let s = settings();
    let search = |sign: f64, watched: BogiePosition| {
        let setup = on_curve(sign, 3000.0, 0.0733, s.sweep_start);
        let (v_h, _) = hopf_speeds(&setup.wagon(table.clone()).expect("the wagon"), &s);
        let v_h = v_h.expect("the wagon's v_H").speed;
        let found =
            wagon_critical_speed(&setup, &table, watched, None, Some(v_h), &s, None).expect("v_C");
        (setup, v_h, found)
    };
    let (_, v_h, left) = search(1.0, BogiePosition::Leading);
    let (_, v_h_right, right) = search(-1.0, BogiePosition::Leading);
    assert!(
        (v_h - v_h_right).abs() <= s.hopf_tolerance,
        "{v_h} {v_h_right}"
    );
    let runs = |r: &cooperrider_bogie::stability::wagon::WagonCriticalSpeed| {
        r.critical
            .runs
            .iter()
            .map(|(v, hunts, a)| (v.to_bits(), *hunts, a.to_bits()))
            .collect::<Vec<_>>()
    };
    assert_eq!(runs(&left), runs(&right));
    let c = &left.critical;
    assert!(c.high - c.low <= s.bracket, "{c:?}");
    // The cycle at the top hunts about the curving state's outward offset (−y in a left
    // curve): its state there has the leading front wheelset 2 mm and more outwards,
    // beyond its amplitude.
    let at_top = c
        .runs
        .iter()
        .rev()
        .find(|r| r.0 == c.high)
        .expect("a run at the top");
    assert!(at_top.1 && at_top.2 >= s.settle.hunting, "{at_top:?}");
    let front_y = c.cycle_at_high.state[0];
    assert!(
        front_y < -2e-3 && front_y.abs() > at_top.2,
        "{front_y} {at_top:?}"
    );
    let foot = c
        .runs
        .iter()
        .rev()
        .find(|r| r.0 == c.low)
        .expect("a run at the foot");
    assert!(
        !foot.1 && foot.2 < CURVE_COLLAPSE * at_top.2,
        "{foot:?} {at_top:?}"
    );
    assert!(
        c.high > v_h - 5.0 && c.low < v_h + 5.0,
        "{c:?} against v_H {v_h}"
    );
}

/// The command line's wagon analyses on a curve: the linear analysis is the library's,
/// about the curving state; a bad curve is refused before any work, naming the option
/// and the rule.
#[test]
fn the_command_line_analyses_the_wagon_on_a_curve_and_refuses_bad_ones() {
    let (ok, stdout, stderr) = common::bogie(&[
        "vehicle",
        "linear",
        "--json",
        "--threads",
        "2",
        "--curve-radius",
        "600",
        "--cant",
        "0.0733",
    ]);
    assert!(ok, "{stderr}");
    let json: serde_json::Value = serde_json::from_str(&stdout).expect(&stderr);
    assert_eq!(json["curve"]["radius"], 600.0);
    let table: Arc<ContactTable> = project_table();
    let (wagon, _) = hopf_speeds(
        &on_curve(1.0, 600.0, 0.0733, 40.0)
            .wagon(table)
            .expect("the wagon"),
        &settings(),
    );
    assert_eq!(
        json["v_H"].as_f64(),
        Some(wagon.expect("v_H").speed),
        "{stdout}"
    );
    for (args, says) in [
        (
            vec!["--curve-radius", "0.5"],
            "--curve-radius 0.5: must be finite and at least 1 m in size",
        ),
        (
            vec!["--curve-radius", "1000", "--cant", "0.3"],
            "--cant 0.3",
        ),
        (vec!["--curve-radius", "NaN"], "--curve-radius NaN"),
    ] {
        for command in ["stability", "linear"] {
            let mut all = vec!["vehicle", command];
            all.extend(&args);
            let mut command = std::process::Command::new(env!("CARGO_BIN_EXE_bogie"));
            command.args(&all);
            let out = common::retrying_busy(&mut command, |c| c.output());
            let stderr = String::from_utf8_lossy(&out.stderr);
            assert_eq!(out.status.code(), Some(2), "{all:?}: {stderr}");
            assert!(stderr.contains(says), "{all:?}: {stderr}");
        }
    }
}
