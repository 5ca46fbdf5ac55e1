//! The one error type of the compiler.

use std::fmt;
use std::path::PathBuf;

/// Why a spec could not be compiled.
///
/// `Debug` prints the same report as `Display` (as anyhow and miette errors do), so a build
/// script's `fn main() -> Result<(), Box<dyn Error>>` shows readable errors; `{:#?}` gives the
/// structure instead.
#[non_exhaustive]
pub enum Error {
    /// The spec file did not parse or validate (every problem found, with positions).
    Spec {
        /// Every problem, in file order.
        errors: quadctl_spec::SpecErrors,
        /// The text that was parsed, when known: the report then shows each error's line
        /// with a caret underline, as rustc does.
        source_text: Option<String>,
    },
    /// A spec value that validates but cannot be designed for (`key` is the spec key).
    Design {
        /// Spec key, e.g. `translation.hu`.
        key: String,
        /// What is wrong and what would work.
        message: String,
    },
    /// The MPC Hessian H = Θ_zᵀQΘ_z + R is not positive definite, or its condition number is
    /// above [`MAX_CONDITION`](crate::design::MAX_CONDITION).
    NotPositiveDefinite {
        /// `translation` or `rotation`.
        subsystem: String,
        /// cond₂(H) (infinite when H is singular or indefinite).
        cond: f64,
    },
    /// Reading a spec or writing generated code failed.
    Io {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// A build option is unusable (e.g. a runtime path that is not a Rust path, or no OUT_DIR).
    Config(String),
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::Spec {
                errors,
                source_text: Some(text),
            } => {
                // A first line of its own: `main` returning an error prints `Error: ` before it.
                let n = errors.errors.len();
                if let Some(first) = errors.errors.first() {
                    let s = if n == 1 { "" } else { "s" };
                    write!(f, "{} is not a valid spec: {n} error{s}\n\n", first.file)?;
                }
                f.write_str(errors.render(text).trim_end())
            }
            Error::Spec {
                errors,
                source_text: None,
            } => write!(f, "{errors}"),
            Error::Design { key, message } => write!(f, "`{key}`: {message}"),
            Error::NotPositiveDefinite { subsystem, cond } => write!(
                f,
                "`{subsystem}`: the MPC Hessian H = Θ_zᵀQΘ_z + R is not positive definite enough to \
                 factor (cond(H) = {cond:.3e}, limit {:.0e}); make `{subsystem}.r` larger against \
                 `{subsystem}.q`, or penalise more samples (`{subsystem}.hw` smaller)",
                crate::design::MAX_CONDITION
            ),
            Error::Io { path, source } => write!(f, "{}: {source}", path.display()),
            Error::Config(message) => write!(f, "configuration: {message}"),
        }
    }
}

impl fmt::Debug for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if !f.alternate() {
            return fmt::Display::fmt(self, f);
        }
        match self {
            Error::Spec {
                errors,
                source_text,
            } => f
                .debug_struct("Spec")
                .field("errors", errors)
                .field("source_text", source_text)
                .finish(),
            Error::Design { key, message } => f
                .debug_struct("Design")
                .field("key", key)
                .field("message", message)
                .finish(),
            Error::NotPositiveDefinite { subsystem, cond } => f
                .debug_struct("NotPositiveDefinite")
                .field("subsystem", subsystem)
                .field("cond", cond)
                .finish(),
            Error::Io { path, source } => f
                .debug_struct("Io")
                .field("path", path)
                .field("source", source)
                .finish(),
            Error::Config(message) => f.debug_tuple("Config").field(message).finish(),
        }
    }
}

impl std::error::Error for Error {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            Error::Io { source, .. } => Some(source),
            _ => None,
        }
    }
}

/// Spec errors without the source text (the report then has no snippets).
impl From<quadctl_spec::SpecErrors> for Error {
    fn from(errors: quadctl_spec::SpecErrors) -> Self {
        Error::Spec {
            errors,
            source_text: None,
        }
    }
}
