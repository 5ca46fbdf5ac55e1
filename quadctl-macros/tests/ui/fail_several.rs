// Three errors: each is its own error at the path literal.
quadctl_macros::controller!(pub mod bad = "tests/ui/specs/several.toml");

// Uses of the module: the stub must keep them free of secondary errors.
fn main() {
    use quadctl_runtime::Controller as _;
    let mut c: bad::Controller = bad::controller();
    let _ = (c.sample_time(), bad::TS, bad::NAME, bad::TranslationMpc::new());
    c.reset();
}
