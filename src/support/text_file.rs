//! Reading the text files the model is given (contact tables, profile point files):
//! UTF-8, and when a file is not, an error that says where, so that a damaged or
//! mis-encoded file can be found and mended rather than guessed at.

use std::path::Path;

/// Why a text file could not be read: the problem, and the 1-based line it is on when
/// there is one.
#[derive(Debug, Clone, PartialEq)]
pub struct Unreadable {
    pub line: Option<usize>,
    pub problem: String,
}

/// The largest file read whole: above the largest table the generator writes (2 000 001
/// rows of about 206 bytes, 0.41 GB) and any profile. A larger file is not one of
/// these, and reading it whole could take an importer's memory with it.
pub const LARGEST_FILE_BYTES: u64 = 1 << 30;

/// The whole file as UTF-8 text, or the message `WHAT PATH: line N: problem` naming it
/// as a file of the format `what` ("cases", "dampers").
pub fn read_named(path: &Path, what: &str) -> Result<String, String> {
    read(path).map_err(|e| match e.line {
        Some(line) => format!("{what} {}: line {line}: {}", path.display(), e.problem),
        None => format!("{what} {}: {}", path.display(), e.problem),
    })
}

/// The whole file as UTF-8 text.
pub fn read(path: &Path) -> Result<String, Unreadable> {
    let cannot = |why: String| Unreadable {
        line: None,
        problem: format!("cannot be read: {why}"),
    };
    // A device or a pipe (/dev/zero, /dev/stdin) would be read for ever or wait for
    // ever: only a regular file, or a link to one, is a file to read whole.
    let metadata = std::fs::metadata(path).map_err(|e| cannot(e.to_string()))?;
    let kind = metadata.file_type();
    if !kind.is_file() {
        let what = if kind.is_dir() {
            "a directory"
        } else {
            "a device, pipe or socket"
        };
        return Err(cannot(format!("it is {what}, not a regular file")));
    }
    if metadata.len() > LARGEST_FILE_BYTES {
        return Err(cannot(format!(
            "it has {} bytes, more than the {LARGEST_FILE_BYTES} (1 GiB) of the largest table \
             the generator writes",
            metadata.len()
        )));
    }
    let bytes = std::fs::read(path).map_err(|e| cannot(e.to_string()))?;
    String::from_utf8(bytes).map_err(|e| not_utf8(e.as_bytes(), e.utf8_error()))
}

fn not_utf8(bytes: &[u8], error: std::str::Utf8Error) -> Unreadable {
    let at = error.valid_up_to();
    let before = &bytes[..at];
    let line = 1 + before.iter().filter(|&&b| b == b'\n').count();
    let line_start = before
        .iter()
        .rposition(|&b| b == b'\n')
        .map_or(0, |i| i + 1);
    Unreadable {
        line: Some(line),
        problem: format!(
            "is not UTF-8 text: byte 0x{:02x} at column {} (byte {at} of the file) is not \
             valid UTF-8",
            bytes[at],
            at - line_start + 1
        ),
    }
}

/// `field` as a message shows it: whole when short, else its start and its length, so
/// that a runaway field (a line of 10⁵ digits) does not flood the log.
pub fn shown(field: &str) -> String {
    const LONGEST: usize = 40;
    match field.char_indices().nth(LONGEST) {
        None => field.to_string(),
        Some((end, _)) => format!("{}… ({} characters)", &field[..end], field.chars().count()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str, bytes: &[u8]) -> std::path::PathBuf {
        let path = std::env::temp_dir().join(format!("{}-{name}", std::process::id()));
        std::fs::write(&path, bytes).expect("the temporary directory is writable");
        path
    }

    #[test]
    fn a_file_larger_than_any_table_is_refused_unread() {
        // Sparse: 4 GiB of length, no data written, so the test costs no disk.
        let path = std::env::temp_dir().join(format!("{}-huge.dat", std::process::id()));
        let file = std::fs::File::create(&path).expect("the temporary directory is writable");
        file.set_len(4 << 30).expect("a sparse file");
        let error = read(&path).expect_err("larger than any table");
        assert_eq!(error.line, None);
        assert_eq!(
            error.problem,
            "cannot be read: it has 4294967296 bytes, more than the 1073741824 (1 GiB) of the \
             largest table the generator writes"
        );
        // One byte over the limit is refused as well: the bound is the length itself.
        file.set_len(LARGEST_FILE_BYTES + 1).expect("a sparse file");
        assert!(read(&path).is_err());
        drop(file);
        std::fs::remove_file(&path).expect("removed");
    }

    #[test]
    fn text_is_read_whole() {
        let path = scratch("good.txt", "# ü\n1 2\n".as_bytes());
        assert_eq!(read(&path), Ok("# ü\n1 2\n".to_string()));
        let _ = std::fs::remove_file(path);
    }

    #[test]
    fn a_byte_that_is_not_utf8_is_named_with_its_line_and_column() {
        let path = scratch("latin1.txt", b"# a\n1 2\n3 \xb54 5\n");
        let err = read(&path).unwrap_err();
        assert_eq!(err.line, Some(3), "{err:?}");
        assert!(
            err.problem
                .contains("byte 0xb5 at column 3 (byte 10 of the file)"),
            "{err:?}"
        );
        // A multi-byte sequence cut short at the end of the file.
        let path2 = scratch("cut.txt", "1 2\nü".as_bytes().split_last().unwrap().1);
        let err = read(&path2).unwrap_err();
        assert_eq!(err.line, Some(2), "{err:?}");
        assert!(err.problem.contains("byte 0xc3 at column 1"), "{err:?}");
        let _ = (std::fs::remove_file(path), std::fs::remove_file(path2));
    }

    #[test]
    fn a_missing_file_says_why() {
        let err = read(Path::new("/nonexistent/x.dat")).unwrap_err();
        assert_eq!(err.line, None);
        assert!(err.problem.starts_with("cannot be read: "), "{err:?}");
    }

    /// /dev/zero would be read until memory runs out, a pipe waited on for ever.
    #[test]
    #[cfg(unix)]
    fn only_a_regular_file_is_read() {
        let err = read(Path::new("/dev/zero")).unwrap_err();
        assert_eq!(
            err.problem,
            "cannot be read: it is a device, pipe or socket, not a regular file"
        );
        let err = read(&std::env::temp_dir()).unwrap_err();
        assert_eq!(
            err.problem,
            "cannot be read: it is a directory, not a regular file"
        );
    }

    #[test]
    fn long_fields_are_shortened_and_their_length_given() {
        assert_eq!(shown("1.5e-3"), "1.5e-3");
        let exact = "9".repeat(40);
        assert_eq!(shown(&exact), exact);
        let long = "9".repeat(400);
        assert_eq!(
            shown(&long),
            format!("{}… (400 characters)", "9".repeat(40))
        );
        // Cut at a character, never inside one.
        assert_eq!(
            shown(&"é".repeat(41)),
            format!("{}… (41 characters)", "é".repeat(40))
        );
    }
}
