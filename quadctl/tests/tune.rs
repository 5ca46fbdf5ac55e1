//! `quadctl tune` is reproducible: run again from the paper's spec with the defaults, it
//! writes `specs/robust.toml` byte for byte; and it never picks a degraded flight. Each search
//! takes minutes (the analysis of the whole grid), so these are ignored by default:
//! `cargo test -p quadctl --release --test tune -- --ignored`.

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

/// A scenario whose every measurement is beyond the plausibility bounds: the controllers never
/// run, so every flight looks perfect (ISE near 0, no divergence) and is `degraded`. `tune`
/// rules them all out, says so, and writes nothing.
#[test]
#[ignore = "minutes: the analysis of the whole grid; cargo test -p quadctl --release --test tune -- --ignored"]
fn tune_never_picks_a_degraded_candidate() {
    let dir = tempfile::tempdir().unwrap();
    let hover = Path::new(env!("CARGO_MANIFEST_DIR")).join("../specs/scenarios/hover.toml");
    let text: String = std::fs::read_to_string(hover)
        .unwrap()
        .lines()
        .map(|l| {
            if l.starts_with("duration ") {
                "duration = 0.2".to_string()
            } else if l.starts_with("point ") {
                "point = [2.0e5, 0.0, 2.0]".to_string()
            } else {
                l.to_string()
            }
        })
        .collect::<Vec<_>>()
        .join("\n");
    assert!(text.contains("duration = 0.2") && text.contains("point = [2.0e5"));
    let scenario = dir.path().join("far.toml");
    std::fs::write(&scenario, text).unwrap();
    let out = dir.path().join("tuned.toml");
    let o = Command::cargo_bin("quadctl")
        .unwrap()
        .args(["tune", "--keep", "1", "--scenario"])
        .arg(&scenario)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(!out.exists(), "a tuning was written from degraded flights");
    // 89 observer settings, each flown without and with the delay.
    assert!(
        err.contains("0 of 178 flights diverged, 178 were degraded"),
        "{err}"
    );
}
