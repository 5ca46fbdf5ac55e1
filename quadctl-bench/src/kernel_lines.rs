//! The size of the runtime's QP kernel in code lines, read from its sources as this crate was
//! built: non-blank lines that are not comments, outside `#[cfg(test)]` items. The kernel is
//! `qp.rs` and every module it declares without a `cfg` gate (the dense oracle and the tests
//! are gated, [`ungated_modules`]).

/// The kernel's source files: `(path in the workspace, text)`.
pub const SOURCES: [(&str, &str); 2] = [
    (
        "quadctl-runtime/src/qp.rs",
        include_str!("../../quadctl-runtime/src/qp.rs"),
    ),
    (
        "quadctl-runtime/src/qp/chain.rs",
        include_str!("../../quadctl-runtime/src/qp/chain.rs"),
    ),
];

/// The code lines of the kernel (every file of [`SOURCES`]).
pub fn kernel_lines() -> usize {
    SOURCES.iter().map(|(_, text)| code_lines(text)).sum()
}

/// The code lines of one Rust source: not blank, not a comment (`//…`, `/* … */` on lines of
/// their own), not inside an item marked `#[cfg(test)]` (the attribute and the item's
/// brace-delimited body or `;`-terminated line).
pub fn code_lines(text: &str) -> usize {
    let (mut count, mut depth) = (0usize, 0i64);
    let (mut in_block_comment, mut test_attribute) = (false, false);
    let mut skip_to: Option<i64> = None;
    for line in text.lines().map(str::trim) {
        if in_block_comment {
            in_block_comment = !line.contains("*/");
            continue;
        }
        if line.starts_with("/*") {
            in_block_comment = !line.contains("*/");
            continue;
        }
        if line.is_empty() || line.starts_with("//") {
            continue;
        }
        if skip_to.is_none() && line.starts_with("#[cfg(test)]") {
            test_attribute = true;
            continue;
        }
        let change = braces(line);
        if std::mem::take(&mut test_attribute) {
            // The gated item: a one-line declaration, or a body skipped to its closing brace.
            if !line.ends_with(';') && change > 0 {
                skip_to = Some(depth);
            }
            depth += change;
            continue;
        }
        depth += change;
        match skip_to {
            Some(level) if depth <= level => skip_to = None,
            Some(_) => {}
            None => count += 1,
        }
    }
    count
}

/// Opening minus closing braces on a line (braces in strings and char literals are rare enough
/// in the kernel not to matter; the tests check the count on the sources themselves).
fn braces(line: &str) -> i64 {
    line.chars().fold(0, |n, c| match c {
        '{' => n + 1,
        '}' => n - 1,
        _ => n,
    })
}

/// The modules `qp.rs` declares (`mod x;`) with no `cfg` attribute on the line before.
pub fn ungated_modules(qp_rs: &str) -> Vec<&str> {
    let lines: Vec<&str> = qp_rs.lines().map(str::trim).collect();
    lines
        .iter()
        .enumerate()
        .filter_map(|(i, l)| {
            let name = l
                .strip_prefix("pub mod ")
                .or_else(|| l.strip_prefix("pub(crate) mod "))
                .or_else(|| l.strip_prefix("mod "))?
                .strip_suffix(';')?;
            let gated = i > 0 && lines.get(i - 1).is_some_and(|p| p.starts_with("#[cfg("));
            (!gated).then_some(name)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_sources_are_qp_and_its_ungated_modules() {
        let listed: Vec<&str> = SOURCES.iter().skip(1).map(|(p, _)| *p).collect();
        let declared: Vec<String> = ungated_modules(SOURCES[0].1)
            .iter()
            .map(|m| format!("quadctl-runtime/src/qp/{m}.rs"))
            .collect();
        assert_eq!(listed, declared);
    }

    #[test]
    fn comments_blanks_and_test_items_do_not_count() {
        let text = "//! doc\n\nfn a() {\n    // note\n    let x = 1; /* tail */\n}\n\
                    /* block\n   still */\n#[cfg(test)]\nmod tests {\n    fn t() {\n    }\n}\n\
                    #[cfg(test)]\nuse std::vec;\nconst B: u8 = 0;\n";
        // `fn a() {`, `let x`, `}` and `const B`.
        assert_eq!(code_lines(text), 4);
    }

    #[test]
    fn the_kernel_has_lines_and_its_tests_are_out() {
        let chain = SOURCES[1].1;
        let all = chain
            .lines()
            .filter(|l| !l.trim().is_empty() && !l.trim().starts_with("//"))
            .count();
        let counted = code_lines(chain);
        assert!(counted > 100 && counted < all, "{counted} of {all}");
    }
}
