//! The wagon's linear analysis (docs/vehicle.md, "Linear analysis"): the car body's
//! modes against the closed-form modes of a rigid body on the secondary suspension, and
//! the wagon's v_H against the bogie's.

mod common;

use common::project_table;
use cooperrider_bogie::stability::linear::{eigenvalues, Linearisable};
use cooperrider_bogie::vehicle::modes::{car_body_modes, car_body_modes_at, CarBodyModeKind};
use cooperrider_bogie::vehicle::{CarBodyParameters, WagonSetup};
use nalgebra::DMatrix;

/// The eigenvalues with positive imaginary part of M ẍ + C ẋ + K x = 0.
fn damped_modes(m: &[f64], c: &DMatrix<f64>, k: &DMatrix<f64>) -> Vec<(f64, f64)> {
    let n = m.len();
    let mut a = DMatrix::zeros(2 * n, 2 * n);
    for i in 0..n {
        a[(i, n + i)] = 1.0;
        for j in 0..n {
            a[(n + i, j)] = -k[(i, j)] / m[i];
            a[(n + i, n + j)] = -c[(i, j)] / m[i];
        }
    }
    let mut ev: Vec<_> = eigenvalues(&a).into_iter().filter(|e| e.1 > 0.0).collect();
    ev.sort_by(|a, b| a.1.total_cmp(&b.1));
    ev
}

/// With the bogies held fixed and no wheel/rail forces, the car body is a rigid body on
/// the eight secondary springs and dampers, and its modes have closed forms in the
/// parameters (docs/vehicle.md, eq. (V23)-(V26)): bounce k = 4 k5, c = 4 D1 on m_c;
/// pitch 4 k5 l², 4 D1 l² on I_cy; yaw 2 k6 + 4 k4 l², 2 D3 + 4 D2 l² on I_cz; and the
/// lateral–roll pair with K = 4 [[k4, k4 h_c], [k4 h_c, k4 h_c² + k5 d2²]] (C alike with
/// D2, D1) on diag(m_c, I_cx). The analysis must find all five, named right.
#[test]
fn car_body_modes_on_fixed_bogies_have_their_closed_forms() {
    let mut setup = WagonSetup::default();
    setup.model.contact_forces = false;
    setup.model.fixed = [true; 3];
    let wagon = setup.wagon(project_table()).unwrap();
    let x = wagon.static_state().unwrap();
    let modes = car_body_modes_at(&wagon, &x).unwrap();
    let p = setup.params;
    let c = CarBodyParameters::default();
    let scalar = |k: f64, d: f64, m: f64| {
        damped_modes(
            &[m],
            &DMatrix::from_element(1, 1, d),
            &DMatrix::from_element(1, 1, k),
        )[0]
    };
    let bounce = scalar(4.0 * p.k5, 4.0 * p.d_1, c.mass);
    let pitch = scalar(4.0 * p.k5 * c.l * c.l, 4.0 * p.d_1 * c.l * c.l, c.i_y);
    let yaw = scalar(
        2.0 * p.k6 + 4.0 * p.k4 * c.l * c.l,
        2.0 * p.d_3 + 4.0 * p.d_2 * c.l * c.l,
        c.i_z,
    );
    let pair = |a: f64, b: f64| {
        4.0 * DMatrix::from_row_slice(
            2,
            2,
            &[a, a * c.h_c, a * c.h_c, a * c.h_c * c.h_c + b * p.d2 * p.d2],
        )
    };
    let sway = damped_modes(&[c.mass, c.i_x], &pair(p.d_2, p.d_1), &pair(p.k4, p.k5));
    assert_eq!(sway.len(), 2, "both sway modes oscillate: {sway:?}");
    let expected = [
        (CarBodyModeKind::Bounce, bounce),
        (CarBodyModeKind::Pitch, pitch),
        (CarBodyModeKind::Yaw, yaw),
        (CarBodyModeKind::LowerSway, sway[0]),
        (CarBodyModeKind::UpperSway, sway[1]),
    ];
    assert_eq!(modes.len(), 5, "{modes:#?}");
    for (kind, (re, im)) in expected {
        let found: Vec<_> = modes.iter().filter(|m| m.kind == kind).collect();
        assert_eq!(found.len(), 1, "{kind:?}: {modes:#?}");
        let m = found[0];
        let scale = (re * re + im * im).sqrt();
        assert!(
            (m.eigenvalue.0 - re).abs() < 1e-6 * scale
                && (m.eigenvalue.1 - im).abs() < 1e-6 * scale,
            "{kind:?}: {:?} against the closed form ({re}, {im})",
            m.eigenvalue
        );
        assert!(m.car_body_share > 0.999, "{kind:?} {}", m.car_body_share);
    }
}

/// The eigenvalues of the wagon's Jacobian at speeds where nalgebra's Schur iteration
/// on the matrix itself does not converge (50 and 70 m/s on the project's table) come
/// from its similarity transforms: they must still be the matrix's, so their sum is its
/// trace and each makes J − λI singular.
#[test]
fn wagon_eigenvalues_are_the_jacobians_own() {
    use cooperrider_bogie::stability::linear::{jacobian_of, steady_state_of, try_eigenvalues};
    let wagon = WagonSetup::default().wagon(project_table()).unwrap();
    for speed in [50.0, 70.0, 135.0] {
        let w = wagon.at_speed(speed).unwrap();
        let x = steady_state_of(&w).unwrap();
        let j = jacobian_of(&w, &x, 1.0).unwrap();
        let ev = try_eigenvalues(&j).unwrap();
        assert_eq!(ev.len(), 62);
        let trace = j.trace();
        let sum: f64 = ev.iter().map(|e| e.0).sum();
        let imaginary: f64 = ev.iter().map(|e| e.1).sum();
        let scale: f64 = ev.iter().map(|e| e.0.abs()).sum();
        assert!(
            (sum - trace).abs() < 1e-9 * scale,
            "{speed}: Σλ = {sum}, trace {trace}"
        );
        assert!(
            imaginary.abs() < 1e-9 * scale,
            "{speed}: pairs conjugate, {imaginary}"
        );
        // The least-damped pair: J − λI has a singular value far below J's scale.
        let (re, im) = ev
            .iter()
            .copied()
            .filter(|e| e.1 > 1.0)
            .max_by(|a, b| a.0.total_cmp(&b.0))
            .unwrap();
        let shifted = DMatrix::from_fn(62, 62, |r, c| {
            nalgebra::Complex::new(j[(r, c)], 0.0)
                - if r == c {
                    nalgebra::Complex::new(re, im)
                } else {
                    nalgebra::Complex::new(0.0, 0.0)
                }
        });
        let sv = shifted.singular_values();
        let smallest = sv.iter().copied().fold(f64::INFINITY, f64::min);
        assert!(
            smallest < 1e-8 * sv.max(),
            "{speed}: σ_min {smallest} of {}",
            sv.max()
        );
    }
}

/// Under a car body 1e6 times heavier the wagon is two standalone bogies: its v_H is the
/// single bogie's, to the bisection's 0.01 m/s. Under the real car body it differs
/// (the car body couples the two bogies' hunting modes), by less than 1 m/s.
#[test]
fn the_wagons_v_h_is_the_bogies_under_a_heavy_car_body() {
    use cooperrider_bogie::stability::analysis::StabilitySettings;
    use cooperrider_bogie::vehicle::modes::linear_report;
    let c = CarBodyParameters::default();
    let heavy = WagonSetup {
        car_body: c.with_inertia_scaled(1e6),
        ..WagonSetup::default()
    };
    let settings = StabilitySettings::default();
    let report = linear_report(&heavy.wagon(project_table()).unwrap(), 40.0, &settings).unwrap();
    let (wagon, bogie) = (report.wagon_hopf.speed, report.bogie_hopf.speed);
    assert!(
        (wagon - bogie).abs() < 0.01,
        "heavy car body: wagon {wagon}, bogie {bogie}"
    );
    assert!((report.wagon_hopf.frequency - report.bogie_hopf.frequency).abs() < 0.01);
    let real = linear_report(
        &WagonSetup::default().wagon(project_table()).unwrap(),
        40.0,
        &settings,
    )
    .unwrap();
    let shift = real.wagon_hopf.speed - real.bogie_hopf.speed;
    assert!(
        shift.abs() > 0.02 && shift.abs() < 1.0,
        "the car body moves v_H by {shift}"
    );
    // The five car-body modes are found at speed too, each once.
    for kind in CarBodyModeKind::ALL {
        assert_eq!(
            real.modes.iter().filter(|m| m.kind == kind).count(),
            1,
            "{kind:?}: {:#?}",
            real.modes
        );
    }
}

/// The modes at speed are the car body's on the secondary suspension, only slightly
/// moved by the bogies' motion: bounce and pitch within 5 % of the damped frequency of
/// their fixed-bogie closed forms (in series with the secondary, the primary suspension
/// is 22 times stiffer vertically: about 2 % lower).
#[test]
fn bounce_and_pitch_at_speed_are_near_their_fixed_bogie_values() {
    let p = cooperrider_bogie::Parameters::default();
    let c = CarBodyParameters::default();
    let modes =
        car_body_modes(&WagonSetup::default().wagon(project_table()).unwrap(), 40.0).unwrap();
    let find = |kind| modes.iter().find(|m| m.kind == kind).unwrap().frequency;
    let damped = |k: f64, d: f64, m: f64| {
        damped_modes(
            &[m],
            &DMatrix::from_element(1, 1, d),
            &DMatrix::from_element(1, 1, k),
        )[0]
        .1 / (2.0 * std::f64::consts::PI)
    };
    let l2 = c.l * c.l;
    for (kind, expected) in [
        (
            CarBodyModeKind::Bounce,
            damped(4.0 * p.k5, 4.0 * p.d_1, c.mass),
        ),
        (
            CarBodyModeKind::Pitch,
            damped(4.0 * p.k5 * l2, 4.0 * p.d_1 * l2, c.i_y),
        ),
    ] {
        let found = find(kind);
        assert!(
            found < expected && found > 0.95 * expected,
            "{kind:?}: {found} Hz vs {expected} Hz"
        );
    }
}
