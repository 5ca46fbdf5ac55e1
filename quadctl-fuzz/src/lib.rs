//! quadctl-fuzz: structure-aware generators for quadctl's TOML inputs (specs, scenarios) and
//! the checks every answer to them must pass.
//!
//! The generators start from the shipped files (`specs/*.toml`, `quadctl-spec/specs`, their
//! `scenarios/`) and edit them the way a careless user, a broken tool or a hostile file
//! would: values replaced by edge cases (0, -0, subnormals, 1e308, 300-digit numbers,
//! `nan`/`inf` in every TOML spelling, wrong types, arrays of the wrong length), keys
//! dropped, renamed, duplicated or invented (NUL and other control characters escaped in
//! quoted keys, 300-character keys, unicode), tables dropped or duplicated, and raw bytes
//! inserted, deleted or flipped. The properties live in `tests/`; docs/fuzz.md has the
//! targets, their counts and how to run them.
#![forbid(unsafe_code)]
#![warn(missing_docs)]

use std::path::{Path, PathBuf};

use proptest::prelude::*;

/// Environment variable: the total number of generated inputs across every fuzz target
/// (quadctl-fuzz's and the `quadctl` crate's); unset, each target runs its short CI count.
pub const CASES_VAR: &str = "QUADCTL_FUZZ_CASES";

/// Cases for one target: `share` of [`CASES_VAR`] when it is set, else `ci`.
pub fn cases(ci: u32, share: f64) -> u32 {
    match std::env::var(CASES_VAR)
        .ok()
        .and_then(|v| v.parse::<f64>().ok())
    {
        Some(total) if total > 0.0 => ((total * share).ceil() as u32).max(1),
        _ => ci,
    }
}

/// A proptest configuration of `cases` cases: no persistence file (the regressions found are
/// tests of their own), a bounded shrink.
pub fn config(cases: u32) -> ProptestConfig {
    ProptestConfig {
        cases,
        failure_persistence: None,
        max_shrink_iters: 4096,
        ..ProptestConfig::default()
    }
}

/// Environment variable: set, the runs draw new inputs each time; unset (CI), every run
/// generates the same inputs from proptest's fixed-seed generator, so a run that passed once
/// passes again.
pub const RANDOM_VAR: &str = "QUADCTL_FUZZ_RANDOM";

/// A runner for `config`: deterministic unless [`RANDOM_VAR`] is set.
pub fn runner(config: ProptestConfig) -> proptest::test_runner::TestRunner {
    use proptest::test_runner::{TestRng, TestRunner};
    if std::env::var_os(RANDOM_VAR).is_some() {
        return TestRunner::new(config);
    }
    let rng = TestRng::deterministic_rng(config.rng_algorithm);
    TestRunner::new_with_rng(config, rng)
}

// ------------------------------------------------------------------ the shipped inputs

/// The workspace root.
pub fn workspace() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("quadctl-fuzz sits in the workspace")
        .to_path_buf()
}

/// The `*.toml` files directly in `dir` (relative to the workspace), sorted: (file name, text).
fn tomls(dir: &str) -> Vec<(String, String)> {
    let dir = workspace().join(dir);
    let mut out: Vec<(String, String)> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .map(|p| {
            let text =
                std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
            (p.file_name().unwrap().to_string_lossy().into_owned(), text)
        })
        .collect();
    out.sort();
    out
}

/// Every shipped controller spec: `specs/*.toml` and `quadctl-spec/specs/*.toml`.
pub fn shipped_specs() -> Vec<(String, String)> {
    let mut v = tomls("specs");
    v.extend(tomls("quadctl-spec/specs"));
    v
}

/// Every shipped scenario: `specs/scenarios/*.toml` and `quadctl-spec/specs/scenarios/*.toml`.
pub fn shipped_scenarios() -> Vec<(String, String)> {
    let mut v = tomls("specs/scenarios");
    v.extend(tomls("quadctl-spec/specs/scenarios"));
    v
}

/// Largest H_p the design target sends through the design and a controller step.
pub const SMALL_HP: i64 = 20;

/// `text` with every `hp`, `hu` and `hw` cut to at most [`SMALL_HP`], 5 and hp: a spec
/// whose design takes milliseconds, the rest of it untouched.
pub fn small(text: &str) -> String {
    let mut hp = SMALL_HP;
    let mut out = String::new();
    for line in text.lines() {
        let mut line = line.to_string();
        if let Some((k, v)) = line.split_once('=') {
            let key = k.trim();
            let value = v.split('#').next().unwrap_or("").trim();
            if let (true, Ok(n)) = (["hp", "hu", "hw"].contains(&key), value.parse::<i64>()) {
                let m = match key {
                    "hp" => {
                        hp = n.min(SMALL_HP);
                        hp
                    }
                    "hu" => n.min(5).min(hp),
                    _ => n.min(hp),
                };
                line = format!("{key} = {m}");
            }
        }
        out.push_str(&line);
        out.push('\n');
    }
    out
}

// ------------------------------------------------------------------ values and keys

/// Numbers as TOML spells them at the edges: signed zeros, subnormals, the largest finite,
/// overflowing exponents, every `nan`/`inf`, i64's ends and one past, other radixes, and
/// malformed spellings.
pub const EDGE_NUMBERS: &[&str] = &[
    "0",
    "-0",
    "+0",
    "0.0",
    "-0.0",
    "+0.0",
    "1",
    "-1",
    "2",
    "3",
    "5",
    "10",
    "20",
    "21",
    "1e-320",
    "5e-324",
    "-5e-324",
    "2.2250738585072014e-308",
    "1e-12",
    "1e-300",
    "1e300",
    "1e308",
    "1.7976931348623157e308",
    "-1.7976931348623157e308",
    "1e309",
    "-1e309",
    "1e-400",
    "nan",
    "+nan",
    "-nan",
    "inf",
    "+inf",
    "-inf",
    "9223372036854775807",
    "-9223372036854775808",
    "9223372036854775808",
    "0x7fffffffffffffff",
    "0xffffffffffffffff",
    "0o17",
    "0b101",
    "1_000",
    "1__0",
    "01",
    "1.",
    ".5",
    "1e",
    "0x",
    "1e+",
    "--1",
];

/// Values of the wrong type or shape for any key.
pub const WRONG_TYPES: &[&str] = &[
    "true",
    "false",
    "\"text\"",
    "\"\"",
    "\"nan\"",
    "\"1.0\"",
    "\"\\u0000\"",
    "\"a\\u0000b\\u0007c\\u001bd\\u007f\"",
    "'literal'",
    "\"\"\"multi\nline\"\"\"",
    "\"é𝄞\u{202e}\u{feff}\"",
    "1979-05-27T07:32:00Z",
    "1979-05-27",
    "07:32:00",
    "[]",
    "[1]",
    "[1, 2]",
    "[1, 2, 3, 4]",
    "[1, 2, 3, 4, 5, 6, 7, 8, 9]",
    "[nan, inf, -0.0]",
    "[-inf, 0, 1e308]",
    "[\"a\", 1, 2]",
    "[[1, 2, 3]]",
    "[1, [2], 3]",
    "[true, false, true]",
    "{}",
    "{ a = 1 }",
    "{ kind = \"hover\" }",
    "\"none\"",
    "\"astsmdo\"",
    "\"circle\"",
    "\"on_trajectory\"",
    "\"paper.toml\"",
    "\"no-such-file.toml\"",
    "\"../specs/paper.toml\"",
];

/// A number `digits` long (300 digits is a typical "huge"), as an integer or a float.
fn long_number() -> impl Strategy<Value = String> {
    (1usize..400, any::<bool>(), any::<bool>()).prop_map(|(digits, float, negative)| {
        let mut s = String::new();
        if negative {
            s.push('-');
        }
        s.push('9');
        s.push_str(&"0".repeat(digits - 1));
        if float {
            s.push_str(".5");
        }
        s
    })
}

/// A generated finite or extreme f64, as TOML (Debug keeps a `.0` or an exponent).
fn float() -> impl Strategy<Value = String> {
    any::<f64>().prop_map(|x| {
        if x.is_nan() {
            "nan".to_string()
        } else if x.is_infinite() {
            if x > 0.0 { "inf" } else { "-inf" }.to_string()
        } else {
            format!("{x:?}")
        }
    })
}

/// A number near the range of real parameters: a sign and a decade from 1e-20 to 1e20.
pub fn plausible_float() -> impl Strategy<Value = String> {
    (-20i32..20, 1u32..10, any::<bool>())
        .prop_map(|(e, m, neg)| format!("{}{m}.0e{e}", if neg { "-" } else { "" }))
}

/// A scalar value: an edge number, a generated one, or one of the wrong type.
pub fn scalar() -> impl Strategy<Value = String> {
    prop_oneof![
        4 => proptest::sample::select(EDGE_NUMBERS).prop_map(str::to_string),
        2 => float(),
        2 => plausible_float(),
        1 => any::<i64>().prop_map(|i| i.to_string()),
        1 => (0i64..30).prop_map(|i| i.to_string()),
        1 => long_number(),
        2 => proptest::sample::select(WRONG_TYPES).prop_map(str::to_string),
        1 => "[ -~]{0,12}".prop_map(|s| format!("{s:?}")),
        1 => (1usize..20_000).prop_map(|n| format!("\"{}\"", "x".repeat(n))),
    ]
}

/// Any value: a scalar, or an array of 0..6 scalars (the wrong length as often as not).
pub fn value() -> impl Strategy<Value = String> {
    prop_oneof![
        3 => scalar(),
        1 => proptest::collection::vec(scalar(), 0..6).prop_map(|v| format!("[{}]", v.join(", "))),
    ]
}

/// Keys: bare ones of the format (and near misses), and quoted ones that carry control
/// characters, unicode, dots or 300 characters.
pub fn key() -> impl Strategy<Value = String> {
    prop_oneof![
        4 => proptest::sample::select(KEYS).prop_map(str::to_string),
        1 => "[a-z_]{1,16}",
        1 => proptest::sample::select(ODD_KEYS).prop_map(str::to_string),
        1 => (1usize..600).prop_map(|n| "k".repeat(n)),
        1 => (1usize..600).prop_map(|n| format!("\"{}\\u0000\"", "q".repeat(n))),
        1 => any::<char>().prop_map(|c| format!("\"\\u{{{:x}}}\"", c as u32)),
    ]
}

/// The keys of the spec and scenario formats.
pub const KEYS: &[&str] = &[
    "name",
    "sample_time",
    "precision",
    "vehicle",
    "mass",
    "arm_length",
    "inertia",
    "drag",
    "lift_coefficient",
    "torque_coefficient",
    "gravity",
    "rotor_speed_max",
    "translation",
    "rotation",
    "tref",
    "hp",
    "hu",
    "hw",
    "q",
    "r",
    "constraints",
    "u_min",
    "u_max",
    "du_min",
    "du_max",
    "max_iterations",
    "observer",
    "kind",
    "substeps",
    "discretization",
    "d_hat_max",
    "input",
    "smdo",
    "alpha",
    "filter",
    "stsmdo",
    "alpha1",
    "alpha2",
    "astsmdo",
    "kappa1",
    "kappa2",
    "alpha_m",
    "mu",
    "lambda",
    "alpha1_init",
    "alpha1_max",
    "inversion",
    "thrust",
    "max_tilt",
    "analysis",
    "rotor_time_constant",
    "delay",
    "require",
    "decay_time",
    "error_bound",
    "position",
    "velocity",
    "angle",
    "angle_rate",
    "translation_input",
    "rotation_input",
    "duration",
    "dt",
    "seed",
    "plant",
    "delta_mass",
    "from_spec",
    "initial",
    "p",
    "v",
    "eta",
    "omega",
    "trajectory",
    "point",
    "radius",
    "period",
    "center",
    "wind",
    "model",
    "faults",
    "noise",
    "delay_samples",
    "divergence_error",
];

/// Quoted and odd keys.
pub const ODD_KEYS: &[&str] = &[
    "\"\"",
    "\"a\\u0000b\"",
    "\"\\u0007bell\"",
    "\"\\u001b[31mred\"",
    "\"tab\\there\"",
    "\"line\\nbreak\"",
    "\"\\u007f\"",
    "\"é\"",
    "\"𝄞\"",
    "\"\\u202eevil\"",
    "a.b",
    "vehicle.mass",
    "translation.hp",
    "\"translation\".\"hp\"",
    "1",
    "-",
    "Mass",
    "HP",
];

// ------------------------------------------------------------------ edits of a TOML file

/// One edit of a TOML document, seen as lines: `pick` chooses a line among those the edit
/// applies to (modulo their number).
#[derive(Debug, Clone)]
pub enum Edit {
    /// Replace the value of a `key = value` line.
    Value(usize, String),
    /// Remove a `key = value` line (a missing key).
    Drop(usize),
    /// Repeat a `key = value` line (a duplicate key).
    Duplicate(usize),
    /// Rename the key of a `key = value` line.
    Rename(usize, String),
    /// Insert `key = value` after any line.
    Insert(usize, String, String),
    /// Remove a whole `[table]` and its keys.
    DropTable(usize),
    /// Repeat a whole `[table]` and its keys at the end of the file (a duplicated table).
    DuplicateTable(usize),
    /// Insert a table header (`[name]` or `[[name]]`) after any line.
    Header(usize, String, bool),
    /// Raw bytes: at a relative position, delete some bytes and insert others.
    Bytes(f64, usize, Vec<u8>),
    /// Multiply the numbers of a `key = value` line (a scalar or an array's) by a factor,
    /// keeping integers integers: the same type, another size.
    Scale(usize, f64),
}

/// Snippets for raw insertions: TOML punctuation, control bytes, a BOM, invalid UTF-8.
const BYTE_SNIPPETS: &[&[u8]] = &[
    b"\0",
    b"\x07",
    b"\x1b[2J",
    b"\x7f",
    b"\r",
    b"\r\n",
    b"\n",
    b"\t",
    b"\xef\xbb\xbf",
    b"\xff\xfe",
    b"\xc3",
    b"\xed\xa0\x80",
    b"[",
    b"]",
    b"[[",
    b"=",
    b"\"",
    b"'",
    b"'''",
    b"\"\"\"",
    b"#",
    b".",
    b",",
    b"{",
    b"}",
    b"\\u0000",
    b"\\",
];

fn bytes_edit() -> impl Strategy<Value = Edit> {
    let insert = prop_oneof![
        3 => proptest::sample::select(BYTE_SNIPPETS).prop_map(<[u8]>::to_vec),
        1 => proptest::collection::vec(any::<u8>(), 0..8),
        1 => Just(Vec::new()),
    ];
    (0.0..1.0f64, 0usize..16, insert)
        .prop_map(|(at, delete, insert)| Edit::Bytes(at, delete, insert))
}

/// A table name for an inserted header.
fn table_name() -> impl Strategy<Value = String> {
    prop_oneof![
        proptest::sample::select(
            &[
                "vehicle",
                "translation",
                "rotation",
                "observer",
                "observer.astsmdo",
                "translation.constraints",
                "rotation.constraints",
                "inversion",
                "analysis",
                "error_bound",
                "plant",
                "initial",
                "trajectory",
                "wind",
                "faults",
                "noise",
                "vehicle.mass",
                "name",
                "\"\\u0000\"",
                "a.b.c.d.e.f",
            ][..]
        )
        .prop_map(str::to_string),
        key(),
    ]
}

/// One structural or byte edit.
pub fn edit() -> impl Strategy<Value = Edit> {
    prop_oneof![
        8 => (any::<usize>(), value()).prop_map(|(i, v)| Edit::Value(i, v)),
        2 => any::<usize>().prop_map(Edit::Drop),
        1 => any::<usize>().prop_map(Edit::Duplicate),
        1 => (any::<usize>(), key()).prop_map(|(i, k)| Edit::Rename(i, k)),
        2 => (any::<usize>(), key(), value()).prop_map(|(i, k, v)| Edit::Insert(i, k, v)),
        1 => any::<usize>().prop_map(Edit::DropTable),
        1 => any::<usize>().prop_map(Edit::DuplicateTable),
        1 => (any::<usize>(), table_name(), any::<bool>()).prop_map(|(i, n, a)| Edit::Header(i, n, a)),
        2 => bytes_edit(),
    ]
}

/// 1..=`n` edits.
pub fn edits(n: usize) -> impl Strategy<Value = Vec<Edit>> {
    proptest::collection::vec(edit(), 1..=n)
}

/// Edits that mostly keep a file valid: values replaced by numbers of plausible size and
/// small integers, now and then any edit. What the design and flight targets need, so that
/// most of their inputs get past the validator with odd but accepted values.
pub fn gentle_edits(n: usize) -> impl Strategy<Value = Vec<Edit>> {
    let gentle = prop_oneof![
        6 => (any::<usize>(), plausible_float()).prop_map(|(i, v)| Edit::Value(i, v)),
        3 => (any::<usize>(), (1i64..25).prop_map(|i| i.to_string())).prop_map(|(i, v)| Edit::Value(i, v)),
        1 => (any::<usize>(), proptest::collection::vec(plausible_float(), 3..=3))
            .prop_map(|(i, v)| Edit::Value(i, format!("[{}]", v.join(", ")))),
        1 => any::<usize>().prop_map(Edit::Drop),
        1 => edit(),
        8 => (any::<usize>(), prop_oneof![0.01..100.0f64, -2.0..2.0f64]).prop_map(|(i, f)| Edit::Scale(i, f)),
    ];
    proptest::collection::vec(gentle, 1..=n)
}

fn is_header(line: &str) -> bool {
    line.trim_start().starts_with('[')
}

fn is_entry(line: &str) -> bool {
    let t = line.trim_start();
    !t.starts_with('#') && !t.starts_with('[') && t.contains('=')
}

/// The lines `pick` chooses from.
fn chosen(lines: &[String], pick: usize, f: fn(&str) -> bool) -> Option<usize> {
    let idx: Vec<usize> = (0..lines.len()).filter(|&i| f(&lines[i])).collect();
    (!idx.is_empty()).then(|| idx[pick % idx.len()])
}

/// The line range of the table whose header `pick` chooses: the header and its entries.
fn table_block(lines: &[String], pick: usize) -> Option<std::ops::Range<usize>> {
    let start = chosen(lines, pick, is_header)?;
    let end = (start + 1..lines.len())
        .find(|&i| is_header(&lines[i]))
        .unwrap_or(lines.len());
    Some(start..end)
}

/// `text` with `edits` applied in order (bytes edits on the bytes, so they may leave
/// invalid UTF-8: the result is bytes).
pub fn apply(text: &str, edits: &[Edit]) -> Vec<u8> {
    let mut bytes = text.as_bytes().to_vec();
    for e in edits {
        if let Edit::Bytes(at, delete, insert) = e {
            let i = ((*at * bytes.len() as f64) as usize).min(bytes.len());
            let j = (i + delete).min(bytes.len());
            bytes.splice(i..j, insert.iter().copied());
            continue;
        }
        let text = String::from_utf8_lossy(&bytes);
        let mut lines: Vec<String> = text.split('\n').map(str::to_string).collect();
        match e {
            Edit::Value(i, v) => {
                if let Some(l) = chosen(&lines, *i, is_entry) {
                    let k = lines[l].split_once('=').map_or("", |(k, _)| k).to_string();
                    lines[l] = format!("{k}= {v}");
                }
            }
            Edit::Drop(i) => {
                if let Some(l) = chosen(&lines, *i, is_entry) {
                    lines.remove(l);
                }
            }
            Edit::Duplicate(i) => {
                if let Some(l) = chosen(&lines, *i, is_entry) {
                    let copy = lines[l].clone();
                    lines.insert(l + 1, copy);
                }
            }
            Edit::Rename(i, k) => {
                if let Some(l) = chosen(&lines, *i, is_entry) {
                    let v = lines[l].split_once('=').map_or("", |(_, v)| v).to_string();
                    lines[l] = format!("{k} ={v}");
                }
            }
            Edit::Insert(i, k, v) => {
                let l = (i % (lines.len() + 1)).min(lines.len());
                lines.insert(l, format!("{k} = {v}"));
            }
            Edit::DropTable(i) => {
                if let Some(r) = table_block(&lines, *i) {
                    lines.drain(r);
                }
            }
            Edit::DuplicateTable(i) => {
                if let Some(r) = table_block(&lines, *i) {
                    let copy: Vec<String> = lines[r].to_vec();
                    lines.extend(copy);
                }
            }
            Edit::Header(i, name, array) => {
                let l = (i % (lines.len() + 1)).min(lines.len());
                let h = if *array {
                    format!("[[{name}]]")
                } else {
                    format!("[{name}]")
                };
                lines.insert(l, h);
            }
            Edit::Scale(i, f) => {
                if let Some(l) = chosen(&lines, *i, is_entry) {
                    if let Some((k, v)) = lines[l].split_once('=') {
                        let v = v.split('#').next().unwrap_or("");
                        lines[l] = format!("{k}= {}", scale(v, *f));
                    }
                }
            }
            Edit::Bytes(..) => unreachable!("handled above"),
        }
        bytes = lines.join("\n").into_bytes();
    }
    bytes
}

/// The numbers of a value's text times `f` (integers rounded and kept integers); anything
/// else unchanged.
fn scale(value: &str, f: f64) -> String {
    let one = |t: &str| -> String {
        let t = t.trim();
        if let Ok(i) = t.parse::<i64>() {
            let y = (i as f64 * f).round();
            if y.is_finite() && y.abs() < 1e15 {
                return format!("{}", y as i64);
            }
        }
        match t.parse::<f64>() {
            Ok(x) if x.is_finite() => format!("{:?}", x * f),
            _ => t.to_string(),
        }
    };
    let v = value.trim();
    match v.strip_prefix('[').and_then(|v| v.strip_suffix(']')) {
        Some(inner) => format!(
            "[{}]",
            inner.split(',').map(one).collect::<Vec<_>>().join(", ")
        ),
        None => one(v),
    }
}

// ------------------------------------------------------------------ messages

/// Longest error message accepted, in characters (without the file name and position): the
/// longest legitimate one, an unknown key's list of the known keys, is about 300.
pub const MAX_MESSAGE_CHARS: usize = 600;

/// Why `message` is not fit to print on one terminal line, if it is not: a control
/// character (NUL, ESC, a newline, ...) or more than `max` characters.
pub fn message_problem(message: &str, max: usize) -> Option<String> {
    let bidi = |c: char| matches!(c, '\u{202a}'..='\u{202e}' | '\u{2066}'..='\u{2069}');
    if let Some(c) = message.chars().find(|&c| c.is_control() || bidi(c)) {
        return Some(format!(
            "raw control or bidi character U+{:04X} in the message",
            c as u32
        ));
    }
    let n = message.chars().count();
    (n > max).then(|| format!("{n} characters, more than {max}"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn small_cuts_horizons_only() {
        let s = small("[translation]\nhp = 150  # H_p\nhu = 30\nhw = 40\nq = 1.0\n");
        assert_eq!(s, "[translation]\nhp = 20\nhu = 5\nhw = 20\nq = 1.0\n");
    }

    #[test]
    fn edits_do_what_they_say() {
        let t = "a = 1\n[x]\nb = 2\n[y]\nc = 3";
        let s = |e: Edit| String::from_utf8(apply(t, &[e])).unwrap();
        assert_eq!(
            s(Edit::Value(1, "nan".into())),
            "a = 1\n[x]\nb = nan\n[y]\nc = 3"
        );
        assert_eq!(s(Edit::Drop(0)), "[x]\nb = 2\n[y]\nc = 3");
        assert_eq!(s(Edit::DropTable(1)), "a = 1\n[x]\nb = 2");
        assert_eq!(
            s(Edit::DuplicateTable(0)),
            "a = 1\n[x]\nb = 2\n[y]\nc = 3\n[x]\nb = 2"
        );
        assert_eq!(
            s(Edit::Bytes(0.0, 1, b"\0".to_vec())),
            "\0 = 1\n[x]\nb = 2\n[y]\nc = 3"
        );
        assert_eq!(s(Edit::Scale(2, 2.5)), "a = 1\n[x]\nb = 2\n[y]\nc = 8");
        let v = String::from_utf8(apply("v = [1.0, 2, x] # c", &[Edit::Scale(0, 0.5)])).unwrap();
        assert_eq!(v, "v = [0.5, 1, x]");
    }

    #[test]
    fn messages_with_control_characters_or_too_long_are_caught() {
        assert!(message_problem("x: expected a number, found 1", 100).is_none());
        assert!(message_problem("unknown key `a\0b`", 100).is_some());
        assert!(message_problem("\x1b[31m", 100).is_some());
        assert!(message_problem(&"9".repeat(301), 300).is_some());
    }
}
