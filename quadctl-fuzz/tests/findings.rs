//! What the spec and scenario fuzz targets found, each as its minimal input: messages that
//! carried raw control characters or grew with the input. Each failed before the reader
//! escaped and cut the text it quotes; the last (the rendered snippet, in error.rs) is open.

use quadctl_fuzz::{message_problem, workspace, MAX_MESSAGE_CHARS};
use quadctl_spec::{parse_scenario_in, parse_spec, PAPER_SCENARIO, PAPER_SPEC};

fn messages(r: Result<(), quadctl_spec::SpecErrors>) -> Vec<String> {
    r.expect_err("the input is refused")
        .errors
        .iter()
        .map(|e| e.to_string())
        .collect()
}

fn assert_printable(ms: &[String]) {
    for m in ms {
        assert_eq!(message_problem(m, MAX_MESSAGE_CHARS), None, "{m:?}");
    }
}

/// An unknown key `"a\u0000b"`: the key was quoted with its NUL raw.
#[test]
fn an_unknown_key_with_a_nul_is_escaped() {
    let text = format!("\"a\\u0000b\" = 0\n{PAPER_SPEC}");
    let ms = messages(parse_spec(&text, "s.toml").map(|_| ()));
    assert_printable(&ms);
    assert!(ms[0].contains("unknown key `a\\u{0}b`"), "{}", ms[0]);
}

/// A table named `"\u001b[2J"` (ESC: clears a terminal) in a scenario.
#[test]
fn an_unknown_table_with_an_escape_is_escaped() {
    let text = format!("{PAPER_SCENARIO}\n[\"\\u001b[2J\"]\n");
    let dir = workspace().join("specs");
    assert_printable(&messages(
        parse_scenario_in(&text, "s.toml", &dir).map(|_| ()),
    ));
}

/// A 600-character quoted key: the key path in the message had all of it.
#[test]
fn a_long_key_is_cut() {
    let text = format!("\"{}\\u0000\" = 0\n{PAPER_SPEC}", "q".repeat(600));
    let ms = messages(parse_spec(&text, "s.toml").map(|_| ()));
    assert_printable(&ms);
    assert!(ms[0].chars().count() < 400, "{}", ms[0]);
}

/// A 700-character bare key, likewise.
#[test]
fn a_long_bare_key_is_cut() {
    let text = format!("{} = 0\n{PAPER_SPEC}", "k".repeat(700));
    assert_printable(&messages(parse_spec(&text, "s.toml").map(|_| ())));
}

/// A `plant.from_spec` path of 2000 characters: the message quoted it twice, whole.
#[test]
fn a_long_from_spec_path_is_cut() {
    let text = PAPER_SCENARIO.replacen(
        "[plant]",
        &format!("[plant]\nfrom_spec = \"{}\"", "x".repeat(2000)),
        1,
    );
    let dir = workspace().join("specs");
    assert_printable(&messages(
        parse_scenario_in(&text, "s.toml", &dir).map(|_| ()),
    ));
}

/// Numbers of 300 digits are quoted cut, as every value is (this held before; kept as the
/// issue's example).
#[test]
fn a_300_digit_number_is_cut() {
    let big = format!("9{}", "0".repeat(299));
    for v in [big.clone(), format!("{big}.5")] {
        let text = PAPER_SPEC.replacen("mass = 5.0", &format!("mass = {v}"), 1);
        let ms = messages(parse_spec(&text, "s.toml").map(|_| ()));
        assert_printable(&ms);
        assert!(ms.iter().all(|m| m.chars().count() < 300), "{ms:?}");
    }
}

/// The rustc-style rendering shows the offending source line without its control characters:
/// a NUL or ESC in the file does not reach the terminal.
#[test]
fn the_rendered_snippet_escapes_control_characters() {
    let text = format!("{PAPER_SPEC}\nx = \u{1b}[2J\n");
    let errors = parse_spec(&text, "s.toml").expect_err("a syntax error");
    for line in errors.render(&text).lines() {
        let bad = line.chars().find(|&c| c.is_control() && c != '\t');
        assert_eq!(bad, None, "{line:?}");
    }
}
