//! Compile the vehicle's spec into `$OUT_DIR/my_quad.rs` (module `my_quad`, from the spec's
//! name `my-quad`). A bad spec fails the build with every error, rustc-style.

fn main() -> Result<(), Box<dyn std::error::Error>> {
    quadctl_codegen::Config::new().compile(&["specs/my-quad.toml"])?;
    Ok(())
}
