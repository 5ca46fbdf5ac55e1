//! Structured TOML documents through the whole front end: random documents of
//! tables, keys and values of every TOML type, and typed mutations of `specs/paper.toml`, go
//! through `parse_spec` and, when they validate, through quadctl-codegen's `generate`. Never
//! a panic; every rejection names the problem: a spec error of a well-formed document names a
//! key, a design error names its spec key or subsystem.
//!
//! (`fuzz.rs` covers arbitrary bytes, text and line edits; this file builds documents as
//! trees, so most of them are well-formed TOML and many are valid specs with odd values.)

use proptest::prelude::*;
use quadctl_spec::{parse_spec, Spec, PAPER_SPEC};
use toml_edit::{DocumentMut, Item, Value as TomlValue};

// ------------------------------------------------------------------ the document model

/// A TOML value.
#[derive(Debug, Clone)]
enum V {
    Int(i64),
    Float(f64),
    Bool(bool),
    Str(String),
    Date(&'static str),
    Array(Vec<V>),
    Inline(Vec<(String, V)>),
}

/// A table: its key/value entries, then its sub-tables (`[parent.child]`).
#[derive(Debug, Clone, Default)]
struct T {
    entries: Vec<(String, V)>,
    tables: Vec<(String, T)>,
}

fn key_text(k: &str) -> String {
    let bare = !k.is_empty()
        && k.chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-');
    if bare {
        k.to_string()
    } else {
        string_text(k)
    }
}

fn string_text(s: &str) -> String {
    let mut out = String::from("\"");
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '\n' => out.push_str("\\n"),
            c if (c as u32) < 0x20 || c == '\u{7f}' => {
                out.push_str(&format!("\\u{:04X}", c as u32))
            }
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

fn value_text(v: &V) -> String {
    match v {
        V::Int(i) => i.to_string(),
        V::Float(x) if x.is_nan() => "nan".into(),
        V::Float(x) if x.is_infinite() => if *x > 0.0 { "inf" } else { "-inf" }.into(),
        // Debug keeps a `.0` or an exponent, so the text stays a TOML float.
        V::Float(x) => format!("{x:?}"),
        V::Bool(b) => b.to_string(),
        V::Str(s) => string_text(s),
        V::Date(d) => (*d).to_string(),
        V::Array(a) => format!(
            "[{}]",
            a.iter().map(value_text).collect::<Vec<_>>().join(", ")
        ),
        V::Inline(t) => format!(
            "{{ {} }}",
            t.iter()
                .map(|(k, v)| format!("{} = {}", key_text(k), value_text(v)))
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}

fn render(t: &T) -> String {
    let mut out = String::new();
    render_into(t, &[], &mut out);
    out
}

fn render_into(t: &T, path: &[String], out: &mut String) {
    if !path.is_empty() {
        let header: Vec<String> = path.iter().map(|k| key_text(k)).collect();
        out.push_str(&format!("\n[{}]\n", header.join(".")));
    }
    for (k, v) in &t.entries {
        out.push_str(&format!("{} = {}\n", key_text(k), value_text(v)));
    }
    for (k, sub) in &t.tables {
        let mut p = path.to_vec();
        p.push(k.clone());
        render_into(sub, &p, out);
    }
}

/// The model of a parsed document (tables as tables, everything else as values).
fn from_document(doc: &DocumentMut) -> T {
    from_table(doc.as_table())
}

fn from_table(t: &toml_edit::Table) -> T {
    let mut out = T::default();
    for (k, item) in t.iter() {
        match item {
            Item::Table(sub) => out.tables.push((k.to_string(), from_table(sub))),
            Item::Value(v) => out.entries.push((k.to_string(), from_value(v))),
            // Arrays of tables do not occur in the specs; keep the key with a marker value.
            _ => out.entries.push((k.to_string(), V::Bool(true))),
        }
    }
    out
}

fn from_value(v: &TomlValue) -> V {
    match v {
        TomlValue::Integer(i) => V::Int(*i.value()),
        TomlValue::Float(f) => V::Float(*f.value()),
        TomlValue::Boolean(b) => V::Bool(*b.value()),
        TomlValue::String(s) => V::Str(s.value().clone()),
        TomlValue::Datetime(_) => V::Date("1979-05-27T07:32:00Z"),
        TomlValue::Array(a) => V::Array(a.iter().map(from_value).collect()),
        TomlValue::InlineTable(t) => V::Inline(
            t.iter()
                .map(|(k, v)| (k.to_string(), from_value(v)))
                .collect(),
        ),
    }
}

// ------------------------------------------------------------------ strategies

/// Every key of the spec format (so random documents hit real paths), plus odd ones.
const KEYS: &[&str] = &[
    "name",
    "sample_time",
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
    "Mass",
    "h p",
    "",
    "é",
    "translation.hp",
    "1",
];

fn key() -> impl Strategy<Value = String> {
    prop_oneof![
        4 => proptest::sample::select(KEYS).prop_map(str::to_string),
        1 => "[a-z_]{1,10}",
    ]
}

const WORDS: &[&str] = &[
    "paper",
    "none",
    "smdo",
    "stsmdo",
    "astsmdo",
    "euler",
    "semi_implicit",
    "projection",
    "norm",
    "commanded",
    "realized",
    "",
    "x",
    "ASTSMDO",
];

fn float() -> impl Strategy<Value = f64> {
    prop_oneof![
        Just(f64::NAN),
        Just(f64::INFINITY),
        Just(f64::NEG_INFINITY),
        Just(0.0),
        Just(-0.0),
        Just(f64::MIN_POSITIVE),
        Just(f64::MAX),
        Just(1e-300),
        (-1e3..1e3f64),
        (-30.0..30.0f64).prop_map(|e| 10f64.powf(e)),
    ]
}

fn int() -> impl Strategy<Value = i64> {
    prop_oneof![
        Just(i64::MIN),
        Just(i64::MAX),
        Just(-1),
        Just(0),
        Just(1),
        Just(2000),
        Just(2001),
        (0..200i64),
        (-5..3000i64),
    ]
}

fn scalar() -> impl Strategy<Value = V> {
    prop_oneof![
        int().prop_map(V::Int),
        float().prop_map(V::Float),
        any::<bool>().prop_map(V::Bool),
        prop_oneof![
            proptest::sample::select(WORDS).prop_map(str::to_string),
            "\\PC{0,12}",
        ]
        .prop_map(V::Str),
        Just(V::Date("1979-05-27T07:32:00Z")),
        Just(V::Date("07:32:00")),
    ]
}

fn value() -> impl Strategy<Value = V> {
    scalar().prop_recursive(3, 16, 4, |inner| {
        prop_oneof![
            proptest::collection::vec(inner.clone(), 0..5).prop_map(V::Array),
            // The spec's 3-vectors, numeric, so per-axis values often type-check.
            proptest::collection::vec(float().prop_map(V::Float), 3).prop_map(V::Array),
            proptest::collection::vec((key(), inner), 0..4).prop_map(V::Inline),
        ]
    })
}

fn table(depth: u32) -> BoxedStrategy<T> {
    let entries = proptest::collection::vec((key(), value()), 0..6);
    if depth == 0 {
        entries
            .prop_map(|entries| T {
                entries,
                tables: Vec::new(),
            })
            .boxed()
    } else {
        (
            entries,
            proptest::collection::vec((key(), table(depth - 1)), 0..4),
        )
            .prop_map(|(entries, tables)| T { entries, tables })
            .boxed()
    }
}

/// Typed edits of a document tree (indices are taken modulo what exists).
#[derive(Debug, Clone)]
enum Edit {
    /// Replace an entry's value.
    Set(usize, V),
    /// Scale a numeric entry (keeps its type, so the spec often still validates).
    Scale(usize, f64),
    /// Remove an entry.
    Remove(usize),
    /// Add an entry to a table.
    Insert(usize, String, V),
    /// Rename an entry.
    Rename(usize, String),
    /// Replace a table by a value (`observer = 5`).
    Flatten(usize, V),
    /// Move an entry into another table.
    Move(usize, usize),
    /// Set a design-relevant key of `[translation]` or `[rotation]` (or `sample_time`) to a
    /// value of the right type, in or at the edge of its range: valid specs with odd designs.
    Tune(&'static str, &'static str, V),
}

fn edit() -> impl Strategy<Value = Edit> {
    let scale = prop_oneof![
        Just(0.0),
        Just(-1.0),
        Just(2.0),
        Just(10.0),
        Just(1e-9),
        Just(1e9),
        Just(f64::NAN),
        (0.01..100.0f64),
    ];
    prop_oneof![
        2 => (any::<usize>(), value()).prop_map(|(i, v)| Edit::Set(i, v)),
        4 => (any::<usize>(), scale).prop_map(|(i, s)| Edit::Scale(i, s)),
        1 => any::<usize>().prop_map(Edit::Remove),
        1 => (any::<usize>(), key(), value()).prop_map(|(i, k, v)| Edit::Insert(i, k, v)),
        1 => (any::<usize>(), key()).prop_map(|(i, k)| Edit::Rename(i, k)),
        1 => (any::<usize>(), scalar()).prop_map(|(i, v)| Edit::Flatten(i, v)),
        1 => (any::<usize>(), any::<usize>()).prop_map(|(i, j)| Edit::Move(i, j)),
        4 => tune(),
    ]
}

fn tune() -> impl Strategy<Value = Edit> {
    let table = proptest::sample::select(&["translation", "rotation"][..]);
    let positive = |lo: f64, hi: f64| (lo..hi).prop_map(|e| V::Float(10f64.powf(e)));
    prop_oneof![
        (
            table.clone(),
            proptest::sample::select(&["hp", "hu"][..]),
            1..60i64
        )
            .prop_map(|(t, k, v)| Edit::Tune(t, k, V::Int(v))),
        (table.clone(), 1..20i64).prop_map(|(t, v)| Edit::Tune(t, "hw", V::Int(v))),
        (
            table.clone(),
            proptest::sample::select(&["q", "r"][..]),
            positive(-14.0, 8.0)
        )
            .prop_map(|(t, k, v)| Edit::Tune(t, k, v)),
        (table.clone(), positive(-4.0, 4.0)).prop_map(|(t, v)| Edit::Tune(t, "tref", v)),
        positive(-4.0, 0.0).prop_map(|v| Edit::Tune("", "sample_time", v)),
    ]
}

/// Paths to every table (root first) of a tree, as index paths.
fn table_paths(t: &T, prefix: &mut Vec<usize>, out: &mut Vec<Vec<usize>>) {
    out.push(prefix.clone());
    for (i, (_, sub)) in t.tables.iter().enumerate() {
        prefix.push(i);
        table_paths(sub, prefix, out);
        prefix.pop();
    }
}

fn table_at<'a>(t: &'a mut T, path: &[usize]) -> &'a mut T {
    match path.split_first() {
        None => t,
        Some((&i, rest)) => table_at(&mut t.tables[i].1, rest),
    }
}

fn apply(doc: &mut T, edit: &Edit) {
    let mut tables = Vec::new();
    table_paths(doc, &mut Vec::new(), &mut tables);
    // (table path, entry index) of every entry.
    let mut entries = Vec::new();
    for p in &tables {
        let n = table_at(doc, p).entries.len();
        entries.extend((0..n).map(|e| (p.clone(), e)));
    }
    let entry = |i: usize| entries.get(i % entries.len().max(1)).cloned();
    match edit {
        Edit::Set(i, v) => {
            if let Some((p, e)) = entry(*i) {
                table_at(doc, &p).entries[e].1 = v.clone();
            }
        }
        Edit::Scale(i, s) => {
            if let Some((p, e)) = entry(*i) {
                let v = &mut table_at(doc, &p).entries[e].1;
                scale(v, *s);
            }
        }
        Edit::Remove(i) => {
            if let Some((p, e)) = entry(*i) {
                table_at(doc, &p).entries.remove(e);
            }
        }
        Edit::Insert(i, k, v) => {
            let p = tables[i % tables.len()].clone();
            table_at(doc, &p).entries.push((k.clone(), v.clone()));
        }
        Edit::Rename(i, k) => {
            if let Some((p, e)) = entry(*i) {
                table_at(doc, &p).entries[e].0 = k.clone();
            }
        }
        Edit::Flatten(i, v) => {
            let p = &tables[i % tables.len()];
            if let Some((&last, parent)) = p.split_last() {
                let parent = table_at(doc, parent);
                let (k, _) = parent.tables.remove(last);
                parent.entries.push((k, v.clone()));
            }
        }
        Edit::Move(i, j) => {
            if let Some((p, e)) = entry(*i) {
                let item = table_at(doc, &p).entries.remove(e);
                let q = tables[j % tables.len()].clone();
                table_at(doc, &q).entries.push(item);
            }
        }
        Edit::Tune(table, key, v) => {
            let target = if table.is_empty() {
                Some(doc)
            } else {
                doc.tables
                    .iter_mut()
                    .find(|(k, _)| k == table)
                    .map(|(_, t)| t)
            };
            if let Some(t) = target {
                match t.entries.iter_mut().find(|(k, _)| k == key) {
                    Some(entry) => entry.1 = v.clone(),
                    None => t.entries.push((key.to_string(), v.clone())),
                }
            }
        }
    }
}

fn scale(v: &mut V, s: f64) {
    match v {
        V::Float(x) => *x *= s,
        V::Int(i) => {
            let y = (*i as f64 * s).round();
            *i = if y.is_finite() {
                y.clamp(-1e18, 1e18) as i64
            } else {
                0
            };
        }
        V::Array(a) => a.iter_mut().for_each(|x| scale(x, s)),
        _ => {}
    }
}

// ------------------------------------------------------------------ the property

/// The top-level keys of the format: errors about missing keys name these paths.
const TOP: &[&str] = &[
    "name",
    "sample_time",
    "vehicle",
    "translation",
    "rotation",
    "observer",
    "inversion",
    "analysis",
];

/// Parse, and when valid, generate; check that every failure names what is wrong.
fn check(text: &str) -> Result<(), TestCaseError> {
    let well_formed = text.parse::<DocumentMut>().is_ok();
    let spec = match parse_spec(text, "doc.toml") {
        Ok(spec) => spec,
        Err(errors) => {
            prop_assert!(!errors.errors.is_empty());
            for e in &errors.errors {
                prop_assert!(!e.expected.is_empty(), "{e:?}");
                if well_formed {
                    // A document that is TOML: every error is about a key, and the key is
                    // one of the format's or one the document holds.
                    prop_assert!(!e.key.is_empty(), "no key in {e}\n{text}");
                    let top = e.key.split(['.', '[']).next().unwrap_or("");
                    prop_assert!(
                        TOP.contains(&top) || text.contains(top) || e.key.starts_with('"'),
                        "{e} names `{top}`, which is neither in the format nor the document"
                    );
                }
            }
            return Ok(());
        }
    };
    generate(&spec)
}

/// Largest control horizon sent through `generate` here: an unconstrained H_u = 2000 design
/// takes tens of seconds in a debug build (quadctl-codegen's checks test the large sizes).
const MAX_GENERATED_HU: usize = 300;

fn generate(spec: &Spec) -> Result<(), TestCaseError> {
    if spec.translation.hu.max(spec.rotation.hu) > MAX_GENERATED_HU {
        return Ok(());
    }
    match quadctl_codegen::generate(spec) {
        Ok(code) => {
            prop_assert!(code.starts_with("// @generated by quadctl-codegen"));
        }
        Err(e) => {
            match &e {
                quadctl_codegen::Error::Design { key, message } => {
                    prop_assert!(!key.is_empty() && !message.is_empty(), "{e:?}");
                }
                quadctl_codegen::Error::NotPositiveDefinite { subsystem, .. } => {
                    prop_assert!(subsystem == "translation" || subsystem == "rotation");
                }
                other => prop_assert!(false, "a validated spec gave {other:?}"),
            }
            prop_assert!(!e.to_string().is_empty());
        }
    }
    Ok(())
}

fn paper_tree() -> T {
    let doc: DocumentMut = PAPER_SPEC.parse().expect("the paper spec is TOML");
    from_document(&doc)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 1024, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn random_documents_are_rejected_by_name(doc in table(2)) {
        check(&render(&doc))?;
    }

    #[test]
    fn mutated_paper_specs_parse_generate_or_name_the_problem(
        edits in proptest::collection::vec(edit(), 1..4)
    ) {
        let mut doc = paper_tree();
        for e in &edits {
            apply(&mut doc, e);
        }
        check(&render(&doc))?;
    }
}

#[test]
fn the_model_round_trips_the_paper_spec() {
    // The tree renders back to a document that parses to the same spec: mutations start from
    // the real file, not from a lossy copy.
    let text = render(&paper_tree());
    assert_eq!(parse_spec(&text, "paper.toml"), Ok(Spec::paper()));
}

#[test]
fn the_mutations_reach_the_compiler() {
    // The property above is not vacuous: a fair share of the mutated specs validate and are
    // compiled (or refused by the design), the rest are rejected by the validator.
    use proptest::strategy::ValueTree;
    let mut runner = proptest::test_runner::TestRunner::deterministic();
    let strategy = proptest::collection::vec(edit(), 1..4);
    let (mut valid, mut compiled, mut refused) = (0, 0, 0);
    for _ in 0..200 {
        let edits = strategy
            .new_tree(&mut runner)
            .expect("the strategy generates")
            .current();
        let mut doc = paper_tree();
        for e in &edits {
            apply(&mut doc, e);
        }
        if let Ok(spec) = parse_spec(&render(&doc), "doc.toml") {
            valid += 1;
            match quadctl_codegen::generate(&spec) {
                Ok(_) => compiled += 1,
                Err(_) => refused += 1,
            }
        }
    }
    eprintln!("{valid} of 200 valid: {compiled} compiled, {refused} refused by the design");
    assert!(valid >= 40, "only {valid} of 200 mutated specs validate");
    assert!(
        compiled >= 20,
        "only {compiled} of 200 mutated specs compile"
    );
}
