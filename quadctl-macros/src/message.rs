//! The texts of the `compile_error!`s a bad spec becomes.
//!
//! Every spec error is its own message (its Display already names file, line, column, key,
//! what was expected and what was found), so one build shows all there is to fix.

use std::fmt::Display;
use std::io;
use std::path::Path;

use crate::resolve::SPEC_DIR_VAR;

/// One message per spec error, in file order; empty for an empty list (a validator that fails
/// with no error is a bug, reported by [`empty_spec_errors`]).
pub fn spec_errors<E: Display>(errors: &[E]) -> Vec<String> {
    errors.iter().map(ToString::to_string).collect()
}

/// The message when the validator rejected the spec but reported nothing.
pub fn empty_spec_errors(written: &str) -> String {
    format!("{written}: the spec was rejected without an error message (a quadctl-spec bug)")
}

/// The message when the spec is valid but the controller cannot be designed or emitted;
/// `at` is the line and column of the key the error is about, when it is known.
pub fn codegen_error(written: &str, at: Option<(usize, usize)>, error: &impl Display) -> String {
    match at {
        Some((line, column)) => {
            format!("{written}:{line}:{column}: cannot generate the controller: {error}")
        }
        None => format!("{written}: cannot generate the controller: {error}"),
    }
}

/// The message when the spec file cannot be read, naming the resolved path.
pub fn read_error(resolved: &Path, error: &io::Error) -> String {
    let why = match error.kind() {
        // Spelled out rather than the OS text, which differs between platforms.
        io::ErrorKind::NotFound => "no such file".to_string(),
        io::ErrorKind::PermissionDenied => "permission denied".to_string(),
        _ => error.to_string(),
    };
    format!(
        "cannot read spec file `{}`: {why}\n\
         note: relative spec paths resolve from CARGO_MANIFEST_DIR, or from {SPEC_DIR_VAR} when it is set",
        resolved.display()
    )
}

/// The message when the resolved path cannot be written as a string literal.
pub fn not_text_path(resolved: &Path) -> String {
    format!(
        "spec path `{}` is not valid UTF-8, so `include_bytes!` cannot track it; move the spec",
        resolved.display()
    )
}

/// The message when the spec file is not UTF-8 text.
pub fn not_utf8(resolved: &Path, error: &std::string::FromUtf8Error) -> String {
    format!(
        "cannot read spec file `{}`: not UTF-8 text (invalid byte at offset {})",
        resolved.display(),
        error.utf8_error().valid_up_to()
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_error_is_shown_verbatim() {
        let m = spec_errors(&["a.toml:3:6: translation.hu: expected ≤ hp, found 200"]);
        assert_eq!(m, ["a.toml:3:6: translation.hu: expected ≤ hp, found 200"]);
    }

    #[test]
    fn every_error_is_its_own_message_in_order() {
        let m = spec_errors(&["first", "second", "third"]);
        assert_eq!(m, ["first", "second", "third"]);
    }

    #[test]
    fn no_errors_gives_no_message() {
        assert!(spec_errors::<&str>(&[]).is_empty());
        assert!(empty_spec_errors("x.toml").starts_with("x.toml: "));
    }

    #[test]
    fn read_error_names_the_resolved_path_and_the_override() {
        let e = io::Error::from(io::ErrorKind::NotFound);
        let m = read_error(Path::new("/crate/specs/none.toml"), &e);
        assert!(
            m.starts_with("cannot read spec file `/crate/specs/none.toml`: no such file"),
            "{m}"
        );
        assert!(m.contains(SPEC_DIR_VAR), "{m}");
    }

    #[test]
    fn invalid_utf8_names_the_offset() {
        let e = String::from_utf8(b"ab\xffc".to_vec()).unwrap_err();
        let m = not_utf8(Path::new("/x.toml"), &e);
        assert!(m.ends_with("(invalid byte at offset 2)"), "{m}");
    }

    #[test]
    fn codegen_error_is_prefixed_with_the_file() {
        let m = codegen_error("specs/a.toml", None, &"H is not positive definite");
        assert_eq!(
            m,
            "specs/a.toml: cannot generate the controller: H is not positive definite"
        );
        let m = codegen_error("specs/a.toml", Some((24, 2)), &"H");
        assert_eq!(m, "specs/a.toml:24:2: cannot generate the controller: H");
    }
}
