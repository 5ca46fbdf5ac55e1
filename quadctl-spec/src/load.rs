//! Reading spec and scenario files from disk.

use std::path::Path;

use crate::error::{line_column, SpecError};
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

/// Read and parse a scenario file (see [`load_spec`]); a relative `plant.from_spec` is read
/// from the scenario file's directory.
pub fn load_scenario(path: &Path) -> Result<Scenario, SpecErrors> {
    let (source, file) = read(path)?;
    let dir = path.parent().unwrap_or(Path::new(""));
    parse_scenario_in(&source, &file, dir)
}

fn read(path: &Path) -> Result<(String, String), SpecErrors> {
    use std::io::Read;
    let file = path.display().to_string();
    let fail = |expected: &str, found: String| SpecError::new(&file, "", "", 0..0, expected, found);
    let meta = std::fs::metadata(path).map_err(|e| fail("a readable file", e.to_string()))?;
    if !meta.is_file() {
        return Err(fail(
            "a regular file",
            "a directory, FIFO, socket or device".into(),
        )
        .into());
    }
    let too_large = || {
        fail(
            &format!("a file of at most {MAX_FILE_BYTES} bytes"),
            "a larger one".into(),
        )
    };
    if meta.len() > MAX_FILE_BYTES {
        return Err(too_large().into());
    }
    let mut bytes = Vec::new();
    std::fs::File::open(path)
        .and_then(|f| f.take(MAX_FILE_BYTES + 1).read_to_end(&mut bytes))
        .map_err(|e| fail("a readable file", e.to_string()))?;
    if bytes.len() as u64 > MAX_FILE_BYTES {
        return Err(too_large().into());
    }
    String::from_utf8(bytes)
        .map(|s| (s, file.clone()))
        .map_err(|e| {
            // Point at the first bad byte, measured in the valid text before it.
            let valid = e.utf8_error().valid_up_to();
            let prefix = std::str::from_utf8(&e.as_bytes()[..valid]).unwrap_or("");
            let (line, column) = line_column(prefix, valid);
            let mut err = SpecError::new(
                &file,
                prefix,
                "",
                valid..valid,
                "UTF-8 text",
                format!("an invalid byte at offset {valid}"),
            );
            err.line = line;
            err.column = column;
            err.into()
        })
}
