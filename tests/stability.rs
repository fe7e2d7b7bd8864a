//! Stability analysis on the project's table and, for the spec's figures, on the
//! reference table (those tests are reported as ignored when `../shared/` is absent).

mod common;

use std::sync::Arc;

use common::{project_table, reference_table};
use cooperrider_bogie::bogie::state::STATES;
use cooperrider_bogie::stability::analysis::{
    analyse, bifurcation, on_the_ramps_branch, StabilitySettings, BRANCH_GAP,
};
use cooperrider_bogie::stability::analysis::{StabilityReport, LARGER_START};
use cooperrider_bogie::stability::critical_speeds::{
    critical_speed, CriticalSpeed, SymmetryBreaking,
};
use cooperrider_bogie::stability::cycles::{settle, Outcome, SettleOptions};
use cooperrider_bogie::stability::linear::{hopf_speed, jacobian, least_damped_mode, steady_state};
use cooperrider_bogie::stability::ramp::{ramp_estimate, RampEstimate};
use cooperrider_bogie::support::progress::Silent;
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
        .map(|i| {
            (libm::sin(i as f64 * 1.7) + 0.3) * if i >= 24 || i % 2 == 1 { 1e-6 } else { 1e-8 }
        })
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
    let (v_c, ramp, v_s, growth) = parts(&report);
    let v_h = report.hopf.as_ref().expect("v_H").speed;
    eprintln!(
        "v_C [{:.3}, {:.3}], v_H {v_h:.3} ({:.3} Hz), v_S [{:.3}, {:.3}], ramp collapse {:.2}, growth {:.4} / {:.4}, {:.2} s",
        v_c.low, v_c.high, report.hopf.as_ref().expect("v_H").frequency, v_s.low, v_s.high, ramp.collapse, growth.0, growth.1, report.seconds[4]
    );
    assert!(v_c.high < v_h && v_h < v_s.low, "v_C < v_H < v_S");
    assert!(v_c.high - v_c.low <= 0.05 && v_s.high - v_s.low <= 0.05);
    // Growth of a small disturbance changes sign across v_H, at the rate the linear
    // analysis predicts there (Re λ at v_H ± 1 m/s).
    assert!(growth.0 < 0.0 && growth.1 > 0.0);
    let b = Bogie::new(
        Parameters::default(),
        table.clone(),
        SpeedProfile::constant(100.0),
        ModelOptions::default(),
    )
    .unwrap();
    for (speed, rate) in [(v_h - 1.0, growth.0), (v_h + 1.0, growth.1)] {
        let mode = least_damped_mode(&b, speed).unwrap();
        assert!(
            (rate - mode.real).abs() < 0.25 * mode.real.abs(),
            "{speed}: {rate} vs {}",
            mode.real
        );
    }
    report
}

/// The nonlinear parts of a report, each of which must have worked.
fn parts(
    report: &StabilityReport,
) -> (&CriticalSpeed, &RampEstimate, &SymmetryBreaking, (f64, f64)) {
    assert!(report.errors().is_empty(), "{:?}", report.errors());
    match (
        &report.critical,
        &report.ramp,
        &report.symmetry,
        &report.growth,
    ) {
        (Ok(c), Ok(r), Some(Ok(s)), Ok(g)) => (c, r, s, *g),
        _ => unreachable!("errors() lists every failed part; v_S is defined on the straight"),
    }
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
    assert!(
        report.hopf.as_ref().expect("v_H").speed > 120.0
            && report.hopf.as_ref().expect("v_H").speed < 128.0
    );
    let (v_c, ramp, v_s, _) = parts(&report);
    assert!(v_s.high < 135.0);
    // Below the flange cycle's fold nothing hunts: the disturbed start 1 m/s below v_C
    // decays, so there is no lower branch.
    let (lower, failed) = &report.lower_branches;
    assert!(lower.is_empty() && failed.is_none(), "{failed:?}");
    let setup = Setup::default();
    // v_C on this table is a fold of the hunting cycle: the cycle collapses to the
    // centred running.
    // The ramp lowers the speed faster than the cycle can follow: its estimate lies
    // below the settled v_C.
    assert!(ramp.collapse < v_c.low);
    // The decay to 10 % takes a few more seconds of the ramp.
    assert!(ramp.decayed < ramp.collapse);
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
        (report.hopf.as_ref().expect("v_H").speed - 56.42).abs() < 0.1,
        "v_H = {} (docs/stability.md: 56.42 m/s)",
        report.hopf.as_ref().expect("v_H").speed
    );
    // The JSON of `bogie stability --json` carries these figures and names the table.
    let json = report.to_json(
        &table,
        &StabilitySettings::default(),
        &Parameters::default(),
    );
    let (v_c, ramp, _, _) = parts(&report);
    assert_eq!(json["table_sha256"], table.sha256());
    assert_eq!(json["v_H"], report.hopf.as_ref().expect("v_H").speed);
    assert_eq!(json["v_C_ramp"], ramp.collapse);
    assert_eq!(json["v_C_ramp_decayed"], ramp.decayed);
    assert_eq!(json["v_C"][0], v_c.low);
    assert_eq!(json["errors"], serde_json::json!({}));
    assert!(ramp.decayed < ramp.collapse);
    // Below v_C another form of the small cycle hunts (docs/stability.md, "Three
    // branches of v_C"): the disturbed start 1 m/s below v_C hunts, and its own v_C is
    // lower still; below that one the 1 mm start decays and a 3 mm start reaches the
    // tread-jump cycle, whose fold is the lowest branch's (23.6–25.6 m/s over k2 ± 10 %);
    // the JSON names each, its start, and the lowest found.
    let (lower, failed) = &report.lower_branches;
    assert!(failed.is_none(), "{failed:?}");
    println!(
        "lower branches: {:?}",
        lower
            .iter()
            .map(|l| ([l.critical.low, l.critical.high], l.disturbance_scale))
            .collect::<Vec<_>>()
    );
    let first = &lower
        .first()
        .expect("a lower branch below the spec's v_C")
        .critical;
    assert_eq!(first.start, v_c.low - 1.0);
    assert!(first.runs[0].1, "its start hunts: {:?}", first.runs[0]);
    assert!(first.high < first.start && first.high < v_c.low - 1.0);
    assert_eq!(json["v_C_lower_branches"][0]["v_C"][1], first.high);
    let lowest = lower.last().unwrap();
    assert_eq!(lowest.disturbance_scale, LARGER_START);
    assert!(
        lowest.critical.runs[0].1,
        "its start hunts: {:?}",
        lowest.critical.runs[0]
    );
    let (low, high) = (lowest.critical.low, lowest.critical.high);
    assert!(
        low > 23.6 && high < 25.6,
        "the lowest branch at [{low}, {high}] m/s"
    );
    assert_eq!(json["v_C_lowest"], serde_json::json!([low, high]));
    let last = lower.len() - 1;
    assert_eq!(
        json["v_C_lower_branches"][last]["start_disturbance_scale"],
        LARGER_START
    );
}

#[test]
fn the_diagram_reports_each_point_of_both_sweeps() {
    let tally = common::Tally::default();
    let short = SettleOptions {
        max_time: 4.0,
        ..SettleOptions::default()
    };
    let points = bifurcation(
        &Setup::default(),
        &project_table(),
        &[40.0, 60.0, 80.0],
        &short,
        &tally,
    )
    .unwrap();
    assert_eq!(points.len(), 6);
    tally.assert_complete(6);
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
        &Silent,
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
    let (v_c, ramp, v_s, _) = parts(&report);
    let v_h = report.hopf.as_ref().expect("v_H").speed;
    eprintln!(
        "v_C [{:.3}, {:.3}], v_H {v_h:.3}, v_S [{:.3}, {:.3}], started at {}",
        v_c.low, v_c.high, v_s.low, v_s.high, v_c.start
    );
    assert!(
        v_s.high + 2.0 > settings.sweep_start,
        "the case this test is about"
    );
    assert!(v_c.start > v_s.high && ramp.speed == v_c.start);
    assert!(
        v_c.high < v_h - 40.0,
        "v_C {} is the flange cycle's fold",
        v_c.high
    );
    assert!(ramp.collapse < v_c.low);
    let json = report.to_json(&table, &settings, &setup.params);
    assert_eq!(json["settings"]["v_C_sweep_start"], v_c.start);
    // The JSON names the integrator the simulations ran with.
    assert_eq!(json["settings"]["method"], "dopri5");
    assert_eq!(json["settings"]["rtol"], setup.integrator.rtol);
}

/// A sample of `studies/reference_v_C_morris.toml`: each of k1, k2, k4, k6, D2, D3 at
/// one of the design's four levels (0..=3) of its ±10 % range, the rest the spec's.
/// (The levels exactly: irregular motion amplifies the last digit.)
fn morris_setup(levels: [u8; 6]) -> Setup {
    let ranges = [
        ("k1", 1.6407e6, 2.0053e6),
        ("k2", 3.2814e6, 4.0106e6),
        ("k4", 164_070.0, 200_530.0),
        ("k6", 2.439e6, 2.981e6),
        ("D2", 26_280.0, 32_120.0),
        ("D3", 450_000.0, 550_000.0),
    ];
    let mut setup = Setup::default();
    for ((name, low, high), level) in ranges.into_iter().zip(levels) {
        let value = low + f64::from(level) / 3.0 * (high - low);
        setup.params.assign(name, value).unwrap();
    }
    setup
}

/// Soft primary springs (k1 −10 %): at 135 m/s the flange motion is irregular, bursts
/// that collapse to 0.2 mm and grow back to 5.9 mm; before the irregular motion counted
/// as hunting and the sweep could restart on the ramp's branch, this sample gave "v_C" =
/// 123.6 m/s, the fold of the small cycle born at v_H. v_C is the flange cycle's fold, a
/// few m/s above the ramp's collapse as with the default parameters, and the bracket is
/// real.
#[test]
#[cfg_attr(
    not(reference_data),
    ignore = "needs the reference table in ../shared/data/reference/ (third-party data, absent)"
)]
fn v_c_is_the_fold_of_the_flange_cycle_after_irregular_motion_at_the_start() {
    let setup = morris_setup([0, 1, 2, 1, 1, 1]);
    let table = reference_table();
    let report = analyse(&setup, &table, &StabilitySettings::default()).unwrap();
    let (v_c, ramp, v_s, _) = parts(&report);
    let v_h = report.hopf.as_ref().expect("v_H").speed;
    eprintln!(
        "v_H {v_h:.2}, other fold {:?}, v_C [{:.3}, {:.3}] from {}, ramp {:.2}, v_S {:.2}",
        report.upper_fold, v_c.low, v_c.high, v_c.start, ramp.collapse, v_s.high
    );
    assert!(v_c.high < v_h - 40.0);
    assert!(v_c.low > ramp.collapse && v_c.low - ramp.collapse < BRANCH_GAP);
    if let Some((low, high)) = report.upper_fold {
        assert!(high < v_h && low > v_h - 2.0, "the small cycle's fold");
    }
    // From the cycle at the bracket's top, 0.5 m/s below it the motion dies.
    let below = Setup {
        speed: SpeedProfile::constant(v_c.low - 0.5),
        ..setup.clone()
    };
    let run = settle(
        &below,
        &table,
        Some(v_c.cycle_at_high),
        &SettleOptions::default(),
    )
    .unwrap();
    assert!(matches!(run.outcome, Outcome::Decayed), "{:?}", run.outcome);
}

/// A sweep started between v_H and v_S (129 m/s, default parameters) follows the small
/// symmetric cycle born at v_H and finds its fold just below v_H. Its fold lies far
/// above the ramp's collapse, so the sweep runs again from the ramp's state on the
/// flange branch, and finds the default analysis's v_C (both sweeps step through
/// multiples of 5 m/s).
#[test]
#[cfg_attr(
    not(reference_data),
    ignore = "needs the reference table in ../shared/data/reference/ (third-party data, absent)"
)]
fn a_sweep_on_another_branch_runs_again_on_the_ramps_branch() {
    let setup = Setup::default();
    let table = reference_table();
    let s = StabilitySettings::default();
    let small = critical_speed(
        &setup,
        &table,
        None,
        129.0,
        129.0,
        s.sweep_step,
        s.bracket,
        &s.settle,
    )
    .unwrap();
    let ramp = ramp_estimate(
        &setup,
        &table,
        135.0,
        126.37,
        135.0,
        s.sweep_step,
        s.ramp_hold,
        s.ramp_deceleration,
        0.5,
    )
    .unwrap();
    eprintln!(
        "small cycle's fold [{:.3}, {:.3}], ramp {:.3}, {} ramp states",
        small.low,
        small.high,
        ramp.collapse,
        ramp.states.len()
    );
    assert!(
        small.low > 120.0 && small.high < 126.37,
        "the small cycle's fold below v_H"
    );
    // The ramp kept a state at every multiple of 5 m/s on its way down.
    let speeds: Vec<f64> = ramp
        .states
        .iter()
        .map(|x| (x.speed / 5.0).floor() * 5.0)
        .collect();
    assert!(
        speeds.windows(2).all(|w| w[0] - w[1] == 5.0) && speeds[0] == 135.0,
        "{speeds:?}"
    );
    let flange = on_the_ramps_branch(&setup, &table, &s, &small, &ramp).expect("a lower fold");
    let full = analyse(&setup, &table, &s).unwrap();
    let (v_c, _, _, _) = parts(&full);
    assert!(full.upper_fold.is_none());
    // The same fold to the search's tolerance: the brackets overlap, each end within it
    // (the last bisection probe near the fold depends on the state it starts from).
    assert!(flange.low < v_c.high && v_c.low < flange.high, "{flange:?}");
    assert!(
        (flange.low - v_c.low).abs() <= s.bracket && (flange.high - v_c.high).abs() <= s.bracket
    );
    assert!(flange.start >= ramp.collapse + BRANCH_GAP);
    // No second run where the sweep already found the ramp's branch.
    assert!(on_the_ramps_branch(&setup, &table, &s, v_c, &ramp).is_none());
}

/// Soft springs and low damping (k1, k2, D2, D3 at their lowest levels, k4 high): the
/// motion leaves the ±17 mm table during the v_S search (flange climbing), which counts
/// as above v_S; and during the ramp's hold at 135 m/s (above v_H) the irregular
/// motion dips below half its amplitude and grows back, which is not the collapse.
#[test]
#[cfg_attr(
    not(reference_data),
    ignore = "needs the reference table in ../shared/data/reference/ (third-party data, absent)"
)]
fn v_s_counts_flange_climbing_above_it_and_the_ramp_ignores_dips_above_v_h() {
    let setup = morris_setup([2, 0, 3, 1, 0, 0]);
    let table = reference_table();
    let report = analyse(&setup, &table, &StabilitySettings::default()).unwrap();
    let (v_c, ramp, v_s, _) = parts(&report);
    let v_h = report.hopf.as_ref().expect("v_H").speed;
    eprintln!(
        "v_H {v_h:.2}, v_S [{:.3}, {:.3}] derailed at {:?}, v_C [{:.3}, {:.3}], ramp {:.2} / {:.2}",
        v_s.low, v_s.high, v_s.derailed, v_c.low, v_c.high, ramp.collapse, ramp.decayed
    );
    assert!(!v_s.derailed.is_empty());
    assert!(v_s.derailed.iter().all(|&v| v >= v_s.high));
    assert!(v_h < v_s.low && v_s.high - v_s.low <= 0.05);
    assert!(ramp.collapse < v_h && ramp.decayed < ramp.collapse);
    assert!(v_c.low > ramp.collapse && v_c.low - ramp.collapse < BRANCH_GAP);
}

/// The bogie on the project's table with the primary lateral spring `k1`.
fn bogie_with_k1(k1: f64) -> Bogie {
    let mut params = Parameters::default();
    params.assign("k1", k1).unwrap();
    Bogie::new(
        params,
        project_table(),
        SpeedProfile::constant(135.0),
        ModelOptions::default(),
    )
    .unwrap()
}

/// A primary lateral spring stiffened towards rigid (1e9 to 1e15 N/m) leaves v_H at its
/// rigid limit, 56.45 m/s on the project's table. Beyond (a typing error such as 1e20
/// or 1e30 for 1e3 kN/m), the Jacobian's differences and eigenvalues are rounding: the
/// analysis used to report v_H = 40.99 m/s at 1e20, 55.00 at 1e25 and 20.00 at 1e30,
/// from modes of up to megahertz growing at up to 1e7 1/s. It now refuses a v_H that a
/// second way of computing the modes does not confirm.
#[test]
fn v_h_is_refused_where_the_linearisation_does_not_resolve_it() {
    let hopf = |k1| hopf_speed(&bogie_with_k1(k1), 20.0, 200.0, 36, 0.01, 1);
    let rigid = hopf(1e9).unwrap().0.speed;
    assert!((rigid - 56.45).abs() < 0.01, "{rigid}");
    for k1 in [1e13, 1e15] {
        let v_h = hopf(k1).unwrap().0.speed;
        assert!(
            (v_h - rigid).abs() < 0.01,
            "k1 = {k1:e}: {v_h} against {rigid}"
        );
    }
    // Where the bracket lands is rounding too, so only the message is asserted.
    for k1 in [1e20, 1e25, 1e30] {
        let err = hopf(k1).unwrap_err();
        let start =
            "the linearisation does not resolve v_H: the least-damped mode's real part at V = ";
        assert!(err.starts_with(start), "k1 = {k1:e}: {err}");
        assert!(
            err.contains("with the Jacobian's finite-difference steps halved and its eigenvalues computed another way"),
            "{err}"
        );
    }
    let (ok, stdout, stderr) = common::bogie(&["stability", "--linear-only", "--set", "k1=1e30"]);
    assert!(!ok, "{stdout}");
    assert!(!stdout.contains("v_H"), "{stdout}");
    assert!(
        stderr.contains("bogie: error: the linearisation does not resolve v_H"),
        "{stderr}"
    );
}

/// An r0 a few millimetres from the table's rolling radius at the centre (0.42486 m on
/// the project's table) leaves the centred running rolling without longitudinal creep,
/// at a spin perturbation of V/r − V/r0. Newton used to start from β̇ = 0, where the
/// creep saturates and the spins' rows of its Jacobian vanish: "steady state: singular
/// Jacobian". It now starts rolling, and v_H follows r0 smoothly: a smaller r0 lowers
/// the wheelsets against the frame, which unloads the primary springs and loads the
/// wheels.
#[test]
fn an_r0_off_the_tables_radius_has_a_rolling_steady_state_and_a_v_h() {
    use cooperrider_bogie::bogie::equilibrium::rolling_spin;
    use cooperrider_bogie::bogie::report::Snapshot;
    use cooperrider_bogie::bogie::state::Body;
    use cooperrider_bogie::table::Side;
    let mut v_h = Vec::new();
    for r0 in [0.42, 0.425, 0.43] {
        let mut params = Parameters::default();
        params.assign("r0", r0).unwrap();
        let b = Bogie::new(
            params,
            project_table(),
            SpeedProfile::constant(120.0),
            ModelOptions::default(),
        )
        .unwrap();
        let x = steady_state(&b).unwrap();
        let spin = rolling_spin(&b).unwrap();
        // The spin is ω's shortfall against the table's radius: positive where r0 is the
        // larger.
        let radius = -project_table().wheel(Side::Left, 0.0).unwrap().rwz;
        assert!(
            spin * (r0 - radius) > 0.0,
            "r0 = {r0}, table {radius}: {spin}"
        );
        assert!(
            (x[24] - spin).abs() < 1e-6 && (x[25] - spin).abs() < 1e-6,
            "{} {} {spin}",
            x[24],
            x[25]
        );
        let snapshot = Snapshot::evaluate(&b, 0.0, &x).unwrap();
        for wheelset in Body::WHEELSETS {
            for side in Side::BOTH {
                let xi_x = snapshot.wheel(wheelset, side).xi_x;
                assert!(
                    xi_x.abs() < 1e-9,
                    "r0 = {r0}: {wheelset:?} {side:?} xi_x = {xi_x}"
                );
            }
        }
        v_h.push(hopf_speed(&b, 20.0, 200.0, 36, 0.01, 1).unwrap().0.speed);
    }
    assert!(v_h[0] < v_h[1] && v_h[1] < v_h[2], "{v_h:?}");
    assert!(
        (v_h[1] - 56.42).abs() < 0.01 && (v_h[2] - v_h[0]).abs() < 0.2,
        "{v_h:?}"
    );
}

/// A point of the v_C Morris study on the project's table (k2 −7 %, D3 −4 %) where v_C,
/// the ramp and v_S all failed: the settled cycle stays symmetric up to the v_S search's
/// top, so there was no bracket, and v_C and the ramp were withheld as unchecked. The
/// symmetric cycle is then the only one to start on: every figure is reported, v_S as
/// lying above the search's top, and the analysis is complete (exit status 0).
#[test]
fn a_cycle_symmetric_up_to_the_search_top_gives_every_figure() {
    let (ok, stdout, stderr) = common::bogie(&[
        "stability",
        "--json",
        "--threads",
        "2",
        "--set",
        "k2=3387164.2865891643",
        "--set",
        "D3=479625.56804866967",
    ]);
    assert!(ok, "{stderr}");
    let json: serde_json::Value = serde_json::from_str(&stdout).expect(&stderr);
    assert!(json["v_S"].is_null(), "{stdout}");
    assert_eq!(json["v_S_above"].as_f64(), Some(200.0), "{stdout}");
    assert!(
        json["errors"].as_object().is_some_and(|e| e.is_empty()),
        "{stdout}"
    );
    let v_h = json["v_H"].as_f64().expect("v_H");
    let v_c = json["v_C"][1].as_f64().expect("v_C");
    let ramp = json["v_C_ramp"].as_f64().expect("the ramp's v_C");
    assert!(v_c < v_h && ramp < json["settings"]["ramp"]["speed"].as_f64().unwrap());
}
