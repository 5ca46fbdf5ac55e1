//! [`ClarabelMpc`]: one subsystem's MPC as the sparse QP of [`crate::qp`], solved by Clarabel
//! at every sample, then polished on its active set.

use std::fmt;
use std::panic::{catch_unwind, AssertUnwindSafe};

use clarabel::solver::{DefaultSettings, DefaultSolver, IPSolver, SolverStatus};
use quadctl_runtime::{MpcLaw, Preview, SolveStatus};
use quadctl_spec::MpcSpec;

use crate::degenerate::{nonnegative_split, Basis};
use crate::polish::{mat_vec, Polisher};
use crate::qp::{BoundRow, SparseQp};
use crate::{ReferenceError, ReferenceSettings};

/// One inequality row at the optimum.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RowSolution {
    /// Which bound of which move and axis.
    pub bound: BoundRow,
    /// Slack b − a·z (≥ 0 up to the tolerances; ≈ 0 when the bound is met with equality).
    pub slack: f64,
    /// Lagrange multiplier (≥ 0) of the row for the cost J as stated (not ½J).
    pub dual: f64,
}

/// The whole optimum of one sample's QP.
#[derive(Debug, Clone, PartialEq)]
pub struct FullSolution {
    /// ΔU = (Δu_0, …, Δu_{Hu−1}), 3·Hu values ordered by move then axis: `du[3*j + axis]`.
    pub du: Vec<f64>,
    /// The inputs u_0 … u_{Hu−1}.
    pub u: Vec<[f64; 3]>,
    /// Predicted states x_1 … x_Hp.
    pub predicted: Vec<[f64; 6]>,
    /// Every inequality row, in the QP's row order (move, then bound kind, then axis).
    pub rows: Vec<RowSolution>,
    /// The active rows: those whose interior-point multiplier exceeded their slack; after a
    /// successful polish they hold with equality.
    pub active: Vec<BoundRow>,
    /// Clarabel's interior-point iterations (the polishing solve not counted).
    pub iterations: u32,
    /// The interior point did not end `Solved`: `AlmostSolved` (reduced accuracy), or it
    /// stalled (`InsufficientProgress`, `MaxIterations`) and its point was kept only because
    /// the polish certified it.
    pub reduced_accuracy: bool,
    /// The solution is the polished one (exact on its active set, KKT verified); false when
    /// there are no inequality rows, polishing is off, or the polished point failed its check.
    pub polished: bool,
}

impl FullSolution {
    /// The first move Δu(k|k).
    pub fn first_move(&self) -> [f64; 3] {
        [self.du[0], self.du[1], self.du[2]]
    }
    /// The status an [`MpcLaw`] reports for this optimum: `Unconstrained` when no bound is
    /// active (the optimum is the unconstrained one, as the generated solver reports it),
    /// else `Optimal` with the active-row count and the interior-point iterations.
    pub fn status(&self) -> SolveStatus {
        if self.active.is_empty() {
            SolveStatus::Unconstrained
        } else {
            SolveStatus::Optimal {
                active: u16::try_from(self.active.len()).unwrap_or(u16::MAX),
                iterations: u16::try_from(self.iterations).unwrap_or(u16::MAX),
            }
        }
    }
}

/// A subsystem MPC solved at run time by Clarabel on the sparse (uncondensed) QP.
///
/// Independent of quadctl-codegen's condensed design: the model is the closed-form
/// double-integrator ZOH, the dynamics are equality rows. `Clone` gives a copy without the
/// cached Clarabel solvers (they are rebuilt at the first solve).
pub struct ClarabelMpc {
    qp: SparseQp,
    settings: ReferenceSettings,
    clarabel: DefaultSettings<f64>,
    /// Kept between samples when data updating is on (P, A fixed; q, b overwritten).
    solver: Option<DefaultSolver<f64>>,
    polisher: Polisher,
    q: Vec<f64>,
    b: Vec<f64>,
}

impl fmt::Debug for ClarabelMpc {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("ClarabelMpc")
            .field("hp", &self.qp.hp)
            .field("hu", &self.qp.hu)
            .field("variables", &self.qp.n())
            .field("inequalities", &self.qp.rows.len())
            .field("settings", &self.settings)
            .field("cached_solver", &self.solver.is_some())
            .finish()
    }
}

impl Clone for ClarabelMpc {
    fn clone(&self) -> Self {
        ClarabelMpc {
            qp: self.qp.clone(),
            settings: self.settings.clone(),
            clarabel: self.clarabel.clone(),
            solver: None,
            polisher: Polisher::default(),
            q: self.q.clone(),
            b: self.b.clone(),
        }
    }
}

/// Polishing solves tried per sample before the interior-point point is kept.
const POLISH_ATTEMPTS: usize = 6;

/// The active set a polishing solve starts from.
#[derive(Debug, Clone, PartialEq)]
struct Guess {
    /// Per inequality row: guessed active.
    active: Vec<bool>,
    /// Order of preference for the independent basis (the interior point's multipliers).
    priority: Vec<f64>,
}

/// A KKT-verified polished point.
struct Certified {
    x: Vec<f64>,
    slack: Vec<f64>,
    dual: Vec<f64>,
    /// The guessed rows that bind at x.
    active: Vec<bool>,
}

/// Outcome of one polishing solve.
enum Polish {
    /// KKT verified.
    Done(Certified),
    /// The check failed; the corrected guess to try next.
    Retry(Guess),
    /// Clarabel failed on the equality-constrained QP.
    Failed,
}

fn failed(status: impl Into<String>) -> ReferenceError {
    ReferenceError::SolverFailed {
        status: status.into(),
    }
}

impl ClarabelMpc {
    /// Builds the QP structure of `spec` at sample time `sample_time` (s).
    pub fn new(
        spec: &MpcSpec,
        sample_time: f64,
        settings: &ReferenceSettings,
    ) -> Result<Self, ReferenceError> {
        let clarabel = settings.to_clarabel()?;
        let qp = SparseQp::new(spec, sample_time)?;
        Ok(ClarabelMpc {
            qp,
            settings: settings.clone(),
            clarabel,
            solver: None,
            polisher: Polisher::default(),
            q: Vec::new(),
            b: Vec::new(),
        })
    }

    /// Control horizon H_u.
    pub fn control_horizon(&self) -> usize {
        self.qp.hu
    }

    /// The inequality rows, in the order [`FullSolution::rows`] reports them.
    pub fn bound_rows(&self) -> &[BoundRow] {
        &self.qp.rows
    }

    /// The settings it was built with.
    pub fn settings(&self) -> &ReferenceSettings {
        &self.settings
    }

    /// Solves the sample's QP and returns the whole optimum. `x` = (z, ż) = x(k),
    /// `u_prev` = u(k−1); the preview's missing points are held (empty: hold z(k)).
    pub fn solve_full(
        &mut self,
        x: &[f64; 6],
        u_prev: &[f64; 3],
        preview: Preview<'_>,
    ) -> Result<FullSolution, ReferenceError> {
        if !(x.iter().chain(u_prev).all(|v| v.is_finite())) {
            return Err(ReferenceError::InvalidInput);
        }
        let z = [x[0], x[1], x[2]];
        let sp0 = preview.at(0, z);
        let qp = &self.qp;
        // Positions relative to z(k) (the MPC is translation invariant): the QP's linear term
        // and objective then scale with the tracking error, not with where the vehicle is, so
        // Clarabel's relative gap tolerance means the same at any offset.
        let relative = [0.0, 0.0, 0.0, x[3], x[4], x[5]];
        let reference = |i: usize| {
            let sp = preview.at(i, z);
            let l = qp.decay(i);
            [0, 1, 2].map(|a| (sp[a] - z[a]) - l * (sp0[a] - z[a]))
        };
        if !qp.fill(&relative, u_prev, reference, &mut self.q, &mut self.b) {
            return Err(ReferenceError::InvalidInput);
        }
        // Clarabel has no business panicking on finite data, but a panic must not cross a control step.
        match catch_unwind(AssertUnwindSafe(|| self.solve_filled(u_prev, &z))) {
            Ok(result) => result,
            Err(_) => {
                self.solver = None;
                self.polisher.clear();
                Err(failed("panic inside Clarabel"))
            }
        }
    }

    /// Interior point on the filled q, b; then the polish and the extraction.
    /// `origin` = z(k), the positions' origin of the filled QP.
    fn solve_filled(
        &mut self,
        u_prev: &[f64; 3],
        origin: &[f64; 3],
    ) -> Result<FullSolution, ReferenceError> {
        let status = self.run_solver()?;
        // An interior point that stalls short of its tolerances (tiny data at tight settings)
        // still gives an active-set guess; its point is kept only if the polish certifies it.
        let stalled = matches!(
            status,
            SolverStatus::InsufficientProgress | SolverStatus::MaxIterations
        );
        if !(stalled || matches!(status, SolverStatus::Solved | SolverStatus::AlmostSolved)) {
            return Err(failed(format!("{status:?}")));
        }
        let solver = self.solver.as_ref().ok_or_else(|| failed("no solver"))?;
        let sol = &solver.solution;
        if !sol
            .x
            .iter()
            .chain(&sol.s)
            .chain(&sol.z)
            .all(|v| v.is_finite())
        {
            return Err(failed("non-finite solution"));
        }
        let m_eq = self.qp.m_eq();
        // Rows whose multiplier dominates their slack: the interior point's complementarity split.
        let guess: Vec<bool> = (0..self.qp.rows.len())
            .map(|k| sol.z[m_eq + k] > sol.s[m_eq + k])
            .collect();
        let ipm_x = sol.x.clone();
        let ipm_s = sol.s[m_eq..].to_vec();
        let ipm_z = sol.z[m_eq..].to_vec();
        let iterations = sol.iterations;
        let reduced_accuracy = status != SolverStatus::Solved;

        let mut out = None;
        if self.settings.polish && !guess.is_empty() {
            // A wrong guess (a row with a tiny multiplier and slack) is corrected by a few
            // primal-dual active-set steps: drop negative multipliers, add violated rows.
            let mut start = Guess {
                active: guess,
                priority: ipm_z.clone(),
            };
            for _ in 0..POLISH_ATTEMPTS {
                match self.polish(&start) {
                    Polish::Done(point) => {
                        out = Some(point);
                        break;
                    }
                    Polish::Retry(next) if next != start => start = next,
                    Polish::Retry(_) | Polish::Failed => break,
                }
            }
        }
        let polished = out.is_some();
        if stalled && !polished {
            return Err(failed(format!("{status:?}")));
        }
        let (x, slack, dual, guess) = match out {
            Some(p) => (p.x, p.slack, p.dual, p.active),
            None => {
                let guess = ipm_z.iter().zip(&ipm_s).map(|(z, s)| z > s).collect();
                (ipm_x, ipm_s, ipm_z, guess)
            }
        };
        Ok(self.extract(
            &x,
            slack,
            dual,
            &guess,
            u_prev,
            origin,
            iterations,
            reduced_accuracy,
            polished,
        ))
    }

    /// The polished point on `guess` if it passes the KKT check, else the corrected guess.
    ///
    /// Only an independent basis of the guessed rows is held as equalities ([`Basis`]); the
    /// other guessed rows are implied where the guess is right. KKT: every row feasible, and
    /// nonnegative multipliers on the binding guessed rows. Those are the basis rows'
    /// multipliers, unique for the basis; when one is negative and dependent rows bind, the
    /// same force may still split nonnegatively over both ([`nonnegative_split`]), and then
    /// the point is optimal all the same: a degenerate optimum.
    fn polish(&mut self, guess: &Guess) -> Polish {
        let m_eq = self.qp.m_eq();
        let basis = Basis::select(&self.qp, &guess.active, &guess.priority);
        let keep: Vec<bool> = core::iter::repeat_n(true, m_eq)
            .chain(basis.keep.iter().copied())
            .collect();
        let reuse = self.settings.data_updating;
        let Some(p) = self.polisher.solve(
            &self.qp.p,
            &self.q,
            &self.qp.a,
            &self.b,
            &keep,
            &self.clarabel,
            reuse,
        ) else {
            return Polish::Failed;
        };
        let ax = mat_vec(&self.qp.a, &p.x);
        let tol = self.settings.polish_tolerance;
        let dual_scale = 1.0 + self.q.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        let rows = guess.active.len();
        let bound = |k: usize| self.b[m_eq + k];
        let slack: Vec<f64> = (0..rows).map(|k| bound(k) - ax[m_eq + k]).collect();
        let binds = |k: usize| slack[k].abs() <= tol * (1.0 + bound(k).abs());
        let negative = |v: f64| v.is_nan() || v < -tol * dual_scale;
        // The solver's multipliers are those of the rows held, in row order.
        let mut dual = vec![0.0; rows];
        let mut held = p.z[m_eq..].iter();
        for (d, _) in dual.iter_mut().zip(&basis.keep).filter(|(_, &k)| k) {
            *d = held.next().copied().unwrap_or(f64::NAN);
        }
        let mut next = guess.clone();
        let mut active = guess.active.clone();
        for (k, &s) in slack.iter().enumerate() {
            if s < -tol * (1.0 + bound(k).abs()) {
                if guess.active[k] {
                    // A guessed row left out as dependent is violated: the basis rows
                    // contradict it, so it goes first next time.
                    next.priority[k] = f64::INFINITY;
                } else {
                    next.active[k] = true;
                }
            }
        }
        // A dependent row that does not bind is not active (x does not depend on it).
        let mut usable = Vec::new();
        for (i, &(k, _)) in basis.dependent.iter().enumerate() {
            if binds(k) {
                usable.push(i);
            } else if slack[k] > 0.0 {
                active[k] = false;
            }
        }
        if basis.order.iter().any(|&k| negative(dual[k])) && !usable.is_empty() {
            let basis_dual: Vec<f64> = basis.order.iter().map(|&k| dual[k]).collect();
            if let Some((lambda, mu)) =
                nonnegative_split(&basis, &basis_dual, &usable, &self.clarabel)
            {
                if !lambda.iter().chain(&mu).any(|&v| negative(v)) {
                    for (&k, &l) in basis.order.iter().zip(&lambda) {
                        dual[k] = l;
                    }
                    for (&i, &m) in usable.iter().zip(&mu) {
                        dual[basis.dependent[i].0] = m;
                    }
                }
            }
        }
        for &k in &basis.order {
            if negative(dual[k]) {
                next.active[k] = false;
            }
        }
        if next == *guess {
            Polish::Done(Certified {
                x: p.x,
                slack,
                dual,
                active,
            })
        } else {
            Polish::Retry(next)
        }
    }

    /// Updates the cached solver or builds a fresh one, then solves.
    fn run_solver(&mut self) -> Result<SolverStatus, ReferenceError> {
        if self.settings.data_updating {
            if let Some(s) = self.solver.as_mut() {
                if s.update_q(&self.q).is_ok() && s.update_b(&self.b).is_ok() {
                    s.solve();
                    return Ok(s.solution.status);
                }
            }
        }
        let mut s = DefaultSolver::new(
            &self.qp.p,
            &self.q,
            &self.qp.a,
            &self.b,
            &self.qp.cones,
            self.clarabel.clone(),
        )
        .map_err(|e| failed(e.to_string()))?;
        s.solve();
        let status = s.solution.status;
        self.solver = Some(s);
        Ok(status)
    }

    #[allow(clippy::too_many_arguments)]
    fn extract(
        &self,
        x: &[f64],
        slack: Vec<f64>,
        dual: Vec<f64>,
        guess: &[bool],
        u_prev: &[f64; 3],
        origin: &[f64; 3],
        iterations: u32,
        reduced_accuracy: bool,
        polished: bool,
    ) -> FullSolution {
        let qp = &self.qp;
        let hu = qp.hu;
        let u: Vec<[f64; 3]> = (0..hu).map(|j| [0, 1, 2].map(|a| x[qp.iu(j, a)])).collect();
        let mut du = Vec::with_capacity(3 * hu);
        for j in 0..hu {
            for a in 0..3 {
                let prev = if j == 0 { u_prev[a] } else { u[j - 1][a] };
                du.push(u[j][a] - prev);
            }
        }
        // Back to absolute positions.
        let predicted = (0..qp.hp)
            .map(|i| core::array::from_fn(|s| x[6 * i + s] + origin.get(s).copied().unwrap_or(0.0)))
            .collect();
        let rows = qp
            .rows
            .iter()
            .zip(slack.iter().zip(&dual))
            .map(|(&bound, (&slack, &dual))| RowSolution { bound, slack, dual })
            .collect();
        let active = qp
            .rows
            .iter()
            .zip(guess)
            .filter(|(_, &g)| g)
            .map(|(&r, _)| r)
            .collect();
        FullSolution {
            du,
            u,
            predicted,
            rows,
            active,
            iterations,
            reduced_accuracy,
            polished,
        }
    }
}

impl MpcLaw for ClarabelMpc {
    fn horizon(&self) -> usize {
        self.qp.hp
    }

    /// Δu(k|k) = u_0 − u_prev. Non-finite inputs give `InvalidInput`, any Clarabel failure
    /// `SolverFailed`; both with Δu = 0.
    fn solve(
        &mut self,
        x: &[f64; 6],
        u_prev: &[f64; 3],
        preview: Preview<'_>,
    ) -> ([f64; 3], SolveStatus) {
        match self.solve_full(x, u_prev, preview) {
            Ok(sol) => (sol.first_move(), sol.status()),
            Err(ReferenceError::InvalidInput) => ([0.0; 3], SolveStatus::InvalidInput),
            Err(_) => ([0.0; 3], SolveStatus::SolverFailed),
        }
    }

    /// Drops the cached solvers, so the next solve equilibrates afresh, as after construction.
    fn reset(&mut self) {
        self.solver = None;
        self.polisher.clear();
    }
}
