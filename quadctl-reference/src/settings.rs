//! Solver settings of the reference MPC, set deliberately rather than left at Clarabel's defaults.

use clarabel::solver::{DefaultSettings, DefaultSettingsBuilder};

use crate::ReferenceError;

/// Clarabel settings and bookkeeping choices of a [`ClarabelMpc`](crate::ClarabelMpc).
///
/// Clarabel's defaults (1e-8) are not accurate enough for an exact reference (measured: 1e-2
/// relative error on the condensed QP); the defaults here are 1e-10 on the sparse form.
#[derive(Debug, Clone, PartialEq)]
pub struct ReferenceSettings {
    /// Absolute duality-gap tolerance (default 1e-10).
    pub tol_gap_abs: f64,
    /// Relative duality-gap tolerance (default 1e-10).
    pub tol_gap_rel: f64,
    /// Primal/dual feasibility tolerance (default 1e-10).
    pub tol_feas: f64,
    /// Clarabel's κ/τ ratio tolerance (default 1e-8).
    pub tol_ktratio: f64,
    /// Interior-point iteration cap (default 200).
    pub max_iter: u32,
    /// Ruiz equilibration of P and A (default on: the paper's weights span 1e-3 … 1e4).
    pub equilibrate: bool,
    /// Keep one Clarabel solver and overwrite only q and b between samples (P and A are fixed),
    /// instead of building a solver per sample (default on; presolve is off so updates are allowed).
    pub data_updating: bool,
    /// Re-solve with the interior point's active rows as equalities and keep that point when
    /// it passes the KKT check (default on: removes the interior point's complementarity error).
    pub polish: bool,
    /// Tolerance of the polish check: row violation ≤ tol·(1 + |b|), multiplier ≥ −tol·(1 + ‖q‖∞)
    /// (default 1e-9).
    pub polish_tolerance: f64,
}

impl Default for ReferenceSettings {
    fn default() -> Self {
        ReferenceSettings {
            tol_gap_abs: 1e-10,
            tol_gap_rel: 1e-10,
            tol_feas: 1e-10,
            tol_ktratio: 1e-8,
            max_iter: 200,
            equilibrate: true,
            data_updating: true,
            polish: true,
            polish_tolerance: 1e-9,
        }
    }
}

impl ReferenceSettings {
    /// Checks the values and builds Clarabel's settings.
    pub(crate) fn to_clarabel(&self) -> Result<DefaultSettings<f64>, ReferenceError> {
        let positive = [
            ("tol_gap_abs", self.tol_gap_abs),
            ("tol_gap_rel", self.tol_gap_rel),
            ("tol_feas", self.tol_feas),
            ("tol_ktratio", self.tol_ktratio),
            ("polish_tolerance", self.polish_tolerance),
        ];
        for (name, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return Err(ReferenceError::InvalidSettings(format!(
                    "{name} = {v} must be finite and > 0"
                )));
            }
        }
        if self.max_iter == 0 {
            return Err(ReferenceError::InvalidSettings(
                "max_iter must be ≥ 1".into(),
            ));
        }
        DefaultSettingsBuilder::default()
            .verbose(false)
            .tol_gap_abs(self.tol_gap_abs)
            .tol_gap_rel(self.tol_gap_rel)
            .tol_feas(self.tol_feas)
            .tol_ktratio(self.tol_ktratio)
            .max_iter(self.max_iter)
            .equilibrate_enable(self.equilibrate)
            // Presolve only drops infinite-bound rows, which are never emitted; it would forbid updates.
            .presolve_enable(false)
            .input_sparse_dropzeros(false)
            .build()
            .map_err(|e| ReferenceError::InvalidSettings(e.to_string()))
    }
}
