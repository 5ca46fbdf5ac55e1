//! Controllers generated from the shipped specs: `paper` and `paper_constrained` by `build.rs`
//! (quadctl-codegen's `Config`), `hover_small` in place by the `controller!` macro.
//!
//! The library is `no_std` and holds controllers only: each module is a
//! `quadctl_runtime::Core` around two generated MPC laws, with its constants.
#![no_std]
#![forbid(unsafe_code)]
#![warn(missing_docs)]

include!(concat!(env!("OUT_DIR"), "/paper.rs"));
include!(concat!(env!("OUT_DIR"), "/paper_constrained.rs"));

quadctl_macros::controller!(
    /// `specs/hover-small.toml`, generated in place by the `controller!` macro.
    // A small code-shape fixture with the paper's outer-loop weights: its closed loop is
    // unstable at the nominal 5 kg, which the macro reports as a deprecation warning; the
    // warning is known here (README, "Fit to fly").
    #[allow(deprecated)]
    pub mod hover_small = "../specs/hover-small.toml"
);
