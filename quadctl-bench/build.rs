//! Generate the paper's controllers into OUT_DIR with quadctl-codegen's `Config`, as a
//! downstream crate would; `src/generated.rs` includes them.

fn main() {
    let specs = ["specs/paper.toml", "specs/paper-constrained.toml"];
    if let Err(e) = quadctl_codegen::Config::new().compile(&specs) {
        // A build script reports by failing; the message names the spec and key.
        eprintln!("error: {e}");
        std::process::exit(1);
    }
}
