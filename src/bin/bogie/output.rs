//! The files a command writes. A run's CSV: `time` and the named quantities, one row
//! per output time, refused before it is made when the rows asked for cannot fit on its
//! file system; and the check that a file written at the end of a long command (a
//! bifurcation sweep's CSV and plot) can be written, made before it starts; and the
//! plots, drawn by the project's scripts from those files.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use super::failure::{Failed, Failure};

/// The fewest bytes one row can take: every value is written in Rust's `{:e}` form,
/// whose shortest is three characters (`0e0`), and is followed by a comma or the
/// newline.
pub fn least_row_bytes(values: usize) -> u64 {
    4 * values as u64
}

/// A CSV file of `time` and the named quantities, one row per output time.
pub struct CsvWriter {
    out: BufWriter<File>,
    path: PathBuf,
    line: String,
}

impl CsvWriter {
    /// Creates `path` for `rows` rows of the quantities `names`, after checking that
    /// they can fit: a run of 10^12 rows would otherwise fill the disk over hours and
    /// fail only then.
    pub fn create(path: &Path, names: &[String], rows: u64) -> Result<Self, String> {
        check_room(path, rows, names.len() + 1)?;
        let file =
            File::create(path).map_err(|e| format!("cannot create {}: {e}", path.display()))?;
        let mut writer = Self {
            out: BufWriter::new(file),
            path: path.to_path_buf(),
            line: String::with_capacity(4096),
        };
        writeln!(writer.out, "time,{}", names.join(","))
            .map_err(|e| format!("writing {}: {e}", path.display()))?;
        Ok(writer)
    }

    pub fn row(&mut self, time: f64, values: &[f64]) -> Result<(), String> {
        use std::fmt::Write as _;
        self.line.clear();
        let _ = write!(self.line, "{time:e}");
        for v in values {
            let _ = write!(self.line, ",{v:e}");
        }
        self.line.push('\n');
        self.out
            .write_all(self.line.as_bytes())
            .map_err(|e| e.to_string())
    }

    pub fn finish(mut self) -> Result<(), String> {
        self.out
            .flush()
            .map_err(|e| format!("writing {}: {e}", self.path.display()))
    }
}

/// Checks that `path` can be written, leaving nothing behind that was not there before:
/// for a file a command writes after minutes of work.
pub fn check_writable(path: &Path) -> Result<(), String> {
    let existed = path.exists();
    std::fs::OpenOptions::new()
        .append(true)
        .create(true)
        .open(path)
        .map_err(|e| format!("cannot write {}: {e}", path.display()))?;
    if !existed {
        std::fs::remove_file(path).map_err(|e| format!("cannot write {}: {e}", path.display()))?;
    }
    Ok(())
}

/// Refuses `rows` rows of `values` values for `path` when even their smallest size is
/// more than its file system has free (with the space of the file it replaces). Not
/// checked where that cannot be told: a device or pipe (`/dev/stdout`), a folder that
/// does not exist (creating the file then names the fault), a system without statvfs.
fn check_room(path: &Path, rows: u64, values: usize) -> Result<(), String> {
    let replaced = match std::fs::metadata(path) {
        Ok(meta) if meta.is_file() => meta.len(),
        Ok(_) => return Ok(()),
        Err(_) => 0,
    };
    let folder = match path.parent() {
        Some(parent) if !parent.as_os_str().is_empty() => parent,
        _ => Path::new("."),
    };
    let Some(free) = available_bytes(folder) else {
        return Ok(());
    };
    let row = least_row_bytes(values);
    let least = rows.saturating_mul(row);
    if least <= free.saturating_add(replaced) {
        return Ok(());
    }
    Err(format!(
        "--out {}: the run writes {rows} rows of {values} values, at least {row} bytes each \
         ({}), but its file system has {} free; shorten --t-end or lengthen \
         --output-interval",
        path.display(),
        bytes(least),
        bytes(free)
    ))
}

/// `n` bytes in decimal units, to three figures.
fn bytes(n: u64) -> String {
    const UNITS: [&str; 6] = ["kB", "MB", "GB", "TB", "PB", "EB"];
    if n < 1000 {
        return format!("{n} bytes");
    }
    let mut value = n as f64;
    let mut unit = "bytes";
    for u in UNITS {
        if value < 1000.0 {
            break;
        }
        value /= 1000.0;
        unit = u;
    }
    format!("{value:.3} {unit}")
}

/// The bytes an unprivileged user may still write on the file system holding `folder`.
#[cfg(unix)]
fn available_bytes(folder: &Path) -> Option<u64> {
    use std::os::unix::ffi::OsStrExt;
    let path = std::ffi::CString::new(folder.as_os_str().as_bytes()).ok()?;
    // SAFETY: statvfs only writes the struct it is given; all-zero bytes are a valid
    // value of that plain C struct.
    let mut stats: libc::statvfs = unsafe { std::mem::zeroed() };
    // SAFETY: `path` is NUL-terminated and outlives the call; `stats` is a valid,
    // exclusive out-pointer.
    if unsafe { libc::statvfs(path.as_ptr(), &mut stats) } != 0 {
        return None;
    }
    #[allow(clippy::unnecessary_cast)] // the fields' widths differ between platforms
    Some((stats.f_bavail as u64).saturating_mul(stats.f_frsize as u64))
}

#[cfg(not(unix))]
fn available_bytes(_folder: &Path) -> Option<u64> {
    None
}

/// Draws `plot` with the project's script `scripts/NAME` (in its venv) from `args`, the
/// plot's path after the first of them: an error when the script cannot be run or fails.
pub fn draw_plot(name: &str, args: &[std::ffi::OsString], plot: &Path) -> Result<(), Failure> {
    let script = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scripts")
        .join(name);
    let status = std::process::Command::new(&script)
        .args(args)
        .status()
        .map_err(|e| format!("cannot run {}: {e}", script.display()))
        .failed()?;
    if !status.success() {
        return Err(Failure::Failed(format!("{} failed", script.display())));
    }
    eprintln!("bogie: wrote {}", plot.display());
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_least_row_is_what_the_writer_writes_for_zeros() {
        let mut line = String::new();
        use std::fmt::Write as _;
        let _ = write!(line, "{:e}", 0.0);
        for v in [0.0; 4] {
            let _ = write!(line, ",{v:e}");
        }
        line.push('\n');
        assert_eq!(line.len() as u64, least_row_bytes(5));
        // And any other value takes at least as much.
        for v in [1.0, -0.0, 1e-300, f64::NAN, 0.25] {
            assert!(format!("{v:e},").len() as u64 >= least_row_bytes(1), "{v}");
        }
    }

    #[test]
    fn a_file_is_checked_writable_without_a_trace() {
        let folder = std::env::temp_dir().join(format!("bogie-writable-{}", std::process::id()));
        std::fs::create_dir_all(&folder).unwrap();
        let new = folder.join("new.csv");
        assert!(check_writable(&new).is_ok());
        assert!(!new.exists(), "the check left the file behind");
        let old = folder.join("old.csv");
        std::fs::write(&old, "kept\n").unwrap();
        assert!(check_writable(&old).is_ok());
        assert_eq!(std::fs::read_to_string(&old).unwrap(), "kept\n");
        let error = check_writable(&folder.join("no/such/x.csv")).expect_err("no folder");
        assert!(
            error.starts_with("cannot write ") && error.contains("no/such/x.csv"),
            "{error}"
        );
        assert!(
            check_writable(&folder).is_err(),
            "a folder is no file to write"
        );
        std::fs::remove_dir_all(&folder).unwrap();
    }

    #[test]
    fn sizes_read_in_decimal_units() {
        assert_eq!(bytes(999), "999 bytes");
        assert_eq!(bytes(1000), "1.000 kB");
        assert_eq!(bytes(66_000_000_000), "66.000 GB");
        assert_eq!(bytes(u64::MAX), "18.447 EB");
    }

    #[test]
    fn the_room_is_checked_only_where_it_can_be_told() {
        let here = std::env::temp_dir();
        assert!(available_bytes(&here).is_some_and(|free| free > 0));
        assert_eq!(available_bytes(Path::new("/nonexistent/folder")), None);
        // A device takes any amount, and a missing folder is left to File::create.
        assert!(check_room(Path::new("/dev/null"), u64::MAX, 100).is_ok());
        assert!(check_room(Path::new("/nonexistent/folder/x.csv"), u64::MAX, 100).is_ok());
        let file = here.join("bogie-room-check.csv");
        let error = check_room(&file, u64::MAX / 4, 100).expect_err("more than any disk");
        assert!(error.contains("at least 400 bytes each"), "{error}");
        assert!(check_room(&file, 1000, 100).is_ok());
    }
}
