//! Test helpers: specs built in code, a small deterministic RNG, and an obviously-correct
//! dense condensed MPC (explicit matrix powers) to check the sparse Clarabel QP against.
#![allow(dead_code)] // each test file uses a different subset
#![allow(clippy::needless_range_loop)] // index loops read like the matrix formulas they check

use quadctl_spec::{Constraints, MpcSpec};

/// Deterministic pseudo-random numbers in [−1, 1) (SplitMix64).
pub struct Rng(pub u64);

impl Rng {
    pub fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }
    pub fn vec3(&mut self, scale: f64) -> [f64; 3] {
        [0, 1, 2].map(|_| scale * self.next())
    }
    pub fn vec6(&mut self, scale: f64) -> [f64; 6] {
        core::array::from_fn(|_| scale * self.next())
    }
}

pub fn mpc(tref: f64, hp: usize, hu: usize, hw: usize, q: [f64; 3], r: [f64; 3]) -> MpcSpec {
    MpcSpec {
        tref,
        hp,
        hu,
        hw,
        q,
        r,
        constraints: None,
    }
}

pub fn bounds(u: Option<f64>, du: Option<f64>) -> Constraints {
    Constraints {
        u_min: u.map(|b| [-b; 3]),
        u_max: u.map(|b| [b; 3]),
        du_min: du.map(|b| [-b; 3]),
        du_max: du.map(|b| [b; 3]),
        max_iterations: 100,
    }
}

type Mat = Vec<Vec<f64>>;

fn zeros(r: usize, c: usize) -> Mat {
    vec![vec![0.0; c]; r]
}

fn mul(a: &Mat, b: &Mat) -> Mat {
    let mut out = zeros(a.len(), b[0].len());
    for i in 0..a.len() {
        for k in 0..b.len() {
            for j in 0..b[0].len() {
                out[i][j] += a[i][k] * b[k][j];
            }
        }
    }
    out
}

fn add(a: &Mat, b: &Mat) -> Mat {
    a.iter()
        .zip(b)
        .map(|(ra, rb)| ra.iter().zip(rb).map(|(x, y)| x + y).collect())
        .collect()
}

/// Dense condensed MPC of one subsystem: Z = Ψz·x + Υz·u_prev + Θz·ΔU over the penalised rows.
pub struct Condensed {
    pub hu: usize,
    /// H = Θzᵀ Q Θz + R, 3Hu × 3Hu (cost J = ΔUᵀHΔU − 2fᵀΔU + const).
    pub h: Mat,
    /// f = Θzᵀ Q (T − Ψz x − Υz u_prev).
    pub f: Vec<f64>,
}

/// Builds H and f by explicit powers of A (A^i, Σ A^j B), as written in docs/model.md,
/// "Condensed form", eq. 34.
pub fn condensed(
    spec: &MpcSpec,
    ts: f64,
    x: &[f64; 6],
    u_prev: &[f64; 3],
    preview: &[[f64; 3]],
) -> Condensed {
    let (hp, hu, hw) = (spec.hp, spec.hu, spec.hw);
    let mut a = zeros(6, 6);
    let mut b = zeros(6, 3);
    for k in 0..3 {
        a[k][k] = 1.0;
        a[3 + k][3 + k] = 1.0;
        a[k][3 + k] = ts;
        b[k][k] = ts * ts / 2.0;
        b[3 + k][k] = ts;
    }
    // powers[j] = A^j, j = 0..=hp; sum_ab[i] = Σ_{j<i} A^j B.
    let mut powers = vec![zeros(6, 6)];
    for k in 0..6 {
        powers[0][k][k] = 1.0;
    }
    for j in 1..=hp {
        let next = mul(&powers[j - 1], &a);
        powers.push(next);
    }
    let mut sum_ab = vec![zeros(6, 3)];
    for i in 1..=hp {
        let next = add(&sum_ab[i - 1], &mul(&powers[i - 1], &b));
        sum_ab.push(next);
    }
    let z = [x[0], x[1], x[2]];
    let at = |i: usize| {
        if preview.is_empty() {
            z
        } else {
            preview[i.min(preview.len() - 1)]
        }
    };
    let n = 3 * hu;
    let mut h = zeros(n, n);
    let mut f = vec![0.0; n];
    for c in 0..n {
        h[c][c] += spec.r[c % 3];
    }
    for i in hw.max(1)..=hp {
        // Θz_i (3 × 3Hu) and the free response Ψz_i x + Υz_i u_prev.
        let mut theta = zeros(3, n);
        for c in 0..hu {
            if i > c {
                for row in 0..3 {
                    for col in 0..3 {
                        theta[row][3 * c + col] = sum_ab[i - c][row][col];
                    }
                }
            }
        }
        let lambda = (-(i as f64) * ts / spec.tref).exp();
        for row in 0..3 {
            let free: f64 = (0..6).map(|s| powers[i][row][s] * x[s]).sum::<f64>()
                + (0..3).map(|s| sum_ab[i][row][s] * u_prev[s]).sum::<f64>();
            let target = at(i)[row] - lambda * (at(0)[row] - z[row]);
            let w = spec.q[row];
            for c1 in 0..n {
                f[c1] += theta[row][c1] * w * (target - free);
                for c2 in 0..n {
                    h[c1][c2] += theta[row][c1] * w * theta[row][c2];
                }
            }
        }
    }
    Condensed { hu, h, f }
}

/// Solves M y = v by Gaussian elimination with partial pivoting (M small and regular).
pub fn dense_solve(m: &[Vec<f64>], v: &[f64]) -> Vec<f64> {
    let n = v.len();
    let mut a: Mat = m
        .iter()
        .zip(v)
        .map(|(row, &vi)| row.iter().copied().chain([vi]).collect())
        .collect();
    for col in 0..n {
        let piv = (col..n)
            .max_by(|&i, &j| a[i][col].abs().total_cmp(&a[j][col].abs()))
            .unwrap();
        a.swap(col, piv);
        for r in col + 1..n {
            let factor = a[r][col] / a[col][col];
            for c in col..=n {
                a[r][c] -= factor * a[col][c];
            }
        }
    }
    let mut y = vec![0.0; n];
    for r in (0..n).rev() {
        let s: f64 = (r + 1..n).map(|c| a[r][c] * y[c]).sum();
        y[r] = (a[r][n] - s) / a[r][r];
    }
    y
}

pub fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |m, x| m.max(x.abs()))
}

pub fn max_diff(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter().zip(b).fold(0.0, |m, (x, y)| m.max((x - y).abs()))
}

/// A preview of hp + 1 points: s_p(k) … s_p(k+hp) along a random smooth path.
pub fn preview(rng: &mut Rng, hp: usize, scale: f64) -> Vec<[f64; 3]> {
    let start = rng.vec3(scale);
    let slope = rng.vec3(scale / hp as f64);
    let wobble = rng.vec3(scale * 0.2);
    (0..=hp)
        .map(|i| {
            let t = i as f64;
            [0, 1, 2].map(|a| start[a] + slope[a] * t + wobble[a] * (0.3 * t + a as f64).sin())
        })
        .collect()
}
