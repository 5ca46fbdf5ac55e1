//! Fuzz targets for the inputs the `quadctl` command parses itself: replay lines
//! (`replay::parse_line`, `replay::check_time`, then a controller step) and sweep CSV rows
//! (`merge::parse_row`). Structure-aware: valid lines and rows are built, then fields are
//! dropped, duplicated, renamed or invented, values replaced by edge cases (huge, 300 digits,
//! -0, NaN-ish tokens and strings, wrong types, arrays of the wrong length), times sent
//! backwards, and raw characters inserted. Never a panic; every error is one printable line
//! of bounded length; an accepted line steps the controller to a finite or flagged command.
//!
//! Counts: the CI default per target, or a share of `QUADCTL_FUZZ_CASES` (docs/fuzz.md).

use std::cell::Cell;
use std::sync::OnceLock;
use std::time::Instant;

use proptest::prelude::*;
use proptest::test_runner::TestCaseError;
use quadctl_host::InMemoryLaw;
use quadctl_runtime::{CommandStatus, Controller, Measurement, ObserverKind};

use quadctl_fuzz::cases;

use crate::commands::{merge, replay, sweep};

/// Longest error message accepted, characters.
const MAX_MESSAGE_CHARS: usize = 600;

/// Why `m` is not one printable line of bounded length, if it is not.
fn message_problem(m: &str) -> Option<String> {
    let bidi = |c: char| matches!(c, '\u{202a}'..='\u{202e}' | '\u{2066}'..='\u{2069}');
    if let Some(c) = m.chars().find(|&c| c.is_control() || bidi(c)) {
        return Some(format!("raw control or bidi character U+{:04X}", c as u32));
    }
    let n = m.chars().count();
    (n > MAX_MESSAGE_CHARS).then(|| format!("{n} characters, more than {MAX_MESSAGE_CHARS}"))
}

/// Whether the error messages are checked too (see [`fuzz_replay_messages`]).
#[derive(Clone, Copy, PartialEq)]
enum Messages {
    Checked,
    Unchecked,
}

fn check_message(messages: Messages, what: &str, m: &str) -> Result<(), TestCaseError> {
    if messages == Messages::Unchecked {
        return Ok(());
    }
    match message_problem(m) {
        Some(p) => Err(TestCaseError::fail(format!(
            "{what}: {p}: {:?}",
            m.chars().take(300).collect::<String>()
        ))),
        None => Ok(()),
    }
}

/// Run `body` on `cases` values of `strategy` and print what it saw; a failure panics with
/// the shrunk input.
fn target<S: Strategy>(
    name: &str,
    cases: u32,
    strategy: S,
    body: impl Fn(S::Value, &Cell<(u64, u64)>) -> Result<(), TestCaseError>,
) where
    S::Value: std::fmt::Debug,
{
    let seen = Cell::new((0, 0));
    let start = Instant::now();
    let config = ProptestConfig {
        cases,
        failure_persistence: None,
        max_shrink_iters: 4096,
        ..ProptestConfig::default()
    };
    if let Err(e) = quadctl_fuzz::runner(config).run(&strategy, |v| body(v, &seen)) {
        panic!("{name}: {e}");
    }
    let (inputs, accepted) = seen.get();
    eprintln!(
        "fuzz {name}: {cases} cases, {inputs} inputs, {accepted} accepted, {:.1} s",
        start.elapsed().as_secs_f64()
    );
}

fn bump(seen: &Cell<(u64, u64)>, accepted: bool) {
    let (n, a) = seen.get();
    seen.set((n + 1, a + u64::from(accepted)));
}

// ------------------------------------------------------------------ values

/// JSON numbers and non-numbers at the edges.
const EDGE_JSON: &[&str] = &[
    "0",
    "-0",
    "0.0",
    "-0.0",
    "1",
    "-1",
    "2",
    "1e-320",
    "5e-324",
    "1e308",
    "1.7976931348623157e308",
    "-1.7976931348623157e308",
    "1e309",
    "-1e309",
    "1e-400",
    "1e999999999999",
    "18446744073709551616",
    "-9223372036854775809",
    "1E5",
    "1.",
    ".5",
    "01",
    "+1",
    "0x10",
    "NaN",
    "nan",
    "Infinity",
    "-Infinity",
    "inf",
    "\"NaN\"",
    "\"inf\"",
    "\"1.0\"",
    "\"\"",
    "\"\\u0000\"",
    "null",
    "true",
    "false",
    "[]",
    "{}",
    "[[]]",
    "{\"a\": 1}",
    // Previews whose points have the wrong length.
    "[[0,0,2],[0,0]]",
    "[[0,0,2,1]]",
    "\"é𝄞\\u202e\"",
];

/// A generated JSON value.
fn json_scalar() -> impl Strategy<Value = String> {
    prop_oneof![
        4 => proptest::sample::select(EDGE_JSON).prop_map(str::to_string),
        3 => any::<f64>().prop_map(|x| if x.is_finite() { format!("{x:?}") } else { "1e999".into() }),
        2 => (-1e3..1e3f64).prop_map(|x| format!("{x}")),
        1 => (1usize..400).prop_map(|n| format!("9{}", "0".repeat(n))),
        1 => (1usize..5000).prop_map(|n| format!("\"{}\"", "s".repeat(n))),
    ]
}

/// An array of `n` JSON values.
fn json_array(n: std::ops::Range<usize>) -> impl Strategy<Value = String> {
    proptest::collection::vec(json_scalar(), n).prop_map(|v| format!("[{}]", v.join(",")))
}

// ------------------------------------------------------------------ replay lines

/// One field edit of a measurement line.
#[derive(Debug, Clone)]
enum FieldEdit {
    /// Replace the value of the field `pick` chooses.
    Value(usize, String),
    /// Drop a field.
    Drop(usize),
    /// Repeat a field (a duplicate key).
    Duplicate(usize),
    /// Rename a field.
    Rename(usize, String),
    /// Add a field.
    Extra(String, String),
    /// At a relative position of the rendered line, delete some characters, insert others.
    Raw(f64, usize, String),
}

/// Field names: the format's, near misses, and names with escapes or of any length.
fn field_name() -> impl Strategy<Value = String> {
    prop_oneof![
        3 => proptest::sample::select(&["t", "p", "v", "eta", "omega", "preview", "T", "Preview",
            "line", "status", "", "\\u0000", "a\\u001b[31m", "\\ud800", "é"][..]).prop_map(str::to_string),
        1 => (1usize..3000).prop_map(|n| "f".repeat(n)),
        1 => "[a-z_]{1,10}",
    ]
}

fn field_edit() -> impl Strategy<Value = FieldEdit> {
    let raw = prop_oneof![
        Just(String::new()),
        Just("\0".to_string()),
        Just("\u{1b}".to_string()),
        Just("\r".to_string()),
        Just("\u{feff}".to_string()),
        Just("\"".to_string()),
        Just(",".to_string()),
        Just("]".to_string()),
        Just("}".to_string()),
        Just("[".repeat(200)),
        any::<char>().prop_map(|c| c.to_string()),
    ];
    prop_oneof![
        6 => (any::<usize>(), prop_oneof![json_scalar(), json_array(0..6)]).prop_map(|(i, v)| FieldEdit::Value(i, v)),
        1 => any::<usize>().prop_map(FieldEdit::Drop),
        1 => any::<usize>().prop_map(FieldEdit::Duplicate),
        1 => (any::<usize>(), field_name()).prop_map(|(i, k)| FieldEdit::Rename(i, k)),
        1 => (field_name(), json_scalar()).prop_map(|(k, v)| FieldEdit::Extra(k, v)),
        2 => (0.0..1.0f64, 0usize..6, raw).prop_map(|(a, d, s)| FieldEdit::Raw(a, d, s)),
    ]
}

/// A valid measurement line at time `t`: near hover at (0, 0, 2), with a preview of `points`
/// points when given.
fn base_fields(t: f64, state: [f64; 12], points: Option<usize>) -> Vec<(String, String)> {
    let v3 = |i: usize| format!("[{:?},{:?},{:?}]", state[i], state[i + 1], state[i + 2]);
    let mut f = vec![
        ("t".to_string(), format!("{t:?}")),
        ("p".to_string(), v3(0)),
        ("v".to_string(), v3(3)),
        ("eta".to_string(), v3(6)),
        ("omega".to_string(), v3(9)),
    ];
    if let Some(n) = points {
        f.push((
            "preview".into(),
            format!("[{}]", vec!["[0,0,2]"; n].join(",")),
        ));
    }
    f
}

/// The JSON object of `fields` with `edits` applied (the raw ones last, on its text).
fn render(fields: &[(String, String)], edits: &[FieldEdit]) -> String {
    let mut fields = fields.to_vec();
    let mut raw = Vec::new();
    for e in edits {
        let n = fields.len().max(1);
        match e {
            FieldEdit::Value(i, v) if !fields.is_empty() => fields[i % n].1 = v.clone(),
            FieldEdit::Drop(i) if !fields.is_empty() => {
                fields.remove(i % n);
            }
            FieldEdit::Duplicate(i) if !fields.is_empty() => {
                let f = fields[i % n].clone();
                fields.push(f);
            }
            FieldEdit::Rename(i, k) if !fields.is_empty() => fields[i % n].0 = k.clone(),
            FieldEdit::Extra(k, v) => fields.push((k.clone(), v.clone())),
            FieldEdit::Raw(..) => raw.push(e),
            _ => {}
        }
    }
    let mut line = format!(
        "{{{}}}",
        fields
            .iter()
            .map(|(k, v)| format!("\"{k}\": {v}"))
            .collect::<Vec<_>>()
            .join(", ")
    );
    for e in raw {
        if let FieldEdit::Raw(at, delete, insert) = e {
            let chars: Vec<char> = line.chars().collect();
            let i = ((at * chars.len() as f64) as usize).min(chars.len());
            let j = (i + delete).min(chars.len());
            line = chars[..i]
                .iter()
                .chain(insert.chars().collect::<Vec<_>>().iter())
                .chain(&chars[j..])
                .collect();
        }
    }
    line
}

/// Times of a stream: mostly increasing by Ts, sometimes equal, backwards, huge or odd.
fn time_step() -> impl Strategy<Value = f64> {
    prop_oneof![
        8 => Just(0.01),
        1 => Just(0.0),
        1 => Just(-0.01),
        1 => Just(-1e9),
        1 => Just(2e9),
        1 => Just(f64::MIN_POSITIVE),
        1 => -1.0..1.0f64,
    ]
}

/// One line of a stream: a measurement line with edits, or a line of its own.
#[derive(Debug, Clone)]
enum LineCase {
    Edited(f64, [f64; 12], Option<usize>, Vec<FieldEdit>),
    Whole(String),
}

fn state() -> impl Strategy<Value = [f64; 12]> {
    prop_oneof![
        3 => Just([0.0, 0.0, 2.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]),
        2 => proptest::array::uniform12(-3.0..3.0f64),
        1 => proptest::array::uniform12(any::<f64>().prop_filter("finite", |x| x.is_finite())),
    ]
}

fn line_case(hp: usize) -> impl Strategy<Value = LineCase> {
    let points = prop_oneof![
        4 => Just(None),
        2 => Just(Some(hp + 1)),
        1 => (0usize..3 * hp + 3).prop_map(Some),
    ];
    let whole = prop_oneof![
        Just(String::new()),
        Just("   ".to_string()),
        Just("null".to_string()),
        Just("[]".to_string()),
        Just("{}".to_string()),
        Just("\u{feff}{}".to_string()),
        (1usize..3000).prop_map(|n| format!("{}{}", "[".repeat(n), "]".repeat(n))),
        (1usize..3000).prop_map(|n| "{\"t\":".repeat(n)),
        "\\PC{0,200}",
        proptest::collection::vec(any::<u8>(), 0..200)
            .prop_map(|b| String::from_utf8_lossy(&b).into_owned()),
    ];
    prop_oneof![
        6 => (
            time_step(),
            state(),
            points,
            proptest::collection::vec(field_edit(), 0..4)
        )
            .prop_map(|(dt, s, p, e)| LineCase::Edited(dt, s, p, e)),
        1 => whole.prop_map(LineCase::Whole),
    ]
}

/// The controller the replay targets step: hover-small's law (H_p = 20), from memory.
fn replay_law() -> &'static InMemoryLaw {
    static LAW: OnceLock<InMemoryLaw> = OnceLock::new();
    LAW.get_or_init(|| {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../specs/hover-small.toml");
        let text = std::fs::read_to_string(path).expect("specs/hover-small.toml");
        let spec = quadctl_spec::parse_spec(&text, "hover-small.toml").expect("valid");
        InMemoryLaw::new(&spec).expect("designs")
    })
}

/// What `quadctl replay` does with a line, minus the I/O: parse, check the time, step.
/// Checks the column of an error, its message, and the command of an accepted line.
fn replay_line(
    line: &str,
    controller: &mut dyn Controller,
    last_t: &mut Option<f64>,
    messages: Messages,
) -> Result<bool, TestCaseError> {
    let hp = controller.preview_len();
    if line.trim().is_empty() {
        return Ok(false);
    }
    let input = match replay::parse_line(line, hp) {
        Ok(input) => input,
        Err((col, msg)) => {
            prop_assert!(
                col >= 1 && col <= line.chars().count() + 1,
                "column {col} outside {line:?}"
            );
            check_message(messages, "parse_line", &msg)?;
            return Ok(false);
        }
    };
    if let Err(msg) = replay::check_time(input.t, *last_t) {
        check_message(messages, "check_time", &msg)?;
        return Ok(false);
    }
    let m = Measurement {
        p: input.p,
        v: input.v,
        eta: input.eta,
        omega: input.omega,
    };
    let (mut preview, mut yaw) = (Vec::new(), Vec::new());
    if !input.preview_into(&mut preview, &mut yaw) {
        preview = vec![[0.0, 0.0, 2.0]; hp + 1];
    }
    let cmd = controller.step_with_yaw(&m, &preview, &yaw);
    let finite = cmd
        .w_cmd
        .iter()
        .chain(&cmd.moment)
        .chain([&cmd.thrust])
        .all(|x| x.is_finite());
    prop_assert!(
        finite || cmd.status != CommandStatus::Ok,
        "unflagged non-finite command {cmd:?} for {line:?}"
    );
    // The answer is JSON (non-finite numbers become null).
    prop_assert!(serde_json::to_string(&cmd.w_cmd).is_ok());
    *last_t = Some(input.t);
    Ok(true)
}

/// Streams of edited measurement lines through parse, time check and controller step.
fn replay_streams(name: &str, cases: u32, messages: Messages) {
    let hp = replay_law()
        .build::<4>(ObserverKind::Astsmdo)
        .expect("four rotors")
        .preview_len();
    let stream = proptest::collection::vec(line_case(hp), 1..12);
    target(name, cases, stream, |lines, seen| {
        let mut controller = replay_law()
            .build::<4>(ObserverKind::Astsmdo)
            .expect("four rotors");
        let mut last_t = None;
        let mut t = 0.0;
        for case in &lines {
            let line = match case {
                LineCase::Edited(dt, s, points, edits) => {
                    t += dt;
                    render(&base_fields(t, *s, *points), edits)
                }
                LineCase::Whole(l) => l.clone(),
            };
            let accepted = replay_line(&line, &mut controller, &mut last_t, messages)?;
            bump(seen, accepted);
        }
        Ok(())
    });
}

#[test]
fn fuzz_replay_lines() {
    // About 6 lines a stream: the share is of lines.
    replay_streams("replay_lines", cases(3000, 0.26 / 6.0), Messages::Unchecked);
}

/// The same streams with every error message checked: one printable line of bounded length.
#[test]
fn fuzz_replay_messages() {
    replay_streams(
        "replay_messages",
        cases(3000, 0.26 / 6.0),
        Messages::Checked,
    );
}

#[test]
fn fuzz_check_time() {
    let t = prop_oneof![
        any::<f64>(),
        Just(f64::NAN),
        Just(-0.0),
        Just(1e9),
        Just(-1e9),
        Just(1e9 + 1.0)
    ];
    target(
        "check_time",
        cases(5000, 0.04),
        // The last time is one check_time accepted (the replay keeps no other).
        (t, proptest::option::of(-replay::MAX_TIME..replay::MAX_TIME)),
        |(t, last), seen| {
            let r = replay::check_time(t, last);
            bump(seen, r.is_ok());
            match r {
                Ok(()) => {
                    prop_assert!(t.is_finite() && t.abs() <= replay::MAX_TIME);
                    prop_assert!(last.is_none_or(|l| t > l), "{t} after {last:?}");
                }
                Err(m) => check_message(Messages::Checked, "check_time", &m)?,
            }
            Ok(())
        },
    );
}

// ------------------------------------------------------------------ sweep CSV rows

/// One edit of a CSV row seen as its columns.
#[derive(Debug, Clone)]
enum ColumnEdit {
    Value(usize, String),
    Drop(usize),
    Duplicate(usize),
    Raw(f64, String),
}

/// Column values at the edges of what a sweep writes.
const EDGE_CSV: &[&str] = &[
    "",
    " ",
    "0",
    "-0",
    "-1",
    "1e309",
    "-1e309",
    "NaN",
    "nan",
    "inf",
    "-inf",
    "+inf",
    "infinity",
    "1e-400",
    "5e-324",
    "18446744073709551615",
    "18446744073709551616",
    "9223372036854775808",
    "0x10",
    "1_000",
    " 7 ",
    "true",
    "false",
    "TRUE",
    "mpc",
    "mpc+smdo",
    "mpc+stsmdo",
    "mpc+astsmdo",
    "MPC",
    "generated",
    "reference",
    "\"1\"",
    "\0",
    "\u{1b}[31m",
    "é𝄞\u{202e}",
];

fn csv_value() -> impl Strategy<Value = String> {
    prop_oneof![
        4 => proptest::sample::select(EDGE_CSV).prop_map(str::to_string),
        2 => any::<f64>().prop_map(|x| x.to_string()),
        2 => any::<u64>().prop_map(|x| x.to_string()),
        1 => (0u64..200).prop_map(|x| x.to_string()),
        1 => (1usize..400).prop_map(|n| format!("9{}", "0".repeat(n))),
        1 => (1usize..5000).prop_map(|n| "c".repeat(n)),
    ]
}

fn column_edit() -> impl Strategy<Value = ColumnEdit> {
    prop_oneof![
        6 => (0usize..24, csv_value()).prop_map(|(i, v)| ColumnEdit::Value(i, v)),
        1 => (0usize..24).prop_map(ColumnEdit::Drop),
        1 => (0usize..24).prop_map(ColumnEdit::Duplicate),
        1 => (0.0..1.0f64, prop_oneof![Just(",".to_string()), Just("\"".to_string()),
            Just("\r".to_string()), Just("\0".to_string()), any::<char>().prop_map(|c| c.to_string())])
            .prop_map(|(a, s)| ColumnEdit::Raw(a, s)),
    ]
}

/// A row as `quadctl sweep` writes it (the columns of `sweep::CSV_HEADER`).
fn sweep_row(run: usize, seed: u64, controller: &str, counts: [u64; 6]) -> Vec<String> {
    let [samples, failed, limits, invalid_m, invalid_p, clipped] = counts;
    // SampleCounts::degraded's rule, in u128 so that counts at u64's end add up.
    let all_failed = u128::from(failed) + u128::from(invalid_m) + u128::from(invalid_p);
    let degraded =
        samples > 0 && all_failed as f64 > quadctl_sim::DEGRADED_FRACTION * samples as f64;
    [
        run.to_string(),
        seed.to_string(),
        "2".into(),
        "7".into(),
        controller.into(),
        "generated".into(),
        "0.05".into(),
        "0.4".into(),
        "1.2".into(),
        "10".into(),
        "11".into(),
        "12".into(),
        "13".into(),
        "0.2".into(),
        "60".into(),
        "false".into(),
        "0.8".into(),
        samples.to_string(),
        failed.to_string(),
        limits.to_string(),
        invalid_m.to_string(),
        invalid_p.to_string(),
        clipped.to_string(),
        degraded.to_string(),
    ]
    .to_vec()
}

fn apply_columns(mut cols: Vec<String>, edits: &[ColumnEdit]) -> String {
    let mut raw = Vec::new();
    for e in edits {
        let n = cols.len().max(1);
        match e {
            ColumnEdit::Value(i, v) if !cols.is_empty() => cols[i % n] = v.clone(),
            ColumnEdit::Drop(i) if !cols.is_empty() => {
                cols.remove(i % n);
            }
            ColumnEdit::Duplicate(i) if !cols.is_empty() => {
                let c = cols[i % n].clone();
                cols.insert(i % n, c);
            }
            ColumnEdit::Raw(..) => raw.push(e),
            _ => {}
        }
    }
    let mut line = cols.join(",");
    for e in raw {
        if let ColumnEdit::Raw(at, s) = e {
            let chars: Vec<char> = line.chars().collect();
            let i = ((at * chars.len() as f64) as usize).min(chars.len());
            line =
                chars[..i].iter().collect::<String>() + s + &chars[i..].iter().collect::<String>();
        }
    }
    line
}

/// Sample counts as a sweep writes them, realistic or at u64's end.
fn counts() -> impl Strategy<Value = [u64; 6]> {
    prop_oneof![
        3 => Just([6000, 0, 0, 0, 0, 0]),
        2 => proptest::array::uniform6(0u64..7000),
        1 => proptest::array::uniform6(any::<u64>()),
    ]
}

/// Edited rows, every error message checked too.
#[test]
fn fuzz_merge_rows() {
    merge_rows("merge_rows", cases(10_000, 0.13), Messages::Checked);
}

/// Edited sweep rows through `merge::parse_row`.
fn merge_rows(name: &str, cases: u32, messages: Messages) {
    const CONTROLLERS: &[&str] = &["mpc", "mpc+smdo", "mpc+stsmdo", "mpc+astsmdo"];
    let row = (
        0usize..100,
        0u64..10,
        proptest::sample::select(CONTROLLERS),
        counts(),
        proptest::collection::vec(column_edit(), 0..4),
    );
    target(name, cases, row, |(run, seed, c, n, e), seen| {
        let line = apply_columns(sweep_row(run, seed, c, n), &e);
        let r = merge::parse_row(&line);
        bump(seen, r.is_ok());
        match r {
            Ok((o, implementation)) => {
                // What a row says is what it parsed to: `degraded` agrees with the counts,
                // and the columns that name things are among their spellings.
                prop_assert_eq!(o.metrics.degraded(), o.metrics.counts.degraded());
                prop_assert!(!implementation.contains(','));
                prop_assert_eq!(
                    line.split(',').count(),
                    sweep::CSV_HEADER.split(',').count()
                );
            }
            Err(m) => check_message(messages, "parse_row", &m)?,
        }
        Ok(())
    });
}

// ------------------------------------------------------------------ the findings, minimal

/// A JSON string where a number belongs is not echoed whole: a 10 000-character value makes a
/// bounded error (on stderr and in the answer).
#[test]
fn replay_error_of_a_long_string_is_bounded() {
    let line = format!(
        "{{\"t\": \"{}\", \"p\": [0,0,2], \"v\": [0,0,0], \"eta\": [0,0,0], \"omega\": [0,0,0]}}",
        "s".repeat(10_000)
    );
    let (_, msg) = replay::parse_line(&line, 20).map(|_| ()).unwrap_err();
    assert_eq!(message_problem(&msg), None, "{}", &msg[..100]);
}

/// An unknown field whose name holds an escaped NUL (or ESC) is echoed escaped.
#[test]
fn replay_error_of_a_control_character_field_is_escaped() {
    let line = "{\"t\": 0, \"p\": [0,0,2], \"v\": [0,0,0], \"eta\": [0,0,0], \"omega\": [0,0,0], \"\\u0000\": 1}";
    let (_, msg) = replay::parse_line(line, 20).map(|_| ()).unwrap_err();
    assert_eq!(message_problem(&msg), None, "{msg:?}");
}

/// A CSV column holding a control character was echoed raw, a long one whole.
#[test]
fn merge_row_error_is_escaped_and_bounded() {
    let row = |run: &str| {
        format!("{run},1,2,7,mpc,generated,0.05,0.4,1.2,10,11,12,13,0.2,60,false,0.8,6000,0,0,0,0,0,false")
    };
    for bad in [
        "\u{0}0".to_string(),
        "\u{1b}[2J".to_string(),
        "9".repeat(10_000),
    ] {
        let msg = merge::parse_row(&row(&bad)).map(|_| ()).unwrap_err();
        assert_eq!(
            message_problem(&msg),
            None,
            "{:?}",
            &msg.chars().take(80).collect::<String>()
        );
    }
}

/// Counts at u64's end: `SampleCounts::failed` adds them without a check, which panicked in a
/// debug build (`attempt to add with overflow`) and wrapped in a release one; the row is
/// refused before the counts are added.
#[test]
fn merge_row_counts_at_u64_max() {
    let max = u64::MAX;
    let row = format!(
        "0,1,2,7,mpc,generated,0.05,0.4,1.2,10,11,12,13,0.2,60,false,0.8,{max},0,0,{max},{max},0,true"
    );
    let r = std::panic::catch_unwind(|| merge::parse_row(&row).map(|(o, _)| o.metrics.degraded()));
    assert!(r.is_ok(), "parse_row panicked on counts at u64::MAX");
}
