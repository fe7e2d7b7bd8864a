//! The command line where the operating system refuses every thread, as under a low
//! process limit (`ulimit -u`): the work is done on the calling thread, to the same
//! figures, and the command says so, where std's thread spawning would have panicked.

mod common;

use std::os::unix::fs::PermissionsExt;
use std::os::unix::process::CommandExt;
use std::process::Command;

use common::{output, project_table_path};

/// A user id no process has. Root's process limit is not enforced, so as root the
/// child first becomes this user, whose only process it then is.
const UNUSED_USER: libc::uid_t = 3_999_999_999;

/// `bogie args` as a process whose user may run this one process and no more threads.
/// The binary and the project's table are readable by any user.
fn without_threads<S: AsRef<std::ffi::OsStr>>(args: &[S]) -> Command {
    let mut command = Command::new(env!("CARGO_BIN_EXE_bogie"));
    command.args(args);
    // SAFETY: between fork and exec the closure makes only system calls, which are
    // async-signal-safe, and allocates nothing.
    unsafe {
        command.pre_exec(|| {
            let one = libc::rlimit {
                rlim_cur: 1,
                rlim_max: 1,
            };
            let failed = libc::setrlimit(libc::RLIMIT_NPROC, &one) != 0
                || (libc::geteuid() == 0
                    && (libc::setgroups(0, std::ptr::null()) != 0
                        || libc::setgid(UNUSED_USER) != 0
                        || libc::setuid(UNUSED_USER) != 0));
            if failed {
                return Err(std::io::Error::last_os_error());
            }
            Ok(())
        });
    }
    command
}

/// A scratch folder that the unused user may write in.
fn open_scratch() -> std::path::PathBuf {
    let dir = common::scratch_dir("thread_refusal");
    std::fs::set_permissions(&dir, std::fs::Permissions::from_mode(0o777)).unwrap();
    dir
}

fn assert_refusal_told(stderr: &str) {
    assert!(
        stderr.contains("bogie: notice: the operating system refused")
            && stderr.contains("ran on the calling thread, to the same figures"),
        "{stderr}"
    );
    assert!(!stderr.contains("panicked"), "{stderr}");
}

#[test]
fn the_linear_scan_without_threads_finds_the_same_v_h_and_says_so() {
    let table = project_table_path();
    let args = [
        "stability",
        "--linear-only",
        "--json",
        "--table",
        table.to_str().unwrap(),
    ];
    let (ok, stdout, stderr) = common::bogie(&args);
    assert!(ok, "{stderr}");
    assert!(!stderr.contains("refused"), "{stderr}");
    let with_threads: serde_json::Value = serde_json::from_str(&stdout).unwrap();

    let (ok, stdout, stderr) = output(without_threads(&args));
    assert!(ok, "{stderr}");
    assert_refusal_told(&stderr);
    let without: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert!(with_threads["v_H"].as_f64().is_some(), "{with_threads}");
    assert_eq!(without["v_H"], with_threads["v_H"]);
    assert_eq!(
        without["hunting_frequency_hz"],
        with_threads["hunting_frequency_hz"]
    );
    // The whole scan, speed by speed, not only the v_H it brackets.
    assert!(with_threads["least_damped_mode"]
        .as_array()
        .is_some_and(|m| m.len() > 10));
    assert_eq!(
        without["least_damped_mode"],
        with_threads["least_damped_mode"]
    );
}

#[test]
fn a_table_generated_without_threads_is_the_same_file() {
    let dir = open_scratch();
    let (threaded, single) = (dir.join("threaded.dat"), dir.join("single.dat"));
    let (ok, _, stderr) = common::bogie(&common::generate_args("2", &threaded));
    assert!(ok, "{stderr}");
    let (ok, _, stderr) = output(without_threads(&common::generate_args("2", &single)));
    assert!(ok, "{stderr}");
    assert_refusal_told(&stderr);
    let (a, b) = (
        std::fs::read(&threaded).unwrap(),
        std::fs::read(&single).unwrap(),
    );
    assert!(a.len() > 1000, "{} bytes", a.len());
    assert!(a == b, "the two tables differ");
}

#[test]
fn a_progress_bar_without_its_clock_still_counts_on_a_terminal() {
    let out = open_scratch().join("terminal.dat");
    let (ok, terminal) = common::on_a_terminal(without_threads(&common::generate_args("8", &out)));
    assert!(ok, "{terminal}");
    assert!(terminal.contains("/161 rows"), "{terminal:?}");
    assert!(terminal.contains("bogie: wrote"), "{terminal:?}");
    assert_refusal_told(&terminal);
}
