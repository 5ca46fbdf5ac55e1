//! Maciejowski's condensed prediction form for one kernel (one axis, or all three coupled).
//!
//! X̂ = Ψ·x(k) + Υ·u(k−1) + Θ·ΔU over the rows i = H_w … H_p, the Hessian
//! H = Θ_zᵀQΘ_z + R, its Cholesky factor, the gain K = H⁻¹Θ_zᵀQ and the folded products the
//! run-time step needs (docs/model.md, "Condensed form", eq. 34).

use nalgebra::{DMatrix, DVector};

/// The largest accepted condition number of H: past it the factor loses more than 12 of the
/// 16 significant digits of f64, and the generated moves could no longer match an exact solver.
pub const MAX_CONDITION: f64 = 1e12;

/// The data of one kernel's MPC problem, already discrete.
#[derive(Debug, Clone, PartialEq)]
pub struct KernelProblem {
    /// Discrete A (n × n).
    pub a: DMatrix<f64>,
    /// Discrete B (n × m).
    pub b: DMatrix<f64>,
    /// Output matrix C (p × n).
    pub c: DMatrix<f64>,
    /// Output weight on every penalised sample (p × p).
    pub q: DMatrix<f64>,
    /// Move weight on every move (m × m).
    pub r: DMatrix<f64>,
    /// Prediction horizon H_p.
    pub hp: usize,
    /// Control horizon H_u.
    pub hu: usize,
    /// Window start H_w.
    pub hw: usize,
    /// Sample time Ts, s.
    pub ts: f64,
    /// Reference time constant T_ref, s.
    pub tref: f64,
}

/// Why a kernel could not be designed.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum KernelError {
    /// The sizes do not fit together (a bug of the caller, or a degenerate horizon).
    Shape(String),
    /// H is not positive definite or too badly conditioned; the condition number.
    Hessian(f64),
}

/// The condensed design of one kernel.
#[derive(Debug, Clone)]
pub struct Condensed {
    /// The problem it was built from.
    pub problem: KernelProblem,
    /// Ψ_z = blockdiag(C)·Ψ ((H_p−H_w+1)·p × n).
    pub psi_z: DMatrix<f64>,
    /// Υ_z ((H_p−H_w+1)·p × m).
    pub upsilon_z: DMatrix<f64>,
    /// Θ_z ((H_p−H_w+1)·p × H_u·m).
    pub theta_z: DMatrix<f64>,
    /// Q̄ = blockdiag(Q) over the penalised samples.
    pub q_bar: DMatrix<f64>,
    /// R̄ = blockdiag(R) over the moves.
    pub r_bar: DMatrix<f64>,
    /// H = Θ_zᵀQ̄Θ_z + R̄ (H_u·m square).
    pub h: DMatrix<f64>,
    /// Lower Cholesky factor L, H = L·Lᵀ.
    pub l: DMatrix<f64>,
    /// J = L⁻ᵀ (upper triangular), so H⁻¹ = J·Jᵀ.
    pub j: DMatrix<f64>,
    /// cond₂(H) = λ_max / λ_min.
    pub cond: f64,
    /// G = Θ_zᵀQ̄, the linear term's gain (H_u·m × (H_p−H_w+1)·p).
    pub g: DMatrix<f64>,
    /// K = H⁻¹G.
    pub k: DMatrix<f64>,
    /// λ_i = exp(−i·Ts/T_ref) for i = H_w … H_p.
    pub lambda: Vec<f64>,
}

impl Condensed {
    /// Build the condensed form and factor H.
    pub(crate) fn new(problem: KernelProblem) -> Result<Self, KernelError> {
        let n = problem.a.nrows();
        let m = problem.b.ncols();
        let p = problem.c.nrows();
        let KernelProblem { hp, hu, hw, .. } = problem;
        let shapes_ok = problem.a.ncols() == n
            && problem.b.nrows() == n
            && problem.c.ncols() == n
            && problem.q.shape() == (p, p)
            && problem.r.shape() == (m, m);
        if !shapes_ok {
            return Err(KernelError::Shape("matrix dimensions do not agree".into()));
        }
        if hu == 0 || hw > hp || hu > hp {
            return Err(KernelError::Shape(format!(
                "need 1 <= hu <= hp and hw <= hp (hp = {hp}, hu = {hu}, hw = {hw})"
            )));
        }
        let rows = hp - hw + 1;

        // A^j and S_j = Σ_{l<j} A^l·B for j = 0 … H_p.
        let mut powers = Vec::with_capacity(hp + 1);
        let mut sums = Vec::with_capacity(hp + 1);
        powers.push(DMatrix::<f64>::identity(n, n));
        sums.push(DMatrix::<f64>::zeros(n, m));
        for j in 1..=hp {
            let next_sum = &sums[j - 1] + &powers[j - 1] * &problem.b;
            let next_power = &problem.a * &powers[j - 1];
            sums.push(next_sum);
            powers.push(next_power);
        }

        let c = &problem.c;
        let mut psi_z = DMatrix::<f64>::zeros(rows * p, n);
        let mut upsilon_z = DMatrix::<f64>::zeros(rows * p, m);
        let mut theta_z = DMatrix::<f64>::zeros(rows * p, hu * m);
        for (r, i) in (hw..=hp).enumerate() {
            psi_z
                .view_mut((r * p, 0), (p, n))
                .copy_from(&(c * &powers[i]));
            upsilon_z
                .view_mut((r * p, 0), (p, m))
                .copy_from(&(c * &sums[i]));
            for col in 0..hu.min(i) {
                theta_z
                    .view_mut((r * p, col * m), (p, m))
                    .copy_from(&(c * &sums[i - col]));
            }
        }

        let mut q_bar = DMatrix::<f64>::zeros(rows * p, rows * p);
        for r in 0..rows {
            q_bar.view_mut((r * p, r * p), (p, p)).copy_from(&problem.q);
        }
        let mut r_bar = DMatrix::<f64>::zeros(hu * m, hu * m);
        for r in 0..hu {
            r_bar.view_mut((r * m, r * m), (m, m)).copy_from(&problem.r);
        }

        let g = theta_z.transpose() * &q_bar;
        let h_raw = &g * &theta_z + &r_bar;
        // Symmetrise: the product is symmetric in exact arithmetic only.
        let h = (&h_raw + h_raw.transpose()) * 0.5;
        if h.iter().any(|v| !v.is_finite()) {
            return Err(KernelError::Hessian(f64::NAN));
        }
        let cond = condition_number(&h);
        let chol = match h.clone().cholesky() {
            Some(ch) if cond.is_finite() && cond <= MAX_CONDITION => ch,
            _ => return Err(KernelError::Hessian(cond)),
        };
        let l = chol.l();
        let size = hu * m;
        let l_inv = l
            .solve_lower_triangular(&DMatrix::<f64>::identity(size, size))
            .ok_or(KernelError::Hessian(cond))?;
        let j = l_inv.transpose();
        let k = chol.solve(&g);
        let lambda = (hw..=hp)
            .map(|i| (-(i as f64) * problem.ts / problem.tref).exp())
            .collect();
        Ok(Condensed {
            problem,
            psi_z,
            upsilon_z,
            theta_z,
            q_bar,
            r_bar,
            h,
            l,
            j,
            cond,
            g,
            k,
            lambda,
        })
    }

    /// Number of inputs m of the kernel.
    pub fn inputs(&self) -> usize {
        self.problem.b.ncols()
    }
    /// Number of outputs p of the kernel.
    pub fn outputs(&self) -> usize {
        self.problem.c.nrows()
    }
    /// Number of states n of the kernel.
    pub fn states(&self) -> usize {
        self.problem.a.nrows()
    }
    /// Number of penalised samples H_p − H_w + 1.
    pub fn rows(&self) -> usize {
        self.problem.hp - self.problem.hw + 1
    }

    /// Σ_i M_i·λ_i over the column blocks of `m` (one block of p columns per penalised sample):
    /// the shaping fold of any gain acting on the reference.
    pub fn fold_lambda(&self, m: &DMatrix<f64>) -> DMatrix<f64> {
        let p = self.outputs();
        let mut acc = DMatrix::<f64>::zeros(m.nrows(), p);
        for (r, lam) in self.lambda.iter().enumerate() {
            acc += m.view((0, r * p), (m.nrows(), p)) * *lam;
        }
        acc
    }

    /// Σ_i M_i over the column blocks of `m`: the gain on a preview held constant.
    pub fn fold_sum(&self, m: &DMatrix<f64>) -> DMatrix<f64> {
        let p = self.outputs();
        let mut acc = DMatrix::<f64>::zeros(m.nrows(), p);
        for r in 0..self.rows() {
            acc += m.view((0, r * p), (m.nrows(), p));
        }
        acc
    }

    /// The stacked reference T (rows i = H_w … H_p) for a preview `s[i]` = s_p(k+i)
    /// (held at its last point; empty = z(k)) and the state x.
    pub fn reference(&self, x: &DVector<f64>, preview: &[DVector<f64>]) -> DVector<f64> {
        let p = self.outputs();
        let z = &self.problem.c * x;
        let at = |i: usize| -> DVector<f64> {
            match preview.get(i).or(preview.last()) {
                Some(v) => v.clone(),
                None => z.clone(),
            }
        };
        let s0 = at(0);
        let mut t = DVector::<f64>::zeros(self.rows() * p);
        for (r, i) in (self.problem.hw..=self.problem.hp).enumerate() {
            let ti = at(i) - (&s0 - &z) * self.lambda[r];
            t.rows_mut(r * p, p).copy_from(&ti);
        }
        t
    }

    /// The whole unconstrained optimum ΔU* = H⁻¹Θ_zᵀQ(T − Ψ_z·x − Υ_z·u(k−1)), from the dense
    /// matrices (the definition, not the folded run-time form).
    pub fn dense_moves(
        &self,
        x: &DVector<f64>,
        u_prev: &DVector<f64>,
        preview: &[DVector<f64>],
    ) -> DVector<f64> {
        let t = self.reference(x, preview);
        let e = t - &self.psi_z * x - &self.upsilon_z * u_prev;
        let rhs = self.theta_z.transpose() * &self.q_bar * e;
        match self.h.clone().cholesky() {
            Some(ch) => ch.solve(&rhs),
            None => DVector::from_element(rhs.len(), f64::NAN),
        }
    }
}

/// cond₂ of a symmetric matrix from its eigenvalues; infinite when it is singular or indefinite.
pub(crate) fn condition_number(h: &DMatrix<f64>) -> f64 {
    let eig = h.clone().symmetric_eigen();
    let max = eig
        .eigenvalues
        .iter()
        .cloned()
        .fold(f64::NEG_INFINITY, f64::max);
    let min = eig
        .eigenvalues
        .iter()
        .cloned()
        .fold(f64::INFINITY, f64::min);
    if min > 0.0 && max.is_finite() {
        max / min
    } else {
        f64::INFINITY
    }
}
