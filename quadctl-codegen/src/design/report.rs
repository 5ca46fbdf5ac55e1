//! What `quadctl check` prints about a design: sizes, bytes, condition numbers, structure.

use std::fmt;

use super::{Design, Structure, SubsystemDesign};

/// QPs a bounded subsystem solves a step: one per axis.
pub const SOLVES: usize = 3;

/// The figures of one subsystem's design.
#[derive(Debug, Clone, PartialEq)]
pub struct SubsystemReport {
    /// `translation` or `rotation`.
    pub name: String,
    /// Prediction horizon H_p.
    pub hp: usize,
    /// Control horizon H_u.
    pub hu: usize,
    /// Window start H_w.
    pub hw: usize,
    /// The structure found.
    pub structure: Structure,
    /// Distinct kernels emitted.
    pub kernels: usize,
    /// Variables of one kernel's problem (H_u: one per axis).
    pub variables: usize,
    /// Constraint rows of one kernel's QP (0 when unconstrained).
    pub constraint_rows: usize,
    /// Whether the MPC has bounds (a QP is solved at run time).
    pub constrained: bool,
    /// The solver's iteration cap (0 when unconstrained).
    pub max_iterations: usize,
    /// QPs solved a step (one per axis; 0 when unconstrained).
    pub solves: usize,
    /// The most active-set steps a step can take (0 when unconstrained): per solve the
    /// iteration cap plus, for the warm or seeded restart, at most one drop round per variable
    /// (a round drops at least one row of at most `variables` active ones). Reaching the cap
    /// ends the solve with the clipped first move, flagged `IterationLimit`.
    pub step_bound: usize,
    /// cond₂(H) over the whole subsystem.
    pub cond_h: f64,
    /// Largest cond₂ of a factored kernel Hessian.
    pub kernel_cond_h: f64,
    /// Bytes of constant data emitted.
    pub const_bytes: usize,
}

impl SubsystemReport {
    fn new(s: &SubsystemDesign) -> Self {
        let constrained = s.shape() == super::LawShape::Constrained;
        SubsystemReport {
            name: s.name().to_string(),
            hp: s.problem.mpc.hp,
            hu: s.problem.mpc.hu,
            hw: s.problem.mpc.hw,
            structure: s.structure.clone(),
            kernels: s.kernels.len(),
            variables: s.qp_variables(),
            constraint_rows: s.qp_rows(),
            constrained,
            max_iterations: s.bounds.map_or(0, |b| b.max_iterations),
            solves: if constrained { SOLVES } else { 0 },
            step_bound: if constrained {
                SOLVES
                    * s.bounds
                        .map_or(0, |b| b.max_iterations.saturating_add(s.qp_variables()))
            } else {
                0
            },
            cond_h: s.cond_h,
            kernel_cond_h: s
                .kernels
                .iter()
                .map(|k| k.condensed.cond)
                .fold(0.0, f64::max),
            const_bytes: s.const_bytes(),
        }
    }
}

impl fmt::Display for SubsystemReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{}: Hp {} / Hu {} / Hw {}; {}; H {}x{} per kernel, cond(H) = {:.3e}",
            self.name,
            self.hp,
            self.hu,
            self.hw,
            self.structure.describe(),
            self.variables,
            self.variables,
            self.cond_h
        )?;
        if self.constrained {
            write!(
                f,
                "; QP with {} rows, at most {} iterations a solve (then the clipped first move, \
                 flagged IterationLimit), {} solves a step: at most {} active-set steps a step \
                 (iterations and restart drop rounds)",
                self.constraint_rows, self.max_iterations, self.solves, self.step_bound
            )?;
        } else {
            write!(f, "; unconstrained")?;
        }
        write!(f, "; {} B of constants", self.const_bytes)
    }
}

/// The figures of a whole design.
#[derive(Debug, Clone, PartialEq)]
pub struct DesignReport {
    /// Controller name.
    pub name: String,
    /// Sample time Ts, s.
    pub sample_time: f64,
    /// Translational MPC.
    pub translation: SubsystemReport,
    /// Rotational MPC.
    pub rotation: SubsystemReport,
    /// Bytes of constant data emitted in total.
    pub const_bytes: usize,
}

impl DesignReport {
    /// The report of `design`.
    pub fn new(design: &Design) -> Self {
        DesignReport {
            name: design.spec.name.clone(),
            sample_time: design.spec.sample_time,
            translation: SubsystemReport::new(&design.translation),
            rotation: SubsystemReport::new(&design.rotation),
            const_bytes: design.const_bytes(),
        }
    }
}

impl fmt::Display for DesignReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "controller \"{}\", Ts = {} s",
            self.name, self.sample_time
        )?;
        writeln!(f, "  {}", self.translation)?;
        writeln!(f, "  {}", self.rotation)?;
        write!(f, "  constants: {} B in total", self.const_bytes)
    }
}
