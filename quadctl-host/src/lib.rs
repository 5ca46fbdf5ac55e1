//! quadctl-host: what the `quadctl` command and its bindings (the Python package) share on a
//! host, so that both say and compute the same thing.
//!
//! - [`load`]: a spec file read with the CLI's limits (no special files, at most
//!   [`quadctl_spec::MAX_FILE_BYTES`], UTF-8) and validated, every error rustc-style
//!   ([`LoadError`]: a one-line message, the rendered block, and whether the path or the
//!   content is at fault).
//! - [`in_memory`]: a spec's law designed and run from memory at the spec's precision
//!   ([`InMemoryLaw`], [`InMemoryController`]) for 4, 6 or 8 rotors: the runtime kernels the
//!   generated module calls, bit for bit, bounded or not.
//! - [`check`]: `quadctl check` (design, whole-loop analysis, f32 move error bound) as text
//!   and as the `check --json` object.
//! - [`certify`]: `analysis.require` where a spec flies (the CLI's verbs, the Python
//!   `Controller`).
//!
//! ```
//! use quadctl_host::{InMemoryLaw, LoadedSpec};
//! use quadctl_runtime::{Controller, Measurement, ObserverKind};
//!
//! let loaded = LoadedSpec::from_text(quadctl_spec::PAPER_SPEC, "paper.toml")?;
//! let law = InMemoryLaw::load(&loaded)?;
//! // A controller of the spec's four rotors (`build::<6>` for a hexarotor's).
//! let mut c = law.build::<4>(ObserverKind::Astsmdo).expect("a quadrotor");
//! let preview = vec![[0.0, 5.0, 2.0]; c.preview_len() + 1];
//! let m = Measurement { p: [0.0, 5.0, 2.0], ..Measurement::default() };
//! let cmd = c.step(&m, &preview);
//! assert!(cmd.thrust > 0.0);
//! # Ok::<(), quadctl_host::LoadError>(())
//! ```
#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod certify;
pub mod check;
pub mod in_memory;
pub mod load;

pub use check::{Check, CheckOptions};
pub use in_memory::{in_memory_error, InMemoryController, InMemoryError, InMemoryLaw};
pub use load::{LoadError, LoadErrorKind, LoadedSpec};
