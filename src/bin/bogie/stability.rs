//! `bogie stability` (the characteristic speeds v_C < v_H < v_S and the ramp estimate,
//! docs/stability.md) and `bogie bifurcation` (the settled amplitude over a sweep of
//! speeds).

use std::path::PathBuf;
use std::sync::Arc;

use clap::Args;

use cooperrider_bogie::stability::analysis::{
    analyse, linear_analysis, linear_json, parameter_values, StabilityReport, StabilitySettings,
};
use cooperrider_bogie::stability::critical_speeds::NoSymmetryBreaking;
use cooperrider_bogie::{ContactTable, Setup};

use super::failure::{Failed, Failure};
use super::output::{check_writable, draw_plot};
use super::progress::Bar;
use super::track::CurveArgs;
use super::{load_table, stability_settings, BogieArgs};

#[derive(Args)]
pub(super) struct StabilityArgs {
    #[command(flatten)]
    bogie: BogieArgs,
    /// Print one JSON object instead of a summary.
    #[arg(long)]
    json: bool,
    /// Only the linear analysis: v_H and the hunting frequency (milliseconds).
    #[arg(long)]
    linear_only: bool,
    /// Threads to use [default: all cores]; 1 runs each part in turn (a study running
    /// its samples in parallel). The figures do not depend on it.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u16).range(1..))]
    threads: Option<u16>,
    #[command(flatten)]
    curve: CurveArgs,
}

#[derive(Args)]
pub(super) struct BifurcationArgs {
    #[command(flatten)]
    bogie: BogieArgs,
    /// Speeds FROM:TO:STEP [m/s].
    #[arg(long, default_value = "20:160:1")]
    speeds: String,
    /// CSV output.
    #[arg(long, value_name = "FILE.csv")]
    out: PathBuf,
    /// PNG plot (made by scripts/plot-bifurcation in the project's venv), with the three
    /// speeds of `bogie stability` marked.
    #[arg(long, value_name = "FILE.png")]
    plot: Option<PathBuf>,
    /// Also print the diagram as JSON on standard output (with the table's name and
    /// SHA-256).
    #[arg(long)]
    json: bool,
    #[command(flatten)]
    curve: CurveArgs,
}

/// The stability analysis, with a spinner on a terminal (it takes seconds to minutes).
fn analyse_showing_progress(
    setup: &Setup,
    table: &Arc<ContactTable>,
    settings: &StabilitySettings,
) -> Result<StabilityReport, String> {
    let _bar = Bar::spinner("the characteristic speeds: v_H, then v_C, the ramp and v_S");
    analyse(setup, table, settings)
}

pub(super) fn characteristic_speeds(args: StabilityArgs) -> Result<(), Failure> {
    let mut setup = args.bogie.setup()?;
    setup.track = args.curve.track(&setup.params)?;
    let params = setup.params;
    let table = load_table(&args.bogie.table)?;
    let settings = stability_settings(args.threads);
    if args.linear_only {
        let start = std::time::Instant::now();
        let (hopf, modes) = linear_analysis(&setup, &table, &settings).failed()?;
        let seconds = start.elapsed().as_secs_f64();
        if args.json {
            let mut json = linear_json(Some(&hopf), &modes, &table, &settings, &params, seconds);
            json["curve"] = args.curve.json();
            println!("{json}");
        } else {
            println!("table: {}", table.source_name());
            println!(
                "v_H = {:.2} m/s (hunting frequency {:.3} Hz); {seconds:.3} s",
                hopf.speed, hopf.frequency
            );
        }
        return Ok(());
    }
    let report = analyse_showing_progress(&setup, &table, &settings).failed()?;
    if args.json {
        let mut json = report.to_json(&table, &settings, &params);
        json["curve"] = args.curve.json();
        println!("{json}");
    } else {
        println!(
            "table: {}; simulations by {} at rtol = atol = {:e}",
            table.source_name(),
            report.method,
            report.integrator.rtol
        );
        if let Some(curve) = args.curve.json().as_object() {
            println!(
                "on a constant curve of R = {} m, cant {} rad: every part about its curving state",
                curve["radius"], curve["cant"]
            );
        }
        let failed = |e: &String| format!("failed: {e}");
        match &report.hopf {
            Ok(hopf) => println!(
                "v_H = {:.2} m/s (hunting frequency {:.3} Hz); {}",
                hopf.speed,
                hopf.frequency,
                report.growth.as_ref().map_or_else(failed, |g| format!(
                    "growth rate of a 1e-5 m disturbance {:.3}/s at v_H - 1, {:.3}/s at v_H + 1",
                    g.0, g.1
                ))
            ),
            Err(e) => println!("v_H: {}", failed(e)),
        }
        println!(
            "v_C: {}",
            report.critical.as_ref().map_or_else(failed, |c| format!(
                "in [{:.3}, {:.3}] m/s (down-sweep from {} m/s)",
                c.low, c.high, c.start
            ))
        );
        for l in &report.lower_branches.0 {
            let larger = if l.disturbance_scale == 1.0 {
                String::new()
            } else {
                format!(" ({} times the disturbance)", l.disturbance_scale)
            };
            println!(
                "a lower branch: the disturbed start{larger} at {:.3} m/s hunts, on a form of \
                 the cycle the sweep above does not reach; its v_C in [{:.3}, {:.3}] m/s",
                l.critical.start, l.critical.low, l.critical.high
            );
        }
        if let (Some(lowest), Ok(_)) = (report.lower_branches.0.last(), &report.critical) {
            println!(
                "the lowest speed with hunting found: [{:.3}, {:.3}] m/s (docs/stability.md, \
                 \"Three branches of v_C\")",
                lowest.critical.low, lowest.critical.high
            );
        }
        println!(
            "ramp from {} m/s: {}",
            report
                .ramp
                .as_ref()
                .map_or(settings.ramp_speed, |r| r.speed),
            report.ramp.as_ref().map_or_else(failed, |r| format!(
                "the hunting collapses at {:.2} m/s, has decayed to 10 % at {:.2} m/s",
                r.collapse, r.decayed
            ))
        );
        let v_s = match &report.symmetry {
            None => "not defined on a curve, which breaks the symmetry itself".to_string(),
            Some(Ok(v)) => format!("in [{:.3}, {:.3}] m/s", v.low, v.high),
            Some(Err(e @ NoSymmetryBreaking::SymmetricUpTo(_))) => e.to_string(),
            Some(Err(e)) => format!("failed: {e}"),
        };
        println!("v_S: {v_s}");
        println!("{:.1} s wall", report.seconds[4]);
    }
    let errors = report.errors();
    if !errors.is_empty() {
        // The parts that worked are printed above; the exit status says that some failed.
        let names: Vec<&str> = errors.iter().map(|e| e.0).collect();
        return Err(Failure::Failed(format!(
            "the analysis is incomplete: {} failed ({})",
            names.join(", "),
            errors
                .iter()
                .map(|(q, e)| format!("{q}: {e}"))
                .collect::<Vec<_>>()
                .join("; ")
        )));
    }
    Ok(())
}

fn parse_speeds(text: &str) -> Result<Vec<f64>, String> {
    let parts: Vec<f64> = text
        .split(':')
        .map(|p| p.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|_| format!("--speeds '{text}' is not FROM:TO:STEP"))?;
    let [from, to, step] = parts[..] else {
        return Err(format!("--speeds '{text}' is not FROM:TO:STEP"));
    };
    if !(from > 0.0 && to > from && step > 0.0 && (to - from) / step <= 10_000.0) {
        return Err(format!(
            "--speeds '{text}': need 0 < FROM < TO and 0 < STEP (at most 10000 speeds)"
        ));
    }
    let n = ((to - from) / step + 1e-9).floor() as usize;
    Ok((0..=n).map(|k| from + k as f64 * step).collect())
}

pub(super) fn bifurcation(args: BifurcationArgs) -> Result<(), Failure> {
    let speeds = parse_speeds(&args.speeds)?;
    let mut setup = args.bogie.setup()?;
    setup.track = args.curve.track(&setup.params)?;
    if setup.track.is_some() {
        // Each sweep starts from the curving state, disturbed.
        setup.initial_state = cooperrider_bogie::simulation::InitialState::Curving;
    }
    let params = setup.params;
    let table = load_table(&args.bogie.table)?;
    // Both files are written after the sweep's minutes.
    check_writable(&args.out)?;
    if let Some(plot) = &args.plot {
        check_writable(plot)?;
    }
    let settings = StabilitySettings::default();
    let points = cooperrider_bogie::stability::analysis::bifurcation(
        &setup,
        &table,
        &speeds,
        &settings.settle,
        &Bar::counting("up- and down-sweep", "speeds"),
    )
    .failed()?;
    let mut out = String::from("speed,sweep,derailed,front_amplitude,rear_amplitude,frame_amplitude,front_offset,rear_offset,frame_offset\n");
    for p in &points {
        out.push_str(&format!(
            "{},{},{},{:e},{:e},{:e},{:e},{:e},{:e}\n",
            p.speed,
            if p.up { "up" } else { "down" },
            p.derailed,
            p.amplitude[0],
            p.amplitude[1],
            p.amplitude[2],
            p.offset[0],
            p.offset[1],
            p.offset[2]
        ));
    }
    std::fs::write(&args.out, out)
        .map_err(|e| format!("cannot write {}: {e}", args.out.display()))
        .failed()?;
    eprintln!(
        "bogie: wrote {} ({} points)",
        args.out.display(),
        points.len()
    );
    if args.json {
        let json = serde_json::json!({
            "table": table.source_name(),
            "table_sha256": table.sha256(),
            "parameters": parameter_values(&params),
            "curve": args.curve.json(),
            "speeds": speeds,
            "points": points.iter().map(|p| serde_json::json!({
                "V": p.speed, "sweep": if p.up { "up" } else { "down" }, "derailed": p.derailed,
                "amplitude": p.amplitude, "offset": p.offset,
            })).collect::<Vec<_>>(),
        });
        println!("{json}");
    }
    if let Some(plot) = &args.plot {
        let report = analyse_showing_progress(&setup, &table, &settings).failed()?;
        let middle = |r: Result<(f64, f64), &String>, name: &str| {
            r.map(|(low, high)| 0.5 * (low + high))
                .map_err(|e| format!("the plot marks {name}, which failed: {e}"))
        };
        let v_c = middle(report.critical.as_ref().map(|c| (c.low, c.high)), "v_C").failed()?;
        // On a curve, or above the search's top, there is no v_S to mark.
        let v_s = match &report.symmetry {
            None | Some(Err(NoSymmetryBreaking::SymmetricUpTo(_))) => f64::NAN,
            Some(Ok(v)) => 0.5 * (v.low + v.high),
            Some(Err(e)) => {
                return Err(Failure::Failed(format!(
                    "the plot marks v_S, which failed: {e}"
                )))
            }
        };
        let arguments = [
            args.out.clone().into_os_string(),
            plot.clone().into_os_string(),
            format!("{v_c}").into(),
            format!("{}", report.hopf.as_ref().map_or(f64::NAN, |m| m.speed)).into(),
            format!("{v_s}").into(),
            table.source_name().into(),
        ];
        draw_plot("plot-bifurcation", &arguments, plot)?;
    }
    Ok(())
}
