//! A hexarotor (`specs/hexarotor.toml`) through the command line: `fly` logs and tabulates six
//! rotors, `replay` answers with six commands, `sweep` shards merge back byte for byte with the
//! rotors past the fourth as the last columns, and `merge` refuses to mix rotor counts.

mod common;

use std::path::{Path, PathBuf};

use common::{quadctl, repo, run, stderr, stdout};

/// The hexarotor's circle (rotor 2 weakened at 8 s) cut to `seconds`, its spec by absolute path.
fn scenario(dir: &Path, seconds: f64) -> PathBuf {
    let text = std::fs::read_to_string(repo("specs/scenarios/hexarotor-circle.toml")).unwrap();
    let spec = repo("specs/hexarotor.toml");
    let text = text
        .replace("duration = 15.0", &format!("duration = {seconds:?}"))
        .replace(
            "\"../hexarotor.toml\"",
            &format!("{:?}", spec.display().to_string()),
        )
        .replace("time = 8.0", "time = 0.5");
    assert!(text.contains(&format!("duration = {seconds:?}")) && text.contains("time = 0.5"));
    let path = dir.join("hex.toml");
    std::fs::write(&path, text).unwrap();
    path
}

fn spec() -> String {
    repo("specs/hexarotor.toml").display().to_string()
}

#[test]
fn fly_logs_and_tabulates_six_rotors() {
    let dir = tempfile::tempdir().unwrap();
    let sc = scenario(dir.path(), 2.0);
    let out = dir.path().join("out");
    let o = run(
        quadctl(&["fly", "--spec", &spec(), "--controllers", "mpc,astsmdo"])
            .arg("--scenario")
            .arg(&sc)
            .arg("--out")
            .arg(&out),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    let table4 = &text[text.find("Table 4").expect("Table 4")..];
    assert!(table4.lines().nth(1).unwrap().contains(" f6 "), "{table4}");

    let log = std::fs::read_to_string(out.join("mpc_astsmdo.csv")).unwrap();
    let header: Vec<&str> = log.lines().next().unwrap().split(',').collect();
    for name in ["w6", "w6_cmd", "f6"] {
        assert!(header.contains(&name), "{name} in {header:?}");
    }
    assert!(!header.contains(&"w7"));
    assert!(log.lines().all(|l| l.split(',').count() == header.len()));

    let metrics: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("metrics.json")).unwrap()).unwrap();
    for r in metrics["runs"].as_array().unwrap() {
        let f = common::rotor_integrals(r);
        assert_eq!(f.len(), 6);
        // Rotor 2 lost 30 % of its thrust at 0.5 s: its integral is the smallest.
        assert!(f.iter().all(|x| *x >= f[1]), "{f:?}");
    }
}

#[test]
fn replay_answers_with_six_rotor_commands() {
    let dir = tempfile::tempdir().unwrap();
    let sc = scenario(dir.path(), 2.0);
    let input = dir.path().join("in.jsonl");
    let line = r#"{"t": 0.0, "p": [0.0, 1.5, 1.0], "v": [2.356, 0.0, 0.0], "eta": [0.0, 0.0, 0.0], "omega": [0.0, 0.0, 0.0]}"#;
    std::fs::write(&input, format!("{line}\n")).unwrap();
    let o = run(quadctl(&["replay", "--spec", &spec()])
        .arg("--scenario")
        .arg(&sc)
        .arg("--input")
        .arg(&input));
    assert!(o.status.success(), "{}", stderr(&o));
    let answer: serde_json::Value = serde_json::from_str(stdout(&o).trim()).unwrap();
    let w = answer["w_cmd"].as_array().expect("w_cmd");
    assert_eq!(w.len(), 6, "{answer}");
    assert!(w.iter().all(|x| x.as_f64().unwrap() > 0.0), "{answer}");
    assert_eq!(answer["status"], "ok");
}

/// A 2-seed sweep of MPC and MPC+ASTSMDO into `out`, whole or one shard.
fn sweep(sc: &Path, out: &Path, spec: &str, shard: Option<&str>) -> std::process::Output {
    let mut cmd = quadctl(&["sweep", "--seeds", "1..3", "--controllers", "mpc,astsmdo"]);
    cmd.args(["--spec", spec])
        .arg("--scenario")
        .arg(sc)
        .arg("--out")
        .arg(out);
    if let Some(s) = shard {
        cmd.args(["--shard", s]);
    }
    run(cmd)
}

#[test]
fn sweep_shards_of_a_hexarotor_merge_byte_for_byte_and_do_not_mix_with_a_quadrotors() {
    let dir = tempfile::tempdir().unwrap();
    let sc = scenario(dir.path(), 1.0);
    let (whole, shards, merged) = (
        dir.path().join("whole"),
        dir.path().join("shards"),
        dir.path().join("merged"),
    );
    let o = sweep(&sc, &whole, &spec(), None);
    assert!(o.status.success(), "{}", stderr(&o));
    for s in ["1/2", "2/2"] {
        let o = sweep(&sc, &shards, &spec(), Some(s));
        assert!(o.status.success(), "{}", stderr(&o));
    }
    let expected = std::fs::read_to_string(whole.join("sweep.csv")).unwrap();
    let header = expected.lines().nth(1).unwrap();
    assert!(
        header.ends_with(",tracking_rms,tracking_max,f5,f6"),
        "{header}"
    );
    let cols = header.split(',').count();
    assert!(expected
        .lines()
        .skip(2)
        .all(|l| l.split(',').count() == cols));
    let o = run(quadctl(&["merge"])
        .arg(shards.join("sweep-2-of-2.csv"))
        .arg(shards.join("sweep-1-of-2.csv"))
        .arg("--out")
        .arg(&merged));
    assert!(o.status.success(), "{}", stderr(&o));
    let got = std::fs::read_to_string(merged.join("sweep.csv")).unwrap();
    assert_eq!(got, expected, "byte-identical");

    // A quadrotor's shard header beside a hexarotor's: refused at the header.
    let quad = dir.path().join("quad");
    std::fs::create_dir(&quad).unwrap();
    let mut lines: Vec<String> = std::fs::read_to_string(shards.join("sweep-2-of-2.csv"))
        .unwrap()
        .lines()
        .map(|l| l.to_string())
        .collect();
    lines[1] = lines[1].trim_end_matches(",f5,f6").to_string();
    for l in lines.iter_mut().skip(2) {
        let cut: Vec<&str> = l.split(',').collect();
        *l = cut[..cut.len() - 2].join(",");
    }
    let four = quad.join("sweep-2-of-2.csv");
    std::fs::write(&four, lines.join("\n") + "\n").unwrap();
    let o = run(quadctl(&["merge"])
        .arg(shards.join("sweep-1-of-2.csv"))
        .arg(&four)
        .arg("--out")
        .arg(dir.path().join("mixed")));
    assert!(!o.status.success());
    assert!(
        stderr(&o).contains("a sweep of 4 rotors, where"),
        "{}",
        stderr(&o)
    );
}

/// A spec and a scenario of different rotor counts are refused before anything flies, naming
/// both, by every command that flies them.
#[test]
fn a_spec_and_a_plant_of_other_rotor_counts_are_refused_up_front() {
    let dir = tempfile::tempdir().unwrap();
    let hex = scenario(dir.path(), 1.0);
    let hex = hex.display().to_string();
    let out = dir.path().join("out").display().to_string();
    for args in [
        vec!["fly", "--scenario", &hex, "--out", &out],
        vec![
            "sweep",
            "--seeds",
            "1..2",
            "--scenario",
            &hex,
            "--out",
            &out,
        ],
        vec![
            "fly",
            "--spec",
            &spec(),
            "--scenario",
            "paper",
            "--out",
            &out,
        ],
        vec![
            "tune",
            "--spec",
            &spec(),
            "--scenario",
            "paper",
            "--out",
            &out,
        ],
    ] {
        let o = run(quadctl(&args));
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        let e = stderr(&o);
        assert!(
            e.contains("rotors, and scenario") && e.contains("plant has"),
            "{args:?}: {e}"
        );
    }
    assert!(!dir.path().join("out").exists(), "nothing was written");
}
