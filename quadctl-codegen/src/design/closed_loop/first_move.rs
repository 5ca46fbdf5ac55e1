//! The unconstrained first-move gains of one MPC law: a bounded MPC is this linear law away
//! from its bounds.

use nalgebra::DMatrix;

use crate::design::SubsystemDesign;

/// The first-move gains of one law: Δu = −X·x − U·u(k−1) + G·s for a held set-point s.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct LawGains {
    /// X, 3 × 6: on the state (p, v) or (η, ω).
    pub(crate) x: DMatrix<f64>,
    /// U, 3 × 3: on the previous input.
    pub(crate) u: DMatrix<f64>,
    /// G, 3 × 3: on the held set-point.
    pub(crate) g: DMatrix<f64>,
}

impl LawGains {
    /// The gains of `sub`, read off its first move one unit vector at a time.
    pub(crate) fn of(sub: &SubsystemDesign) -> Self {
        let zero = [[0.0; 3]];
        let mut x = DMatrix::zeros(3, 6);
        let mut u = DMatrix::zeros(3, 3);
        let mut g = DMatrix::zeros(3, 3);
        for j in 0..6 {
            let mut e = [0.0; 6];
            e[j] = 1.0;
            let d = sub.first_move(&e, &[0.0; 3], &zero);
            for i in 0..3 {
                x[(i, j)] = -d[i];
            }
        }
        for j in 0..3 {
            let mut e = [0.0; 3];
            e[j] = 1.0;
            let d = sub.first_move(&[0.0; 6], &e, &zero);
            let s = sub.first_move(&[0.0; 6], &[0.0; 3], &[e]);
            for i in 0..3 {
                u[(i, j)] = -d[i];
                g[(i, j)] = s[i];
            }
        }
        LawGains { x, u, g }
    }

    /// Δu for state `x`, previous input `u_prev` and set-point `s`.
    pub(super) fn apply(&self, x: &[f64], u_prev: &[f64], s: &[f64; 3]) -> [f64; 3] {
        let mut du = [0.0; 3];
        for (i, d) in du.iter_mut().enumerate() {
            let mut acc = 0.0;
            for (j, xj) in x.iter().enumerate() {
                acc -= self.x[(i, j)] * xj;
            }
            for (j, uj) in u_prev.iter().enumerate() {
                acc -= self.u[(i, j)] * uj;
            }
            for (j, sj) in s.iter().enumerate() {
                acc += self.g[(i, j)] * sj;
            }
            *d = acc;
        }
        du
    }
}
