//! The laws' −3 dB bandwidths on their nominal models, how far apart the cascade's loops are.

use nalgebra::{Complex, DMatrix, DVector};

use super::first_move::LawGains;
use super::HoverLoop;

impl HoverLoop {
    /// The −3 dB bandwidth (rad/s) of one law on its nominal model, at the plant input:
    /// translation, the slowest of x, y, z; rotation (`rotation`), the slower of roll and
    /// pitch, the inner loop of the cascade (yaw is not part of it).
    pub fn bandwidth(&self, rotation: bool) -> Option<f64> {
        let (a, b) = &self.nominal[usize::from(rotation)];
        let (law, axes) = if rotation {
            (&self.rotation, 0..2)
        } else {
            (&self.translation, 0..3)
        };
        axes.map(|axis| axis_bandwidth(a, b, law, axis, self.ts))
            .try_fold(f64::INFINITY, |acc, bw| bw.map(|b| acc.min(b)))
    }
}

/// The −3 dB bandwidth of one axis' nominal loop, on the input side: with the loop
/// [x; u]⁺ = [[A − B·X, B·(I − U)], [−X, I − U]]·[x; u] and a disturbance w added to the
/// plant's input (x⁺ = A·x + B·(u + w)), the frequency where |u/w| (1 at DC: the law's integral
/// action cancels a constant w) first falls below 1/√2. It is the feedback's bandwidth; the
/// reference shaping (T_ref) does not enter it.
fn axis_bandwidth(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    law: &LawGains,
    axis: usize,
    ts: f64,
) -> Option<f64> {
    let cl = crate::design::stability::closed_loop_matrix(a, b, &law.x, &law.u)?;
    let n = a.nrows();
    let m = b.ncols();
    let mut input = DVector::zeros(n + m);
    input.rows_mut(0, n).copy_from(&b.column(axis));
    // u(k) = −X·x(k) + (I − U)·u(k−1): the bottom block row of the loop matrix.
    let output = cl.row(n + axis).transpose();
    let cl_c = cl.map(|v| Complex::new(v, 0.0));
    let input_c = input.map(|v| Complex::new(v, 0.0));
    let output_c = output.map(|v| Complex::new(v, 0.0));
    let gain = |w: f64| -> Option<f64> {
        let z = Complex::new(0.0, w * ts).exp();
        let mut sys = -cl_c.clone();
        for i in 0..n + m {
            sys[(i, i)] += z;
        }
        let x = sys.lu().solve(&input_c)?;
        Some(output_c.dot(&x).norm())
    };
    let target = gain(1e-6 / ts)? / std::f64::consts::SQRT_2;
    let nyquist = std::f64::consts::PI / ts;
    // Scan up from 1e-3/T_s to Nyquist in 5 % steps, then bisect the first crossing.
    let mut w = 1e-3 / ts;
    while w < nyquist {
        let next = (w * 1.05).min(nyquist);
        if gain(next)? < target {
            let (mut lo, mut hi) = (w, next);
            for _ in 0..60 {
                let mid = 0.5 * (lo + hi);
                if gain(mid)? < target {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            return Some(0.5 * (lo + hi));
        }
        w = next;
    }
    Some(nyquist)
}
