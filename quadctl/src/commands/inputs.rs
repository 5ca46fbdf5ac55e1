//! Reading what a command is given: specs and scenarios from files or built in.
//!
//! A missing file or a directory is a usage error (exit 2); a file that is not a spec at all
//! (special file, too large, not UTF-8) or does not validate is exit 1, the latter with every
//! error rustc-style before the one-line summary.

use std::path::Path;

use quadctl_host::load::{self as host, LoadError, LoadErrorKind};
use quadctl_spec::{Scenario, Spec};

use crate::error::{CliError, CliResult};

/// A spec and where it came from (`quadctl_host`'s, shared with the Python package).
pub use quadctl_host::LoadedSpec;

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

/// The spec's vehicle and the scenario's plant have as many rotors (a controller of four
/// cannot fly a hexarotor's plant); refused up front, naming both files, otherwise.
pub fn same_rotors(spec: &LoadedSpec, scenario: &LoadedScenario) -> CliResult<()> {
    let (ours, theirs) = (
        spec.spec.vehicle.rotors.len(),
        scenario.scenario.plant.rotors.len(),
    );
    if ours == theirs {
        return Ok(());
    }
    Err(CliError::usage(format!(
        "`{}` commands {ours} rotors, and scenario `{}`'s plant has {theirs}: fly a scenario \
         whose plant has the spec's rotors (`plant.from_spec` copies them)",
        spec.label, scenario.label
    )))
}

/// A load error as the CLI reports it: a usage error exits 2, invalid input 1.
pub fn cli_error(e: LoadError) -> CliError {
    let error = match e.kind {
        LoadErrorKind::Usage => CliError::usage(e.message),
        LoadErrorKind::Invalid => CliError::failure(e.message),
    };
    error.with_detail(e.detail)
}

/// Read a spec or scenario file (`-`: stdin). A missing path or a directory is a usage error
/// (exit 2); a file that cannot be a spec (a FIFO or device, larger than
/// [`quadctl_spec::MAX_FILE_BYTES`], not UTF-8) is an invalid input (exit 1), as a spec that
/// does not validate. Nothing past the cap is read, and a special file is not opened.
pub fn read_text(what: &str, path: &Path) -> CliResult<String> {
    host::read_text(what, path).map_err(cli_error)
}

/// Read and validate a spec file; its warnings (an old key name, say) go to stderr.
pub fn load_spec(path: &Path) -> CliResult<LoadedSpec> {
    load_spec_reporting(path).map_err(cli_error)
}

/// [`load_spec`] with the host's error, whose one-line errors `check --json` prints.
pub fn load_spec_reporting(path: &Path) -> Result<LoadedSpec, LoadError> {
    let loaded = LoadedSpec::load(path)?;
    if !loaded.warnings.is_empty() {
        diag_raw!("{}", loaded.render_warnings());
    }
    Ok(loaded)
}

/// The spec at `path`, or the built-in paper spec.
pub fn spec_or_paper(path: Option<&Path>) -> CliResult<LoadedSpec> {
    match path {
        Some(p) => load_spec(p),
        None => Ok(LoadedSpec {
            spec: Spec::paper(),
            label: "built-in paper".into(),
            source: String::new(),
            warnings: Vec::new(),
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
            match quadctl_spec::parse_scenario_in_with_warnings(&source, file, dir) {
                Ok((scenario, warnings)) => {
                    for w in &warnings {
                        diag_raw!("{}", w.render(&source));
                    }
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
    cli_error(host::invalid(what, label, errors, source))
}

/// A codegen error as one line (exit 1), at the line and column of the key it names.
pub fn codegen_error(spec: &LoadedSpec, e: &quadctl_codegen::Error) -> CliError {
    cli_error(host::design_error(spec, e))
}

/// The files a `--scenario` argument reads: the scenario file and the spec its
/// `plant.from_spec` names (none for the built-in `paper` and `takeoff`). What a command must
/// not write over.
pub fn scenario_files(arg: &str) -> Vec<std::path::PathBuf> {
    if matches!(arg, "paper" | "takeoff") {
        return Vec::new();
    }
    let path = Path::new(arg);
    let mut files = vec![path.to_path_buf()];
    if let Ok(source) = read_text("scenario", path) {
        let dir = path.parent().unwrap_or(Path::new(""));
        files.extend(quadctl_spec::from_spec_path(&source, dir));
    }
    files
}
