//! `bogie`: the command line of the Cooperrider bogie engine.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Arc;

use clap::{Args, Parser, Subcommand};

use cooperrider_bogie::bench;
use cooperrider_bogie::report::{quantity_names, Snapshot};
use cooperrider_bogie::state::Body;
use cooperrider_bogie::{ContactTable, Disturbance, Setup, SimulationError, SpeedProfile};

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
    #[command(allow_negative_numbers = true)]
    Simulate(SimulateArgs),
    /// Measure the right-hand side and whole runs (single thread).
    Bench(BenchArgs),
}

#[derive(Args)]
struct TableArg {
    /// RSGEO contact table [default: resources/rsgeo.dat of the project].
    #[arg(long, value_name = "FILE")]
    table: Option<PathBuf>,
}

#[derive(Args)]
struct SimulateArgs {
    #[command(flatten)]
    table: TableArg,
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
    /// Initial disturbance body.coordinate=value, body front|rear|frame, coordinate
    /// y|psi|phi; repeatable. Given at all, it replaces the default front.y=1e-3.
    #[arg(long, value_name = "BODY.COORD=VALUE", value_parser = Disturbance::parse)]
    disturb: Vec<Disturbance>,
    /// Speed ramp: V = V0 + A·max(0, t − T) [m/s²].
    #[arg(long, default_value_t = 0.0, value_name = "A")]
    ramp_acceleration: f64,
    /// Start time T of the speed ramp [s].
    #[arg(long, default_value_t = 0.0, value_name = "T")]
    ramp_start: f64,
    /// Switch the wheel/rail contact forces off.
    #[arg(long)]
    no_contact: bool,
    /// Hold bodies fixed at their initial state: any of front, rear, frame.
    #[arg(long, value_delimiter = ',', value_name = "BODIES", value_parser = parse_body)]
    fix: Vec<Body>,
    /// CSV output file.
    #[arg(long, value_name = "FILE.csv")]
    out: PathBuf,
}

#[derive(Args)]
struct BenchArgs {
    #[command(flatten)]
    table: TableArg,
    /// Repetitions of each measurement (the median is reported).
    #[arg(long, default_value_t = 7)]
    runs: usize,
}

fn parse_body(text: &str) -> Result<Body, String> {
    Body::from_name(text.trim())
        .ok_or_else(|| format!("unknown body '{text}' (front, rear, frame)"))
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Simulate(args) => simulate(args),
        Command::Bench(args) => run_bench(args),
    };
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
    Ok(Arc::new(table))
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
    let table = load_table(&args.table)?;
    let mut setup = Setup {
        speed: SpeedProfile::ramp(args.speed, args.ramp_acceleration, args.ramp_start),
        ..Setup::default()
    };
    if !args.disturb.is_empty() {
        setup.disturbances = args.disturb.clone();
    }
    setup.model.contact_forces = !args.no_contact;
    for body in &args.fix {
        setup.model.set_fixed(*body, true);
    }
    setup.integrator.rtol = args.rtol;
    setup.integrator.atol = args.atol;
    if let Some(h) = args.max_step {
        setup.integrator.max_step = h;
    }
    let mut simulation = setup.build(table).map_err(|e| e.to_string())?;
    let file = File::create(&args.out)
        .map_err(|e| format!("cannot create {}: {e}", args.out.display()))?;
    let mut out = BufWriter::new(file);
    let io_error = |e: std::io::Error| format!("writing {}: {e}", args.out.display());
    writeln!(out, "time,{}", quantity_names().join(",")).map_err(io_error)?;
    let bogie = simulation.bogie().clone();
    let mut line = String::with_capacity(2048);
    let result = simulation.run(args.t_end, args.output_interval, |t, x| {
        let snapshot = Snapshot::evaluate(&bogie, t, x).map_err(|e| e.to_string())?;
        line.clear();
        line.push_str(&format!("{t:e}"));
        for v in snapshot.values() {
            line.push(',');
            line.push_str(&format!("{v:e}"));
        }
        line.push('\n');
        out.write_all(line.as_bytes()).map_err(|e| e.to_string())
    });
    out.flush().map_err(io_error)?;
    let stats = simulation.statistics();
    eprintln!(
        "bogie: t = {} s, {} accepted and {} rejected steps, {} right-hand-side evaluations",
        simulation.time(),
        stats.accepted_steps,
        stats.rejected_steps,
        stats.rhs_evaluations
    );
    match result {
        Ok(()) => Ok(()),
        Err(e @ SimulationError::Integration { .. }) => Err(format!(
            "{e} (rows up to then are in {})",
            args.out.display()
        )),
        Err(e) => Err(e.to_string()),
    }
}

fn run_bench(args: BenchArgs) -> Result<(), String> {
    let table = load_table(&args.table)?;
    let report = bench::run(table, args.runs.max(1)).map_err(|e| e.to_string())?;
    print!("{report}");
    Ok(())
}
