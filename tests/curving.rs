//! The bogie on curved and canted track (`docs/track.md`): the straight track gives the
//! spec's runs bit for bit; the quasi-static curving state balances every force; a free
//! wheelset rolls where its radii match the curve; a right curve mirrors a left one; a
//! run through a transition settles into the curving state.

mod common;

use std::sync::Arc;

use common::{project_table, reference_table};
use cooperrider_bogie::bogie::car_body_port::CarBodyMotion;
use cooperrider_bogie::bogie::equilibrium::curving_state;
use cooperrider_bogie::bogie::report::Snapshot;
use cooperrider_bogie::bogie::state::{position_index, velocity_index, Body, Coordinate, STATES};
use cooperrider_bogie::bogie::suspension::{suspension_forces, suspension_forces_on_track};
use cooperrider_bogie::bogie::track_following::TrackFollowing;
use cooperrider_bogie::integrator::IntegratorOptions;
use cooperrider_bogie::simulation::InitialState;
use cooperrider_bogie::table::Side;
use cooperrider_bogie::track::{Alignment, Section};
use cooperrider_bogie::{Bogie, ContactTable, ModelOptions, Parameters, Setup, SpeedProfile};

fn on(alignment: Alignment) -> Option<TrackFollowing> {
    Some(TrackFollowing {
        alignment: Arc::new(alignment),
        origin_distance: 0.0,
        origin_time: 0.0,
        car_body_share: true,
        rails: None,
    })
}

/// A constant curve from s = 0 on.
fn curve(radius: f64, cant: f64) -> Option<TrackFollowing> {
    on(Alignment::curve(0.0, 0.0, radius, cant, 2.0 * Parameters::default().b).unwrap())
}

/// The primary lateral and longitudinal springs at 1 N/m: the wheelsets steer freely.
fn soft_primary() -> Parameters {
    Parameters {
        k1: 1.0,
        k2: 1.0,
        ..Parameters::default()
    }
}

/// The curving state of `setup` (its track, speed, parameters) and the model.
fn curving(setup: &Setup, table: &Arc<ContactTable>) -> (Bogie, [f64; STATES]) {
    let setup = Setup {
        initial_state: InitialState::Curving,
        disturbances: vec![],
        ..setup.clone()
    };
    let simulation = setup.build(table.clone()).expect("the curving state");
    (simulation.bogie().clone(), *simulation.state())
}

/// Every state of two runs of `setup`, one on the spec's track and one on `track`, every
/// millisecond over `t_end`, as bits.
fn runs_as_bits(
    setup: &Setup,
    track: Option<TrackFollowing>,
    table: &Arc<ContactTable>,
    t_end: f64,
) -> [Vec<[u64; STATES]>; 2] {
    [None, track].map(|track| {
        let mut simulation = Setup {
            track,
            ..setup.clone()
        }
        .build(table.clone())
        .expect("set-up");
        let mut rows = Vec::new();
        simulation
            .run(t_end, 1e-3, |_, x| {
                rows.push(x.map(f64::to_bits));
                Ok(())
            })
            .expect("the run");
        rows
    })
}

fn straight_is_the_spec(table: &Arc<ContactTable>) {
    let straight = on(Alignment::new(&[Section::Straight { length: 100.0 }], 2.148).unwrap());
    // The published run (flange hunting on the project's table: the most sensitive
    // case) and a quasi-static start at 40 m/s.
    for setup in [
        Setup::default(),
        Setup {
            speed: SpeedProfile::constant(40.0),
            initial_state: InitialState::QuasiStatic,
            ..Setup::default()
        },
    ] {
        let [spec, on_straight] = runs_as_bits(&setup, straight.clone(), table, 2.0);
        assert_eq!(spec.len(), 2001);
        let first = spec.iter().zip(&on_straight).position(|(a, b)| a != b);
        assert_eq!(first, None, "the runs part at row {first:?}");
    }
}

/// With κ = φ_t = 0 the track-following terms leave every state of the spec's run as it
/// was, bit for bit, on the project's table.
#[test]
fn a_straight_track_gives_the_specs_run_bit_for_bit() {
    straight_is_the_spec(&project_table());
}

/// The same on the reference table.
#[test]
#[cfg_attr(
    not(reference_data),
    ignore = "needs the reference table in ../shared/data/reference/"
)]
fn a_straight_track_gives_the_specs_run_bit_for_bit_on_the_reference_table() {
    straight_is_the_spec(&reference_table());
}

/// In the curving state every force on the bogie balances: the lateral wheel/rail
/// forces of both wheelsets carry the unbalanced lateral acceleration of the wheelsets,
/// the frame and the car body's half, less what the secondary spring passes to the held
/// car body: Σ Y = (2 m_w + m_f + m_c/2)(V² κ − g φ_t) − A9, and the frame's springs
/// carry its own and the car body's share. For curves with and without
/// cant, deficient and in excess, on the tread and at the flange root (150 m, where
/// Newton's method alone fails and the motion is let settle first), turning either way.
#[test]
fn the_curving_state_balances_the_lateral_forces() {
    let table = project_table();
    let p = Parameters::default();
    for (radius, cant, speed) in [
        (3000.0, 0.0, 40.0),
        (1000.0, 0.0, 30.0),
        (600.0, 0.0, 20.0),
        (1600.0, 0.0733, 30.0),
        (-1600.0, -0.0733, 45.0),
        (150.0, 0.0, 10.0),
    ] {
        let setup = Setup {
            speed: SpeedProfile::constant(speed),
            track: curve(radius, cant),
            ..Setup::default()
        };
        let (bogie, x) = curving(&setup, &table);
        let snapshot = Snapshot::evaluate(&bogie, 0.0, &x).unwrap();
        let a9 = suspension_forces(&p, &x, &CarBodyMotion::FIXED, None).spring(9);
        let unbalanced = speed * speed / radius - p.g * cant;
        let carried = (2.0 * p.m_w + p.m_f + p.m_c / 2.0) * unbalanced - a9;
        let sum_y = snapshot.sum_y[0] + snapshot.sum_y[1];
        // The root find leaves accelerations below 1e-9: forces of micro-newtons.
        assert!(
            (sum_y - carried).abs() < 1e-4,
            "R = {radius}: Σ Y = {sum_y} N against {carried} N"
        );
        assert!(carried.abs() > 1000.0, "R = {radius}: {carried} N");
        // The frame's own balance: the primary springs, as they see the wheelsets
        // (eq. (T6)), and the secondary one carry its and the car body's share.
        let terms = bogie.track_terms(0.0).unwrap().expect("on the track");
        let primary =
            suspension_forces_on_track(&p, &x, &terms.primary, &CarBodyMotion::FIXED, None);
        let springs = primary.spring(1) + primary.spring(5) + a9;
        let frame_load = (p.m_f + p.m_c / 2.0) * unbalanced;
        assert!(
            (springs - frame_load).abs() < 1e-4,
            "R = {radius}: the springs carry {springs} N of the frame's {frame_load} N"
        );
        // The wheels on the side of the inertial load −a_u (the outer ones with a
        // deficient cant, the inner ones with an excess) carry more than the others.
        let towards = -unbalanced.signum();
        let loaded = if towards < 0.0 { 1 } else { 0 };
        for w in 0..2 {
            let q = |s: usize| snapshot.wheels[w][s].vertical;
            assert!(
                q(loaded) > q(1 - loaded),
                "R = {radius}: Q {} {}",
                q(0),
                q(1)
            );
        }
    }
}

/// A free wheelset (frame and rear wheelset held, the primary springs 1 N/m, the cant
/// balanced) settles where its wheels roll without slip: where each wheel's rolling
/// radius is in proportion to its rail's radius, r_l / r_r = (1 − κ (y + Rwy_l)) /
/// (1 − κ (y + Rwy_r)) (to first order the pure-rolling offset y = a r0 κ / λ of the
/// table's conicity λ), found here by bisection in the table. What holds it off exactly
/// is the yaw moment of ψ times the lateral forces (the outer wheel's lateral creep force
/// from its spin is kilonewtons, ψ about 6e-5 rad): a longitudinal creepage of a few
/// 1e-8, 2e-5 of the 2 a κ in the rails' lengths, and an offset 9e-5 of itself at
/// R = 1000 m. Allowed: 1e-4 and 2e-4.
#[test]
fn a_free_wheelset_settles_at_the_pure_rolling_offset() {
    let table = project_table();
    let params = soft_primary();
    let speed = 30.0;
    for radius in [3000.0, 1000.0, -1000.0] {
        let kappa = 1.0 / radius;
        let cant = speed * speed * kappa / params.g;
        let mut model = ModelOptions::default();
        model.set_fixed(Body::Rear, true);
        model.set_fixed(Body::Frame, true);
        let setup = Setup {
            params,
            model,
            speed: SpeedProfile::constant(speed),
            track: curve(radius, cant),
            ..Setup::default()
        };
        let (bogie, x) = curving(&setup, &table);
        let snapshot = Snapshot::evaluate(&bogie, 0.0, &x).unwrap();
        // Against the 2 a κ the rails' lengths differ by.
        for wheel in &snapshot.wheels[0] {
            assert!(
                wheel.xi_x.abs() < 1e-4 * 2.0 * params.a * kappa.abs(),
                "R = {radius}: ξx = {}",
                wheel.xi_x
            );
        }
        let y = x[position_index(Body::Front, Coordinate::Lateral)];
        let mismatch = |y: f64| {
            let l = table.wheel(Side::Left, y).unwrap();
            let r = table.wheel(Side::Right, y).unwrap();
            // Rwz = −r.
            l.rwz * (1.0 - kappa * (y + r.rwy)) - r.rwz * (1.0 - kappa * (y + l.rwy))
        };
        let (mut low, mut high) = (-5e-3, 5e-3);
        assert!(mismatch(low) * mismatch(high) < 0.0);
        for _ in 0..100 {
            let mid = 0.5 * (low + high);
            if mismatch(mid) * mismatch(low) > 0.0 {
                low = mid;
            } else {
                high = mid;
            }
        }
        let pure_rolling = 0.5 * (low + high);
        assert!(
            (y - pure_rolling).abs() < 2e-4 * pure_rolling.abs(),
            "R = {radius}: y = {y} m, pure rolling at {pure_rolling} m"
        );
        // Outwards, and the lateral forces of the two wheels cancel.
        assert!(y * radius < 0.0);
    }
}

/// With the cant balanced and soft primary springs each wheelset carries no net lateral
/// load: Σ Y of each vanishes, to 1e-5 of each wheel's Y (the inclined contacts'
/// gravitational stiffness, hundreds of newtons, opposite on the two wheels).
#[test]
fn balanced_cant_and_a_soft_suspension_leave_no_net_lateral_load() {
    let table = project_table();
    let params = soft_primary();
    let (speed, radius) = (30.0, 1000.0);
    let setup = Setup {
        params,
        speed: SpeedProfile::constant(speed),
        track: curve(radius, speed * speed / radius / params.g),
        ..Setup::default()
    };
    let (bogie, x) = curving(&setup, &table);
    let snapshot = Snapshot::evaluate(&bogie, 0.0, &x).unwrap();
    for w in 0..2 {
        let wheel_y = snapshot.wheels[w][0].lateral;
        assert!(
            snapshot.sum_y[w].abs() < 1e-5 * wheel_y.abs(),
            "Σ Y = {} N, Y = {wheel_y} N",
            snapshot.sum_y[w]
        );
    }
}

/// A right curve is a left curve's mirror image: its curving state and a run through its
/// transition are the left one's with every lateral, yaw and roll coordinate negated,
/// bit for bit (the equations are symmetric, and each wheel's sum of two terms is the
/// same either way round).
#[test]
fn a_right_curve_mirrors_a_left_curve_bit_for_bit() {
    let table = project_table();
    let b = Parameters::default().b;
    let track = |sign: f64| {
        on(Alignment::new(
            &[
                Section::Straight { length: 5.0 },
                Section::Transition { length: 30.0 },
                Section::Curve {
                    length: 100.0,
                    radius: sign * 600.0,
                    cant: sign * 0.1,
                },
            ],
            2.0 * b,
        )
        .unwrap())
    };
    let odd = |i: usize| {
        Body::ALL.iter().any(|&body| {
            [Coordinate::Lateral, Coordinate::Yaw, Coordinate::Roll]
                .iter()
                .any(|&c| i == position_index(body, c) || i == velocity_index(body, c))
        })
    };
    // Compared as values: equal bits, but for a zero's sign.
    let mirrored = |x: &[f64; STATES]| {
        let mut m = *x;
        for (i, v) in m.iter_mut().enumerate() {
            if odd(i) {
                *v = -*v;
            }
        }
        m
    };
    let setup = |sign: f64| Setup {
        speed: SpeedProfile::constant(30.0),
        track: track(sign),
        disturbances: vec![cooperrider_bogie::Disturbance {
            value: sign * 1e-3,
            ..cooperrider_bogie::Disturbance::DEFAULT
        }],
        ..Setup::default()
    };
    let run = |sign: f64| {
        let mut simulation = setup(sign).build(table.clone()).expect("set-up");
        let mut rows = Vec::new();
        simulation
            .run(2.0, 1e-3, |_, x| {
                rows.push(*x);
                Ok(())
            })
            .expect("the run");
        rows
    };
    let (left, right) = (run(1.0), run(-1.0));
    let first = left.iter().zip(&right).position(|(l, r)| mirrored(l) != *r);
    assert_eq!(first, None, "the runs part at row {first:?}");
    // The run reached the curve (the frame at 60 m), far from the centre line.
    assert!(left.last().unwrap()[0] < -1e-3);
    let state = |sign: f64| {
        let (bogie, x) = curving(&setup(sign), &table);
        curving_state(&bogie, 2.0, &x).expect("in the curve")
    };
    assert_eq!(mirrored(&state(1.0)), state(-1.0));
}

/// A run through a transition into a constant curve settles into the curving state the
/// root find gives there: two independent computations of the same steady state.
#[test]
fn a_run_into_a_curve_settles_into_the_curving_state() {
    let table = project_table();
    let b = Parameters::default().b;
    let (speed, t_end) = (30.0, 8.0);
    let setup = Setup {
        speed: SpeedProfile::constant(speed),
        track: on(Alignment::new(
            &[
                Section::Straight { length: 10.0 },
                Section::Transition { length: 40.0 },
                Section::Curve {
                    length: 1000.0,
                    radius: 1000.0,
                    cant: 0.05,
                },
            ],
            2.0 * b,
        )
        .unwrap()),
        disturbances: vec![],
        integrator: IntegratorOptions {
            rtol: 1e-10,
            atol: 1e-10,
            ..Default::default()
        },
        ..Setup::default()
    };
    let mut simulation = setup.build(table.clone()).expect("set-up");
    simulation
        .run(t_end, t_end, |_, _| Ok(()))
        .expect("the run");
    let reached = *simulation.state();
    let steady = curving_state(simulation.bogie(), t_end, &reached).expect("the curving state");
    for body in Body::ALL {
        for c in Coordinate::ALL {
            let i = position_index(body, c);
            assert!(
                (reached[i] - steady[i]).abs() < 1e-8,
                "{}.{}: {} against {}",
                body.name(),
                c.symbol(),
                reached[i],
                steady[i]
            );
        }
    }
    // In the curve, displaced outwards by millimetres.
    assert!(steady[0] < -1e-4, "{}", steady[0]);
}

fn scratch(name: &str) -> std::path::PathBuf {
    common::scratch_dir("curving").join(name)
}

/// The CSV at `path` as its header and its rows of numbers.
fn read_csv(path: &std::path::Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    (header, rows)
}

/// `bogie simulate` into a curve: the CSV gains each body's s, κ and cant, the run
/// reaches the curve where it should, and a right curve mirrors the left one; without a
/// track option the CSV has the spec's columns alone.
#[test]
fn the_command_line_runs_into_a_curve_and_out_of_it_mirrored() {
    let run = |name: &str, radius: &str| {
        let out = scratch(name);
        let mut args = vec![
            "simulate",
            "--speed",
            "30",
            "--t-end",
            "3",
            "--disturb",
            "front.y=0",
            "--output-interval",
            "0.01",
            "--out",
        ];
        args.push(out.to_str().unwrap());
        if !radius.is_empty() {
            args.extend([
                "--straight",
                "10",
                "--transition",
                "40",
                "--curve-radius",
                radius,
                "--cant",
                "0.1",
            ]);
        }
        let (ok, _, stderr) = common::bogie(&args);
        assert!(ok, "{stderr}");
        read_csv(&out)
    };
    let (header, left) = run("left.csv", "600");
    let column = |name: &str| header.iter().position(|h| h == name).unwrap();
    let last = left.last().unwrap();
    // 3 s at 30 m/s: the frame at s = 90 m, 40 m into the curve.
    assert_eq!(last[column("frame.s")], 90.0);
    assert_eq!(last[column("front.s")], 90.0 + Parameters::default().b);
    assert_eq!(last[column("frame.kappa")], 1.0 / 600.0);
    assert_eq!(last[column("frame.cant")], 0.1);
    let y = column("front.y");
    assert!(last[y] < -1e-3, "{}", last[y]);
    let (right_header, right) = run("right.csv", "-600");
    assert_eq!(right_header, header);
    assert_eq!(right.last().unwrap()[column("frame.cant")], -0.1);
    for (l, r) in left.iter().zip(&right) {
        assert_eq!(l[y], -r[y]);
    }
    let (spec_header, _) = run("straight.csv", "");
    assert_eq!(spec_header.len() + 9, header.len());
    assert!(!spec_header.iter().any(|h| h.ends_with(".kappa")));
}

/// Every track option's fault is named with its value and the rule it breaks; a track
/// file's fault names its field, a geometry file's its line; what the engine cannot use
/// yet is refused, not ignored.
#[test]
fn bad_track_options_are_named() {
    let irregular = scratch("irregular.json");
    std::fs::write(
        &irregular,
        r#"{"sections": [{"straight": 100}], "irregularities": "m.csv"}"#,
    )
    .unwrap();
    std::fs::write(
        scratch("m.csv"),
        "s,lateral,vertical,cross_level,gauge\n0,0,0,0,0\n10,0,0,0,0\n",
    )
    .unwrap();
    let unsorted = scratch("unsorted.csv");
    std::fs::write(
        &unsorted,
        "s,lateral,vertical,cross_level,gauge\n5,0,0,0,0\n0,0,0,0,0\n",
    )
    .unwrap();
    let unsorted = unsorted.to_str().unwrap();
    let measured = scratch("m.csv");
    let measured = measured.to_str().unwrap();
    let bad_radius = scratch("bad_radius.json");
    std::fs::write(
        &bad_radius,
        r#"{"sections": [{"straight": 10}, {"curve": {"length": 50, "radius": 0.5}}]}"#,
    )
    .unwrap();
    let irregular = irregular.to_str().unwrap();
    let bad_radius = bad_radius.to_str().unwrap();
    for (args, message) in [
        (
            vec!["--curve-radius", "0"],
            "--curve-radius 0: must be finite and at least 1 m in size",
        ),
        (
            vec!["--curve-radius", "NaN"],
            "--curve-radius NaN: must be finite",
        ),
        (
            vec!["--curve-radius", "600", "--cant", "0.3"],
            "--cant 0.3: must be finite and within ±0.2 rad",
        ),
        (
            vec![
                "--curve-radius",
                "600",
                "--straight",
                "5",
                "--transition",
                "1",
            ],
            "--transition 1: is shorter than the wheelbase 2b = 2.148 m",
        ),
        (
            vec!["--curve-radius", "600", "--transition", "40"],
            "--transition 40: needs a --straight",
        ),
        (
            vec!["--curve-radius", "600", "--straight", "-1"],
            "--straight -1: must be finite and >= 0 m",
        ),
        (
            vec!["--track-start", "5"],
            "--track-start 5: there is no track to start on",
        ),
        (vec!["--cant", "0.1"], "--curve-radius"),
        (
            vec!["--track", irregular, "--curve-radius", "600"],
            "cannot be used with",
        ),
        (
            vec!["--track", irregular, "--irregularities", measured],
            "--irregularities and the track file",
        ),
        (
            vec!["--irregularities", unsorted],
            "--irregularities: track geometry",
        ),
        (
            vec!["--irregularities", unsorted],
            "line 3: s = 0 m does not come after the row before's 5 m",
        ),
        (
            vec!["--track", bad_radius],
            "sections[1].curve.radius: 0.5 is below 1 m in size",
        ),
    ] {
        let out = scratch("refused.csv");
        let mut all = vec!["simulate", "--t-end", "0.1", "--out", out.to_str().unwrap()];
        all.extend(args.iter().copied());
        let (ok, _, stderr) = common::bogie(&all);
        assert!(!ok, "{args:?} was accepted");
        assert!(stderr.contains(message), "{args:?}: {stderr}");
    }
    // A cant without a curve is refused by the analyses too.
    let (ok, _, stderr) = common::bogie(&["stability", "--linear-only", "--cant", "0.1"]);
    assert!(!ok && stderr.contains("--curve-radius"), "{stderr}");
}

/// At the flange root of a 100 m curve at 6 m/s Newton's method from the centred state
/// fails; the
/// motion let settle on the same curve gives the start from which it converges, and the
/// result is a state of rest: every rate of the equations vanishes.
#[test]
fn where_newton_alone_fails_the_settled_motion_gives_the_curving_state() {
    let table = project_table();
    let setup = Setup {
        speed: SpeedProfile::constant(6.0),
        track: curve(100.0, 0.0),
        initial_state: InitialState::Spec,
        disturbances: vec![],
        ..Setup::default()
    };
    let simulation = setup.build(table.clone()).expect("set-up");
    let (bogie, centred) = (simulation.bogie(), simulation.state());
    assert!(curving_state(bogie, 0.0, centred).is_err());
    let x = cooperrider_bogie::simulation::curving::steady_curving(bogie, 0.0, centred)
        .expect("the settled start");
    let mut dx = [0.0; STATES];
    bogie.derivatives(0.0, &x, &mut dx).unwrap();
    let largest = dx.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    assert!(largest < 1e-9, "a rate of {largest}");
    // At the flange root: the outer wheel's contact angle beyond 20°.
    let snapshot = Snapshot::evaluate(bogie, 0.0, &x).unwrap();
    assert!(snapshot.wheels[0][1].delta < -20f64.to_radians());
}

/// `bogie curving` prints the report and writes the state's one row; both are the curving
/// state of the library.
#[test]
fn the_curving_command_reports_the_curving_state() {
    let out = scratch("curving.csv");
    let (ok, stdout, stderr) = common::bogie(&[
        "curving",
        "--speed",
        "30",
        "--curve-radius",
        "600",
        "--cant",
        "0.1",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(ok, "{stderr}");
    assert!(
        stdout.starts_with("quasi-static curving at V = 30.000 m/s, R = 600.0 m, cant 0.10000 rad"),
        "{stdout}"
    );
    let setup = Setup {
        speed: SpeedProfile::constant(30.0),
        track: curve(600.0, 0.1),
        ..Setup::default()
    };
    let (_, x) = curving(&setup, &project_table());
    let (header, rows) = read_csv(&out);
    assert_eq!(rows.len(), 1);
    let y = header.iter().position(|h| h == "front.y").unwrap();
    assert_eq!(rows[0][y], x[0]);
    let front_y = format!("front {:>9.4}", x[0] * 1e3);
    assert!(stdout.contains(&front_y), "{front_y} in {stdout}");
    let (ok, _, stderr) = common::bogie(&["curving", "--speed", "30"]);
    assert!(!ok && stderr.contains("give the track"), "{stderr}");
}

/// The linear analysis about the curving state: on a wide curve (100 km) v_H is the
/// straight track's within 0.2 m/s, and a right curve gives the left one's to the bit.
#[test]
fn v_h_about_the_curving_state_of_a_wide_curve_is_the_straight_ones() {
    use cooperrider_bogie::stability::analysis::{linear_analysis, StabilitySettings};
    let table = project_table();
    let settings = StabilitySettings::default();
    let v_h = |track: Option<TrackFollowing>| {
        let setup = Setup {
            track,
            ..Setup::default()
        };
        linear_analysis(&setup, &table, &settings)
            .expect("v_H")
            .0
            .speed
    };
    let straight = v_h(None);
    let (left, right) = (v_h(curve(1e5, 0.0)), v_h(curve(-1e5, 0.0)));
    assert_eq!(left.to_bits(), right.to_bits());
    assert!((left - straight).abs() < 0.2, "{left} against {straight}");
    assert!(left != straight, "the curve changed nothing");
}

/// On the reference table in a 3000 m curve with 0.1 rad of cant, the bifurcation
/// diagram's up-sweep decays up to 50 m/s and hunts from 60 m/s, and the linear v_H about
/// the curving state lies between; each decayed point rests at that speed's curving
/// offset.
#[test]
#[cfg_attr(
    not(reference_data),
    ignore = "needs the reference table in ../shared/data/reference/"
)]
fn the_diagram_on_a_curve_brackets_v_h_about_the_curving_state() {
    use cooperrider_bogie::stability::analysis::{bifurcation, linear_analysis, StabilitySettings};
    use cooperrider_bogie::support::progress::Silent;
    let table = reference_table();
    let settings = StabilitySettings::default();
    let setup = Setup {
        track: curve(3000.0, 0.1),
        initial_state: InitialState::Curving,
        ..Setup::default()
    };
    let v_h = linear_analysis(&setup, &table, &settings)
        .expect("v_H")
        .0
        .speed;
    let speeds = [40.0, 50.0, 60.0, 70.0];
    let points = bifurcation(&setup, &table, &speeds, &settings.settle, &Silent).unwrap();
    let up: Vec<_> = points.iter().filter(|p| p.up).collect();
    let hunting =
        |p: &&&cooperrider_bogie::stability::analysis::DiagramPoint| p.amplitude[0] > 1e-4;
    let last_decayed = up
        .iter()
        .filter(|p| !hunting(p))
        .map(|p| p.speed)
        .fold(0.0, f64::max);
    let first_hunting = up
        .iter()
        .filter(|p| hunting(p))
        .map(|p| p.speed)
        .fold(f64::INFINITY, f64::min);
    assert_eq!((last_decayed, first_hunting), (50.0, 60.0), "{points:?}");
    assert!(last_decayed < v_h && v_h < first_hunting, "v_H = {v_h}");
    for p in up.iter().filter(|p| !hunting(p)) {
        let (_, x) = curving(
            &Setup {
                speed: SpeedProfile::constant(p.speed),
                ..setup.clone()
            },
            &table,
        );
        assert!(
            (p.offset[0] - x[0]).abs() < 1e-8,
            "{} m/s: {} against {}",
            p.speed,
            p.offset[0],
            x[0]
        );
    }
}

/// `bogie vehicle simulate` on a curve: the CSV gains each bogie's and the car body's s,
/// κ and cant, the car body is carried outwards; the co-simulated wagon is refused there.
#[test]
fn the_wagon_runs_into_a_curve_from_the_command_line() {
    let out = scratch("wagon.csv");
    let curve = [
        "--speed",
        "30",
        "--t-end",
        "3",
        "--straight",
        "10",
        "--transition",
        "40",
        "--curve-radius",
        "600",
        "--cant",
        "0.1",
        "--output-interval",
        "0.01",
        "--out",
    ];
    let mut args = vec!["vehicle", "simulate"];
    args.extend(curve);
    args.push(out.to_str().unwrap());
    let (ok, _, stderr) = common::bogie(&args);
    assert!(ok, "{stderr}");
    let (header, rows) = read_csv(&out);
    let column = |name: &str| header.iter().position(|h| h == name).unwrap();
    let last = rows.last().unwrap();
    assert_eq!(last[column("car_body.s")], 90.0);
    assert_eq!(last[column("leading.frame.s")], 97.5);
    assert_eq!(last[column("trailing.frame.kappa")], 1.0 / 600.0);
    assert!(
        last[column("car_body.y")] < -1e-3,
        "{}",
        last[column("car_body.y")]
    );
    // Co-simulated, the wagon writes the same columns and ends where it ends as one
    // system, within the coupling's error at 1 ms.
    args.extend(["--cosim-step", "1e-3"]);
    let (ok, _, stderr) = common::bogie(&args);
    assert!(ok, "{stderr}");
    let (cosimulated_header, cosimulated) = read_csv(&out);
    assert_eq!(cosimulated_header, header);
    let end = cosimulated.last().unwrap();
    for name in ["car_body.s", "leading.frame.s", "trailing.frame.kappa"] {
        assert_eq!(end[column(name)], last[column(name)], "{name}");
    }
    let (y, y_alone) = (end[column("car_body.y")], last[column("car_body.y")]);
    println!("car_body.y: co-simulated {y}, as one system {y_alone}");
    assert!(
        (y - y_alone).abs() < 1e-3 * y_alone.abs(),
        "{y} against {y_alone}"
    );
}

/// `bogie vehicle simulate --initial-state curving` in a constant curve starts the
/// wagon in its steady curving state: on the reference table at 30 m/s in a 1000 m curve
/// with 0.05 rad of cant, below the bogie's v_H there, undisturbed it stays (every
/// body's lateral position and yaw within 1e-8 of its start after 1 s; measured 2.6e-10),
/// the car body outward, run as one system and co-simulated. (On the project's table the
/// flange contact's table cells keep the wagon oscillating by micrometres about it.)
#[cfg_attr(
    not(reference_data),
    ignore = "needs ../shared/data/reference (third-party table)"
)]
#[test]
fn the_wagon_starts_in_its_curving_state_from_the_command_line() {
    let out = scratch("wagon-curving.csv");
    let table = common::reference_table_path();
    let mut args = vec![
        "vehicle",
        "simulate",
        "--table",
        table.to_str().unwrap(),
        "--initial-state",
        "curving",
        "--speed",
        "30",
        "--t-end",
        "1",
        "--curve-radius",
        "1000",
        "--cant",
        "0.05",
        "--track-start",
        "200",
        "--disturb",
        "car_body.y=0",
        "--output-interval",
        "0.5",
        "--out",
        out.to_str().unwrap(),
    ];
    for cosimulated in [false, true] {
        if cosimulated {
            args.extend(["--cosim-step", "1e-3"]);
        }
        let (ok, _, stderr) = common::bogie(&args);
        assert!(ok, "{stderr}");
        let (header, rows) = read_csv(&out);
        let column = |name: &str| header.iter().position(|h| h == name).unwrap();
        let (first, last) = (&rows[0], rows.last().unwrap());
        assert!(first[column("car_body.y")] < -1e-3, "{first:?}");
        for name in [
            "car_body.y",
            "leading.front.y",
            "trailing.rear.y",
            "leading.frame.psi",
        ] {
            let moved = (last[column(name)] - first[column(name)]).abs();
            assert!(
                moved < 1e-8,
                "{name} moved {moved:e} (co-simulated: {cosimulated})"
            );
        }
    }
}

/// The running-safety notice of `bogie simulate`: the published run's flange hunting
/// stands out in the standard's stability criterion (the rms of Σ Y over 100 m, after
/// the 20 Hz filter, at least ten times the decay's at 40 m/s and a third of the
/// criterion's limit, half of Prud'homme's 54.4 kN), the decay stays below a tenth of that
/// limit, and a run shorter than 100 m says so.
#[test]
fn the_running_safety_notice_judges_hunting_against_the_stability_criterion() {
    let rms_of = |args: &[&str]| -> Option<f64> {
        let out = scratch("safety.csv");
        let mut all = vec![
            "simulate",
            "--output-interval",
            "0.002",
            "--out",
            out.to_str().unwrap(),
        ];
        all.extend(args);
        let (ok, _, stderr) = common::bogie(&all);
        assert!(ok, "{stderr}");
        let line = stderr
            .lines()
            .find(|l| l.starts_with("bogie: notice: running safety (EN 14363-style, α = 1): "))
            .unwrap_or_else(|| panic!("no running-safety notice in {stderr}"));
        assert!(line.contains("against Prud'homme's 54.40 kN"), "{line}");
        let rms = line.split("rms of Σ Y (100 m) ").nth(1)?;
        rms.split(" kN").next()?.parse().ok()
    };
    let hunting = rms_of(&["--t-end", "3"]).expect("405 m: a 100 m window");
    let decay = rms_of(&["--speed", "40", "--t-end", "5"]).expect("200 m");
    assert!(decay < 0.1 * 27.2, "{decay} kN: not a tenth of the limit");
    assert!(
        hunting > 10.0 * decay && hunting > 27.2 / 3.0,
        "{hunting} kN against the decay's {decay} kN"
    );
    assert_eq!(rms_of(&["--speed", "20", "--t-end", "2"]), None);
}

/// v_C about the curving state of a 3000 m curve with 110 mm of cant, on the project's
/// table: the hunting cycle (millimetres, about the curving state's side) collapses at
/// v_C into the small irregular oscillation of the table's contact jumps, an order of
/// magnitude smaller; there is no v_S; and the command line's JSON gives the library's
/// figures to the bit. (A right curve is not asserted to mirror the
/// left: its flange motion at the highest starts is irregular, and the last bits of a
/// mirrored run decide which start leaves the table.)
#[test]
fn v_c_about_the_curving_state_collapses_the_flange_cycle() {
    use cooperrider_bogie::stability::analysis::{analyse, StabilitySettings, CURVE_COLLAPSE};
    let table = project_table();
    let settings = StabilitySettings {
        threads: 2,
        ..StabilitySettings::default()
    };
    let left = Setup {
        track: curve(3000.0, 0.0733),
        ..Setup::default()
    };
    let report = analyse(&left, &table, &settings).expect("the analysis");
    assert!(report.symmetry.is_none(), "a v_S on a curve");
    assert_eq!(report.collapse, Some(CURVE_COLLAPSE));
    let v_c = report.critical.as_ref().expect("v_C");
    assert!(v_c.high - v_c.low <= settings.bracket, "{v_c:?}");
    // At the bracket's top the hunting cycle; at its foot the motion from it falls to
    // less than a fifth, and stays far from rest.
    let at = |speed: f64| {
        v_c.runs
            .iter()
            .rev()
            .find(|r| r.0 == speed)
            .map(|r| (r.1, r.2))
            .expect("a run at the bracket's end")
    };
    let (top, foot) = (at(v_c.high), at(v_c.low));
    assert!(top.0 && top.1 > 2e-3, "{top:?}");
    assert!(!foot.0 && foot.1 < 0.2 * top.1 && foot.1 > 1e-5, "{foot:?}");
    // The cycle at the top oscillates about the curving state's side: outwards, to -y
    // in a left curve.
    let cycle = cooperrider_bogie::stability::cycles::settle(
        &Setup {
            speed: SpeedProfile::constant(v_c.high),
            ..left.clone()
        },
        &table,
        Some(v_c.cycle_at_high),
        &settings.settle,
    )
    .expect("the cycle at the top");
    match cycle.outcome {
        cooperrider_bogie::stability::cycles::Outcome::Settled(c) => {
            assert!(c.offset[0] < -1e-4, "{c:?}")
        }
        other => panic!("no settled cycle at v_C's top: {other:?}"),
    }
    // The same from the command line.
    let (ok, stdout, stderr) = common::bogie(&[
        "stability",
        "--json",
        "--threads",
        "2",
        "--curve-radius",
        "3000",
        "--cant",
        "0.0733",
    ]);
    let json: serde_json::Value = serde_json::from_str(&stdout).expect(&stderr);
    assert_eq!(json["v_C"][0].as_f64(), Some(v_c.low), "{stdout}");
    assert_eq!(json["v_C"][1].as_f64(), Some(v_c.high), "{stdout}");
    assert_eq!(
        json["v_C_ramp"].as_f64(),
        report.ramp.as_ref().ok().map(|r| r.collapse)
    );
    assert!(json["v_S"].is_null() && json["v_S_not_defined"].is_string());
    assert_eq!(
        json["v_C_upper_branch_fold"][0].as_f64(),
        report.upper_fold.map(|f| f.0)
    );
    assert_eq!(json["curve"]["radius"], 3000.0);
    // Where the linearisation gives no v_H (the project table's contact jumps), it is
    // said once and the analysis says it is incomplete; where it does (81.48 m/s here),
    // the analysis is whole.
    assert_eq!(ok, report.hopf.is_ok(), "{stderr}");
    let errors = json["errors"].as_object().expect("errors");
    assert_eq!(errors.contains_key("v_H"), report.hopf.is_err(), "{stdout}");
    assert!(!errors.contains_key("growth_rate"), "{stdout}");
}

/// DYTSI's 1600 m / 110 mm case on the reference table (`docs/track.md`): about the
/// curving state v_H is 46.3 m/s, a small disturbance decays 1 m/s below it and grows
/// 1 m/s above it, and the cycle persists a little below v_H (a subcritical bifurcation,
/// as the diagram's onset shows), far below the straight track's v_C of 58.1 m/s.
#[test]
#[cfg_attr(
    not(reference_data),
    ignore = "needs the reference table in ../shared/data/reference/"
)]
fn v_c_about_the_curving_state_of_dytsis_curve_lies_just_below_v_h() {
    use cooperrider_bogie::stability::analysis::{analyse, StabilitySettings};
    let table = reference_table();
    let settings = StabilitySettings {
        threads: 2,
        ..StabilitySettings::default()
    };
    let setup = Setup {
        track: curve(1600.0, 0.073399221302151),
        ..Setup::default()
    };
    let report = analyse(&setup, &table, &settings).expect("the analysis");
    let v_h = report.hopf.as_ref().expect("v_H").speed;
    assert!((v_h - 46.29).abs() < 0.05, "v_H = {v_h}");
    let (below, above) = *report.growth.as_ref().expect("growth rates");
    assert!(below < 0.0 && above > 0.0, "{below}, {above}");
    let v_c = report.critical.as_ref().expect("v_C");
    assert!(
        v_c.high < v_h && v_c.low > v_h - 2.0,
        "{v_c:?} against v_H {v_h}"
    );
    let ramp = report.ramp.as_ref().expect("the ramp");
    assert!(
        ramp.collapse < v_c.high && ramp.collapse > v_c.low - 5.0,
        "{ramp:?}"
    );
    assert!(report.errors().is_empty(), "{:?}", report.errors());
}
