//! `quadctl tune` is reproducible: run again from the paper's spec with the defaults, it
//! writes `specs/robust.toml` byte for byte. About a minute in release on two cores, so it is
//! ignored by default: `cargo test -p quadctl --release --test tune -- --ignored`.

use std::path::Path;

use assert_cmd::Command;

#[test]
#[ignore = "about a minute in release: cargo test -p quadctl --release --test tune -- --ignored"]
fn tune_reproduces_the_shipped_robust_spec() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("robust.toml");
    Command::cargo_bin("quadctl")
        .unwrap()
        .args(["tune", "--quiet", "--out"])
        .arg(&out)
        .assert()
        .success();
    let shipped = Path::new(env!("CARGO_MANIFEST_DIR")).join("../specs/robust.toml");
    assert_eq!(
        std::fs::read_to_string(&out).unwrap(),
        std::fs::read_to_string(shipped).unwrap()
    );
}

#[test]
fn tune_refuses_to_overwrite_without_force() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("mine.toml");
    std::fs::write(&out, "keep me").unwrap();
    Command::cargo_bin("quadctl")
        .unwrap()
        .args(["tune", "--quiet", "--out"])
        .arg(&out)
        .assert()
        .code(2);
    assert_eq!(std::fs::read_to_string(&out).unwrap(), "keep me");
}
