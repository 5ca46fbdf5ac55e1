//! Build-time checks of a subsystem's design beyond the Hessian's condition number:
//! the size of the code it would emit, and the stability of its nominal closed loop.
//!
//! The Hessian is checked where it is factored ([`MAX_CONDITION`](super::MAX_CONDITION), in
//! `condensed`): cond₂(H) is reported by `quadctl check` and a design past the limit is refused.
//!
//! # Size
//! A subsystem whose generated constants would exceed [`MAX_SUBSYSTEM_CONST_BYTES`] is refused
//! (`<subsystem>.hu`). [`size_floor`] bounds the size from below from the horizons alone,
//! before anything is designed, so an absurd spec (e.g. a bounded MPC with H_u = 2000, whose
//! H alone is 32 MB) fails at once instead of after minutes of factorisation; the
//! exact figure ([`SubsystemDesign::const_bytes`]) is checked once the design exists.
//!
//! # Nominal closed loop
//! The unconstrained first move is Δu = Σ P_i·s_p(k+i) − S·s_p(k) − X·x − U·u(k−1) (see
//! `gains`). Regulating to a constant set-point (s_p = 0 after a shift of the origin), the
//! nominal model x⁺ = A·x + B·(u(k−1) + Δu) closed with it is the augmented system
//!
//! ```text
//! [x⁺; u⁺] = [[A − B·X, B·(I − U)], [−X, I − U]] · [x; u(k−1)]
//! ```
//!
//! per kernel (one per axis group, or the coupled form). A spectral radius ρ above
//! 1 + [`STABILITY_TOLERANCE`] means the controller diverges on its own model without any
//! disturbance. Such a design is **warned about, not refused**: [`warnings`] lists it and
//! `Config::compile` prints it as a `cargo:warning`; [`check_stable`] is the refusal for callers
//! that want it. (Short horizons are unstable in this sense, e.g. H_p ≤ 10 with H_u = 1 on the
//! translation's double integrator, and such specs are legitimate small fixtures for code
//! shape; a flight needs a horizon that sees the loop settle.) Bounds do not enter: a bounded
//! MPC is checked with its unconstrained gains (away from the bounds it is that law). A loop
//! with ρ within the tolerance of 1 passes: a very long T_ref leaves an eigenvalue near 1
//! (position errors decay arbitrarily slowly), which is slow but not divergent.
//!
//! Only the nominal linear loop is checked. The cascade with the attitude loop, rotor lag and a
//! mass the model does not know can still be unstable when this check passes: that is measured
//! in flight (`generated-examples/examples/faults.rs`), not decided here.

use nalgebra::linalg::Schur;
use nalgebra::DMatrix;

use super::{Design, SubsystemDesign, SubsystemProblem, F64_BYTES};
use crate::Error;

/// Largest constant data one subsystem's generated code may hold, in bytes (2 MiB, 262 144 f64
/// literals; a whole controller at most twice that). The paper's unconstrained translation
/// holds 1.2 KiB, its bounded one (specs/paper-constrained.toml) 13.3 KiB. Past 2 MiB the table is beyond what a microcontroller's
/// flash would give a controller and beyond what a sensible horizon needs.
pub const MAX_SUBSYSTEM_CONST_BYTES: usize = 2 * 1024 * 1024;

/// Slack on the spectral radius of the nominal closed loop: ρ ≤ 1 + this passes. It absorbs the
/// rounding of an eigenvalue that is exactly 1 in exact arithmetic.
pub const STABILITY_TOLERANCE: f64 = 1e-9;

/// Iteration cap of the Schur decomposition (the loop matrices have at most a few dozen rows).
const SCHUR_ITERATIONS: usize = 10_000;

/// The nominal closed loop of one kernel.
#[derive(Debug, Clone, PartialEq)]
pub struct KernelLoop {
    /// The axes that share this kernel (all three when coupled).
    pub axes: Vec<usize>,
    /// Eigenvalues (re, im) of the augmented closed-loop matrix.
    pub eigenvalues: Vec<(f64, f64)>,
    /// Their largest modulus ρ (∞ when the eigenvalues could not be computed).
    pub spectral_radius: f64,
}

/// The augmented closed-loop matrix [[A − B·X, B·(I − U)], [−X, I − U]] of x⁺ = A·x + B·u,
/// u = u(k−1) + Δu, Δu = −X·x − U·u(k−1). `None` when the shapes do not agree.
pub fn closed_loop_matrix(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    state_gain: &DMatrix<f64>,
    input_gain: &DMatrix<f64>,
) -> Option<DMatrix<f64>> {
    let (n, m) = (a.nrows(), b.ncols());
    let shapes = a.ncols() == n
        && b.nrows() == n
        && state_gain.shape() == (m, n)
        && input_gain.shape() == (m, m);
    if !shapes {
        return None;
    }
    let i_minus_u = DMatrix::<f64>::identity(m, m) - input_gain;
    let mut cl = DMatrix::<f64>::zeros(n + m, n + m);
    cl.view_mut((0, 0), (n, n)).copy_from(&(a - b * state_gain));
    cl.view_mut((0, n), (n, m)).copy_from(&(b * &i_minus_u));
    cl.view_mut((n, 0), (m, n)).copy_from(&(-state_gain));
    cl.view_mut((n, n), (m, m)).copy_from(&i_minus_u);
    Some(cl)
}

/// Eigenvalues (re, im) of a square matrix; `None` when it is not finite or the Schur iteration
/// does not converge.
pub fn eigenvalues(m: &DMatrix<f64>) -> Option<Vec<(f64, f64)>> {
    if !m.is_square() || m.iter().any(|v| !v.is_finite()) {
        return None;
    }
    let schur = Schur::try_new(m.clone(), f64::EPSILON, SCHUR_ITERATIONS)?;
    Some(
        schur
            .complex_eigenvalues()
            .iter()
            .map(|z| (z.re, z.im))
            .collect(),
    )
}

/// The nominal closed loop of every kernel of `design`, from its discrete (A, B) and its folded
/// unconstrained first-move gains X, U.
pub fn closed_loops(design: &SubsystemDesign) -> Vec<KernelLoop> {
    design
        .kernels
        .iter()
        .map(|k| {
            let cd = &k.condensed;
            let f = &k.first_move;
            let eigenvalues = closed_loop_matrix(&cd.problem.a, &cd.problem.b, &f.state, &f.input)
                .and_then(|cl| eigenvalues(&cl));
            let spectral_radius = eigenvalues.as_ref().map_or(f64::INFINITY, |e| {
                e.iter().map(|&(re, im)| re.hypot(im)).fold(0.0, f64::max)
            });
            KernelLoop {
                axes: k.axes.clone(),
                eigenvalues: eigenvalues.unwrap_or_default(),
                spectral_radius,
            }
        })
        .collect()
}

/// The largest spectral radius over the kernels of `design` (see [`closed_loops`]).
pub fn spectral_radius(design: &SubsystemDesign) -> f64 {
    closed_loops(design)
        .iter()
        .map(|l| l.spectral_radius)
        .fold(0.0, f64::max)
}

/// Refuse a designed subsystem whose constants exceed [`MAX_SUBSYSTEM_CONST_BYTES`] (the exact
/// figure, [`SubsystemDesign::const_bytes`]).
pub fn check_const_bytes(design: &SubsystemDesign) -> Result<(), Error> {
    check_bytes(&design.problem, design.const_bytes())
}

/// The nominal closed loops of `design` with a spectral radius above 1 + [`STABILITY_TOLERANCE`],
/// as errors (`Error::Design` with the subsystem as key). Empty when both loops are stable.
pub fn unstable_loops(design: &Design) -> Vec<Error> {
    [&design.translation, &design.rotation]
        .into_iter()
        .flat_map(|sub| {
            closed_loops(sub)
                .into_iter()
                // A NaN radius (never expected: the gains are checked finite) counts as unstable.
                .filter(|l| !stable(l.spectral_radius))
                .map(move |l| unstable(sub, &l))
        })
        .collect()
}

/// The build-time warnings of `design`, one line each: every unstable nominal loop
/// ([`unstable_loops`]). `Config::compile` prints them as `cargo:warning=` lines.
pub fn warnings(design: &Design) -> Vec<String> {
    unstable_loops(design)
        .iter()
        .map(|e| format!("warning: {e}"))
        .collect()
}

/// Refuse `design` if a nominal loop is unstable: the strict form of [`warnings`], for callers
/// that want the refusal (the default pipeline only warns, see the module docs).
pub fn check_stable(design: &Design) -> Result<(), Error> {
    match unstable_loops(design).into_iter().next() {
        Some(e) => Err(e),
        None => Ok(()),
    }
}

/// ρ ≤ 1 + tolerance; false for NaN.
fn stable(rho: f64) -> bool {
    rho <= 1.0 + STABILITY_TOLERANCE
}

fn unstable(design: &SubsystemDesign, l: &KernelLoop) -> Error {
    let names = if design.problem.name == "rotation" {
        ["roll", "pitch", "yaw"]
    } else {
        ["x", "y", "z"]
    };
    let axes: Vec<&str> = l
        .axes
        .iter()
        .map(|&a| names.get(a).copied().unwrap_or("?"))
        .collect();
    Error::Design {
        key: design.problem.name.clone(),
        message: format!(
            "the nominal closed loop is unstable ({}: spectral radius {:.9} > 1 + \
             {STABILITY_TOLERANCE:e}), so the MPC diverges on its own model; lengthen `hp` so \
             the horizon sees the loop settle (the paper uses 150 and 10 samples)",
            axes.join(", "),
            l.spectral_radius
        ),
    }
}

/// Refuse, before designing, a subsystem whose constants would certainly exceed
/// [`MAX_SUBSYSTEM_CONST_BYTES`] (see [`size_floor`]).
pub fn check_size(problem: &SubsystemProblem) -> Result<(), Error> {
    check_bytes(problem, size_floor(problem))
}

fn check_bytes(problem: &SubsystemProblem, bytes: usize) -> Result<(), Error> {
    if bytes <= MAX_SUBSYSTEM_CONST_BYTES {
        return Ok(());
    }
    let bounded = if bounded(problem) {
        " (the bounded MPC holds (H_u)² factor entries per axis)"
    } else {
        ""
    };
    Err(Error::Design {
        key: format!("{}.hu", problem.name),
        message: format!(
            "the generated code would hold at least {bytes} B of constants, more than the \
             {MAX_SUBSYSTEM_CONST_BYTES} B a subsystem may{bounded}; shorten `hu` or `hp`"
        ),
    })
}

fn bounded(problem: &SubsystemProblem) -> bool {
    problem.mpc.constraints.as_ref().is_some_and(|c| {
        c.u_min.is_some() || c.u_max.is_some() || c.du_min.is_some() || c.du_max.is_some()
    })
}

/// A lower bound on the bytes of constants a subsystem's design will emit, from its sizes only:
/// one kernel of one axis (the smallest layout any structure gives), with the same counts as
/// [`SubsystemDesign::const_bytes`]. Saturates instead of overflowing.
pub fn size_floor(problem: &SubsystemProblem) -> usize {
    let m = problem.b_c.ncols().max(1);
    // One axis: one input, one output, n/m states.
    let n_axis = (problem.a_c.nrows() / m).max(1);
    let mpc = &problem.mpc;
    let rows = mpc.hp.saturating_sub(mpc.hw).saturating_add(1);
    // A fold with `g` gain rows: preview (g × rows), preview_sum and shaping (g × 1 each),
    // state (g × n), input (g × 1).
    let fold = |g: usize| g.saturating_mul(rows.saturating_add(3).saturating_add(n_axis));
    let constants = if bounded(problem) {
        let vars = mpc.hu;
        let square = vars.saturating_mul(vars);
        let triangle = square.saturating_add(vars) / 2;
        // Linear term (its preview gain as one Toeplitz sequence of rows + vars − 1 values,
        // the smallest form it takes), H and H⁻¹, the packed start factor and the 12 bound
        // values.
        let toeplitz = rows.saturating_add(vars).saturating_sub(1);
        vars.saturating_mul(3usize.saturating_add(n_axis))
            .saturating_add(toeplitz)
            .saturating_add(square.saturating_mul(2))
            .saturating_add(triangle)
            .saturating_add(12)
    } else {
        // The per-axis preview gain is emitted once per axis (3 × rows; a coupled kernel's
        // 3 × 3 blocks are more).
        fold(1).saturating_add(rows.saturating_mul(2))
    };
    constants.saturating_mul(F64_BYTES)
}
