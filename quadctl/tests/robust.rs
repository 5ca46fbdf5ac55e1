//! `specs/robust.toml` meets what it was tuned for, flown through the CLI by its compiled-in
//! generated controllers: certified by `check` (its observer's ripple included) at 3 samples
//! of delay, ripple ≤ 0.2 N for every controller on the paper scenario, ASTSMDO's IAE no
//! worse than the paper's over five seeds with a fifth of its ripple, and no divergence of any
//! controller over 4–10 kg truth mass, without and with 3 samples of delay.

use std::path::{Path, PathBuf};

use assert_cmd::Command;
use serde_json::Value;

fn quadctl() -> Command {
    Command::cargo_bin("quadctl").expect("the quadctl binary is built")
}

fn repo(path: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..").join(path)
}

fn json(bytes: &[u8]) -> Value {
    serde_json::from_slice(bytes)
        .unwrap_or_else(|e| panic!("not JSON ({e}): {}", String::from_utf8_lossy(bytes)))
}

/// Run `cmd`, require success (its stderr otherwise) and parse its stdout as JSON.
fn success_json(cmd: &mut Command) -> Value {
    let out = cmd.output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    json(&out.stdout)
}

/// The paper's ASTSMDO over seeds 1–5 (docs/paper.md): ISE, IAE and rotor ripple (N).
const PAPER_ASTSMDO_ISE: f64 = 0.0253;
const PAPER_ASTSMDO_IAE: f64 = 0.673;
const PAPER_ASTSMDO_RIPPLE: f64 = 0.835;

#[test]
fn check_certifies_it() {
    let v = success_json(
        quadctl()
            .args(["check", "--json"])
            .arg(repo("specs/robust.toml")),
    );
    assert_eq!(v["valid"], true);
    let c = &v["closed_loop"];
    assert_eq!(c["stable"], true, "{c}");
    assert_eq!(c["certified"], true, "{c}");
    assert_eq!(c["certified_mass"], serde_json::json!([4.0, 10.0]));
    assert_eq!(c["certified_delay"], 3);
    assert!(c["delay_margin"].as_i64().unwrap() >= 3, "{c}");
    assert!(c["stable_mass"][0].as_f64().unwrap() <= 4.0, "{c}");
}

#[test]
fn every_controller_flies_the_paper_scenario_with_little_ripple() {
    let dir = tempfile::tempdir().unwrap();
    let v = success_json(
        quadctl()
            .args(["fly", "--json", "--spec"])
            .arg(repo("specs/robust.toml"))
            .arg("--out")
            .arg(dir.path()),
    );
    let runs = v["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 4);
    for r in runs {
        assert_eq!(r["impl"], "generated", "{r}");
        assert_eq!(r["diverged"], false, "{r}");
        let ripple = r["ripple"].as_f64().unwrap();
        assert!(ripple <= 0.2, "{}: ripple {ripple} N", r["controller"]);
    }
}

/// Mean of column `key` over the rows of `csv` whose `controller` is `controller`, and the
/// number of those rows that diverged.
fn column(csv: &str, controller: &str, key: &str) -> (f64, usize, usize) {
    // Comment lines (the sweep's parameters) come before the header.
    let mut lines = csv.lines().filter(|l| !l.starts_with('#'));
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let at = |k: &str| header.iter().position(|h| *h == k).unwrap();
    let (c, k, d) = (at("controller"), at(key), at("diverged"));
    let (mut sum, mut n, mut diverged) = (0.0, 0, 0);
    for line in lines {
        let f: Vec<&str> = line.split(',').collect();
        if f[c] != controller {
            continue;
        }
        n += 1;
        if f[d] == "true" {
            diverged += 1;
            continue;
        }
        sum += f[k].parse::<f64>().unwrap();
    }
    (sum / n.max(1) as f64, n, diverged)
}

/// The ASTSMDO setting that keeps its ripple within budget at 3 samples of delay gives up some
/// ISE for it: IAE no worse than the paper's, ripple a fifth of it at most, and ISE within
/// 1.5× of the paper's (docs/fit-to-fly.md has the figures).
#[test]
fn astsmdo_tracks_like_the_papers_with_a_fifth_of_its_ripple_over_five_seeds() {
    let dir = tempfile::tempdir().unwrap();
    quadctl()
        .args([
            "sweep",
            "--seeds",
            "1..6",
            "--controllers",
            "astsmdo",
            "--spec",
        ])
        .arg(repo("specs/robust.toml"))
        .arg("--out")
        .arg(dir.path())
        .assert()
        .success();
    let csv = std::fs::read_to_string(dir.path().join("sweep.csv")).unwrap();
    let (ise, n, diverged) = column(&csv, "mpc+astsmdo", "ise");
    let (iae, _, _) = column(&csv, "mpc+astsmdo", "iae");
    let (ripple, _, _) = column(&csv, "mpc+astsmdo", "ripple");
    assert_eq!((n, diverged), (5, 0));
    assert!(iae <= PAPER_ASTSMDO_IAE, "IAE {iae}");
    assert!(ripple <= PAPER_ASTSMDO_RIPPLE / 5.0, "ripple {ripple}");
    assert!(ise <= 1.5 * PAPER_ASTSMDO_ISE, "ISE {ise}");
}

#[test]
fn nothing_diverges_over_the_certified_masses_with_or_without_delay() {
    let dir = tempfile::tempdir().unwrap();
    let delayed = quadctl_spec::PAPER_SCENARIO
        .replace("# [faults]", "[faults]")
        .replace("# delay_samples = 0", "delay_samples = 3");
    assert!(
        delayed.contains("\ndelay_samples = 3"),
        "the scenario's faults example moved"
    );
    let delayed_path = dir.path().join("delayed.toml");
    std::fs::write(&delayed_path, delayed).unwrap();
    for (name, scenario) in [
        ("nominal", repo("specs/scenarios/paper.toml")),
        ("delayed", delayed_path.clone()),
    ] {
        let out = dir.path().join(name);
        // Δm from −1 to 5 kg: truth 4, 5, …, 10 kg.
        quadctl()
            .args([
                "sweep",
                "--seeds",
                "1",
                "--mass-variation=-1..5",
                "--mass-steps",
                "7",
            ])
            .arg("--spec")
            .arg(repo("specs/robust.toml"))
            .arg("--scenario")
            .arg(&scenario)
            .arg("--out")
            .arg(&out)
            .assert()
            .success();
        let csv = std::fs::read_to_string(out.join("sweep.csv")).unwrap();
        for c in ["mpc", "mpc+smdo", "mpc+stsmdo", "mpc+astsmdo"] {
            let (_, n, diverged) = column(&csv, c, "ise");
            assert_eq!((n, diverged), (7, 0), "{name}: {c}");
        }
    }
}
