//! The two calls into the libraries (validate, then generate), and their errors as messages.
//! Kept in one place so the macro follows the libraries' APIs in one file.

use std::path::Path;

use proc_macro2::TokenStream;
use quote::ToTokens;

use crate::{locate, message};

/// A generated module and what the build should warn about.
#[derive(Debug)]
pub struct Generated {
    /// The module's tokens.
    pub module: TokenStream,
    /// The whole-loop analysis' warnings (an unstable or uncertified closed loop).
    pub warnings: Vec<String>,
}

/// Validate `source` (read from the file written as `written`) and emit module `module`. A
/// closed loop that fails the analysis is a warning, or an error at `analysis.require` when
/// the spec sets it. Fails with one message per error (never none).
pub fn generate(
    source: &str,
    written: &str,
    module: &str,
    runtime: Option<&syn::Path>,
) -> Result<Generated, Vec<String>> {
    let spec = quadctl_spec::parse_spec(source, written).map_err(|e| spec_message(written, &e))?;
    let mut options = quadctl_codegen::ModuleOptions::default();
    options.runtime = runtime.map(ToTokens::to_token_stream);
    options.source_name = Some(source_name(written));
    let design = quadctl_codegen::design(&spec).map_err(|e| codegen_message(source, written, e))?;
    let warnings: Vec<String> =
        quadctl_codegen::design::closed_loop::warnings(&design, spec.analysis.require)
            .iter()
            .map(ToString::to_string)
            .collect();
    if spec.analysis.require && !warnings.is_empty() {
        let at = locate::key_position(source, "analysis.require");
        let e = quadctl_codegen::Error::Design {
            key: "analysis.require".into(),
            message: format!(
                "the closed loop is required to be stable and certified, and it is not: {}",
                warnings.join("; ")
            ),
        };
        return Err(vec![message::codegen_error(written, at, &e)]);
    }
    let module = quadctl_codegen::emit::module(&design, module, &options)
        .map_err(|e| codegen_message(source, written, e))?;
    Ok(Generated { module, warnings })
}

/// A codegen error as messages at its key's position.
fn codegen_message(source: &str, written: &str, e: quadctl_codegen::Error) -> Vec<String> {
    match e {
        quadctl_codegen::Error::Spec { errors, .. } => spec_message(written, &errors),
        other => {
            let key = match &other {
                quadctl_codegen::Error::Design { key, .. } => Some(key.as_str()),
                quadctl_codegen::Error::NotPositiveDefinite { subsystem, .. } => {
                    Some(subsystem.as_str())
                }
                _ => None,
            };
            let at = key.and_then(|k| locate::key_position(source, k));
            vec![message::codegen_error(written, at, &other)]
        }
    }
}

/// How the generated docs name the spec: the path as written when it is relative (it is the
/// same on every machine), else only the file name.
fn source_name(written: &str) -> String {
    let path = Path::new(written);
    if path.is_relative() {
        return written.to_owned();
    }
    path.file_name()
        .map_or_else(|| written.to_owned(), |n| n.to_string_lossy().into_owned())
}

/// One message per spec error (a bug message when the list is empty).
fn spec_message(written: &str, errors: &quadctl_spec::SpecErrors) -> Vec<String> {
    let messages = message::spec_errors(&errors.errors);
    if messages.is_empty() {
        return vec![message::empty_spec_errors(written)];
    }
    messages
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn source_name_never_holds_an_absolute_path() {
        assert_eq!(source_name("specs/paper.toml"), "specs/paper.toml");
        assert_eq!(source_name("/home/me/specs/paper.toml"), "paper.toml");
    }

    #[test]
    fn every_spec_error_is_a_message_with_key_file_line_and_column() {
        // Two errors, on lines 12 and 26, in file order.
        let src = quadctl_spec::PAPER_SPEC
            .replacen("mass = 5.0 ", "mass = -5.0", 1)
            .replacen("hu = 30 ", "hu = 300", 1);
        let e = generate(&src, "specs/x.toml", "x", None).unwrap_err();
        assert_eq!(e.len(), 2, "{e:?}");
        assert!(
            e[0].starts_with("specs/x.toml:12:8: vehicle.mass: expected "),
            "{e:?}"
        );
        assert!(e[0].ends_with("found -5.0"), "{e:?}");
        assert!(
            e[1].starts_with("specs/x.toml:26:6: translation.hu: expected "),
            "{e:?}"
        );
        assert!(e[1].ends_with("found 300"), "{e:?}");
        assert!(e.iter().all(|m| !m.contains('\n')), "{e:?}");
    }

    #[test]
    fn codegen_errors_get_the_position_of_their_key() {
        let src = include_str!("../tests/ui/specs/ill-conditioned.toml");
        let e = generate(src, "ill.toml", "x", None).unwrap_err();
        assert_eq!(e.len(), 1, "{e:?}");
        let e = &e[0];
        // `[rotation]` is on line 23 of that file; the key starts in column 2.
        assert!(
            e.starts_with("ill.toml:23:2: cannot generate the controller: `rotation`: "),
            "{e}"
        );
        assert!(e.contains("cond(H) = "), "{e}");
    }

    #[test]
    fn good_spec_gives_a_module_of_the_requested_name() {
        let src = quadctl_spec::PAPER_SPEC;
        let generated = generate(src, "specs/paper.toml", "my_paper", None).unwrap();
        let module: syn::ItemMod = syn::parse2(generated.module).unwrap();
        assert_eq!(module.ident, "my_paper");
        // The paper's tuning is unstable at its own 5 kg: the build is told.
        assert!(!generated.warnings.is_empty());
    }

    #[test]
    fn analysis_require_turns_the_warning_into_an_error_at_its_key() {
        let src = format!("{}\n[analysis]\nrequire = true\n", quadctl_spec::PAPER_SPEC);
        let e = generate(&src, "specs/x.toml", "x", None).err().unwrap();
        assert_eq!(e.len(), 1, "{e:?}");
        let e = &e[0];
        let line = src.lines().position(|l| l.starts_with("require")).unwrap() + 1;
        assert!(e.starts_with(&format!("specs/x.toml:{line}:1: ")), "{e}");
        assert!(
            e.contains("`analysis.require`") && e.contains("unstable"),
            "{e}"
        );
    }
}
