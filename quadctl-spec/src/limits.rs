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

/// Plausibility ranges of the spec's numbers (inclusive): a value outside is refused at its
/// line and column with the way to change it. They are wide (several decades around any
/// vehicle that flies) and exist so that a typo such as `r = 1e300` is an error, not a design
/// whose every solve fails.
pub mod plausible {
    /// `sample_time`, s.
    pub const SAMPLE_TIME: (f64, f64) = (1e-5, 1.0);
    /// `*.tref`, s.
    pub const TREF: (f64, f64) = (1e-4, 1e4);
    /// `*.q` (0 allowed: an unweighted axis).
    pub const Q: (f64, f64) = (0.0, 1e10);
    /// `*.r`.
    pub const R: (f64, f64) = (1e-14, 1e10);
    /// `vehicle.mass`, kg.
    pub const MASS: (f64, f64) = (1e-3, 1e4);
    /// `vehicle.arm_length`, m.
    pub const ARM_LENGTH: (f64, f64) = (1e-3, 100.0);
    /// `vehicle.inertia`, kg·m².
    pub const INERTIA: (f64, f64) = (1e-9, 1e5);
    /// `vehicle.drag` (k_d), N·s/m.
    pub const DRAG: (f64, f64) = (1e-9, 1e4);
    /// `vehicle.lift_coefficient` (b), N·s².
    pub const LIFT_COEFFICIENT: (f64, f64) = (1e-12, 1.0);
    /// `vehicle.torque_coefficient` (d), N·m·s².
    pub const TORQUE_COEFFICIENT: (f64, f64) = (1e-15, 1.0);
    /// `vehicle.gravity`, m/s².
    pub const GRAVITY: (f64, f64) = (0.1, 100.0);
    /// `vehicle.rotor_speed_max`, rad/s.
    pub const ROTOR_SPEED_MAX: (f64, f64) = (1.0, 1e6);
}

/// Most errors reported for one file; the rest are counted in one last error ("N more").
/// Locating an error is linear in the file, so the cap keeps a file of 10⁵ bad keys linear.
pub const MAX_ERRORS: usize = 100;

/// Largest spec or scenario file read, bytes (the shipped specs are under 10 kB). A larger
/// file is refused before it is read.
pub const MAX_FILE_BYTES: u64 = 1 << 20;

/// Longest source line shown in an error's caret view, characters; a longer one is cut to a
/// window around the error.
pub const MAX_SNIPPET_CHARS: usize = 120;
