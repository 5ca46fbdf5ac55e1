//! trybuild UI tests: every error of a bad spec is an error at the path literal, and a good
//! spec compiles.
//!
//! Regenerate the `.stderr` files with `TRYBUILD=overwrite cargo test -p quadctl-macros --test ui`
//! and review each by hand: every error at the string literal, no cascade.

#[test]
fn ui() {
    // trybuild compiles the cases inside its own project under target/, so relative spec paths
    // would resolve from there; point them back at this crate.
    std::env::set_var("QUADCTL_SPEC_DIR", env!("CARGO_MANIFEST_DIR"));
    let t = trybuild::TestCases::new();
    t.compile_fail("tests/ui/fail_*.rs");
    t.pass("tests/ui/pass_*.rs");
}
