//! Reading and validating a spec with the CLI's limits and diagnostics.
//!
//! A path that is missing, a directory or unreadable is the caller's mistake
//! ([`LoadErrorKind::Usage`]: the CLI's exit 2); a file that cannot be a spec (a FIFO or
//! device, larger than [`quadctl_spec::MAX_FILE_BYTES`], not UTF-8), one that does not
//! validate, and a spec that cannot be designed are invalid input ([`LoadErrorKind::Invalid`]:
//! exit 1), the validation errors rendered rustc-style (file:line:col, the line, a caret).

use std::fmt;
use std::io::Read;
use std::path::Path;

use quadctl_spec::{Refusal, Spec, SpecErrors};

/// Whose mistake a [`LoadError`] is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LoadErrorKind {
    /// The path: missing, a directory, unreadable (the CLI's exit 2).
    Usage,
    /// The content: not a spec file, not a valid spec, or no design for it (exit 1).
    Invalid,
}

/// Why a spec could not be had: one line, and the block to print before it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LoadError {
    /// Whose mistake.
    pub kind: LoadErrorKind,
    /// One line: what, where, what to do.
    pub message: String,
    /// Every validation error rustc-style, or empty.
    pub detail: String,
    /// Every validation error in one line each (`file:line:column: key: expected E, found F`),
    /// or empty.
    pub errors: Vec<String>,
    /// The I/O error's kind when reading failed.
    pub io: Option<std::io::ErrorKind>,
    /// The path is a directory.
    pub directory: bool,
}

impl LoadError {
    /// A usage error (the path).
    pub fn usage(message: impl Into<String>) -> Self {
        LoadError {
            kind: LoadErrorKind::Usage,
            message: message.into(),
            detail: String::new(),
            errors: Vec::new(),
            io: None,
            directory: false,
        }
    }
    /// Invalid input (the content).
    pub fn invalid(message: impl Into<String>) -> Self {
        LoadError {
            kind: LoadErrorKind::Invalid,
            message: message.into(),
            detail: String::new(),
            errors: Vec::new(),
            io: None,
            directory: false,
        }
    }
    /// The whole report as the CLI prints it (without its `error: ` prefix): the detail, a
    /// blank line, the message.
    pub fn report(&self) -> String {
        if self.detail.is_empty() {
            self.message.clone()
        } else {
            format!("{}\n\n{}", self.detail.trim_end(), self.message)
        }
    }
}

impl fmt::Display for LoadError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for LoadError {}

/// "cannot read X `path`: reason; check the path" (usage).
pub fn read_error(what: &str, path: &Path, err: &std::io::Error) -> LoadError {
    LoadError {
        io: Some(err.kind()),
        ..LoadError::usage(format!(
            "cannot read {what} `{}`: {err}; check the path",
            path.display()
        ))
    }
}

/// A spec and where it came from.
#[derive(Debug, Clone)]
pub struct LoadedSpec {
    /// The validated spec.
    pub spec: Spec,
    /// The path as given, or a name such as `built-in paper`.
    pub label: String,
    /// The text it was read from (empty for a built-in spec).
    pub source: String,
    /// What the spec reader accepted but warns about (an old key name, say), in file order.
    pub warnings: Vec<quadctl_spec::SpecWarning>,
}

impl LoadedSpec {
    /// The warnings rustc-style, each block ending in a newline ("" when there are none).
    pub fn render_warnings(&self) -> String {
        self.warnings
            .iter()
            .map(|w| w.render(&self.source))
            .collect::<Vec<_>>()
            .join("\n")
    }

    /// Read and validate the spec file at `path` (`-`: stdin).
    pub fn load(path: &Path) -> Result<LoadedSpec, LoadError> {
        let source = read_text("spec", path)?;
        LoadedSpec::from_text(&source, &path.display().to_string())
    }
    /// Validate spec text read from `label` (the name its errors carry).
    pub fn from_text(source: &str, label: &str) -> Result<LoadedSpec, LoadError> {
        match quadctl_spec::parse_spec_with_warnings(source, label) {
            Ok((spec, warnings)) => Ok(LoadedSpec {
                spec,
                label: label.to_string(),
                source: source.to_string(),
                warnings,
            }),
            Err(errors) => Err(invalid("spec", label, &errors, source)),
        }
    }
}

/// Read a spec or scenario file (`-`: stdin) with the limits of the module doc. Nothing past
/// the cap is read, and a special file is not opened.
pub fn read_text(what: &str, path: &Path) -> Result<String, LoadError> {
    read_capped(what, path, quadctl_spec::MAX_FILE_BYTES)
}

/// [`read_text`] with a cap of `cap` bytes.
pub fn read_capped(what: &str, path: &Path, cap: u64) -> Result<String, LoadError> {
    let too_large = |size: String| {
        LoadError::invalid(format!(
            "{what} `{}` is {size}, more than the {cap} bytes a {what} may have; give the {what} file itself",
            path.display()
        ))
    };
    let not_utf8 = |shown: String, offset: usize| {
        LoadError::invalid(format!(
            "{what} `{shown}` is not UTF-8 text (invalid byte at offset {offset}); give a TOML text file"
        ))
    };
    if path.as_os_str() != "-" {
        return quadctl_spec::read_regular(path, cap).map_err(|refusal| match refusal {
            Refusal::Unreadable(kind, e) => LoadError {
                io: Some(kind),
                ..LoadError::usage(format!(
                    "cannot read {what} `{}`: {e}; check the path",
                    path.display()
                ))
            },
            Refusal::Special("a directory") => LoadError {
                directory: true,
                ..LoadError::usage(format!(
                    "{what} `{}` is a directory; give a TOML file",
                    path.display()
                ))
            },
            Refusal::Special(kind) => LoadError::invalid(format!(
                "{what} `{}` is not a regular file ({kind}); give a TOML file",
                path.display()
            )),
            Refusal::TooLarge(Some(size)) => too_large(format!("{size} bytes")),
            Refusal::TooLarge(None) => too_large("longer".into()),
            Refusal::NotUtf8 { offset, .. } => not_utf8(path.display().to_string(), offset),
        });
    }
    let mut bytes = Vec::new();
    std::io::stdin()
        .lock()
        .take(cap.saturating_add(1))
        .read_to_end(&mut bytes)
        .map_err(|e| LoadError {
            io: Some(e.kind()),
            ..LoadError::usage(format!("cannot read {what} from stdin: {e}"))
        })?;
    if bytes.len() as u64 > cap {
        return Err(too_large("longer".into()));
    }
    String::from_utf8(bytes).map_err(|e| not_utf8("<stdin>".into(), e.utf8_error().valid_up_to()))
}

/// A spec or scenario that does not validate: the count in one line, every error
/// rustc-style in the detail.
pub fn invalid(what: &str, label: &str, errors: &SpecErrors, source: &str) -> LoadError {
    let n = errors.errors.len();
    LoadError {
        detail: errors.render(source),
        errors: errors.errors.iter().map(ToString::to_string).collect(),
        ..LoadError::invalid(format!(
            "`{label}` is not a valid {what}: {n} error{}; fix {} and run again",
            if n == 1 { "" } else { "s" },
            if n == 1 { "it" } else { "them" }
        ))
    }
}

/// A design that cannot be made, in one line at the line and column of the key it names.
pub fn design_error(spec: &LoadedSpec, e: &quadctl_codegen::Error) -> LoadError {
    let key = match e {
        quadctl_codegen::Error::Design { key, .. } => Some(key.as_str()),
        quadctl_codegen::Error::NotPositiveDefinite { subsystem, .. } => Some(subsystem.as_str()),
        _ => None,
    };
    let at = key
        .and_then(|k| quadctl_spec::key_position(&spec.source, k))
        .map(|(line, col)| format!("{}:{line}:{col}: ", spec.label))
        .unwrap_or_default();
    LoadError::invalid(format!("{at}`{}` cannot be compiled: {e}", spec.label))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_bad_spec_names_file_line_column_and_underlines_the_value() {
        let text = "name = \"x\"\nsample_time = \"fast\"\n";
        let e = LoadedSpec::from_text(text, "x.toml").unwrap_err();
        assert_eq!(e.kind, LoadErrorKind::Invalid);
        assert!(
            e.message.starts_with("`x.toml` is not a valid spec"),
            "{}",
            e.message
        );
        assert!(e.detail.contains("x.toml:2:"), "{}", e.detail);
        assert!(e.detail.contains('^'), "{}", e.detail);
        let report = e.report();
        assert!(report.ends_with(&e.message) && report.starts_with(e.detail.trim_end()));
    }

    #[test]
    fn a_missing_file_is_a_usage_error_with_its_io_kind() {
        let dir = tempfile::tempdir().unwrap();
        let e = LoadedSpec::load(&dir.path().join("none.toml")).unwrap_err();
        assert_eq!(e.kind, LoadErrorKind::Usage);
        assert_eq!(e.io, Some(std::io::ErrorKind::NotFound));
        assert!(e.message.contains("check the path"), "{}", e.message);
        let e = LoadedSpec::load(dir.path()).unwrap_err();
        assert!(e.kind == LoadErrorKind::Usage && e.directory, "{e:?}");
    }

    #[test]
    fn a_file_past_the_cap_or_not_utf8_is_invalid() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("big.toml");
        std::fs::write(&path, "x".repeat(11)).unwrap();
        let e = read_capped("spec", &path, 10).unwrap_err();
        assert_eq!(e.kind, LoadErrorKind::Invalid);
        assert!(
            e.message.contains("more than the 10 bytes"),
            "{}",
            e.message
        );
        std::fs::write(&path, b"name = \"\xff\"").unwrap();
        let e = read_text("spec", &path).unwrap_err();
        assert!(
            e.message.contains("invalid byte at offset 8"),
            "{}",
            e.message
        );
    }
}
