//! `quadctl export FILE --format json`: a spec's design as row-major nested arrays.
//!
//! Each subsystem gives the full 6-state, 3-input matrices of docs/model.md, "Condensed form",
//! assembled from the per-axis kernels: x = (z, ż), ΔU stacked move by move (ΔU = (Δu(k),
//! Δu(k+1), …), 3 entries each), prediction rows i = H_w … H_p (6 state rows each, or 3 output
//! rows for K1's columns).
//! A and B come from codegen's design; Ψ, Υ, Θ are its state predictions; H and K1 are
//! assembled from its kernels (per-axis kernels are placed back at their axis's indices).

use nalgebra::DMatrix;
use quadctl_codegen::design::SubsystemDesign;
use serde_json::{json, Value};

use crate::cli::ExportArgs;
use crate::commands::inputs;
use crate::error::{CliError, CliResult};
use crate::output;

/// Run `quadctl export`.
pub fn run(args: ExportArgs) -> CliResult {
    let loaded = inputs::load_spec(&args.file)?;
    let design =
        quadctl_codegen::design(&loaded.spec).map_err(|e| inputs::codegen_error(&loaded, &e))?;
    let text = document(&loaded.spec.name, &design)?;
    if let Some(out) = args.output.as_deref() {
        output::not_an_input(out, &[&args.file])?;
    }
    output::emit_owned(
        &text,
        args.output.as_deref(),
        SIGNATURE,
        args.force,
        "an earlier `quadctl export` output",
    )
}

/// How every export begins (the keys in order, pretty-printed): an existing `-o` file that
/// begins so is an earlier output, replaced without `--force`.
const SIGNATURE: &str = "{\n  \"rotation\": {\n    \"A\": [";

/// The export of a design, pretty-printed JSON ending in a newline.
fn document(name: &str, design: &quadctl_codegen::design::Design) -> CliResult<String> {
    let value = json!({
        "spec": name,
        "translation": subsystem(&design.translation)?,
        "rotation": subsystem(&design.rotation)?,
    });
    let mut text = serde_json::to_string_pretty(&value)
        .map_err(|e| CliError::failure(format!("cannot encode the design as JSON: {e}")))?;
    text.push('\n');
    Ok(text)
}

/// One subsystem's matrices.
pub fn subsystem(s: &SubsystemDesign) -> CliResult<Value> {
    let mpc = &s.problem.mpc;
    let (psi, upsilon, theta) = predictions(&s.a, &s.b, mpc.hw, mpc.hp, mpc.hu);
    let (h, k1) = assemble(s)?;
    Ok(json!({
        "sample_time": s.problem.ts,
        "hp": mpc.hp,
        "hu": mpc.hu,
        "hw": mpc.hw,
        "A": rows(&s.a),
        "B": rows(&s.b),
        "C": rows(&s.problem.c),
        "Psi": rows(&psi),
        "Upsilon": rows(&upsilon),
        "Theta": rows(&theta),
        "H": rows(&h),
        "K1": rows(&k1),
    }))
}

/// Row-major nested arrays.
fn rows(m: &DMatrix<f64>) -> Vec<Vec<f64>> {
    (0..m.nrows())
        .map(|i| (0..m.ncols()).map(|j| m[(i, j)]).collect())
        .collect()
}

/// State predictions over rows i = hw..=hp: Ψ_i = A^i, Υ_i = Σ_{j<i} A^j B,
/// Θ_{i,c} = Σ_{j<i−c} A^j B (zero where i ≤ c).
pub fn predictions(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    hw: usize,
    hp: usize,
    hu: usize,
) -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
    let (n, m) = (a.nrows(), b.ncols());
    let rows = (hp + 1).saturating_sub(hw);
    let mut powers = vec![DMatrix::<f64>::identity(n, n)];
    let mut sums = vec![DMatrix::<f64>::zeros(n, m)];
    for j in 1..=hp {
        sums.push(&sums[j - 1] + &powers[j - 1] * b);
        powers.push(a * &powers[j - 1]);
    }
    let mut psi = DMatrix::zeros(rows * n, n);
    let mut upsilon = DMatrix::zeros(rows * n, m);
    let mut theta = DMatrix::zeros(rows * n, hu * m);
    for (r, i) in (hw..=hp).enumerate() {
        psi.view_mut((r * n, 0), (n, n)).copy_from(&powers[i]);
        upsilon.view_mut((r * n, 0), (n, m)).copy_from(&sums[i]);
        for c in 0..hu.min(i) {
            theta
                .view_mut((r * n, c * m), (n, m))
                .copy_from(&sums[i - c]);
        }
    }
    (psi, upsilon, theta)
}

/// The full H (3·H_u square) and K1 (3 × 3·rows) from the design's kernels.
fn assemble(s: &SubsystemDesign) -> CliResult<(DMatrix<f64>, DMatrix<f64>)> {
    let m = s.b.ncols();
    let mpc = &s.problem.mpc;
    let (hu, rows) = (mpc.hu, (mpc.hp + 1).saturating_sub(mpc.hw));
    let mut h = DMatrix::zeros(hu * m, hu * m);
    let mut k1 = DMatrix::zeros(m, rows * m);
    let shape_error = || {
        CliError::failure(format!(
            "the {} design's kernels do not have the sizes of its horizons; this is a bug in quadctl-codegen",
            s.name()
        ))
    };
    for kernel in &s.kernels {
        let cd = &kernel.condensed;
        if cd.h.shape() != (hu, hu) || cd.k.shape() != (hu, rows) {
            return Err(shape_error());
        }
        for &a in &kernel.axes {
            for c1 in 0..hu {
                for c2 in 0..hu {
                    h[(c1 * m + a, c2 * m + a)] = cd.h[(c1, c2)];
                }
            }
            for r in 0..rows {
                k1[(a, r * m + a)] = cd.k[(0, r)];
            }
        }
    }
    Ok((h, k1))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_export_begins_with_the_signature() {
        let spec = quadctl_spec::Spec::paper();
        let design = quadctl_codegen::design(&spec).unwrap();
        let text = document(&spec.name, &design).unwrap();
        assert!(text.starts_with(SIGNATURE), "{}", &text[..60]);
    }

    /// H assembled from the kernels equals Θ_zᵀQ̄Θ_z + R̄ built from our own Θ, and K1 equals
    /// the first block row of H⁻¹Θ_zᵀQ̄: the export is consistent with its own definitions.
    #[test]
    fn assembled_h_and_k1_match_the_definitions() {
        let mut spec = quadctl_spec::Spec::paper();
        spec.translation.hp = 12;
        spec.translation.hu = 4;
        spec.translation.hw = 2;
        spec.translation.q = [1.0, 2.0, 3.0];
        let design = quadctl_codegen::design(&spec).unwrap();
        let s = &design.translation;
        let (m, n, hu) = (3, 6, 4);
        let rows = 12 - 2 + 1;
        let (_, _, theta) = predictions(&s.a, &s.b, 2, 12, hu);
        let mut cbar = DMatrix::zeros(rows * m, rows * n);
        let mut qbar = DMatrix::zeros(rows * m, rows * m);
        for r in 0..rows {
            cbar.view_mut((r * m, r * n), (m, n))
                .copy_from(&s.problem.c);
            qbar.view_mut((r * m, r * m), (m, m))
                .copy_from(&s.problem.q);
        }
        let mut rbar = DMatrix::zeros(hu * m, hu * m);
        for c in 0..hu {
            rbar.view_mut((c * m, c * m), (m, m))
                .copy_from(&s.problem.r);
        }
        let theta_z = &cbar * &theta;
        let h_def = theta_z.transpose() * &qbar * &theta_z + rbar;
        let (h, k1) = assemble(s).unwrap();
        let scale = h_def.amax();
        assert!(
            (&h - &h_def).amax() <= 1e-12 * scale,
            "H differs by {}",
            (&h - &h_def).amax()
        );
        let k_def = h_def
            .clone()
            .cholesky()
            .unwrap()
            .solve(&(theta_z.transpose() * &qbar));
        let k1_def = k_def.rows(0, m).into_owned();
        assert!(
            (&k1 - &k1_def).amax() <= 1e-9 * k1_def.amax(),
            "K1 differs by {}",
            (&k1 - &k1_def).amax()
        );
    }

    #[test]
    fn predictions_of_the_double_integrator() {
        let s = quadctl_codegen::design(&quadctl_spec::Spec::paper()).unwrap();
        let ts = s.spec.sample_time;
        let (psi, upsilon, theta) = predictions(&s.translation.a, &s.translation.b, 1, 150, 30);
        assert_eq!(psi.shape(), (150 * 6, 6));
        assert_eq!(theta.shape(), (150 * 6, 90));
        // Row block i = 150 (the last): position row of A^i is [I, i·Ts·I].
        let last = 149 * 6;
        assert!((psi[(last, 3)] - 150.0 * ts).abs() < 1e-12);
        // Υ_i position entry: (i·Ts)²/2 for a unit constant input.
        assert!((upsilon[(last, 0)] - (150.0 * ts).powi(2) / 2.0).abs() < 1e-12);
        // Θ is zero where i ≤ c: row i = 1, column block c = 1.
        assert_eq!(theta[(0, 3)], 0.0);
    }
}
