//! Schema pieces shared by the spec and the scenario readers.

use crate::limits::MAX_NAME_LEN;
use crate::reader::{Ctx, Section, Spanned3};

/// What a spec's or scenario's `name` must be, as messages say it.
pub const NAME_RULE: &str =
    "a name of ASCII letters, digits, `_` or `-`, starting with a letter, at most 64 characters";

/// Whether `s` is a valid `name` ([`NAME_RULE`]): it becomes a module name once `-` is mapped
/// to `_`, so it is kept to identifier-like characters.
pub fn valid_name(s: &str) -> bool {
    s.len() <= MAX_NAME_LEN
        && s.chars().next().is_some_and(|c| c.is_ascii_alphabetic())
        && s.chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
}

/// `name`: required, [`valid_name`].
pub(crate) fn name(ctx: &mut Ctx<'_>, root: &mut Section<'_>) -> Option<String> {
    let entry = root.require(ctx, "name", NAME_RULE)?;
    let s = entry.string(ctx, NAME_RULE)?;
    if valid_name(s) {
        Some(s.to_owned())
    } else {
        let found = ctx.describe(entry.item);
        ctx.error(&entry.path, entry.span.clone(), NAME_RULE, found);
        None
    }
}

/// Check `min[i] <= max[i]` for every component; the error names the `min` component.
pub(crate) fn ordered(
    ctx: &mut Ctx<'_>,
    section: &Section<'_>,
    min_key: &str,
    min: Option<&Spanned3>,
    max_key: &str,
    max: Option<&Spanned3>,
) {
    let (Some(lo), Some(hi)) = (min, max) else {
        return;
    };
    for i in 0..3 {
        if lo.value[i] > hi.value[i] {
            let path = format!("{}[{i}]", section.path_of(min_key));
            let found = ctx.text(&lo.spans[i]);
            ctx.error(
                &path,
                lo.spans[i].clone(),
                format!("a value <= {max_key}[{i}] ({})", hi.value[i]),
                found,
            );
        }
    }
}
