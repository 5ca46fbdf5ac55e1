//! The command as a hostile user drives it: results that would look fine and are not, data that
//! would be lost or mixed, inputs without bounds, misleading words. Each test is one case; the
//! flights are a fraction of a second so the file runs in seconds.
//!
//! `QUADCTL_BIN=/path/to/quadctl cargo test -p quadctl --test hostile` runs the same checks
//! against another build of the binary.

mod common;
use common::*;
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::Duration;

fn tail(bytes: &[u8]) -> String {
    String::from_utf8_lossy(&bytes[bytes.len().saturating_sub(2000)..]).into_owned()
}

/// `text` with the line starting `key =` (the first after `[section]`) replaced.
fn set(text: &str, section: &str, key: &str, value: &str) -> String {
    let mut out = String::new();
    let mut in_section = section.is_empty();
    let mut done = false;
    for line in text.lines() {
        let t = line.trim_start();
        if t.starts_with('[') {
            in_section = t.starts_with(&format!("[{section}]"));
        }
        let is_key = t.starts_with(&format!("{key} ")) || t.starts_with(&format!("{key}="));
        if in_section && !done && is_key {
            out.push_str(&format!("{key} = {value}\n"));
            done = true;
        } else {
            out.push_str(line);
            out.push('\n');
        }
    }
    assert!(done, "no `{key}` in [{section}]");
    out
}

/// The hover scenario cut to `seconds`, its set-point at `point`.
fn hover_scenario(dir: &Path, seconds: f64, point: &str) -> PathBuf {
    let text = std::fs::read_to_string(repo("specs/scenarios/hover.toml")).unwrap();
    let text = set(&text, "", "duration", &format!("{seconds:?}"));
    let text = set(&text, "trajectory", "point", point);
    let path = dir.join("hover-short.toml");
    std::fs::write(&path, text).unwrap();
    path
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

fn json(text: &str) -> serde_json::Value {
    serde_json::from_str(text).unwrap_or_else(|e| panic!("not JSON ({e}): {text}"))
}

// ------------------------------------------------------------- results that look fine

/// Every sample beyond the measurement plausibility bounds: the controller never runs. The run
/// is DEGRADED, says so per controller, counts the samples, and exits 3.
#[test]
fn a_flight_whose_every_measurement_is_invalid_is_degraded_and_exits_3() {
    let dir = tempfile::tempdir().unwrap();
    let sc = hover_scenario(dir.path(), 0.3, "[2.0e5, 0.0, 2.0]");
    let out = dir.path().join("out");
    let o = run(quadctl(&["fly", "--controllers", "mpc", "--json", "--out"])
        .arg(&out)
        .arg("--scenario")
        .arg(&sc));
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    let err = stderr(&o);
    assert!(err.contains("warning: MPC is DEGRADED"), "{err}");
    let v = json(&stdout(&o));
    let r = &v["runs"][0];
    assert_eq!(r["degraded"], true);
    assert_eq!(r["samples"], 30);
    assert_eq!(r["invalid_measurements"], 30);
    // metrics.json says the same.
    let m = json(&std::fs::read_to_string(out.join("metrics.json")).unwrap());
    assert_eq!(m["runs"][0]["degraded"], true);
    // The table shows it too.
    let o = run(
        quadctl(&["fly", "--controllers", "mpc", "--force", "--out"])
            .arg(&out)
            .arg("--scenario")
            .arg(&sc),
    );
    assert_eq!(o.status.code(), Some(3));
    let text = stdout(&o);
    assert!(text.contains("DEGRADED"), "{text}");
    assert!(text.contains("Samples:"), "{text}");
}

/// A flight that diverges (here no position feedback, `translation.q = 0`, against the 2 kg
/// the model does not know) is no measurement of the controller: a warning naming the run and
/// the time, and exit 3, though every sample it flew was computed normally.
#[test]
fn a_diverged_flight_is_degraded_and_exits_3() {
    let dir = tempfile::tempdir().unwrap();
    let spec = write(
        dir.path(),
        "no-feedback.toml",
        &set(&paper_spec(), "translation", "q", "0.0"),
    );
    let sc = hover_scenario(dir.path(), 10.0, "[0.0, 0.0, 2.0]");
    let o = run(quadctl(&["fly", "--controllers", "mpc", "--json", "--out"])
        .arg(dir.path().join("out"))
        .arg("--spec")
        .arg(&spec)
        .arg("--scenario")
        .arg(&sc));
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    let err = stderr(&o);
    assert!(err.contains("warning: MPC DIVERGED at t = "), "{err}");
    let v = json(&stdout(&o));
    assert_eq!(v["runs"][0]["diverged"], true, "{v}");
    assert_eq!(
        v["runs"][0]["degraded"], false,
        "its samples were computed: {v}"
    );
}

/// `check` certifies only a loop that comes back: no position feedback (`translation.q = 0`)
/// neither grows nor decays (ρ = 1), and is refused under `analysis.require`.
#[test]
fn check_does_not_certify_a_loop_without_position_feedback() {
    let dir = tempfile::tempdir().unwrap();
    let text = set(&paper_spec(), "translation", "q", "0.0");
    let spec = write(dir.path(), "no-feedback.toml", &text);
    let o = run(quadctl(&["check"]).arg(&spec));
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let out = stdout(&o);
    assert!(
        out.contains("certified for 5 .. 5 kg at 0 samples of delay: NO"),
        "{out}"
    );
    assert!(out.contains("no decay"), "{out}");
    assert!(out.contains("decays too slowly"), "{out}");
    assert!(out.contains("spectral radius 1.000000, MARGINAL"), "{out}");
    let required = write(
        dir.path(),
        "required.toml",
        &format!("{text}\n[analysis]\nrequire = true\n"),
    );
    let o = run(quadctl(&["check", "--json"]).arg(&required));
    assert_eq!(o.status.code(), Some(1), "{}", stdout(&o));
    let v = json(&stdout(&o));
    assert_eq!(v["valid"], false, "{v}");
    assert_eq!(v["closed_loop"]["certified"], false, "{v}");
    assert_eq!(v["closed_loop"]["marginal"], true, "{v}");
}

/// `analysis.require` holds in every verb that flies, not in `check` alone: the paper's spec
/// (not certified at its 5 kg) with the requirement is refused by fly, replay and sweep at the
/// key, before anything flies.
#[test]
fn every_verb_that_flies_honours_analysis_require() {
    let dir = tempfile::tempdir().unwrap();
    let text = format!("{}\n[analysis]\nrequire = true\n", paper_spec());
    let line = text.lines().position(|l| l.starts_with("require")).unwrap() + 1;
    let spec = write(dir.path(), "required.toml", &text);
    let input = write(dir.path(), "one.jsonl", &replay_line(None));
    let sc = hover_scenario(dir.path(), 0.1, "[0.0, 0.0, 2.0]");
    let out = dir.path().join("out");
    let runs: [Vec<std::ffi::OsString>; 3] = [
        vec![
            "fly".into(),
            "--controllers".into(),
            "mpc".into(),
            "--scenario".into(),
            sc.clone().into(),
            "--out".into(),
            out.clone().into(),
        ],
        vec!["replay".into(), "--input".into(), input.into()],
        vec![
            "sweep".into(),
            "--seeds".into(),
            "1".into(),
            "--scenario".into(),
            sc.into(),
            "--out".into(),
            out.into(),
        ],
    ];
    for args in runs {
        let mut cmd = quadctl(&[]);
        cmd.args(&args).arg("--spec").arg(&spec);
        let o = run(cmd);
        assert_eq!(o.status.code(), Some(1), "{args:?}: {}", stdout(&o));
        let err = stderr(&o);
        assert!(
            err.contains(&format!("required.toml:{line}:")),
            "{args:?}: {err}"
        );
        assert!(
            err.contains("requires its closed loop certified"),
            "{args:?}: {err}"
        );
        assert!(stdout(&o).is_empty(), "{args:?}: nothing flew");
    }
}

/// A truth mass far from the model's is another vehicle, not a point to analyse.
#[test]
fn check_refuses_an_absurd_truth_mass() {
    let spec = repo("specs/paper.toml");
    for m in ["1e300", "0.4", "51", "-1", "nan"] {
        let o = run(quadctl(&["check", &format!("--truth-mass={m}")]).arg(&spec));
        assert_eq!(o.status.code(), Some(2), "--truth-mass {m}: {}", stdout(&o));
        assert!(stderr(&o).contains("--truth-mass"), "{m}: {}", stderr(&o));
    }
    let o = run(quadctl(&["check", "--truth-mass", "7", "--json"]).arg(&spec));
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let v = json(&stdout(&o));
    let c = &v["closed_loop"];
    assert_eq!(c["authority"]["ok"], true, "{c}");
    assert!(
        c["decay"]["time_constant"].is_null() || c["decay"]["time_constant"].is_f64(),
        "{c}"
    );
    assert!(c["ripple_budget"]["ripple"].is_f64(), "{c}");
}

/// Rotors that lift the vehicle but not through the tilts it is allowed are not certified;
/// rotors that cannot lift it at all are refused at `vehicle.rotor_speed_max`.
#[test]
fn check_judges_the_thrust_the_rotors_have() {
    let dir = tempfile::tempdir().unwrap();
    let weak = write(
        dir.path(),
        "weak.toml",
        &set(&paper_spec(), "vehicle", "rotor_speed_max", "2200.0"),
    );
    let o = run(quadctl(&["check"]).arg(&weak));
    let out = stdout(&o);
    assert!(out.contains("reserve 0.98x, NOT ENOUGH"), "{out}");
    assert!(
        out.contains("the rotors cannot carry the certified envelope"),
        "{out}"
    );
    let text = set(&paper_spec(), "vehicle", "rotor_speed_max", "1.0");
    let line = text
        .lines()
        .position(|l| l.starts_with("rotor_speed_max"))
        .unwrap()
        + 1;
    let dead = write(dir.path(), "dead.toml", &text);
    for verb in [&["check"][..], &["fly", "--controllers", "mpc", "--spec"]] {
        let o = run(quadctl(verb).arg(&dead));
        assert_eq!(o.status.code(), Some(1), "{verb:?}: {}", stdout(&o));
        let err = stderr(&o);
        assert!(
            err.contains(&format!("dead.toml:{line}:")),
            "{verb:?}: {err}"
        );
        assert!(err.contains("vehicle.rotor_speed_max"), "{verb:?}: {err}");
        assert!(
            err.contains("is not more than its weight"),
            "{verb:?}: {err}"
        );
    }
}

/// A clean flight is not degraded, exits 0 and reports zero failures.
#[test]
fn a_clean_flight_reports_zero_failures_and_exits_0() {
    let dir = tempfile::tempdir().unwrap();
    let sc = hover_scenario(dir.path(), 0.3, "[0.0, 0.0, 2.0]");
    let o = run(quadctl(&["fly", "--controllers", "mpc", "--json", "--out"])
        .arg(dir.path().join("out"))
        .arg("--scenario")
        .arg(&sc));
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let v = json(&stdout(&o));
    let r = &v["runs"][0];
    assert_eq!(r["degraded"], false);
    assert_eq!(r["samples"], 30);
    assert_eq!(r["failed_solves"], 0);
    assert_eq!(r["invalid_measurements"], 0);
}

/// The sweep's CSV carries the counts and `degraded`; the sweep exits 3.
#[test]
fn a_degraded_sweep_says_so_in_the_csv_and_exits_3() {
    let dir = tempfile::tempdir().unwrap();
    let sc = hover_scenario(dir.path(), 0.2, "[2.0e5, 0.0, 2.0]");
    let out = dir.path().join("out");
    let o = run(
        quadctl(&["sweep", "--seeds", "1..3", "--controllers", "mpc", "--out"])
            .arg(&out)
            .arg("--scenario")
            .arg(&sc),
    );
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    let csv = std::fs::read_to_string(out.join("sweep.csv")).unwrap();
    // The sweep's line (a comment) comes before the header.
    let mut lines = csv.lines().filter(|l| !l.starts_with('#'));
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    for row in lines {
        let cells: Vec<&str> = row.split(',').collect();
        assert_eq!(cells[col("degraded")], "true", "{row}");
        assert_eq!(cells[col("invalid_measurements")], "20", "{row}");
    }
    assert!(stdout(&o).contains("degraded"), "{}", stdout(&o));
}

/// Bounds that exclude u = 0: every solve would fail; `check` refuses them at the key.
#[test]
fn check_refuses_bounds_that_exclude_hover() {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(repo("specs/paper-constrained.toml")).unwrap();
    let text = set(&text, "translation.constraints", "u_min", "[1.0, 1.0, 1.0]");
    let text = set(&text, "translation.constraints", "u_max", "[1.5, 1.5, 1.5]");
    let spec = write(dir.path(), "bounds.toml", &text);
    let o = run(quadctl(&["check"]).arg(&spec));
    assert_eq!(o.status.code(), Some(1), "{}", stdout(&o));
    let err = stderr(&o);
    let line = text.lines().position(|l| l.starts_with("u_min")).unwrap() + 1;
    assert!(
        err.contains(&format!("bounds.toml:{line}:")),
        "no line:col of u_min: {err}"
    );
    assert!(err.contains("translation.constraints.u_min[0]"), "{err}");
    assert!(err.contains("a bound < 0"), "{err}");
    // `fly` refuses it at the same place instead of flying every solve into failure.
    let sc = hover_scenario(dir.path(), 0.1, "[0.0, 0.0, 2.0]");
    let o = run(quadctl(&["fly", "--controllers", "mpc", "--spec"])
        .arg(&spec)
        .arg("--scenario")
        .arg(&sc)
        .arg("--out")
        .arg(dir.path().join("out")));
    assert_eq!(o.status.code(), Some(1), "{}", stdout(&o));
    assert!(
        stderr(&o).contains(&format!("bounds.toml:{line}:")),
        "{}",
        stderr(&o)
    );
}

/// `r = 1e300` and other absurd numbers: refused at the key's line:col with the way to change.
#[test]
fn check_refuses_absurd_numbers_and_says_which_way() {
    let dir = tempfile::tempdir().unwrap();
    let cases = [
        ("translation", "r", "1.0e300", "make it smaller"),
        ("", "sample_time", "1.0e-9", "make it larger"),
        ("vehicle", "mass", "1.0e7", "make it smaller"),
        ("vehicle", "lift_coefficient", "1.0e-30", "make it larger"),
        ("rotation", "q", "1.0e40", "make it smaller"),
    ];
    for (section, key, value, way) in cases {
        let text = set(&paper_spec(), section, key, value);
        let spec = write(dir.path(), "absurd.toml", &text);
        let o = run(quadctl(&["check"]).arg(&spec));
        assert_eq!(o.status.code(), Some(1), "{key} = {value}: {}", stdout(&o));
        let err = stderr(&o);
        let full = if section.is_empty() {
            key.to_string()
        } else {
            format!("{section}.{key}")
        };
        assert!(err.contains(&full), "{key}: {err}");
        assert!(err.contains(way), "{key} = {value}: {err}");
        assert!(err.contains("absurd.toml:"), "{err}");
    }
}

/// A top-level `sample_time` so large that the model's matrix exponential would overflow is
/// blamed as `sample_time`, at its own line, not as `translation.sample_time`.
#[test]
fn the_top_level_sample_time_is_blamed_as_itself() {
    let dir = tempfile::tempdir().unwrap();
    for value in ["1.0e300", "1.0e200"] {
        let text = set(&paper_spec(), "", "sample_time", value);
        let spec = write(dir.path(), "ts.toml", &text);
        let o = run(quadctl(&["check"]).arg(&spec));
        assert_eq!(o.status.code(), Some(1), "{value}: {}", stdout(&o));
        let err = stderr(&o);
        let at = format!("ts.toml:{}:", line_of(&text, "", "sample_time"));
        assert!(err.contains(&at), "{value}: no {at} in {err}");
        assert!(
            err.contains("`sample_time`") || err.contains(" sample_time:"),
            "{err}"
        );
        assert!(!err.contains("translation.sample_time"), "{value}: {err}");
        assert!(!err.contains("rotation.sample_time"), "{value}: {err}");
    }
}

/// `wind --airspeed 1e-160` used to write NaN; it is refused.
#[test]
fn wind_with_a_vanishing_airspeed_is_refused_not_nan() {
    let o = run(quadctl(&[
        "wind",
        "--airspeed",
        "1e-160",
        "--duration",
        "1",
    ]));
    assert_eq!(o.status.code(), Some(2), "{}", tail(&o.stdout));
    assert!(!stdout(&o).contains("NaN"));
    assert!(stderr(&o).contains("airspeed"), "{}", stderr(&o));
    let o = run(quadctl(&["wind", "--airspeed", "5", "--duration", "1"]));
    assert_eq!(o.status.code(), Some(0));
    assert!(!stdout(&o).contains("NaN"));
}

// ------------------------------------------------------------- replay previews

fn replay_line(preview_points: Option<usize>) -> String {
    replay_line_at(0.0, preview_points)
}

fn replay_line_at(t: f64, preview_points: Option<usize>) -> String {
    let preview = match preview_points {
        Some(n) => format!(", \"preview\": [{}]", vec!["[0.0, 0.0, 2.0]"; n].join(", ")),
        None => String::new(),
    };
    format!(
        "{{\"t\": {t:?}, \"p\": [0.0, 0.0, 2.0], \"v\": [0.0, 0.0, 0.0], \"eta\": [0.0, 0.0, 0.0], \"omega\": [0.0, 0.0, 0.0]{preview}}}\n"
    )
}

/// The answers of a replay's stdout, one JSON object per line.
fn answers(o: &Output) -> Vec<serde_json::Value> {
    stdout(o).lines().map(json).collect()
}

/// The paper's translational H_p.
const HP: usize = 150;

#[test]
fn replay_accepts_exactly_hp_plus_one_preview_points() {
    let dir = tempfile::tempdir().unwrap();
    let text: String = (0..3)
        .map(|k| replay_line_at(0.01 * k as f64, Some(HP + 1)))
        .collect();
    let input = write(dir.path(), "ok.jsonl", &text);
    let o = run(quadctl(&["replay", "--input"]).arg(&input));
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let out = stdout(&o);
    assert_eq!(out.lines().count(), 3);
    assert!(out.lines().all(|l| json(l)["status"] == "ok"), "{out}");
}

#[test]
fn replay_rejects_a_preview_of_another_length_naming_line_and_expectation() {
    let dir = tempfile::tempdir().unwrap();
    for n in [0, 1, HP, HP + 2, 1000] {
        let text = format!(
            "{}{}",
            replay_line(Some(HP + 1)),
            replay_line_at(0.01, Some(n))
        );
        let input = write(dir.path(), "bad.jsonl", &text);
        let o = run(quadctl(&["replay", "--input"]).arg(&input));
        assert_eq!(o.status.code(), Some(1), "n = {n}: {}", stdout(&o));
        let err = stderr(&o);
        assert!(err.contains("bad.jsonl:2:"), "n = {n}: {err}");
        assert!(
            err.contains(&format!("`preview` has {n} point")),
            "n = {n}: {err}"
        );
        assert!(err.contains("H_p + 1 = 151"), "n = {n}: {err}");
        // The good first line was replayed; the bad one was answered with its error.
        let a = answers(&o);
        assert_eq!(a.len(), 2, "n = {n}");
        assert_eq!(a[0]["status"], "ok", "n = {n}");
        assert_eq!(a[1]["line"], 2, "n = {n}");
        assert!(
            a[1]["error"].as_str().unwrap().contains("H_p + 1 = 151"),
            "n = {n}: {}",
            a[1]
        );
    }
}

#[test]
fn replay_reports_every_bad_line_with_one_position_each() {
    let dir = tempfile::tempdir().unwrap();
    let text = format!(
        "{}{{\"t\": 0.1, \"p\": [0.0, 0.0]}}\n{}not json\n{}",
        replay_line_at(0.0, None),
        replay_line_at(0.01, None),
        replay_line_at(0.02, Some(3))
    );
    let input = write(dir.path(), "many.jsonl", &text);
    let o = run(quadctl(&["replay", "--input"]).arg(&input));
    assert_eq!(o.status.code(), Some(1));
    let err = stderr(&o);
    for line in [2, 4, 5] {
        assert!(
            err.contains(&format!("many.jsonl:{line}:")),
            "{line}: {err}"
        );
    }
    assert!(err.contains("3 bad lines"), "{err}");
    // One position per report: no second "at line L column C" from the JSON parser.
    assert!(!err.contains(" at line "), "{err}");
    // One answer per line: the good lines replayed, each bad one an error naming its line.
    let a = answers(&o);
    assert_eq!(a.len(), 5, "{}", stdout(&o));
    for (i, r) in a.iter().enumerate() {
        assert_eq!(r["line"], i + 1, "{r}");
        let bad = [2, 4, 5].contains(&(i + 1));
        assert_eq!(r.get("error").is_some(), bad, "{r}");
        assert_eq!(r.get("w_cmd").is_some(), !bad, "{r}");
    }
}

#[test]
fn replay_help_says_hp_plus_one_points() {
    let o = run(quadctl(&["replay", "--help"]));
    let help = stdout(&o);
    assert!(help.contains("H_p + 1 points"), "{help}");
    assert!(!help.contains("(H_p points)"), "{help}");
}

/// A misspelt field (here `preveiw`) is refused at its column, not ignored: ignored, the
/// scenario's trajectory would fly instead of the recorded preview.
#[test]
fn replay_refuses_a_field_it_does_not_know() {
    let dir = tempfile::tempdir().unwrap();
    let good = replay_line(Some(HP + 1));
    let typo = replay_line_at(0.01, Some(HP + 1)).replace("\"preview\"", "\"preveiw\"");
    let input = write(dir.path(), "typo.jsonl", &format!("{good}{typo}"));
    let o = run(quadctl(&["replay", "--input"]).arg(&input));
    assert_eq!(o.status.code(), Some(1), "{}", stdout(&o));
    let err = stderr(&o);
    assert!(err.contains("typo.jsonl:2:"), "{err}");
    assert!(err.contains("unknown field `preveiw`"), "{err}");
    let a = answers(&o);
    assert_eq!(a.len(), 2, "{}", stdout(&o));
    assert_eq!(a[0]["status"], "ok", "the good line was replayed");
    assert!(
        a[1]["error"].as_str().unwrap().contains("preveiw"),
        "{}",
        a[1]
    );
}

/// A line longer than the cap is reported, not held in memory.
#[test]
fn replay_refuses_an_overlong_line() {
    let dir = tempfile::tempdir().unwrap();
    let long = format!("{{\"t\": 0.0, \"junk\": \"{}\"}}\n", "x".repeat(3 << 20));
    let input = write(dir.path(), "long.jsonl", &long);
    let o = run(quadctl(&["replay", "--input"]).arg(&input));
    assert_eq!(o.status.code(), Some(1));
    let err = stderr(&o);
    assert!(
        err.contains("long.jsonl:1:1: the line is longer than"),
        "{}",
        &err[..err.len().min(500)]
    );
    assert!(err.len() < 4000, "{} bytes of stderr", err.len());
}

// ------------------------------------------------------------- data lost or mixed

#[test]
fn generate_and_export_never_overwrite_the_input_spec() {
    let dir = tempfile::tempdir().unwrap();
    let spec = write(dir.path(), "spec.toml", &paper_spec());
    let link = dir.path().join("link.rs");
    std::os::unix::fs::symlink(&spec, &link).unwrap();
    for cmd in ["generate", "export"] {
        for out in [&spec, &link] {
            let o = run(quadctl(&[cmd]).arg(&spec).arg("-o").arg(out));
            assert_eq!(o.status.code(), Some(2), "{cmd} -o {}", out.display());
            assert!(stderr(&o).contains("is the input"), "{}", stderr(&o));
            assert_eq!(std::fs::read_to_string(&spec).unwrap(), paper_spec());
        }
    }
    // Another path is fine, and written whole.
    let out = dir.path().join("paper.rs");
    let o = run(quadctl(&["generate"]).arg(&spec).arg("-o").arg(&out));
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(std::fs::read_to_string(&out)
        .unwrap()
        .contains("pub fn controller"));
}

fn fly_into(out: &Path, sc: &Path, controllers: &str, extra: &[&str]) -> Output {
    run(quadctl(&["fly", "--json", "--controllers", controllers])
        .args(extra)
        .arg("--out")
        .arg(out)
        .arg("--scenario")
        .arg(sc))
}

fn manifest_files(out: &Path) -> Vec<String> {
    let m = json(&std::fs::read_to_string(out.join("manifest.json")).unwrap());
    m["files"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f["name"].as_str().unwrap().to_string())
        .collect()
}

/// A second run with fewer controllers leaves no file of the first beside its own, and the
/// manifest lists exactly the files of the last run.
#[test]
fn a_second_fly_into_the_same_folder_leaves_no_stale_files() {
    let dir = tempfile::tempdir().unwrap();
    let sc = hover_scenario(dir.path(), 0.2, "[0.0, 0.0, 2.0]");
    let out = dir.path().join("out");
    let o = fly_into(&out, &sc, "mpc,astsmdo", &[]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(out.join("mpc_astsmdo.csv").exists());
    assert!(out.join("fig9_adaptive_gains.svg").exists());
    let o = fly_into(&out, &sc, "mpc", &[]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(
        !out.join("mpc_astsmdo.csv").exists(),
        "stale CSV of the first run"
    );
    assert!(
        !out.join("fig9_adaptive_gains.svg").exists(),
        "stale figure"
    );
    let mut listed = manifest_files(&out);
    listed.push("manifest.json".into());
    listed.sort();
    let mut present: Vec<String> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    present.sort();
    assert_eq!(present, listed);
    let m = json(&std::fs::read_to_string(out.join("metrics.json")).unwrap());
    assert_eq!(m["runs"].as_array().unwrap().len(), 1);
}

/// A file in `--out` that no quadctl run wrote is not replaced without `--force`; a symbolic
/// link there is replaced, its target never written.
#[test]
fn fly_neither_clobbers_foreign_files_nor_follows_symlinks() {
    let dir = tempfile::tempdir().unwrap();
    let sc = hover_scenario(dir.path(), 0.2, "[0.0, 0.0, 2.0]");
    let out = dir.path().join("out");
    std::fs::create_dir(&out).unwrap();
    let precious = write(dir.path(), "precious.txt", "keep me\n");
    std::os::unix::fs::symlink(&precious, out.join("mpc.csv")).unwrap();
    let o = fly_into(&out, &sc, "mpc", &[]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("--force"), "{}", stderr(&o));
    assert_eq!(std::fs::read_to_string(&precious).unwrap(), "keep me\n");
    let o = fly_into(&out, &sc, "mpc", &["--force"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_eq!(std::fs::read_to_string(&precious).unwrap(), "keep me\n");
    let meta = std::fs::symlink_metadata(out.join("mpc.csv")).unwrap();
    assert!(
        meta.file_type().is_file(),
        "the link was replaced by the log"
    );
}

/// While a run holds the folder's lock a second run refuses, naming it; a lock left by a
/// process that is gone is taken over.
#[test]
fn a_second_fly_into_a_locked_folder_refuses() {
    let dir = tempfile::tempdir().unwrap();
    let sc = hover_scenario(dir.path(), 0.2, "[0.0, 0.0, 2.0]");
    let out = dir.path().join("out");
    std::fs::create_dir(&out).unwrap();
    // This test process is alive: its pid stands for a run in progress.
    write(&out, ".quadctl.lock", &format!("{}\n", std::process::id()));
    let o = fly_into(&out, &sc, "mpc", &[]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let err = stderr(&o);
    assert!(err.contains("in use by another quadctl run"), "{err}");
    assert!(
        err.contains(&format!("pid {}", std::process::id())),
        "{err}"
    );
    assert!(!out.join("mpc.csv").exists());
    // A pid that cannot be running.
    write(&out, ".quadctl.lock", "4294967295\n");
    let o = fly_into(&out, &sc, "mpc", &[]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(!out.join(".quadctl.lock").exists(), "the lock is released");
}

/// Two runs started together into one folder, each long enough (four controllers, 30 s) that
/// they overlap: exactly one writes, the other refuses naming the lock; the folder holds one
/// complete run.
#[test]
fn two_concurrent_flies_do_not_interleave() {
    let dir = tempfile::tempdir().unwrap();
    let sc = hover_scenario(dir.path(), 30.0, "[0.0, 0.0, 2.0]");
    let out = dir.path().join("out");
    let spawn = || {
        quadctl(&[
            "fly",
            "--json",
            "--controllers",
            "mpc,smdo,stsmdo,astsmdo",
            "--out",
        ])
        .arg(&out)
        .arg("--scenario")
        .arg(&sc)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
    };
    let (a, b) = (spawn(), spawn());
    let (a, b) = (a.wait_with_output().unwrap(), b.wait_with_output().unwrap());
    let codes = [a.status.code(), b.status.code()];
    assert_eq!(
        codes.iter().filter(|c| **c == Some(0)).count(),
        1,
        "exactly one run may write the folder: {codes:?}\n{}\n{}",
        stderr(&a),
        stderr(&b)
    );
    let refused = if a.status.code() == Some(0) { &b } else { &a };
    assert_eq!(refused.status.code(), Some(1), "{}", stderr(refused));
    assert!(
        stderr(refused).contains("in use by another quadctl run"),
        "{}",
        stderr(refused)
    );
    for name in ["mpc.csv", "mpc_astsmdo.csv"] {
        let csv = std::fs::read_to_string(out.join(name)).unwrap();
        assert_eq!(
            csv.lines().count(),
            3001,
            "{name}: one header and 3000 samples"
        );
    }
}

/// A second run replaces the first run's files by rename, never rewrites them in place: a hard
/// link to the first run's files (what a reader holding them open sees) still reads them whole.
#[test]
fn fly_replaces_its_files_whole_never_in_place() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let sc = hover_scenario(dir.path(), 0.2, "[0.0, 0.0, 2.0]");
    let o = fly_into(&out, &sc, "mpc", &[]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let mut held = Vec::new();
    for name in ["mpc.csv", "metrics.json"] {
        let link = dir.path().join(format!("held-{name}"));
        std::fs::hard_link(out.join(name), &link).unwrap();
        held.push((name, link, std::fs::read_to_string(out.join(name)).unwrap()));
    }
    let sc = hover_scenario(dir.path(), 0.3, "[0.0, 0.0, 2.0]");
    let o = fly_into(&out, &sc, "mpc", &[]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    for (name, link, first) in held {
        assert_eq!(
            std::fs::read_to_string(&link).unwrap(),
            first,
            "{name} was rewritten in place"
        );
        assert_ne!(
            std::fs::read_to_string(out.join(name)).unwrap(),
            first,
            "{name}"
        );
    }
    let csv = std::fs::read_to_string(out.join("mpc.csv")).unwrap();
    assert_eq!(csv.lines().count(), 31, "one header and 30 samples");
}

/// `wind -o F` killed mid-way leaves F as it was (the rows go to a temporary file first).
#[test]
fn a_killed_wind_leaves_the_old_output_whole() {
    let dir = tempfile::tempdir().unwrap();
    // An earlier output (anyone else's file is refused without --force).
    let f = write(dir.path(), "gusts.csv", "t,u,v,w\nold\n");
    let mut child = quadctl(&["wind", "--duration", "5e4", "--dt", "0.001", "-o"])
        .arg(&f)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    std::thread::sleep(Duration::from_millis(700));
    child.kill().unwrap();
    child.wait().unwrap();
    assert_eq!(std::fs::read_to_string(&f).unwrap(), "t,u,v,w\nold\n");
    // Finished, it is replaced whole.
    let o = run(quadctl(&["wind", "--duration", "1", "--dt", "0.5", "-o"]).arg(&f));
    assert_eq!(o.status.code(), Some(0));
    let text = std::fs::read_to_string(&f).unwrap();
    assert!(
        text.starts_with("t,u,v,w\n") && text.lines().count() == 4,
        "{text}"
    );
    // The killed run's temporary file is the only other file; the next run of that pid would
    // replace it, and it is hidden.
    let others: Vec<String> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n != "gusts.csv")
        .collect();
    assert!(
        others
            .iter()
            .all(|n| n.starts_with(".gusts.csv.") && n.ends_with(".tmp")),
        "{others:?}"
    );
}

#[test]
fn a_dangling_symlink_as_out_is_named_as_such() {
    let dir = tempfile::tempdir().unwrap();
    let sc = hover_scenario(dir.path(), 0.1, "[0.0, 0.0, 2.0]");
    let out = dir.path().join("out");
    std::os::unix::fs::symlink(dir.path().join("nowhere"), &out).unwrap();
    let o = fly_into(&out, &sc, "mpc", &[]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let err = stderr(&o);
    assert!(err.contains("dangling symbolic link"), "{err}");
    assert!(!err.contains("File exists"), "{err}");
}

// ------------------------------------------------------------- unbounded inputs

#[test]
fn check_of_a_special_file_neither_reads_forever_nor_blocks() {
    let o = run_limited(quadctl(&["check", "/dev/zero"]), Duration::from_secs(20));
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("not a regular file"), "{}", stderr(&o));
    let dir = tempfile::tempdir().unwrap();
    let fifo = dir.path().join("fifo");
    let made = Command::new("mkfifo").arg(&fifo).status();
    if made.is_ok_and(|s| s.success()) {
        let o = run_limited(quadctl(&["check"]).arg(&fifo), Duration::from_secs(20));
        assert_eq!(o.status.code(), Some(1));
        assert!(stderr(&o).contains("not a regular file"), "{}", stderr(&o));
        let o = run_limited(
            quadctl(&["fly", "--scenario"]).arg(&fifo),
            Duration::from_secs(20),
        );
        assert_eq!(o.status.code(), Some(1));
    }
}

#[test]
fn a_spec_over_the_size_cap_is_refused_unread() {
    let dir = tempfile::tempdir().unwrap();
    let big = format!("{}\n# {}\n", paper_spec(), "x".repeat(2 << 20));
    let spec = write(dir.path(), "big.toml", &big);
    let o = run(quadctl(&["check"]).arg(&spec));
    assert_eq!(o.status.code(), Some(1));
    let err = stderr(&o);
    assert!(err.contains("more than the 1048576 bytes"), "{err}");
}

/// 20,000 unknown keys: the errors shown are capped, the rest counted, and it ends promptly.
#[test]
fn many_unknown_keys_are_capped_and_linear() {
    let dir = tempfile::tempdir().unwrap();
    let mut text = paper_spec();
    for k in 0..20_000 {
        text.push_str(&format!("unknown_{k} = 1\n"));
    }
    // The keys land in the last table of the file; either way they are unknown.
    let spec = write(dir.path(), "keys.toml", &text);
    let o = run_limited(quadctl(&["check"]).arg(&spec), Duration::from_secs(60));
    assert_eq!(o.status.code(), Some(1));
    let err = stderr(&o);
    assert_eq!(
        err.matches("\nerror: ").count() + usize::from(err.starts_with("error: ")),
        102,
        "100 shown, the note, the summary"
    );
    assert!(
        err.contains("19900 more from here on"),
        "{}",
        &err[err.len().saturating_sub(800)..]
    );
}

/// A long line is cut around the error in the caret view.
#[test]
fn a_long_line_does_not_flood_stderr() {
    let dir = tempfile::tempdir().unwrap();
    let text = set(
        &paper_spec(),
        "translation",
        "q",
        &format!("[1.0, 1.0, \"{}\"]", "y".repeat(500_000)),
    );
    let spec = write(dir.path(), "wide.toml", &text);
    let o = run(quadctl(&["check"]).arg(&spec));
    assert_eq!(o.status.code(), Some(1));
    let err = stderr(&o);
    assert!(err.len() < 20_000, "{} bytes of stderr", err.len());
    assert!(err.contains('…'), "{err}");
}

/// A duration whose logs would need far more memory than the limit is refused up front.
#[test]
fn a_flight_too_long_to_log_is_refused_with_the_estimate() {
    let dir = tempfile::tempdir().unwrap();
    let sc = hover_scenario(dir.path(), 1.0e6, "[0.0, 0.0, 2.0]");
    let o = run_limited(
        quadctl(&["fly", "--out"])
            .arg(dir.path().join("out"))
            .arg("--scenario")
            .arg(&sc),
        Duration::from_secs(20),
    );
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let err = stderr(&o);
    assert!(err.contains("GB"), "{err}");
    assert!(err.contains("shorten `duration`"), "{err}");
    assert!(
        !dir.path().join("out").exists(),
        "refused before anything was written"
    );
}

// ------------------------------------------------------------- words

#[test]
fn a_non_utf8_spec_exits_1_everywhere_without_mentioning_json() {
    let dir = tempfile::tempdir().unwrap();
    let spec = dir.path().join("latin1.toml");
    std::fs::File::create(&spec)
        .unwrap()
        .write_all(b"name = \"caf\xe9\"\n")
        .unwrap();
    for args in [vec!["check"], vec!["generate"], vec!["export"]] {
        let o = run(quadctl(&args).arg(&spec));
        assert_eq!(o.status.code(), Some(1), "{args:?}: {}", stderr(&o));
        let err = stderr(&o);
        assert!(err.contains("not UTF-8"), "{err}");
        assert!(!err.contains("JSON"), "{err}");
    }
    let o = run(quadctl(&["fly", "--spec"]).arg(&spec));
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
}

/// A design error names the key's line and column and says which way to go.
#[test]
fn design_errors_have_a_position_and_a_direction() {
    let dir = tempfile::tempdir().unwrap();
    // One penalised sample (H_w = H_p): H's smallest eigenvalue is r, cond(H) ≈ 5e13.
    let text = set(&paper_spec(), "rotation", "r", "1.0e-14");
    let text = set(&text, "rotation", "hw", "10");
    let spec = write(dir.path(), "ill.toml", &text);
    let o = run(quadctl(&["check"]).arg(&spec));
    assert_eq!(o.status.code(), Some(1), "{}", stdout(&o));
    let err = stderr(&o);
    let line = text
        .lines()
        .position(|l| l.starts_with("[rotation]"))
        .unwrap()
        + 1;
    assert!(err.contains(&format!("ill.toml:{line}:")), "{err}");
    assert!(err.contains("make `rotation.r` larger"), "{err}");
    assert!(!err.contains("make `rotation.r` positive"), "{err}");
}

/// The 1-based line of `key =` in `[section]` of `text`.
fn line_of(text: &str, section: &str, key: &str) -> usize {
    let mut in_section = section.is_empty();
    for (i, line) in text.lines().enumerate() {
        let t = line.trim_start();
        if t.starts_with('[') {
            in_section = t.starts_with(&format!("[{section}]"));
        } else if in_section
            && (t.starts_with(&format!("{key} ")) || t.starts_with(&format!("{key}=")))
        {
            return i + 1;
        }
    }
    panic!("no `{key}` in [{section}]")
}

/// `fly`, `replay` and `sweep` of a spec whose design `check` refuses: refused too, with either
/// implementation, at the same line:col and direction as `check`, before anything is written.
#[test]
fn fly_replay_and_sweep_give_design_errors_a_position() {
    let dir = tempfile::tempdir().unwrap();
    let text = set(&paper_spec(), "rotation", "r", "1.0e-14");
    let text = set(&text, "rotation", "hw", "10");
    let spec = write(dir.path(), "ill.toml", &text);
    let line = text
        .lines()
        .position(|l| l.starts_with("[rotation]"))
        .unwrap()
        + 1;
    let sc = hover_scenario(dir.path(), 0.1, "[0.0, 0.0, 2.0]");
    let input = write(dir.path(), "in.jsonl", &replay_line(Some(HP + 1)));
    let out = dir.path().join("out");
    for imp in ["generated", "reference"] {
        let runs = [
            run(
                quadctl(&["fly", "--controllers", "mpc", "--impl", imp, "--spec"])
                    .arg(&spec)
                    .arg("--scenario")
                    .arg(&sc)
                    .arg("--out")
                    .arg(&out),
            ),
            run(quadctl(&["replay", "--impl", imp, "--spec"])
                .arg(&spec)
                .arg("--input")
                .arg(&input)),
            run(quadctl(&[
                "sweep",
                "--seeds",
                "1",
                "--controllers",
                "mpc",
                "--impl",
                imp,
                "--spec",
            ])
            .arg(&spec)
            .arg("--scenario")
            .arg(&sc)
            .arg("--out")
            .arg(&out)),
        ];
        for (cmd, o) in ["fly", "replay", "sweep"].iter().zip(runs) {
            let err = stderr(&o);
            assert_eq!(o.status.code(), Some(1), "{cmd} --impl {imp}: {err}");
            assert!(
                err.contains(&format!("ill.toml:{line}:")),
                "{cmd} --impl {imp}: {err}"
            );
            assert!(
                err.contains("make `rotation.r` larger"),
                "{cmd} --impl {imp}: {err}"
            );
            assert!(stdout(&o).is_empty(), "{cmd} --impl {imp}: {}", stdout(&o));
            assert!(!out.exists(), "{cmd} --impl {imp} wrote `--out`");
        }
    }
}

/// A spec `check` refuses as implausible is refused by `fly`, `replay` and `sweep` at the
/// value's line:col.
#[test]
fn fly_replay_and_sweep_refuse_implausible_specs_at_the_key() {
    let dir = tempfile::tempdir().unwrap();
    let text = set(&paper_spec(), "translation", "r", "1.0e300");
    let spec = write(dir.path(), "absurd.toml", &text);
    let at = format!("absurd.toml:{}:", line_of(&text, "translation", "r"));
    let sc = hover_scenario(dir.path(), 0.1, "[0.0, 0.0, 2.0]");
    let input = write(dir.path(), "in.jsonl", &replay_line(Some(HP + 1)));
    let out = dir.path().join("out");
    let runs = [
        run(quadctl(&["fly", "--controllers", "mpc", "--spec"])
            .arg(&spec)
            .arg("--scenario")
            .arg(&sc)
            .arg("--out")
            .arg(&out)),
        run(quadctl(&["replay", "--spec"])
            .arg(&spec)
            .arg("--input")
            .arg(&input)),
        run(
            quadctl(&["sweep", "--seeds", "1", "--controllers", "mpc", "--spec"])
                .arg(&spec)
                .arg("--scenario")
                .arg(&sc)
                .arg("--out")
                .arg(&out),
        ),
    ];
    for (cmd, o) in ["fly", "replay", "sweep"].iter().zip(runs) {
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(1), "{cmd}: {err}");
        assert!(err.contains(&at), "{cmd}: no {at} in {err}");
        assert!(err.contains("make it smaller"), "{cmd}: {err}");
        assert!(!out.exists(), "{cmd} wrote `--out`");
    }
}

#[test]
fn one_log_is_one_csv_log() {
    let dir = tempfile::tempdir().unwrap();
    let sc = hover_scenario(dir.path(), 0.1, "[0.0, 0.0, 2.0]");
    let o = run(quadctl(&["fly", "--controllers", "mpc", "--out"])
        .arg(dir.path().join("out"))
        .arg("--scenario")
        .arg(&sc));
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let text = stdout(&o);
    assert!(text.contains("wrote 1 CSV log,"), "{text}");
    assert!(!text.contains("1 CSV logs"), "{text}");
}

#[test]
fn a_negative_mass_variation_is_a_value_not_a_flag() {
    let dir = tempfile::tempdir().unwrap();
    let sc = hover_scenario(dir.path(), 0.1, "[0.0, 0.0, 2.0]");
    let o = run(quadctl(&[
        "sweep",
        "--seeds",
        "1",
        "--controllers",
        "mpc",
        "--mass-steps",
        "2",
        "--mass-variation",
        "-2..0",
        "--out",
    ])
    .arg(dir.path().join("out"))
    .arg("--scenario")
    .arg(&sc));
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(stdout(&o).contains("[-2.0, 0.0]"), "{}", stdout(&o));
}

/// A tiny `duration` below `dt` is quoted as written, not printed with hundreds of digits.
#[test]
fn a_tiny_duration_is_quoted_as_written() {
    let dir = tempfile::tempdir().unwrap();
    let sc = hover_scenario(dir.path(), 1.0e-300, "[0.0, 0.0, 2.0]");
    let o = run(quadctl(&["fly", "--controllers", "mpc", "--out"])
        .arg(dir.path().join("out"))
        .arg("--scenario")
        .arg(&sc));
    assert_eq!(o.status.code(), Some(1), "{}", stdout(&o));
    let err = stderr(&o);
    assert!(err.contains("(duration = 1e-300)"), "{err}");
    assert!(!err.contains(&"0".repeat(50)), "{err}");
}

#[test]
fn huge_numbers_are_printed_in_exponent_form() {
    let dir = tempfile::tempdir().unwrap();
    let sc = hover_scenario(dir.path(), 0.1, "[0.0, 0.0, 2.0]");
    let o = run(quadctl(&[
        "sweep",
        "--seeds",
        "1",
        "--controllers",
        "mpc",
        "--mass-steps",
        "2",
        "--mass-variation",
        "0..1e300",
        "--out",
    ])
    .arg(dir.path().join("out"))
    .arg("--scenario")
    .arg(&sc));
    // Refused (more than 10x the vehicle), and said in exponent form.
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let text = format!("{}{}", stdout(&o), stderr(&o));
    assert!(!text.contains(&"0".repeat(50)), "{text}");
    assert!(stderr(&o).contains("1e300"), "{text}");
}

/// `wind -o` replaces its own earlier output, not anyone else's file (unless `--force`).
#[test]
fn wind_refuses_to_replace_a_file_it_did_not_write() {
    let dir = tempfile::tempdir().unwrap();
    let f = write(dir.path(), "notes.txt", "my notes\n");
    let o = run(quadctl(&["wind", "--duration", "1", "--dt", "0.5", "-o"]).arg(&f));
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("is not an earlier `quadctl wind` output"),
        "{}",
        stderr(&o)
    );
    assert_eq!(std::fs::read_to_string(&f).unwrap(), "my notes\n");
    let o = run(quadctl(&["wind", "--duration", "1", "--dt", "0.5", "--force", "-o"]).arg(&f));
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(std::fs::read_to_string(&f)
        .unwrap()
        .starts_with("t,u,v,w\n"));
}

/// A stderr that cannot be written (`2>/dev/full`) loses the diagnostics, never the exit code:
/// an invalid scenario still exits 1, a missing file 2, a replay with bad lines 1, and a run
/// that writes notes and warnings 0, never an abort (134).
#[test]
fn an_unwritable_stderr_keeps_the_documented_exit_codes() {
    let full = Path::new("/dev/full");
    if !full.exists() {
        eprintln!("no /dev/full here: this test checks nothing");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let bad = write(
        dir.path(),
        "bad.toml",
        "name = \"b\"\nduration = 0.5\nnot_a_key = 1\n[trajectory]\nkind = \"hover\"\npoint = [0, 0, 1]\n",
    );
    let lines = write(dir.path(), "bad.jsonl", "{\"t\": 0}\nnot json\n");
    let short = hover_scenario(dir.path(), 0.2, "[0.0, 0.0, 1.0]");
    let out = dir.path().join("out");
    let cases: Vec<(Vec<std::ffi::OsString>, i32)> = vec![
        (
            vec!["fly".into(), "--scenario".into(), bad.clone().into()],
            1,
        ),
        (
            vec!["fly".into(), "--scenario".into(), "missing/x.toml".into()],
            2,
        ),
        (
            vec!["replay".into(), "--input".into(), lines.clone().into()],
            1,
        ),
        (
            vec![
                "fly".into(),
                "--controllers".into(),
                "mpc".into(),
                "--scenario".into(),
                short.clone().into(),
                "--out".into(),
                out.clone().into(),
            ],
            0,
        ),
    ];
    for (args, code) in cases {
        let mut cmd = Command::new(bin());
        cmd.args(&args)
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(std::fs::OpenOptions::new().write(true).open(full).unwrap());
        let status = cmd.status().unwrap();
        assert_eq!(status.code(), Some(code), "{args:?}: {status:?}");
    }
}

/// A replay whose every yaw set-point is one no heading could be (1e7 rad) is degraded by its
/// untrusted previews, and says so with their count: not as invalid measurements or failed
/// solves, and not as the safe command (roll and pitch stay controlled).
#[test]
fn a_degraded_replay_names_its_actual_causes() {
    let dir = tempfile::tempdir().unwrap();
    let mut text = String::new();
    for k in 0..20 {
        let preview = vec!["[0.0, 0.0, 2.0, 1e7]"; 151].join(", ");
        text.push_str(&format!(
            "{{\"t\": {:?}, \"p\": [0.0, 0.0, 2.0], \"v\": [0.0, 0.0, 0.0], \"eta\": [0.0, 0.0, 0.0], \"omega\": [0.0, 0.0, 0.0], \"preview\": [{preview}]}}\n",
            k as f64 * 0.01
        ));
    }
    let input = write(dir.path(), "yaw.jsonl", &text);
    let o = run(quadctl(&["replay", "--input"]).arg(&input));
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    let err = stderr(&o);
    assert!(
        err.contains("20 of 20 replayed samples failed") && err.contains("20 untrusted previews"),
        "{err}"
    );
    assert!(
        !err.contains("invalid measurement")
            && !err.contains("failed solve")
            && !err.contains("safe fallback"),
        "{err}"
    );
}

/// A vehicle whose rotor allocation needs unbounded forces (rotors 1e-301 m from the centre):
/// `check` never prints `inf` or a 300-digit number, and its text and JSON agree that the
/// observer simulation diverges. (Should such positions be refused at their key, that is
/// checked instead.)
#[test]
fn check_says_unbounded_ripple_in_words_and_agrees_with_its_json() {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(repo("specs/hummingbird.toml")).unwrap();
    assert!(text.contains("layout = \"x\"\n"));
    let mut text = text.replacen("layout = \"x\"\n", "", 1);
    for (x, y, spin) in [(1, 1, "cw"), (1, -1, "ccw"), (-1, -1, "cw"), (-1, 1, "ccw")] {
        text.push_str(&format!(
            "\n[[vehicle.rotor]]\nposition = [{x}.2e-301, {y}.2e-301]\nspin = \"{spin}\"\n"
        ));
    }
    let spec = write(dir.path(), "tiny.toml", &text);
    let o = run(quadctl(&["check"]).arg(&spec));
    let all = format!("{}{}", stdout(&o), stderr(&o));
    if o.status.code() == Some(1) {
        assert!(all.contains("vehicle.rotor"), "{all}");
        return;
    }
    assert!(!all.contains(" inf ") && !has_long_number(&all), "{all}");
    let o = run(quadctl(&["check", "--json"]).arg(&spec));
    let j = json(&stdout(&o));
    let observer = &j["closed_loop"]["observer"];
    let simulated = &observer["simulated"];
    assert!(simulated["ripple"].is_null(), "{observer}");
    assert_eq!(simulated["diverged"], true, "{observer}");
    let prediction = observer["describing_function"]["prediction"]
        .as_str()
        .unwrap_or("");
    assert!(!has_long_number(prediction), "{prediction}");
}

/// Whether `text` holds a number of 30 or more digits in a row (a 300-digit positional float).
fn has_long_number(text: &str) -> bool {
    text.split(|c: char| !c.is_ascii_digit())
        .any(|run| run.len() >= 30)
}

/// The divergence warning of a flight that leaves at once (a circle at 1e300 rad/s) prints the
/// error in exponent form, not as 300 digits.
#[test]
fn the_divergence_warning_prints_huge_errors_in_exponent_form() {
    let dir = tempfile::tempdir().unwrap();
    let spec = repo("specs/hummingbird.toml");
    let sc = write(
        dir.path(),
        "rate.toml",
        &format!(
            "name = \"r\"\nduration = 0.1\n[plant]\nfrom_spec = {:?}\n[trajectory]\nkind = \"circle\"\nradius = 1.5\nheight = 1.0\nrate = -1e300\n",
            spec.display().to_string()
        ),
    );
    let spec = spec.display().to_string();
    let o = fly_into(&dir.path().join("out"), &sc, "mpc", &["--spec", &spec]);
    let err = stderr(&o);
    assert!(err.contains("DIVERGED"), "{err}");
    assert!(!has_long_number(&err), "{err}");
}
