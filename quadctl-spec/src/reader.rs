//! Typed, spanned reading of a parsed TOML document, collecting every error.
//!
//! A [`Section`] wraps one table and remembers which keys the schema asked for; its
//! [`Section::finish`] reports the keys nobody asked for, with a "did you mean".
//! Getters return `None` when the value is missing (and required) or invalid; the error is
//! already recorded in [`Ctx`], so callers only substitute placeholders that never escape
//! (any recorded error turns the whole parse into `Err`).

use std::ops::Range;

use toml_edit::{Document, Item, TableLike, Value};

use crate::error::{SpecError, SpecWarning};
use crate::limits::MAX_ERRORS;
use crate::model::Vec3;

/// Where errors are collected while one file is read.
/// Parse `source` as TOML and read it with `read`, collecting every error. `placeholder` stands
/// in for the value when errors were recorded (it is never returned).
pub(crate) fn parse_with<T>(
    source: &str,
    file: &str,
    read: impl FnOnce(&mut Ctx<'_>, &mut Section<'_>) -> Option<T>,
    placeholder: fn() -> T,
) -> Result<T, crate::SpecErrors> {
    parse_with_warnings(source, file, read, placeholder).map(|(value, _)| value)
}

/// [`parse_with`], with the warnings of a file that parsed.
pub(crate) fn parse_with_warnings<T>(
    source: &str,
    file: &str,
    read: impl FnOnce(&mut Ctx<'_>, &mut Section<'_>) -> Option<T>,
    placeholder: fn() -> T,
) -> Result<(T, Vec<SpecWarning>), crate::SpecErrors> {
    let mut ctx = Ctx::new(source, file);
    let doc = match Document::parse(source) {
        Ok(doc) => doc,
        Err(e) => {
            ctx.syntax(&e);
            return ctx.finish(placeholder());
        }
    };
    let mut root = Section::root(doc.as_table());
    let value = read(&mut ctx, &mut root);
    root.finish(&mut ctx);
    ctx.finish(value.unwrap_or_else(placeholder))
}

pub(crate) struct Ctx<'s> {
    file: &'s str,
    source: &'s str,
    errors: Vec<SpecError>,
    /// Errors past [`MAX_ERRORS`], counted but not located (locating each is O(file)).
    omitted: usize,
    /// The span of the first of them.
    first_omitted: Option<Range<usize>>,
    /// Warnings, in the order found.
    warnings: Vec<SpecWarning>,
}

impl<'s> Ctx<'s> {
    pub(crate) fn new(source: &'s str, file: &'s str) -> Self {
        Ctx {
            file,
            source,
            errors: Vec::new(),
            omitted: 0,
            first_omitted: None,
            warnings: Vec::new(),
        }
    }

    /// Record a warning at `span`.
    pub(crate) fn warn(&mut self, key: &str, span: Range<usize>, message: impl Into<String>) {
        let w = SpecWarning::new(self.file, self.source, key, span, message);
        self.warnings.push(w);
    }

    /// Record an error at `span`.
    pub(crate) fn error(
        &mut self,
        key: &str,
        span: Range<usize>,
        expected: impl Into<String>,
        found: impl Into<String>,
    ) {
        self.error_with(key, span, expected, found, None);
    }

    /// Record an error with lines that go with it ([`SpecError::notes`]), kept whole: each is
    /// built from bounded parts (another file's errors, say).
    pub(crate) fn error_with_notes(
        &mut self,
        key: &str,
        span: Range<usize>,
        expected: impl Into<String>,
        found: impl Into<String>,
        notes: Vec<String>,
    ) {
        let before = self.errors.len();
        self.error_with(key, span, expected, found, None);
        if let Some(e) = self.errors.get_mut(before) {
            e.notes = notes;
        }
    }

    /// Record an error with an optional suggestion.
    pub(crate) fn error_with(
        &mut self,
        key: &str,
        span: Range<usize>,
        expected: impl Into<String>,
        found: impl Into<String>,
        suggestion: Option<String>,
    ) {
        if self.errors.len() >= MAX_ERRORS {
            self.omitted += 1;
            self.first_omitted.get_or_insert(span);
            return;
        }
        // Every `found` is bounded and printable, whichever reader built it (a path of a
        // `from_spec`, say, can be any length and carry any character).
        let found = truncate(&found.into(), MAX_FOUND_CHARS);
        let e = SpecError::new(self.file, self.source, key, span, expected, found)
            .with_suggestion(suggestion);
        self.errors.push(e);
    }

    /// Record a TOML syntax error (toml_edit stops at the first one).
    pub(crate) fn syntax(&mut self, err: &toml_edit::TomlError) {
        let span = err.span().unwrap_or(0..0);
        let message = one_line(err.message());
        // toml_edit writes "what went wrong, expected X": split it into our two fields.
        let (mut found, expected) = match message.split_once(", expected ") {
            Some((what, list)) => (what.to_owned(), format!("valid TOML ({list})")),
            None => (message.clone(), "valid TOML".to_owned()),
        };
        if found == "duplicate key" && !span.is_empty() {
            found = format!("duplicate key `{}`", self.text(&span));
        }
        self.error("", span, expected, found);
    }

    /// The source text of `span`, on one line and truncated for messages.
    pub(crate) fn text(&self, span: &Range<usize>) -> String {
        let span = crate::error::clamp_span(self.source, span.clone());
        let text = self.source[span].lines().next().unwrap_or("");
        truncate(text, 40)
    }

    /// What a value is, for "found ...": its type and (for scalars) its text.
    pub(crate) fn describe_value(&self, value: &Value) -> String {
        let raw = || value.span().map_or_else(String::new, |s| self.text(&s));
        match value {
            Value::String(s) => format!("a string {}", truncate(&format!("{:?}", s.value()), 40)),
            Value::Integer(_) => format!("an integer {}", raw()),
            Value::Float(_) => format!("a float {}", raw()),
            Value::Boolean(b) => format!("a boolean {}", b.value()),
            Value::Datetime(d) => format!("a datetime {}", d.value()),
            Value::Array(a) if a.len() == 1 => "an array of 1 element".to_owned(),
            Value::Array(a) => format!("an array of {} elements", a.len()),
            Value::InlineTable(_) => "an inline table".to_owned(),
        }
    }

    /// What an item is, for "found ...".
    pub(crate) fn describe(&self, item: &Item) -> String {
        match item {
            Item::None => "nothing".to_owned(),
            Item::Value(v) => self.describe_value(v),
            Item::Table(_) => "a table".to_owned(),
            Item::ArrayOfTables(_) => "an array of tables".to_owned(),
        }
    }

    /// The parsed value and the warnings if no error was recorded, else every error in file
    /// order.
    pub(crate) fn finish<T>(
        mut self,
        value: T,
    ) -> Result<(T, Vec<SpecWarning>), crate::SpecErrors> {
        if self.errors.is_empty() {
            self.warnings.sort_by_key(|w| w.span.start);
            Ok((value, self.warnings))
        } else {
            // Stable: errors at one position keep the order they were found in.
            self.errors.sort_by_key(|e| e.span.start);
            if let Some(span) = self.first_omitted.take() {
                let n = self.omitted;
                self.errors.push(SpecError::new(
                    self.file,
                    self.source,
                    "",
                    span.start..span.start,
                    format!("at most {MAX_ERRORS} errors shown per file"),
                    format!("{n} more from here on, not shown; fix the ones above first"),
                ));
            }
            Err(crate::SpecErrors {
                errors: self.errors,
            })
        }
    }
}

fn one_line(s: &str) -> String {
    s.split_whitespace().collect::<Vec<_>>().join(" ")
}

/// Most characters of a key shown in a message (longer ones are cut with `…`).
const MAX_KEY_CHARS: usize = 40;
/// Most characters of an error's `found` (what the file holds, as described).
const MAX_FOUND_CHARS: usize = 240;

/// Whether `c` must not reach a terminal raw: a control character (NUL, ESC, a newline, ...)
/// or a bidirectional override, which would reorder the text around it.
fn unprintable(c: char) -> bool {
    c.is_control() || matches!(c, '\u{202a}'..='\u{202e}' | '\u{2066}'..='\u{2069}')
}

/// Text from an input, made fit for a one-line message: control characters and
/// bidirectional overrides escaped (`\u{0}`, `\t`), then cut to `max_chars` characters with
/// `…`. What the spec and scenario readers do to every value they quote; other readers (replay
/// lines, CSV rows) use it for theirs.
///
/// ```
/// assert_eq!(quadctl_spec::printable("a\u{1b}[2J", 40), "a\\u{1b}[2J");
/// assert_eq!(quadctl_spec::printable(&"x".repeat(50), 3), "xxx…");
/// ```
pub fn printable(s: &str, max_chars: usize) -> String {
    truncate(s, max_chars)
}

/// `s` for a one-line message: unprintable characters escaped (`\u{0}`, `\t`), then cut to
/// `max_chars` characters with `…`. Text from the file (keys, values) goes through here, so a
/// message is one printable line of bounded length whatever the file holds.
fn truncate(s: &str, max_chars: usize) -> String {
    let mut out = String::new();
    let mut shown = 0;
    for c in s.chars() {
        // An escape is kept whole or left out, never cut in the middle.
        let piece: String = if unprintable(c) {
            c.escape_default().collect()
        } else {
            c.to_string()
        };
        let n = piece.chars().count();
        if shown + n > max_chars {
            out.push('…');
            return out;
        }
        out.push_str(&piece);
        shown += n;
    }
    out
}

/// The closest of `candidates` to `word`, if it is close enough to be a plausible typo.
pub(crate) fn suggest<'a>(
    word: &str,
    candidates: impl IntoIterator<Item = &'a str>,
) -> Option<String> {
    let lower = word.to_lowercase();
    let mut best: Option<(usize, f64, &str)> = None;
    for c in candidates {
        let distance = strsim::damerau_levenshtein(&lower, c);
        let similarity = strsim::jaro_winkler(&lower, c);
        // Short names tolerate one edit, longer ones two; a shared long prefix
        // (`rotor_speed` for `rotor_speed_max`) also counts.
        let limit = if c.chars().count() <= 3 { 1 } else { 2 };
        let close = (distance <= limit && distance < c.chars().count())
            || (lower.chars().count() >= 4 && similarity >= 0.9);
        if close && best.is_none_or(|(d, s, _)| (distance, -similarity) < (d, -s)) {
            best = Some((distance, similarity, c));
        }
    }
    best.map(|(_, _, c)| c.to_owned())
}

/// A rule a number must satisfy once it is known to be finite.
#[derive(Clone, Copy)]
pub(crate) struct Rule {
    /// The predicate on a finite value.
    pub(crate) ok: fn(f64) -> bool,
    /// "a number > 0", used as the `expected` text.
    pub(crate) text: &'static str,
    /// A plausibility range `lo..=hi` checked after `ok`: a value outside is told which way to
    /// change (`limits` holds the ranges, FORMAT.md documents them).
    pub(crate) range: Option<(f64, f64)>,
}

impl Rule {
    pub(crate) const FINITE: Rule = Rule {
        ok: |_| true,
        text: "a finite number",
        range: None,
    };
    pub(crate) const POSITIVE: Rule = Rule {
        ok: |x| x > 0.0,
        text: "a number > 0",
        range: None,
    };
    pub(crate) const NON_NEGATIVE: Rule = Rule {
        ok: |x| x >= 0.0,
        text: "a number >= 0",
        range: None,
    };
    /// (0, 1]: an efficiency.
    pub(crate) const FRACTION: Rule = Rule {
        ok: |x| x > 0.0 && x <= 1.0,
        text: "a number in (0, 1]",
        range: None,
    };
    /// A positive number within the plausibility range `range` (the text names it).
    pub(crate) const fn plausible(lo: f64, hi: f64, text: &'static str) -> Rule {
        Rule {
            ok: |x| x > 0.0,
            text,
            range: Some((lo, hi)),
        }
    }
    /// (0, π/2): a tilt limit.
    pub(crate) const TILT: Rule = Rule {
        ok: |x| x > 0.0 && x < std::f64::consts::FRAC_PI_2,
        text: "an angle in (0, pi/2) rad",
        range: None,
    };
}

/// `N` numbers with the span of each component (a scalar's span repeated).
#[derive(Clone)]
pub(crate) struct Spanned<const N: usize> {
    pub(crate) value: [f64; N],
    pub(crate) spans: [Range<usize>; N],
}

/// A 3-vector with the span of each component.
pub(crate) type Spanned3 = Spanned<3>;

/// One key's value, with its dotted path and span.
pub(crate) struct Entry<'d> {
    pub(crate) item: &'d Item,
    pub(crate) path: String,
    pub(crate) span: Range<usize>,
}

impl<'d> Entry<'d> {
    fn type_error(&self, ctx: &mut Ctx<'_>, expected: &str) {
        let found = ctx.describe(self.item);
        ctx.error(&self.path, self.span.clone(), expected, found);
    }

    /// A finite number (integers accepted) satisfying `rule`.
    pub(crate) fn number(&self, ctx: &mut Ctx<'_>, rule: Rule) -> Option<f64> {
        match self.item.as_value() {
            Some(v) => number_value(ctx, &self.path, v, self.span.clone(), rule),
            None => {
                self.type_error(ctx, rule.text);
                None
            }
        }
    }

    /// An integer in `lo..=hi`; `range` is the text shown (e.g. `1..=hp (150)`).
    pub(crate) fn integer(&self, ctx: &mut Ctx<'_>, lo: i64, hi: i64, range: &str) -> Option<i64> {
        let expected = format!("an integer in {range}");
        match self.item.as_value() {
            Some(Value::Integer(i)) => {
                let v = *i.value();
                if (lo..=hi).contains(&v) {
                    Some(v)
                } else {
                    let found = ctx.text(&self.span);
                    ctx.error(&self.path, self.span.clone(), expected, found);
                    None
                }
            }
            _ => {
                self.type_error(ctx, &expected);
                None
            }
        }
    }

    /// A string.
    pub(crate) fn string(&self, ctx: &mut Ctx<'_>, expected: &str) -> Option<&'d str> {
        match self.item.as_value() {
            Some(Value::String(s)) => Some(s.value().as_str()),
            _ => {
                self.type_error(ctx, expected);
                None
            }
        }
    }

    /// One of a fixed set of spellings.
    pub(crate) fn choice<T: Copy>(
        &self,
        ctx: &mut Ctx<'_>,
        options: &[(&'static str, T)],
    ) -> Option<T> {
        let names: Vec<&str> = options.iter().map(|(n, _)| *n).collect();
        let expected = format!(
            "one of {}",
            names
                .iter()
                .map(|n| format!("\"{n}\""))
                .collect::<Vec<_>>()
                .join(", ")
        );
        let s = self.string(ctx, &expected)?;
        if let Some((_, v)) = options.iter().find(|(n, _)| *n == s) {
            return Some(*v);
        }
        let found = truncate(&format!("{s:?}"), 40);
        let suggestion = suggest(s, names.iter().copied());
        ctx.error_with(&self.path, self.span.clone(), expected, found, suggestion);
        None
    }

    /// A 3-vector of numbers satisfying `rule`; with `scalar_ok` a single number stands for
    /// all three components.
    pub(crate) fn vec3(&self, ctx: &mut Ctx<'_>, rule: Rule, scalar_ok: bool) -> Option<Spanned3> {
        let expected = if scalar_ok {
            "a number or an array of 3 numbers"
        } else {
            "an array of 3 numbers"
        };
        match self.item.as_value() {
            Some(Value::Array(a)) if a.len() == 3 => self.elements(ctx, a, rule),
            Some(v @ (Value::Integer(_) | Value::Float(_))) if scalar_ok => {
                let x = number_value(ctx, &self.path, v, self.span.clone(), rule)?;
                Some(Spanned3 {
                    value: [x; 3],
                    spans: [self.span.clone(), self.span.clone(), self.span.clone()],
                })
            }
            _ => {
                self.type_error(ctx, expected);
                None
            }
        }
    }

    /// An array of exactly `N` numbers satisfying `rule`.
    pub(crate) fn array<const N: usize>(
        &self,
        ctx: &mut Ctx<'_>,
        rule: Rule,
    ) -> Option<Spanned<N>> {
        match self.item.as_value() {
            Some(Value::Array(a)) if a.len() == N => self.elements(ctx, a, rule),
            _ => {
                self.type_error(ctx, &format!("an array of {N} numbers"));
                None
            }
        }
    }

    /// The numbers of an array already known to hold `N` elements; each bad element is an
    /// error of its own (`key[i]`).
    fn elements<const N: usize>(
        &self,
        ctx: &mut Ctx<'_>,
        a: &toml_edit::Array,
        rule: Rule,
    ) -> Option<Spanned<N>> {
        let mut out = Spanned {
            value: [0.0; N],
            spans: std::array::from_fn(|_| 0..0),
        };
        let mut ok = true;
        for (i, v) in a.iter().enumerate().take(N) {
            let span = v.span().unwrap_or_else(|| self.span.clone());
            let path = format!("{}[{i}]", self.path);
            match number_value(ctx, &path, v, span.clone(), rule) {
                Some(x) => out.value[i] = x,
                None => ok = false,
            }
            out.spans[i] = span;
        }
        ok.then_some(out)
    }

    /// A rotor position: 2 or 3 finite numbers (x, y[, z]); z is accepted and not used.
    pub(crate) fn position(&self, ctx: &mut Ctx<'_>, rule: Rule) -> Option<[f64; 2]> {
        match self.item.as_value() {
            Some(Value::Array(a)) if a.len() == 2 => {
                self.elements::<2>(ctx, a, rule).map(|s| s.value)
            }
            Some(Value::Array(a)) if a.len() == 3 => self
                .elements::<3>(ctx, a, rule)
                .map(|s| [s.value[0], s.value[1]]),
            _ => {
                self.type_error(ctx, "an array of 2 or 3 numbers (x, y[, z]) in m");
                None
            }
        }
    }

    /// An array of tables (`[[key]]`), one section per table (paths `key[0]`, `key[1]`, ...).
    pub(crate) fn tables(&self, ctx: &mut Ctx<'_>) -> Option<Vec<Section<'d>>> {
        match self.item {
            Item::ArrayOfTables(a) => Some(
                a.iter()
                    .enumerate()
                    .map(|(i, t)| Section {
                        path: format!("{}[{i}]", self.path),
                        table: Some(t as &dyn TableLike),
                        anchor: t.span().unwrap_or_else(|| self.span.clone()),
                        known: Vec::new(),
                        aliases: Vec::new(),
                        check_unknown: true,
                    })
                    .collect(),
            ),
            _ => {
                self.type_error(ctx, "an array of tables ([[...]] headers)");
                None
            }
        }
    }

    /// A boolean.
    pub(crate) fn boolean(&self, ctx: &mut Ctx<'_>) -> Option<bool> {
        match self.item.as_value() {
            Some(Value::Boolean(b)) => Some(*b.value()),
            _ => {
                self.type_error(ctx, "a boolean");
                None
            }
        }
    }

    /// A table (standard, dotted or inline) as a section.
    pub(crate) fn section(&self, ctx: &mut Ctx<'_>, anchor: Range<usize>) -> Option<Section<'d>> {
        match self.item.as_table_like() {
            Some(t) => Some(Section {
                path: self.path.clone(),
                table: Some(t),
                anchor,
                known: Vec::new(),
                aliases: Vec::new(),
                check_unknown: true,
            }),
            None => {
                self.type_error(ctx, "a table");
                None
            }
        }
    }
}

fn number_value(
    ctx: &mut Ctx<'_>,
    path: &str,
    value: &Value,
    span: Range<usize>,
    rule: Rule,
) -> Option<f64> {
    let x = match value {
        Value::Float(f) => *f.value(),
        // i64 → f64 rounds beyond 2^53; no physical parameter needs that precision.
        Value::Integer(i) => *i.value() as f64,
        _ => {
            let found = ctx.describe_value(value);
            ctx.error(path, span, rule.text, found);
            return None;
        }
    };
    if !x.is_finite() {
        let found = ctx.text(&span);
        ctx.error(path, span, "a finite number", found);
        return None;
    }
    if !(rule.ok)(x) {
        let found = ctx.text(&span);
        ctx.error(path, span, rule.text, found);
        return None;
    }
    if let Some((lo, hi)) = rule.range {
        if !(lo..=hi).contains(&x) {
            let way = if x < lo {
                format!("too small: make it larger, at least {lo:e}")
            } else {
                format!("too large: make it smaller, at most {hi:e}")
            };
            let found = format!("{} ({way})", ctx.text(&span));
            ctx.error(path, span, rule.text, found);
            return None;
        }
    }
    Some(x)
}

/// One table being read; `table` is `None` for an absent optional table (every key
/// then takes its default).
pub(crate) struct Section<'d> {
    path: String,
    table: Option<&'d dyn TableLike>,
    /// Where "missing key" errors point: the table's name, or the file start for the root.
    anchor: Range<usize>,
    known: Vec<&'static str>,
    /// Old names still read, not listed among the known keys.
    aliases: Vec<&'static str>,
    check_unknown: bool,
}

impl<'d> Section<'d> {
    /// The document root.
    pub(crate) fn root(table: &'d toml_edit::Table) -> Self {
        Section {
            path: String::new(),
            table: Some(table),
            anchor: 0..0,
            known: Vec::new(),
            aliases: Vec::new(),
            check_unknown: true,
        }
    }

    /// The dotted path of `key` in this table.
    pub(crate) fn path_of(&self, key: &str) -> String {
        let key = if !key.is_empty()
            && key
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
        {
            key.to_owned()
        } else {
            format!("{key:?}")
        };
        let key = truncate(&key, MAX_KEY_CHARS);
        if self.path.is_empty() {
            key
        } else {
            format!("{}.{key}", self.path)
        }
    }

    /// Look `key` up, recording it as known.
    pub(crate) fn get(&mut self, key: &'static str) -> Option<Entry<'d>> {
        if !self.known.contains(&key) {
            self.known.push(key);
        }
        let (k, item) = self.table?.get_key_value(key)?;
        if item.is_none() {
            return None;
        }
        let span = item
            .span()
            .or_else(|| k.span())
            .unwrap_or_else(|| self.anchor.clone());
        Some(Entry {
            item,
            path: self.path_of(key),
            span,
        })
    }

    /// Look up `key`, the old name of a key: read as known, but not offered in the list of
    /// known keys.
    pub(crate) fn get_alias(&mut self, key: &'static str) -> Option<Entry<'d>> {
        let entry = self.get(key);
        self.known.retain(|k| *k != key);
        if !self.aliases.contains(&key) {
            self.aliases.push(key);
        }
        entry
    }

    /// Look a required `key` up; if absent, record "expected `what`, found nothing".
    pub(crate) fn require(
        &mut self,
        ctx: &mut Ctx<'_>,
        key: &'static str,
        what: &str,
    ) -> Option<Entry<'d>> {
        let entry = self.get(key);
        if entry.is_none() && self.table.is_some() {
            let path = self.path_of(key);
            ctx.error(
                &path,
                self.anchor.clone(),
                what,
                "nothing (the key is required)",
            );
        }
        entry
    }

    /// Where errors about the table as a whole point: its name, or the file start.
    pub(crate) fn anchor(&self) -> Range<usize> {
        self.anchor.clone()
    }

    /// The span of `key`'s name (for errors about the key rather than its value).
    fn key_span(&self, key: &str) -> Range<usize> {
        self.table
            .and_then(|t| t.get_key_value(key))
            .and_then(|(k, _)| k.span())
            .unwrap_or_else(|| self.anchor.clone())
    }

    /// A required number.
    pub(crate) fn number(
        &mut self,
        ctx: &mut Ctx<'_>,
        key: &'static str,
        rule: Rule,
    ) -> Option<f64> {
        self.require(ctx, key, rule.text)?.number(ctx, rule)
    }

    /// An optional number with a default.
    pub(crate) fn number_or(
        &mut self,
        ctx: &mut Ctx<'_>,
        key: &'static str,
        default: f64,
        rule: Rule,
    ) -> Option<f64> {
        match self.get(key) {
            Some(e) => e.number(ctx, rule),
            None => Some(default),
        }
    }

    /// A required integer in `lo..=hi`.
    pub(crate) fn integer(
        &mut self,
        ctx: &mut Ctx<'_>,
        key: &'static str,
        lo: i64,
        hi: i64,
        range: &str,
    ) -> Option<i64> {
        let what = format!("an integer in {range}");
        self.require(ctx, key, &what)?.integer(ctx, lo, hi, range)
    }

    /// An optional integer in `lo..=hi` with a default.
    pub(crate) fn integer_or(
        &mut self,
        ctx: &mut Ctx<'_>,
        key: &'static str,
        default: i64,
        lo: i64,
        hi: i64,
        range: &str,
    ) -> Option<i64> {
        match self.get(key) {
            Some(e) => e.integer(ctx, lo, hi, range),
            None => Some(default),
        }
    }

    /// A required 3-vector (or scalar with `scalar_ok`).
    pub(crate) fn vec3(
        &mut self,
        ctx: &mut Ctx<'_>,
        key: &'static str,
        rule: Rule,
        scalar_ok: bool,
    ) -> Option<Spanned3> {
        let what = if scalar_ok {
            "a number or an array of 3 numbers"
        } else {
            "an array of 3 numbers"
        };
        self.require(ctx, key, what)?.vec3(ctx, rule, scalar_ok)
    }

    /// An optional 3-vector with a default.
    pub(crate) fn vec3_or(
        &mut self,
        ctx: &mut Ctx<'_>,
        key: &'static str,
        default: Vec3,
        rule: Rule,
    ) -> Option<Vec3> {
        match self.get(key) {
            Some(e) => e.vec3(ctx, rule, false).map(|v| v.value),
            None => Some(default),
        }
    }

    /// An optional boolean with a default.
    pub(crate) fn boolean_or(
        &mut self,
        ctx: &mut Ctx<'_>,
        key: &'static str,
        default: bool,
    ) -> Option<bool> {
        match self.get(key) {
            Some(e) => e.boolean(ctx),
            None => Some(default),
        }
    }

    /// A required choice.
    pub(crate) fn choice<T: Copy>(
        &mut self,
        ctx: &mut Ctx<'_>,
        key: &'static str,
        options: &[(&'static str, T)],
    ) -> Option<T> {
        let what = format!(
            "one of {}",
            options
                .iter()
                .map(|(n, _)| format!("\"{n}\""))
                .collect::<Vec<_>>()
                .join(", ")
        );
        self.require(ctx, key, &what)?.choice(ctx, options)
    }

    /// An optional choice with a default.
    pub(crate) fn choice_or<T: Copy>(
        &mut self,
        ctx: &mut Ctx<'_>,
        key: &'static str,
        default: T,
        options: &[(&'static str, T)],
    ) -> Option<T> {
        match self.get(key) {
            Some(e) => e.choice(ctx, options),
            None => Some(default),
        }
    }

    /// A sub-table; `None` (and an error if `required`) when absent, `None` and an error when
    /// not a table. Use [`Section::table_or_empty`] for optional tables with defaults.
    pub(crate) fn table(
        &mut self,
        ctx: &mut Ctx<'_>,
        key: &'static str,
        required: bool,
    ) -> Option<Section<'d>> {
        let entry = if required {
            let what = format!("a table [{}]", self.path_of(key));
            self.require(ctx, key, &what)?
        } else {
            self.get(key)?
        };
        let anchor = self.key_span(key);
        entry.section(ctx, anchor)
    }

    /// An optional sub-table: an empty section (all defaults) when absent; `None` only when
    /// the key holds something that is not a table (error recorded).
    pub(crate) fn table_or_empty(
        &mut self,
        ctx: &mut Ctx<'_>,
        key: &'static str,
    ) -> Option<Section<'d>> {
        match self.get(key) {
            Some(entry) => {
                let anchor = self.key_span(key);
                entry.section(ctx, anchor)
            }
            None => Some(Section {
                path: self.path_of(key),
                table: None,
                anchor: self.anchor.clone(),
                known: Vec::new(),
                aliases: Vec::new(),
                check_unknown: false,
            }),
        }
    }

    /// Stop checking for unknown keys (the schema of this table could not be determined,
    /// e.g. its `kind` is invalid, so any key report would be a guess).
    pub(crate) fn accept_any_key(&mut self) {
        self.check_unknown = false;
    }

    /// Report every key the schema did not ask for.
    pub(crate) fn finish(self, ctx: &mut Ctx<'_>) {
        let Some(table) = self.table.filter(|_| self.check_unknown) else {
            return;
        };
        let where_ = if self.path.is_empty() {
            "a top-level key".to_owned()
        } else {
            format!("a key of [{}]", self.path)
        };
        let expected = format!("{where_}: {}", self.known.join(", "));
        for (key, item) in table.iter() {
            if self.known.contains(&key) || self.aliases.contains(&key) || item.is_none() {
                continue;
            }
            let span = self.key_span(key);
            let found = format!("unknown key `{}`", truncate(key, 40));
            let suggestion = suggest(key, self.known.iter().copied());
            ctx.error_with(
                &self.path_of(key),
                span,
                expected.clone(),
                found,
                suggestion,
            );
        }
    }
}

#[cfg(test)]
mod tests {
    use super::{suggest, truncate};

    #[test]
    fn quoted_text_is_escaped_then_cut() {
        assert_eq!(
            truncate("a\0b\x1b[2J\u{202e}", 40),
            "a\\u{0}b\\u{1b}[2J\\u{202e}"
        );
        assert_eq!(truncate("tab\there", 40), "tab\\there");
        assert_eq!(truncate(&"9".repeat(300), 5), "99999…");
        // Escapes count as what they print and are never cut in the middle.
        assert_eq!(truncate("\0\0", 6), "\\u{0}…");
        assert_eq!(truncate("\0\0", 9), "\\u{0}…");
        assert_eq!(truncate("\0\0", 10), "\\u{0}\\u{0}");
        assert_eq!(truncate("é𝄞", 40), "é𝄞");
    }

    #[test]
    fn suggestions_catch_typos_not_strangers() {
        let keys = ["tref", "hp", "hu", "hw", "q", "r", "constraints"];
        assert_eq!(suggest("trf", keys).as_deref(), Some("tref"));
        assert_eq!(suggest("TREF", keys).as_deref(), Some("tref"));
        assert_eq!(suggest("constraint", keys).as_deref(), Some("constraints"));
        assert_eq!(suggest("hx", keys).as_deref(), Some("hp"));
        assert_eq!(suggest("x", keys), None);
        assert_eq!(suggest("banana", keys), None);
        let v = ["rotor_speed_max", "gravity"];
        assert_eq!(
            suggest("rotor_speed", v).as_deref(),
            Some("rotor_speed_max")
        );
    }
}
