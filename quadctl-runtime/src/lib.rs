//! quadctl-runtime: the nonlinear parts every quadctl controller shares.
//!
//! `#![no_std]`, no allocation, no panics: dynamic inversion, attitude command, allocation,
//! the sliding-mode disturbance observers, reference shaping, the dual active-set QP kernel,
//! and the [`Controller`] / [`MpcLaw`] traits that generated and reference controllers implement.
#![no_std]
#![forbid(unsafe_code)]
#![warn(missing_docs)]
// No panic paths in the kernels: indexing through iterators or `get`, no unwrap or expect.
#![cfg_attr(
    not(test),
    deny(
        clippy::indexing_slicing,
        clippy::unwrap_used,
        clippy::expect_used,
        clippy::panic
    )
)]

#[cfg(feature = "std")]
extern crate std;

pub mod allocation;
pub mod controller;
pub mod inversion;
pub mod law;
mod linalg;
pub mod observer;
pub mod params;
pub mod preview_sum;
pub mod shaping;
pub mod types;

pub use controller::{Controller, MpcLaw};
pub use params::{
    CoreParams, Discretization, ObserverInput, ObserverKind, ObserverParams, ThrustMode,
    VehicleParams,
};
pub use types::{Command, CommandStatus, Measurement, Preview, SolveStatus, SubsystemDiagnostics};

pub mod core;
pub mod qp;

pub use crate::core::Core;

/// Whether this build takes square roots with `std`'s vectorisable intrinsic (feature `std`)
/// rather than libm's; the values are the same bits either way. Bench reports print it.
pub const STD_SQRT: bool = cfg!(feature = "std");
pub use observer::Observer;
pub use preview_sum::{held_window_sum, preview_window_sum, window_sum};
