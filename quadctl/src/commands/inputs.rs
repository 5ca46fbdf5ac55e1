//! Reading what a command is given: specs and scenarios from files or built in.
//!
//! An unreadable file is a usage error (exit 2); a file that does not validate is exit 1 with
//! every error rustc-style before the one-line summary.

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

/// Read a file; a missing or unreadable one is a usage error naming the path.
pub fn read_text(what: &str, path: &Path) -> CliResult<String> {
    if path.as_os_str() == "-" {
        let mut s = String::new();
        return std::io::Read::read_to_string(&mut std::io::stdin(), &mut s)
            .map(|_| s)
            .map_err(|e| CliError::usage(format!("cannot read {what} from stdin: {e}")));
    }
    let bytes = std::fs::read(path).map_err(|e| read_error(what, path, &e))?;
    String::from_utf8(bytes).map_err(|e| {
        CliError::usage(format!(
            "{what} `{}` is not UTF-8 text (invalid byte at offset {}); give a TOML or JSON text file",
            path.display(),
            e.utf8_error().valid_up_to()
        ))
    })
}

/// Read and validate a spec file.
pub fn load_spec(path: &Path) -> CliResult<LoadedSpec> {
    let label = path.display().to_string();
    let source = read_text("spec", path)?;
    match quadctl_spec::parse_spec(&source, &label) {
        Ok(spec) => Ok(LoadedSpec { spec, label }),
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

/// A codegen error as one line (exit 1).
pub fn codegen_error(label: &str, e: &quadctl_codegen::Error) -> CliError {
    CliError::failure(format!("`{label}` cannot be compiled: {e}"))
}
