//! Compiles the shipped specs into the binary: `quadctl fly` flies these generated
//! controllers, and the design's law from memory (or the Clarabel reference) for any other spec.

use std::path::PathBuf;

fn main() {
    let manifest = PathBuf::from(std::env::var_os("CARGO_MANIFEST_DIR").unwrap_or_default());
    let specs = [
        manifest.join("specs/paper.toml"),
        manifest.join("specs/paper-constrained.toml"),
        manifest.join("specs/robust.toml"),
    ];
    if let Err(e) = quadctl_codegen::Config::new().compile(&specs) {
        eprintln!("error: cannot compile the shipped specs into quadctl: {e}");
        std::process::exit(1);
    }
}
