//! A vehicle's rotor geometry as the allocation uses it: the map G from squared rotor speeds to
//! the wrench (T, Mx, My, Mz) and its inverse, both computed at design time (docs/model.md,
//! "Rotor allocation").
//!
//! Every rotor thrusts along body +z. Rotor i at body position (x_i, y_i) (x forward, y left,
//! z up) with lift coefficient b_i and torque coefficient d_i adds to the wrench
//!
//! ```text
//! T += b_i·ω_i²,  Mx += y_i·b_i·ω_i²,  My += −x_i·b_i·ω_i²,  Mz += s_i·d_i·ω_i²
//! ```
//!
//! with s_i = +1 for a rotor spinning clockwise seen from above (its drag torque on the body
//! is then counter-clockwise, +z) and −1 for counter-clockwise. The constructors here run once,
//! when a spec is designed; the step only reads the numbers ([`crate::allocation::Allocator`]).

use crate::params::spelled;
use crate::real::Real;

/// The direction a rotor spins, seen from above (from body +z).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Spin {
    /// Clockwise seen from above: yaw moment +d·ω² about body z.
    Cw,
    /// Counter-clockwise seen from above: yaw moment −d·ω² about body z.
    Ccw,
}

spelled!(Spin, 2, [("cw", Spin::Cw), ("ccw", Spin::Ccw)]);

impl Spin {
    /// The sign of the yaw moment this rotor's drag torque gives: +1 for `Cw`, −1 for `Ccw`.
    pub fn sign(self) -> f64 {
        match self {
            Spin::Cw => 1.0,
            Spin::Ccw => -1.0,
        }
    }
}

/// One rotor of the geometry.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rotor {
    /// Position (x, y) in the body frame, m (x forward, y left; z does not enter G).
    pub position: [f64; 2],
    /// Spin direction.
    pub spin: Spin,
    /// Lift coefficient b_i, N·s².
    pub lift_coefficient: f64,
    /// Torque (yaw) coefficient d_i, N·m·s².
    pub torque_coefficient: f64,
}

/// The "plus" rotor positions for arm length `arm` (the paper's G, eq. 12): rotor 1 at the back
/// (−L, 0), 2 on the right (0, −L), 3 at the front (L, 0), 4 on the left (0, L); 1 and 3 spin
/// counter-clockwise, 2 and 4 clockwise.
pub fn plus_rotors(arm: f64, lift: f64, torque: f64) -> [Rotor; 4] {
    let r = |x: f64, y: f64, spin| Rotor {
        position: [x, y],
        spin,
        lift_coefficient: lift,
        torque_coefficient: torque,
    };
    [
        r(-arm, 0.0, Spin::Ccw),
        r(0.0, -arm, Spin::Cw),
        r(arm, 0.0, Spin::Ccw),
        r(0.0, arm, Spin::Cw),
    ]
}

/// The "x" rotor positions for arm length `arm` (RotorPy's numbering and spins): rotor 1 front
/// left (a, a), 2 front right (a, −a), 3 rear right (−a, −a), 4 rear left (−a, a) with
/// a = L/√2; 1 and 3 spin clockwise, 2 and 4 counter-clockwise.
pub fn x_rotors(arm: f64, lift: f64, torque: f64) -> [Rotor; 4] {
    let a = arm * core::f64::consts::FRAC_1_SQRT_2;
    let r = |x: f64, y: f64, spin| Rotor {
        position: [x, y],
        spin,
        lift_coefficient: lift,
        torque_coefficient: torque,
    };
    [
        r(a, a, Spin::Cw),
        r(a, -a, Spin::Ccw),
        r(-a, -a, Spin::Cw),
        r(-a, a, Spin::Ccw),
    ]
}

/// The "hex-x" rotor positions for arm length `arm`: six rotors on a circle of radius L at
/// 30°, −30°, −90°, −150°, 150° and 90° from the nose (rotor 1 front left, then clockwise seen
/// from above), spins alternating cw, ccw, ... from rotor 1.
pub fn hex_x_rotors(arm: f64, lift: f64, torque: f64) -> [Rotor; 6] {
    ring(arm, lift, torque, 30.0)
}

/// The "octo-x" rotor positions for arm length `arm`: eight rotors on a circle of radius L at
/// 22.5° − k·45° from the nose (rotor 1 front left, then clockwise seen from above), spins
/// alternating cw, ccw, ... from rotor 1.
pub fn octo_x_rotors(arm: f64, lift: f64, torque: f64) -> [Rotor; 8] {
    ring(arm, lift, torque, 22.5)
}

/// `N` rotors on a circle of radius `arm`, rotor k (from 0) at `first_deg` − k·360°/N,
/// clockwise from rotor 1 at `first_deg` (counter-clockwise positive, from the nose), spins
/// alternating from cw.
fn ring<const N: usize>(arm: f64, lift: f64, torque: f64, first_deg: f64) -> [Rotor; N] {
    let step = 360.0 / N as f64;
    core::array::from_fn(|k| {
        let angle = (first_deg - step * k as f64).to_radians();
        Rotor {
            position: [arm * libm::cos(angle), arm * libm::sin(angle)],
            spin: if k % 2 == 0 { Spin::Cw } else { Spin::Ccw },
            lift_coefficient: lift,
            torque_coefficient: torque,
        }
    })
}

/// Why a geometry has no allocation: G is singular, or too close to it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Degenerate {
    /// All rotors spin the same way with the same torque-to-lift ratio: the yaw moment
    /// is tied to the thrust.
    SameSpin,
    /// The rotor positions lie on one line: the moment about it is tied to the thrust.
    Collinear,
    /// Some other dependence (two rotors at one place with one spin, say).
    Singular,
    /// A coefficient or position that is not finite, or a lift coefficient that is not > 0.
    BadValue,
    /// A rotor count other than 4 to 8 (fewer cannot make four independent components; a
    /// command reports at most 8 rotors clipped).
    RotorCount,
}

impl Degenerate {
    /// Why, for a message.
    pub fn reason(self) -> &'static str {
        match self {
            Degenerate::SameSpin => {
                "every rotor spins the same way, so no yaw moment can be made without changing \
                 the thrust (give two rotors spin = \"cw\" and two \"ccw\")"
            }
            Degenerate::Collinear => {
                "the rotor positions lie on one line, so no moment about that line can be made \
                 without changing the thrust"
            }
            Degenerate::Singular => {
                "the rotors cannot produce thrust, roll, pitch and yaw independently (G is \
                 singular: are two rotors at the same place with the same spin?)"
            }
            Degenerate::BadValue => "finite positions and lift coefficients > 0",
            Degenerate::RotorCount => "4 to 8 rotors",
        }
    }
}

/// The structure of a vehicle's G, found at design time: what the step may skip.
///
/// The closed forms read the entries of [`Mixer::g`] and [`Mixer::inverse`] that their pattern
/// leaves nonzero, share the products common to several rotors, and give bit for bit what the
/// dense sums over the nonzero entries give.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum MixerForm {
    /// The paper's "plus" pattern (see [`plus_rotors`]; four rotors only): three nonzero
    /// entries a row of the inverse, two a row of G's moments.
    Plus,
    /// The "x" pattern (see [`x_rotors`]; four rotors only): every entry ±1 in G, ± one
    /// magnitude a column in the inverse.
    X,
    /// Any other geometry: the dense sums.
    Dense,
}

/// G and its inverse for one vehicle of `N` rotors, in the controller's float type.
///
/// The forward map (what the plant does, and what the realized-input observer assumes):
/// wrench component r = `g_scale[r] · Σ_i g[r][i]·ω_i²` (rows T, Mx, My, Mz; columns rotors
/// 1..N), the sum taken in rotor order over the nonzero `g[r][i]` only. The allocation: rotor
/// force f_i = b_i·ω_i² = `Σ_r inverse[i][r]·w_r` over the nonzero entries, in the order
/// T, Mx, My, Mz; then ω_i = √(max(f_i, 0)·`inv_lift[i]`). For four rotors `inverse` is
/// diag(b)·G⁻¹; for more, diag(b)·G⁺ with G⁺ = Gᵀ(GGᵀ)⁻¹, the squared speeds of least 2-norm
/// that give the wrench. `form` says which entries are nonzero and equal, so that the step
/// computes only those (the same bits).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mixer<F = f64, const N: usize = 4> {
    /// The common factor of each row of G.
    pub g_scale: [F; 4],
    /// G with each row divided by its factor.
    pub g: [[F; N]; 4],
    /// diag(b)·G⁻¹ (or diag(b)·G⁺): the rotor forces of a wrench (rows rotors, columns
    /// T, Mx, My, Mz).
    pub inverse: [[F; 4]; N],
    /// 1/b_i.
    pub inv_lift: [F; N],
    /// The pattern of `g` and `inverse`, chosen at design time.
    pub form: MixerForm,
}

/// `Σ_j m[j]·x[j]` over the nonzero `m[j]`, in order from 0 (a zero entry contributes nothing,
/// not even a NaN of its `x[j]`). Selects, not branches.
#[inline]
fn row_dot<F: Real, const K: usize>(m: &[F; K], x: &[F; K]) -> F {
    let mut acc = F::ZERO;
    for (&mj, &xj) in m.iter().zip(x) {
        let sum = acc + mj * xj;
        acc = if mj != F::ZERO { sum } else { acc };
    }
    acc
}

/// The first four of `x` (`fill` past its end; the closed forms are only chosen for four).
#[inline]
fn first4<T: Copy, const N: usize>(x: &[T; N], fill: T) -> [T; 4] {
    core::array::from_fn(|i| x.get(i).copied().unwrap_or(fill))
}

/// `x` in an array of `N` (zeros past its end, entries past `N` dropped).
#[inline]
fn widen<F: Real, const N: usize>(x: [F; 4]) -> [F; N] {
    core::array::from_fn(|i| x.get(i).copied().unwrap_or(F::ZERO))
}

impl<F: Real, const N: usize> Mixer<F, N> {
    /// The forward map G: squared rotor speeds `s` (ω_i², or e_i·ω_i² for rotors of
    /// efficiency e_i) to (T, [Mx, My, Mz]).
    #[inline]
    pub fn wrench(&self, s: &[F; N]) -> (F, [F; 3]) {
        let k = &self.g_scale;
        let [s1, s2, s3, s4] = first4(s, F::ZERO);
        // Every pattern's thrust row is all ones.
        let sum = ((s1 + s2) + s3) + s4;
        match self.form {
            MixerForm::Plus => (
                k[0] * sum,
                [
                    k[1] * (s4 - s2),
                    k[2] * (s1 - s3),
                    k[3] * (((s2 - s1) - s3) + s4),
                ],
            ),
            MixerForm::X => (
                k[0] * sum,
                [
                    k[1] * (((s1 - s2) - s3) + s4),
                    k[2] * (((-s1 - s2) + s3) + s4),
                    k[3] * (((s1 - s2) + s3) - s4),
                ],
            ),
            MixerForm::Dense => {
                let g = &self.g;
                (
                    k[0] * row_dot(&g[0], s),
                    [
                        k[1] * row_dot(&g[1], s),
                        k[2] * row_dot(&g[2], s),
                        k[3] * row_dot(&g[3], s),
                    ],
                )
            }
        }
    }

    /// The rotor forces f_i = b_i·ω_i² of thrust `thrust` and moment `moment` (unclipped).
    #[inline]
    pub fn forces(&self, thrust: F, moment: &[F; 3]) -> [F; N] {
        let [mx, my, mz] = *moment;
        match self.form {
            MixerForm::Plus => {
                let inv = first4(&self.inverse, [F::ZERO; 4]);
                // f1 = qT + h_y·My − y·Mz, f2 = qT − h_x·Mx + y·Mz, f3 = qT − h_y·My − y·Mz,
                // f4 = qT + h_x·Mx + y·Mz, with q, h_x, h_y, y from rotor 4's and 1's rows.
                let t = inv[0][0] * thrust;
                let a = inv[3][1] * mx;
                let b = inv[0][2] * my;
                let c = inv[3][3] * mz;
                widen([(t + b) - c, (t - a) + c, (t - b) - c, (t + a) + c])
            }
            MixerForm::X => {
                let inv = first4(&self.inverse, [F::ZERO; 4]);
                // Rotor 1's row holds +q, +h_x, −h_y, +y; the others flip the signs of the
                // pattern's columns.
                let t = inv[0][0] * thrust;
                let a = inv[0][1] * mx;
                let b = inv[0][2] * my;
                let c = inv[0][3] * mz;
                widen([
                    ((t + a) + b) + c,
                    ((t - a) + b) - c,
                    ((t - a) - b) + c,
                    ((t + a) - b) - c,
                ])
            }
            MixerForm::Dense => {
                let w = [thrust, mx, my, mz];
                self.inverse.map(|row| row_dot(&row, &w))
            }
        }
    }
}

/// Relative pivot below which a (row-normalised) G counts as singular.
const SINGULAR_PIVOT: f64 = 1e-9;

impl Mixer<f64, 4> {
    /// The paper's "plus" vehicle: arm length `arm`, lift coefficient `lift` (b) and torque
    /// coefficient `torque` (d), with the inverse in its closed form
    /// f1 = T/4 + My/(2L) − b·Mz/(4d), ... (as 0.25, 0.5/L and b/(4d)).
    pub fn plus(arm: f64, lift: f64, torque: f64) -> Result<Self, Degenerate> {
        Self::from_rotors(&plus_rotors(arm, lift, torque))
    }

    /// RotorPy's "x" vehicle (see [`x_rotors`]).
    pub fn x(arm: f64, lift: f64, torque: f64) -> Result<Self, Degenerate> {
        Self::from_rotors(&x_rotors(arm, lift, torque))
    }
}

impl<const N: usize> Mixer<f64, N> {
    /// G and its inverse (four rotors) or minimum-norm right inverse G⁺ = Gᵀ(GGᵀ)⁻¹ (five to
    /// eight).
    ///
    /// When every rotor has the same b and d, G = diag(b, b·c_x, b·c_y, d)·P with P of entries
    /// in [−1, 1] and c the largest |y_i|, |x_i|; P is inverted (P⁺ = Pᵀ(PPᵀ)⁻¹ for more than
    /// four) and the inverse written as `P⁻¹[i][0]`, `P⁻¹[i][1]/c_x`, `P⁻¹[i][2]/c_y` and
    /// `(b·P⁻¹[i][3])/d`, so that the factors cancel exactly rather than to round-off (for
    /// "plus" P⁻¹ holds 1/4 and ±1/2 exactly and the entries are those of the closed form).
    /// Otherwise G itself, each row divided by its largest entry, is inverted.
    pub fn from_rotors(rotors: &[Rotor; N]) -> Result<Self, Degenerate> {
        if !(4..=8).contains(&N) {
            return Err(Degenerate::RotorCount);
        }
        let finite = rotors.iter().all(|r| {
            r.position.iter().all(|x| x.is_finite())
                && r.lift_coefficient.is_finite()
                && r.lift_coefficient > 0.0
                && r.torque_coefficient.is_finite()
                && r.torque_coefficient > 0.0
        });
        if !finite {
            return Err(Degenerate::BadValue);
        }
        let Some(first) = rotors.first() else {
            return Err(Degenerate::RotorCount);
        };
        let (b, d) = (first.lift_coefficient, first.torque_coefficient);
        let uniform = rotors
            .iter()
            .all(|r| r.lift_coefficient == b && r.torque_coefficient == d);
        let inv_lift = rotors.map(|r| 1.0 / r.lift_coefficient);
        if uniform {
            let cx = rotors
                .iter()
                .fold(0.0f64, |m, r| m.max(r.position[1].abs()));
            let cy = rotors
                .iter()
                .fold(0.0f64, |m, r| m.max(r.position[0].abs()));
            if cx == 0.0 || cy == 0.0 {
                return Err(Degenerate::Collinear);
            }
            let p = [
                rotors.map(|_| 1.0),
                rotors.map(|r| r.position[1] / cx),
                rotors.map(|r| -r.position[0] / cy),
                rotors.map(|r| r.spin.sign()),
            ];
            let q = right_inverse(&p).ok_or_else(|| diagnose(rotors))?;
            let inverse = q.map(|row| [row[0], row[1] / cx, row[2] / cy, (b * row[3]) / d]);
            Ok(Mixer {
                g_scale: [b, b * cx, b * cy, d],
                g: p,
                inverse,
                inv_lift,
                form: MixerForm::Dense,
            }
            .tidy())
        } else {
            let g = [
                rotors.map(|r| r.lift_coefficient),
                rotors.map(|r| r.position[1] * r.lift_coefficient),
                rotors.map(|r| -r.position[0] * r.lift_coefficient),
                rotors.map(|r| r.spin.sign() * r.torque_coefficient),
            ];
            // Rows normalised for the singularity test (their scales differ by decades).
            let scale = g.map(|row| row.iter().fold(0.0f64, |m, x| m.max(x.abs())));
            if scale.contains(&0.0) {
                return Err(diagnose(rotors));
            }
            let mut n = g;
            for (row, s) in n.iter_mut().zip(scale) {
                for x in row.iter_mut() {
                    *x /= s;
                }
            }
            let mut inverse = right_inverse(&n).ok_or_else(|| diagnose(rotors))?;
            for (row, rotor) in inverse.iter_mut().zip(rotors) {
                for (x, s) in row.iter_mut().zip(scale) {
                    *x = rotor.lift_coefficient * (*x / s);
                }
            }
            Ok(Mixer {
                g_scale: [1.0; 4],
                g,
                inverse,
                inv_lift,
                form: MixerForm::Dense,
            }
            .tidy())
        }
    }

    /// The same mixer with every zero entry +0 (elimination can leave −0, which reads oddly in
    /// generated code and means the same). Its [`MixerForm`] is then the first whose pattern `g` and `inverse` match exactly.
    fn tidy(mut self) -> Self {
        let g = self.g.iter_mut().flat_map(|row| row.iter_mut());
        let inverse = self.inverse.iter_mut().flat_map(|row| row.iter_mut());
        for x in g.chain(inverse) {
            if *x == 0.0 {
                *x = 0.0;
            }
        }
        self.form = if self.matches(&PLUS_PATTERN) {
            MixerForm::Plus
        } else if self.matches(&X_PATTERN) {
            MixerForm::X
        } else {
            MixerForm::Dense
        };
        self
    }

    /// Whether `g` is `pattern` entry for entry and `inverse[i][r]` is `pattern[r][i]` times
    /// one magnitude a column (exactly; a NaN matches nothing).
    fn matches(&self, pattern: &[[f64; 4]; 4]) -> bool {
        let same = self.g.iter().zip(pattern).all(|(a, b)| a[..] == b[..]);
        if N != 4 || !same {
            return false;
        }
        (0..4).all(|r| {
            let column = self
                .inverse
                .map(|row| row.get(r).copied().unwrap_or(f64::NAN));
            let sign = pattern.get(r).copied().unwrap_or([f64::NAN; 4]);
            let size = column.iter().fold(0.0f64, |m, x| m.max(x.abs()));
            size > 0.0 && column.iter().zip(sign).all(|(&x, s)| x == s * size)
        })
    }

    /// G as one matrix (rows T, Mx, My, Mz; columns ω_i²).
    pub fn forward_matrix(&self) -> [[f64; N]; 4] {
        let mut out = self.g;
        for (row, s) in out.iter_mut().zip(self.g_scale) {
            for x in row.iter_mut() {
                *x *= s;
            }
        }
        out
    }

    /// The same mixer in `G`, each value rounded to nearest.
    pub fn cast<G: Real>(&self) -> Mixer<G, N> {
        let c = G::from_f64;
        Mixer {
            g_scale: self.g_scale.map(c),
            g: self.g.map(|r| r.map(c)),
            inverse: self.inverse.map(|r| r.map(c)),
            inv_lift: self.inv_lift.map(c),
            form: self.form,
        }
    }
}

/// G's rows (each divided by its factor) for [`plus_rotors`].
const PLUS_PATTERN: [[f64; 4]; 4] = [
    [1.0, 1.0, 1.0, 1.0],
    [0.0, -1.0, 0.0, 1.0],
    [1.0, 0.0, -1.0, 0.0],
    [-1.0, 1.0, -1.0, 1.0],
];

/// G's rows (each divided by its factor) for [`x_rotors`].
const X_PATTERN: [[f64; 4]; 4] = [
    [1.0, 1.0, 1.0, 1.0],
    [1.0, -1.0, -1.0, 1.0],
    [-1.0, -1.0, 1.0, 1.0],
    [1.0, -1.0, 1.0, -1.0],
];

/// Why the rotors have no inverse: the first of the named causes that applies.
fn diagnose(rotors: &[Rotor]) -> Degenerate {
    let Some(first) = rotors.first() else {
        return Degenerate::RotorCount;
    };
    let ratio = |r: &Rotor| r.spin.sign() * r.torque_coefficient / r.lift_coefficient;
    let k = ratio(first);
    if rotors
        .iter()
        .all(|r| (ratio(r) - k).abs() <= 1e-9 * k.abs())
    {
        return Degenerate::SameSpin;
    }
    // Collinear: every (p_i − p_0) parallel to one direction.
    let [x0, y0] = first.position;
    let span = rotors.iter().fold(0.0f64, |m, r| {
        m.max((r.position[0] - x0).abs())
            .max((r.position[1] - y0).abs())
    });
    let collinear = rotors.iter().all(|a| {
        rotors.iter().all(|c| {
            let (ax, ay) = (a.position[0] - x0, a.position[1] - y0);
            let (cx, cy) = (c.position[0] - x0, c.position[1] - y0);
            (ax * cy - ay * cx).abs() <= 1e-9 * span * span
        })
    });
    if collinear {
        Degenerate::Collinear
    } else {
        Degenerate::Singular
    }
}

/// The right inverse X (N × 4, P·X = I) of a 4 × N matrix whose rows have largest entry
/// about 1: P⁻¹ for N = 4, else the least-norm one Pᵀ(PPᵀ)⁻¹; `None` when P (or PPᵀ) is
/// singular to [`SINGULAR_PIVOT`].
fn right_inverse<const N: usize>(p: &[[f64; N]; 4]) -> Option<[[f64; 4]; N]> {
    if N == 4 {
        let mut square = [[0.0; 4]; 4];
        for (row, src) in square.iter_mut().zip(p) {
            for (x, &y) in row.iter_mut().zip(src) {
                *x = y;
            }
        }
        let q = invert(&square)?;
        let mut out = [[0.0; 4]; N];
        for (row, src) in out.iter_mut().zip(q) {
            *row = src;
        }
        return Some(out);
    }
    // PPᵀ (4 × 4), its inverse, then Pᵀ·(PPᵀ)⁻¹, each sum in rotor (or row) order.
    let ppt = p.map(|a| p.map(|b| a.iter().zip(&b).fold(0.0, |s, (x, y)| s + x * y)));
    let m = invert(&ppt)?;
    let mut out = [[0.0; 4]; N];
    for (i, row) in out.iter_mut().enumerate() {
        for (x, m_col) in row.iter_mut().zip(0..4) {
            *x = p.iter().zip(&m).fold(0.0, |s, (p_k, m_k)| {
                s + p_k.get(i).copied().unwrap_or(0.0) * m_k.get(m_col).copied().unwrap_or(0.0)
            });
        }
    }
    Some(out)
}

/// The inverse of a 4 × 4 matrix whose rows have largest entry about 1 (Gauss–Jordan with
/// partial pivoting), or `None` when a pivot falls below [`SINGULAR_PIVOT`].
// Row and column counters in 0..4 on 4 × 4 arrays: every index is in bounds.
#[allow(clippy::indexing_slicing, clippy::needless_range_loop)]
fn invert(m: &[[f64; 4]; 4]) -> Option<[[f64; 4]; 4]> {
    let mut a = *m;
    let mut inv = [[0.0; 4]; 4];
    for (i, row) in inv.iter_mut().enumerate() {
        row[i] = 1.0;
    }
    for col in 0..4 {
        let mut pivot = col;
        for r in col + 1..4 {
            if a[r][col].abs() > a[pivot][col].abs() {
                pivot = r;
            }
        }
        let size = a[pivot][col].abs();
        if size.is_nan() || size < SINGULAR_PIVOT {
            return None;
        }
        a.swap(col, pivot);
        inv.swap(col, pivot);
        let p = a[col][col];
        for k in 0..4 {
            a[col][k] /= p;
            inv[col][k] /= p;
        }
        for r in 0..4 {
            if r == col {
                continue;
            }
            let f = a[r][col];
            if f == 0.0 {
                continue;
            }
            for k in 0..4 {
                a[r][k] -= f * a[col][k];
                inv[r][k] -= f * inv[col][k];
            }
        }
    }
    Some(inv)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plus_inverse_is_the_closed_form_bit_for_bit() {
        let (l, b, d) = (0.5, 3.0e-6, 1.0e-7);
        let m = Mixer::plus(l, b, d).unwrap();
        let h = 0.5 / l;
        let y = b / (4.0 * d);
        let expect = [
            [0.25, 0.0, h, -y],
            [0.25, -h, 0.0, y],
            [0.25, 0.0, -h, -y],
            [0.25, h, 0.0, y],
        ];
        for (row, e) in m.inverse.iter().zip(expect) {
            for (a, e) in row.iter().zip(e) {
                assert!(
                    a.to_bits() == e.to_bits() || (*a == 0.0 && e == 0.0),
                    "{a} vs {e}"
                );
            }
        }
        assert_eq!(m.g_scale, [b, b * l, b * l, d]);
        assert_eq!(m.g[1], [0.0, -1.0, 0.0, 1.0]);
        assert_eq!(m.g[2], [1.0, 0.0, -1.0, 0.0]);
        assert_eq!(m.g[3], [-1.0, 1.0, -1.0, 1.0]);
    }

    /// The mixer with its form forgotten: the dense sums over the nonzero entries.
    fn dense(m: &Mixer) -> Mixer {
        Mixer {
            form: MixerForm::Dense,
            ..*m
        }
    }

    #[test]
    fn closed_forms_give_the_dense_sums_bit_for_bit() {
        let (l, b, d) = (0.17, 5.57e-6, 1.36e-7);
        let plus = Mixer::plus(l, b, d).unwrap();
        let x = Mixer::x(l, b, d).unwrap();
        assert_eq!(plus.form, MixerForm::Plus);
        assert_eq!(x.form, MixerForm::X);
        // A plus whose rotors are listed in another order has none of the patterns.
        let mut shuffled = plus_rotors(l, b, d);
        shuffled.swap(0, 1);
        assert_eq!(
            Mixer::from_rotors(&shuffled).unwrap().form,
            MixerForm::Dense
        );
        // Rotors of different coefficients neither.
        let mut uneven = x_rotors(l, b, d);
        uneven[0].lift_coefficient *= 1.1;
        assert_eq!(Mixer::from_rotors(&uneven).unwrap().form, MixerForm::Dense);
        // A small deterministic generator (xorshift) for wrenches and rotor speeds of
        // either sign and several decades.
        let mut state = 0x9e37_79b9_7f4a_7c15u64;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            let unit = (state >> 11) as f64 / (1u64 << 53) as f64;
            (unit - 0.3) * 10f64.powi((state % 7) as i32 - 3)
        };
        for m in [plus, x] {
            let reference = dense(&m);
            for _ in 0..2000 {
                let (t, w) = (next().abs() * 10.0, [next(), next(), next()]);
                let s = [next().abs(), next().abs(), next().abs(), next().abs()].map(|v| v * 1e6);
                let bits = |f: [f64; 4]| f.map(f64::to_bits);
                assert_eq!(bits(m.forces(t, &w)), bits(reference.forces(t, &w)));
                let ((ta, ma), (tb, mb)) = (m.wrench(&s), reference.wrench(&s));
                assert_eq!(ta.to_bits(), tb.to_bits());
                assert_eq!(ma.map(f64::to_bits), mb.map(f64::to_bits));
            }
        }
    }

    #[test]
    fn degenerate_geometries_say_why() {
        let mut same = x_rotors(0.2, 1e-6, 1e-8);
        for r in same.iter_mut() {
            r.spin = Spin::Cw;
        }
        assert_eq!(Mixer::from_rotors(&same), Err(Degenerate::SameSpin));
        let mut line = plus_rotors(0.2, 1e-6, 1e-8);
        for r in line.iter_mut() {
            r.position[1] = 0.0;
        }
        assert_eq!(Mixer::from_rotors(&line), Err(Degenerate::Collinear));
        let mut twins = x_rotors(0.2, 1e-6, 1e-8);
        twins[2] = twins[0];
        assert_eq!(Mixer::from_rotors(&twins), Err(Degenerate::Singular));
    }
}
