//! Sane limits on sizes and counts. They keep generated arrays, solver work and simulation
//! length bounded for any accepted file; none of them is close to what the paper needs.

/// Largest prediction horizon H_p (samples). The paper's translational MPC uses 150; at 2000
/// the condensed Hessian of one axis is already (3·H_u)² doubles and the preview 3·H_p.
pub const MAX_HORIZON: usize = 2000;

/// Largest number of observer integration substeps per controller sample: the runtime
/// observer's own limit, so an accepted spec never runs fewer substeps than it asks for.
pub const MAX_SUBSTEPS: usize = quadctl_runtime::MAX_SUBSTEPS as usize;

/// Largest iteration cap of the generated dual active-set solver.
pub const MAX_ITERATIONS: usize = 10_000;

/// Default iteration cap of the dual active-set solver (`*.constraints.max_iterations`).
pub const DEFAULT_MAX_ITERATIONS: usize = 100;

/// Largest measurement delay in controller samples (`faults.delay_samples`).
pub const MAX_DELAY_SAMPLES: usize = 1000;

/// Largest measurement delay in controller samples the stability analysis certifies at
/// (`analysis.delay`): each sample of delay adds states to the closed loop it analyses.
pub const MAX_ANALYSIS_DELAY: usize = 50;

/// Largest number of plant steps in one scenario (`duration / dt`): 10⁹ steps is about
/// 17 minutes of compute at the simulator's 10⁶ RK4 steps per second target.
pub const MAX_PLANT_STEPS: f64 = 1.0e9;

/// Longest `name` in characters.
pub const MAX_NAME_LEN: usize = 64;
