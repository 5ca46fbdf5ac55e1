//! `quadctl replay`: measurements (JSON lines) through a controller, answered line by line.
//!
//! In: `{"t": s, "p": [3], "v": [3], "eta": [3], "omega": [3]}` with an optional
//! `"preview": [[x, y, z], ...]` of exactly H_p + 1 points s_p(k) … s_p(k+H_p), or points of
//! four `[x, y, z, ψ]` carrying the yaw set-point ψ_d(k+i) too (without a preview, the
//! scenario's trajectory gives s_p(t + i·Ts), i = 0..=H_p, and its `trajectory.yaw` if it has
//! one, as in a simulated flight). Out: exactly one JSON object
//! per non-blank input line, written as soon as the line is read and flushed whenever the
//! input or the output is a stream, so a program can drive the controller in lock step
//! (docs/replay.md has the protocol). A command ([`OutLine`]) or, for a line that cannot be
//! replayed, an error answer ([`ErrorLine`]); the controller's state carries over from
//! command to command and a bad line leaves it untouched, so the stream goes on.
//!
//! The exit code sums up the stream: 1 when any line was bad (every one listed on stderr as
//! `file:line:column: what`, up to 100), 3 when more than 1 % of the replayed samples failed
//! (`quadctl_sim::SampleCounts::degraded`: invalid measurements, say), 0 otherwise. A line
//! longer than [`MAX_LINE_BYTES`] ends the stream (nothing after it can be trusted to be a
//! line boundary), so an endless input without newlines stops after the cap.

use std::io::BufRead;
use std::path::Path;

use quadctl_runtime::{Command, Controller, Measurement, SubsystemDiagnostics};
use quadctl_sim::trajectory::YawTrack;
use quadctl_sim::{AnyController, AnyTrajectory, LogRow, SampleCounts, Trajectory};
use serde::{Deserialize, Serialize};

use crate::cli::ReplayArgs;
use crate::commands::inputs;
use crate::controllers::Factory;
use crate::error::{read_error, CliError, CliResult};
use crate::output::Sink;

/// Longest input line, bytes; a longer one is reported without being read into memory.
pub const MAX_LINE_BYTES: usize = 1 << 20;
/// Most characters of an error answer's message.
const MAX_MESSAGE_CHARS: usize = 300;
/// Most bad lines listed one by one.
const MAX_REPORTED: usize = 100;

/// What [`read_line`] found.
enum Line {
    /// A line (without its newline) is in the buffer.
    Text,
    /// The line is longer than the cap; what follows its first `cap` bytes is left unread.
    TooLong,
    /// End of input.
    End,
}

/// Read one line into `buf` (newline and a `\r` before it stripped), holding at most `cap`
/// bytes of it. A longer line is reported as [`Line::TooLong`] as soon as the cap is passed,
/// without reading the rest of it: an input with no newline at all ends there.
fn read_line(r: &mut dyn BufRead, buf: &mut Vec<u8>, cap: usize) -> std::io::Result<Line> {
    buf.clear();
    let mut any = false;
    loop {
        let chunk = r.fill_buf()?;
        if chunk.is_empty() {
            return Ok(if any { Line::Text } else { Line::End });
        }
        any = true;
        let (take, done) = match chunk.iter().position(|&b| b == b'\n') {
            Some(i) => (i, true),
            None => (chunk.len(), false),
        };
        if buf.len() + take > cap {
            buf.clear();
            return Ok(Line::TooLong);
        }
        buf.extend_from_slice(&chunk[..take]);
        r.consume(if done { take + 1 } else { take });
        if done {
            if buf.last() == Some(&b'\r') {
                buf.pop();
            }
            return Ok(Line::Text);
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

/// Column (1-based, in characters) of `"key"` in `line`, or 1.
fn key_column(line: &str, key: &str) -> usize {
    line.find(&format!("\"{key}\""))
        .map_or(1, |i| line[..i].chars().count() + 1)
}

/// Parse one line; an error is (1-based character column, message without a position).
pub(crate) fn parse_line(line: &str, hp: usize) -> Result<InLine, (usize, String)> {
    let input: InLine = serde_json::from_str(line).map_err(|e| {
        let msg = e.to_string();
        // serde_json appends " at line L column C"; the column goes in front instead.
        let msg = msg.split(" at line ").next().unwrap_or(&msg);
        // serde_json quotes what it found (a string value, a field name) whole and raw.
        (
            char_column(line, e.column()),
            quadctl_spec::printable(msg, MAX_MESSAGE_CHARS),
        )
    })?;
    if let Some(p) = &input.preview {
        if p.len() != hp + 1 {
            return Err((
                key_column(line, "preview"),
                format!(
                    "`preview` has {} point{}, expected H_p + 1 = {} points s_p(k) ... s_p(k+H_p) \
                     (the first is the set-point now)",
                    p.len(),
                    if p.len() == 1 { "" } else { "s" },
                    hp + 1
                ),
            ));
        }
        if let Some(first) = p.first() {
            if let Some(i) = p.iter().position(|q| q.has_yaw() != first.has_yaw()) {
                return Err((
                    key_column(line, "preview"),
                    format!(
                        "`preview` point {i} (s_p(k+{i})) has {} numbers but point 0 has {}: the \
                         points are all [x, y, z] or all [x, y, z, yaw] (yaw ψ_d(k+i), rad)",
                        p[i].len(),
                        first.len()
                    ),
                ));
            }
        }
    }
    Ok(input)
}

/// One point of a preview: s_p as `[x, y, z]` (m), or `[x, y, z, ψ]` with the yaw set-point
/// ψ_d (rad, unwrapped) as well.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Point {
    pub(crate) xyz: [f64; 3],
    pub(crate) yaw: Option<f64>,
}

impl Point {
    fn has_yaw(&self) -> bool {
        self.yaw.is_some()
    }
    /// Numbers in the point, 3 or 4.
    fn len(&self) -> usize {
        if self.has_yaw() {
            4
        } else {
            3
        }
    }
}

impl<'de> Deserialize<'de> for Point {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct PointVisitor;
        impl<'de> serde::de::Visitor<'de> for PointVisitor {
            type Value = Point;
            fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str("a point of 3 numbers [x, y, z] or 4 [x, y, z, yaw]")
            }
            fn visit_seq<A: serde::de::SeqAccess<'de>>(
                self,
                mut seq: A,
            ) -> Result<Point, A::Error> {
                let mut xyz = [0.0; 3];
                for (i, x) in xyz.iter_mut().enumerate() {
                    *x = seq
                        .next_element()?
                        .ok_or_else(|| serde::de::Error::invalid_length(i, &self))?;
                }
                let yaw = seq.next_element()?;
                if yaw.is_some() {
                    // Count what is left, so that the message says how long the point was.
                    let mut n = 4;
                    while seq.next_element::<serde::de::IgnoredAny>()?.is_some() {
                        n += 1;
                    }
                    if n > 4 {
                        return Err(serde::de::Error::invalid_length(n, &self));
                    }
                }
                Ok(Point { xyz, yaw })
            }
        }
        d.deserialize_seq(PointVisitor)
    }
}

/// Largest |t| accepted, s (about 30 years): a larger time is a unit or encoding error.
pub const MAX_TIME: f64 = 1e9;

/// Whether `t` may follow `last` (the time of the last replayed line): finite, within
/// ±[`MAX_TIME`] and later than `last`. The error is the message.
pub(crate) fn check_time(t: f64, last: Option<f64>) -> Result<(), String> {
    if t.is_nan() || t.abs() > MAX_TIME {
        return Err(format!(
            "`t` = {t:e} s is not a time within ±{MAX_TIME:e} s"
        ));
    }
    match last {
        Some(l) if t <= l => Err(format!(
            "`t` = {t:?} s does not come after the previous replayed line's t = {l:?} s; \
             time must increase from sample to sample"
        )),
        _ => Ok(()),
    }
}

/// One input line. A field of another name is refused: a misspelt `preview` would otherwise
/// fly the scenario's trajectory instead, without a word.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct InLine {
    pub(crate) t: f64,
    pub(crate) p: [f64; 3],
    pub(crate) v: [f64; 3],
    pub(crate) eta: [f64; 3],
    pub(crate) omega: [f64; 3],
    #[serde(default)]
    pub(crate) preview: Option<Vec<Point>>,
}

impl InLine {
    /// The line's preview into `points` and `yaw` (both cleared first): the positions, and the
    /// yaws of points of four (none for points of three). False when the line has no preview.
    pub(crate) fn preview_into(&self, points: &mut Vec<[f64; 3]>, yaw: &mut Vec<f64>) -> bool {
        points.clear();
        yaw.clear();
        let Some(preview) = &self.preview else {
            return false;
        };
        points.extend(preview.iter().map(|q| q.xyz));
        yaw.extend(preview.iter().filter_map(|q| q.yaw));
        true
    }
}

/// The answer to a replayed line: the command and its diagnostics.
#[derive(Debug, Serialize)]
struct OutLine {
    line: usize,
    t: f64,
    translation: OutSubsystem,
    rotation: OutSubsystem,
    eta_c: [f64; 3],
    thrust: f64,
    moment: [f64; 3],
    /// One per rotor of the spec's vehicle.
    w_cmd: Vec<f64>,
    status: String,
}

/// The answer to a line that was not replayed; the controller's state is as it was.
#[derive(Debug, Serialize)]
struct ErrorLine<'a> {
    line: usize,
    column: usize,
    error: &'a str,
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
    fn new<const N: usize>(line: usize, t: f64, c: &Command<f64, N>) -> Self {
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
            line,
            t,
            translation: (&c.translation).into(),
            rotation: (&c.rotation).into(),
            eta_c: c.eta_c,
            thrust: c.thrust,
            moment: c.moment,
            w_cmd: c.w_cmd.to_vec(),
            status,
        }
    }
}

/// The input: stdin (`-`), a regular file, or a FIFO, and whether it is a stream (stdin or a
/// FIFO: answers are flushed one by one). Devices and sockets named as paths are refused.
fn open_input(path: &Path) -> CliResult<(Box<dyn BufRead>, bool)> {
    if path.as_os_str() == "-" {
        return Ok((Box::new(std::io::stdin().lock()), true));
    }
    let meta = std::fs::metadata(path).map_err(|e| read_error("input", path, &e))?;
    if meta.is_dir() {
        return Err(CliError::usage(format!(
            "--input `{}` is a directory; give a JSON-lines file, a FIFO or `-` for stdin",
            path.display()
        )));
    }
    let fifo = is_fifo(&meta);
    if !meta.is_file() && !fifo {
        return Err(CliError::failure(format!(
            "--input `{}` is a device or socket, not a JSON-lines file; give a file, a FIFO or \
             `-` for stdin",
            path.display()
        )));
    }
    // Opening a FIFO waits for its writer, as any reader of a FIFO does.
    let file = std::fs::File::open(path).map_err(|e| read_error("input", path, &e))?;
    Ok((Box::new(std::io::BufReader::new(file)), fifo))
}

#[cfg(unix)]
fn is_fifo(meta: &std::fs::Metadata) -> bool {
    use std::os::unix::fs::FileTypeExt;
    meta.file_type().is_fifo()
}

#[cfg(not(unix))]
fn is_fifo(_: &std::fs::Metadata) -> bool {
    false
}

/// Whether stdout is a regular file (the only output that need not be flushed line by line).
fn stdout_is_file() -> bool {
    #[cfg(unix)]
    {
        use std::os::fd::AsFd;
        std::io::stdout()
            .as_fd()
            .try_clone_to_owned()
            .and_then(|fd| std::fs::File::from(fd).metadata())
            .is_ok_and(|m| m.is_file())
    }
    #[cfg(not(unix))]
    {
        false
    }
}

/// Bad lines: the first [`MAX_REPORTED`] as `file:line:column: what`, and how many in all.
#[derive(Default)]
struct BadLines {
    listed: Vec<String>,
    total: usize,
}

impl BadLines {
    fn push(&mut self, at: String, message: &str) {
        self.total += 1;
        if self.listed.len() < MAX_REPORTED {
            self.listed.push(format!("{at}: {message}"));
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
    crate::certify::required(&spec)?;
    let factory = Factory::new(&spec, args.implementation)?;
    let mut controller = factory.build(kind)?;
    let trajectory = AnyTrajectory::from_spec(&scenario.scenario.trajectory);
    let mut yaw_track = YawTrack::new(scenario.scenario.yaw, &trajectory);
    let (ts, hp) = (controller.sample_time(), controller.preview_len());

    let label = if args.input.as_os_str() == "-" {
        "<stdin>".to_string()
    } else {
        args.input.display().to_string()
    };
    let (mut reader, streaming) = open_input(&args.input)?;
    let mut answers = Sink::open(None)?.flush_each(streaming || !stdout_is_file());
    let mut preview = Vec::with_capacity(hp + 1);
    let mut yaw = Vec::with_capacity(hp + 1);
    let mut bad = BadLines::default();
    let mut counts = SampleCounts::default();
    let mut last_t = None;
    let mut buf = Vec::new();
    let mut line_no = 0usize;
    while !answers.closed() {
        line_no += 1;
        let at = |col: usize| format!("{label}:{line_no}:{col}");
        let read = read_line(&mut reader, &mut buf, MAX_LINE_BYTES)
            .map_err(|e| CliError::failure(format!("{}: cannot read: {e}", at(1))))?;
        let text = match read {
            Line::End => break,
            Line::TooLong => {
                let msg = format!(
                    "the line is longer than {MAX_LINE_BYTES} bytes (a measurement line is a few \
                     hundred); the replay stops here"
                );
                bad.push(at(1), &msg);
                answers.write(&error_answer(line_no, 1, &msg)?)?;
                break;
            }
            Line::Text => match std::str::from_utf8(&buf) {
                // A UTF-8 byte order mark may open the input, as it may a TOML file.
                Ok(l) if line_no == 1 => Ok(l.strip_prefix('\u{feff}').unwrap_or(l)),
                Ok(l) => Ok(l),
                Err(e) => Err((e.valid_up_to() + 1, "not UTF-8 text".to_string())),
            },
        };
        let answer = text.and_then(|line| {
            if line.trim().is_empty() {
                return Ok(None);
            }
            let input = parse_line(line, hp)?;
            check_time(input.t, last_t).map_err(|m| (key_column(line, "t"), m))?;
            Ok(Some(input))
        });
        let text = match answer {
            Ok(None) => continue,
            Ok(Some(input)) => {
                let m = Measurement {
                    p: input.p,
                    v: input.v,
                    eta: input.eta,
                    omega: input.omega,
                };
                // Points of three step without a yaw set-point (the paper's ψ_c = 0), as does a
                // scenario without `trajectory.yaw`: `step_with_yaw` with no yaw is `step`.
                if !input.preview_into(&mut preview, &mut yaw) {
                    trajectory.preview(input.t, ts, hp, &mut preview);
                    yaw_track.preview(&trajectory, input.t, ts, hp, &mut yaw);
                }
                let sample = Sample {
                    m: &m,
                    preview: &preview,
                    yaw: &yaw,
                    line: line_no,
                    t: input.t,
                };
                let out = match &mut controller {
                    AnyController::Four(c) => sample.step(c.as_mut(), &mut counts),
                    AnyController::Six(c) => sample.step(c.as_mut(), &mut counts),
                    AnyController::Eight(c) => sample.step(c.as_mut(), &mut counts),
                };
                last_t = Some(input.t);
                encode(&out, line_no)?
            }
            Err((col, msg)) => {
                bad.push(at(col), &msg);
                error_answer(line_no, col, &msg)?
            }
        };
        answers.write(&text)?;
    }
    answers.finish()?;
    summary(&label, hp, &bad, &counts)
}

/// One input line's controller inputs.
struct Sample<'a> {
    m: &'a Measurement,
    preview: &'a [[f64; 3]],
    yaw: &'a [f64],
    line: usize,
    t: f64,
}

impl Sample<'_> {
    /// Step a controller of `N` rotors, count its command and answer.
    fn step<const N: usize>(
        &self,
        c: &mut (dyn Controller<f64, N> + Send),
        counts: &mut SampleCounts,
    ) -> OutLine {
        let command = c.step_with_yaw(self.m, self.preview, self.yaw);
        counts.record(&command);
        OutLine::new(self.line, self.t, &command)
    }
}

/// One JSON answer and its newline.
fn encode<T: Serialize>(value: &T, line_no: usize) -> CliResult<String> {
    let mut text = serde_json::to_string(value).map_err(|e| {
        CliError::failure(format!("cannot encode the answer to line {line_no}: {e}"))
    })?;
    text.push('\n');
    Ok(text)
}

fn error_answer(line: usize, column: usize, error: &str) -> CliResult<String> {
    encode(
        &ErrorLine {
            line,
            column,
            error,
        },
        line,
    )
}

/// The exit status of a finished stream: bad lines (1), a degraded replay (3), or success.
fn summary(label: &str, hp: usize, bad: &BadLines, counts: &SampleCounts) -> CliResult {
    if bad.total > 0 {
        let mut detail = bad.listed.join("\n");
        if bad.total > bad.listed.len() {
            detail.push_str(&format!(
                "\n... and {} more bad lines",
                bad.total - bad.listed.len()
            ));
        }
        return Err(CliError::failure(format!(
            "`{label}`: {} bad line{}, each answered with an error and not replayed. Each line \
             is {{\"t\": s, \"p\": [3], \"v\": [3], \"eta\": [3], \"omega\": [3]}} with t \
             increasing and an optional \"preview\" of H_p + 1 = {} points [[x, y, z], ...] \
             s_p(k) ... s_p(k+H_p), or [[x, y, z, yaw], ...] with the yaw set-point",
            bad.total,
            if bad.total == 1 { "" } else { "s" },
            hp + 1
        ))
        .with_detail(detail));
    }
    if counts.degraded() {
        return Err(CliError::degraded(format!(
            "`{label}`: {} of {} replayed samples failed, more than {} %: {}; those commands \
             are not the controller's law on a valid input",
            counts.failed(),
            counts.samples,
            quadctl_sim::DEGRADED_FRACTION * 100.0,
            failure_causes(counts)
        )));
    }
    Ok(())
}

/// The causes of a replay's failed samples that occurred, each with its count and what the
/// controller did about it.
fn failure_causes(counts: &SampleCounts) -> String {
    let plural = |n: u64| if n == 1 { "" } else { "s" };
    let mut causes = Vec::new();
    let n = counts.invalid_measurements;
    if n > 0 {
        causes.push(format!(
            "{n} invalid measurement{} (not finite or implausible: the safe command was sent)",
            plural(n)
        ));
    }
    let n = counts.invalid_previews;
    if n > 0 {
        causes.push(format!(
            "{n} untrusted preview{} (status `invalid_preview`: not H_p + 1 points, or a yaw \
             set-point no heading could be, for which the measured heading was held; roll and \
             pitch stayed controlled)",
            plural(n)
        ));
    }
    let n = counts.failed_solves;
    if n > 0 {
        causes.push(format!(
            "{n} failed solve{} (infeasible, solver failure or invalid input in either loop: \
             that loop's fallback was sent)",
            plural(n)
        ));
    }
    causes.join(", ")
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// The lines of `input` read through `read_line` with chunks of `chunk` bytes, up to
    /// the first one too long (the reader stops there, as the replay does).
    fn lines(input: &[u8], chunk: usize, cap: usize) -> Vec<Result<Vec<u8>, ()>> {
        let mut r = std::io::BufReader::with_capacity(chunk, input);
        let mut buf = Vec::new();
        let mut out = Vec::new();
        loop {
            match read_line(&mut r, &mut buf, cap).unwrap() {
                Line::End => return out,
                Line::TooLong => {
                    out.push(Err(()));
                    return out;
                }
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

    /// A point of 2 or 5 numbers is refused with its length and what a point is.
    #[test]
    fn parse_line_refuses_points_of_other_lengths() {
        for (point, n) in [("[0, 2]", 2), ("[0, 0, 2, 1, 7]", 5), ("[]", 0)] {
            let text = format!(
                "{{\"t\": 0, \"p\": [0,0,0], \"v\": [0,0,0], \"eta\": [0,0,0], \"omega\": [0,0,0], \"preview\": [[0, 0, 2], {point}]}}"
            );
            let (col, msg) = parse_line(&text, 1).expect_err("refused");
            assert!(msg.contains(&format!("invalid length {n}")), "{msg}");
            assert!(
                msg.contains("3 numbers [x, y, z] or 4 [x, y, z, yaw]"),
                "{msg}"
            );
            assert!(col > text.find(point).unwrap(), "{col}: {text}");
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 256, failure_persistence: None, ..ProptestConfig::default() })]

        /// Any bytes, any chunking: the lines read are the input's lines (`\r\n` as `\n`) up
        /// to the first one longer than the cap, which is reported too long and ends the input.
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
            match got.last() {
                Some(Err(())) => prop_assert!(got.len() <= expected.len()),
                _ => prop_assert_eq!(got.len(), expected.len()),
            }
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

        /// Points of four carry the yaw: every point's x, y, z and ψ read back as written.
        #[test]
        fn parse_line_reads_points_of_four_as_position_and_yaw(
            hp in 1usize..30,
            psi in proptest::collection::vec(-1e3f64..1e3, 31),
        ) {
            let points: Vec<String> = (0..=hp)
                .map(|i| format!("[{i}, 0.5, 2, {:?}]", psi[i]))
                .collect();
            let text = format!(
                "{{\"t\": 0, \"p\": [0,0,0], \"v\": [0,0,0], \"eta\": [0,0,0], \"omega\": [0,0,0], \"preview\": [{}]}}",
                points.join(",")
            );
            let input = parse_line(&text, hp).map_err(|e| e.1);
            prop_assert!(input.is_ok(), "{:?}", input);
            let preview = input.unwrap().preview.unwrap();
            prop_assert_eq!(preview.len(), hp + 1);
            for (i, q) in preview.iter().enumerate() {
                prop_assert_eq!(q.xyz, [i as f64, 0.5, 2.0]);
                prop_assert_eq!(q.yaw, Some(psi[i]));
            }
        }

        /// A preview whose points are not all of one length is refused at `"preview"`, naming
        /// the first point that differs from the first one.
        #[test]
        fn parse_line_refuses_points_of_mixed_lengths(hp in 1usize..30, at in 1usize..31, first_has_yaw: bool) {
            let at = at.min(hp);
            let (a, b) = if first_has_yaw { ("[0, 0, 2, 1]", "[0, 0, 2]") } else { ("[0, 0, 2]", "[0, 0, 2, 1]") };
            let points: Vec<&str> = (0..=hp).map(|i| if i < at { a } else { b }).collect();
            let text = format!(
                "{{\"t\": 0, \"p\": [0,0,0], \"v\": [0,0,0], \"eta\": [0,0,0], \"omega\": [0,0,0], \"preview\": [{}]}}",
                points.join(",")
            );
            let (col, msg) = parse_line(&text, hp).expect_err("mixed lengths are refused");
            prop_assert_eq!(&text[col - 1..col + 8], "\"preview\"");
            let (n, m) = if first_has_yaw { (3, 4) } else { (4, 3) };
            let expected = format!("point {at} (s_p(k+{at})) has {n} numbers but point 0 has {m}");
            prop_assert!(msg.contains(&expected), "{}", msg);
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
