//! Citations stay inside the repository and point at something that exists.
//!
//! Every `.rs`, `.toml` and `.md` file of the workspace (outside `target` and hidden
//! directories) is scanned:
//! - every page (`*.md`) it mentions must be a file of the repository (relative to the file,
//!   to the repository root, or as the tail of a path in it), so no comment cites a page that
//!   is not shipped;
//! - every citation of the model page must name what the page has: an anchor after `#` must be
//!   one of its headings' anchors, a quoted section after the comma one of its headings, and
//!   the equation numbers after `eq.` or `eqs.` equations it tags. A citation may continue on
//!   the next comment line; its quoted section may not be left open there.
//!
//! The model page itself must tag every equation number of the paper, 1 to 55, once at least.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

/// The model page, relative to the repository root.
const MODEL: &str = "docs/model.md";
/// The paper numbers its equations 1 to this.
const PAPER_EQUATIONS: u32 = 55;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// The workspace's `.rs`, `.toml` and `.md` files, skipping `target*` and hidden directories.
fn sources(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    let mut entries: Vec<_> = entries.filter_map(Result::ok).map(|e| e.path()).collect();
    entries.sort();
    for path in entries {
        let name = path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        if path.is_dir() {
            if !name.starts_with('.') && !name.starts_with("target") {
                sources(&path, out);
            }
        } else if [".rs", ".toml", ".md"].iter().any(|e| name.ends_with(e)) {
            out.push(path);
        }
    }
}

/// The path of `p` relative to the repository root, with `/` separators.
fn relative(root: &Path, p: &Path) -> String {
    p.strip_prefix(root)
        .unwrap_or(p)
        .components()
        .map(|c| c.as_os_str().to_string_lossy().into_owned())
        .collect::<Vec<_>>()
        .join("/")
}

/// GitHub's anchor of a heading: lower case, punctuation dropped, spaces to hyphens.
fn anchor(heading: &str) -> String {
    heading
        .trim()
        .to_lowercase()
        .chars()
        .filter(|c| c.is_alphanumeric() || *c == ' ' || *c == '-' || *c == '_')
        .map(|c| if c == ' ' { '-' } else { c })
        .collect()
}

/// The equation numbers at the start of `s` ("5", "4, 6", "20–22", "46-49"), and how many
/// bytes they took; empty when `s` does not start with a number.
fn numbers(s: &str) -> (Vec<u32>, usize) {
    let mut out = Vec::new();
    let mut rest = s;
    let mut used = 0;
    loop {
        let digits = rest.bytes().take_while(u8::is_ascii_digit).count();
        let Ok(first) = rest[..digits].parse::<u32>() else {
            return (out, used);
        };
        rest = &rest[digits..];
        used += digits;
        let mut last = first;
        for dash in ["–", "-"] {
            if let Some(tail) = rest.strip_prefix(dash) {
                let d = tail.bytes().take_while(u8::is_ascii_digit).count();
                if let Ok(n) = tail[..d].parse::<u32>() {
                    last = n;
                    rest = &tail[d..];
                    used += dash.len() + d;
                }
                break;
            }
        }
        out.extend(first..=last.max(first));
        match rest.strip_prefix(", ") {
            Some(tail) if tail.starts_with(|c: char| c.is_ascii_digit()) => {
                rest = tail;
                used += 2;
            }
            _ => return (out, used),
        }
    }
}

/// The equation numbers of an `eq. N` / `eqs. N, M` / `eqs. N–M` at the start of `s`.
fn cited_equations(s: &str) -> Option<Vec<u32>> {
    let tail = s.strip_prefix("eqs. ").or_else(|| s.strip_prefix("eq. "))?;
    let (n, _) = numbers(tail);
    (!n.is_empty()).then_some(n)
}

/// What the model page offers: its headings, their anchors and the equations it tags.
struct Model {
    headings: BTreeSet<String>,
    anchors: BTreeSet<String>,
    equations: BTreeSet<u32>,
}

impl Model {
    fn read(text: &str) -> Model {
        let mut headings = BTreeSet::new();
        let mut equations = BTreeSet::new();
        let mut in_block = false;
        for line in text.lines() {
            let trimmed = line.trim_start();
            if trimmed.starts_with("```") {
                in_block = !in_block;
                continue;
            }
            if in_block {
                // An equation is tagged where it is displayed: "(eq. N)" or "(eqs. N, M)".
                for (at, _) in line.match_indices("(eq") {
                    if let Some(n) = cited_equations(&line[at + 1..]) {
                        equations.extend(n);
                    }
                }
            } else if let Some(h) = trimmed.strip_prefix('#') {
                headings.insert(h.trim_start_matches('#').trim().to_string());
            }
        }
        let anchors = headings.iter().map(|h| anchor(h)).collect();
        Model {
            headings,
            anchors,
            equations,
        }
    }
}

/// A comment line without its marker (`//!`, `///`, `//`, `#`, `>`, `-`) and indentation.
fn continuation(line: &str) -> &str {
    let mut s = line.trim_start();
    for marker in ["//!", "///", "//", "#", ">", "-"] {
        if let Some(t) = s.strip_prefix(marker) {
            s = t;
            break;
        }
    }
    s.trim_start()
}

/// The problems of one citation of the model page; `rest` is what follows the page's name on
/// its line and the next one.
fn check_citation(model: &Model, rest: &str) -> Vec<String> {
    let mut problems = Vec::new();
    let mut after = rest;
    if let Some(tail) = rest.strip_prefix('#') {
        let end = tail
            .find(|c: char| !(c.is_alphanumeric() || c == '-' || c == '_'))
            .unwrap_or(tail.len());
        let a = &tail[..end];
        if !model.anchors.contains(a) {
            problems.push(format!("no heading of {MODEL} has the anchor `#{a}`"));
        }
        after = &tail[end..];
    } else if let Some(tail) = rest.strip_prefix(", \"") {
        match tail.find('"') {
            Some(end) => {
                let section = &tail[..end];
                if !model.headings.contains(section) {
                    problems.push(format!("{MODEL} has no section \"{section}\""));
                }
                after = &tail[end + 1..];
            }
            None => problems.push(format!("the section named after {MODEL} is not closed")),
        }
    }
    let after = after.trim_start_matches([')', '`', ']']);
    if let Some(n) = after.strip_prefix(", ").and_then(cited_equations) {
        for e in n {
            if !model.equations.contains(&e) {
                problems.push(format!("{MODEL} tags no equation {e}"));
            }
        }
    }
    problems
}

#[test]
fn citations_point_at_what_the_repository_has() {
    let root = root();
    let text =
        std::fs::read_to_string(root.join(MODEL)).expect("the model page is in the repository");
    let model = Model::read(&text);
    let mut files = Vec::new();
    sources(&root, &mut files);
    let shipped: Vec<String> = files.iter().map(|p| relative(&root, p)).collect();
    assert!(
        shipped.iter().any(|p| p == "README.md"),
        "no README.md under {}",
        root.display()
    );

    let mut problems = Vec::new();
    for (path, rel) in files.iter().zip(&shipped) {
        let Ok(body) = std::fs::read_to_string(path) else {
            continue;
        };
        let lines: Vec<&str> = body.lines().collect();
        let dir = path.parent().unwrap_or(&root);
        for (i, line) in lines.iter().enumerate() {
            let at = |what: String| format!("{rel}:{}: {what}", i + 1);
            // Every page a line names is a file of the repository.
            for (end, _) in line.match_indices(".md") {
                let next = line[end + 3..].chars().next();
                if next.is_some_and(|c| c.is_alphanumeric() || c == '_') {
                    continue;
                }
                let start = line[..end]
                    .char_indices()
                    .rev()
                    .find(|(_, c)| !(c.is_alphanumeric() || "_-./".contains(*c)))
                    .map_or(0, |(s, c)| s + c.len_utf8());
                let name = &line[start..end + 3];
                if name == ".md" {
                    continue;
                }
                let found = dir.join(name).is_file()
                    || root.join(name).is_file()
                    || shipped
                        .iter()
                        .any(|s| s == name || s.ends_with(&format!("/{name}")));
                if !found {
                    problems.push(at(format!("`{name}` is not a file of the repository")));
                }
            }
            // Citations of the model page name what it has (the page's own text is exempt:
            // it describes the citation form).
            if rel == MODEL {
                continue;
            }
            let next = lines.get(i + 1).map_or("", |l| continuation(l));
            for (start, _) in line.match_indices(MODEL) {
                let rest = format!("{} {next}", &line[start + MODEL.len()..]);
                problems.extend(check_citation(&model, &rest).into_iter().map(&at));
            }
        }
    }
    assert!(
        problems.is_empty(),
        "{} citation problem(s):\n{}",
        problems.len(),
        problems.join("\n")
    );
}

#[test]
fn the_model_page_numbers_every_equation_of_the_paper() {
    let text =
        std::fs::read_to_string(root().join(MODEL)).expect("the model page is in the repository");
    let model = Model::read(&text);
    let missing: Vec<u32> = (1..=PAPER_EQUATIONS)
        .filter(|e| !model.equations.contains(e))
        .collect();
    let extra: Vec<u32> = model
        .equations
        .iter()
        .copied()
        .filter(|e| !(1..=PAPER_EQUATIONS).contains(e))
        .collect();
    assert!(
        missing.is_empty() && extra.is_empty(),
        "{MODEL}: equations not tagged {missing:?}, tagged but not in the paper {extra:?}"
    );
}

#[test]
fn the_citation_parser_reads_what_the_code_writes() {
    let page = "# Top\n## Dynamic inversion\n### Attitude command\n```text\nT_E = m·u   (eq. 14)\nx = y   (eqs. 20–22)\n```\n";
    let model = Model::read(page);
    assert_eq!(model.equations, BTreeSet::from([14, 20, 21, 22]));
    assert!(model.anchors.contains("attitude-command"));
    assert!(check_citation(&model, ", \"Dynamic inversion\", eq. 14.").is_empty());
    assert!(check_citation(&model, "#attitude-command), eqs. 20–22").is_empty());
    assert_eq!(
        check_citation(&model, ", \"Dynamic inversion\", eq. 15").len(),
        1
    );
    assert_eq!(
        check_citation(&model, ", \"Inversion\", eqs. 14, 23").len(),
        2
    );
    assert_eq!(check_citation(&model, "#dynamic-inversio)").len(), 1);
    assert_eq!(check_citation(&model, ", \"Dynamic").len(), 1);
    assert_eq!(numbers("4, 6 and"), (vec![4, 6], 4));
    assert_eq!(numbers("46-49)"), (vec![46, 47, 48, 49], 5));
}
