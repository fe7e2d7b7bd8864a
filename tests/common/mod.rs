//! Helpers shared by the integration tests.
#![allow(dead_code)]

pub mod fmi;

use std::io::Read;
use std::os::fd::{FromRawFd, OwnedFd};
use std::path::PathBuf;
use std::process::{Command, Stdio};
use std::sync::{Arc, OnceLock};

use cooperrider_bogie::bogie::report::Snapshot;
use cooperrider_bogie::bogie::state::STATES;
use cooperrider_bogie::{ContactTable, Parameters, Setup};

/// A folder of this test crate's own under cargo's scratch directory, created.
pub fn scratch_dir(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(name);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Runs the command line `bogie args`: whether it succeeded, its standard output and
/// its standard error (a pipe, as in a log).
pub fn bogie<S: AsRef<std::ffi::OsStr>>(args: &[S]) -> (bool, String, String) {
    let mut command = Command::new(env!("CARGO_BIN_EXE_bogie"));
    command.args(args);
    output(command)
}

/// `run(command)` again while the kernel refuses to execute a binary because it is open
/// for writing (ETXTBSY): a test that has just copied a binary can meet a child that
/// another test thread forked while the copy was open, which holds it until that child
/// execs (a few milliseconds).
pub fn retrying_busy<T>(
    command: &mut Command,
    run: impl Fn(&mut Command) -> std::io::Result<T>,
) -> T {
    for _ in 0..200 {
        match run(command) {
            Err(e) if e.raw_os_error() == Some(libc::ETXTBSY) => {
                std::thread::sleep(std::time::Duration::from_millis(10))
            }
            result => return result.expect("bogie runs"),
        }
    }
    panic!("the binary stayed busy for 2 s: {command:?}")
}

/// Runs `command` to its end: whether it succeeded, its standard output and its
/// standard error.
pub fn output(mut command: Command) -> (bool, String, String) {
    let out = retrying_busy(&mut command, |c| c.output());
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// Runs `command` with its standard error on a new pseudo-terminal, its standard output
/// discarded: whether it succeeded and everything it wrote there.
pub fn on_a_terminal(mut command: Command) -> (bool, String) {
    let (mut master, mut slave) = (-1, -1);
    // SAFETY: openpty writes the two descriptors it opens; the name, termios and window
    // size pointers may be null.
    let opened = unsafe {
        libc::openpty(
            &mut master,
            &mut slave,
            std::ptr::null_mut(),
            std::ptr::null(),
            std::ptr::null(),
        )
    };
    assert_eq!(opened, 0, "openpty: {}", std::io::Error::last_os_error());
    // SAFETY: both descriptors were just opened by openpty and are owned here alone.
    let (master, slave) = unsafe { (OwnedFd::from_raw_fd(master), OwnedFd::from_raw_fd(slave)) };
    command.stdout(Stdio::null()).stderr(Stdio::from(slave));
    let mut child = retrying_busy(&mut command, |c| c.spawn());
    // The command keeps its copy of the terminal's end open: dropped, only the child's
    // is left, and the terminal closes when the child ends.
    drop(command);
    // The terminal's output is read while the command runs (a full buffer would stop
    // it), until the terminal closes with the command's end (EIO on Linux).
    let reader = std::thread::spawn(move || {
        let mut terminal = std::fs::File::from(master);
        let mut text = Vec::new();
        let mut buffer = [0u8; 4096];
        while let Ok(n) = terminal.read(&mut buffer) {
            if n == 0 {
                break;
            }
            text.extend_from_slice(&buffer[..n]);
        }
        text
    });
    let status = child.wait().expect("bogie ends");
    let text = reader.join().expect("the terminal reader ends");
    (
        status.success(),
        String::from_utf8_lossy(&text).into_owned(),
    )
}

/// The arguments of `bogie table generate` (the project's profiles) over ±`y_max` mm in
/// 0.1 mm steps, into `out`.
pub fn generate_args(y_max: &str, out: &std::path::Path) -> Vec<std::ffi::OsString> {
    [
        "table", "generate", "--y-max", y_max, "--y-step", "0.1", "--out",
    ]
    .iter()
    .map(std::ffi::OsString::from)
    .chain([out.as_os_str().to_owned()])
    .collect()
}

/// A plausible synthetic table text (values near the reference table's centre row,
/// varying linearly, ±10 mm): for tests that must never depend on third-party data.
pub fn synthetic_table_text() -> String {
    let mut text = String::from("#\n\"y\"\n");
    for i in 0..=200 {
        let y = -0.01 + 1e-4 * i as f64;
        text.push_str(&format!(
            "{y:e} 66661 {} 5.95e-3 6.65e-3 {} {} 4.12 3.56 1.37 -5.9e-5 7.01e-5 0\n",
            0.0142 + 6.0 * y,
            0.7563 - y,
            0.42488 + 0.05 * y
        ));
    }
    text
}

/// A third-party reference file, read from `../shared/data/reference/` (never copied
/// here). The tests that need one carry
/// `#[cfg_attr(not(reference_data), ignore = "…")]`: `build.rs` sets `reference_data`
/// only when the files are present, so that without them those tests are reported as
/// ignored, never as passed.
pub fn reference_file(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../shared/data/reference")
        .join(name)
}

/// The third-party reference table, read from `../shared/` (never copied here).
pub fn reference_table_path() -> PathBuf {
    reference_file("RSGEO_DTU_S1002_UIC60_1in40.dat")
}

fn load_once(cell: &'static OnceLock<Arc<ContactTable>>, path: PathBuf) -> Arc<ContactTable> {
    cell.get_or_init(|| {
        Arc::new(ContactTable::from_file(&path).unwrap_or_else(|e| {
            panic!(
                "{e} (a test that needs third-party data must be marked \
                 #[cfg_attr(not(reference_data), ignore = ...)])"
            )
        }))
    })
    .clone()
}

/// The reference table; only for tests marked to be ignored without it.
pub fn reference_table() -> Arc<ContactTable> {
    static TABLE: OnceLock<Arc<ContactTable>> = OnceLock::new();
    load_once(&TABLE, reference_table_path())
}

/// The project's own table, `resources/rsgeo.dat`: what the FMU ships and `bogie` uses
/// by default, generated from the published S1002 and UIC60 definitions.
pub fn project_table_path() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("resources/rsgeo.dat")
}

pub fn project_table() -> Arc<ContactTable> {
    static TABLE: OnceLock<Arc<ContactTable>> = OnceLock::new();
    load_once(&TABLE, project_table_path())
}

/// A sampled run: times and states at a fixed interval.
pub struct Run {
    pub times: Vec<f64>,
    pub states: Vec<[f64; STATES]>,
    pub snapshots: Vec<Snapshot>,
}

impl Run {
    /// Samples of state component `i` for t in [from, to].
    pub fn window(&self, i: usize, from: f64, to: f64) -> Vec<f64> {
        self.times
            .iter()
            .zip(&self.states)
            .filter(|(t, _)| **t >= from && **t <= to)
            .map(|(_, x)| x[i])
            .collect()
    }

    /// (max − min)/2 and (max + min)/2 of component `i` over [from, to].
    pub fn amplitude_and_offset(&self, i: usize, from: f64, to: f64) -> (f64, f64) {
        let w = self.window(i, from, to);
        let max = w.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let min = w.iter().copied().fold(f64::INFINITY, f64::min);
        ((max - min) / 2.0, (max + min) / 2.0)
    }

    pub fn max_abs(&self, i: usize, from: f64, to: f64) -> f64 {
        self.window(i, from, to)
            .iter()
            .fold(0.0f64, |m, v| m.max(v.abs()))
    }
}

/// Runs `setup` on `table` to `t_end`, sampling every `interval` s; with `snapshots`
/// the contact report is evaluated at every sample too.
pub fn run(
    setup: &Setup,
    table: &Arc<ContactTable>,
    t_end: f64,
    interval: f64,
    snapshots: bool,
) -> Run {
    let mut simulation = setup.build(table.clone()).expect("set-up");
    let bogie = simulation.bogie().clone();
    let mut out = Run {
        times: Vec::new(),
        states: Vec::new(),
        snapshots: Vec::new(),
    };
    simulation
        .run(t_end, interval, |t, x| {
            out.times.push(t);
            out.states.push(*x);
            if snapshots {
                out.snapshots
                    .push(Snapshot::evaluate(&bogie, t, x).map_err(|e| e.to_string())?);
            }
            Ok(())
        })
        .expect("simulation");
    out
}

/// The wagon's v_C at the bogie `watched` on the reference table with the command line's
/// settings (`bogie vehicle stability`, the lowest start from the wagon's v_H),
/// integrated as one system or co-simulated with `coupling`.
pub fn reference_wagon_v_c(
    setup: &cooperrider_bogie::simulation::WagonSetup,
    watched: cooperrider_bogie::vehicle::BogiePosition,
    coupling: Option<cooperrider_bogie::simulation::cosimulation::Coupling>,
) -> cooperrider_bogie::stability::critical_speeds::CriticalSpeed<
    { cooperrider_bogie::vehicle::WAGON_STATES },
> {
    let s = cooperrider_bogie::stability::analysis::StabilitySettings::default();
    let table = reference_table();
    let wagon = setup.wagon(table.clone()).expect("the wagon");
    let v_h = cooperrider_bogie::stability::wagon_modes::linear_report(&wagon, 40.0, &s)
        .expect("the wagon's v_H")
        .wagon_hopf
        .speed;
    cooperrider_bogie::stability::wagon::wagon_critical_speed(
        setup,
        &table,
        watched,
        coupling,
        Some(v_h),
        &s,
        None,
    )
    .expect("the wagon's v_C")
    .critical
}

/// A wheel's static load by the spec: N_z ≈ 1/8 of the total wagon weight
/// (car body, two frames, four wheelsets).
pub fn eighth_of_the_wagon_weight(p: &Parameters) -> f64 {
    (p.m_c + 2.0 * p.m_f + 4.0 * p.m_w) * p.g / 8.0
}

/// The wheels' worst over a run's reports, against derailment: the smallest normal
/// force N_z, the largest |Y/Q| and the largest |contact angle| of any wheel.
#[derive(Debug, Clone, Copy)]
pub struct WheelExtremes {
    pub least_normal_force: f64,
    pub largest_y_over_q: f64,
    pub largest_contact_angle: f64,
}

impl Default for WheelExtremes {
    fn default() -> Self {
        Self {
            least_normal_force: f64::INFINITY,
            largest_y_over_q: 0.0,
            largest_contact_angle: 0.0,
        }
    }
}

impl WheelExtremes {
    pub fn include(&mut self, snapshot: &Snapshot) {
        for wheel in snapshot.wheels.iter().flatten() {
            self.least_normal_force = self.least_normal_force.min(wheel.normal[2]);
            self.largest_y_over_q = self.largest_y_over_q.max(wheel.derailment_quotient.abs());
            self.largest_contact_angle = self.largest_contact_angle.max(wheel.delta.abs());
        }
    }

    /// Far from derailment: every wheel keeps more than a quarter of its static load
    /// `static_load`, |Y/Q| stays below 0.3 and the contact below 10°, on the tread and
    /// the flange root and never on the flank (70°, where Nadal's limit is 1.84 at the
    /// model's μ = 0.15).
    pub fn assert_far_from_derailment(&self, static_load: f64, what: &str) {
        assert!(
            self.least_normal_force > 0.25 * static_load,
            "{what}: a wheel's N_z fell to {} N of a static {static_load} N",
            self.least_normal_force
        );
        assert!(
            self.largest_y_over_q < 0.3,
            "{what}: |Y/Q| reached {}",
            self.largest_y_over_q
        );
        assert!(
            self.largest_contact_angle < 10f64.to_radians(),
            "{what}: the contact angle reached {}°",
            self.largest_contact_angle.to_degrees()
        );
    }
}

/// A [`Progress`](cooperrider_bogie::support::progress::Progress) that records what a job told
/// it: the length it announced (once, before any unit) and the units done.
#[derive(Default)]
pub struct Tally {
    pub length: std::sync::Mutex<Option<u64>>,
    pub done: std::sync::atomic::AtomicU64,
    /// A unit was reported before the length, or the length twice.
    pub out_of_order: std::sync::atomic::AtomicBool,
}

impl cooperrider_bogie::support::progress::Progress for Tally {
    fn begin(&self, units: u64) {
        use std::sync::atomic::Ordering;
        let mut length = self.length.lock().unwrap();
        if length.is_some() || self.done.load(Ordering::SeqCst) > 0 {
            self.out_of_order.store(true, Ordering::SeqCst);
        }
        *length = Some(units);
    }

    fn advance(&self, units: u64) {
        use std::sync::atomic::Ordering;
        if self.length.lock().unwrap().is_none() {
            self.out_of_order.store(true, Ordering::SeqCst);
        }
        self.done.fetch_add(units, Ordering::SeqCst);
    }
}

impl Tally {
    /// Asserts that the job announced `units` and reported exactly that many, in order.
    pub fn assert_complete(&self, units: u64) {
        use std::sync::atomic::Ordering;
        assert_eq!(
            *self.length.lock().unwrap(),
            Some(units),
            "announced length"
        );
        assert_eq!(
            self.done.load(Ordering::SeqCst),
            units,
            "units reported done"
        );
        assert!(
            !self.out_of_order.load(Ordering::SeqCst),
            "a unit came before the length, or the length twice"
        );
    }
}
