//! `quadctl replay` as a stream: a driver process that sends a measurement, waits for the
//! answer, and only then sends the next (the lock step a simulator in another language needs).
//! Every read has a deadline, so a replay that buffers its answers fails the test instead of
//! hanging it.

use std::io::{BufRead, BufReader, Write};
use std::path::Path;
use std::process::{Child, ChildStdin, Command, Stdio};
use std::sync::mpsc::{self, Receiver};
use std::time::Duration;

use serde_json::Value;

/// How long one answer may take (a step is microseconds; the first includes start-up).
const DEADLINE: Duration = Duration::from_secs(60);

/// A running `quadctl replay --input -` with its answers read on a thread.
struct Driver {
    child: Child,
    stdin: Option<ChildStdin>,
    answers: Receiver<String>,
}

impl Driver {
    fn start(args: &[&str]) -> Driver {
        let mut child = Command::new(env!("CARGO_BIN_EXE_quadctl"))
            .arg("replay")
            .args(args)
            .args(["--input", "-"])
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .expect("quadctl starts");
        let stdin = child.stdin.take();
        let stdout = child.stdout.take().expect("piped stdout");
        let (tx, answers) = mpsc::channel();
        std::thread::spawn(move || {
            for line in BufReader::new(stdout).lines() {
                let Ok(line) = line else { break };
                if tx.send(line).is_err() {
                    break;
                }
            }
        });
        Driver {
            child,
            stdin,
            answers,
        }
    }

    /// Send one line and wait for its answer.
    fn ask(&mut self, line: &str) -> Value {
        let stdin = self.stdin.as_mut().expect("stdin open");
        writeln!(stdin, "{line}").expect("replay reads its stdin");
        stdin.flush().unwrap();
        let answer = self
            .answers
            .recv_timeout(DEADLINE)
            .unwrap_or_else(|e| panic!("no answer to `{line}` within {DEADLINE:?}: {e}"));
        serde_json::from_str(&answer).unwrap_or_else(|e| panic!("not JSON ({e}): {answer}"))
    }

    /// Close stdin and wait: (exit code, stderr).
    fn finish(mut self) -> (Option<i32>, String) {
        drop(self.stdin.take());
        let out = self.child.wait_with_output().expect("replay exits");
        (
            out.status.code(),
            String::from_utf8_lossy(&out.stderr).into(),
        )
    }
}

fn measurement(t: f64, x: f64) -> String {
    format!(
        r#"{{"t": {t:?}, "p": [{x:?}, 5.0, 2.0], "v": [0.3, 0.0, 0.0], "eta": [0.0, 0.0, 0.0], "omega": [0.0, 0.0, 0.0]}}"#
    )
}

fn u_mpc(answer: &Value) -> [f64; 3] {
    let u = &answer["translation"]["u_mpc"];
    [0, 1, 2].map(|i| u[i].as_f64().expect("u_mpc is numbers"))
}

fn du(answer: &Value) -> [f64; 3] {
    let u = &answer["translation"]["du"];
    [0, 1, 2].map(|i| u[i].as_f64().expect("du is numbers"))
}

/// Each answer arrives before the next line is sent; a bad line in the middle is answered
/// with an error at its line and column, the state is left as it was, and the stream goes on.
#[test]
fn replay_answers_line_by_line_and_goes_on_after_a_bad_line() {
    let mut d = Driver::start(&["--observer", "astsmdo"]);
    let first = d.ask(&measurement(0.0, 0.1));
    assert_eq!(first["line"], 1);
    assert_eq!(first["status"], "ok", "{first}");
    let second = d.ask(&measurement(0.01, 0.1));
    assert_eq!(second["line"], 2);
    let bad = d.ask(r#"{"t": 0.02, "p": [0.1, 5.0]}"#);
    assert_eq!(bad["line"], 3, "{bad}");
    assert!(bad["column"].as_u64().is_some_and(|c| c >= 1), "{bad}");
    assert!(
        bad["error"].as_str().is_some_and(|e| !e.is_empty()),
        "{bad}"
    );
    assert!(bad.get("w_cmd").is_none(), "{bad}");
    let backwards = d.ask(&measurement(0.005, 0.1));
    assert_eq!(backwards["line"], 4, "{backwards}");
    assert!(
        backwards["error"]
            .as_str()
            .is_some_and(|e| e.contains("`t`") && e.contains("increase")),
        "{backwards}"
    );
    assert_eq!(backwards["column"], 2, "the column of \"t\": {backwards}");
    let fourth = d.ask(&measurement(0.02, 0.1));
    assert_eq!(fourth["line"], 5);
    assert_eq!(fourth["status"], "ok", "{fourth}");
    // The bad lines did not step the controller: u_mpc carries on from the second answer.
    for i in 0..3 {
        let expected = u_mpc(&second)[i] + du(&fourth)[i];
        assert!(
            (expected - u_mpc(&fourth)[i]).abs() <= 1e-12 * expected.abs().max(1.0),
            "axis {i}: {second} then {fourth}"
        );
    }
    let (code, err) = d.finish();
    assert_eq!(code, Some(1), "two bad lines make exit 1: {err}");
    assert!(err.contains("<stdin>:3:"), "{err}");
    assert!(err.contains("2 bad lines"), "{err}");
}

/// A clean stream exits 0 after its last answer.
#[test]
fn replay_stream_of_good_lines_exits_zero() {
    let mut d = Driver::start(&[]);
    for k in 0..5 {
        let a = d.ask(&measurement(0.01 * k as f64, 0.0));
        assert_eq!(a["line"], k + 1);
        assert_eq!(a["status"], "ok", "{a}");
    }
    let (code, err) = d.finish();
    assert_eq!(code, Some(0), "{err}");
}

/// A stream of measurements the controller refuses is a degraded replay (exit 3), not a
/// success; each still has its answer, the flagged safe command.
#[test]
fn replay_of_invalid_measurements_is_degraded() {
    let mut d = Driver::start(&[]);
    for k in 0..20 {
        let a = d.ask(&measurement(0.01 * k as f64, 1e9));
        assert_eq!(a["status"], "invalid_measurement", "{a}");
    }
    let (code, err) = d.finish();
    assert_eq!(code, Some(3), "{err}");
    assert!(err.contains("20 of 20 replayed samples failed"), "{err}");
}

/// Times that are not times are refused at the `t` key.
#[test]
fn replay_refuses_absurd_times() {
    let mut d = Driver::start(&[]);
    for t in ["1e300", "-1e300", "1e10"] {
        let a = d.ask(&measurement(0.0, 0.0).replacen("0.0", t, 1));
        assert!(
            a["error"].as_str().is_some_and(|e| e.contains("`t`")),
            "t = {t}: {a}"
        );
    }
    let (code, _) = d.finish();
    assert_eq!(code, Some(1));
}

/// Input without a newline, on stdin, stops at the line cap instead of reading forever.
#[test]
fn replay_stops_at_the_line_cap_of_an_endless_line() {
    let mut child = Command::new(env!("CARGO_BIN_EXE_quadctl"))
        .args(["replay", "--input", "-"])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut stdin = child.stdin.take().unwrap();
    // A writer that would go on for ever (as /dev/zero does) unless the reader stops.
    let writer = std::thread::spawn(move || {
        let block = vec![0u8; 1 << 16];
        let mut sent = 0usize;
        while stdin.write_all(&block).is_ok() {
            sent += block.len();
            if sent > 1 << 30 {
                break;
            }
        }
        sent
    });
    let out = child.wait_with_output().unwrap();
    let sent = writer.join().unwrap();
    assert!(sent < 1 << 30, "replay read {sent} bytes without stopping");
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains(":1:1: the line is longer than"), "{err}");
    let answer: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(answer["line"], 1, "{answer}");
}

/// A FIFO named as the input streams like stdin: answers come while the writer is still
/// writing.
#[cfg(unix)]
#[test]
fn replay_streams_from_a_fifo() {
    let dir = tempfile::tempdir().unwrap();
    let fifo = dir.path().join("measurements");
    let made = Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .expect("mkfifo runs");
    assert!(made.success());
    let mut child = Command::new(env!("CARGO_BIN_EXE_quadctl"))
        .arg("replay")
        .arg("--input")
        .arg(&fifo)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let stdout = child.stdout.take().unwrap();
    let mut answers = BufReader::new(stdout).lines();
    let mut writer = std::fs::OpenOptions::new().write(true).open(&fifo).unwrap();
    for k in 0..3 {
        writeln!(writer, "{}", measurement(0.01 * k as f64, 0.0)).unwrap();
        writer.flush().unwrap();
        let a: Value = serde_json::from_str(&answers.next().unwrap().unwrap()).unwrap();
        assert_eq!(a["line"], k + 1, "{a}");
    }
    drop(writer);
    assert_eq!(child.wait().unwrap().code(), Some(0));
}

/// A socket named as the input is refused (a device would be too); nothing is read.
#[cfg(unix)]
#[test]
fn replay_refuses_a_socket_as_input() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("sock");
    let _listener = std::os::unix::net::UnixListener::bind(&path).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_quadctl"))
        .arg("replay")
        .arg("--input")
        .arg(&path)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("is a device or socket"), "{err}");
    assert!(out.stdout.is_empty());
}

/// A UTF-8 byte order mark before the first line is accepted, as it is in a TOML file.
#[test]
fn replay_accepts_a_byte_order_mark() {
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("bom.jsonl");
    std::fs::write(
        &input,
        format!(
            "\u{feff}{}\n{}\n",
            measurement(0.0, 0.0),
            measurement(0.01, 0.0)
        ),
    )
    .unwrap();
    let out = run_file(&input);
    assert_eq!(out.0, Some(0), "{}", out.2);
    assert_eq!(out.1.lines().count(), 2);
}

fn run_file(input: &Path) -> (Option<i32>, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_quadctl"))
        .arg("replay")
        .arg("--input")
        .arg(input)
        .output()
        .unwrap();
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stdout).into(),
        String::from_utf8_lossy(&out.stderr).into(),
    )
}
