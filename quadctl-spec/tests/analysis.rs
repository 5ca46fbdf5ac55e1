//! The optional `[analysis]` table: its defaults, a full table, and every rejected value
//! named by key and line.

use std::fs;
use std::path::Path;

use quadctl_spec::*;

/// The paper spec with `table` appended as its `[analysis]` table.
fn with_analysis(table: &str) -> String {
    format!("{PAPER_SPEC}\n[analysis]\n{table}\n")
}

/// 1-based line of the last line of `src` that starts with `prefix` (the appended table comes
/// after the paper's `[vehicle] mass`).
fn line_of(src: &str, prefix: &str) -> usize {
    let lines: Vec<&str> = src.lines().collect();
    lines
        .iter()
        .rposition(|l| l.starts_with(prefix))
        .unwrap_or_else(|| panic!("no line starts with {prefix:?}"))
        + 1
}

/// The errors of `src` as (key, line, column, expected, found, suggestion).
fn errors(src: &str) -> Vec<(String, usize, usize, String, String, Option<String>)> {
    parse_spec(src, "a.toml")
        .expect_err("the spec must be rejected")
        .errors
        .into_iter()
        .map(|e| (e.key, e.line, e.column, e.expected, e.found, e.suggestion))
        .collect()
}

/// The single error of `src`, with its key and line checked; returns (column, expected, found).
fn one_error(src: &str, key: &str, line_prefix: &str) -> (usize, String, String) {
    let errs = errors(src);
    assert_eq!(errs.len(), 1, "{errs:?}");
    let (k, line, column, expected, found, _) = errs.into_iter().next().unwrap();
    assert_eq!((k.as_str(), line), (key, line_of(src, line_prefix)));
    (column, expected, found)
}

#[test]
fn absent_table_takes_the_defaults() {
    let s = Spec::paper();
    assert_eq!(
        s.analysis,
        AnalysisSpec {
            rotor_time_constant: 0.01,
            mass: [5.0, 5.0],
            delay: 0,
            require: false,
            decay_time: 15.0,
            // A tenth of the 12.26 N each rotor carries at hover.
            ripple_max: 0.1 * 5.0 * 9.81 / 4.0,
        }
    );
    assert_eq!(s.analysis, AnalysisSpec::default_for(s.vehicle.mass));
    assert_eq!(DEFAULT_ROTOR_TIME_CONSTANT, 0.01);
    // An empty table is the same as none.
    let empty = parse_spec(&with_analysis(""), "a.toml").expect("an empty table is valid");
    assert_eq!(empty, s);
}

#[test]
fn shipped_specs_read_the_defaults() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../specs");
    let mut n = 0;
    for entry in fs::read_dir(dir).expect("specs dir exists") {
        let p = entry.expect("dir entry").path();
        if p.extension().is_some_and(|x| x == "toml") {
            let s = load_spec(&p).expect("shipped specs parse");
            if p.ends_with("robust.toml") {
                // The tuned spec certifies what it was tuned for.
                assert_eq!(s.analysis.mass, [4.0, 10.0]);
                assert_eq!(s.analysis.delay, 3);
                assert!(s.analysis.require);
                continue;
            }
            if p.ends_with("hummingbird.toml") || p.ends_with("hexarotor.toml") {
                // A vehicle of its own: its rotors' lag and the payload it certifies for.
                assert_eq!(s.analysis.mass, [0.5, 0.6]);
                assert_eq!(s.analysis.rotor_time_constant, 0.005);
                continue;
            }
            assert_eq!(
                s.analysis,
                AnalysisSpec::default_for(s.vehicle.mass),
                "{}",
                p.display()
            );
            n += 1;
        }
    }
    assert!(n >= 4);
}

#[test]
fn default_mass_follows_the_vehicle() {
    let src = PAPER_SPEC.replacen("mass = 5.0", "mass = 4.25", 1);
    let s = parse_spec(&src, "a.toml").expect("valid");
    assert_eq!(s.vehicle.mass, 4.25);
    assert_eq!(s.analysis.mass, [4.25, 4.25]);
}

#[test]
fn a_full_table_is_read() {
    let src =
        with_analysis("rotor_time_constant = 0.02\nmass = [4.5, 7.0]\ndelay = 3\nrequire = true\ndecay_time = 4.0\nripple_max = 2.0");
    let s = parse_spec(&src, "a.toml").expect("valid");
    assert_eq!(
        s.analysis,
        AnalysisSpec {
            rotor_time_constant: 0.02,
            mass: [4.5, 7.0],
            delay: 3,
            require: true,
            decay_time: 4.0,
            ripple_max: 2.0,
        }
    );
    // Everything else is the paper's.
    assert_eq!(
        Spec {
            analysis: Spec::paper().analysis,
            ..s
        },
        Spec::paper()
    );
}

#[test]
fn edge_values_and_other_spellings_are_accepted() {
    // Integers for numbers, lo == hi, the delay limit, an inline table.
    let src = with_analysis(&format!(
        "rotor_time_constant = 1\nmass = [6, 6]\ndelay = {MAX_ANALYSIS_DELAY}"
    ));
    let a = parse_spec(&src, "a.toml").expect("valid").analysis;
    assert_eq!(
        (a.rotor_time_constant, a.mass, a.delay, a.require),
        (1.0, [6.0, 6.0], 50, false)
    );
    let inline = PAPER_SPEC.replacen(
        "[vehicle]",
        "analysis = { delay = 2, require = true }\n\n[vehicle]",
        1,
    );
    let a = parse_spec(&inline, "a.toml").expect("valid").analysis;
    assert_eq!((a.mass, a.delay, a.require), ([5.0, 5.0], 2, true));
}

#[test]
fn mass_lo_above_hi_is_rejected_at_lo() {
    let src = with_analysis("mass = [7.0, 4.5]");
    let (column, expected, found) = one_error(&src, "analysis.mass[0]", "mass = [7.0");
    assert_eq!(
        (column, expected.as_str(), found.as_str()),
        (9, "a value <= mass[1] (4.5)", "7.0")
    );
}

#[test]
fn non_positive_values_are_rejected() {
    let src = with_analysis("mass = [-1.0, 4.5]");
    let (_, expected, found) = one_error(&src, "analysis.mass[0]", "mass = [-1.0");
    assert_eq!(
        (expected.as_str(), found.as_str()),
        ("a number > 0", "-1.0")
    );

    let src = with_analysis("mass = [1.0, 0]");
    let (column, expected, _) = one_error(&src, "analysis.mass[1]", "mass = [1.0, 0]");
    assert_eq!((column, expected.as_str()), (14, "a number > 0"));

    for bad in ["-0.01", "0", "0.0", "nan", "inf"] {
        let src = with_analysis(&format!("rotor_time_constant = {bad}"));
        let (column, _, found) = one_error(
            &src,
            "analysis.rotor_time_constant",
            "rotor_time_constant =",
        );
        assert_eq!((column, found.as_str()), (23, bad));
    }

    let src = with_analysis("delay = -1");
    let (_, expected, found) = one_error(&src, "analysis.delay", "delay = -1");
    assert_eq!(
        (expected.as_str(), found.as_str()),
        ("an integer in 0..=50", "-1")
    );
}

#[test]
fn delay_must_be_an_integer_within_the_limit() {
    for (bad, found) in [
        ("1.5", "a float 1.5"),
        ("2.0", "a float 2.0"),
        ("\"2\"", "a string \"2\""),
        ("51", "51"),
    ] {
        let src = with_analysis(&format!("delay = {bad}"));
        let (column, expected, f) = one_error(&src, "analysis.delay", "delay =");
        assert_eq!(
            (column, expected.as_str(), f.as_str()),
            (9, "an integer in 0..=50", found),
            "{bad}"
        );
    }
}

#[test]
fn unknown_keys_get_a_suggestion() {
    let src = with_analysis("rotor_time_constnt = 0.02\nrequired = true\nbanana = 1");
    let errs = errors(&src);
    let got: Vec<(&str, usize, Option<&str>)> = errs
        .iter()
        .map(|(k, line, _, _, _, s)| (k.as_str(), *line, s.as_deref()))
        .collect();
    assert_eq!(
        got,
        [
            (
                "analysis.rotor_time_constnt",
                line_of(&src, "rotor_time_constnt"),
                Some("rotor_time_constant")
            ),
            (
                "analysis.required",
                line_of(&src, "required"),
                Some("require")
            ),
            ("analysis.banana", line_of(&src, "banana"), None),
        ]
    );
    assert_eq!(
        errs[0].3,
        "a key of [analysis]: rotor_time_constant, mass, delay, require, decay_time, ripple_max"
    );
    assert_eq!(errs[0].4, "unknown key `rotor_time_constnt`");
    // A misspelt table name is an unknown top-level key.
    let src = PAPER_SPEC.replacen("[vehicle]", "[analysys]\ndelay = 1\n\n[vehicle]", 1);
    let errs = errors(&src);
    assert_eq!(errs.len(), 1, "{errs:?}");
    assert_eq!(
        (errs[0].0.as_str(), errs[0].5.as_deref()),
        ("analysys", Some("analysis"))
    );
}

#[test]
fn wrong_types_are_rejected() {
    let cases: [(&str, &str, &str, &str); 6] = [
        (
            "require = 1",
            "analysis.require",
            "a boolean",
            "an integer 1",
        ),
        (
            "require = \"yes\"",
            "analysis.require",
            "a boolean",
            "a string \"yes\"",
        ),
        (
            "mass = 5.0",
            "analysis.mass",
            "an array of 2 numbers",
            "a float 5.0",
        ),
        (
            "mass = [4.0, 5.0, 6.0]",
            "analysis.mass",
            "an array of 2 numbers",
            "an array of 3 elements",
        ),
        (
            "mass = [4.0, \"x\"]",
            "analysis.mass[1]",
            "a number > 0",
            "a string \"x\"",
        ),
        (
            "rotor_time_constant = true",
            "analysis.rotor_time_constant",
            "a number > 0",
            "a boolean true",
        ),
    ];
    for (line, key, expected, found) in cases {
        let src = with_analysis(line);
        let (_, e, f) = one_error(&src, key, line);
        assert_eq!((e.as_str(), f.as_str()), (expected, found), "{line}");
    }
    // The table itself must be a table.
    let src = PAPER_SPEC.replacen("[vehicle]", "analysis = 3\n\n[vehicle]", 1);
    let (_, e, f) = one_error(&src, "analysis", "analysis = 3");
    assert_eq!((e.as_str(), f.as_str()), ("a table", "an integer 3"));
}

#[test]
fn every_error_is_reported_at_once() {
    let src = with_analysis(
        "rotor_time_constant = -1\nmass = [7.0, 4.5]\ndelay = 0.5\nrequire = \"no\"\nmas = 1",
    );
    let got: Vec<(String, usize)> = errors(&src)
        .into_iter()
        .map(|(k, line, ..)| (k, line))
        .collect();
    let at = |p: &str| line_of(&src, p);
    assert_eq!(
        got,
        [
            (
                "analysis.rotor_time_constant".into(),
                at("rotor_time_constant")
            ),
            ("analysis.mass[0]".into(), at("mass = [7.0")),
            ("analysis.delay".into(), at("delay")),
            ("analysis.require".into(), at("require")),
            ("analysis.mas".into(), at("mas = 1")),
        ]
    );
}

#[test]
fn an_invalid_vehicle_mass_is_reported_once() {
    // Without `analysis.mass` the default comes from the vehicle: a bad vehicle mass is one
    // error, not a second one under [analysis].
    let src = PAPER_SPEC.replacen("mass = 5.0", "mass = -5.0", 1);
    let errs = errors(&src);
    assert_eq!(errs.len(), 1, "{errs:?}");
    assert_eq!(errs[0].0, "vehicle.mass");
    // With it, the analysis is still checked.
    let src = format!("{src}\n[analysis]\nmass = [3.0, 2.0]\n");
    let keys: Vec<String> = errors(&src).into_iter().map(|e| e.0).collect();
    assert_eq!(keys, ["vehicle.mass", "analysis.mass[0]"]);
}
