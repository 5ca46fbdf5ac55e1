//! The controller of a 1.2 kg quadrotor, generated from `specs/my-quad.toml` by `build.rs`
//! (see `docs/fly-your-own-vehicle.md`).
#![no_std]
#![forbid(unsafe_code)]
#![warn(missing_docs)]

include!(concat!(env!("OUT_DIR"), "/my_quad.rs"));
