//! Bad input of every kind gets a clear error; the command line works end to end.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::Arc;

use common::{reference_table, reference_table_path};
use cooperrider_bogie::integrator::IntegrationError;
use cooperrider_bogie::state::{position_index, Body, Coordinate};
use cooperrider_bogie::table::Side;
use cooperrider_bogie::{
    ContactTable, Disturbance, ModelError, Parameters, Setup, SimulationError, SpeedProfile,
};

fn scratch(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("errors_and_cli");
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

fn bogie(args: &[&str]) -> (bool, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_bogie"))
        .args(args)
        .output()
        .expect("bogie runs");
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// The reference table cut to |y| ≤ `half_width`: a valid table a hunting bogie leaves.
fn narrow_reference_table(half_width: f64) -> Option<Arc<ContactTable>> {
    let path = reference_table_path();
    let text = std::fs::read_to_string(&path).ok()?;
    let kept: String = text
        .lines()
        .filter(
            |line| match line.split_whitespace().next().map(str::parse::<f64>) {
                Some(Ok(y)) => y.abs() <= half_width + 1e-12,
                _ => true,
            },
        )
        .map(|l| format!("{l}\n"))
        .collect();
    Some(Arc::new(ContactTable::parse(&kept, "narrow").unwrap()))
}

#[test]
fn invalid_parameters_are_named() {
    let Some(table) = reference_table() else {
        return;
    };
    let setup = Setup {
        params: Parameters {
            i_wz: -678.0,
            ..Parameters::default()
        },
        ..Setup::default()
    };
    let err = setup.build(table.clone()).unwrap_err();
    assert!(
        matches!(err, SimulationError::Parameter(ref p) if p.name == "I_wz"),
        "{err}"
    );
    assert!(err.to_string().contains("I_wz = -678"), "{err}");
    for speed in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let setup = Setup {
            speed: SpeedProfile::constant(speed),
            ..Setup::default()
        };
        let err = setup.build(table.clone()).unwrap_err();
        assert!(err.to_string().contains("V = "), "{speed}: {err}");
    }
    let mut setup = Setup::default();
    setup.integrator.rtol = f64::NAN;
    assert!(setup.build(table).unwrap_err().to_string().contains("rtol"));
}

#[test]
fn starting_outside_the_table_is_an_error_naming_the_wheel() {
    let Some(table) = reference_table() else {
        return;
    };
    let setup = Setup {
        disturbances: vec![Disturbance {
            body: Body::Rear,
            coordinate: Coordinate::Lateral,
            value: -0.018,
        }],
        ..Setup::default()
    };
    let err = setup.build(table).unwrap_err();
    let SimulationError::Integration {
        error: IntegrationError::System { time, error },
        ..
    } = &err
    else {
        panic!("unexpected {err:?}");
    };
    assert_eq!(*time, 0.0);
    // Rear wheelset at −18 mm: the left wheel looks the table up at −18 mm.
    assert!(matches!(
        error,
        ModelError::LeftTable {
            wheelset: Body::Rear,
            side: Side::Left,
            ..
        }
    ));
    let text = err.to_string();
    assert!(
        text.contains("rear left wheel left the contact table"),
        "{text}"
    );
    assert!(text.contains("-0.018"), "{text}");
    assert!(text.contains("[-0.017, 0.017"), "{text}");
}

#[test]
fn leaving_the_table_during_a_run_reports_time_and_keeps_the_last_state() {
    // Hunting at 135 m/s reaches ±6 mm; a table of ±2 mm is left within seconds.
    let Some(table) = narrow_reference_table(0.002) else {
        eprintln!("SKIPPED: reference table absent");
        return;
    };
    let mut simulation = Setup::default().build(table).unwrap();
    let err = simulation.advance_to(25.0).unwrap_err();
    let SimulationError::Integration {
        error: IntegrationError::System { time, error },
        last_accepted_time,
    } = &err
    else {
        panic!("unexpected {err:?}");
    };
    assert!(matches!(error, ModelError::LeftTable { .. }), "{error}");
    assert!(*time > 0.0 && *time < 25.0);
    assert_eq!(*last_accepted_time, simulation.time());
    assert!(
        *time - *last_accepted_time < 1e-9,
        "{time} vs {last_accepted_time}"
    );
    // The kept state is valid and at the table's edge, not beyond it (beyond only by the
    // lookup's rounding allowance of 1e-6 grid steps = 1e-11 m).
    let x = simulation.state();
    let edge = [Body::Front, Body::Rear]
        .iter()
        .map(|b| x[position_index(*b, Coordinate::Lateral)].abs())
        .fold(0.0, f64::max);
    assert!(edge <= 0.002 + 1e-11 && edge > 0.002 - 1e-6, "|y| = {edge}");
    assert!(x.iter().all(|v| v.is_finite()));
}

#[test]
fn cli_simulate_writes_the_named_columns() {
    if reference_table().is_none() {
        return;
    }
    let out = scratch("short.csv");
    let table = reference_table_path();
    let (ok, _, stderr) = bogie(&[
        "simulate",
        "--table",
        table.to_str().unwrap(),
        "--speed",
        "40",
        "--t-end",
        "0.5",
        "--output-interval",
        "0.01",
        "--disturb",
        "front.y=2e-3",
        "--disturb",
        "frame.psi=1e-4",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(ok, "{stderr}");
    assert!(
        stderr.contains("reconstructed"),
        "the Rry notice is shown: {stderr}"
    );
    let text = std::fs::read_to_string(&out).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(header[0], "time");
    assert_eq!(header[1], "V");
    for name in [
        "front.y",
        "rear.phi_dot",
        "frame.psi",
        "front.beta_dot",
        "rear.right.Y_over_Q",
        "front.left.xi_sp",
        "rear.sum_Y",
    ] {
        assert!(header.contains(&name), "{name} missing");
    }
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 51, "0, 0.01, …, 0.5");
    assert!(rows.iter().all(|r| r.len() == header.len()));
    assert_eq!(rows[0][0], 0.0);
    assert_eq!(rows[50][0], 0.5);
    assert_eq!(
        rows[10][0], 0.1,
        "times by multiplication, not accumulation"
    );
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    assert_eq!(rows[0][col("front.y")], 2e-3);
    assert_eq!(rows[0][col("frame.psi")], 1e-4);
    assert_eq!(rows[0][col("V")], 40.0);
}

#[test]
fn cli_ramp_no_contact_and_fix() {
    if reference_table().is_none() {
        return;
    }
    let out = scratch("ramp.csv");
    let table = reference_table_path();
    let (ok, _, stderr) = bogie(&[
        "simulate",
        "--table",
        table.to_str().unwrap(),
        "--speed",
        "50",
        "--t-end",
        "1",
        "--output-interval",
        "0.5",
        "--ramp-acceleration",
        "-3",
        "--ramp-start",
        "0.5",
        "--no-contact",
        "--fix",
        "rear,frame",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(ok, "{stderr}");
    let text = std::fs::read_to_string(&out).unwrap();
    let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
    let rows: Vec<Vec<f64>> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    assert_eq!(rows[2][col("V")], 48.5);
    assert_eq!(rows[2][col("rear.y")], 0.0);
    assert_eq!(rows[2][col("front.left.N_z")], 0.0, "no contact");
    assert!(rows[2][col("front.y")] != 0.0);
}

fn assert_cli_error(args: &[&str], fragment: &str) {
    let (ok, _, stderr) = bogie(args);
    assert!(!ok, "{args:?} should fail");
    let lines: Vec<&str> = stderr.lines().filter(|l| !l.contains("notice:")).collect();
    assert!(
        lines.iter().any(|l| l.contains(fragment)),
        "{args:?}: '{stderr}' should contain '{fragment}'"
    );
}

#[test]
fn cli_errors_are_one_clear_line() {
    let out = scratch("never.csv");
    let out = out.to_str().unwrap();
    assert_cli_error(
        &["simulate", "--table", "/nonexistent.dat", "--out", out],
        "contact table /nonexistent.dat: cannot be read",
    );
    let bad = scratch("bad.dat");
    std::fs::write(&bad, "#\n\"y\"\n0 1 2\n").unwrap();
    assert_cli_error(
        &["simulate", "--table", bad.to_str().unwrap(), "--out", out],
        "line 3: has 3 columns, expected 13",
    );
    assert_cli_error(
        &[
            "simulate",
            "--table",
            "x",
            "--disturb",
            "car.y=1",
            "--out",
            out,
        ],
        "unknown body 'car'",
    );
    assert_cli_error(
        &["simulate", "--table", "x", "--fix", "wheel", "--out", out],
        "unknown body 'wheel'",
    );
    if reference_table().is_none() {
        return;
    }
    let table = reference_table_path();
    let table = table.to_str().unwrap();
    assert_cli_error(
        &["simulate", "--table", table, "--speed", "0", "--out", out],
        "V = 0",
    );
    assert_cli_error(
        &["simulate", "--table", table, "--speed", "NaN", "--out", out],
        "V = NaN",
    );
    assert_cli_error(
        &["simulate", "--table", table, "--rtol", "-1", "--out", out],
        "rtol = -1",
    );
    assert_cli_error(
        &[
            "simulate",
            "--table",
            table,
            "--output-interval",
            "0",
            "--out",
            out,
        ],
        "output interval 0 s",
    );
    assert_cli_error(
        &[
            "simulate",
            "--table",
            table,
            "--out",
            "/nonexistent/dir/x.csv",
        ],
        "cannot create /nonexistent/dir/x.csv",
    );
    assert_cli_error(
        &[
            "simulate",
            "--table",
            table,
            "--disturb",
            "front.y=0.02",
            "--out",
            out,
        ],
        "front left wheel left the contact table",
    );
}

#[test]
fn default_table_is_explained_when_missing() {
    // Until the project ships resources/rsgeo.dat the default must say what is missing.
    if Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("resources/rsgeo.dat")
        .is_file()
    {
        return;
    }
    let out = scratch("default.csv");
    assert_cli_error(
        &["simulate", "--out", out.to_str().unwrap()],
        "resources/rsgeo.dat",
    );
}
