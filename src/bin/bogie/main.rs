//! `bogie`: the command line of the Cooperrider bogie engine.

// The arguments' doc comments are clap's help text, printed as written: a unit in
// brackets (`[mm]`) reads as a unit there, and escaping it for rustdoc would print the
// backslashes.
#![allow(rustdoc::broken_intra_doc_links)]

mod assess;
mod failure;
mod output;
mod parent;
mod progress;
mod stability;
mod table;
mod track;
mod vehicle;

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Arc;

use clap::{Args, Parser, Subcommand};

use failure::{Failed, Failure};
use output::CsvWriter;

use cooperrider_bogie::bench;
use cooperrider_bogie::bogie::curving::CurvingReport;
use cooperrider_bogie::bogie::dampers::SecondaryDampers;
use cooperrider_bogie::bogie::report::{quantity_names, Snapshot};
use cooperrider_bogie::bogie::state::Body;
use cooperrider_bogie::bogie::track_following::{rail_quantity_names, track_quantity_names};
use cooperrider_bogie::derailment::NadalWatch;
use cooperrider_bogie::integrator::{IntegratorOptions, Method, Statistics, DEFAULT_MAX_STEPS};
use cooperrider_bogie::running_safety::RowSafety;
use cooperrider_bogie::simulation::{start_warnings, InitialState, StepBudget};
use cooperrider_bogie::stability::analysis::StabilitySettings;
use cooperrider_bogie::support::figure::Figure;
use cooperrider_bogie::support::workers;
use cooperrider_bogie::{
    ContactTable, Disturbance, Parameters, Setup, SimulationError, SpeedProfile,
};

use progress::Bar;
use stability::{BifurcationArgs, StabilityArgs};
use table::TableCommand;
use vehicle::VehicleCommand;

#[derive(Parser)]
#[command(
    name = "bogie",
    version,
    about = "Cooperrider bogie dynamics: simulate the bogie and the wagon, find critical speeds, generate contact tables, benchmark"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Simulate the bogie and write every reported quantity to a CSV file.
    #[command(allow_hyphen_values = true)]
    Simulate(SimulateArgs),
    /// The bogie's quasi-static curving state on a track: offsets, yaw, angles of attack,
    /// Y and Q per wheel.
    #[command(allow_hyphen_values = true)]
    Curving(CurvingArgs),
    /// Measure the right-hand side and whole runs (single thread).
    #[command(allow_hyphen_values = true)]
    Bench(BenchArgs),
    /// Contact tables: generate one from profiles, compare two.
    #[command(subcommand)]
    Table(TableCommand),
    /// The characteristic speeds v_C < v_H < v_S (and the ramp estimate of v_C).
    #[command(allow_hyphen_values = true)]
    Stability(StabilityArgs),
    /// Settled amplitude against speed on an up- and a down-sweep.
    #[command(allow_hyphen_values = true)]
    Bifurcation(BifurcationArgs),
    /// The whole wagon: a car body on two bogies.
    #[command(subcommand)]
    Vehicle(VehicleCommand),
    /// Run a set of track cases and judge each by its running-safety figures
    /// (EN 14363-style) against their limits: one table, a row per case.
    #[command(allow_hyphen_values = true)]
    Assess(assess::AssessArgs),
}

/// The integration method.
#[derive(Args)]
struct MethodArg {
    /// Integration method: dopri5 (Dormand–Prince 5(4), ode45, the published results),
    /// tsit5 (Tsitouras 5(4)) or ros34pw2 (Rosenbrock–W of order 3, linearly implicit,
    /// with a reused finite-difference Jacobian).
    #[arg(long, default_value = "dopri5", value_name = "METHOD", value_parser = parse_method)]
    method: Method,
}

/// The step budget of every run a command makes.
#[derive(Args)]
struct BudgetArg {
    /// The step budget: the most internal steps from one output row (or sample) of a run
    /// to the next, as the FMU's max_internal_steps and CVODE's mxstep. A run that needs
    /// more stops with an error that says how far it got and at what mean step, instead
    /// of crawling on (stiff motion under an explicit method, from an extreme parameter).
    #[arg(long, default_value_t = DEFAULT_MAX_STEPS, value_name = "N",
          value_parser = clap::value_parser!(u64).range(1..))]
    max_steps: u64,
}

impl BudgetArg {
    /// The default integrator options (the spec's tolerances) with this budget.
    fn integrator(&self) -> IntegratorOptions {
        IntegratorOptions {
            max_steps: self.max_steps,
            ..IntegratorOptions::default()
        }
    }
}

/// The end of a run's error when it took its step budget: how to give it more.
fn budget_hint(budget: Option<&StepBudget>, max_steps: u64) -> String {
    match budget {
        Some(_) => format!("; raise --max-steps (now {max_steps}) or shorten --output-interval"),
        None => String::new(),
    }
}

fn parse_method(text: &str) -> Result<Method, String> {
    Method::from_name(text).ok_or_else(|| {
        format!(
            "'{text}' is not an integration method ({})",
            Method::NAMES.join(", ")
        )
    })
}

/// What every command on the single bogie takes: the table, the parameters, the
/// integration method and the step budget.
#[derive(Args)]
struct BogieArgs {
    #[command(flatten)]
    table: TableArg,
    #[command(flatten)]
    params: ParamsArg,
    #[command(flatten)]
    method: MethodArg,
    #[command(flatten)]
    budget: BudgetArg,
}

impl BogieArgs {
    /// The published set-up with these parameters, method and budget. The table is
    /// loaded by each command, in the order in which it reports its errors.
    fn setup(&self) -> Result<Setup, String> {
        Ok(Setup {
            params: self.params.parameters()?,
            dampers: self.params.dampers()?,
            method: self.method.method,
            integrator: self.budget.integrator(),
            ..Setup::default()
        })
    }
}

#[derive(Args)]
struct TableArg {
    /// RSGEO contact table [default: resources/rsgeo.dat of the project].
    #[arg(long, value_name = "FILE")]
    table: Option<PathBuf>,
}

#[derive(Args)]
struct ParamsArg {
    /// Set a model parameter, by the spec's and the FMU's name (e.g. k1=1.9e6, D2=0,
    /// mu=0.2), checked as the FMU checks it; repeatable.
    #[arg(long = "set", value_name = "NAME=VALUE", value_parser = parse_assignment)]
    set: Vec<(String, f64)>,
    /// Nonlinear secondary dampers: force–velocity curves (a table or a blow-off law) in
    /// place of the spec's linear D1, D2, D3, from FILE.json (docs/vehicle.md,
    /// "Nonlinear dampers").
    #[arg(long, value_name = "FILE.json")]
    dampers: Option<PathBuf>,
}

impl ParamsArg {
    /// The dampers' curves of `--dampers`, if given; a damper both given a curve and set
    /// with `--set` is refused (one of the two would be ignored).
    fn dampers(&self) -> Result<Option<Arc<SecondaryDampers>>, String> {
        let Some(path) = &self.dampers else {
            return Ok(None);
        };
        let dampers = SecondaryDampers::from_file(path)?;
        if let Some((name, value)) = self.set.iter().find(|(n, _)| dampers.gives(n)) {
            return Err(format!(
                "--set {name}={}: {} gives {name} a curve, which replaces the linear law; give \
                 one of the two",
                Figure(*value),
                path.display()
            ));
        }
        Ok(Some(Arc::new(dampers)))
    }

    /// The spec's defaults with every `--set` applied in order.
    fn parameters(&self) -> Result<Parameters, String> {
        let mut params = Parameters::default();
        for (name, value) in &self.set {
            params
                .assign(name, *value)
                .map_err(|e| format!("--set {name}={}: {e}", Figure(*value)))?;
        }
        Ok(params)
    }
}

fn parse_assignment(text: &str) -> Result<(String, f64), String> {
    let (name, value) = text
        .split_once('=')
        .ok_or_else(|| format!("'{text}' is not NAME=VALUE"))?;
    let value: f64 = value
        .trim()
        .parse()
        .map_err(|_| format!("'{text}': '{value}' is not a number"))?;
    Ok((name.trim().to_string(), value))
}

/// The options every simulation shares: speed, time, tolerances, outputs.
#[derive(Args)]
struct RunArgs {
    /// Speed V0 [m/s].
    #[arg(long, default_value_t = 135.0)]
    speed: f64,
    /// End time [s].
    #[arg(long, default_value_t = 25.0)]
    t_end: f64,
    /// Relative tolerance of the integrator.
    #[arg(long, default_value_t = 1e-6)]
    rtol: f64,
    /// Absolute tolerance of the integrator.
    #[arg(long, default_value_t = 1e-6)]
    atol: f64,
    /// Largest integrator step [s] (default: unlimited).
    #[arg(long)]
    max_step: Option<f64>,
    /// Output interval [s] (outputs come from dense output; they never shorten steps).
    #[arg(long, default_value_t = 0.001)]
    output_interval: f64,
    /// Speed ramp: V = V0 + A·max(0, t − T) [m/s²].
    #[arg(long, default_value_t = 0.0, value_name = "A")]
    ramp_acceleration: f64,
    /// Start time T of the speed ramp [s].
    #[arg(long, default_value_t = 0.0, value_name = "T")]
    ramp_start: f64,
    /// Switch the wheel/rail contact forces off.
    #[arg(long)]
    no_contact: bool,
    /// CSV output file.
    #[arg(long, value_name = "FILE.csv")]
    out: PathBuf,
}

impl RunArgs {
    fn speed_profile(&self) -> SpeedProfile {
        SpeedProfile::ramp(self.speed, self.ramp_acceleration, self.ramp_start)
    }

    fn integrator(&self, budget: &BudgetArg) -> IntegratorOptions {
        let mut options = IntegratorOptions {
            rtol: self.rtol,
            atol: self.atol,
            ..budget.integrator()
        };
        if let Some(h) = self.max_step {
            options.max_step = h;
        }
        options
    }
}

#[derive(Args)]
struct SimulateArgs {
    #[command(flatten)]
    bogie: BogieArgs,
    #[command(flatten)]
    run: RunArgs,
    /// Initial disturbance body.coordinate=value, body front|rear|frame, coordinate
    /// y|psi|phi; repeatable. Given at all, it replaces the default front.y=1e-3.
    #[arg(long, value_name = "BODY.COORD=VALUE", value_parser = Disturbance::parse)]
    disturb: Vec<Disturbance>,
    /// Hold bodies fixed at their initial state: any of front, rear, frame.
    #[arg(long, value_delimiter = ',', value_name = "BODIES", value_parser = parse_body)]
    fix: Vec<Body>,
    /// Initial state: `spec` (the spec's rule: wheelsets at the centred static height,
    /// the rest zero, plus the disturbances; the published runs), `quasi-static`
    /// (heights and rolls in equilibrium at the disturbed positions; for large
    /// disturbances) or `curving` (every position and spin in equilibrium with the
    /// track at the start, the steady curving state in a curve, plus the disturbances).
    #[arg(long, default_value = "spec", value_name = "RULE", value_parser = parse_initial_state)]
    initial_state: InitialState,
    #[command(flatten)]
    track: track::TrackArgs,
}

#[derive(Args)]
struct CurvingArgs {
    #[command(flatten)]
    bogie: BogieArgs,
    /// Speed V [m/s].
    #[arg(long, default_value_t = 135.0)]
    speed: f64,
    #[command(flatten)]
    track: track::TrackArgs,
    /// Also write the state's every quantity, as `simulate` does, in one row to FILE.csv.
    #[arg(long, value_name = "FILE.csv")]
    out: Option<PathBuf>,
}

#[derive(Args)]
struct BenchArgs {
    #[command(flatten)]
    table: TableArg,
    /// Repetitions of each measurement (the median is reported).
    #[arg(long, default_value_t = 7, value_parser = clap::value_parser!(u32).range(1..))]
    runs: u32,
    #[command(flatten)]
    method: MethodArg,
    /// rtol = atol of the whole runs.
    #[arg(long, default_value_t = 1e-6)]
    tol: f64,
}

fn parse_body(text: &str) -> Result<Body, String> {
    Body::from_name(text.trim())
        .ok_or_else(|| format!("unknown body '{text}' (front, rear, frame)"))
}

/// Output into a pipe whose reader has gone (`bogie vehicle linear | head -1`) ends the
/// command quietly, as it ends `cat` or `grep`. Rust ignores SIGPIPE, so every such
/// write failed, and `println!` panicked with a backtrace. Only the command line does
/// this: the FMU, a library in its master's process, leaves the master's signals alone.
fn end_quietly_on_a_closed_pipe() {
    #[cfg(unix)]
    // SAFETY: called first in main, before any thread exists; SIG_DFL is always a
    // valid disposition for SIGPIPE.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}

fn main() -> ExitCode {
    end_quietly_on_a_closed_pipe();
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(error) => return failure::parse_refused(error),
    };
    if let Err(message) = parent::tie_to_parent() {
        return Failure::Failed(message).report();
    }
    let result = match cli.command {
        Command::Simulate(args) => simulate(args),
        Command::Curving(args) => curving(args),
        Command::Bench(args) => run_bench(args),
        Command::Table(command) => table::run(command),
        Command::Stability(args) => stability::characteristic_speeds(args),
        Command::Bifurcation(args) => stability::bifurcation(args),
        Command::Vehicle(command) => vehicle::run(command),
        Command::Assess(args) => assess::run(args),
    };
    if let Some((count, reason)) = workers::refusals() {
        eprintln!(
            "bogie: notice: the operating system refused {count} thread{}: {reason}. That \
             work ran on the calling thread, to the same figures, in more time (is the \
             process limit, `ulimit -u`, low?)",
            if count == 1 { "" } else { "s" }
        );
    }
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(failure) => failure.report(),
    }
}

/// Prud'homme's α for the running-safety figures: 1, the standard's value for locomotives
/// and passenger vehicles (0.85 for freight wagons).
const PASSENGER_VEHICLE: f64 = 1.0;

/// The table named on the command line, or the project's own `resources/rsgeo.dat`.
fn load_table(arg: &TableArg) -> Result<Arc<ContactTable>, String> {
    let path = match &arg.table {
        Some(path) => path.clone(),
        None => default_table_path().ok_or_else(|| {
            "no --table given and the project's own table resources/rsgeo.dat was not found \
             (looked in the current directory and in the source tree)"
                .to_string()
        })?,
    };
    let table = ContactTable::from_file(&path).map_err(|e| e.to_string())?;
    for notice in table.notices() {
        eprintln!("bogie: notice: {notice}");
    }
    eprintln!(
        "bogie: notice: contact table {} ({} rows), SHA-256 {}",
        path.display(),
        table.len(),
        table.sha256()
    );
    Ok(Arc::new(table))
}

/// Nadal's watch over the wheels of a run whose rows are named `names` (each wheel's
/// `….Y_over_Q`), and the positions of those quotients in a row.
fn nadal_watch(names: &[String], table: &ContactTable, mu: f64) -> (NadalWatch, Vec<usize>) {
    let columns: Vec<usize> = (0..names.len())
        .filter(|&i| names[i].ends_with(".Y_over_Q"))
        .collect();
    let wheels = columns
        .iter()
        .map(|&i| names[i].trim_end_matches(".Y_over_Q").to_string())
        .collect();
    (
        NadalWatch::new(wheels, table.steepest_contact_angle(), mu),
        columns,
    )
}

/// The run's samples against Nadal's criterion, as facts (the largest quotient, how
/// often and how long at most a wheel was above the limit): a flange impact passes it
/// for a sample or two, a climbing wheel stays above it (docs/vehicle.md). Also after a
/// run that failed midway: its rows are kept, and so is what they say. Before the
/// integrator's statistics, which stay the last line (`cooperrider_bogie.work_precision`
/// reads it).
fn print_nadal(nadal: &NadalWatch) {
    eprintln!("bogie: notice: Y/Q: {nadal}");
}

/// What a run leaves as it goes: its CSV rows, Nadal's watch over its wheels, the
/// running-safety figures, and a bar of the simulated time on a terminal.
struct RunRecord {
    csv: CsvWriter,
    nadal: NadalWatch,
    /// Where each watched wheel's Y/Q is in a row.
    quotients: Vec<usize>,
    /// The running-safety figures, or why rows this far apart give none.
    safety: Result<RowSafety, String>,
    bar: Bar,
    t_end: f64,
}

impl RunRecord {
    /// The CSV file `out` for `rows` rows of `names` (refused before it is made when they
    /// cannot fit), the watch of [`nadal_watch`], the running-safety figures of a vehicle
    /// whose static wheel load is `wheel_load` \[N\] from rows `interval` \[s\] apart, and
    /// the bar up to `t_end`.
    fn create(
        out: &Path,
        names: &[String],
        (rows, interval): (u64, f64),
        (nadal, quotients): (NadalWatch, Vec<usize>),
        wheel_load: f64,
        t_end: f64,
    ) -> Result<Self, String> {
        let safety = RowSafety::new(names, interval, PASSENGER_VEHICLE, wheel_load);
        let csv = CsvWriter::create(out, names, rows)?;
        Ok(RunRecord {
            csv,
            nadal,
            quotients,
            safety,
            bar: Bar::simulated_time(t_end),
            t_end,
        })
    }

    /// Also the car body's accelerations, for a wagon's rows of `names` whose bogies are
    /// ±`l` \[m\] from its centre.
    fn with_car_body(mut self, names: &[String], l: f64) -> Self {
        self.safety = self.safety.and_then(|s| s.with_car_body(names, l));
        self
    }

    /// The row of `values` at time `t`.
    fn row(&mut self, t: f64, values: &[f64]) -> Result<(), String> {
        self.bar.simulated_to(t, self.t_end);
        self.nadal
            .sample(t, self.quotients.iter().map(|&i| values[i]));
        if let Ok(safety) = &mut self.safety {
            safety.row(t, values);
        }
        self.csv.row(t, values)
    }

    /// The bar gone, the CSV file complete, and Nadal's verdict and the running-safety
    /// figures printed: after a run that failed midway too, whose rows are kept.
    fn finish(self) -> Result<(), String> {
        drop(self.bar);
        self.csv.finish()?;
        print_nadal(&self.nadal);
        match &self.safety {
            Ok(safety) => {
                eprintln!(
                    "bogie: notice: running safety (EN 14363-style, α = {PASSENGER_VEHICLE}): {}",
                    safety.safety()
                );
                if let Some(car_body) = safety.car_body() {
                    eprintln!(
                        "bogie: notice: car body accelerations above the bogies (0.4–10 Hz): \
                         {car_body}"
                    );
                }
            }
            Err(reason) => eprintln!("bogie: notice: running safety: not computed: {reason}"),
        }
        Ok(())
    }
}

pub(crate) fn parse_initial_state(text: &str) -> Result<InitialState, String> {
    InitialState::from_name(text).ok_or_else(|| {
        format!(
            "'{text}' is not an initial-state rule ({})",
            InitialState::NAMES.join(", ")
        )
    })
}

fn default_table_path() -> Option<PathBuf> {
    [
        PathBuf::from("resources/rsgeo.dat"),
        Path::new(env!("CARGO_MANIFEST_DIR")).join("resources/rsgeo.dat"),
    ]
    .into_iter()
    .find(|p| p.is_file())
}

fn simulate(args: SimulateArgs) -> Result<(), Failure> {
    let table = load_table(&args.bogie.table)?;
    let mut setup = Setup {
        speed: args.run.speed_profile(),
        integrator: args.run.integrator(&args.bogie.budget),
        initial_state: args.initial_state,
        ..args.bogie.setup()?
    };
    if !args.disturb.is_empty() {
        setup.disturbances = args.disturb.clone();
    }
    setup.model.contact_forces = !args.run.no_contact;
    for body in &args.fix {
        setup.model.set_fixed(*body, true);
    }
    setup.track = args.track.track(&setup.params, setup.start_time)?;
    // On a track, each body's distance along it, curvature and cant follow the spec's
    // quantities; without one the CSV is the spec's.
    let mut names = quantity_names();
    let on_rails = setup.track.as_ref().is_some_and(|t| t.rails.is_some());
    if setup.track.is_some() {
        names.extend(track_quantity_names());
    }
    if on_rails {
        names.extend(rail_quantity_names());
    }
    let watch = nadal_watch(&names, &table, setup.params.mu);
    let mut simulation = setup.build(table)?;
    for warning in start_warnings(&simulation, args.initial_state) {
        eprintln!("bogie: warning: {warning}");
    }
    let bogie = simulation.bogie().clone();
    let t_end = args.run.t_end;
    let rows = simulation.output_points(t_end, args.run.output_interval)?;
    let wheel_load = setup.params.wheelset_static_load() / 2.0;
    let rows = (rows, args.run.output_interval);
    let mut record = RunRecord::create(&args.run.out, &names, rows, watch, wheel_load, t_end)?;
    let mut values = Vec::with_capacity(names.len());
    let result = simulation.run(t_end, args.run.output_interval, |t, x| {
        values.clear();
        values.extend(
            Snapshot::evaluate(&bogie, t, x)
                .map_err(|e| e.to_string())?
                .values(),
        );
        if let Some(track) = bogie.track_terms(t).map_err(|e| e.to_string())? {
            values.extend(track.values());
            if on_rails {
                values.extend(track.rail_values(setup.params.a));
            }
        }
        Ok(record.row(t, &values)?)
    });
    record.finish().failed()?;
    print_statistics(simulation.time(), setup.method, &simulation.statistics());
    let midway = matches!(
        result,
        Err(SimulationError::Integration { .. } | SimulationError::StepBudget(_))
    );
    let budget = match &result {
        Err(SimulationError::StepBudget(budget)) => Some(budget),
        _ => None,
    };
    let hint = budget_hint(budget, args.bogie.budget.max_steps);
    run_outcome(result, midway, &args.run.out, &hint).failed()
}

/// `bogie curving`: the curving state at the start of the track options' track.
fn curving(args: CurvingArgs) -> Result<(), Failure> {
    let table = load_table(&args.bogie.table)?;
    let mut setup = Setup {
        speed: SpeedProfile::constant(args.speed),
        initial_state: InitialState::Curving,
        disturbances: Vec::new(),
        ..args.bogie.setup()?
    };
    setup.track = args.track.track(&setup.params, setup.start_time)?;
    match &setup.track {
        None => {
            return Err(Failure::Refused(
                "give the track: --track FILE.json or --curve-radius R".to_string(),
            ))
        }
        Some(track) if track.rails.is_some() => {
            return Err(Failure::Refused(
                "the curving state is the design track's: its irregularities (--irregularities, \
                 a track file's) have no steady state; run `bogie simulate` on them"
                    .to_string(),
            ))
        }
        Some(_) => {}
    }
    let simulation = setup.build(table)?;
    let (bogie, t, x) = (simulation.bogie(), simulation.time(), simulation.state());
    let report = CurvingReport::evaluate(bogie, t, x).failed()?;
    println!("{report}");
    if let Some(out) = &args.out {
        let mut names = quantity_names();
        names.extend(track_quantity_names());
        let mut values: Vec<f64> = Snapshot::evaluate(bogie, t, x).failed()?.values().to_vec();
        if let Some(track) = bogie.track_terms(t).map_err(|e| e.to_string())? {
            values.extend(track.values());
        }
        let mut csv = CsvWriter::create(out, &names, 1)?;
        csv.row(t, &values)?;
        csv.finish()?;
    }
    Ok(())
}

/// A run's result for the command line, its error followed by `hint`: a failure
/// `midway` (the integration stopped) says that the rows up to then are in `out`.
fn run_outcome<E: std::fmt::Display>(
    result: Result<(), E>,
    midway: bool,
    out: &Path,
    hint: &str,
) -> Result<(), String> {
    result.map_err(|e| {
        if midway {
            format!("{e}{hint} (rows up to then are in {})", out.display())
        } else {
            format!("{e}{hint}")
        }
    })
}

/// The analysis' default settings with `--threads`, when given.
fn stability_settings(threads: Option<u16>) -> StabilitySettings {
    let mut settings = StabilitySettings::default();
    if let Some(n) = threads {
        settings.threads = n.into();
    }
    settings
}

/// The run's closing line on standard error.
fn print_statistics(time: f64, method: Method, stats: &Statistics) {
    eprintln!(
        "bogie: t = {} s ({method}), {} accepted and {} rejected steps, {} right-hand-side evaluations{}",
        Figure(time),
        stats.accepted_steps,
        stats.rejected_steps,
        stats.rhs_evaluations,
        if stats.jacobian_evaluations > 0 {
            format!(
                " ({} finite-difference Jacobians)",
                stats.jacobian_evaluations
            )
        } else {
            String::new()
        }
    );
}

fn run_bench(args: BenchArgs) -> Result<(), Failure> {
    let table = load_table(&args.table)?;
    let report = bench::run(table, args.runs as usize, args.method.method, args.tol).failed()?;
    print!("{report}");
    Ok(())
}
