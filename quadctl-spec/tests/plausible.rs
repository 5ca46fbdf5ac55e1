//! The plausibility bounds, driven with generated values over 600 decades: a number is accepted
//! exactly when it is inside its documented range, and a refusal names the key, its line and
//! column, and the way to change the value. The bounds on constraints (0 inside) and the error
//! cap are checked here too.

use proptest::prelude::*;
use quadctl_spec::{parse_spec, plausible, MAX_ERRORS, PAPER_SPEC};

/// `PAPER_SPEC` with the first `key = …` line after `[section]` (root: "") set to `value`,
/// and the 1-based line it is on.
fn with(section: &str, key: &str, value: &str) -> (String, usize) {
    let mut out = String::new();
    let mut here = section.is_empty();
    let mut at = 0;
    for (i, line) in PAPER_SPEC.lines().enumerate() {
        let t = line.trim_start();
        if t.starts_with('[') {
            here = t.starts_with(&format!("[{section}]"));
        }
        if here && at == 0 && t.starts_with(&format!("{key} ")) {
            out.push_str(&format!("{key} = {value}\n"));
            at = i + 1;
        } else {
            out.push_str(line);
            out.push('\n');
        }
    }
    assert!(at > 0, "no {key} in [{section}]");
    (out, at)
}

/// The keys under test: (section, key, range).
const KEYS: [(&str, &str, (f64, f64)); 8] = [
    ("", "sample_time", plausible::SAMPLE_TIME),
    ("translation", "r", plausible::R),
    ("rotation", "q", plausible::Q),
    ("translation", "tref", plausible::TREF),
    ("vehicle", "mass", plausible::MASS),
    ("vehicle", "inertia", plausible::INERTIA),
    ("vehicle", "lift_coefficient", plausible::LIFT_COEFFICIENT),
    ("vehicle", "gravity", plausible::GRAVITY),
];

proptest! {
    #![proptest_config(ProptestConfig { cases: 400, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn a_number_is_accepted_exactly_inside_its_range(k in 0..KEYS.len(), exp in -300.0f64..300.0) {
        let (section, key, (lo, hi)) = KEYS[k];
        let x = 10f64.powf(exp);
        let value = if key == "inertia" { format!("[{x:e}, 0.3125, 0.625]") } else { format!("{x:e}") };
        let (text, line) = with(section, key, &value);
        match parse_spec(&text, "p.toml") {
            // Inside: accepted unless the design of the number is refused elsewhere (a spec is
            // checked as a whole; only this key's own error matters here).
            Ok(_) => prop_assert!((lo..=hi).contains(&x), "{key} = {x:e} accepted"),
            Err(errors) => {
                let full = if section.is_empty() { key.to_string() } else { format!("{section}.{key}") };
                let own: Vec<_> = errors.errors.iter().filter(|e| e.key.starts_with(&full)).collect();
                if (lo..=hi).contains(&x) {
                    prop_assert!(own.is_empty(), "{key} = {x:e} refused: {errors}");
                } else {
                    prop_assert_eq!(own.len(), 1, "{}", errors);
                    let e = own[0];
                    prop_assert_eq!(e.line, line);
                    prop_assert!(e.column > key.len(), "{}", e);
                    let way = if x < lo { "make it larger" } else { "make it smaller" };
                    prop_assert!(e.found.contains(way), "{}", e);
                }
            }
        }
    }

    #[test]
    fn constraint_bounds_must_admit_zero(lo in -5.0f64..5.0, hi in -5.0f64..5.0) {
        let spec = quadctl_spec::PAPER_CONSTRAINED_SPEC;
        let text = spec
            .replace("u_min = [-2.0, -2.0, -3.0]", &format!("u_min = [{lo:?}, -2.0, -3.0]"))
            .replace("u_max = [2.0, 2.0, 6.0]", &format!("u_max = [{hi:?}, 2.0, 6.0]"));
        prop_assert_ne!(&text, spec);
        let ok = parse_spec(&text, "c.toml").is_ok();
        prop_assert_eq!(ok, lo <= 0.0 && hi >= 0.0 && lo <= hi, "u in [{}, {}]", lo, hi);
    }
}

#[test]
fn errors_past_the_cap_are_counted_in_one_last_error() {
    let mut text = PAPER_SPEC.to_string();
    for k in 0..(3 * MAX_ERRORS) {
        text.push_str(&format!("junk_{k} = 1\n"));
    }
    let errors = parse_spec(&text, "p.toml").unwrap_err();
    assert_eq!(errors.errors.len(), MAX_ERRORS + 1);
    let last = errors.errors.last().unwrap();
    assert!(
        last.found.contains(&format!("{} more", 2 * MAX_ERRORS)),
        "{last}"
    );
    // It points at the first error not shown.
    let line = PAPER_SPEC.lines().count() + MAX_ERRORS + 1;
    assert_eq!(last.line, line, "{last}");
}
