//! `bogie`: the command line of the Cooperrider bogie engine.

// The arguments' doc comments are clap's help text, printed as written: a unit in
// brackets (`[mm]`) reads as a unit there, and escaping it for rustdoc would print the
// backslashes.
#![allow(rustdoc::broken_intra_doc_links)]

mod output;
mod progress;

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Arc;

use clap::{Args, Parser, Subcommand};

use output::{check_writable, CsvWriter};

use cooperrider_bogie::bench;
use cooperrider_bogie::bogie::speed::LOWEST_VALID_SPEED;
use cooperrider_bogie::bogie::state::Body;
use cooperrider_bogie::derailment::NadalWatch;
use cooperrider_bogie::figure::Figure;
use cooperrider_bogie::generator::{self, geometry::TrackLayout, TableSettings};
use cooperrider_bogie::integrator::{IntegratorOptions, Method, Statistics, DEFAULT_MAX_STEPS};
use cooperrider_bogie::profiles::{read_point_file, PointAxes, Profile, Uic60Head, S1002};
use cooperrider_bogie::report::{quantity_names, Snapshot};
use cooperrider_bogie::simulation::{low_speed_warning, start_warnings, InitialState, StepBudget};
use cooperrider_bogie::stability::analysis::{
    analyse, linear_analysis, linear_json, parameter_values, StabilityReport, StabilitySettings,
};
use cooperrider_bogie::vehicle::cosimulation::{CoSimulation, Coupling};
use cooperrider_bogie::vehicle::modes::linear_report;
use cooperrider_bogie::vehicle::simulation::{wagon_quantities, wagon_quantity_names};
use cooperrider_bogie::vehicle::{CarBodyParameters, WagonDisturbance, WagonRunError, WagonSetup};
use cooperrider_bogie::workers;
use cooperrider_bogie::{
    ContactTable, Disturbance, Parameters, Setup, SimulationError, SpeedProfile,
};

use progress::Bar;

#[derive(Parser)]
#[command(
    name = "bogie",
    version,
    about = "Cooperrider bogie dynamics: simulate, benchmark"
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
            method: self.method.method,
            integrator: self.budget.integrator(),
            ..Setup::default()
        })
    }
}

#[derive(Args)]
struct StabilityArgs {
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
}

#[derive(Args)]
struct BifurcationArgs {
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
}

#[derive(Subcommand)]
enum TableCommand {
    /// Generate an RSGEO contact table from a wheel and a rail profile.
    #[command(allow_hyphen_values = true)]
    Generate(GenerateArgs),
    /// Per-column deviations of table B from table A and their contact jumps.
    Compare { a: PathBuf, b: PathBuf },
}

#[derive(Args)]
struct GenerateArgs {
    /// Wheel profile: `s1002` (the standard's definition) or a point file (.prw or
    /// two columns y z; lateral from the tape circle, field side positive).
    #[arg(long, default_value = "s1002")]
    wheel: String,
    /// Mirror the wheel file's lateral axis (besides a .prw header's own mirror.y).
    #[arg(long)]
    wheel_mirror_y: bool,
    /// Rail profile: `uic60` (60E1 from its arcs, uncanted) or a point file (.prr or two
    /// columns y z, z downwards, gauge side negative; already canted files need
    /// --inclination 0).
    #[arg(long, default_value = "uic60")]
    rail: String,
    /// Mirror the rail file's lateral axis.
    #[arg(long)]
    rail_mirror_y: bool,
    /// Gauge [mm], measured --gauge-depth below the top of rail.
    #[arg(long, default_value_t = 1435.0)]
    gauge: f64,
    #[arg(long, default_value_t = 14.0)]
    gauge_depth: f64,
    /// Rail inclination towards the track centre (a slope: 0.025 = 1:40).
    #[arg(long, default_value_t = 0.025)]
    inclination: f64,
    /// Flange-back spacing [mm].
    #[arg(long, default_value_t = 1360.0)]
    flange_back_spacing: f64,
    /// Nominal rolling radius [mm].
    #[arg(long, default_value_t = 425.0)]
    nominal_radius: f64,
    /// Nominal rolling circle, from the flange back [mm].
    #[arg(long, default_value_t = 70.0)]
    nominal_circle: f64,
    /// Lateral range ±y [mm] and step [mm].
    #[arg(long, default_value_t = 17.0)]
    y_max: f64,
    #[arg(long, default_value_t = 0.01)]
    y_step: f64,
    /// Static normal force N0 [N] (default: half the static wheelset load).
    #[arg(long)]
    normal_force: Option<f64>,
    /// Output table.
    #[arg(long, value_name = "FILE")]
    out: PathBuf,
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
}

impl ParamsArg {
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
    /// the rest zero, plus the disturbances; the published runs) or `quasi-static`
    /// (heights and rolls in equilibrium at the disturbed positions; for large
    /// disturbances).
    #[arg(long, default_value = "spec", value_name = "RULE", value_parser = parse_initial_state)]
    initial_state: InitialState,
}

#[derive(Subcommand)]
enum VehicleCommand {
    /// Simulate the whole wagon (car body and two bogies, 62 states, one system) and
    /// write every reported quantity to a CSV file.
    #[command(allow_hyphen_values = true)]
    Simulate(VehicleSimulateArgs),
    /// The wagon's linear analysis: its v_H beside the single bogie's, and the car
    /// body's modes (lower and upper sway, bounce, pitch, yaw) at a speed.
    #[command(allow_hyphen_values = true)]
    Linear(VehicleLinearArgs),
    /// The wagon's v_C from settled cycles, at each bogie: the single bogie's search
    /// (from the hunting cycle at 135 m/s down in 5 m/s steps, then bisection to
    /// 0.05 m/s), run on the whole wagon; a line per settling run on standard error.
    /// With --cosim-step the sweep runs on the co-simulated wagon, from the end of the
    /// same (chaotic) approach at 135 m/s as the monolithic search.
    #[command(allow_hyphen_values = true)]
    Stability(VehicleStabilityArgs),
    /// Measure whole wagon runs: 25 s at 135 and 40 m/s (single thread).
    #[command(allow_hyphen_values = true)]
    Bench(BenchArgs),
}

#[derive(Args)]
struct VehicleLinearArgs {
    #[command(flatten)]
    wagon: WagonArgs,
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
struct VehicleStabilityArgs {
    #[command(flatten)]
    wagon: WagonArgs,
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
struct VehicleSimulateArgs {
    #[command(flatten)]
    wagon: WagonArgs,
    #[command(flatten)]
    method: MethodArg,
    #[command(flatten)]
    budget: BudgetArg,
    #[command(flatten)]
    run: RunArgs,
    /// Initial disturbance bogie.body.coordinate=value, bogie leading|trailing, body
    /// front|rear|frame, coordinate y|psi|phi; repeatable. Given at all, it replaces the
    /// default leading.front.y=1e-3.
    #[arg(long, value_name = "BOGIE.BODY.COORD=VALUE", value_parser = WagonDisturbance::parse)]
    disturb: Vec<WagonDisturbance>,
    #[command(flatten)]
    coupling: CouplingArg,
}

/// How the wagon is solved: as one system, or as a co-simulation of its parts.
#[derive(Args)]
struct CouplingArg {
    /// Co-simulate the wagon at this communication step [s] instead of integrating it
    /// as one system: the Jacobi master of scripts/wagon_cosim.py over the same bogie
    /// and car-body steps as the FMUs, inputs extrapolated linearly from their last two
    /// values.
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
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Simulate(args) => simulate(args),
        Command::Bench(args) => run_bench(args),
        Command::Table(TableCommand::Generate(args)) => generate_table(args),
        Command::Table(TableCommand::Compare { a, b }) => compare_tables(&a, &b),
        Command::Stability(args) => stability(args),
        Command::Bifurcation(args) => bifurcation(args),
        Command::Vehicle(VehicleCommand::Simulate(args)) => vehicle_simulate(args),
        Command::Vehicle(VehicleCommand::Linear(args)) => vehicle_linear(args),
        Command::Vehicle(VehicleCommand::Stability(args)) => vehicle_stability(args),
        Command::Vehicle(VehicleCommand::Bench(args)) => vehicle_bench(args),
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
        Err(message) => {
            eprintln!("bogie: error: {message}");
            ExitCode::FAILURE
        }
    }
}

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
/// integrator's statistics, which stay the last line (scripts/work_precision.py reads
/// it).
fn print_nadal(nadal: &NadalWatch) {
    eprintln!("bogie: notice: Y/Q: {nadal}");
}

fn parse_initial_state(text: &str) -> Result<InitialState, String> {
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

fn simulate(args: SimulateArgs) -> Result<(), String> {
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
    let names = quantity_names();
    let (mut nadal, quotients) = nadal_watch(&names, &table, setup.params.mu);
    let mut simulation = setup.build(table).map_err(|e| e.to_string())?;
    for warning in start_warnings(&simulation, args.initial_state) {
        eprintln!("bogie: warning: {warning}");
    }
    let bogie = simulation.bogie().clone();
    let t_end = args.run.t_end;
    let rows = simulation
        .output_points(t_end, args.run.output_interval)
        .map_err(|e| e.to_string())?;
    let mut csv = CsvWriter::create(&args.run.out, &names, rows)?;
    let bar = Bar::simulated_time(t_end);
    let result = simulation.run(t_end, args.run.output_interval, |t, x| {
        bar.simulated_to(t, t_end);
        let values = Snapshot::evaluate(&bogie, t, x)
            .map_err(|e| e.to_string())?
            .values();
        nadal.sample(t, quotients.iter().map(|&i| values[i]));
        csv.row(t, &values)
    });
    drop(bar);
    csv.finish()?;
    print_nadal(&nadal);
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
    run_outcome(result, midway, &args.run.out, &hint)
}

fn vehicle_simulate(args: VehicleSimulateArgs) -> Result<(), String> {
    let (table, params, car_body) = args.wagon.load()?;
    let coupling = args.coupling.coupling()?;
    let mut setup = WagonSetup {
        params,
        car_body,
        speed: args.run.speed_profile(),
        integrator: args.run.integrator(&args.budget),
        method: args.method.method,
        ..WagonSetup::default()
    };
    if !args.disturb.is_empty() {
        setup.disturbances = args.disturb.clone();
    }
    setup.model.contact_forces = !args.run.no_contact;
    let speed = setup.speed.at(setup.start_time);
    if speed < LOWEST_VALID_SPEED {
        eprintln!("bogie: warning: {}", low_speed_warning(speed));
    }
    if let Some(coupling) = coupling {
        return cosimulate(&setup, table, coupling, &args.run);
    }
    let names = wagon_quantity_names();
    let (mut nadal, quotients) = nadal_watch(&names, &table, setup.params.mu);
    let mut simulation = setup.build(table).map_err(|e| e.to_string())?;
    let wagon = simulation.wagon().clone();
    let t_end = args.run.t_end;
    let rows = simulation
        .output_points(t_end, args.run.output_interval)
        .map_err(|e| e.to_string())?;
    let mut csv = CsvWriter::create(&args.run.out, &names, rows)?;
    let bar = Bar::simulated_time(t_end);
    let result = simulation.run(t_end, args.run.output_interval, |t, x| {
        bar.simulated_to(t, t_end);
        let values = wagon_quantities(&wagon, t, x).map_err(|e| e.to_string())?;
        nadal.sample(t, quotients.iter().map(|&i| values[i]));
        csv.row(t, &values)
    });
    drop(bar);
    csv.finish()?;
    print_nadal(&nadal);
    print_statistics(simulation.time(), setup.method, &simulation.statistics());
    let midway = matches!(
        result,
        Err(WagonRunError::Integration { .. } | WagonRunError::StepBudget(_))
    );
    let hint = budget_hint(wagon_budget(&result), args.budget.max_steps);
    run_outcome(result, midway, &args.run.out, &hint)
}

/// `bogie vehicle simulate --cosim-step`: the rows at every output interval (a
/// multiple of the communication step), reported from the parts' states as the
/// monolithic run's are.
fn cosimulate(
    setup: &WagonSetup,
    table: Arc<ContactTable>,
    coupling: Coupling,
    run: &RunArgs,
) -> Result<(), String> {
    let wagon = setup.wagon(table.clone()).map_err(|e| e.to_string())?;
    let names = wagon_quantity_names();
    let (mut nadal, quotients) = nadal_watch(&names, &table, setup.params.mu);
    let mut cosimulation = CoSimulation::new(setup, table, coupling).map_err(|e| e.to_string())?;
    let rows = cosimulation
        .output_points(run.t_end, run.output_interval)
        .map_err(|e| e.to_string())?;
    let mut csv = CsvWriter::create(&run.out, &names, rows)?;
    let bar = Bar::simulated_time(run.t_end);
    let result = cosimulation.run(run.t_end, run.output_interval, |t, x| {
        bar.simulated_to(t, run.t_end);
        let values = wagon_quantities(&wagon, t, x).map_err(|e| e.to_string())?;
        nadal.sample(t, quotients.iter().map(|&i| values[i]));
        csv.row(t, &values)
    });
    drop(bar);
    csv.finish()?;
    print_nadal(&nadal);
    eprintln!(
        "bogie: co-simulated to t = {} s ({coupling})",
        cosimulation.time()
    );
    let midway = matches!(
        result,
        Err(WagonRunError::CoSimulation { .. } | WagonRunError::CarBody { .. })
    );
    let hint = budget_hint(wagon_budget(&result), setup.integrator.max_steps);
    run_outcome(result, midway, &run.out, &hint)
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

fn vehicle_bench(args: BenchArgs) -> Result<(), String> {
    let table = load_table(&args.table)?;
    let runs = args.runs as usize;
    let figures = bench::wagon_runs(table.clone(), runs, args.method.method, args.tol)
        .map_err(|e| e.to_string())?;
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

/// The analysis' default settings with `--threads`, when given.
fn stability_settings(threads: Option<u16>) -> StabilitySettings {
    let mut settings = StabilitySettings::default();
    if let Some(n) = threads {
        settings.threads = n.into();
    }
    settings
}

fn vehicle_stability(args: VehicleStabilityArgs) -> Result<(), String> {
    use cooperrider_bogie::vehicle::stability::{wagon_critical_speed, Progress};
    use cooperrider_bogie::vehicle::BogiePosition;
    let (table, params, car_body) = args.wagon.load()?;
    let coupling = args.coupling.coupling()?;
    let settings = stability_settings(args.threads);
    let setup = WagonSetup {
        params,
        car_body,
        speed: SpeedProfile::constant(settings.sweep_start),
        integrator: args.budget.integrator(),
        ..WagonSetup::default()
    };
    let start = std::time::Instant::now();
    let linear = linear_report(
        &setup.wagon(table.clone()).map_err(|e| e.to_string())?,
        40.0,
        &settings,
    )?;
    let v_h = linear.wagon_hopf.speed;
    let lowest_start = cooperrider_bogie::stability::cycles::lowest_sweep_start(v_h);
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
            settings.sweep_start,
            lowest_start,
            settings.sweep_step,
            settings.bracket,
            &settings.settle,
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
    if args.json {
        let mut json = serde_json::json!({
            "v_H": v_h,
            "bogie_v_H": linear.bogie_hopf.speed,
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
                    "bracket": [r.low, r.high],
                    "start": r.start,
                    "derailed_starts": r.derailed_starts,
                    "runs": r.runs.len(),
                }),
                Err(e) => serde_json::json!({ "error": e }),
            };
        }
        println!("{json}");
    } else {
        println!(
            "v_H wagon {:.2} m/s (single bogie {:.2} m/s)",
            v_h, linear.bogie_hopf.speed
        );
        if let Some(c) = coupling {
            println!("v_C of the co-simulated wagon: {c}");
        }
        for (position, result) in BogiePosition::BOTH.iter().zip(&results) {
            match result {
                Ok(r) => println!(
                    "v_C at the {position} bogie: in [{:.3}, {:.3}] m/s ({} settling runs from {} m/s{})",
                    r.low,
                    r.high,
                    r.runs.len(),
                    r.start,
                    if r.derailed_starts.is_empty() {
                        String::new()
                    } else {
                        format!("; starts left the table at {:?} m/s", r.derailed_starts)
                    }
                ),
                Err(e) => println!("v_C at the {position} bogie: failed: {e}"),
            }
        }
        eprintln!("bogie: wagon stability in {seconds:.1} s");
    }
    if results.iter().any(Result::is_err) {
        return Err("a v_C search failed (above)".into());
    }
    Ok(())
}

fn vehicle_linear(args: VehicleLinearArgs) -> Result<(), String> {
    // A bad table is reported first, then a bad speed, then bad parameters.
    let table = load_table(&args.wagon.table)?;
    if !(args.speed.is_finite() && args.speed >= LOWEST_VALID_SPEED) {
        return Err(format!(
            "--speed {} m/s: the modes need a finite speed >= {LOWEST_VALID_SPEED} m/s",
            args.speed
        ));
    }
    let (params, car_body) = wagon_parameters(&args.wagon.params, &args.wagon.car_body)?;
    let setup = WagonSetup {
        params,
        car_body,
        speed: SpeedProfile::constant(args.speed),
        ..WagonSetup::default()
    };
    let wagon = setup.wagon(table.clone()).map_err(|e| e.to_string())?;
    let settings = stability_settings(args.threads);
    let start = std::time::Instant::now();
    let report = linear_report(&wagon, args.speed, &settings)?;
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
        println!("{json}");
    } else {
        print!("{report}");
        eprintln!("bogie: linear analysis in {seconds:.2} s");
    }
    Ok(())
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

fn run_bench(args: BenchArgs) -> Result<(), String> {
    let table = load_table(&args.table)?;
    let report = bench::run(table, args.runs as usize, args.method.method, args.tol)
        .map_err(|e| e.to_string())?;
    print!("{report}");
    Ok(())
}

fn profile_from(
    spec: &str,
    builtin: &str,
    make: fn() -> Box<dyn Profile>,
    axes: PointAxes,
) -> Result<Box<dyn Profile>, String> {
    if spec.eq_ignore_ascii_case(builtin) {
        return Ok(make());
    }
    Ok(Box::new(read_point_file(Path::new(spec), axes)?))
}

fn generate_table(args: GenerateArgs) -> Result<(), String> {
    let wheel = profile_from(
        &args.wheel,
        "s1002",
        || Box::new(S1002),
        PointAxes {
            mirror_lateral: args.wheel_mirror_y,
            mirror_height: false,
        },
    )?;
    let rail = profile_from(
        &args.rail,
        "uic60",
        || Box::new(Uic60Head),
        PointAxes {
            mirror_lateral: args.rail_mirror_y,
            mirror_height: true,
        },
    )?;
    let mut settings = TableSettings {
        layout: TrackLayout {
            gauge: args.gauge,
            gauge_depth: args.gauge_depth,
            inclination: args.inclination,
            flange_back_spacing: args.flange_back_spacing,
            nominal_radius: args.nominal_radius,
            nominal_circle_offset: args.nominal_circle,
        },
        y_max: args.y_max,
        y_step: args.y_step,
        ..TableSettings::default()
    };
    if let Some(n) = args.normal_force {
        settings.normal_force = n;
    }
    // Written after the generation's seconds (minutes at a fine --y-step).
    check_writable(&args.out)?;
    let start = std::time::Instant::now();
    let table = generator::generate(
        wheel.as_ref(),
        rail.as_ref(),
        &settings,
        &Bar::counting("generating the table", "rows"),
    )?;
    let elapsed = start.elapsed().as_secs_f64();
    std::fs::write(&args.out, table.to_rsgeo())
        .map_err(|e| format!("cannot write {}: {e}", args.out.display()))?;
    eprintln!(
        "bogie: wrote {} ({} rows in {elapsed:.2} s)",
        args.out.display(),
        table.rows.len()
    );
    for line in table.header.iter().filter(|l| {
        l.starts_with("contact jump") || l.starts_with("near-conformal") || l.starts_with("narrow")
    }) {
        eprintln!("bogie: {line}");
    }
    Ok(())
}

fn compare_tables(a: &Path, b: &Path) -> Result<(), String> {
    let load = |p: &Path| ContactTable::from_file(p).map_err(|e| e.to_string());
    let comparison = generator::compare::compare(&load(a)?, &load(b)?)?;
    print!("{comparison}");
    Ok(())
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

fn stability(args: StabilityArgs) -> Result<(), String> {
    let setup = args.bogie.setup()?;
    let params = setup.params;
    let table = load_table(&args.bogie.table)?;
    let settings = stability_settings(args.threads);
    if args.linear_only {
        let start = std::time::Instant::now();
        let (hopf, modes) = linear_analysis(&setup, &table, &settings)?;
        let seconds = start.elapsed().as_secs_f64();
        if args.json {
            println!(
                "{}",
                linear_json(&hopf, &modes, &table, &settings, &params, seconds)
            );
        } else {
            println!("table: {}", table.source_name());
            println!(
                "v_H = {:.2} m/s (hunting frequency {:.3} Hz); {seconds:.3} s",
                hopf.speed, hopf.frequency
            );
        }
        return Ok(());
    }
    let report = analyse_showing_progress(&setup, &table, &settings)?;
    if args.json {
        println!("{}", report.to_json(&table, &settings, &params));
    } else {
        println!(
            "table: {}; simulations by {} at rtol = atol = {:e}",
            table.source_name(),
            report.method,
            report.integrator.rtol
        );
        let failed = |e: &String| format!("failed: {e}");
        println!(
            "v_H = {:.2} m/s (hunting frequency {:.3} Hz); {}",
            report.hopf.speed,
            report.hopf.frequency,
            report.growth.as_ref().map_or_else(failed, |g| format!(
                "growth rate of a 1e-5 m disturbance {:.3}/s at v_H - 1, {:.3}/s at v_H + 1",
                g.0, g.1
            ))
        );
        println!(
            "v_C: {}",
            report.critical.as_ref().map_or_else(failed, |c| format!(
                "in [{:.3}, {:.3}] m/s (down-sweep from {} m/s)",
                c.low, c.high, c.start
            ))
        );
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
        println!(
            "v_S: {}",
            report
                .symmetry
                .as_ref()
                .map_or_else(failed, |v| format!("in [{:.3}, {:.3}] m/s", v.low, v.high))
        );
        println!("{:.1} s wall", report.seconds[4]);
    }
    let errors = report.errors();
    if !errors.is_empty() {
        // The parts that worked are printed above; the exit status says that some failed.
        let names: Vec<&str> = errors.iter().map(|e| e.0).collect();
        return Err(format!(
            "the analysis is incomplete: {} failed ({})",
            names.join(", "),
            errors
                .iter()
                .map(|(q, e)| format!("{q}: {e}"))
                .collect::<Vec<_>>()
                .join("; ")
        ));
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

fn bifurcation(args: BifurcationArgs) -> Result<(), String> {
    let speeds = parse_speeds(&args.speeds)?;
    let setup = args.bogie.setup()?;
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
    )?;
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
        .map_err(|e| format!("cannot write {}: {e}", args.out.display()))?;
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
            "speeds": speeds,
            "points": points.iter().map(|p| serde_json::json!({
                "V": p.speed, "sweep": if p.up { "up" } else { "down" }, "derailed": p.derailed,
                "amplitude": p.amplitude, "offset": p.offset,
            })).collect::<Vec<_>>(),
        });
        println!("{json}");
    }
    if let Some(plot) = &args.plot {
        let report = analyse_showing_progress(&setup, &table, &settings)?;
        let middle = |r: Result<(f64, f64), &String>, name: &str| {
            r.map(|(low, high)| 0.5 * (low + high))
                .map_err(|e| format!("the plot marks {name}, which failed: {e}"))
        };
        let v_c = middle(report.critical.as_ref().map(|c| (c.low, c.high)), "v_C")?;
        let v_s = middle(report.symmetry.as_ref().map(|v| (v.low, v.high)), "v_S")?;
        let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts/plot-bifurcation");
        let status = std::process::Command::new(&script)
            .arg(&args.out)
            .arg(plot)
            .arg(format!("{v_c}"))
            .arg(format!("{}", report.hopf.speed))
            .arg(format!("{v_s}"))
            .arg(table.source_name())
            .status()
            .map_err(|e| format!("cannot run {}: {e}", script.display()))?;
        if !status.success() {
            return Err(format!("{} failed", script.display()));
        }
        eprintln!("bogie: wrote {}", plot.display());
    }
    Ok(())
}
