//! `bogie assess` and its engine (`simulation::assessment`): a case's figures are its
//! run's, a left curve's are a right curve's mirrored, the threads change nothing, a
//! derailment and a limit exceeded are results, and a case file's every fault is
//! refused, naming its field.

mod common;

use std::path::{Path, PathBuf};

use cooperrider_bogie::running_safety::{FigureKind, SafetyFigure};
use cooperrider_bogie::simulation::assessment::{assess, run_case, Case, Cases, Ending, Vehicle};
use cooperrider_bogie::simulation::track_setup::TrackOptions;
use cooperrider_bogie::simulation::InitialState;
use cooperrider_bogie::support::progress::Silent;
use cooperrider_bogie::Setup;

fn scratch(name: &str) -> PathBuf {
    common::scratch_dir("assessment").join(name)
}

fn write(name: &str, text: &str) -> PathBuf {
    let path = scratch(name);
    std::fs::write(&path, text).unwrap();
    path
}

/// A case on a curve of `radius` with 110 mm of cant, reached by a straight and a
/// transition, started undisturbed in the curving state.
fn curve_case(name: &str, radius: f64, length: f64) -> Case {
    Case {
        name: name.to_string(),
        vehicle: Vehicle::Bogie,
        speed: 25.0,
        length,
        track: TrackOptions {
            curve_radius: Some(radius),
            cant: 0.0733,
            straight: 20.0,
            transition: 40.0,
            ..TrackOptions::default()
        },
        initial_state: InitialState::Curving,
        disturbances: Vec::new(),
    }
}

/// The first row of the CSV table at `path`, read by column name (the case's name holds
/// no comma).
fn first_row(path: &Path) -> impl Fn(&str) -> f64 {
    let csv = std::fs::read_to_string(path).unwrap();
    let mut lines = csv.lines();
    let header: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
    let row: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
    move |name: &str| {
        let k = header.iter().position(|h| h == name).unwrap();
        row[k].parse().unwrap()
    }
}

/// The number after `label ` in the notice `line`, up to the next space.
fn figure_in(line: &str, label: &str) -> f64 {
    let rest = line
        .split(&format!("{label} "))
        .nth(1)
        .unwrap_or_else(|| panic!("no {label} in {line}"));
    rest.split(' ').next().unwrap().parse().unwrap()
}

/// A case's row in `bogie assess`'s CSV holds the figures `bogie simulate` reports for
/// the same run (the curving start, front.y = 1 mm, 40 m/s over 200 m = 5 s), to the
/// notice's rounding.
#[test]
fn a_cases_figures_are_those_of_its_run_in_bogie_simulate() {
    let cases = write(
        "one.json",
        r#"{"cases": [{"name": "straight at 40 m/s", "speed": 40, "length": 200}]}"#,
    );
    let table = scratch("one.csv");
    let (ok, stdout, stderr) = common::bogie(&[
        "assess".as_ref(),
        "--cases".as_ref(),
        cases.as_os_str(),
        "--out".as_ref(),
        table.as_os_str(),
    ]);
    assert!(ok, "{stderr}");
    assert!(
        stdout.contains("| straight at 40 m/s | 40.0 | 200 |"),
        "{stdout}"
    );
    let column = first_row(&table);
    let run = scratch("one-run.csv");
    let (ok, _, stderr) = common::bogie(&[
        "simulate".as_ref(),
        "--speed".as_ref(),
        "40".as_ref(),
        "--t-end".as_ref(),
        "5".as_ref(),
        "--initial-state".as_ref(),
        "curving".as_ref(),
        "--out".as_ref(),
        run.as_os_str(),
    ]);
    assert!(ok, "{stderr}");
    let notice = stderr
        .lines()
        .find(|l| l.starts_with("bogie: notice: running safety"))
        .unwrap();
    let pairs = [
        ("Y/Q (2 m mean)", "Y_over_Q_2m", 5e-4),
        ("Σ Y (2 m mean)", "sum_Y_2m_kN", 5e-3),
        ("rms of Σ Y (100 m)", "sum_Y_rms_100m_kN", 5e-3),
        ("largest Y", "Y_max_kN", 5e-3),
        ("largest Q", "Q_max_kN", 5e-3),
        ("largest angle of attack", "angle_of_attack_mrad", 5e-4),
    ];
    for (label, name, rounding) in pairs {
        let (shown, table) = (figure_in(notice, label), column(name));
        assert!(
            (shown - table).abs() <= rounding,
            "{label}: {shown} against {table}"
        );
    }
    assert!(column("sum_Y_rms_100m_kN") > 0.0);
}

/// The same figures, each case's own, whichever thread runs it and in whatever order.
#[test]
fn the_threads_change_no_figure() {
    let table = common::project_table();
    let cases = Cases {
        alpha: 1.0,
        cases: vec![
            curve_case("left", 600.0, 120.0),
            curve_case("right", -600.0, 120.0),
            curve_case("wide", 3000.0, 100.0),
        ],
    };
    let setup = Setup::default();
    let alone = assess(&table, &setup, &cases, 1, &Silent).unwrap();
    let together = assess(&table, &setup, &cases, 3, &Silent).unwrap();
    assert_eq!(alone, together);
    assert_eq!(
        alone.iter().map(|r| r.name.as_str()).collect::<Vec<_>>(),
        ["left", "right", "wide"]
    );
}

/// A left curve's figures are the right curve's, each on the mirrored wheel: the
/// equations are symmetric, and the start is undisturbed.
#[test]
fn a_left_curve_judges_as_the_mirrored_right_curve() {
    let table = common::project_table();
    let setup = Setup::default();
    let left = run_case(&table, &setup, &curve_case("l", 600.0, 150.0), 1.0, &Silent).unwrap();
    let right = run_case(
        &table,
        &setup,
        &curve_case("r", -600.0, 150.0),
        1.0,
        &Silent,
    )
    .unwrap();
    assert_eq!(left.ending, Ending::Completed);
    let mirrored = |name: &str| {
        name.replace("left", "LEFT")
            .replace("right", "left")
            .replace("LEFT", "right")
    };
    for (l, r) in left.figures.iter().zip(&right.figures) {
        let (Some((a, whose_l)), Some((b, whose_r))) = (&l.largest, &r.largest) else {
            panic!("{l:?} {r:?}");
        };
        assert!(
            (a.value - b.value).abs() <= 1e-9 * a.value.abs().max(1e-12),
            "{:?}: {} against {}",
            l.kind,
            a.value,
            b.value
        );
        assert_eq!(*whose_r, mirrored(whose_l), "{:?}", l.kind);
    }
    // The curve's quasi-static Σ Y is there: 110 mm of cant at 25 m/s in 600 m leaves
    // 1.04 − 0.72 = 0.32 m/s² of unbalanced acceleration.
    let force: &SafetyFigure = &left.figures[1];
    assert_eq!(force.kind, FigureKind::ForceMean);
    assert!(force.shown().unwrap() > 1.0, "{force:?}");
}

/// A wheel leaving the table in a sharp curve, and a limit exceeded, are the case's
/// results: the table says so and the command succeeds. A run that could not finish
/// for want of steps makes the figures incomplete: the table is printed and the command
/// fails (1), naming the case.
#[test]
fn a_derailment_is_a_result_and_a_spent_budget_a_failure() {
    let cases = write(
        "sharp.json",
        r#"{"cases": [
            {"name": "sharp", "speed": 30, "length": 200, "curve_radius": 150,
             "straight": 20, "transition": 30},
            {"name": "gentle", "speed": 20, "length": 40}]}"#,
    );
    let (ok, stdout, stderr) =
        common::bogie(&["assess".as_ref(), "--cases".as_ref(), cases.as_os_str()]);
    assert!(ok, "{stderr}");
    let sharp = stdout.lines().find(|l| l.starts_with("| sharp |")).unwrap();
    assert!(sharp.contains("a wheel left the table at s = "), "{sharp}");
    assert!(sharp.contains("✗"), "{sharp}");
    let gentle = stdout
        .lines()
        .find(|l| l.starts_with("| gentle |"))
        .unwrap();
    assert!(
        gentle.contains("too short for rms of Σ Y (100 m)"),
        "{gentle}"
    );
    let output = std::process::Command::new(env!("CARGO_BIN_EXE_bogie"))
        .args(["assess", "--max-steps", "3", "--cases"])
        .arg(&cases)
        .output()
        .unwrap();
    assert_eq!(output.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        stderr.contains("2 of 2 cases did not run to their end")
            && stderr.contains("case \"sharp\": 3 internal steps"),
        "{stderr}"
    );
    assert!(String::from_utf8_lossy(&output.stdout).contains("| gentle |"));
}

/// Every fault of a case file is refused (2) before any case runs, with the file, the
/// field and the value.
#[test]
fn a_case_files_faults_are_refused_naming_the_field() {
    let refused = |name: &str, text: &str| -> String {
        let path = write(name, text);
        let output = std::process::Command::new(env!("CARGO_BIN_EXE_bogie"))
            .arg("assess")
            .arg("--cases")
            .arg(&path)
            .output()
            .unwrap();
        assert_eq!(output.status.code(), Some(2), "{text}");
        let stderr = String::from_utf8_lossy(&output.stderr).to_string();
        assert!(
            stderr.contains(&path.display().to_string()) || stderr.contains("case \""),
            "{stderr}"
        );
        stderr
    };
    let case = |fields: &str| format!(r#"{{"cases": [{{"name": "a", {fields}}}]}}"#);
    let fault = refused(
        "unknown.json",
        &case(r#""speed": 40, "length": 100, "raduis": 600"#),
    );
    assert!(
        fault.contains("cases[0].raduis: is not a field here"),
        "{fault}"
    );
    let fault = refused("speed.json", &case(r#""speed": -40, "length": 100"#));
    assert!(
        fault.contains("cases[0].speed: -40 is not a positive number"),
        "{fault}"
    );
    let fault = refused(
        "vehicle.json",
        &case(r#""speed": 40, "length": 100, "vehicle": "train""#),
    );
    assert!(
        fault.contains("cases[0].vehicle: 'train' is not a vehicle (bogie, wagon)"),
        "{fault}"
    );
    let fault = refused("length.json", &case(r#""speed": 40"#));
    assert!(fault.contains("cases[0].length: is missing"), "{fault}");
    let fault = refused(
        "radius.json",
        &case(r#""speed": 40, "length": 100, "curve_radius": 0.5"#),
    );
    assert!(fault.contains("case \"a\": curve_radius = 0.5"), "{fault}");
    let fault = refused(
        "state.json",
        &case(r#""speed": 40, "length": 100, "initial_state": "x""#),
    );
    assert!(
        fault.contains("cases[0].initial_state: 'x' is not an initial-state rule"),
        "{fault}"
    );
    let fault = refused(
        "disturb.json",
        &case(r#""speed": 40, "length": 100, "disturb": ["front.q=1"]"#),
    );
    assert!(fault.contains("cases[0].disturb[0]:"), "{fault}");
    let fault = refused(
        "twice.json",
        r#"{"cases": [{"name": "a", "speed": 40, "length": 100},
                      {"name": "a", "speed": 50, "length": 100}]}"#,
    );
    assert!(
        fault.contains("cases[1].name: \"a\" is the name of cases[0] too"),
        "{fault}"
    );
    let fault = refused("alpha.json", r#"{"alpha": 1.5, "cases": []}"#);
    assert!(
        fault.contains("alpha: 1.5 is not Prud'homme's α"),
        "{fault}"
    );
    let fault = refused("empty.json", r#"{"cases": []}"#);
    assert!(fault.contains("cases: is empty"), "{fault}");
    let fault = refused(
        "missing.json",
        &case(r#""speed": 40, "length": 100, "irregularities": "nowhere.csv""#),
    );
    assert!(
        fault.contains("irregularities") && fault.contains("nowhere.csv"),
        "{fault}"
    );
}

/// The project's example cases are read from the source tree when no --cases is given,
/// and each of its files is found beside it.
#[test]
fn the_example_cases_are_a_valid_file() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/examples/assessment.json");
    let cases = Cases::from_file(&path).unwrap();
    assert!(cases.cases.len() >= 8);
    assert!(cases.cases.iter().any(|c| c.track.curve_radius.is_some()));
    assert!(cases.cases.iter().any(|c| c.track.irregularities.is_some()));
    cooperrider_bogie::simulation::assessment::check(&Setup::default(), &cases).unwrap();
}

/// A wagon's case judges the wagon: its figures and its car body's accelerations are
/// those `bogie vehicle simulate` reports for the same run (the curving start, the
/// leading bogie's front wheelset 1 mm out, 40 m/s over 200 m), to the notice's rounding;
/// a bogie's case has no car-body figures.
#[test]
fn a_wagon_case_is_the_wagons_run_in_bogie_vehicle_simulate() {
    let cases = write(
        "wagon.json",
        r#"{"cases": [{"name": "wagon at 40 m/s", "vehicle": "wagon", "speed": 40, "length": 200},
                      {"name": "bogie at 40 m/s", "speed": 40, "length": 200}]}"#,
    );
    let table = scratch("wagon.csv");
    let (ok, stdout, stderr) = common::bogie(&[
        "assess".as_ref(),
        "--cases".as_ref(),
        cases.as_os_str(),
        "--out".as_ref(),
        table.as_os_str(),
    ]);
    assert!(ok, "{stderr}");
    let bogie_row = stdout
        .lines()
        .find(|l| l.starts_with("| bogie at 40 m/s |"))
        .unwrap();
    assert!(bogie_row.contains("| — | — |"), "{bogie_row}");
    let column = first_row(&table);
    let run = scratch("wagon-run.csv");
    let (ok, _, stderr) = common::bogie(&[
        "vehicle".as_ref(),
        "simulate".as_ref(),
        "--speed".as_ref(),
        "40".as_ref(),
        "--t-end".as_ref(),
        "5".as_ref(),
        "--initial-state".as_ref(),
        "curving".as_ref(),
        "--out".as_ref(),
        run.as_os_str(),
    ]);
    assert!(ok, "{stderr}");
    let notice = |start: &str| {
        stderr
            .lines()
            .find(|l| l.starts_with(start))
            .unwrap_or_else(|| panic!("no {start} in {stderr}"))
            .to_string()
    };
    let safety = notice("bogie: notice: running safety");
    let car_body = notice("bogie: notice: car body accelerations");
    let pairs = [
        (
            figure_in(&safety, "Σ Y (2 m mean)"),
            column("sum_Y_2m_kN"),
            5e-3,
        ),
        (
            figure_in(&safety, "rms of Σ Y (100 m)"),
            column("sum_Y_rms_100m_kN"),
            5e-3,
        ),
        (
            figure_in(&car_body, "lateral rms"),
            column("car_body_lateral_rms"),
            5e-4,
        ),
        (
            figure_in(&car_body, "vertical rms"),
            column("car_body_vertical_rms"),
            5e-4,
        ),
    ];
    for (shown, table, rounding) in pairs {
        assert!((shown - table).abs() <= rounding, "{shown} against {table}");
    }
    assert!(column("car_body_lateral_rms") > 0.0);
}
