//! The size of the runtime's QP kernel in code lines, read from the workspace's sources:
//! non-blank lines that are not comments, outside `#[cfg(test)]` items. The kernel is
//! `quadctl-runtime/src/qp.rs` and every module it declares without a `cfg` gate (the dense
//! oracle and the tests are gated, [`ungated_modules`]). `cargo xtask docs` adds it to the bench
//! report's targets (`QP kernel ≤ 1,500 code lines`).

use std::path::Path;

/// The most code lines the kernel may have.
pub const BOUND: usize = 1500;

/// The kernel's files (workspace paths) and their code lines.
pub fn kernel_lines(root: &Path) -> Result<Vec<(String, usize)>, String> {
    let read =
        |rel: &str| std::fs::read_to_string(root.join(rel)).map_err(|e| format!("{rel}: {e}"));
    let qp = read("quadctl-runtime/src/qp.rs")?;
    let mut files = vec![("quadctl-runtime/src/qp.rs".to_string(), code_lines(&qp))];
    for module in ungated_modules(&qp) {
        let rel = format!("quadctl-runtime/src/qp/{module}.rs");
        let lines = code_lines(&read(&rel)?);
        files.push((rel, lines));
    }
    Ok(files)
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

    fn root() -> std::path::PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
    }

    #[test]
    fn the_kernel_is_qp_and_its_chain_module() {
        let files = kernel_lines(&root()).expect("sources");
        let names: Vec<&str> = files.iter().map(|(f, _)| f.as_str()).collect();
        assert_eq!(
            names,
            [
                "quadctl-runtime/src/qp.rs",
                "quadctl-runtime/src/qp/chain.rs"
            ]
        );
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
    fn a_kernel_file_has_lines_and_its_tests_are_out() {
        let chain = std::fs::read_to_string(root().join("quadctl-runtime/src/qp/chain.rs"))
            .expect("chain.rs");
        let all = chain
            .lines()
            .filter(|l| !l.trim().is_empty() && !l.trim().starts_with("//"))
            .count();
        let counted = code_lines(&chain);
        assert!(counted > 100 && counted < all, "{counted} of {all}");
    }
}
