//! Reading what a command is given: specs and scenarios from files or built in.
//!
//! A missing file or a directory is a usage error (exit 2); a file that is not a spec at all
//! (special file, too large, not UTF-8) or does not validate is exit 1, the latter with every
//! error rustc-style before the one-line summary.

use std::path::Path;

use quadctl_spec::{Scenario, Spec};

use crate::error::{read_error, CliError, CliResult};

/// A spec and where it came from.
#[derive(Debug, Clone)]
pub struct LoadedSpec {
    /// The validated spec.
    pub spec: Spec,
    /// The path as given, or `built-in paper`.
    pub label: String,
    /// The text it was read from (empty for the built-in spec).
    pub source: String,
}

/// A scenario and where it came from.
#[derive(Debug, Clone)]
pub struct LoadedScenario {
    /// The validated scenario.
    pub scenario: Scenario,
    /// `paper`, `takeoff`, or the path as given.
    pub label: String,
    /// Whether it is the built-in paper scenario (the paper's tables apply).
    pub is_paper: bool,
}

/// Read a spec or scenario file (`-`: stdin). A missing path or a directory is a usage error
/// (exit 2); a file that cannot be a spec (a FIFO or device, larger than
/// [`quadctl_spec::MAX_FILE_BYTES`], not UTF-8) is an invalid input (exit 1), as a spec that
/// does not validate. Nothing past the cap is read, and a special file is not opened.
pub fn read_text(what: &str, path: &Path) -> CliResult<String> {
    read_capped(what, path, quadctl_spec::MAX_FILE_BYTES)
}

/// [`read_text`] with a cap of `cap` bytes.
pub fn read_capped(what: &str, path: &Path, cap: u64) -> CliResult<String> {
    use std::io::Read;
    let too_large = |size: String| {
        CliError::failure(format!(
            "{what} `{}` is {size}, more than the {cap} bytes a {what} may have; give the {what} file itself",
            path.display()
        ))
    };
    let mut bytes = Vec::new();
    if path.as_os_str() == "-" {
        std::io::stdin()
            .lock()
            .take(cap + 1)
            .read_to_end(&mut bytes)
            .map_err(|e| CliError::usage(format!("cannot read {what} from stdin: {e}")))?;
    } else {
        let meta = std::fs::metadata(path).map_err(|e| read_error(what, path, &e))?;
        if meta.is_dir() {
            return Err(CliError::usage(format!(
                "{what} `{}` is a directory; give a TOML file",
                path.display()
            )));
        }
        if !meta.is_file() {
            return Err(CliError::failure(format!(
                "{what} `{}` is not a regular file (a FIFO, socket or device); give a TOML file",
                path.display()
            )));
        }
        if meta.len() > cap {
            return Err(too_large(format!("{} bytes", meta.len())));
        }
        std::fs::File::open(path)
            .and_then(|f| f.take(cap + 1).read_to_end(&mut bytes))
            .map_err(|e| read_error(what, path, &e))?;
    }
    if bytes.len() as u64 > cap {
        return Err(too_large("longer".into()));
    }
    String::from_utf8(bytes).map_err(|e| {
        CliError::failure(format!(
            "{what} `{}` is not UTF-8 text (invalid byte at offset {}); give a TOML text file",
            if path.as_os_str() == "-" {
                "<stdin>".into()
            } else {
                path.display().to_string()
            },
            e.utf8_error().valid_up_to()
        ))
    })
}

/// Read and validate a spec file.
pub fn load_spec(path: &Path) -> CliResult<LoadedSpec> {
    let label = path.display().to_string();
    let source = read_text("spec", path)?;
    match quadctl_spec::parse_spec(&source, &label) {
        Ok(spec) => Ok(LoadedSpec {
            spec,
            label,
            source,
        }),
        Err(errors) => Err(invalid("spec", &label, &errors, &source)),
    }
}

/// The spec at `path`, or the built-in paper spec.
pub fn spec_or_paper(path: Option<&Path>) -> CliResult<LoadedSpec> {
    match path {
        Some(p) => load_spec(p),
        None => Ok(LoadedSpec {
            spec: Spec::paper(),
            label: "built-in paper".into(),
            source: String::new(),
        }),
    }
}

/// `paper`, `takeoff` (built in) or a scenario file.
pub fn load_scenario(arg: &str) -> CliResult<LoadedScenario> {
    match arg {
        "paper" => Ok(LoadedScenario {
            scenario: Scenario::paper(),
            label: "paper".into(),
            is_paper: true,
        }),
        "takeoff" => Ok(LoadedScenario {
            scenario: Scenario::takeoff(),
            label: "takeoff".into(),
            is_paper: false,
        }),
        file => {
            let path = Path::new(file);
            if !path.exists() && !file.contains(['/', '.']) {
                return Err(CliError::usage(format!(
                    "unknown scenario `{file}`: write `paper`, `takeoff` or the path of a scenario TOML file"
                )));
            }
            let source = read_text("scenario", path)?;
            let dir = path.parent().unwrap_or(Path::new(""));
            match quadctl_spec::parse_scenario_in(&source, file, dir) {
                Ok(scenario) => {
                    let is_paper = same_as_paper(&scenario);
                    Ok(LoadedScenario {
                        scenario,
                        label: file.to_string(),
                        is_paper,
                    })
                }
                Err(errors) => Err(invalid("scenario", file, &errors, &source)),
            }
        }
    }
}

/// A scenario file that says what the built-in paper scenario says (seed aside).
fn same_as_paper(s: &Scenario) -> bool {
    let mut paper = Scenario::paper();
    paper.seed = s.seed;
    paper.name.clone_from(&s.name);
    *s == paper
}

/// Exit 1 with every error rustc-style.
pub fn invalid(
    what: &str,
    label: &str,
    errors: &quadctl_spec::SpecErrors,
    source: &str,
) -> CliError {
    let n = errors.errors.len();
    CliError::failure(format!(
        "`{label}` is not a valid {what}: {n} error{}; fix {} and run again",
        if n == 1 { "" } else { "s" },
        if n == 1 { "it" } else { "them" }
    ))
    .with_detail(errors.render(source))
}

/// A codegen error as one line (exit 1), at the line and column of the key it names.
pub fn codegen_error(spec: &LoadedSpec, e: &quadctl_codegen::Error) -> CliError {
    let key = match e {
        quadctl_codegen::Error::Design { key, .. } => Some(key.as_str()),
        quadctl_codegen::Error::NotPositiveDefinite { subsystem, .. } => Some(subsystem.as_str()),
        _ => None,
    };
    let at = key
        .and_then(|k| quadctl_spec::key_position(&spec.source, k))
        .map(|(line, col)| format!("{}:{line}:{col}: ", spec.label))
        .unwrap_or_default();
    CliError::failure(format!("{at}`{}` cannot be compiled: {e}", spec.label))
}
