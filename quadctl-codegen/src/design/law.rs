//! A subsystem's MPC law run from memory: the design's tables, held in the law's float type,
//! evaluated by the very runtime kernels the generated module calls with its constants
//! ([`quadctl_runtime::first_move`] unconstrained, [`quadctl_runtime::law`] with its dual
//! active-set QP bounded). Its moves are the emitted module's, bit for bit. It is what
//! `quadctl fly` flies for a spec not compiled into it, and what `quadctl tune` flies its
//! candidates with.
//!
//! Unconstrained: Δu = Σ_i P_i·s_p(k+i) − S·s_p(k) − X·x − U·u(k−1) per kernel (see `gains`);
//! the preview is held at its last point, and an empty one holds z(k). Bounded: per axis the
//! QP's linear term from the same tables, then the same bounded step, warm-started from the
//! last sample.

use nalgebra::DMatrix;
use quadctl_runtime::first_move::{self, AxisGains};
use quadctl_runtime::qp::{HeapQp, Side};
use quadctl_runtime::{law, MpcLaw, Preview, Real, SolveStatus};

use super::{LawShape, QpGains, SubsystemDesign};

/// One kernel's gains, rounded to `F` as the emitted constants are.
#[derive(Debug, Clone, PartialEq)]
struct KernelGains<F> {
    /// The axes the kernel serves.
    axes: Vec<usize>,
    /// [g_i; 3] per sample.
    preview: Vec<[F; 3]>,
    preview_sum: F,
    shaping: F,
    state: [F; 2],
    input: F,
}

/// The unconstrained law of one subsystem, from its design, in `F` (f64 unless asked).
#[derive(Debug, Clone, PartialEq)]
pub struct DesignLaw<F = f64> {
    hp: usize,
    hw: usize,
    kernels: Vec<KernelGains<F>>,
}

/// Entry (i, j) of `m` rounded to `F` (0 outside the matrix).
fn at<F: Real>(m: &DMatrix<f64>, i: usize, j: usize) -> F {
    F::from_f64(m.get((i, j)).copied().unwrap_or(0.0))
}

impl<F: Real> DesignLaw<F> {
    /// The unconstrained law of `design` (a bounded design's law away from its bounds).
    pub fn new(design: &SubsystemDesign) -> Self {
        let kernels = design
            .kernels
            .iter()
            .map(|k| {
                let f = &k.first_move;
                KernelGains {
                    axes: k.axes.clone(),
                    preview: (0..f.preview.ncols())
                        .map(|i| [at(&f.preview, 0, i); 3])
                        .collect(),
                    preview_sum: at(&f.preview_sum, 0, 0),
                    shaping: at(&f.shaping, 0, 0),
                    state: [at(&f.state, 0, 0), at(&f.state, 0, 1)],
                    input: at(&f.input, 0, 0),
                }
            })
            .collect();
        DesignLaw {
            hp: design.problem.mpc.hp,
            hw: design.problem.mpc.hw,
            kernels,
        }
    }
}

impl<F: Real> MpcLaw<F> for DesignLaw<F> {
    fn horizon(&self) -> usize {
        self.hp
    }

    fn solve(
        &mut self,
        x: &[F; 6],
        u_prev: &[F; 3],
        preview: Preview<'_, F>,
    ) -> ([F; 3], SolveStatus) {
        let mut du = [F::ZERO; 3];
        for k in &self.kernels {
            let gains = AxisGains {
                preview: &k.preview,
                preview_sum: k.preview_sum,
                shaping: k.shaping,
                state: k.state,
                input: k.input,
            };
            first_move::axis_moves(&gains, &k.axes, self.hw, x, u_prev, preview, &mut du);
        }
        first_move::finished(du)
    }

    fn reset(&mut self) {}
}

/// The columns of `m`, each a vector rounded to `F` (how the emitted module stores a QP gain).
fn columns<F: Real>(m: &DMatrix<f64>) -> Vec<Vec<F>> {
    m.column_iter().map(|c| rounded(c.iter())).collect()
}

/// `values` rounded to `F`.
fn rounded<'a, F: Real>(values: impl IntoIterator<Item = &'a f64>) -> Vec<F> {
    values.into_iter().map(|&v| F::from_f64(v)).collect()
}

/// The entries of `m` row by row.
fn row_major(m: &DMatrix<f64>) -> Vec<f64> {
    m.row_iter()
        .flat_map(|r| r.iter().copied().collect::<Vec<_>>())
        .collect()
}

/// A QP preview gain as the emitted module stores it: one sequence when its diagonals are
/// constant ([`QpGains::preview_toeplitz`]), its columns otherwise.
#[derive(Debug, Clone, PartialEq)]
enum PreviewTable<F> {
    /// Every column.
    Dense(Vec<Vec<F>>),
    /// The [`quadctl_runtime::law::Toeplitz`] sequence and the number of columns.
    Toeplitz(Vec<F>, usize),
}

impl<F: Real> PreviewTable<F> {
    /// The table of `qp`'s preview gain.
    fn of(qp: &QpGains) -> Self {
        let g = &qp.linear.preview;
        match &qp.preview_toeplitz {
            Some(seq) => PreviewTable::Toeplitz(rounded(seq), g.ncols()),
            None => PreviewTable::Dense(columns(g)),
        }
    }
}

/// One kernel's QP linear-term tables, as the emitted module's `LIN_*` constants.
#[derive(Debug, Clone, PartialEq)]
struct LinearTables<F> {
    /// G per sample s_p(k+i), i = H_w ..= H_p, as the emitted module stores it.
    preview: PreviewTable<F>,
    /// Σ_i of the G columns.
    preview_sum: Vec<F>,
    /// Columns of the gain on s_p(k).
    shaping: Vec<Vec<F>>,
    /// Columns of the gain on (z, ż).
    state: Vec<Vec<F>>,
    /// Columns of the gain on u(k−1).
    input: Vec<Vec<F>>,
}

/// The bounded law of one subsystem, from its design: one QP per axis, each with its
/// kernel's factor and the shared rows on the heap, solved by the runtime's bounded step, in
/// `F` (f64 unless asked).
#[derive(Debug, Clone)]
pub struct DesignQpLaw<F: Real = f64> {
    hp: usize,
    hw: usize,
    /// The kernel each axis uses.
    axis_kernel: [usize; 3],
    kernels: Vec<LinearTables<F>>,
    /// Per axis: (Δu_min, Δu_max, u_min, u_max).
    bounds: [[F; 4]; 3],
    max_iterations: usize,
    /// The QP of each axis (data, workspace and warm start).
    qps: [HeapQp<F>; 3],
    /// Per axis: the last solve ran the solver.
    qp_ran: [bool; 3],
    /// Scratch: the per-kernel preview terms and the per-axis linear terms.
    linear: Vec<[Vec<F>; 3]>,
    g: [Vec<F>; 3],
}

impl<F: Real> DesignQpLaw<F> {
    /// The bounded law of `design`; `None` when it has no bounds (its law is a [`DesignLaw`]).
    pub fn new(design: &SubsystemDesign) -> Option<Self> {
        if design.shape() != LawShape::Constrained {
            return None;
        }
        let bounds = design.bounds.as_ref()?;
        let first = design.kernels.first()?.qp.as_ref()?;
        let axis_kernel = <[usize; 3]>::try_from(design.structure.axis_kernel.as_slice()).ok()?;
        let n = first.j.nrows();
        let qp_of = |a: usize| {
            let qp = design.kernels.get(axis_kernel[a])?.qp.as_ref()?;
            let (h, inverse) = (row_major(&qp.h), row_major(&qp.inverse));
            HeapQp::new(h, &inverse, qp.inputs, qp.kinds.du, qp.kinds.u)
        };
        let qps = [qp_of(0)?, qp_of(1)?, qp_of(2)?];
        let kernels = design
            .kernels
            .iter()
            .map(|k| {
                let qp = k.qp.as_ref()?;
                let l = &qp.linear;
                Some(LinearTables {
                    preview: PreviewTable::of(qp),
                    preview_sum: rounded(l.preview_sum.column(0).iter()),
                    shaping: columns(&l.shaping),
                    state: columns(&l.state),
                    input: columns(&l.input),
                })
            })
            .collect::<Option<Vec<_>>>()?;
        let per_axis = |a: usize| {
            [
                bounds.du_min[a],
                bounds.du_max[a],
                bounds.u_min[a],
                bounds.u_max[a],
            ]
            .map(F::from_f64)
        };
        Some(DesignQpLaw {
            hp: design.problem.mpc.hp,
            hw: design.problem.mpc.hw,
            axis_kernel,
            linear: vec![[vec![F::ZERO; n], vec![F::ZERO; n], vec![F::ZERO; n]]; kernels.len()],
            kernels,
            bounds: [per_axis(0), per_axis(1), per_axis(2)],
            max_iterations: bounds.max_iterations,
            qps,
            qp_ran: [false; 3],
            g: [vec![F::ZERO; n], vec![F::ZERO; n], vec![F::ZERO; n]],
        })
    }

    /// The constraints the last `solve` held with equality, as `(axis, row, side)`, as the
    /// emitted module's `active_set`.
    pub fn active_set(&self) -> impl Iterator<Item = (usize, usize, Side)> + '_ {
        self.qps
            .iter()
            .zip(self.qp_ran)
            .enumerate()
            .filter(|(_, (_, ran))| *ran)
            .flat_map(|(axis, (qp, _))| {
                qp.workspace()
                    .active()
                    .map(move |(row, side)| (axis, row, side))
            })
    }
}

impl<F: Real> MpcLaw<F> for DesignQpLaw<F> {
    fn horizon(&self) -> usize {
        self.hp
    }

    fn solve(
        &mut self,
        x: &[F; 6],
        u_prev: &[F; 3],
        preview: Preview<'_, F>,
    ) -> ([F; 3], SolveStatus) {
        let z = [x[0], x[1], x[2]];
        let s0 = preview.at(0, z);
        for (t, l) in self.kernels.iter().zip(self.linear.iter_mut()) {
            match &t.preview {
                PreviewTable::Dense(g) => {
                    law::axis_linear(g.as_slice(), &t.preview_sum, self.hw, preview, z, l)
                }
                PreviewTable::Toeplitz(seq, n) => {
                    let g = law::Toeplitz::new(seq, *n);
                    law::axis_linear(&g, &t.preview_sum, self.hw, preview, z, l)
                }
            }
        }
        for (a, g) in self.g.iter_mut().enumerate() {
            let k = self.axis_kernel[a];
            let (Some(t), Some(l)) = (self.kernels.get(k), self.linear.get(k)) else {
                return ([F::ZERO; 3], SolveStatus::InvalidInput);
            };
            law::gradient(
                &l[a],
                &t.shaping,
                &t.state,
                &t.input,
                &[s0[a]],
                &[x[a], x[a + 3]],
                &[u_prev[a]],
                g,
            );
        }
        // Nothing is solved (and no warm start is touched) unless every input was finite.
        if !self.g.iter().all(|g| law::all_finite(g)) {
            self.qp_ran = [false; 3];
            return ([F::ZERO; 3], SolveStatus::InvalidInput);
        }
        let mut du = [F::ZERO; 3];
        let mut status = [SolveStatus::Unconstrained; 3];
        for a in 0..3 {
            let (d, st) = law::qp_step_heap(
                &mut self.qps[a],
                &self.g[a],
                u_prev[a],
                &self.bounds[a],
                self.max_iterations,
            );
            self.qp_ran[a] = !matches!(st, SolveStatus::Unconstrained);
            du[a] = d;
            status[a] = st;
        }
        (du, law::merge(law::merge(status[0], status[1]), status[2]))
    }

    fn reset(&mut self) {
        self.qps.iter_mut().for_each(HeapQp::reset);
        self.qp_ran = [false; 3];
    }
}

/// A subsystem's law from memory in the shape its design has: what the emitted module of the
/// same spec computes, for either shape.
#[derive(Debug, Clone)]
pub enum SubsystemLaw<F: Real = f64> {
    /// No bounds: the closed-form first move.
    Unconstrained(DesignLaw<F>),
    /// Bounds: the per-axis QPs.
    Constrained(Box<DesignQpLaw<F>>),
}

impl<F: Real> SubsystemLaw<F> {
    /// The law of `design`, in `F`.
    pub fn new(design: &SubsystemDesign) -> Self {
        match DesignQpLaw::new(design) {
            Some(qp) => SubsystemLaw::Constrained(Box::new(qp)),
            None => SubsystemLaw::Unconstrained(DesignLaw::new(design)),
        }
    }

    /// Its shape.
    pub fn shape(&self) -> LawShape {
        match self {
            SubsystemLaw::Unconstrained(_) => LawShape::Unconstrained,
            SubsystemLaw::Constrained(_) => LawShape::Constrained,
        }
    }
}

impl<F: Real> MpcLaw<F> for SubsystemLaw<F> {
    fn horizon(&self) -> usize {
        match self {
            SubsystemLaw::Unconstrained(l) => l.horizon(),
            SubsystemLaw::Constrained(l) => l.horizon(),
        }
    }

    fn solve(
        &mut self,
        x: &[F; 6],
        u_prev: &[F; 3],
        preview: Preview<'_, F>,
    ) -> ([F; 3], SolveStatus) {
        match self {
            SubsystemLaw::Unconstrained(l) => l.solve(x, u_prev, preview),
            SubsystemLaw::Constrained(l) => l.solve(x, u_prev, preview),
        }
    }

    fn reset(&mut self) {
        match self {
            SubsystemLaw::Unconstrained(l) => l.reset(),
            SubsystemLaw::Constrained(l) => l.reset(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The law from memory gives the design's first move (the definition the generated law is
    /// tested against) on random states, inputs and previews.
    #[test]
    fn matches_the_designs_first_move() {
        for spec in [quadctl_spec::Spec::paper()] {
            let d = crate::design(&spec).unwrap();
            for sub in [&d.translation, &d.rotation] {
                let mut law = DesignLaw::<f64>::new(sub);
                let mut seed = 0x1234_5678_u64;
                let mut rnd = || {
                    seed ^= seed << 13;
                    seed ^= seed >> 7;
                    seed ^= seed << 17;
                    (seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
                };
                for _ in 0..20 {
                    let x = [rnd(), rnd(), rnd(), rnd(), rnd(), rnd()];
                    let u = [rnd(), rnd(), rnd()];
                    let pv: Vec<[f64; 3]> = (0..=sub.problem.mpc.hp)
                        .map(|_| [rnd(), rnd(), rnd()])
                        .collect();
                    let want = sub.first_move(&x, &u, &pv);
                    let (got, status) = law.solve(&x, &u, Preview::Samples(&pv));
                    assert_eq!(status, SolveStatus::Unconstrained);
                    for i in 0..3 {
                        assert!(
                            (got[i] - want[i]).abs() <= 1e-9 * want[i].abs().max(1.0),
                            "{} axis {i}: {} vs {}",
                            sub.problem.name,
                            got[i],
                            want[i]
                        );
                    }
                }
            }
        }
    }

    /// Away from its bounds the bounded law from memory is the unconstrained one (to
    /// rounding: the QP's unconstrained optimum is J·Jᵀ·f, the folded first move K·…), and
    /// the shape follows the spec's bounds.
    #[test]
    fn the_bounded_law_is_the_unconstrained_one_inside_its_bounds() {
        let d = crate::design(&quadctl_spec::Spec::paper_constrained()).unwrap();
        for sub in [&d.translation, &d.rotation] {
            let mut free = DesignLaw::<f64>::new(sub);
            let mut bounded = SubsystemLaw::new(sub);
            assert_eq!(bounded.shape(), LawShape::Constrained);
            let x = [0.01, -0.02, 0.005, 0.0, 0.001, 0.0];
            let u = [0.0; 3];
            let pv = Preview::Constant([0.0, 0.0, 0.0]);
            let (want, _) = free.solve(&x, &u, pv);
            let (got, status) = bounded.solve(&x, &u, pv);
            assert_eq!(status, SolveStatus::Unconstrained, "{}", sub.name());
            for i in 0..3 {
                assert!(
                    (got[i] - want[i]).abs() <= 1e-9,
                    "{} axis {i}: {got:?} vs {want:?}",
                    sub.name()
                );
            }
        }
        let free = crate::design(&quadctl_spec::Spec::paper()).unwrap();
        assert_eq!(
            SubsystemLaw::<f64>::new(&free.translation).shape(),
            LawShape::Unconstrained
        );
    }
}
