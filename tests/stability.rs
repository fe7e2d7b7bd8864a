//! Stability analysis on the reference table (each test skips when it is absent).

mod common;

use common::reference_table;
use cooperrider_bogie::stability::analysis::{analyse, bifurcation, StabilitySettings};
use cooperrider_bogie::stability::cycles::{settle, Outcome, SettleOptions};
use cooperrider_bogie::stability::linear::{jacobian, least_damped_mode, steady_state};
use cooperrider_bogie::state::STATES;
use cooperrider_bogie::{Bogie, ModelOptions, Parameters, Setup, SpeedProfile};

fn bogie_at(speed: f64) -> Option<Bogie> {
    let table = reference_table()?;
    Some(
        Bogie::new(
            Parameters::default(),
            table,
            SpeedProfile::constant(speed),
            ModelOptions::default(),
        )
        .unwrap(),
    )
}

#[test]
fn steady_state_is_centred_with_a_spin_perturbation() {
    let Some(b) = bogie_at(120.0) else { return };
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
    let Some(b) = bogie_at(120.0) else { return };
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

#[test]
fn characteristic_speeds_are_ordered_and_consistent() {
    let Some(table) = reference_table() else {
        return;
    };
    let setup = Setup::default();
    let settings = StabilitySettings::default();
    let report = analyse(&setup, &table, &settings).unwrap();
    let (v_c, v_h, v_s) = (report.critical, report.hopf.speed, report.symmetry);
    eprintln!(
        "v_C [{:.3}, {:.3}], v_H {v_h:.3} ({:.3} Hz), v_S [{:.3}, {:.3}], ramp {:.2}, growth {:.4} / {:.4}, {:.2} s",
        v_c.low, v_c.high, report.hopf.frequency, v_s.low, v_s.high, report.ramp, report.growth_below, report.growth_above, report.seconds[4]
    );
    assert!(v_c.high < v_h && v_h < v_s.low, "v_C < v_H < v_S");
    assert!(v_c.high - v_c.low <= 0.05 && v_s.high - v_s.low <= 0.05);
    // The spec: symmetric hunting from about 128 m/s, asymmetric at 135.
    assert!(v_h > 120.0 && v_h < 128.0 && v_s.high < 135.0);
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
    // The ramp lowers the speed faster than the cycle can follow: its estimate lies
    // below the settled v_C.
    assert!(report.ramp < v_c.low);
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

#[test]
fn down_sweep_keeps_hunting_below_v_h_where_the_up_sweep_is_centred() {
    let Some(table) = reference_table() else {
        return;
    };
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
