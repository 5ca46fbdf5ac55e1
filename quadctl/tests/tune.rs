//! `quadctl tune` is reproducible: run again from the paper's spec with the arguments it was
//! found with (`--mass 4..10 --ripple 0.2 --ripple-delayed 1`; the defaults now come from the
//! spec), it writes `specs/robust.toml` byte for byte; it never picks a degraded flight; and
//! a scenario too short for the ripple is said to be so, its ripple never printed as 0. Each search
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
        .args([
            "tune",
            "--quiet",
            "--mass",
            "4..10",
            "--ripple",
            "0.2",
            "--ripple-delayed",
            "1",
            "--out",
        ])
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

/// The paper's scenario cut to `seconds`, its tracking error scored from `tracking_from`.
fn short_paper(dir: &Path, seconds: f64, tracking_from: f64) -> std::path::PathBuf {
    let text = quadctl_spec::PAPER_SCENARIO
        .replace("duration = 100.0", &format!("duration = {seconds:?}"))
        + &format!("\n[metrics]\ntracking_from = {tracking_from:?}\n");
    assert!(text.contains(&format!("duration = {seconds:?}")));
    let path = dir.join("short.toml");
    std::fs::write(&path, text).unwrap();
    path
}

/// On a 15 s scenario the ripple (scored from 20 s) is not measured: a warning naming the
/// metric, its window and the duration; and `--objective tracking` with nothing to score is
/// refused before any analysis.
#[test]
fn tune_says_when_the_scenario_is_too_short_for_a_metric() {
    let dir = tempfile::tempdir().unwrap();
    let scenario = short_paper(dir.path(), 15.0, 20.0);
    let out = dir.path().join("tuned.toml");
    let o = Command::cargo_bin("quadctl")
        .unwrap()
        .args(["tune", "--quiet", "--objective", "tracking", "--scenario"])
        .arg(&scenario)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    for part in [
        "warning: the thrust ripple is scored from t = 20 s, with a centred 1 s mean",
        "lasts 15 s",
        "--ripple and --ripple-delayed targets are not applied",
        "warning: the tracking RMS / max is scored from t = 20 s",
        "--objective tracking: scenario",
        "nothing to minimise",
    ] {
        assert!(err.contains(part), "{part} not in {err}");
    }
    // Each warning says what happens to its own metric.
    let tracking = err
        .lines()
        .find(|l| l.contains("tracking RMS / max is scored"))
        .unwrap();
    assert!(
        tracking.ends_with("its tracking RMS figures show -") && !tracking.contains("--ripple"),
        "{tracking}"
    );
    assert!(!out.exists());
}

/// `-o tuned.v2.toml`: the stem is no valid spec name, so the written spec is named
/// `tuned_v2`, said before the search, and the file it writes is a valid spec that `check`
/// accepts. (A reduced grid on a 1 s circle of the hummingbird.)
#[test]
fn tune_names_the_written_spec_validly_whatever_the_file_name() {
    let dir = tempfile::tempdir().unwrap();
    let repo = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let text = std::fs::read_to_string(repo.join("specs/scenarios/hummingbird-circle.toml"))
        .unwrap()
        .replace("duration = 15.0", "duration = 1.0")
        .replace("tracking_from = 2.0 ", "tracking_from = 0.5 ")
        .replace(
            "from_spec = \"../hummingbird.toml\"",
            &format!(
                "from_spec = {:?}",
                repo.join("specs/hummingbird.toml").display().to_string()
            ),
        );
    assert!(text.contains("duration = 1.0") && text.contains("tracking_from = 0.5"));
    let scenario = dir.path().join("circle.toml");
    std::fs::write(&scenario, text).unwrap();
    let out = dir.path().join("tuned.v2.toml");
    let o = Command::cargo_bin("quadctl")
        .unwrap()
        .args(["tune", "--quiet", "--keep", "1", "--rotation-hp", "20"])
        .args(["--rotation-tref", "0.05", "--spec"])
        .arg(repo.join("specs/hummingbird.toml"))
        .arg("--scenario")
        .arg(&scenario)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(0), "{err}");
    assert!(
        err.contains("note: the written spec's `name` is `tuned_v2`"),
        "{err}"
    );
    let spec = std::fs::read_to_string(&out).unwrap();
    assert!(spec.contains("name = \"tuned_v2\""), "{spec}");
    let o = Command::cargo_bin("quadctl")
        .unwrap()
        .arg("check")
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

/// A whole search on a 15 s scenario (four MPC candidates of a reduced grid): it finishes, and
/// every ripple it prints or writes is `-`, none a 0.000 N that would read as no chattering.
#[test]
#[ignore = "tens of seconds in release: cargo test -p quadctl --release --test tune -- --ignored"]
fn tune_on_a_short_scenario_prints_no_fake_ripple() {
    let dir = tempfile::tempdir().unwrap();
    let scenario = short_paper(dir.path(), 15.0, 2.0);
    let out = dir.path().join("tuned.toml");
    let o = Command::cargo_bin("quadctl")
        .unwrap()
        .args([
            "tune",
            "--quiet",
            "--keep",
            "4",
            "--rotation-hp",
            "20",
            "--rotation-tref",
            "0.1",
            "--objective",
            "tracking",
            "--scenario",
        ])
        .arg(&scenario)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    let (stdout, err) = (
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr),
    );
    assert_eq!(o.status.code(), Some(0), "{err}");
    assert!(
        err.contains("warning: the thrust ripple is scored from t = 20 s"),
        "{err}"
    );
    let spec = std::fs::read_to_string(&out).unwrap();
    for text in [&*stdout, &spec] {
        assert!(!text.contains("ripple 0.000"), "{text}");
        assert!(text.contains("ripple - (- with"), "{text}");
    }
    assert!(stdout.contains("tracking RMS "), "{stdout}");
    // The search's header names what differed from the defaults.
    assert!(
        spec.contains("--objective tracking --rotation-hp 20 --rotation-tref 0.1`"),
        "{spec}"
    );
    assert!(
        spec.contains("per kind the smallest tracking RMS"),
        "{spec}"
    );
}
