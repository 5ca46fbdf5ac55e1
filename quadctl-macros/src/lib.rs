//! `controller!`: compile a quadctl spec into a specialised controller module, in place.
//!
//! A thin shell over [`quadctl_codegen`], as `serde_derive` is over its library: it reads the
//! spec, validates it with `quadctl_spec`, and splices the module codegen emits.
//!
//! ```
//! // In a crate with `specs/paper.toml` this would be `pub mod paper = "specs/paper.toml"`.
//! quadctl_macros::controller!(
//!     /// A small controller.
//!     pub mod small = "tests/ui/specs/small.toml"
//! );
//!
//! use quadctl_runtime::Controller as _;
//! let c: small::Controller = small::controller();
//! assert_eq!(c.sample_time(), small::TS);
//! ```
//!
//! - The path resolves from the compiled crate's `CARGO_MANIFEST_DIR`; `QUADCTL_SPEC_DIR`, when
//!   set, replaces that base (trybuild UI tests need it). Absolute paths are taken as they are.
//! - The spec is tracked with `include_bytes!`, so editing it rebuilds the crate. (A change of
//!   `QUADCTL_SPEC_DIR` alone is not tracked: stable proc macros cannot declare env reads.)
//! - The generated code names `::quadctl_runtime`, so the calling crate depends on
//!   quadctl-runtime; `, runtime = ::path::to::runtime` names it when it is renamed or
//!   re-exported.
//! - A bad spec becomes one `compile_error!` per error at the path literal, each naming the
//!   file, line, column and key, followed by a stub module of the same name so no secondary
//!   errors follow.
#![forbid(unsafe_code)]
#![warn(missing_docs)]

mod backend;
mod expand;
mod input;
mod locate;
mod message;
mod resolve;
mod stub;

use proc_macro::TokenStream;

/// Expand a quadctl spec into a controller module: `controller!(pub mod NAME = "spec.toml");`.
///
/// See the [crate docs](crate) for the grammar, path resolution and error behaviour.
#[proc_macro]
pub fn controller(input: TokenStream) -> TokenStream {
    match syn::parse::<input::ControllerInput>(input) {
        Ok(parsed) => expand::expand(&parsed).into(),
        Err(e) => e.to_compile_error().into(),
    }
}
