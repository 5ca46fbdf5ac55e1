//! `quadctl replay`: recorded measurements (JSON lines) through a controller, offline.
//!
//! In: `{"t": s, "p": [3], "v": [3], "eta": [3], "omega": [3]}` with an optional
//! `"preview": [[x, y, z], ...]` of exactly H_p + 1 points s_p(k) … s_p(k+H_p) (without it,
//! the scenario's trajectory gives s_p(t + i·Ts), i = 0..=H_p). Out: one object per input line
//! (see [`OutLine`]). The controller's state carries over from line to line, as in flight;
//! blank lines are skipped. A line that does not parse, holds a preview of another length or
//! is longer than [`MAX_LINE_BYTES`] stops the replay (the state after it would be
//! meaningless); the rest of the input is still checked, every bad line is reported as
//! `file:line:column: what` (up to 100), and the exit code is 1.

use std::io::BufRead;

use quadctl_runtime::{Command, Measurement, SubsystemDiagnostics};
use quadctl_sim::{AnyTrajectory, LogRow, Trajectory};
use serde::{Deserialize, Serialize};

use crate::cli::ReplayArgs;
use crate::commands::inputs;
use crate::controllers::Factory;
use crate::error::{read_error, CliError, CliResult};
use crate::output::Sink;

/// Longest input line, bytes; a longer one is reported without being read into memory.
pub const MAX_LINE_BYTES: usize = 1 << 20;
/// Most bad lines listed one by one.
const MAX_REPORTED: usize = 100;

/// What [`read_line`] found.
enum Line {
    /// A line (without its newline) is in the buffer.
    Text,
    /// The line was longer than [`MAX_LINE_BYTES`]; it was skipped.
    TooLong,
    /// End of input.
    End,
}

/// Read one line into `buf` (newline and a `\r` before it stripped), holding at most `cap`
/// bytes of it: a longer line is consumed and reported as [`Line::TooLong`].
fn read_line(r: &mut dyn BufRead, buf: &mut Vec<u8>, cap: usize) -> std::io::Result<Line> {
    buf.clear();
    let mut too_long = false;
    let mut any = false;
    loop {
        let chunk = r.fill_buf()?;
        if chunk.is_empty() {
            return Ok(match (any, too_long) {
                (false, _) => Line::End,
                (true, true) => Line::TooLong,
                (true, false) => Line::Text,
            });
        }
        any = true;
        let (take, done) = match chunk.iter().position(|&b| b == b'\n') {
            Some(i) => (i, true),
            None => (chunk.len(), false),
        };
        if !too_long {
            if buf.len() + take > cap {
                too_long = true;
                buf.clear();
            } else {
                buf.extend_from_slice(&chunk[..take]);
            }
        }
        r.consume(if done { take + 1 } else { take });
        if done {
            if buf.last() == Some(&b'\r') {
                buf.pop();
            }
            return Ok(if too_long { Line::TooLong } else { Line::Text });
        }
    }
}

/// The 1-based character column of serde_json's 1-based byte column `col` in `line`.
fn char_column(line: &str, col: usize) -> usize {
    let mut end = col.saturating_sub(1).min(line.len());
    while !line.is_char_boundary(end) {
        end -= 1;
    }
    line[..end].chars().count() + 1
}

/// Parse one line; an error is (1-based character column, message without a position).
fn parse_line(line: &str, hp: usize) -> Result<InLine, (usize, String)> {
    let input: InLine = serde_json::from_str(line).map_err(|e| {
        let msg = e.to_string();
        // serde_json appends " at line L column C"; the column goes in front instead.
        let msg = msg.split(" at line ").next().unwrap_or(&msg).to_string();
        (char_column(line, e.column()), msg)
    })?;
    if let Some(p) = &input.preview {
        if p.len() != hp + 1 {
            let col = line
                .find("\"preview\"")
                .map_or(1, |i| line[..i].chars().count() + 1);
            return Err((
                col,
                format!(
                    "`preview` has {} point{}, expected H_p + 1 = {} points s_p(k) ... s_p(k+H_p) \
                     (the first is the set-point now)",
                    p.len(),
                    if p.len() == 1 { "" } else { "s" },
                    hp + 1
                ),
            ));
        }
    }
    Ok(input)
}

/// One input line. A field of another name is refused: a misspelt `preview` would otherwise
/// fly the scenario's trajectory instead, without a word.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct InLine {
    t: f64,
    p: [f64; 3],
    v: [f64; 3],
    eta: [f64; 3],
    omega: [f64; 3],
    #[serde(default)]
    preview: Option<Vec<[f64; 3]>>,
}

/// One output line.
#[derive(Debug, Serialize)]
struct OutLine {
    t: f64,
    translation: OutSubsystem,
    rotation: OutSubsystem,
    eta_c: [f64; 3],
    thrust: f64,
    moment: [f64; 3],
    w_cmd: [f64; 4],
    status: String,
}

/// One subsystem's diagnostics.
#[derive(Debug, Serialize)]
struct OutSubsystem {
    du: [f64; 3],
    u_mpc: [f64; 3],
    d_hat: [f64; 3],
}

impl From<&SubsystemDiagnostics> for OutSubsystem {
    fn from(d: &SubsystemDiagnostics) -> Self {
        OutSubsystem {
            du: d.du,
            u_mpc: d.u_mpc,
            d_hat: d.d_hat,
        }
    }
}

impl OutLine {
    fn new(t: f64, c: &Command) -> Self {
        // The same status token as the simulator's log (`ok`, `invalid_measurement`, `t_…`, `r_…`).
        let status = LogRow {
            command_status: c.status,
            status_t: c.translation.status,
            status_r: c.rotation.status,
            preview_mismatch: c.preview_mismatch,
            ..LogRow::default()
        }
        .status_token();
        OutLine {
            t,
            translation: (&c.translation).into(),
            rotation: (&c.rotation).into(),
            eta_c: c.eta_c,
            thrust: c.thrust,
            moment: c.moment,
            w_cmd: c.w_cmd,
            status,
        }
    }
}

/// Run `quadctl replay`.
pub fn run(args: ReplayArgs) -> CliResult {
    let spec = inputs::spec_or_paper(args.spec.as_deref())?;
    let scenario = inputs::load_scenario(&args.scenario)?;
    let kind = match args.observer {
        None => spec.spec.observer.kind,
        Some(o) => o.kind(),
    };
    let factory = Factory::new(&spec, args.implementation)?;
    let mut controller = factory.build(kind)?;
    let trajectory = AnyTrajectory::from_spec(&scenario.scenario.trajectory);
    let (ts, hp) = (controller.sample_time(), controller.preview_len());

    let label = args.input.display().to_string();
    let mut reader: Box<dyn BufRead> = if args.input.as_os_str() == "-" {
        Box::new(std::io::stdin().lock())
    } else if args.input.is_dir() {
        return Err(CliError::usage(format!(
            "--input `{label}` is a directory; give a JSON-lines file"
        )));
    } else {
        let file =
            std::fs::File::open(&args.input).map_err(|e| read_error("input", &args.input, &e))?;
        Box::new(std::io::BufReader::new(file))
    };
    let mut sink = Sink::open(None)?;
    let mut preview = Vec::with_capacity(hp + 1);
    // After the first bad line nothing more is replayed (the state would be meaningless), but
    // the rest is still checked so that every bad line is reported, up to MAX_REPORTED.
    let mut bad: Vec<String> = Vec::new();
    let mut bad_total = 0usize;
    let mut buf = Vec::new();
    let mut line_no = 0usize;
    loop {
        line_no += 1;
        let at = |col: usize| format!("{label}:{line_no}:{col}");
        match read_line(&mut reader, &mut buf, MAX_LINE_BYTES)
            .map_err(|e| CliError::failure(format!("{}: cannot read: {e}", at(1))))?
        {
            Line::End => break,
            Line::TooLong => {
                bad_total += 1;
                if bad.len() < MAX_REPORTED {
                    bad.push(format!(
                        "{}: the line is longer than {MAX_LINE_BYTES} bytes; a measurement line is a few hundred",
                        at(1)
                    ));
                }
                continue;
            }
            Line::Text => {}
        }
        let line = match std::str::from_utf8(&buf) {
            Ok(l) => l,
            Err(e) => {
                bad_total += 1;
                if bad.len() < MAX_REPORTED {
                    bad.push(format!("{}: not UTF-8 text", at(e.valid_up_to() + 1)));
                }
                continue;
            }
        };
        if line.trim().is_empty() {
            continue;
        }
        let input = match parse_line(line, hp) {
            Ok(i) => i,
            Err((col, msg)) => {
                bad_total += 1;
                if bad.len() < MAX_REPORTED {
                    bad.push(format!("{}: {msg}", at(col)));
                }
                continue;
            }
        };
        if sink.closed() {
            break;
        }
        if !bad.is_empty() {
            continue;
        }
        let m = Measurement {
            p: input.p,
            v: input.v,
            eta: input.eta,
            omega: input.omega,
        };
        let command = match &input.preview {
            Some(p) => controller.step(&m, p),
            None => {
                trajectory.preview(input.t, ts, hp, &mut preview);
                controller.step(&m, &preview)
            }
        };
        let mut text = serde_json::to_string(&OutLine::new(input.t, &command)).map_err(|e| {
            CliError::failure(format!("cannot encode the output of line {line_no}: {e}"))
        })?;
        text.push('\n');
        sink.write(&text)?;
    }
    if bad_total > 0 {
        let mut detail = bad.join("\n");
        if bad_total > bad.len() {
            detail.push_str(&format!(
                "\n... and {} more bad lines",
                bad_total - bad.len()
            ));
        }
        let _ = sink.finish();
        return Err(CliError::failure(format!(
            "`{label}`: {bad_total} bad line{}; the replay stopped before the first. Each line is \
             {{\"t\": s, \"p\": [3], \"v\": [3], \"eta\": [3], \"omega\": [3]}} with an optional \
             \"preview\" of H_p + 1 = {} points [[x, y, z], ...], s_p(k) ... s_p(k+H_p)",
            if bad_total == 1 { "" } else { "s" },
            hp + 1
        ))
        .with_detail(detail));
    }
    sink.finish()
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// Every line of `input` read through `read_line` with chunks of `chunk` bytes.
    fn lines(input: &[u8], chunk: usize, cap: usize) -> Vec<Result<Vec<u8>, ()>> {
        let mut r = std::io::BufReader::with_capacity(chunk, input);
        let mut buf = Vec::new();
        let mut out = Vec::new();
        loop {
            match read_line(&mut r, &mut buf, cap).unwrap() {
                Line::End => return out,
                Line::TooLong => out.push(Err(())),
                Line::Text => out.push(Ok(buf.clone())),
            }
        }
    }

    fn line(p: [f64; 3], preview: Option<usize>) -> String {
        let preview = preview.map_or_else(String::new, |n| {
            format!(", \"preview\": [{}]", vec!["[0, 0, 2]"; n].join(","))
        });
        format!(
            "{{\"t\": 0, \"p\": [{}, {}, {}], \"v\": [0,0,0], \"eta\": [0,0,0], \"omega\": [0,0,0]{preview}}}",
            p[0], p[1], p[2]
        )
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 256, failure_persistence: None, ..ProptestConfig::default() })]

        /// Any bytes, any chunking: the lines read are the input's lines (`\r\n` as `\n`), and a
        /// line is reported too long exactly when it is longer than the cap.
        #[test]
        fn read_line_splits_like_lines_and_caps(
            input in proptest::collection::vec(prop_oneof![Just(b'\n'), Just(b'\r'), any::<u8>()], 0..400),
            chunk in 1usize..64,
            cap in 0usize..40,
        ) {
            let got = lines(&input, chunk, cap);
            let mut expected: Vec<Result<Vec<u8>, ()>> = Vec::new();
            let body = input.strip_suffix(b"\n").unwrap_or(&input);
            if !input.is_empty() {
                let pieces: Vec<&[u8]> = body.split(|&b| b == b'\n').collect();
                let last_open = !input.ends_with(b"\n");
                for (i, l) in pieces.iter().enumerate() {
                    // A `\r` is stripped before a newline only, as `str::lines` does.
                    let terminated = !(last_open && i + 1 == pieces.len());
                    let l = if terminated { l.strip_suffix(b"\r").unwrap_or(l) } else { l };
                    expected.push(if l.len() > cap { Err(()) } else { Ok(l.to_vec()) });
                }
            }
            // A line whose `\r` is within the cap but whose body is not: both readings agree
            // that it is too long only when the raw line (with `\r`) exceeds the cap.
            let raw: Vec<usize> = if input.is_empty() {
                Vec::new()
            } else {
                body.split(|&b| b == b'\n').map(<[u8]>::len).collect()
            };
            prop_assert_eq!(got.len(), expected.len());
            for ((g, e), n) in got.iter().zip(&expected).zip(&raw) {
                match (g, e) {
                    (Ok(a), Ok(b)) => prop_assert_eq!(a, b),
                    (Err(()), _) => prop_assert!(*n > cap),
                    (Ok(_), Err(())) => prop_assert!(*n <= cap),
                }
            }
        }

        /// A generated measurement line parses; with a preview, exactly H_p + 1 points are
        /// accepted and any other count is refused with the count and the expectation.
        #[test]
        fn parse_line_accepts_exactly_hp_plus_one_points(
            p in proptest::array::uniform3(-1e6f64..1e6),
            hp in 1usize..40,
            n in 0usize..80,
        ) {
            let ok = parse_line(&line(p, Some(hp + 1)), hp).map_err(|e| e.1);
            prop_assert!(ok.is_ok(), "{:?}", ok);
            prop_assert_eq!(ok.unwrap().p, p);
            let text = line(p, Some(n));
            match parse_line(&text, hp) {
                Ok(_) => prop_assert_eq!(n, hp + 1),
                Err((col, msg)) => {
                    prop_assert_ne!(n, hp + 1);
                    prop_assert!(msg.contains(&format!("has {n} point")), "{}", msg);
                    prop_assert!(msg.contains(&format!("H_p + 1 = {}", hp + 1)), "{}", msg);
                    prop_assert_eq!(&text[col - 1..col + 8], "\"preview\"");
                }
            }
        }

        /// Arbitrary text never panics the line parser, and an error's column is inside the
        /// line (or one past its end) and its message carries no second position.
        #[test]
        fn parse_line_of_any_text_names_one_position(text in "\\PC{0,200}") {
            if let Err((col, msg)) = parse_line(&text, 10) {
                prop_assert!(col >= 1 && col <= text.chars().count() + 1, "{} in {:?}", col, text);
                prop_assert!(!msg.contains(" at line "), "{}", msg);
            }
        }
    }
}
