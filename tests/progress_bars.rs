//! The command line's progress bars: drawn when standard error is a terminal (here a
//! pseudo-terminal), absent when it is a pipe or a log file.

mod common;

use std::path::PathBuf;
use std::process::Command;

fn scratch(name: &str) -> PathBuf {
    common::scratch_dir("progress_bars").join(name)
}

/// Runs `bogie args` with its standard error on a new pseudo-terminal: whether it
/// succeeded and everything it wrote there.
fn bogie_on_a_terminal<S: AsRef<std::ffi::OsStr>>(args: &[S]) -> (bool, String) {
    let mut command = Command::new(env!("CARGO_BIN_EXE_bogie"));
    command.args(args);
    common::on_a_terminal(command)
}

fn bogie_piped<S: AsRef<std::ffi::OsStr>>(args: &[S]) -> (bool, String) {
    let (ok, _, stderr) = common::bogie(args);
    (ok, stderr)
}

#[test]
fn table_generation_shows_its_rows_on_a_terminal_and_nothing_in_a_log() {
    let (on_terminal, in_log) = (scratch("terminal.dat"), scratch("log.dat"));
    let (ok, terminal) = bogie_on_a_terminal(&common::generate_args("8", &on_terminal));
    assert!(ok, "{terminal}");
    // The bar counts the 161 rows of ±8 mm in 0.1 mm steps, and is drawn over itself.
    assert!(terminal.contains("generating the table ["), "{terminal:?}");
    assert!(terminal.contains("/161 rows"), "{terminal:?}");
    assert!(
        terminal.contains('\r') || terminal.contains('\x1b'),
        "{terminal:?}"
    );
    // The summary line follows the cleared bar.
    assert!(terminal.contains("bogie: wrote"), "{terminal:?}");

    let (ok, log) = bogie_piped(&common::generate_args("8", &in_log));
    assert!(ok, "{log}");
    assert!(!log.contains("generating the table"), "{log}");
    assert!(!log.contains('\r') && !log.contains('\x1b'), "{log:?}");
    assert!(log.contains("bogie: wrote"), "{log}");
    // The bar changes nothing in what is written.
    assert_eq!(
        std::fs::read(&on_terminal).unwrap(),
        std::fs::read(&in_log).unwrap()
    );
}

#[test]
fn a_simulation_shows_the_simulated_time_on_a_terminal_and_nothing_in_a_log() {
    let out = scratch("run.csv");
    let args = ["simulate", "--t-end", "2", "--out", out.to_str().unwrap()];
    let (ok, terminal) = bogie_on_a_terminal(&args);
    assert!(ok, "{terminal}");
    assert!(terminal.contains("% of 2 s"), "{terminal:?}");
    assert!(terminal.contains("bogie: t = 2 s"), "{terminal:?}");

    let (ok, log) = bogie_piped(&args);
    assert!(ok, "{log}");
    assert!(
        !log.contains("% of 2 s") && !log.contains('\x1b') && !log.contains('\r'),
        "{log:?}"
    );
    assert!(log.contains("bogie: t = 2 s"), "{log}");
}
