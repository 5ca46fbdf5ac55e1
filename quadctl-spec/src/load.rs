//! Reading spec and scenario files from disk.

use std::path::Path;

use crate::error::{line_column, SpecError, SpecWarning};
use crate::limits::MAX_FILE_BYTES;
use crate::model::{Scenario, Spec};
use crate::{parse_scenario_in, parse_spec, SpecErrors};

/// Read and parse a controller spec file. An unreadable, special (FIFO, device), too large
/// ([`MAX_FILE_BYTES`]) or non-UTF-8 file is a [`SpecError`] (empty key) like any other
/// problem; a special file is not opened and nothing past the cap is read.
pub fn load_spec(path: &Path) -> Result<Spec, SpecErrors> {
    let (source, file) = read(path)?;
    parse_spec(&source, &file)
}

/// [`load_spec`], with the warnings of a spec that parsed (see
/// [`parse_spec_with_warnings`](crate::parse_spec_with_warnings)).
pub fn load_spec_with_warnings(path: &Path) -> Result<(Spec, Vec<SpecWarning>), SpecErrors> {
    let (source, file) = read(path)?;
    crate::parse_spec_with_warnings(&source, &file)
}

/// [`load_scenario`], with the warnings of a scenario that parsed.
pub fn load_scenario_with_warnings(
    path: &Path,
) -> Result<(Scenario, Vec<SpecWarning>), SpecErrors> {
    let (source, file) = read(path)?;
    let dir = path.parent().unwrap_or(Path::new(""));
    crate::parse_scenario_in_with_warnings(&source, &file, dir)
}

/// Read and parse a scenario file (see [`load_spec`]); a relative `plant.from_spec` is read
/// from the scenario file's directory.
pub fn load_scenario(path: &Path) -> Result<Scenario, SpecErrors> {
    let (source, file) = read(path)?;
    let dir = path.parent().unwrap_or(Path::new(""));
    parse_scenario_in(&source, &file, dir)
}

fn read(path: &Path) -> Result<(String, String), SpecErrors> {
    let file = path.display().to_string();
    read_bounded(path)
        .map(|s| (s, file.clone()))
        .map_err(|refusal| match refusal {
            Refusal::NotUtf8 { prefix, offset } => {
                // Point at the first bad byte, measured in the valid text before it.
                let (line, column) = line_column(&prefix, offset);
                let mut err = SpecError::new(
                    &file,
                    &prefix,
                    "",
                    offset..offset,
                    "UTF-8 text",
                    format!("an invalid byte at offset {offset}"),
                );
                err.line = line;
                err.column = column;
                err.into()
            }
            other => {
                let (expected, found) = other.expected_found();
                SpecError::new(&file, "", "", 0..0, &expected, found).into()
            }
        })
}

/// Why a file named as an input was not read ([`read_regular`]).
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Refusal {
    /// Missing or unreadable: the I/O error's kind and message.
    Unreadable(std::io::ErrorKind, String),
    /// A directory, FIFO, socket or device: what it is.
    Special(&'static str),
    /// Larger than the cap: the size the file claims (`None`: found larger while reading).
    TooLarge(Option<u64>),
    /// Not UTF-8: the valid text before the first bad byte, and its offset.
    NotUtf8 {
        /// The text before the bad byte.
        prefix: String,
        /// The bad byte's offset from the start of the file.
        offset: usize,
    },
}

impl Refusal {
    /// The error's `expected` and `found`.
    pub(crate) fn expected_found(&self) -> (String, String) {
        match self {
            Refusal::Unreadable(_, e) => ("a readable file".into(), e.clone()),
            Refusal::Special(kind) => (
                "a regular file".into(),
                format!("{kind}, which is not read"),
            ),
            Refusal::TooLarge(size) => (
                format!("a file of at most {MAX_FILE_BYTES} bytes"),
                match size {
                    Some(n) => format!("{n} bytes"),
                    None => "a larger one".into(),
                },
            ),
            Refusal::NotUtf8 { offset, .. } => (
                "UTF-8 text".into(),
                format!("an invalid byte at offset {offset}"),
            ),
        }
    }
}

fn kind_of(meta: &std::fs::Metadata) -> &'static str {
    let t = meta.file_type();
    if t.is_dir() {
        return "a directory";
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if t.is_fifo() {
            return "a FIFO";
        }
        if t.is_socket() {
            return "a socket";
        }
        if t.is_char_device() || t.is_block_device() {
            return "a device";
        }
    }
    "a directory, FIFO, socket or device"
}

/// The one reader of every input file: a regular file (a FIFO, socket or device is refused
/// unopened, so it can neither block nor stream forever) of at most `cap` bytes (nothing past
/// the cap is read, whatever the file claims), in UTF-8. The file opened is judged again, as
/// the path may have been replaced since it was looked at.
///
/// ```
/// use quadctl_spec::{read_regular, Refusal};
/// assert_eq!(read_regular(std::path::Path::new("/"), 10), Err(Refusal::Special("a directory")));
/// ```
pub fn read_regular(path: &Path, cap: u64) -> Result<String, Refusal> {
    use std::io::Read;
    let unreadable = |e: std::io::Error| Refusal::Unreadable(e.kind(), e.to_string());
    let meta = std::fs::metadata(path).map_err(unreadable)?;
    if !meta.is_file() {
        return Err(Refusal::Special(kind_of(&meta)));
    }
    if meta.len() > cap {
        return Err(Refusal::TooLarge(Some(meta.len())));
    }
    let file = std::fs::File::open(path).map_err(unreadable)?;
    match file.metadata() {
        Ok(m) if m.is_file() => {}
        Ok(m) => return Err(Refusal::Special(kind_of(&m))),
        Err(e) => return Err(unreadable(e)),
    }
    let mut bytes = Vec::new();
    file.take(cap.saturating_add(1))
        .read_to_end(&mut bytes)
        .map_err(unreadable)?;
    if bytes.len() as u64 > cap {
        return Err(Refusal::TooLarge(None));
    }
    String::from_utf8(bytes).map_err(|e| {
        let offset = e.utf8_error().valid_up_to();
        let prefix = std::str::from_utf8(&e.as_bytes()[..offset])
            .unwrap_or("")
            .to_string();
        Refusal::NotUtf8 { prefix, offset }
    })
}

/// [`read_regular`] with the spec reader's cap, [`MAX_FILE_BYTES`].
pub(crate) fn read_bounded(path: &Path) -> Result<String, Refusal> {
    read_regular(path, MAX_FILE_BYTES)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn special_files_are_refused_unopened_and_missing_ones_named() {
        if Path::new("/dev/zero").exists() {
            // Opening it would succeed and reading it never end.
            assert_eq!(
                read_bounded(Path::new("/dev/zero")),
                Err(Refusal::Special("a device"))
            );
        }
        assert_eq!(
            read_bounded(Path::new("/")),
            Err(Refusal::Special("a directory"))
        );
        assert!(matches!(
            read_bounded(Path::new("/nonexistent/quadctl.toml")),
            Err(Refusal::Unreadable(..))
        ));
    }

    #[test]
    fn a_plant_step_must_divide_the_sample_time() {
        use crate::{step_divides, step_error};
        assert!(step_divides(0.01, 0.001));
        assert!(step_divides(0.01, 0.01));
        assert!(!step_divides(0.01, 0.003));
        assert!(!step_divides(0.001, 0.01), "a step longer than the sample");
        let source = "name = \"x\"\ndt = 0.003\n";
        let e = step_error(source, "x.toml", 0.003, 0.01, "paper").unwrap();
        let e = &e.errors[0];
        assert_eq!((e.key.as_str(), e.line, e.column), ("dt", 2, 6));
        assert!(e.found.starts_with("0.003 "), "{e}");
        assert!(step_error(source, "x.toml", 0.001, 0.01, "paper").is_none());
    }
}
