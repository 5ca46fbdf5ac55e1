//! Where a spec key is in the source, for errors reported by key only.
//!
//! The validator's errors carry positions; codegen's (an ill-conditioned Hessian, a value it
//! cannot design for) name a key such as `rotation` or `translation.hu`. Finding that key's
//! span gives them the same `file:line:column:` prefix.

use toml_edit::{Document, TableLike};

/// 1-based line and character column of the deepest part of the dotted `key` (indices such
/// as `[2]` ignored) present in `source`; `None` if the source does not parse or lacks even
/// the first segment.
pub fn key_position(source: &str, key: &str) -> Option<(usize, usize)> {
    let doc = Document::parse(source).ok()?;
    let mut table: Option<&dyn TableLike> = Some(doc.as_table());
    let mut found = None;
    for segment in key.split('.').map(|s| s.split('[').next().unwrap_or(s)) {
        let Some((k, item)) = table.and_then(|t| t.get_key_value(segment)) else {
            break;
        };
        found = k.span().or(found);
        table = item.as_table_like();
    }
    let offset = found?.start;
    let before = source.get(..offset)?;
    let line = before.matches('\n').count() + 1;
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    Some((line, before[line_start..].chars().count() + 1))
}

#[cfg(test)]
mod tests {
    use super::*;

    const SRC: &str =
        "name = \"x\"\n\n[translation]\nhp = 10\n  hu = 2\n\n[rotation]\nq = [1.0, 2.0, 3.0]\n";

    #[test]
    fn finds_tables_and_keys() {
        assert_eq!(key_position(SRC, "rotation"), Some((7, 2)));
        assert_eq!(key_position(SRC, "translation.hu"), Some((5, 3)));
        assert_eq!(key_position(SRC, "rotation.q[1]"), Some((8, 1)));
    }

    #[test]
    fn falls_back_to_the_deepest_key_present() {
        assert_eq!(
            key_position(SRC, "translation.constraints.u_min"),
            Some((3, 2))
        );
        assert_eq!(key_position(SRC, "observer.kind"), None);
        assert_eq!(key_position("= broken", "rotation"), None);
    }

    #[test]
    fn columns_count_characters() {
        assert_eq!(key_position("[\"é\"]\nx = 1\n", "é.x"), Some((2, 1)));
        assert_eq!(
            key_position("a = { \"é\" = 1, b = 2 }\n", "a.b"),
            Some((1, 16))
        );
    }
}
