//! A QP preview gain constant along its diagonals, found at design time and stored as one
//! sequence.
//!
//! With the weight Q constant along the horizon, the linear term of move j from preview
//! sample i is, up to a constant, q·S(i − j) with S the model's step response: the gain G
//! (one row per move, one column per sample) depends on i − j only. The condensed products
//! give equal diagonals up to rounding, so a diagonal is taken as constant when every entry
//! lies within [`TOEPLITZ_TOLERANCE`]·max|G| of the value kept (its first row's); a gain that
//! is not (weights varying along the horizon, or a non-finite entry) keeps its dense table.

use nalgebra::DMatrix;

/// The relative tolerance on a diagonal's entries, as a fraction of the largest |G|.
///
/// The diagonals of the shipped designs agree to a few ulps of max|G| (about 1e-15); a
/// gain that truly varies along its diagonals differs by far more than this.
pub const TOEPLITZ_TOLERANCE: f64 = 1e-12;

/// The sequence `seq` of `m` (rows × columns) as [`quadctl_runtime::law::Toeplitz`] stores
/// it, entry (r, i) = `seq[columns − 1 − i + r]`, when every diagonal of `m` is constant to
/// [`TOEPLITZ_TOLERANCE`]; `None` otherwise (and for an empty or non-finite `m`).
pub fn toeplitz_sequence(m: &DMatrix<f64>) -> Option<Vec<f64>> {
    let (rows, cols) = m.shape();
    if rows == 0 || cols == 0 || m.iter().any(|v| !v.is_finite()) {
        return None;
    }
    let bound = TOEPLITZ_TOLERANCE * m.amax();
    let mut seq = Vec::with_capacity(rows + cols - 1);
    for k in 0..rows + cols - 1 {
        // The diagonal r − i = k − (cols − 1), from its first row down.
        let r0 = k.saturating_sub(cols - 1);
        let i0 = r0 + cols - 1 - k;
        let kept = m[(r0, i0)];
        let off = (r0..rows)
            .zip(i0..cols)
            .map(|(r, i)| (m[(r, i)] - kept).abs())
            .fold(0.0, f64::max);
        if off > bound {
            return None;
        }
        seq.push(kept);
    }
    Some(seq)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The largest |G(r, i) − G(r', i')| along a diagonal of `m`, relative to max|G| (0 for a
    /// zero `m`): how far `m` is from constant diagonals.
    fn diagonal_spread(m: &DMatrix<f64>) -> f64 {
        let (rows, cols) = m.shape();
        let scale = m.amax();
        if rows == 0 || cols == 0 || scale == 0.0 {
            return 0.0;
        }
        let mut worst = 0.0_f64;
        for k in 0..rows + cols - 1 {
            let r0 = k.saturating_sub(cols - 1);
            let i0 = r0 + cols - 1 - k;
            let on = || (r0..rows).zip(i0..cols).map(|(r, i)| m[(r, i)]);
            let hi = on().fold(f64::NEG_INFINITY, f64::max);
            let lo = on().fold(f64::INFINITY, f64::min);
            worst = worst.max(hi - lo);
        }
        worst / scale
    }

    #[test]
    fn the_shipped_bounded_designs_have_toeplitz_preview_gains() {
        for spec in [quadctl_spec::Spec::paper_constrained()] {
            let d = crate::design(&spec).unwrap();
            for s in [&d.translation, &d.rotation] {
                for k in &s.kernels {
                    let Some(qp) = &k.qp else { continue };
                    let g = &qp.linear.preview;
                    let spread = diagonal_spread(g);
                    assert!(
                        spread <= TOEPLITZ_TOLERANCE,
                        "{}: spread {spread:e}",
                        s.name()
                    );
                    let seq = toeplitz_sequence(g).expect("Toeplitz");
                    assert_eq!(seq.len(), g.nrows() + g.ncols() - 1);
                    for r in 0..g.nrows() {
                        for i in 0..g.ncols() {
                            let kept = seq[g.ncols() - 1 - i + r];
                            assert!((g[(r, i)] - kept).abs() <= TOEPLITZ_TOLERANCE * g.amax());
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn a_gain_that_varies_along_a_diagonal_stays_dense() {
        let mut m = DMatrix::from_fn(4, 6, |r, i| 1.0 + r as f64 - i as f64);
        assert_eq!(toeplitz_sequence(&m).map(|s| s.len()), Some(9));
        m[(2, 3)] += 1e-9;
        assert_eq!(toeplitz_sequence(&m), None);
        m[(2, 3)] = f64::NAN;
        assert_eq!(toeplitz_sequence(&m), None);
    }
}
