//! Stability analysis on the project's table and, for the spec's figures, on the
//! reference table (those tests are reported as ignored when `../shared/` is absent).

mod common;

use std::sync::Arc;

use common::{project_table, reference_table};
use cooperrider_bogie::stability::analysis::StabilityReport;
use cooperrider_bogie::stability::analysis::{analyse, bifurcation, StabilitySettings};
use cooperrider_bogie::stability::cycles::{settle, Outcome, SettleOptions};
use cooperrider_bogie::stability::linear::{jacobian, least_damped_mode, steady_state};
use cooperrider_bogie::state::STATES;
use cooperrider_bogie::{Bogie, ContactTable, ModelOptions, Parameters, Setup, SpeedProfile};

fn bogie_at(speed: f64) -> Bogie {
    Bogie::new(
        Parameters::default(),
        project_table(),
        SpeedProfile::constant(speed),
        ModelOptions::default(),
    )
    .unwrap()
}

#[test]
fn steady_state_is_centred_with_a_spin_perturbation() {
    let b = bogie_at(120.0);
    let x = steady_state(&b).unwrap();
    let mut dx = [0.0; STATES];
    b.derivatives(0.0, &x, &mut dx).unwrap();
    assert!(dx.iter().all(|v| v.abs() < 1e-8), "{dx:?}");
    // Centred (lateral, yaw, roll zero) with the spin perturbations non-zero: the
    // rolling radius at the centre differs from r0.
    for i in [0, 4, 6, 8, 12, 14, 16, 20, 22] {
        assert!(x[i].abs() < 1e-12, "state {i} = {}", x[i]);
    }
    assert!(x[24].abs() > 1e-3 && (x[24] - x[25]).abs() < 1e-12);
}

#[test]
fn jacobian_matches_directional_differences_at_two_step_sizes() {
    let b = bogie_at(120.0);
    let x = steady_state(&b).unwrap();
    let j = jacobian(&b, &x, 1.0).unwrap();
    let j_fine = jacobian(&b, &x, 0.1).unwrap();
    // A fixed, non-trivial direction, scaled like the finite-difference steps.
    let v: Vec<f64> = (0..STATES)
        .map(|i| ((i as f64 * 1.7).sin() + 0.3) * if i >= 24 || i % 2 == 1 { 1e-6 } else { 1e-8 })
        .collect();
    for eps in [1.0, 0.1] {
        let mut plus = x;
        let mut minus = x;
        for i in 0..STATES {
            plus[i] += eps * v[i];
            minus[i] -= eps * v[i];
        }
        let (mut fp, mut fm) = ([0.0; STATES], [0.0; STATES]);
        b.derivatives(0.0, &plus, &mut fp).unwrap();
        b.derivatives(0.0, &minus, &mut fm).unwrap();
        let mut worst = 0.0f64;
        let mut scale = 0.0f64;
        for r in 0..STATES {
            let direct = (fp[r] - fm[r]) / (2.0 * eps);
            let via_j: f64 = (0..STATES).map(|c| j[(r, c)] * v[c]).sum();
            worst = worst.max((direct - via_j).abs());
            scale = scale.max(direct.abs());
        }
        eprintln!(
            "directional check at eps = {eps}: {:.2e} of {scale:.2e}",
            worst
        );
        // The model is smooth within one table cell: J·v agrees to 1e-4 of the largest
        // component (rounding of the differences limits it).
        assert!(worst < 1e-4 * scale, "eps {eps}: {worst} of {scale}");
    }
    // The Jacobian does not depend on the step (within one cell).
    let diff = (&j - &j_fine).amax();
    assert!(diff < 1e-4 * j.amax(), "{diff} of {}", j.amax());
}

/// The three characteristic speeds: ordered, bracketed tightly, and each confirmed by
/// an independent check (growth of a small disturbance in time simulation against the
/// eigenvalue, settling runs either side of each bracket).
fn check_characteristic_speeds(table: Arc<ContactTable>) -> StabilityReport {
    let setup = Setup::default();
    let settings = StabilitySettings::default();
    let report = analyse(&setup, &table, &settings).unwrap();
    let (v_c, v_h, v_s) = (&report.critical, report.hopf.speed, &report.symmetry);
    eprintln!(
        "v_C [{:.3}, {:.3}], v_H {v_h:.3} ({:.3} Hz), v_S [{:.3}, {:.3}], ramp collapse {:.2}, growth {:.4} / {:.4}, {:.2} s",
        v_c.low, v_c.high, report.hopf.frequency, v_s.low, v_s.high, report.ramp.collapse, report.growth_below, report.growth_above, report.seconds[4]
    );
    assert!(v_c.high < v_h && v_h < v_s.low, "v_C < v_H < v_S");
    assert!(v_c.high - v_c.low <= 0.05 && v_s.high - v_s.low <= 0.05);
    // Growth of a small disturbance changes sign across v_H, at the rate the linear
    // analysis predicts there (Re λ at v_H ± 1 m/s).
    assert!(report.growth_below < 0.0 && report.growth_above > 0.0);
    let b = Bogie::new(
        Parameters::default(),
        table.clone(),
        SpeedProfile::constant(100.0),
        ModelOptions::default(),
    )
    .unwrap();
    for (speed, rate) in [
        (v_h - 1.0, report.growth_below),
        (v_h + 1.0, report.growth_above),
    ] {
        let mode = least_damped_mode(&b, speed).unwrap();
        assert!(
            (rate - mode.real).abs() < 0.25 * mode.real.abs(),
            "{speed}: {rate} vs {}",
            mode.real
        );
    }
    report
}

#[test]
#[cfg_attr(
    not(reference_data),
    ignore = "needs the reference table in ../shared/data/reference/ (third-party data, absent)"
)]
fn characteristic_speeds_are_ordered_and_consistent() {
    let table = reference_table();
    let report = check_characteristic_speeds(table.clone());
    // The spec: symmetric hunting from about 128 m/s, asymmetric at 135.
    assert!(report.hopf.speed > 120.0 && report.hopf.speed < 128.0);
    assert!(report.symmetry.high < 135.0);
    let setup = Setup::default();
    let (v_c, v_s) = (&report.critical, &report.symmetry);
    // v_C on this table is a fold of the hunting cycle: the cycle collapses to the
    // centred running.
    // The ramp lowers the speed faster than the cycle can follow: its estimate lies
    // below the settled v_C.
    assert!(report.ramp.collapse < v_c.low);
    // The decay to 10 % takes a few more seconds of the ramp.
    assert!(report.ramp.decayed < report.ramp.collapse);
    // Bracket consistency for v_C: started on the cycle (as the down-sweep reached it at
    // the bracket's top), 0.5 m/s above the bracket the cycle persists, 0.5 m/s below it
    // collapses.
    let options = SettleOptions::default();
    let at = |v: f64| Setup {
        speed: SpeedProfile::constant(v),
        ..setup.clone()
    };
    let start = Some(v_c.cycle_at_high);
    // Near the fold the cycle's basin is small, so "above" is followed by continuation
    // in 0.05 m/s steps; "below" starts straight from the cycle at the bracket's top.
    let mut state = start;
    for k in 1..=10 {
        let run = settle(&at(v_c.high + 0.05 * k as f64), &table, state, &options).unwrap();
        assert!(
            run.outcome.is_hunting(&options),
            "{}: {:?}",
            v_c.high + 0.05 * k as f64,
            run.outcome
        );
        state = Some(run.as_start());
    }
    let below = settle(&at(v_c.low - 0.5), &table, start, &options).unwrap();
    assert!(
        matches!(below.outcome, Outcome::Decayed),
        "{:?}",
        below.outcome
    );
    // The cycle detectors on real runs either side of v_S.
    for (speed, symmetric) in [(v_s.low - 0.3, true), (v_s.high + 0.3, false)] {
        let run = settle(&at(speed), &table, None, &options).unwrap();
        let Outcome::Settled(cycle) = run.outcome else {
            panic!("{speed}: {:?}", run.outcome)
        };
        assert_eq!(cycle.is_symmetric(), symmetric, "{speed}: {cycle:?}");
    }
}

/// The project's table: the nominal geometry's higher conicity puts v_H far lower
/// (56.4 m/s in docs/stability.md); the growth-rate check inside confirms it
/// independently of the eigenvalue search.
#[test]
fn characteristic_speeds_of_the_project_table() {
    let table = project_table();
    let report = check_characteristic_speeds(table.clone());
    assert!(
        (report.hopf.speed - 56.42).abs() < 0.1,
        "v_H = {} (docs/stability.md: 56.42 m/s)",
        report.hopf.speed
    );
    // The JSON of `bogie stability --json` carries these figures and names the table.
    let json = report.to_json(
        &table,
        &StabilitySettings::default(),
        &Parameters::default(),
    );
    assert_eq!(json["table_sha256"], table.sha256());
    assert_eq!(json["v_H"], report.hopf.speed);
    assert_eq!(json["v_C_ramp"], report.ramp.collapse);
    assert_eq!(json["v_C_ramp_decayed"], report.ramp.decayed);
    assert_eq!(json["v_C"][0], report.critical.low);
    assert!(report.ramp.decayed < report.ramp.collapse);
}

#[test]
#[cfg_attr(
    not(reference_data),
    ignore = "needs the reference table in ../shared/data/reference/ (third-party data, absent)"
)]
fn down_sweep_keeps_hunting_below_v_h_where_the_up_sweep_is_centred() {
    let table = reference_table();
    // 1 m/s steps, as `bogie bifurcation` does by default: the down-sweep follows the
    // cycle (a step of 5 m/s can throw the motion out of the cycle's basin near 85 m/s).
    let speeds: Vec<f64> = (0..=65).map(|k| 70.0 + k as f64).collect();
    let points = bifurcation(
        &Setup::default(),
        &table,
        &speeds,
        &SettleOptions::default(),
    )
    .unwrap();
    for v in [70.0, 100.0, 120.0] {
        let up = points.iter().find(|p| p.up && p.speed == v).unwrap();
        let down = points.iter().find(|p| !p.up && p.speed == v).unwrap();
        assert!(
            up.amplitude[0] < 1e-6,
            "up-sweep at {v}: {:?}",
            up.amplitude
        );
        assert!(
            down.amplitude[0] > 4e-3,
            "down-sweep at {v}: {:?}",
            down.amplitude
        );
    }
    let top = points.iter().find(|p| !p.up && p.speed == 135.0).unwrap();
    assert!(
        top.amplitude[0] > 4e-3 && top.offset[0].abs() > 1e-4,
        "asymmetric at 135: {top:?}"
    );
}

/// Coexistence below v_H on the project's table (v_H = 56.4 m/s): at 48 m/s the
/// centred running is stable, so a disturbance of 0.1 mm, within the tread contact,
/// dies out; a disturbance of 1 mm, beyond the tread contact jump at 0.22–0.23 mm,
/// settles on a cycle just wider than the jump, off the flanges (jumps at 5.0 and 6.3 mm).
#[test]
fn project_table_below_v_h_small_disturbances_decay_and_large_ones_settle_on_a_cycle() {
    let options = SettleOptions::default();
    let table = project_table();
    let at = |disturbance: f64| Setup {
        speed: SpeedProfile::constant(48.0),
        disturbances: vec![cooperrider_bogie::Disturbance {
            value: disturbance,
            ..cooperrider_bogie::Disturbance::DEFAULT
        }],
        ..Setup::default()
    };
    let small = settle(&at(1e-4), &table, None, &options).unwrap();
    assert!(
        matches!(small.outcome, Outcome::Decayed),
        "{:?}",
        small.outcome
    );
    let large = settle(&at(1e-3), &table, None, &options).unwrap();
    let Outcome::Settled(cycle) = large.outcome else {
        panic!("{:?}", large.outcome)
    };
    eprintln!("48 m/s, 1 mm: {cycle:?}");
    // The disturbed front wheelset swings just beyond the jump (the rear one, lightly
    // coupled through the frame, far less).
    let front = cycle.amplitude[0];
    assert!(front > 2.3e-4 && front < 3e-4, "front amplitude {front}");
    assert!(cycle.amplitude[1] < front, "{cycle:?}");
    assert!(cycle.is_symmetric(), "{cycle:?}");
}

/// Parameters that raise v_H to 131 m/s raise v_S above the default start of the v_C
/// sweep (135 m/s): there the 1 mm disturbance settles on the small cycle born at v_H,
/// whose collapse (about 130 m/s) is not v_C. The analysis then starts the sweep and the
/// ramp above v_S, on the flange cycle, and finds its fold far below v_H, as with the
/// default parameters.
#[test]
#[cfg_attr(
    not(reference_data),
    ignore = "needs the reference table in ../shared/data/reference/ (third-party data, absent)"
)]
fn v_c_sweep_starts_above_v_s_when_the_parameters_raise_it() {
    let mut setup = Setup::default();
    for (name, value) in [("k2", 4.0106e6), ("D3", 483_333.0), ("k6", 2.981e6)] {
        setup.params.assign(name, value).unwrap();
    }
    let table = reference_table();
    let settings = StabilitySettings::default();
    let report = analyse(&setup, &table, &settings).unwrap();
    let (v_c, v_h, v_s) = (&report.critical, report.hopf.speed, &report.symmetry);
    eprintln!(
        "v_C [{:.3}, {:.3}], v_H {v_h:.3}, v_S [{:.3}, {:.3}], started at {}",
        v_c.low, v_c.high, v_s.low, v_s.high, report.sweep_start
    );
    assert!(
        v_s.high + 2.0 > settings.sweep_start,
        "the case this test is about"
    );
    assert!(report.sweep_start > v_s.high && report.ramp_speed == report.sweep_start);
    assert!(
        v_c.high < v_h - 40.0,
        "v_C {} is the flange cycle's fold",
        v_c.high
    );
    assert!(report.ramp.collapse < v_c.low);
    let json = report.to_json(&table, &settings, &setup.params);
    assert_eq!(json["settings"]["v_C_sweep_start"], report.sweep_start);
}
