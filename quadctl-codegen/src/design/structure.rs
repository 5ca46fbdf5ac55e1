//! Structure detection: a subsystem's problem splits into independent per-axis problems.
//!
//! Axis `a` of an `m`-input problem owns the states `a, a + m, a + 2m, …` (for x = (z, ż):
//! its position and its velocity), input `a` and output `a`. The problem decouples when every
//! entry of A, B and C that links two different axes is exactly zero and Q and R are diagonal:
//! then Θ_z, H and K are block-diagonal under that permutation and the three axes are three
//! independent problems. Exact zeros, not a tolerance: the claim is that the split loses nothing.

use nalgebra::DMatrix;

/// How a subsystem's MPC is laid out in the generated code: independent per-axis problems
/// (every spec's problem decouples), axes with identical data sharing one kernel.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Structure {
    /// Kernel index per axis: `axis_kernel[a]` is the kernel that axis `a` uses.
    pub axis_kernel: Vec<usize>,
}

impl Structure {
    /// A short human description, e.g. `decoupled, 3 axes share 1 kernel`.
    pub fn describe(&self) -> String {
        let axis_kernel = &self.axis_kernel;
        let kernels = axis_kernel.iter().max().map_or(0, |k| k + 1);
        if kernels == 1 {
            format!("decoupled, {} axes share 1 kernel", axis_kernel.len())
        } else {
            format!("decoupled, {} axes in {kernels} kernels", axis_kernel.len())
        }
    }
}

/// The states of axis `axis` in an `n`-state, `m`-input problem.
pub(crate) fn axis_states(n: usize, m: usize, axis: usize) -> Vec<usize> {
    (axis..n).step_by(m.max(1)).collect()
}

/// Whether (A, B, C, Q, R) split into `m` independent axes (see the module documentation).
pub fn decouples(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    c: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
) -> bool {
    let n = a.nrows();
    let m = b.ncols();
    if m == 0 || n % m != 0 || c.nrows() != m || q.shape() != (m, m) || r.shape() != (m, m) {
        return false;
    }
    let cross_zero = |mat: &DMatrix<f64>,
                      row_axis: &dyn Fn(usize) -> usize,
                      col_axis: &dyn Fn(usize) -> usize| {
        (0..mat.nrows())
            .all(|i| (0..mat.ncols()).all(|j| row_axis(i) == col_axis(j) || mat[(i, j)] == 0.0))
    };
    let state = |s: usize| s % m;
    let own = |i: usize| i;
    cross_zero(a, &state, &state)
        && cross_zero(b, &state, &own)
        && cross_zero(c, &own, &state)
        && cross_zero(q, &own, &own)
        && cross_zero(r, &own, &own)
}

/// One axis's sub-problem (A_a, B_a, C_a, q_a, r_a) of a decoupling problem.
pub(crate) fn axis_part(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    c: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
    axis: usize,
) -> [DMatrix<f64>; 5] {
    let states = axis_states(a.nrows(), b.ncols(), axis);
    let k = states.len();
    let aa = DMatrix::from_fn(k, k, |i, j| a[(states[i], states[j])]);
    let ba = DMatrix::from_fn(k, 1, |i, _| b[(states[i], axis)]);
    let ca = DMatrix::from_fn(1, k, |_, j| c[(axis, states[j])]);
    let qa = DMatrix::from_element(1, 1, q[(axis, axis)]);
    let ra = DMatrix::from_element(1, 1, r[(axis, axis)]);
    [aa, ba, ca, qa, ra]
}
