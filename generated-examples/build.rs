//! Compile the shipped specs into controller modules in OUT_DIR, as a downstream crate would,
//! plus three test fixtures (not part of the library, included by the tests only):
//! - `capped`: the constrained paper spec with an iteration cap of 1 (the solver's fallback);
//! - `window`: `specs/window.toml` (H_w > 1: the penalty window starts later);
//! - `coupled`: small horizons with an x–y cross weight in Q, which no spec can express, so
//!   the design falls back to the full 3-axis form (bounded translation, free rotation);
//! - `same_<spec>_<precision>`: every shipped unconstrained spec at f64 and at f32, which
//!   `tests/in_memory.rs` holds bit for bit to the design's law run from memory.

use std::path::Path;

fn main() {
    if let Err(e) = build() {
        // A build script reports by failing; the message names the spec and the key.
        eprintln!("error: {e}");
        std::process::exit(1);
    }
}

fn build() -> Result<(), Box<dyn std::error::Error>> {
    let specs = ["../specs/paper.toml", "../specs/paper-constrained.toml"];
    quadctl_codegen::Config::new().compile(&specs)?;

    let out_dir = std::env::var("OUT_DIR")?;
    let mut capped = quadctl_spec::load_spec(Path::new(specs[1]))?;
    capped.name = "capped".into();
    for mpc in [&mut capped.translation, &mut capped.rotation] {
        if let Some(c) = mpc.constraints.as_mut() {
            c.max_iterations = 1;
        }
    }
    write(
        &out_dir,
        "capped_fixture.rs",
        &quadctl_codegen::generate(&capped)?,
    )?;
    write(&out_dir, "coupled_fixture.rs", &coupled()?)?;
    println!("cargo:rerun-if-changed=fixtures/coupled.rs");
    let window = Path::new("../specs/window.toml");
    println!("cargo:rerun-if-changed={}", window.display());
    write(
        &out_dir,
        "window_fixture.rs",
        &quadctl_codegen::generate_file(window)?,
    )?;
    for file in SAME_SPECS {
        let path = format!("../specs/{file}.toml");
        println!("cargo:rerun-if-changed={path}");
        let base = quadctl_spec::load_spec(Path::new(&path))?;
        for precision in [quadctl_spec::Precision::F64, quadctl_spec::Precision::F32] {
            let mut spec = base.clone();
            spec.precision = precision;
            spec.name = format!("{}_{}", file.replace('-', "_"), precision.as_str());
            let code = quadctl_codegen::generate(&spec)?;
            write(&out_dir, &format!("same_{}.rs", spec.name), &code)?;
        }
    }
    Ok(())
}

/// The shipped specs without bounds (`specs/<name>.toml`).
const SAME_SPECS: [&str; 6] = [
    "paper",
    "robust",
    "hover-small",
    "per-axis",
    "semi-implicit",
    "window",
];

include!("fixtures/coupled.rs");

/// The coupled fixture's module (see `fixtures/coupled.rs`).
fn coupled() -> Result<String, Box<dyn std::error::Error>> {
    use quadctl_codegen::design::design_subsystem;
    let mut design = quadctl_codegen::design(&coupled_spec())?;
    design.translation = design_subsystem(&coupled_problem("translation"))?;
    design.rotation = design_subsystem(&coupled_problem("rotation"))?;
    let options = quadctl_codegen::ModuleOptions::default();
    Ok(quadctl_codegen::emit::file(&design, "coupled", &options)?)
}

/// Write only when the content changed (no needless rebuilds of the tests).
fn write(dir: &str, name: &str, code: &str) -> std::io::Result<()> {
    let target = Path::new(dir).join(name);
    if std::fs::read_to_string(&target).ok().as_deref() != Some(code) {
        std::fs::write(target, code)?;
    }
    Ok(())
}
