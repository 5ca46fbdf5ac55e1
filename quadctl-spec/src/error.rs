//! Spec errors: where in the file, which key, what was expected and what was found.

use std::fmt;
use std::ops::Range;

use crate::limits::MAX_SNIPPET_CHARS;

/// One problem in a spec or scenario file.
///
/// `line` and `column` are 1-based (the column counts characters, as editors and rustc do);
/// `span` is the byte range in the source the error points at (possibly empty).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SpecError {
    /// File name as given to the parser (used only for messages).
    pub file: String,
    /// Dotted key path, e.g. `translation.hu` or `translation.constraints.u_min[2]`;
    /// empty for errors that belong to no key (TOML syntax, unreadable file).
    pub key: String,
    /// 1-based line of `span.start`.
    pub line: usize,
    /// 1-based column (in characters) of `span.start`.
    pub column: usize,
    /// Byte range in the source.
    pub span: Range<usize>,
    /// What the key needs, e.g. `an integer in 1..=hp (150)`.
    pub expected: String,
    /// What the file holds, e.g. `200` or `a string "x"`.
    pub found: String,
    /// A close known name, for unknown keys and misspelt choices.
    pub suggestion: Option<String>,
    /// Lines that go with the error, each complete: the errors of the spec a scenario's
    /// `plant.from_spec` names, say, each with its own file, line and column.
    pub notes: Vec<String>,
}

impl SpecError {
    /// An error at `span` of `source` (line and column are computed from it).
    ///
    /// The span is clamped into the source and onto character boundaries, so any range is safe.
    pub fn new(
        file: &str,
        source: &str,
        key: impl Into<String>,
        span: Range<usize>,
        expected: impl Into<String>,
        found: impl Into<String>,
    ) -> Self {
        let span = clamp_span(source, span);
        let (line, column) = line_column(source, span.start);
        SpecError {
            file: file.to_owned(),
            key: key.into(),
            line,
            column,
            span,
            expected: expected.into(),
            found: found.into(),
            suggestion: None,
            notes: Vec::new(),
        }
    }

    /// The same error with `notes` (see [`SpecError::notes`]).
    pub fn with_notes(mut self, notes: Vec<String>) -> Self {
        self.notes = notes;
        self
    }

    /// The same error with a "did you mean" suggestion.
    pub fn with_suggestion(mut self, suggestion: Option<String>) -> Self {
        self.suggestion = suggestion;
        self
    }

    /// The message without the location: `key: expected E, found F`.
    pub fn message(&self) -> String {
        if self.key.is_empty() {
            format!("expected {}, found {}", self.expected, self.found)
        } else {
            format!(
                "{}: expected {}, found {}",
                self.key, self.expected, self.found
            )
        }
    }

    /// The help line, if any: ``did you mean `x`?``.
    pub fn help(&self) -> Option<String> {
        self.suggestion
            .as_ref()
            .map(|s| format!("did you mean `{s}`?"))
    }

    /// The rustc-style block for this error (see [`SpecErrors::render`]).
    pub fn render(&self, source: &str) -> String {
        let line_no = self.line.to_string();
        let pad = " ".repeat(line_no.len());
        let mut out = format!(
            "error: {}\n{pad}--> {}:{}:{}\n",
            self.message(),
            self.file,
            self.line,
            self.column
        );
        if let Some((text, marker)) = snippet(source, &self.span, self.line) {
            out.push_str(&format!("{pad} |\n{line_no} | {text}\n{pad} | {marker}\n"));
        }
        for note in &self.notes {
            out.push_str(&format!("{pad} = note: {note}\n"));
        }
        if let Some(help) = self.help() {
            out.push_str(&format!("{pad} = help: {help}\n"));
        }
        out
    }
}

impl fmt::Display for SpecError {
    /// One line: `file:line:column: key: expected E, found F` (plus `: note; note` and
    /// `; help: ...`).
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{}:{}:{}: {}",
            self.file,
            self.line,
            self.column,
            self.message()
        )?;
        if !self.notes.is_empty() {
            write!(f, ": {}", self.notes.join("; "))?;
        }
        if let Some(help) = self.help() {
            write!(f, "; help: {help}")?;
        }
        Ok(())
    }
}

impl std::error::Error for SpecError {}

/// Something in a spec or scenario file that is accepted but should change (an old key name,
/// say): located like a [`SpecError`], printed with `warning:`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SpecWarning {
    /// File name as given to the parser.
    pub file: String,
    /// Dotted key path.
    pub key: String,
    /// 1-based line of `span.start`.
    pub line: usize,
    /// 1-based column (in characters) of `span.start`.
    pub column: usize,
    /// Byte range in the source.
    pub span: Range<usize>,
    /// What to do, e.g. ``renamed: write `vehicle.torque_coefficient` ``.
    pub message: String,
}

impl SpecWarning {
    /// A warning at `span` of `source`.
    pub fn new(
        file: &str,
        source: &str,
        key: impl Into<String>,
        span: Range<usize>,
        message: impl Into<String>,
    ) -> Self {
        let span = clamp_span(source, span);
        let (line, column) = line_column(source, span.start);
        SpecWarning {
            file: file.to_owned(),
            key: key.into(),
            line,
            column,
            span,
            message: message.into(),
        }
    }

    /// The rustc-style block, as [`SpecError::render`] but headed `warning:`.
    pub fn render(&self, source: &str) -> String {
        let line_no = self.line.to_string();
        let pad = " ".repeat(line_no.len());
        let mut out = format!(
            "warning: {}: {}\n{pad}--> {}:{}:{}\n",
            self.key, self.message, self.file, self.line, self.column
        );
        if let Some((text, marker)) = snippet(source, &self.span, self.line) {
            out.push_str(&format!("{pad} |\n{line_no} | {text}\n{pad} | {marker}\n"));
        }
        out
    }
}

impl fmt::Display for SpecWarning {
    /// One line: `file:line:column: warning: key: message`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{}:{}:{}: warning: {}: {}",
            self.file, self.line, self.column, self.key, self.message
        )
    }
}

/// Every problem found in one file (never empty when returned as an error).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SpecErrors {
    /// The errors, ordered by position in the file.
    pub errors: Vec<SpecError>,
}

impl SpecErrors {
    /// All errors in rustc style, with the offending line and a caret underline,
    /// separated by blank lines. `source` must be the text that was parsed;
    /// a line that is not in it is left out rather than guessed.
    pub fn render(&self, source: &str) -> String {
        self.errors
            .iter()
            .map(|e| e.render(source))
            .collect::<Vec<_>>()
            .join("\n")
    }
}

impl fmt::Display for SpecErrors {
    /// One line per error.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, e) in self.errors.iter().enumerate() {
            if i > 0 {
                writeln!(f)?;
            }
            write!(f, "{e}")?;
        }
        Ok(())
    }
}

impl std::error::Error for SpecErrors {}

impl From<SpecError> for SpecErrors {
    fn from(e: SpecError) -> Self {
        SpecErrors { errors: vec![e] }
    }
}

/// Clamp a byte range into `source`, on character boundaries, start ≤ end.
pub(crate) fn clamp_span(source: &str, span: Range<usize>) -> Range<usize> {
    let floor = |mut i: usize| {
        i = i.min(source.len());
        while !source.is_char_boundary(i) {
            i -= 1;
        }
        i
    };
    let start = floor(span.start);
    let end = floor(span.end).max(start);
    start..end
}

/// 1-based line and character column of byte `offset` (clamped into `source`).
pub(crate) fn line_column(source: &str, offset: usize) -> (usize, usize) {
    let offset = clamp_span(source, offset..offset).start;
    let before = &source[..offset];
    let line = before.matches('\n').count() + 1;
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    let column = before[line_start..].chars().count() + 1;
    (line, column)
}

/// The text of line `line` and a caret marker under the part of `span` on it.
fn snippet(source: &str, span: &Range<usize>, line: usize) -> Option<(String, String)> {
    let span = clamp_span(source, span.clone());
    let line_start: usize = source
        .split_inclusive('\n')
        .take(line.checked_sub(1)?)
        .map(str::len)
        .sum();
    if line_start > span.start {
        return None;
    }
    let rest = &source[line_start..];
    let text = rest.split('\n').next().unwrap_or("");
    let text = text.strip_suffix('\r').unwrap_or(text);
    let col = span.start - line_start;
    if col > text.len() {
        return None;
    }
    let end = (span.end - line_start).min(text.len());
    let (text, col, end) = window(text, col, end);
    // Keep tabs in the padding so the caret lines up however the terminal renders them.
    let pad: String = text[..col]
        .chars()
        .map(|c| if c == '\t' { '\t' } else { ' ' })
        .collect();
    let width = text[col..end].chars().count().max(1);
    // What the file holds reaches a terminal: a control character (an ESC, a NUL) or a
    // bidirectional override is shown as U+FFFD, one character for one, so the caret still
    // lines up.
    let shown: String = text
        .chars()
        .map(|c| {
            let unprintable = (c.is_control() && c != '\t')
                || matches!(c, '\u{202a}'..='\u{202e}' | '\u{2066}'..='\u{2069}');
            if unprintable {
                '\u{fffd}'
            } else {
                c
            }
        })
        .collect();
    Some((shown, format!("{pad}{}", "^".repeat(width))))
}

/// `text` if it is at most [`MAX_SNIPPET_CHARS`] long, else a window of that many characters
/// starting a little before byte `col`, with `…` where it was cut; `col` and `end` (bytes) are
/// moved into the window.
fn window(text: &str, col: usize, end: usize) -> (String, usize, usize) {
    if text.chars().count() <= MAX_SNIPPET_CHARS {
        return (text.to_owned(), col, end);
    }
    let floor = |mut i: usize| {
        i = i.min(text.len());
        while !text.is_char_boundary(i) {
            i -= 1;
        }
        i
    };
    // Start up to 20 characters before the error.
    let start = text[..col]
        .char_indices()
        .rev()
        .nth(19)
        .map_or(0, |(i, _)| i);
    let stop = text[start..]
        .char_indices()
        .nth(MAX_SNIPPET_CHARS)
        .map_or(text.len(), |(i, _)| start + i);
    let lead = if start > 0 { "…" } else { "" };
    let tail = if stop < text.len() { "…" } else { "" };
    let shown = format!("{lead}{}{tail}", &text[start..stop]);
    let shift = |i: usize| floor(i.clamp(start, stop)) - start + lead.len();
    (shown, shift(col), shift(end).max(shift(col)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn line_column_counts_characters_from_one() {
        let src = "a = 1\nbé = 2\n";
        assert_eq!(line_column(src, 0), (1, 1));
        assert_eq!(line_column(src, 6), (2, 1));
        // "é" is two bytes but one column.
        assert_eq!(line_column(src, 10), (2, 4)); // "=": byte column 5, character column 4
                                                  // Past the end clamps to the end (the empty line after the final newline).
        assert_eq!(line_column(src, 1000), (3, 1));
    }

    #[test]
    fn clamp_span_lands_on_char_boundaries() {
        let src = "é";
        assert_eq!(clamp_span(src, 1..1), 0..0);
        // A reversed or out-of-range span collapses to an empty one at the end.
        let reversed = std::ops::Range { start: 5, end: 2 };
        assert_eq!(clamp_span(src, reversed), 2..2);
    }

    #[test]
    fn a_long_line_is_cut_to_a_window_around_the_error() {
        let src = format!("x = [{}]\nq = bad\n", "1, ".repeat(100_000));
        let at = src.len() - 12;
        let e = SpecError::new("p.toml", &src, "x", at..at + 3, "x", "y");
        let long = SpecError::new("p.toml", &src, "x", 2..3, "x", "y");
        for r in [e.render(&src), long.render(&src)] {
            assert!(r.len() < 1000, "{} bytes", r.len());
        }
        let r = long.render(&src);
        let lines: Vec<&str> = r.lines().collect();
        // The caret sits under `=` (column 3 of the shown text, after `1 | `).
        assert!(lines[3].starts_with("1 | x = [1, 1,"), "{r}");
        assert!(lines[3].ends_with('…'), "{r}");
        assert_eq!(lines[4], "  |   ^", "{r}");
        let mid = format!("{}X{}", "a".repeat(500), "b".repeat(500));
        let e = SpecError::new("p.toml", &mid, "k", 500..501, "x", "y");
        let r = e.render(&mid);
        let lines: Vec<&str> = r.lines().collect();
        let shown = lines[3].trim_start_matches("1 | ");
        let caret = lines[4].trim_start_matches("  | ");
        assert!(shown.starts_with('…') && shown.ends_with('…'), "{r}");
        let x_at = shown.chars().position(|c| c == 'X').unwrap();
        assert_eq!(caret.chars().count(), x_at + 1, "{r}");
    }

    #[test]
    fn render_underlines_the_span() {
        let src = "[translation]\nhu = 200\n";
        let e = SpecError::new("p.toml", src, "translation.hu", 19..22, "x", "200");
        let r = e.render(src);
        assert!(r.contains(" --> p.toml:2:6\n"), "{r}");
        assert!(r.contains("2 | hu = 200\n  |      ^^^\n"), "{r}");
    }
}
