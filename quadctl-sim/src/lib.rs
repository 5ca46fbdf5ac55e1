//! quadctl-sim: the shared plant simulator of quadctl.
//!
//! - [`plant`]: the 6-DOF quadrotor of docs/model.md, "Plant" (body drag, mass variation,
//!   rotor lag and limits, the allocation matrix G, wind force and moment), fixed-step RK4.
//! - [`dryden`]: Dryden turbulence (MIL-F-8785C low altitude, MIL-HDBK-1797 option),
//!   exactly discretised, seeded and reproducible on every platform, plus a mean wind.
//! - [`trajectory`]: set-point trajectories (circle, hover, step, figure-eight) with the
//!   preview an MPC needs and the tracking error of the paper's metrics.
//! - [`run()`]: the closed loop over any [`quadctl_runtime::Controller`] of 4, 6 or 8 rotors, with
//!   [`Metrics`] (ISE, IAE, E_r, f1..fN, thrust ripple), divergence detection and a per-sample CSV log.
//!
//! Every transcendental function goes through `libm`, and every random number through the
//! crate's own xoshiro256** generator, so a scenario and a seed give the same flight on
//! every platform.
//!
//! ```
//! use quadctl_runtime::{Command, Controller, Measurement};
//!
//! /// Every rotor at the speed that carries the scenario's 7 kg: no feedback at all.
//! struct Open(f64);
//! impl Controller for Open {
//!     fn sample_time(&self) -> f64 { 0.01 }
//!     fn preview_len(&self) -> usize { 0 }
//!     fn step_with_yaw(&mut self, _: &Measurement, _: &[[f64; 3]], _: &[f64]) -> Command {
//!         Command { w_cmd: [self.0; 4], ..Command::default() }
//!     }
//!     fn reset(&mut self) {}
//! }
//!
//! let scenario = quadctl_spec::Scenario::paper();
//! let hover = (7.0 * 9.81 / (4.0 * 3.0e-6_f64)).sqrt();
//! let options = quadctl_sim::RunOptions { duration: Some(1.0), ..Default::default() };
//! let flight = quadctl_sim::run(&mut Open(hover), &scenario, &options)?;
//! // Started on the orbit, it drifts off the circle as the set-point moves on.
//! assert!(flight.metrics.ise > 0.0 && flight.metrics.ise.is_finite());
//! # Ok::<(), quadctl_sim::SimError>(())
//! ```
#![forbid(unsafe_code)]
#![warn(missing_docs)]

mod any;
pub mod counts;
pub mod dryden;
mod error;
pub mod kinematics;
pub mod log;
pub mod metrics;
pub mod narrow;
pub mod plant;
pub mod rng;
mod rotors;
pub mod run;
pub mod trajectory;

pub use any::AnyController;
pub use counts::{SampleCounts, DEGRADED_FRACTION};
pub use dryden::{intensities, scale_lengths, Turbulence, WindField};
pub use error::SimError;
pub use log::{write_csv, LogRow};
pub use metrics::{
    unscored, Metrics, RippleMeter, TrackingMeter, Unscored, RIPPLE_START, RIPPLE_WINDOW,
};
pub use narrow::Narrow;
pub use plant::{Accelerations, Plant, PlantInput, PlantState};
pub use rotors::{Rotors, MAX_ROTORS};
pub use run::{run, RunOptions, RunResult};
pub use trajectory::{AnyTrajectory, Trajectory};
