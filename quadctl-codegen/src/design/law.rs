//! The unconstrained MPC law of a design, run from memory: the folded first-move gains of
//! every kernel, evaluated as the generated unconstrained law evaluates them, with no code
//! generation. It is what `quadctl tune` flies its candidates with.
//!
//! Δu = Σ_i P_i·s_p(k+i) − S·s_p(k) − X·x − U·u(k−1) per kernel (see `gains`); the preview
//! is held at its last point, and an empty one holds z(k).

use quadctl_runtime::{MpcLaw, Preview, SolveStatus};

use super::structure::{axis_states, Structure};
use super::SubsystemDesign;

/// One kernel's gains, row-major.
#[derive(Debug, Clone, PartialEq)]
struct KernelGains {
    /// The axes this kernel computes (all three when coupled).
    axes: Vec<usize>,
    /// Whether the kernel spans all axes at once.
    coupled: bool,
    /// g × (rows·p): gain on s_p(k+i), i = H_w..=H_p, one p-block per sample.
    preview: Vec<f64>,
    /// g × p: gain on s_p(k).
    shaping: Vec<f64>,
    /// g × n: gain on the kernel's states.
    state: Vec<f64>,
    /// g × g: gain on u(k−1) of the kernel's inputs.
    input: Vec<f64>,
}

/// The unconstrained law of one subsystem, from its design.
#[derive(Debug, Clone, PartialEq)]
pub struct DesignLaw {
    hp: usize,
    hw: usize,
    kernels: Vec<KernelGains>,
}

fn row_major(m: &nalgebra::DMatrix<f64>) -> Vec<f64> {
    let mut v = Vec::with_capacity(m.len());
    for i in 0..m.nrows() {
        v.extend(m.row(i).iter());
    }
    v
}

impl DesignLaw {
    /// The unconstrained law of `design` (a bounded design's law away from its bounds).
    pub fn new(design: &SubsystemDesign) -> Self {
        let coupled = matches!(design.structure, Structure::Coupled);
        let kernels = design
            .kernels
            .iter()
            .map(|k| {
                let f = &k.first_move;
                KernelGains {
                    axes: k.axes.clone(),
                    coupled,
                    preview: row_major(&f.preview),
                    shaping: row_major(&f.shaping),
                    state: row_major(&f.state),
                    input: row_major(&f.input),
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

impl MpcLaw for DesignLaw {
    fn horizon(&self) -> usize {
        self.hp
    }

    fn solve(
        &mut self,
        x: &[f64; 6],
        u_prev: &[f64; 3],
        preview: Preview<'_>,
    ) -> ([f64; 3], SolveStatus) {
        let z = [x[0], x[1], x[2]];
        let mut du = [0.0; 3];
        let rows = self.hp + 1 - self.hw.min(self.hp + 1);
        let s0 = preview.at(0, z);
        for k in &self.kernels {
            // One pass over the preview per kernel; each output sums in sample order.
            let mut acc = [0.0; 3];
            for r in 0..rows {
                let s = preview.at(self.hw + r, z);
                if k.coupled {
                    // g = p = 3, n = 6.
                    for (i, a) in acc.iter_mut().enumerate() {
                        for (j, sj) in s.iter().enumerate() {
                            *a += k.preview[i * rows * 3 + r * 3 + j] * sj;
                        }
                    }
                } else {
                    for &a in &k.axes {
                        acc[a] += k.preview[r] * s[a];
                    }
                }
            }
            if k.coupled {
                for (i, (d, a)) in du.iter_mut().zip(acc).enumerate() {
                    let mut a = a;
                    for j in 0..3 {
                        a -= k.shaping[i * 3 + j] * s0[j];
                        a -= k.input[i * 3 + j] * u_prev[j];
                    }
                    for (j, xj) in x.iter().enumerate() {
                        a -= k.state[i * 6 + j] * xj;
                    }
                    *d = a;
                }
            } else {
                for &a in &k.axes {
                    let mut v = acc[a] - k.shaping[0] * s0[a];
                    for (j, &st) in axis_states(6, 3, a).iter().enumerate() {
                        v -= k.state[j] * x[st];
                    }
                    du[a] = v - k.input[0] * u_prev[a];
                }
            }
        }
        if du.iter().all(|v| v.is_finite()) {
            (du, SolveStatus::Unconstrained)
        } else {
            ([0.0; 3], SolveStatus::InvalidInput)
        }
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
                let mut law = DesignLaw::new(sub);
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
