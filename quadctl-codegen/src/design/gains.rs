//! The constants a kernel's run-time step needs: everything that does not depend on the
//! measurement or the preview, folded ahead of time.
//!
//! Unconstrained (first block row K1 of K = H⁻¹Θ_zᵀQ, λ_i = exp(−i·Ts/T_ref)):
//! Δu = Σ_i P_i·s_p(k+i) − S·s_p(k) − X·x − U·u(k−1), with P = K1, S = Σ_i K1_i·λ_i,
//! X = K1·Ψ_z − S·C (the shaping term's z(k) folded into the state gain), U = K1·Υ_z.
//!
//! Constrained: the same fold of G = Θ_zᵀQ gives the QP's linear term
//! f = Σ_i G_i·s_p(k+i) − S_G·s_p(k) − X_G·x − U_G·u(k−1) (minimise ½ΔUᵀHΔU − fᵀΔU),
//! plus H, the solver's start factor and the constraint rows (J = L⁻ᵀ is kept for the
//! design's own checks, not emitted).

use nalgebra::{DMatrix, DVector};

use super::condensed::Condensed;

/// Gains that map (preview, x, u(k−1)) to a vector: either the first move or the QP's f.
#[derive(Debug, Clone, PartialEq)]
pub struct Fold {
    /// Gain on s_p(k+i), i = H_w … H_p (rows × (H_p−H_w+1)·p, one p-block per sample).
    pub preview: DMatrix<f64>,
    /// Σ_i of the preview blocks: the gain on a preview held constant (rows × p).
    pub preview_sum: DMatrix<f64>,
    /// Gain on s_p(k) from the reference shaping (rows × p), entering with a minus sign.
    pub shaping: DMatrix<f64>,
    /// Gain on x(k), entering with a minus sign (rows × n).
    pub state: DMatrix<f64>,
    /// Gain on u(k−1), entering with a minus sign (rows × m).
    pub input: DMatrix<f64>,
}

impl Fold {
    /// Fold any gain `gain` acting on the stacked error T − Ψ_z·x − Υ_z·u(k−1).
    pub fn new(cd: &Condensed, gain: &DMatrix<f64>) -> Fold {
        let shaping = cd.fold_lambda(gain);
        Fold {
            preview: gain.clone(),
            preview_sum: cd.fold_sum(gain),
            state: gain * &cd.psi_z - &shaping * &cd.problem.c,
            input: gain * &cd.upsilon_z,
            shaping,
        }
    }

    /// Evaluate the fold: `preview[i]` = s_p(k+i) (held at its last point; empty = z(k)).
    pub fn apply(
        &self,
        cd: &Condensed,
        x: &DVector<f64>,
        u_prev: &DVector<f64>,
        preview: &[DVector<f64>],
    ) -> DVector<f64> {
        let p = cd.outputs();
        let z = &cd.problem.c * x;
        let at = |i: usize| -> DVector<f64> {
            match preview.get(i).or(preview.last()) {
                Some(v) => v.clone(),
                None => z.clone(),
            }
        };
        let mut out = -(&self.shaping * at(0)) - &self.state * x - &self.input * u_prev;
        for (r, i) in (cd.problem.hw..=cd.problem.hp).enumerate() {
            out += self.preview.columns(r * p, p) * at(i);
        }
        out
    }

    /// Number of f64 constants the fold emits.
    pub fn len(&self) -> usize {
        self.preview.len()
            + self.preview_sum.len()
            + self.shaping.len()
            + self.state.len()
            + self.input.len()
    }

    /// Whether the fold is empty (never, for a designed kernel).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// Which bounds the constrained QP carries (the same kinds on every axis).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct BoundKinds {
    /// Rows Δu_j for every move.
    pub du: bool,
    /// Rows u_j = u(k−1) + Σ_{c≤j} Δu_c for every move.
    pub u: bool,
}

/// The constrained kernel's data for the runtime's dual active-set solver.
#[derive(Debug, Clone, PartialEq)]
pub struct QpGains {
    /// The linear term f of the QP (all H_u·m rows).
    pub linear: Fold,
    /// J = L⁻ᵀ, H = L·Lᵀ.
    pub j: DMatrix<f64>,
    /// H, symmetric (emitted).
    pub h: DMatrix<f64>,
    /// H⁻¹ = J·Jᵀ, symmetric (emitted: the unconstrained minimum is −H⁻¹f).
    pub inverse: DMatrix<f64>,
    /// The runtime's start factor (the reduced Hessian with every move free, packed; emitted).
    pub start: Vec<f64>,
    /// The preview gain `linear.preview` as the [`quadctl_runtime::law::Toeplitz`] sequence
    /// when its diagonals are constant ([`super::toeplitz::toeplitz_sequence`]): the form the
    /// emitted module and the in-memory law store; `None`: its dense columns.
    pub preview_toeplitz: Option<Vec<f64>>,
    /// Inputs per move (the stride of the running sums).
    pub inputs: usize,
    /// Constraint rows: first the Δu rows (if any), then the u rows (if any), each H_u·m. The
    /// runtime reads them off `kinds` (they are not emitted); the checks use them.
    pub rows: DMatrix<f64>,
    /// Which bound kinds the rows hold.
    pub kinds: BoundKinds,
}

impl QpGains {
    /// Build the QP data of a kernel; `None` when the runtime's structure of `J` fails (a
    /// reduced Hessian not numerically positive definite).
    pub fn new(cd: &Condensed, kinds: BoundKinds) -> Option<QpGains> {
        let m = cd.inputs();
        let vars = cd.problem.hu * m;
        let blocks = usize::from(kinds.du) + usize::from(kinds.u);
        let mut rows = DMatrix::<f64>::zeros(blocks * vars, vars);
        let mut at = 0;
        if kinds.du {
            rows.view_mut((0, 0), (vars, vars)).fill_with_identity();
            at = vars;
        }
        if kinds.u {
            // u_{j,a} sums the moves of axis a up to move j (variables are ordered by move).
            for row in 0..vars {
                let (j, a) = (row / m, row % m);
                for c in 0..=j {
                    rows[(at + row, c * m + a)] = 1.0;
                }
            }
        }
        let h_rows: Vec<f64> = (0..vars)
            .flat_map(|r| (0..vars).map(move |c| (r, c)))
            .map(|(r, c)| cd.h[(r, c)])
            .collect();
        let start = quadctl_runtime::qp::structure(&h_rows, vars, m, kinds.du, kinds.u)?;
        let jj = &cd.j * cd.j.transpose();
        let inverse = DMatrix::from_fn(vars, vars, |r, c| 0.5 * (jj[(r, c)] + jj[(c, r)]));
        let linear = Fold::new(cd, &cd.g);
        let preview_toeplitz = super::toeplitz::toeplitz_sequence(&linear.preview);
        Some(QpGains {
            linear,
            j: cd.j.clone(),
            h: DMatrix::from_row_slice(vars, vars, &h_rows),
            inverse,
            start,
            preview_toeplitz,
            inputs: m,
            rows,
            kinds,
        })
    }

    /// Number of f64 constants emitted (H, H⁻¹, the start factor and the linear fold, its
    /// preview gain as one sequence when that is Toeplitz; `J` is not emitted).
    pub fn len(&self) -> usize {
        let preview = self.linear.preview.len();
        let stored = self.preview_toeplitz.as_ref().map_or(preview, Vec::len);
        let matrices = self.h.len() + self.inverse.len();
        self.linear.len() - preview + stored + matrices + self.start.len()
    }

    /// Whether there is no data (never, for a designed kernel).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The unconstrained optimum ΔU* = J·Jᵀ·f from the folded linear term.
    pub fn unconstrained(&self, f: &DVector<f64>) -> DVector<f64> {
        &self.j * (self.j.transpose() * f)
    }
}
