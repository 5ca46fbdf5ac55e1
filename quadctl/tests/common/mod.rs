//! What the command-line tests share: the binary under test, a run with a time limit, and
//! paths in the repository.
//!
//! `QUADCTL_BIN=/path/to/quadctl` runs the tests against another build of the binary.

// Each test file uses the part it needs.
#![allow(dead_code)]

use std::borrow::BorrowMut;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::Duration;

/// The binary under test: `QUADCTL_BIN`, or the one cargo built.
pub fn bin() -> PathBuf {
    match std::env::var_os("QUADCTL_BIN") {
        Some(p) => PathBuf::from(p),
        None => PathBuf::from(env!("CARGO_BIN_EXE_quadctl")),
    }
}

/// `quadctl ARGS`, not yet run.
pub fn quadctl(args: &[&str]) -> Command {
    let mut c = Command::new(bin());
    c.args(args);
    c
}

/// Run `cmd` with no input, killed (and the test failed) after `limit`: a hang is a failure,
/// not a stuck test run. The outputs are read while it runs, so a full pipe never blocks it.
pub fn run_limited(mut cmd: impl BorrowMut<Command>, limit: Duration) -> Output {
    let child = cmd
        .borrow_mut()
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("quadctl runs");
    let pid = child.id();
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        let _ = tx.send(child.wait_with_output());
    });
    match rx.recv_timeout(limit) {
        Ok(out) => out.expect("output"),
        Err(_) => {
            let _ = Command::new("kill").arg("-9").arg(pid.to_string()).status();
            panic!("quadctl did not finish within {limit:?}");
        }
    }
}

/// [`run_limited`] with two minutes, longer than any of these runs takes.
pub fn run(cmd: impl BorrowMut<Command>) -> Output {
    run_limited(cmd, Duration::from_secs(120))
}

/// What the run wrote to stderr.
pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// What the run wrote to stdout.
pub fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// A path in the repository.
pub fn repo(path: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..").join(path)
}

/// The paper's spec, as text.
pub fn paper_spec() -> String {
    std::fs::read_to_string(repo("specs/paper.toml")).expect("specs/paper.toml reads")
}

/// A `fly` report run's `rotor_integrals`, N·s, asserted to sum to its `er` (to 1e-9).
pub fn rotor_integrals(run: &serde_json::Value) -> Vec<f64> {
    let f: Vec<f64> = run["rotor_integrals"]
        .as_array()
        .expect("rotor_integrals")
        .iter()
        .map(|x| x.as_f64().expect("a number"))
        .collect();
    let er = run["er"].as_f64().expect("er");
    assert!(
        (f.iter().sum::<f64>() - er).abs() <= 1e-9 * er,
        "E_r is the sum of the rotor integrals: {f:?} vs {er}"
    );
    f
}
