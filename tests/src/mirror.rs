//! The generated law's bounded QP, re-solved in full with the same data and solver.
//!
//! A generated law returns only the first move and an active-constraint count; its
//! workspaces are private. To compare whole active sets and whole ΔU with the reference, the
//! mirror rebuilds the QP each kernel of the generated code solves, from quadctl-codegen's
//! design (the very matrices the generated constants print: J = L⁻ᵀ, the rows, the folded
//! linear term), and runs quadctl-runtime's dual active-set solver on it, cold. The suite
//! then checks the chain: generated first move = mirror first move (same algorithm, same
//! data), generated active count = mirror active count, and mirror = Clarabel reference on
//! the whole ΔU and the active set.

use nalgebra::{DMatrix, DVector};
use quadctl_codegen::design::{Kernel, QpGains, SubsystemDesign};
use quadctl_reference::{BoundKind, BoundRow};
use quadctl_runtime::qp::{HeapQp, QpStatus, Side};
use quadctl_spec::Spec;

use crate::cases::{CasePreview, LawCase, Subsystem};

/// The mirror's optimum of one sample's QP (all kernels, all axes).
#[derive(Debug, Clone, PartialEq)]
pub struct MirrorSolution {
    /// ΔU, 3·H_u values ordered by move then axis (`du[3*j + axis]`), as the reference's.
    pub du: Vec<f64>,
    /// Active rows with their multipliers, sorted by row.
    pub active: Vec<(BoundRow, f64)>,
    /// Every kernel's QP ended `Optimal`.
    pub optimal: bool,
    /// Per axis: the QP that holds the axis ended `Optimal`.
    pub axis_optimal: [bool; 3],
    /// The most solver iterations one kernel's QP took.
    pub iterations: usize,
    /// Independent KKT check of the optimum with the design's Hessian H (not the factor the
    /// solver used): max over kernels of ‖H x − f − Σ_lower λ a + Σ_upper λ a‖∞ relative to
    /// max(1, ‖f‖∞, ‖H x‖∞).
    pub kkt: f64,
    /// The smallest multiplier of an active row (+∞ when none is active).
    pub min_multiplier: f64,
    /// The unconstrained optimum ΔU* (same layout as `du`); when a QP stops without an optimum
    /// the generated fallback clips the solver's iterate (`du` here), not this.
    pub unconstrained: Vec<f64>,
}

impl MirrorSolution {
    /// The active rows, sorted.
    pub fn active_rows(&self) -> Vec<BoundRow> {
        self.active.iter().map(|(r, _)| *r).collect()
    }
}

/// One subsystem's bounded QP as the generated code holds it.
#[derive(Debug, Clone)]
pub struct Mirror {
    design: SubsystemDesign,
    max_iterations: Option<usize>,
}

/// One kernel QP's outcome: moves, unconstrained moves, active (row, side, multiplier),
/// status, iterations.
type KernelOutcome = (Vec<f64>, Vec<f64>, Vec<(usize, Side, f64)>, QpStatus, usize);

impl Mirror {
    /// The mirror of `spec`'s subsystem; `None` when the subsystem has no bounds.
    pub fn new(spec: &Spec, sub: Subsystem) -> Result<Option<Mirror>, String> {
        let design = quadctl_codegen::design(spec).map_err(|e| e.to_string())?;
        let design = match sub {
            Subsystem::Translation => design.translation,
            Subsystem::Rotation => design.rotation,
        };
        if design.bounds.is_none() {
            return Ok(None);
        }
        Ok(Some(Mirror {
            design,
            max_iterations: None,
        }))
    }

    /// Overrides the spec's iteration cap (`None`: the spec's, as the generated code).
    pub fn with_max_iterations(mut self, cap: Option<usize>) -> Self {
        self.max_iterations = cap;
        self
    }

    /// Solves every kernel's QP of the sample; `None` when a kernel's QP cannot be built.
    pub fn solve(&self, case: &LawCase) -> Option<MirrorSolution> {
        let bounds = self.design.bounds?;
        let hu = self.design.problem.mpc.hu;
        let mut du = vec![0.0; 3 * hu];
        let mut unconstrained = vec![0.0; 3 * hu];
        let mut active = Vec::new();
        let mut optimal = true;
        let mut axis_optimal = [true; 3];
        let mut iterations = 0;
        let mut kkt = 0.0_f64;
        let mut min_multiplier = f64::INFINITY;
        let cap = self.max_iterations.unwrap_or(bounds.max_iterations);
        for kernel in &self.design.kernels {
            let gains = kernel.qp.as_ref()?;
            // One QP per axis.
            for group in kernel.axes.iter().map(|&a| vec![a]) {
                let f = linear_term(kernel, &group, case);
                let g: Vec<f64> = f.iter().map(|v| -v).collect();
                let n = g.len();
                let kinds = gains.kinds;
                // The generated code's row bounds: Δu rows first (when held), then u rows.
                let (lower, upper): (Vec<f64>, Vec<f64>) = (0..gains.rows.nrows())
                    .map(|i| {
                        let a = group[i % group.len()];
                        if kinds.du && i < n {
                            (bounds.du_min[a], bounds.du_max[a])
                        } else {
                            (
                                bounds.u_min[a] - case.u_prev[a],
                                bounds.u_max[a] - case.u_prev[a],
                            )
                        }
                    })
                    .unzip();
                let (x, x0, act, status, its) = solve_heap(gains, &g, &lower, &upper, cap)?;
                optimal &= status == QpStatus::Optimal;
                for &a in &group {
                    axis_optimal[a] = status == QpStatus::Optimal;
                }
                iterations = iterations.max(its);
                kkt = kkt.max(stationarity(&kernel.condensed.h, &gains.rows, &f, &x, &act));
                for (_, _, lambda) in &act {
                    min_multiplier = min_multiplier.min(*lambda);
                }
                let m = group.len();
                for (v, (value, free)) in x.iter().zip(&x0).enumerate() {
                    let (j, a) = (v / m, group[v % m]);
                    du[3 * j + a] = *value;
                    unconstrained[3 * j + a] = *free;
                }
                for (row, side, lambda) in act {
                    let du_row = kinds.du && row < n;
                    let r = if du_row {
                        row
                    } else {
                        row - if kinds.du { n } else { 0 }
                    };
                    let kind = match (du_row, side) {
                        (true, Side::Lower) => BoundKind::DuMin,
                        (true, Side::Upper) => BoundKind::DuMax,
                        (false, Side::Lower) => BoundKind::UMin,
                        (false, Side::Upper) => BoundKind::UMax,
                    };
                    let bound = BoundRow {
                        mv: r / m,
                        axis: group[r % m],
                        kind,
                    };
                    active.push((bound, lambda));
                }
            }
        }
        active.sort_by_key(|a| a.0);
        Some(MirrorSolution {
            du,
            active,
            optimal,
            axis_optimal,
            iterations,
            kkt,
            min_multiplier,
            unconstrained,
        })
    }
}

/// ‖H x − f − Σ_lower λ a + Σ_upper λ a‖∞ / max(1, ‖f‖∞, ‖H x‖∞) (+∞ if not finite).
fn stationarity(
    h: &DMatrix<f64>,
    rows: &DMatrix<f64>,
    f: &DVector<f64>,
    x: &[f64],
    active: &[(usize, Side, f64)],
) -> f64 {
    let hx = h * DVector::from_column_slice(x);
    let mut r = &hx - f;
    for (row, side, lambda) in active {
        let a = rows.row(*row).transpose();
        match side {
            Side::Lower => r -= a * *lambda,
            Side::Upper => r += a * *lambda,
        }
    }
    let scale = 1.0_f64.max(f.amax()).max(hx.amax());
    let v = r.amax() / scale;
    if v.is_finite() {
        v
    } else {
        f64::INFINITY
    }
}

/// The QP's f for the axes `group` of `kernel` (generated: `gradient` = −f).
fn linear_term(kernel: &Kernel, group: &[usize], case: &LawCase) -> DVector<f64> {
    let cd = &kernel.condensed;
    let states: Vec<f64> = group
        .iter()
        .map(|&a| case.x[a])
        .chain(group.iter().map(|&a| case.x[a + 3]))
        .collect();
    let x = DVector::from_vec(states);
    let u = DVector::from_vec(group.iter().map(|&a| case.u_prev[a]).collect());
    let point = |p: &[f64; 3]| DVector::from_vec(group.iter().map(|&a| p[a]).collect());
    let preview: Vec<DVector<f64>> = match &case.preview {
        CasePreview::Samples(s) => s.iter().map(point).collect(),
        CasePreview::Constant(c) => vec![point(c)],
    };
    let fold = match &kernel.qp {
        Some(q) => &q.linear,
        None => &kernel.first_move,
    };
    fold.apply(cd, &x, &u, &preview)
}

/// Runs the runtime's solver, cold, on the QP of `gains` (its `H` and start factor computed
/// from `J` as the generated constants are).
fn solve_heap(
    gains: &QpGains,
    g: &[f64],
    lower: &[f64],
    upper: &[f64],
    max_iterations: usize,
) -> Option<KernelOutcome> {
    let n = gains.j.nrows();
    let row_major = |m: &DMatrix<f64>| -> Vec<f64> {
        (0..n)
            .flat_map(|r| (0..n).map(move |c| m[(r, c)]))
            .collect()
    };
    let (h, inverse) = (row_major(&gains.h), row_major(&gains.inverse));
    let mut qp = HeapQp::new(h, &inverse, gains.inputs, gains.kinds.du, gains.kinds.u)?;
    let (mut x0, mut x) = (vec![0.0; n], vec![0.0; n]);
    qp.unconstrained(g, &mut x0);
    let outcome = qp.solve(g, lower, upper, max_iterations, &mut x);
    let ws = qp.workspace();
    let active = ws
        .active()
        .zip(ws.multipliers())
        .map(|((row, side), lambda)| (row, side, lambda))
        .collect();
    Some((
        x,
        x0,
        active,
        outcome.status,
        usize::from(outcome.iterations),
    ))
}
