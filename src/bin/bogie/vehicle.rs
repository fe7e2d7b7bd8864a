//! `bogie vehicle …`: the whole wagon's commands (docs/vehicle.md), on the options the
//! single bogie's commands share.

use std::sync::Arc;

use clap::{Args, Subcommand};

use cooperrider_bogie::bench;
use cooperrider_bogie::bogie::speed::LOWEST_VALID_SPEED;
use cooperrider_bogie::simulation::cosimulation::{CoSimulation, Coupling};
use cooperrider_bogie::simulation::wagon::{
    wagon_quantities, wagon_quantity_names, wagon_rail_names, wagon_track_names,
};
use cooperrider_bogie::simulation::{low_speed_warning, InitialState, StepBudget};
use cooperrider_bogie::simulation::{WagonDisturbance, WagonRunError, WagonSetup};
use cooperrider_bogie::stability::analysis::parameter_values;
use cooperrider_bogie::stability::wagon_modes::linear_report;
use cooperrider_bogie::support::figure::Figure;
use cooperrider_bogie::support::workers;
use cooperrider_bogie::vehicle::CarBodyParameters;
use cooperrider_bogie::{ContactTable, Parameters, SimulationError, SpeedProfile};

use super::failure::{Failed, Failure};
use super::progress::Bar;
use super::{
    budget_hint, load_table, nadal_watch, parse_assignment, print_statistics, run_outcome,
    stability_settings, BenchArgs, BudgetArg, MethodArg, ParamsArg, RunArgs, RunRecord, TableArg,
};

/// Runs a `bogie vehicle` command.
pub(super) fn run(command: VehicleCommand) -> Result<(), Failure> {
    match command {
        VehicleCommand::Simulate(args) => simulate(*args),
        VehicleCommand::Linear(args) => linear(args),
        VehicleCommand::Stability(args) => stability(args),
        VehicleCommand::Bench(args) => benchmark(args),
    }
}

#[derive(Subcommand)]
pub(super) enum VehicleCommand {
    /// Simulate the whole wagon (car body and two bogies, 62 states, one system) and
    /// write every reported quantity to a CSV file.
    #[command(allow_hyphen_values = true)]
    Simulate(Box<VehicleSimulateArgs>),
    /// The wagon's linear analysis: its v_H beside the single bogie's, and the car
    /// body's modes (lower and upper sway, bounce, pitch, yaw) at a speed; with
    /// --curve-radius about the wagon's curving state on that constant curve.
    #[command(allow_hyphen_values = true)]
    Linear(VehicleLinearArgs),
    /// The wagon's v_C from settled cycles, at each bogie: the single bogie's search
    /// (from the hunting cycle at 135 m/s down in 5 m/s steps, then bisection to
    /// 0.05 m/s), run on the whole wagon; a line per settling run on standard error.
    /// With --cosim-step the sweep runs on the co-simulated wagon, from the end of the
    /// same (chaotic) approach at 135 m/s as the monolithic search. With --curve-radius
    /// on that constant curve, every run from the wagon's curving state at its speed
    /// (docs/track.md, "The analyses on a curve").
    #[command(allow_hyphen_values = true)]
    Stability(VehicleStabilityArgs),
    /// Measure whole wagon runs: 25 s at 135 and 40 m/s (single thread).
    #[command(allow_hyphen_values = true)]
    Bench(BenchArgs),
}

#[derive(Args)]
pub(super) struct VehicleLinearArgs {
    #[command(flatten)]
    wagon: WagonArgs,
    #[command(flatten)]
    curve: super::track::CurveArgs,
    /// Speed of the mode analysis [m/s] (below v_H: about the centred running).
    #[arg(long, default_value_t = 40.0)]
    speed: f64,
    /// Print one JSON object instead of a summary.
    #[arg(long)]
    json: bool,
    /// Threads for the v_H scans [default: all cores].
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u16).range(1..))]
    threads: Option<u16>,
}

#[derive(Args)]
pub(super) struct VehicleStabilityArgs {
    #[command(flatten)]
    wagon: WagonArgs,
    #[command(flatten)]
    curve: super::track::CurveArgs,
    #[command(flatten)]
    budget: BudgetArg,
    /// Print one JSON object instead of a summary.
    #[arg(long)]
    json: bool,
    /// Threads [default: all cores]; the two bogies' searches run in parallel.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u16).range(1..))]
    threads: Option<u16>,
    #[command(flatten)]
    coupling: CouplingArg,
}

/// The table and parameters every wagon command takes.
#[derive(Args)]
struct WagonArgs {
    #[command(flatten)]
    table: TableArg,
    /// Bogie parameters, the same for both bogies.
    #[command(flatten)]
    params: ParamsArg,
    #[command(flatten)]
    car_body: CarBodyArg,
}

impl WagonArgs {
    /// The table, the bogies' and the car body's parameters (see [`wagon_parameters`]).
    fn load(&self) -> Result<(Arc<ContactTable>, Parameters, CarBodyParameters), String> {
        let table = load_table(&self.table)?;
        let (params, car_body) = wagon_parameters(&self.params, &self.car_body)?;
        Ok((table, params, car_body))
    }
}

#[derive(Args)]
struct CarBodyArg {
    /// Set a car-body parameter: m_c [kg], I_cx, I_cy, I_cz [kg m^2], l (half the bogie
    /// distance) [m], h_c (centre of mass above the secondary lateral springs) [m];
    /// repeatable.
    #[arg(long = "car-body-set", value_name = "NAME=VALUE", value_parser = parse_assignment)]
    car_body_set: Vec<(String, f64)>,
}

/// The bogies' and the car body's parameters of a wagon. The car body has one mass: its
/// m_c is also the bogies' m_c, the mass whose weight the wheelsets carry, so it is set
/// with --car-body-set only.
fn wagon_parameters(
    bogie: &ParamsArg,
    car_body: &CarBodyArg,
) -> Result<(Parameters, CarBodyParameters), String> {
    if bogie.set.iter().any(|(name, _)| name == "m_c") {
        return Err(
            "--set m_c: in a wagon the car body's mass is --car-body-set m_c (it is both its \
             inertia and the static load the bogies carry)"
                .to_string(),
        );
    }
    let mut params = bogie.parameters()?;
    let mut body = CarBodyParameters::default();
    for (name, value) in &car_body.car_body_set {
        body.assign(name, *value)
            .map_err(|e| format!("--car-body-set {name}={}: {e}", Figure(*value)))?;
    }
    params
        .assign("m_c", body.mass)
        .map_err(|e| format!("--car-body-set m_c={}: {e}", body.mass))?;
    Ok((params, body))
}

#[derive(Args)]
pub(super) struct VehicleSimulateArgs {
    #[command(flatten)]
    wagon: WagonArgs,
    #[command(flatten)]
    method: MethodArg,
    #[command(flatten)]
    budget: BudgetArg,
    #[command(flatten)]
    run: RunArgs,
    /// Initial disturbance bogie.body.coordinate=value, bogie leading|trailing, body
    /// front|rear|frame, coordinate y|psi|phi; or car_body.coordinate=value, coordinate
    /// y|z [m] or psi|phi|theta [rad] of the car body's centre of mass; repeatable. Given at
    /// all, it replaces the default leading.front.y=1e-3.
    #[arg(long, value_name = "BOGIE.BODY.COORD=VALUE", value_parser = VehicleDisturbance::parse)]
    disturb: Vec<VehicleDisturbance>,
    /// Each bogie's start: `spec` (the spec's rule, the published runs) or `quasi-static`
    /// (heights and rolls in equilibrium at its disturbed positions, under the car body at
    /// rest; for large disturbances).
    #[arg(long, default_value = "spec", value_name = "RULE", value_parser = super::parse_initial_state)]
    initial_state: InitialState,
    #[command(flatten)]
    coupling: CouplingArg,
    /// The track: the car body's centre runs on it, the bogies ±l from it.
    #[command(flatten)]
    track: super::track::TrackArgs,
}

/// How the wagon is solved: as one system, or as a co-simulation of its parts.
#[derive(Args)]
struct CouplingArg {
    /// Co-simulate the wagon at this communication step [s] instead of integrating it
    /// as one system: the Jacobi master of the Python co-simulation
    /// (python/cooperrider_bogie/cosimulation/fmpy_master.py) over the same bogie and
    /// car-body steps as the FMUs, inputs extrapolated linearly from their last two values.
    #[arg(long, value_name = "SECONDS")]
    cosim_step: Option<f64>,
    /// With --cosim-step: hold the inputs over each communication step (as libcosim)
    /// instead of extrapolating them.
    #[arg(long, requires = "cosim_step")]
    held_inputs: bool,
}

impl CouplingArg {
    fn coupling(&self) -> Result<Option<Coupling>, String> {
        let Some(step) = self.cosim_step else {
            return Ok(None);
        };
        let coupling = Coupling {
            step,
            extrapolate: !self.held_inputs,
        };
        coupling
            .validate()
            .map_err(|e| format!("--cosim-step: {e}"))?;
        Ok(Some(coupling))
    }
}

/// A start displacement of the wagon: a bogie's body, or the car body's centre of mass.
#[derive(Debug, Clone, Copy)]
enum VehicleDisturbance {
    Bogie(WagonDisturbance),
    /// Index into `CAR_BODY_COORDINATES`.
    CarBody {
        coordinate: usize,
        value: f64,
    },
}

/// The car body's displaced coordinates, in `WagonSetup::car_body_start`'s order.
const CAR_BODY_COORDINATES: [&str; 5] = ["y", "z", "psi", "phi", "theta"];

impl VehicleDisturbance {
    fn parse(text: &str) -> Result<Self, String> {
        let Some(rest) = text.strip_prefix("car_body.") else {
            return WagonDisturbance::parse(text).map(Self::Bogie);
        };
        let (name, value) = rest.split_once('=').ok_or_else(|| {
            format!("disturbance '{text}' is not of the form car_body.coordinate=value")
        })?;
        let coordinate = CAR_BODY_COORDINATES
            .iter()
            .position(|c| *c == name.trim())
            .ok_or_else(|| {
                format!(
                    "disturbance '{text}': unknown car-body coordinate '{name}' ({})",
                    CAR_BODY_COORDINATES.join(", ")
                )
            })?;
        let value: f64 = value
            .trim()
            .parse()
            .ok()
            .filter(|v: &f64| v.is_finite())
            .ok_or_else(|| format!("disturbance '{text}': '{value}' is not a finite number"))?;
        Ok(Self::CarBody { coordinate, value })
    }
}

fn simulate(args: VehicleSimulateArgs) -> Result<(), Failure> {
    let (table, params, car_body) = args.wagon.load()?;
    let coupling = args.coupling.coupling()?;
    let mut setup = WagonSetup {
        params,
        car_body,
        dampers: args.wagon.params.dampers()?,
        speed: args.run.speed_profile(),
        integrator: args.run.integrator(&args.budget),
        method: args.method.method,
        ..WagonSetup::default()
    };
    setup.initial_state = args.initial_state;
    if !args.disturb.is_empty() {
        setup.disturbances = Vec::new();
        for disturbance in &args.disturb {
            match *disturbance {
                VehicleDisturbance::Bogie(d) => setup.disturbances.push(d),
                VehicleDisturbance::CarBody { coordinate, value } => {
                    setup.car_body_start[coordinate] = value
                }
            }
        }
    }
    setup.model.contact_forces = !args.run.no_contact;
    setup.track = args.track.track(&setup.params, setup.start_time)?;
    let speed = setup.speed.at(setup.start_time);
    if speed < LOWEST_VALID_SPEED {
        eprintln!("bogie: warning: {}", low_speed_warning(speed));
    }
    if let Some(coupling) = coupling {
        return cosimulate(&setup, table, coupling, &args.run);
    }
    let names = csv_names(&setup);
    let watch = nadal_watch(&names, &table, setup.params.mu);
    let mut simulation = setup.build(table).map_err(|e| e.to_string())?;
    let wagon = simulation.wagon().clone();
    let t_end = args.run.t_end;
    let rows = simulation
        .output_points(t_end, args.run.output_interval)
        .map_err(|e| e.to_string())?;
    let wheel_load = setup.params.wheelset_static_load() / 2.0;
    let rows = (rows, args.run.output_interval);
    let mut record = RunRecord::create(&args.run.out, &names, rows, watch, wheel_load, t_end)?
        .with_car_body(&names, setup.car_body.l);
    let result = simulation.run(t_end, args.run.output_interval, |t, x| {
        let values = wagon_quantities(&wagon, t, x).map_err(|e| e.to_string())?;
        Ok(record.row(t, &values)?)
    });
    record.finish().failed()?;
    print_statistics(simulation.time(), setup.method, &simulation.statistics());
    let midway = matches!(
        result,
        Err(WagonRunError::Integration { .. } | WagonRunError::StepBudget(_))
    );
    let hint = budget_hint(wagon_budget(&result), args.budget.max_steps);
    run_outcome(result, midway, &args.run.out, &hint).failed()
}

/// The CSV's columns of a wagon run: on a track its track's, on irregular rails the
/// rails' too.
fn csv_names(setup: &WagonSetup) -> Vec<String> {
    let mut names = wagon_quantity_names();
    if let Some(track) = &setup.track {
        names.extend(wagon_track_names());
        if track.rails.is_some() {
            names.extend(wagon_rail_names());
        }
    }
    names
}

/// `bogie vehicle simulate --cosim-step`: the rows at every output interval (a
/// multiple of the communication step), reported from the parts' states as the
/// monolithic run's are.
fn cosimulate(
    setup: &WagonSetup,
    table: Arc<ContactTable>,
    coupling: Coupling,
    run: &RunArgs,
) -> Result<(), Failure> {
    let wagon = setup.wagon(table.clone()).map_err(|e| e.to_string())?;
    let names = csv_names(setup);
    let watch = nadal_watch(&names, &table, setup.params.mu);
    let mut cosimulation = CoSimulation::new(setup, table, coupling).map_err(|e| e.to_string())?;
    let rows = cosimulation
        .output_points(run.t_end, run.output_interval)
        .map_err(|e| e.to_string())?;
    let wheel_load = setup.params.wheelset_static_load() / 2.0;
    let rows = (rows, run.output_interval);
    let mut record = RunRecord::create(&run.out, &names, rows, watch, wheel_load, run.t_end)?
        .with_car_body(&names, setup.car_body.l);
    let result = cosimulation.run(run.t_end, run.output_interval, |t, x| {
        let values = wagon_quantities(&wagon, t, x).map_err(|e| e.to_string())?;
        Ok(record.row(t, &values)?)
    });
    record.finish().failed()?;
    eprintln!(
        "bogie: co-simulated to t = {} s ({coupling})",
        cosimulation.time()
    );
    let midway = matches!(
        result,
        Err(WagonRunError::CoSimulation { .. } | WagonRunError::CarBody { .. })
    );
    let hint = budget_hint(wagon_budget(&result), setup.integrator.max_steps);
    run_outcome(result, midway, &run.out, &hint).failed()
}

/// The step budget a wagon run took, its own or one of its co-simulated bogies'.
fn wagon_budget(result: &Result<(), WagonRunError>) -> Option<&StepBudget> {
    match result {
        Err(WagonRunError::StepBudget(budget)) => Some(budget),
        Err(WagonRunError::CoSimulation { error, .. }) => match error.as_ref() {
            SimulationError::StepBudget(budget) => Some(budget),
            _ => None,
        },
        _ => None,
    }
}

fn benchmark(args: BenchArgs) -> Result<(), Failure> {
    let table = load_table(&args.table)?;
    let runs = args.runs as usize;
    let figures = bench::wagon_runs(table.clone(), runs, args.method.method, args.tol).failed()?;
    println!("table: {}", table.source_name());
    println!(
        "the whole wagon (62 states): medians of {runs} runs, thread CPU time, one thread, {} at rtol = atol = {:e}",
        args.method.method, args.tol
    );
    for r in figures {
        println!("{r}");
    }
    Ok(())
}

fn stability(args: VehicleStabilityArgs) -> Result<(), Failure> {
    use cooperrider_bogie::stability::wagon::{wagon_critical_speed, Progress};
    use cooperrider_bogie::stability::wagon_modes::hopf_speeds;
    use cooperrider_bogie::vehicle::BogiePosition;
    let (table, params, car_body) = args.wagon.load()?;
    let coupling = args.coupling.coupling()?;
    let settings = stability_settings(args.threads);
    let setup = WagonSetup {
        params,
        car_body,
        dampers: args.wagon.params.dampers()?,
        speed: SpeedProfile::constant(settings.sweep_start),
        integrator: args.budget.integrator(),
        track: args.curve.track(&params)?,
        ..WagonSetup::default()
    };
    let on_curve = setup.track.is_some();
    let start = std::time::Instant::now();
    let (wagon_hopf, bogie_hopf) = hopf_speeds(
        &setup.wagon(table.clone()).map_err(|e| e.to_string())?,
        &settings,
    );
    // On the straight the search needs v_H; on a curve a curving state lost before any
    // crossing leaves no v_H, and the search still runs (docs/track.md).
    let v_h = match &wagon_hopf {
        Ok(mode) => Some(mode.speed),
        Err(_) if on_curve => None,
        Err(e) => return Err(Failure::Failed(e.clone())),
    };
    let bar = Arc::new(Bar::spinner("the wagon's v_C at each bogie"));
    let lines = bar.clone();
    let progress: Progress = Arc::new(move |bogie, speed, hunting, amplitude| {
        lines.println(&format!(
            "bogie: {bogie} bogie at {speed:.3} m/s: {} (front wheelset amplitude {:.3} mm)",
            if hunting { "hunts" } else { "no hunting" },
            amplitude * 1e3
        ));
    });
    let search = |position| {
        wagon_critical_speed(
            &setup,
            &table,
            position,
            coupling,
            v_h,
            &settings,
            Some(progress.clone()),
        )
    };
    let [leading, trailing] = if settings.threads > 1 {
        std::thread::scope(|scope| {
            let handles = BogiePosition::BOTH.map(|p| workers::beside(scope, move || search(p)));
            handles.map(|h| {
                h.join()
                    .unwrap_or_else(|_| Err("a search thread panicked".to_string()))
            })
        })
    } else {
        BogiePosition::BOTH.map(search)
    };
    bar.clear();
    let seconds = start.elapsed().as_secs_f64();
    let results = [leading, trailing];
    // The front wheelset's amplitude on the cycle at the bracket's top: on a curve a
    // bogie may follow the other's hunting at a small amplitude, whose "collapse" is
    // where it falls below the hunting amplitude (docs/track.md).
    let top_amplitude = |c: &cooperrider_bogie::stability::critical_speeds::CriticalSpeed<
        { cooperrider_bogie::vehicle::WAGON_STATES },
    >| {
        c.runs
            .iter()
            .filter(|(speed, hunting, _)| *hunting && *speed == c.high)
            .map(|run| run.2)
            .next_back()
    };
    let speed_or_error = |mode: &Result<_, String>| match mode {
        Ok(cooperrider_bogie::stability::linear::Mode { speed, .. }) => serde_json::json!(speed),
        Err(e) => serde_json::json!({ "error": e }),
    };
    if args.json {
        let mut json = serde_json::json!({
            "v_H": speed_or_error(&wagon_hopf),
            "bogie_v_H": speed_or_error(&bogie_hopf),
            "curve": args.curve.json(),
            "table": table.source_name(),
            "table_sha256": table.sha256(),
            "parameters": parameter_values(&setup.params),
            "co_simulation": coupling.map(|c| serde_json::json!({
                "communication_step": c.step,
                "extrapolated_inputs": c.extrapolate,
            })),
            "seconds": seconds,
        });
        for (position, result) in BogiePosition::BOTH.iter().zip(&results) {
            json[format!("v_C_{position}")] = match result {
                Ok(r) => serde_json::json!({
                    "bracket": [r.critical.low, r.critical.high],
                    "start": r.critical.start,
                    "derailed_starts": r.critical.derailed_starts,
                    "runs": r.critical.runs.len(),
                    "upper_fold": r.upper_fold.map(|(low, high)| [low, high]),
                    "amplitude_at_high_m": top_amplitude(&r.critical),
                }),
                Err(e) => serde_json::json!({ "error": e }),
            };
        }
        println!("{json}");
    } else {
        if let Some(curve) = args.curve.json().as_object() {
            println!(
                "on a constant curve of R = {} m, cant {} rad: about the wagon's curving state",
                curve["radius"], curve["cant"]
            );
        }
        let v_h_line = |mode: &Result<cooperrider_bogie::stability::linear::Mode, String>| {
            mode.as_ref()
                .map_or_else(|e| format!("none ({e})"), |m| format!("{:.2} m/s", m.speed))
        };
        println!(
            "v_H wagon {} (single bogie {})",
            v_h_line(&wagon_hopf),
            v_h_line(&bogie_hopf)
        );
        if let Some(c) = coupling {
            println!("v_C of the co-simulated wagon: {c}");
        }
        for (position, result) in BogiePosition::BOTH.iter().zip(&results) {
            match result {
                Ok(r) => println!(
                    "v_C at the {position} bogie: in [{:.3}, {:.3}] m/s ({} settling runs from {} m/s; front wheelset amplitude {:.3} mm at {:.3} m/s{}{})",
                    r.critical.low,
                    r.critical.high,
                    r.critical.runs.len(),
                    r.critical.start,
                    top_amplitude(&r.critical).unwrap_or(f64::NAN) * 1e3,
                    r.critical.high,
                    if r.critical.derailed_starts.is_empty() {
                        String::new()
                    } else {
                        format!("; starts left the table at {:?} m/s", r.critical.derailed_starts)
                    },
                    r.upper_fold.map_or(String::new(), |(low, high)| format!(
                        "; a higher branch folds in [{low:.3}, {high:.3}] m/s"
                    ))
                ),
                Err(e) => println!("v_C at the {position} bogie: failed: {e}"),
            }
        }
        eprintln!("bogie: wagon stability in {seconds:.1} s");
    }
    if results.iter().any(Result::is_err) {
        return Err(Failure::Failed("a v_C search failed (above)".into()));
    }
    if let Err(e) = &wagon_hopf {
        return Err(Failure::Failed(format!("the analysis is incomplete: {e}")));
    }
    Ok(())
}

fn linear(args: VehicleLinearArgs) -> Result<(), Failure> {
    // A bad table is reported first, then a bad speed, then bad parameters.
    let table = load_table(&args.wagon.table)?;
    if !(args.speed.is_finite() && args.speed >= LOWEST_VALID_SPEED) {
        return Err(format!(
            "--speed {} m/s: the modes need a finite speed >= {LOWEST_VALID_SPEED} m/s",
            args.speed
        )
        .into());
    }
    let (params, car_body) = wagon_parameters(&args.wagon.params, &args.wagon.car_body)?;
    let setup = WagonSetup {
        params,
        car_body,
        dampers: args.wagon.params.dampers()?,
        speed: SpeedProfile::constant(args.speed),
        track: args.curve.track(&params)?,
        ..WagonSetup::default()
    };
    let wagon = setup.wagon(table.clone()).map_err(|e| e.to_string())?;
    let settings = stability_settings(args.threads);
    let start = std::time::Instant::now();
    let report = linear_report(&wagon, args.speed, &settings).failed()?;
    let seconds = start.elapsed().as_secs_f64();
    if args.json {
        let mut json = report.to_json();
        json["table"] = table.source_name().into();
        json["table_sha256"] = table.sha256().into();
        json["parameters"] = parameter_values(&setup.params);
        json["car_body_parameters"] = CarBodyParameters::NAMES
            .iter()
            .zip(setup.car_body.values())
            .map(|(n, v)| (n.to_string(), serde_json::json!(v)))
            .collect::<serde_json::Map<_, _>>()
            .into();
        json["seconds"] = seconds.into();
        json["curve"] = args.curve.json();
        println!("{json}");
    } else {
        if let Some(curve) = args.curve.json().as_object() {
            println!(
                "on a constant curve of R = {} m, cant {} rad: about the wagon's curving state",
                curve["radius"], curve["cant"]
            );
        }
        print!("{report}");
        eprintln!("bogie: linear analysis in {seconds:.2} s");
    }
    Ok(())
}
