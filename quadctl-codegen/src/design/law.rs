//! The unconstrained MPC law of a design, run from memory: the folded first-move gains of
//! every kernel, held in the law's float type, evaluated by the very runtime kernels
//! ([`quadctl_runtime::first_move`]) the generated module calls with its constants. Its moves
//! are the emitted module's, bit for bit, at either precision. It is what `quadctl fly`
//! flies for a spec not compiled into it, and what `quadctl tune` flies its candidates with.
//!
//! Δu = Σ_i P_i·s_p(k+i) − S·s_p(k) − X·x − U·u(k−1) per kernel (see `gains`); the preview
//! is held at its last point, and an empty one holds z(k).

use nalgebra::DMatrix;
use quadctl_runtime::first_move::{self, AxisGains, CoupledGains};
use quadctl_runtime::{MpcLaw, Preview, Real, SolveStatus};

use super::structure::Structure;
use super::SubsystemDesign;

/// One kernel's gains, rounded to `F` as the emitted constants are.
#[derive(Debug, Clone, PartialEq)]
enum KernelGains<F> {
    /// A per-axis kernel serving `axes`.
    Axis {
        axes: Vec<usize>,
        /// [g_i; 3] per sample.
        preview: Vec<[F; 3]>,
        preview_sum: F,
        shaping: F,
        state: [F; 2],
        input: F,
    },
    /// A kernel over the three axes at once.
    Coupled {
        /// 3 × 3 block per sample, row-major.
        preview: Vec<[[F; 3]; 3]>,
        preview_sum: [[F; 3]; 3],
        shaping: [[F; 3]; 3],
        state: [[F; 6]; 3],
        input: [[F; 3]; 3],
    },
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

/// Rows 0..R, columns `offset..offset + C` of `m`, rounded to `F`.
fn block<F: Real, const R: usize, const C: usize>(m: &DMatrix<f64>, offset: usize) -> [[F; C]; R] {
    core::array::from_fn(|i| core::array::from_fn(|j| at(m, i, offset + j)))
}

impl<F: Real> DesignLaw<F> {
    /// The unconstrained law of `design` (a bounded design's law away from its bounds).
    pub fn new(design: &SubsystemDesign) -> Self {
        let coupled = matches!(design.structure, Structure::Coupled);
        let kernels = design
            .kernels
            .iter()
            .map(|k| {
                let f = &k.first_move;
                if coupled {
                    let p = k.condensed.outputs().max(1);
                    KernelGains::Coupled {
                        preview: (0..f.preview.ncols() / p)
                            .map(|r| block::<F, 3, 3>(&f.preview, r * p))
                            .collect(),
                        preview_sum: block(&f.preview_sum, 0),
                        shaping: block(&f.shaping, 0),
                        state: block(&f.state, 0),
                        input: block(&f.input, 0),
                    }
                } else {
                    KernelGains::Axis {
                        axes: k.axes.clone(),
                        preview: (0..f.preview.ncols())
                            .map(|i| [at(&f.preview, 0, i); 3])
                            .collect(),
                        preview_sum: at(&f.preview_sum, 0, 0),
                        shaping: at(&f.shaping, 0, 0),
                        state: [at(&f.state, 0, 0), at(&f.state, 0, 1)],
                        input: at(&f.input, 0, 0),
                    }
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
            match k {
                KernelGains::Axis {
                    axes,
                    preview: table,
                    preview_sum,
                    shaping,
                    state,
                    input,
                } => {
                    let gains = AxisGains {
                        preview: table,
                        preview_sum: *preview_sum,
                        shaping: *shaping,
                        state: *state,
                        input: *input,
                    };
                    first_move::axis_moves(&gains, axes, self.hw, x, u_prev, preview, &mut du);
                }
                KernelGains::Coupled {
                    preview: table,
                    preview_sum,
                    shaping,
                    state,
                    input,
                } => {
                    let gains = CoupledGains {
                        preview: table,
                        preview_sum: *preview_sum,
                        shaping: *shaping,
                        state: *state,
                        input: *input,
                    };
                    du = first_move::coupled_moves(&gains, self.hw, x, u_prev, preview);
                }
            }
        }
        first_move::finished(du)
    }

    fn reset(&mut self) {}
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
}
