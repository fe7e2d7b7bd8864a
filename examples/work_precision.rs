//! Work-precision study (issue 11, first part): error against CPU time of the engine's
//! DOPRI5 and of diffsol's methods (Tsit45, ESDIRK34, TR-BDF2, BDF) on the bogie, over
//! a range of tolerances.
//!
//! ```sh
//! cargo run --release --features diffsol-study --example work_precision -- TABLE SPEED [T_END]
//! ```
//!
//! The error is the largest deviation of the three lateral displacements (front, rear,
//! frame), sampled every 1 ms over [0, T_END] (default 2 s), from the engine's DOPRI5 at
//! rtol = atol = 1e-12; the reference is confirmed by diffsol's Tsit45 at 1e-11. CPU
//! time is the median of three runs (thread CPU time). diffsol's implicit methods get
//! J·v by a forward difference of the right-hand side (two evaluations, counted).
//! Prints one CSV row per method and tolerance.

use std::cell::Cell;
use std::sync::Arc;

use cooperrider_bogie::bench::thread_cpu_seconds;
use cooperrider_bogie::bogie::state::{position_index, Body, Coordinate, STATES};
use cooperrider_bogie::integrator::IntegratorOptions;
use cooperrider_bogie::{Bogie, ContactTable, Setup, SpeedProfile};
use diffsol::{NalgebraLU, NalgebraMat, OdeBuilder, OdeSolverMethod};

type Lateral = Vec<[f64; 3]>;

const SAMPLE: f64 = 1e-3;

fn lateral_indices() -> [usize; 3] {
    [Body::Front, Body::Rear, Body::Frame].map(|b| position_index(b, Coordinate::Lateral))
}

/// The engine's DOPRI5 at `tol`: the lateral displacements, CPU seconds, evaluations.
fn engine(
    setup: &Setup,
    table: &Arc<ContactTable>,
    t_end: f64,
    tol: f64,
) -> Result<(Lateral, f64, u64), String> {
    let setup = Setup {
        integrator: IntegratorOptions {
            rtol: tol,
            atol: tol,
            ..IntegratorOptions::default()
        },
        ..setup.clone()
    };
    let idx = lateral_indices();
    let mut simulation = setup.build(table.clone()).map_err(|e| e.to_string())?;
    let mut out = Vec::new();
    let start = thread_cpu_seconds();
    simulation
        .run(t_end, SAMPLE, |_t, x| {
            out.push(idx.map(|i| x[i]));
            Ok(())
        })
        .map_err(|e| e.to_string())?;
    Ok((
        out,
        thread_cpu_seconds() - start,
        simulation.statistics().rhs_evaluations,
    ))
}

/// One of diffsol's methods at `tol`.
fn diffsol_run(
    method: &str,
    bogie: &Bogie,
    x0: &[f64; STATES],
    t_end: f64,
    tol: f64,
) -> Result<(Lateral, f64, u64), String> {
    let evaluations = Cell::new(0u64);
    let rhs = |x: &[f64], _p: &[f64], t: f64, y: &mut [f64]| {
        evaluations.set(evaluations.get() + 1);
        let mut d = [0.0; STATES];
        match x.try_into().map(|x| bogie.derivatives(t, x, &mut d)) {
            Ok(Ok(())) => y.copy_from_slice(&d),
            _ => y.fill(f64::NAN),
        }
    };
    let jacobian_times = |x: &[f64], _p: &[f64], t: f64, v: &[f64], y: &mut [f64]| {
        evaluations.set(evaluations.get() + 2);
        let norm = v.iter().map(|a| a * a).sum::<f64>().sqrt();
        let Ok(x): Result<&[f64; STATES], _> = x.try_into() else {
            return y.fill(f64::NAN);
        };
        if norm == 0.0 {
            return y.fill(0.0);
        }
        let eps = 1e-7 / norm;
        let mut shifted = *x;
        for i in 0..STATES {
            shifted[i] += eps * v[i];
        }
        let (mut f0, mut f1) = ([0.0; STATES], [0.0; STATES]);
        if bogie.derivatives(t, x, &mut f0).is_err()
            || bogie.derivatives(t, &shifted, &mut f1).is_err()
        {
            return y.fill(f64::NAN);
        }
        for i in 0..STATES {
            y[i] = (f1[i] - f0[i]) / eps;
        }
    };
    let mut problem = OdeBuilder::<NalgebraMat<f64>>::new()
        .rtol(tol)
        .atol([tol])
        .rhs_implicit(&rhs, &jacobian_times)
        .init(|_p, _t, y| y.copy_from_slice(x0), STATES)
        .build()
        .map_err(|e| e.to_string())?;
    // diffsol stops after 5 000 steps by default; DOPRI5 at 1e-6 takes 1 500 per 2 s.
    problem.ode_options.max_number_timesteps = 100_000_000;
    let times: Vec<f64> = (0..=((t_end / SAMPLE).round() as usize))
        .map(|k| k as f64 * SAMPLE)
        .collect();
    let start = thread_cpu_seconds();
    let solution = match method {
        "tsit45" => problem.tsit45().and_then(|mut s| s.solve_dense(&times)),
        "esdirk34" => problem
            .esdirk34::<NalgebraLU<f64>>()
            .and_then(|mut s| s.solve_dense(&times)),
        "tr_bdf2" => problem
            .tr_bdf2::<NalgebraLU<f64>>()
            .and_then(|mut s| s.solve_dense(&times)),
        "bdf" => problem
            .bdf::<NalgebraLU<f64>>()
            .and_then(|mut s| s.solve_dense(&times)),
        other => return Err(format!("unknown method {other}")),
    }
    .map_err(|e| e.to_string())?
    .0;
    let cpu = thread_cpu_seconds() - start;
    let idx = lateral_indices();
    let lateral = (0..times.len())
        .map(|j| idx.map(|i| solution[(i, j)]))
        .collect();
    Ok((lateral, cpu, evaluations.get()))
}

fn deviation(a: &Lateral, b: &Lateral) -> f64 {
    a.iter()
        .zip(b)
        .flat_map(|(p, q)| (0..3).map(move |k| (p[k] - q[k]).abs()))
        .fold(0.0, f64::max)
}

fn median3(
    mut run: impl FnMut() -> Result<(Lateral, f64, u64), String>,
) -> Result<(Lateral, f64, u64), String> {
    let mut cpu = Vec::new();
    let mut last = None;
    for _ in 0..3 {
        let (lateral, seconds, evaluations) = run()?;
        cpu.push(seconds);
        last = Some((lateral, evaluations));
    }
    cpu.sort_by(f64::total_cmp);
    let (lateral, evaluations) = last.ok_or("no run")?;
    Ok((lateral, cpu[1], evaluations))
}

fn main() -> Result<(), String> {
    let args: Vec<String> = std::env::args().collect();
    let (Some(table_path), Some(speed)) =
        (args.get(1), args.get(2).and_then(|s| s.parse::<f64>().ok()))
    else {
        return Err("usage: work_precision TABLE SPEED [T_END]".into());
    };
    let t_end = args.get(3).and_then(|s| s.parse().ok()).unwrap_or(2.0);
    let table = Arc::new(
        ContactTable::from_file(std::path::Path::new(table_path)).map_err(|e| e.to_string())?,
    );
    let setup = Setup {
        speed: SpeedProfile::constant(speed),
        ..Setup::default()
    };
    let (truth, _, _) = engine(&setup, &table, t_end, 1e-12)?;
    let simulation = setup.build(table.clone()).map_err(|e| e.to_string())?;
    let (bogie, x0) = (simulation.bogie().clone(), *simulation.state());
    let (second, _, _) = diffsol_run("tsit45", &bogie, &x0, t_end, 1e-11)?;
    println!("# table {}, {speed} m/s, [0, {t_end}] s; reference DOPRI5 1e-12, against Tsit45 1e-11: {:.2e} m", table.source_name(), deviation(&truth, &second));
    println!("method,tolerance,error_m,cpu_s,evaluations");
    for tol in [1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8] {
        match median3(|| engine(&setup, &table, t_end, tol)) {
            Ok((lateral, cpu, n)) => println!(
                "dopri5,{tol:e},{:.3e},{cpu:.5},{n}",
                deviation(&lateral, &truth)
            ),
            Err(e) => println!("dopri5,{tol:e},failed: {e},,"),
        }
    }
    for method in ["tsit45", "esdirk34", "tr_bdf2", "bdf"] {
        for tol in [1e-4, 1e-5, 1e-6, 1e-7, 1e-8] {
            match median3(|| diffsol_run(method, &bogie, &x0, t_end, tol)) {
                Ok((lateral, cpu, n)) => println!(
                    "{method},{tol:e},{:.3e},{cpu:.5},{n}",
                    deviation(&lateral, &truth)
                ),
                Err(e) => println!("{method},{tol:e},failed: {e},,"),
            }
        }
    }
    Ok(())
}
