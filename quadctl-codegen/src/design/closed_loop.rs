//! The whole sampled loop around hover: both MPC laws, the inversion, the attitude command,
//! allocation, the rotor lag and the rigid body, against a truth mass the model does not know
//! and a measurement delay.
//!
//! # The model
//! Linearised at level hover (η = 0, ω = 0, v = 0, total thrust T₀ = m_t·g for a truth mass
//! m_t) the vehicle is, with the model's k_d, J and the rotor time constant τ:
//!
//! ```text
//! ṗ = v      v̇ = g·(θ, −φ, 0) + (0, 0, δT/m_t) − (k_d/m_t)·v
//! η̇ = ω      ω̇ = J⁻¹·δM        Ẇ = (W_c − W)/τ,  W = (δT, δM)
//! ```
//!
//! (rotor speeds lag with one τ each and W = G·(b·w²) is linear in them, so the wrench lags
//! with that τ too). It is discretised exactly (ZOH) at T_s. The controller, per sample, from
//! the measurement y = (p, v, η, ω) taken `delay` samples ago:
//!
//! ```text
//! Δu_t = −X_t·(p, v) − U_t·u_t(k−1)             u_t = u_mpc,t − d̂_t
//! F = m·u_t + k_d·v   η_c = (−F_y, F_x, 0)/T₀   T_c = F_z
//! Δu_r = −X_r·(η, ω) − U_r·u_r(k−1) + G_r·η_c   u_r = u_mpc,r − d̂_r    M_c = J·u_r
//! ```
//!
//! with X, U, G the design's unconstrained first-move gains (a bounded MPC is this law away
//! from its bounds) and m the model mass. This is the Core's pipeline (attitude command,
//! projection thrust, moment, allocation) to first order: at hover every product of two
//! deviations drops, so the translational loop gain is m/m_t of nominal.
//!
//! # What is exact and what is approximate
//! - **MPC alone** (no observer): the sampled loop above is linear; its spectral radius, the
//!   interval of stable truth masses and the delay margin are exact for the linearisation (up
//!   to the plant's integration: the simulator's RK4 at 1 ms against the exact ZOH here).
//! - **Observers**: σ enters through sgn σ and |σ|^½·sgn σ. Each is replaced by its describing
//!   function at an amplitude A of σ (sgn: 4/(πA); |·|^½·sgn: c/√A, c = (2/π)∫₀^π sin^{3/2}),
//!   the quasi-linear loop is built with those gains, and a limit cycle is predicted where it
//!   has an eigenvalue on the unit circle (harmonic balance), stable when larger amplitudes
//!   decay (ρ falls below 1 as A grows). The ASTSMDO gain settles where the adaptation's mean
//!   rate is zero: for a sinusoidal σ that is at A = √2·μ (|σ| > μ for half the period), so
//!   α1 is sought that puts the limit cycle there, within [α_m, α1_max]. The amplitude, the
//!   frequency and the rotor ripple they imply are approximate: the describing function
//!   assumes σ nearly sinusoidal, which sampling at T_s and the super-twisting integral only
//!   roughly give. Only explicit Euler at one substep is modelled.
//! - At hover the design's per-axis laws make the loop split exactly into four independent
//!   groups: x with pitch, y with roll, z (thrust) and yaw. The spectral radius and the
//!   harmonic balance run per group.

use nalgebra::{Complex, DMatrix, DVector};
use quadctl_spec::{ObserverInput, ObserverKind, Spec};

use super::authority::Authority;
use super::stability::eigenvalues;
use super::{c2d, Design, SubsystemDesign};

/// Slack on the spectral radius: ρ ≤ 1 + this counts as stable (an eigenvalue exactly 1 is
/// an integrator the loop holds, e.g. an observer's at zero gain).
pub const RHO_TOLERANCE: f64 = 1e-9;

/// Largest delay the delay margin searches, samples.
pub const MAX_DELAY: usize = 20;

/// The truth masses searched for the stable interval: this factor below and above the model
/// mass (and the certified range, when it reaches further).
pub const MASS_SEARCH_FACTOR: f64 = 4.0;

/// Resolution of the stable interval's ends, kg.
pub const MASS_RESOLUTION: f64 = 1e-3;

/// (2/π)·∫₀^π sin^{3/2}(t) dt: the describing function of |σ|^½·sgn σ is this over √A.
pub const DF_SQRT: f64 = 1.112_835_788_898_764_3;

/// The analysis' inputs a controller spec cannot know.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoopInputs {
    /// Rotor time constant τ, s.
    pub rotor_time_constant: f64,
    /// The truth masses to certify, kg.
    pub mass_range: [f64; 2],
    /// The measurement delay to certify at, samples.
    pub delay: usize,
}

impl LoopInputs {
    /// The spec's `[analysis]` inputs.
    pub fn from_spec(spec: &Spec) -> Self {
        LoopInputs {
            rotor_time_constant: spec.analysis.rotor_time_constant,
            mass_range: spec.analysis.mass,
            delay: spec.analysis.delay,
        }
    }
}

/// How one observer channel enters the quasi-linear loop: its describing-function gains.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Channel {
    /// No observer: d̂ = 0.
    Off,
    /// SMDO: injection k·σ, and d̂ the injection low-passed with factor `kf` per sample.
    Smdo {
        /// Gain of the injection on σ (α·4/(πA)).
        k: f64,
        /// The output filter's factor T_s/(τ_f + T_s) (1 without filter).
        kf: f64,
    },
    /// Super-twisting: injection d̂ + k1·σ, d̂ += T_s·k2·σ.
    SuperTwisting {
        /// Gain of α1·|σ|^½·sgn σ on σ.
        k1: f64,
        /// Gain of α2·sgn σ on σ.
        k2: f64,
    },
}

/// One of the four groups the hover loop splits into.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Group {
    /// Its name (`x`, `y`, `z`, `yaw`).
    pub name: &'static str,
    /// The translational axis in it, if any.
    pub translation: Option<usize>,
    /// The rotational axis in it, if any.
    pub rotation: Option<usize>,
}

/// The four groups: x with pitch, y with roll, z, yaw.
pub const GROUPS: [Group; 4] = [
    Group {
        name: "x",
        translation: Some(0),
        rotation: Some(1),
    },
    Group {
        name: "y",
        translation: Some(1),
        rotation: Some(0),
    },
    Group {
        name: "z",
        translation: Some(2),
        rotation: None,
    },
    Group {
        name: "yaw",
        translation: None,
        rotation: Some(2),
    },
];

// State layout of the full loop: plant (p, v, η, ω, W), the held u_mpc of both laws, six
// observer channels of four states (ẑ, ẑ̇, integral, filtered output), then the delay line.
const P: usize = 0;
const V: usize = 3;
const ETA: usize = 6;
const OMEGA: usize = 9;
const W: usize = 12;
const PLANT: usize = 16;
const UT: usize = 16;
const UR: usize = 19;
const OBS: usize = 22;
const OBS_STATES: usize = 4;
const BUF: usize = OBS + 6 * OBS_STATES;
const MEAS: usize = 12;

/// The first-move gains of one law: Δu = −X·x − U·u(k−1) + G·s for a held set-point s.
#[derive(Debug, Clone, PartialEq)]
struct LawGains {
    x: DMatrix<f64>,
    u: DMatrix<f64>,
    g: DMatrix<f64>,
}

impl LawGains {
    fn of(sub: &SubsystemDesign) -> Self {
        let zero = [[0.0; 3]];
        let mut x = DMatrix::zeros(3, 6);
        let mut u = DMatrix::zeros(3, 3);
        let mut g = DMatrix::zeros(3, 3);
        for j in 0..6 {
            let mut e = [0.0; 6];
            e[j] = 1.0;
            let d = sub.first_move(&e, &[0.0; 3], &zero);
            for i in 0..3 {
                x[(i, j)] = -d[i];
            }
        }
        for j in 0..3 {
            let mut e = [0.0; 3];
            e[j] = 1.0;
            let d = sub.first_move(&[0.0; 6], &e, &zero);
            let s = sub.first_move(&[0.0; 6], &[0.0; 3], &[e]);
            for i in 0..3 {
                u[(i, j)] = -d[i];
                g[(i, j)] = s[i];
            }
        }
        LawGains { x, u, g }
    }

    fn apply(&self, x: &[f64], u_prev: &[f64], s: &[f64; 3]) -> [f64; 3] {
        let mut du = [0.0; 3];
        for (i, d) in du.iter_mut().enumerate() {
            let mut acc = 0.0;
            for (j, xj) in x.iter().enumerate() {
                acc -= self.x[(i, j)] * xj;
            }
            for (j, uj) in u_prev.iter().enumerate() {
                acc -= self.u[(i, j)] * uj;
            }
            for (j, sj) in s.iter().enumerate() {
                acc += self.g[(i, j)] * sj;
            }
            *d = acc;
        }
        du
    }
}

/// One sample of the linearised controller (see `HoverLoop::control`).
struct Control {
    /// u_mpc of both laws after this sample's moves.
    u_mpc_t: [f64; 3],
    u_mpc_r: [f64; 3],
    /// u_r = u_mpc,r − d̂_r, what the rotational observer integrates.
    u_r: [f64; 3],
    /// The wrench command (T, M).
    wrench: [f64; 4],
    /// What the translational observer integrates (`observer.input`).
    obs_t: [f64; 3],
}

/// The hover loop of one design: everything but the truth mass, the delay and the observer
/// channels, which each evaluation chooses.
#[derive(Debug, Clone)]
pub struct HoverLoop {
    translation: LawGains,
    rotation: LawGains,
    /// Translational and rotational nominal (A, B) and gains, for the bandwidths.
    nominal: [(DMatrix<f64>, DMatrix<f64>); 2],
    ts: f64,
    mass: f64,
    inertia: [f64; 3],
    drag: f64,
    gravity: f64,
    tau: f64,
    realized: bool,
    /// The allocation diag(b)·G⁻¹: rotor forces of a wrench (T, Mx, My, Mz), as the
    /// controller applies it.
    allocation: quadctl_runtime::Mixer,
}

impl HoverLoop {
    /// The loop of `design` with rotor time constant `tau` (s).
    pub fn new(design: &Design, tau: f64) -> Self {
        let v = &design.spec.vehicle;
        HoverLoop {
            translation: LawGains::of(&design.translation),
            rotation: LawGains::of(&design.rotation),
            nominal: [
                (design.translation.a.clone(), design.translation.b.clone()),
                (design.rotation.a.clone(), design.rotation.b.clone()),
            ],
            ts: design.spec.sample_time,
            mass: v.mass,
            inertia: v.inertia,
            drag: v.drag,
            gravity: v.gravity,
            tau,
            realized: design.spec.observer.input == ObserverInput::Realized,
            allocation: design.spec.core_params().vehicle.mixer,
        }
    }

    /// The plant's exact ZOH discretisation at T_s for truth mass `mt`: (A_d, B_d) over the
    /// 16 states (p, v, η, ω, W) and the 4 wrench commands.
    fn plant(&self, mt: f64) -> Option<(DMatrix<f64>, DMatrix<f64>)> {
        let mut a = DMatrix::zeros(PLANT, PLANT);
        let mut b = DMatrix::zeros(PLANT, 4);
        let g = self.gravity;
        for i in 0..3 {
            a[(P + i, V + i)] = 1.0;
            a[(V + i, V + i)] = -self.drag / mt;
            a[(ETA + i, OMEGA + i)] = 1.0;
            a[(OMEGA + i, W + 1 + i)] = 1.0 / self.inertia[i];
        }
        a[(V, ETA + 1)] = g;
        a[(V + 1, ETA)] = -g;
        a[(V + 2, W)] = 1.0 / mt;
        for i in 0..4 {
            a[(W + i, W + i)] = -1.0 / self.tau;
            b[(W + i, i)] = 1.0 / self.tau;
        }
        c2d::zoh(&a, &b, self.ts)
    }

    /// Number of states of the full loop with `delay` samples of delay.
    pub fn states(delay: usize) -> usize {
        BUF + MEAS * delay
    }

    /// The full sampled loop's matrix: s(k+1) = M·s(k), for truth mass `mt`, `delay` samples
    /// and the observer channels (translation x, y, z, then rotation roll, pitch, yaw).
    /// `None` when the mass or the rotor constant make the discretisation fail.
    pub fn matrix(&self, mt: f64, delay: usize, channels: &[Channel; 6]) -> Option<DMatrix<f64>> {
        if !(mt.is_finite() && mt > 0.0 && self.tau.is_finite() && self.tau > 0.0) {
            return None;
        }
        let (ad, bd) = self.plant(mt)?;
        let n = Self::states(delay);
        let mut m = DMatrix::zeros(n, n);
        let mut s = vec![0.0; n];
        let mut next = vec![0.0; n];
        for j in 0..n {
            s.iter_mut().for_each(|v| *v = 0.0);
            s[j] = 1.0;
            self.step(mt, delay, channels, &ad, &bd, &s, &mut next);
            m.column_mut(j).copy_from_slice(&next);
        }
        Some(m)
    }

    /// One sample of the linear loop (the map whose matrix [`HoverLoop::matrix`] returns).
    #[allow(clippy::too_many_arguments)]
    fn step(
        &self,
        mt: f64,
        delay: usize,
        channels: &[Channel; 6],
        ad: &DMatrix<f64>,
        bd: &DMatrix<f64>,
        s: &[f64],
        next: &mut [f64],
    ) {
        let h = self.ts;
        let t0 = mt * self.gravity;
        let y: &[f64] = if delay == 0 {
            &s[..MEAS]
        } else {
            &s[BUF + MEAS * (delay - 1)..BUF + MEAS * delay]
        };
        // Observers: σ and d̂ per channel.
        let mut sigma = [0.0; 6];
        let mut d_hat = [0.0; 6];
        let mut filt = [0.0; 6];
        for c in 0..6 {
            let o = OBS + OBS_STATES * c;
            let (z, zd) = if c < 3 {
                (y[P + c], y[V + c])
            } else {
                (y[ETA + c - 3], y[OMEGA + c - 3])
            };
            sigma[c] = (z - s[o]) + (zd - s[o + 1]);
            match channels[c] {
                Channel::Off => {}
                Channel::Smdo { k, kf } => {
                    filt[c] = s[o + 3] + kf * (k * sigma[c] - s[o + 3]);
                    d_hat[c] = filt[c];
                }
                Channel::SuperTwisting { .. } => d_hat[c] = s[o + 2],
            }
        }
        let (d_t, d_r) = (
            [d_hat[0], d_hat[1], d_hat[2]],
            [d_hat[3], d_hat[4], d_hat[5]],
        );
        let ctl = self.control(t0, y, &s[UT..UT + 3], &s[UR..UR + 3], &d_t, &d_r);
        let (wc, a_t, u_r) = (ctl.wrench, ctl.obs_t, ctl.u_r);
        // Plant.
        next.iter_mut().for_each(|v| *v = 0.0);
        for i in 0..PLANT {
            let mut acc = 0.0;
            for j in 0..PLANT {
                acc += ad[(i, j)] * s[j];
            }
            for (j, w) in wc.iter().enumerate() {
                acc += bd[(i, j)] * w;
            }
            next[i] = acc;
        }
        next[UT..UT + 3].copy_from_slice(&ctl.u_mpc_t);
        next[UR..UR + 3].copy_from_slice(&ctl.u_mpc_r);
        for c in 0..6 {
            let o = OBS + OBS_STATES * c;
            let a = if c < 3 { a_t[c] } else { u_r[c - 3] };
            let w = match channels[c] {
                Channel::Off => continue,
                Channel::Smdo { k, .. } => k * sigma[c],
                Channel::SuperTwisting { k1, .. } => s[o + 2] + k1 * sigma[c],
            };
            next[o] = s[o] + h * s[o + 1];
            next[o + 1] = s[o + 1] + h * (a + w);
            match channels[c] {
                Channel::SuperTwisting { k2, .. } => next[o + 2] = s[o + 2] + h * k2 * sigma[c],
                Channel::Smdo { .. } => next[o + 3] = filt[c],
                Channel::Off => {}
            }
        }
        // Delay line: the newest slot takes this sample's plant output.
        if delay > 0 {
            next[BUF..BUF + MEAS].copy_from_slice(&s[..MEAS]);
            for slot in 1..delay {
                let (from, to) = (BUF + MEAS * (slot - 1), BUF + MEAS * slot);
                next[to..to + MEAS].copy_from_slice(&s[from..from + MEAS]);
            }
        }
    }

    /// One sample of the linearised controller from the measurement `y` (p, v, η, ω), the held
    /// u_mpc of both laws and the observers' d̂: both laws, the inversion, the moment, and what
    /// the observers integrate. [`HoverLoop::matrix`] and [`HoverLoop::simulate`] share it.
    fn control(
        &self,
        t0: f64,
        y: &[f64],
        u_t_prev: &[f64],
        u_r_prev: &[f64],
        d_t: &[f64; 3],
        d_r: &[f64; 3],
    ) -> Control {
        let du_t = self.translation.apply(&y[P..P + 6], u_t_prev, &[0.0; 3]);
        let mut u_mpc_t = [0.0; 3];
        let mut u_t = [0.0; 3];
        let mut force = [0.0; 3];
        for i in 0..3 {
            u_mpc_t[i] = u_t_prev[i] + du_t[i];
            u_t[i] = u_mpc_t[i] - d_t[i];
            force[i] = self.mass * u_t[i] + self.drag * y[V + i];
        }
        let eta_c = [-force[1] / t0, force[0] / t0, 0.0];
        let thrust = force[2];
        let x_r = [
            y[ETA],
            y[ETA + 1],
            y[ETA + 2],
            y[OMEGA],
            y[OMEGA + 1],
            y[OMEGA + 2],
        ];
        let du_r = self.rotation.apply(&x_r, u_r_prev, &eta_c);
        let mut u_mpc_r = [0.0; 3];
        let mut u_r = [0.0; 3];
        for i in 0..3 {
            u_mpc_r[i] = u_r_prev[i] + du_r[i];
            u_r[i] = u_mpc_r[i] - d_r[i];
        }
        let obs_t = if self.realized {
            let k = t0 / self.mass;
            [
                k * y[ETA + 1] - self.drag / self.mass * y[V],
                -k * y[ETA] - self.drag / self.mass * y[V + 1],
                thrust / self.mass - self.drag / self.mass * y[V + 2],
            ]
        } else {
            u_t
        };
        Control {
            u_mpc_t,
            u_mpc_r,
            u_r,
            wrench: [
                thrust,
                self.inertia[0] * u_r[0],
                self.inertia[1] * u_r[1],
                self.inertia[2] * u_r[2],
            ],
            obs_t,
        }
    }

    /// The state indices of one group (closed under the loop: both designs are per axis).
    pub fn group_states(group: &Group, delay: usize) -> Vec<usize> {
        let mut meas = Vec::new();
        if let Some(a) = group.translation {
            meas.extend([P + a, V + a]);
        }
        if let Some(r) = group.rotation {
            meas.extend([ETA + r, OMEGA + r]);
        }
        let mut idx = meas.clone();
        idx.push(match group.rotation {
            Some(r) => W + 1 + r,
            None => W,
        });
        if let Some(a) = group.translation {
            idx.push(UT + a);
            idx.extend((0..OBS_STATES).map(|k| OBS + OBS_STATES * a + k));
        }
        if let Some(r) = group.rotation {
            idx.push(UR + r);
            idx.extend((0..OBS_STATES).map(|k| OBS + OBS_STATES * (3 + r) + k));
        }
        for slot in 0..delay {
            idx.extend(meas.iter().map(|&i| BUF + MEAS * slot + i));
        }
        idx
    }

    /// The spectral radius of the loop for `mt`, `delay` and `channels`, over the four groups
    /// (∞ when it cannot be computed).
    pub fn spectral_radius(&self, mt: f64, delay: usize, channels: &[Channel; 6]) -> f64 {
        let Some(m) = self.matrix(mt, delay, channels) else {
            return f64::INFINITY;
        };
        GROUPS
            .iter()
            .map(|g| radius(&submatrix(&m, &Self::group_states(g, delay))))
            .fold(0.0, f64::max)
    }

    /// The spectral radius with no observer (the exact linear figure).
    pub fn mpc_radius(&self, mt: f64, delay: usize) -> f64 {
        self.spectral_radius(mt, delay, &[Channel::Off; 6])
    }

    /// The stable interval of truth masses with no observer at `delay`: the one containing the
    /// model mass, or else the one nearest to it, searched over `range` (kg). Its ends are
    /// `None` where the search range ends inside it; `None` when no mass in `range` is stable.
    pub fn stable_mass(&self, delay: usize, range: [f64; 2]) -> Option<[Option<f64>; 2]> {
        const POINTS: usize = 160;
        let (lo, hi) = (range[0].ln(), range[1].ln());
        let masses: Vec<f64> = (0..=POINTS)
            .map(|i| (lo + (hi - lo) * i as f64 / POINTS as f64).exp())
            .collect();
        let stable: Vec<bool> = masses
            .iter()
            .map(|&m| self.mpc_radius(m, delay) <= 1.0 + RHO_TOLERANCE)
            .collect();
        // Runs of stable grid points; pick the one containing or nearest the model mass.
        let mut runs: Vec<(usize, usize)> = Vec::new();
        let mut i = 0;
        while i < masses.len() {
            if stable[i] {
                let start = i;
                while i + 1 < masses.len() && stable[i + 1] {
                    i += 1;
                }
                runs.push((start, i));
            }
            i += 1;
        }
        let distance = |&(a, b): &(usize, usize)| {
            if masses[a] <= self.mass && self.mass <= masses[b] {
                0.0
            } else {
                (masses[a].ln() - self.mass.ln())
                    .abs()
                    .min((masses[b].ln() - self.mass.ln()).abs())
            }
        };
        let &(a, b) = runs
            .iter()
            .min_by(|x, y| distance(x).total_cmp(&distance(y)))?;
        let is_stable = |m: f64| self.mpc_radius(m, delay) <= 1.0 + RHO_TOLERANCE;
        let lower = (a > 0).then(|| bisect(masses[a - 1], masses[a], &is_stable));
        let upper = (b + 1 < masses.len()).then(|| bisect(masses[b + 1], masses[b], &is_stable));
        Some([lower, upper])
    }

    /// The largest delay d ≤ [`MAX_DELAY`] such that every delay 0..=d keeps the loop with no
    /// observer stable at `mt`; −1 when it is unstable without delay.
    pub fn delay_margin(&self, mt: f64) -> i64 {
        let mut margin = -1;
        for d in 0..=MAX_DELAY {
            if self.mpc_radius(mt, d) <= 1.0 + RHO_TOLERANCE {
                margin = d as i64;
            } else {
                break;
            }
        }
        margin
    }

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

/// Bisect between an unstable mass and a stable one to [`MASS_RESOLUTION`]; returns the
/// stable side.
fn bisect(mut bad: f64, mut good: f64, is_stable: &dyn Fn(f64) -> bool) -> f64 {
    while (good - bad).abs() > MASS_RESOLUTION {
        let mid = 0.5 * (good + bad);
        if is_stable(mid) {
            good = mid;
        } else {
            bad = mid;
        }
    }
    good
}

/// The rows and columns `idx` of `m`.
fn submatrix(m: &DMatrix<f64>, idx: &[usize]) -> DMatrix<f64> {
    DMatrix::from_fn(idx.len(), idx.len(), |i, j| m[(idx[i], idx[j])])
}

/// The largest eigenvalue modulus (∞ when it cannot be computed). States that nothing reads
/// (a zero column) or that are always zero (a zero row) only add eigenvalues 0; they are
/// dropped first, which keeps the Schur iteration on the part that matters.
fn radius(m: &DMatrix<f64>) -> f64 {
    let mut keep: Vec<usize> = (0..m.nrows()).collect();
    loop {
        let before = keep.len();
        let live = |i: usize, keep: &[usize]| {
            keep.iter().any(|&j| m[(i, j)] != 0.0) && keep.iter().any(|&j| m[(j, i)] != 0.0)
        };
        keep = keep.iter().copied().filter(|&i| live(i, &keep)).collect();
        if keep.len() == before {
            break;
        }
    }
    if keep.is_empty() {
        return 0.0;
    }
    eigenvalues(&submatrix(m, &keep)).map_or(f64::INFINITY, |e| {
        e.iter().map(|&(re, im)| re.hypot(im)).fold(0.0, f64::max)
    })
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
    let cl = super::stability::closed_loop_matrix(a, b, &law.x, &law.u)?;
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

/// Length of the observer simulation, s.
pub const SIMULATION_TIME: f64 = 60.0;
/// The simulation is scored from this time on, s (the start's transient excluded).
pub const SIMULATION_SCORED_FROM: f64 = 30.0;

/// What the sampled simulation of the linearised loop with the runtime's own observers shows
/// in its steady state.
#[derive(Debug, Clone, PartialEq)]
pub struct ObserverSimulation {
    /// The simulated loop left the linear range (a state beyond 1e3) or stopped being finite.
    pub diverged: bool,
    /// Rotor thrust ripple of the worst rotor: RMS of its force minus the centred 1 s mean, N.
    pub ripple: f64,
    /// Dominant frequency of that rotor's ripple (from its zero crossings), Hz.
    pub frequency: f64,
    /// Largest |σ| per channel (translation x, y, z, rotation roll, pitch, yaw).
    pub sigma: [f64; 6],
    /// Mean α1 per channel (ASTSMDO; the fixed α1 otherwise).
    pub alpha1: [f64; 6],
}

impl HoverLoop {
    /// Simulate the sampled loop at truth mass `mt` with `delay` samples, the vehicle and the
    /// laws linearised as in [`HoverLoop::matrix`] but the observers the runtime's own
    /// ([`quadctl_runtime::Observer`], every kind, discretisation and substep count), from a
    /// 5 cm, 0.02 rad offset, for [`SIMULATION_TIME`] s; scored from
    /// [`SIMULATION_SCORED_FROM`] s. `None` when the discretisation fails.
    pub fn simulate(
        &self,
        spec: &Spec,
        kind: ObserverKind,
        mt: f64,
        delay: usize,
    ) -> Option<ObserverSimulation> {
        use quadctl_runtime::Observer;
        let (ad, bd) = self.plant(mt)?;
        let mut params = spec.core_params().observer;
        params.kind = kind;
        let h = self.ts;
        let mut obs_t = Observer::new(&params, h);
        let mut obs_r = Observer::new(&params, h);
        let t0 = mt * self.gravity;
        let mut x = DVector::<f64>::zeros(PLANT);
        x[P] = 0.05;
        x[P + 1] = -0.05;
        x[P + 2] = 0.05;
        x[ETA + 2] = 0.02;
        let mut line: std::collections::VecDeque<[f64; MEAS]> =
            std::collections::VecDeque::with_capacity(delay + 1);
        let (mut u_t_prev, mut u_r_prev) = ([0.0; 3], [0.0; 3]);
        let steps = (SIMULATION_TIME / h).round() as usize;
        let scored = (SIMULATION_SCORED_FROM / h).round() as usize;
        let mut forces: Vec<[f64; 4]> = Vec::with_capacity(steps);
        let mut sigma = [0.0f64; 6];
        let mut alpha1 = [0.0f64; 6];
        let mut diverged = false;
        for k in 0..steps {
            let mut now = [0.0; MEAS];
            now.copy_from_slice(&x.as_slice()[..MEAS]);
            line.push_back(now);
            if line.len() > delay + 1 {
                line.pop_front();
            }
            let y = line.front().copied().unwrap_or(now);
            let x_t = [y[P], y[P + 1], y[P + 2], y[V], y[V + 1], y[V + 2]];
            let x_r = [
                y[ETA],
                y[ETA + 1],
                y[ETA + 2],
                y[OMEGA],
                y[OMEGA + 1],
                y[OMEGA + 2],
            ];
            let d_t = obs_t.estimate(&x_t);
            let d_r = obs_r.estimate(&x_r);
            let ctl = self.control(t0, &y, &u_t_prev, &u_r_prev, &d_t, &d_r);
            (u_t_prev, u_r_prev) = (ctl.u_mpc_t, ctl.u_mpc_r);
            let (a_t, u_r) = (ctl.obs_t, ctl.u_r);
            let wc = DVector::from_column_slice(&ctl.wrench);
            obs_t.propagate(&a_t);
            obs_r.propagate(&u_r);
            x = &ad * &x + &bd * &wc;
            if !x.iter().all(|v| v.is_finite() && v.abs() < 1e3) {
                diverged = true;
                break;
            }
            let w = &x.as_slice()[W..W + 4];
            forces.push(self.allocation.forces(w[0], &[w[1], w[2], w[3]]));
            if k >= scored {
                let (st, sr) = (obs_t.sigma(), obs_r.sigma());
                let (at, ar) = (obs_t.alpha1(), obs_r.alpha1());
                for i in 0..3 {
                    sigma[i] = sigma[i].max(st[i].abs());
                    sigma[3 + i] = sigma[3 + i].max(sr[i].abs());
                    alpha1[i] += at[i] / (steps - scored) as f64;
                    alpha1[3 + i] += ar[i] / (steps - scored) as f64;
                }
            }
        }
        if diverged {
            return Some(ObserverSimulation {
                diverged,
                ripple: f64::INFINITY,
                frequency: 0.0,
                sigma: [f64::INFINITY; 6],
                alpha1,
            });
        }
        let (ripple, frequency) = ripple_of(&forces, scored, (0.5 / h).round() as usize, h);
        Some(ObserverSimulation {
            diverged,
            ripple,
            frequency,
            sigma,
            alpha1,
        })
    }
}

/// The worst rotor's RMS of force minus its centred mean over ±`half` samples, from sample
/// `from` on (windows inside the record), and that rotor's zero-crossing frequency.
fn ripple_of(forces: &[[f64; 4]], from: usize, half: usize, h: f64) -> (f64, f64) {
    let n = forces.len();
    let mut best = (0.0, 0.0);
    for r in 0..4 {
        let f: Vec<f64> = forces.iter().map(|x| x[r]).collect();
        let mut acc = 0.0;
        let mut count = 0usize;
        let mut crossings = 0usize;
        let mut last = 0.0f64;
        for k in from.max(half)..n.saturating_sub(half) {
            let window = &f[k - half..=k + half];
            let mean = window.iter().sum::<f64>() / window.len() as f64;
            let dev = f[k] - mean;
            acc += dev * dev;
            if count > 0 && (dev > 0.0) != (last > 0.0) {
                crossings += 1;
            }
            last = dev;
            count += 1;
        }
        if count == 0 {
            continue;
        }
        let rms = (acc / count as f64).sqrt();
        if rms > best.0 {
            best = (rms, crossings as f64 / (2.0 * count as f64 * h));
        }
    }
    best
}

/// A predicted limit cycle of one observer kind.
#[derive(Debug, Clone, PartialEq)]
pub struct LimitCycle {
    /// The group it lives in (`x`, `y`, `z`, `yaw`).
    pub group: &'static str,
    /// Amplitude of σ per channel of the group (translation first), in the channel's units.
    pub sigma: Vec<f64>,
    /// Frequency, Hz.
    pub frequency: f64,
    /// Predicted thrust ripple of the worst rotor, RMS, N.
    pub ripple: f64,
    /// ASTSMDO: the gain α1 the adaptation settles at, per channel (empty for other kinds).
    pub alpha1: Vec<f64>,
}

/// What the describing-function analysis predicts for one observer kind.
#[derive(Debug, Clone, PartialEq)]
pub enum ObserverPrediction {
    /// No observer, or an observer setting that is not modelled (a discretisation other than
    /// explicit Euler at one substep, a coupled design).
    NotModelled(&'static str),
    /// σ decays at every amplitude: no limit cycle.
    Converges,
    /// The quasi-linear loop is unstable at every amplitude: the flight diverges.
    Diverges,
    /// A stable limit cycle (the largest-amplitude one over the groups).
    Cycle(LimitCycle),
}

/// The observer gains of a spec, for the describing functions.
#[derive(Debug, Clone, Copy, PartialEq)]
struct ObserverGains {
    smdo_alpha: f64,
    smdo_kf: f64,
    st_alpha1: f64,
    st_alpha2: f64,
    alpha_m: f64,
    alpha1_max: f64,
    mu: f64,
    lambda: f64,
}

impl ObserverGains {
    fn of(spec: &Spec) -> Self {
        let o = &spec.observer;
        let ts = spec.sample_time;
        ObserverGains {
            smdo_alpha: o.smdo_alpha,
            smdo_kf: if o.smdo_filter > 0.0 {
                ts / (o.smdo_filter + ts)
            } else {
                1.0
            },
            st_alpha1: o.stsmdo_alpha1,
            st_alpha2: o.stsmdo_alpha2,
            alpha_m: o.astsmdo_alpha_m,
            alpha1_max: o.astsmdo_alpha1_max,
            mu: o.astsmdo_mu,
            lambda: o.astsmdo_lambda,
        }
    }

    /// The channel of `kind` at σ amplitude `a` (ASTSMDO at gain `alpha1`).
    fn channel(&self, kind: ObserverKind, a: f64, alpha1: f64) -> Channel {
        let sgn = 4.0 / (std::f64::consts::PI * a);
        let sqrt = DF_SQRT / a.sqrt();
        match kind {
            ObserverKind::None => Channel::Off,
            ObserverKind::Smdo => Channel::Smdo {
                k: self.smdo_alpha * sgn,
                kf: self.smdo_kf,
            },
            ObserverKind::Stsmdo => Channel::SuperTwisting {
                k1: self.st_alpha1 * sqrt,
                k2: self.st_alpha2 * sgn,
            },
            ObserverKind::Astsmdo => Channel::SuperTwisting {
                k1: alpha1 * sqrt,
                k2: self.lambda * alpha1 * sgn,
            },
        }
    }
}

/// Amplitudes of σ searched, from this …
const AMP_MIN: f64 = 1e-7;
/// … to this, with this many points per decade.
const AMP_MAX: f64 = 1e2;
const AMP_PER_DECADE: usize = 6;

/// One group's quasi-linear loop at a set of channel amplitudes.
struct GroupProblem<'a> {
    hover: &'a HoverLoop,
    group: Group,
    mt: f64,
    delay: usize,
    kind: ObserverKind,
    gains: ObserverGains,
    idx: Vec<usize>,
}

/// The group's critical mode at one amplitude scale.
struct Mode {
    lambda: Complex<f64>,
    vector: DVector<Complex<f64>>,
}

impl GroupProblem<'_> {
    /// The channels present in the group: (channel index 0..6).
    fn channels(&self) -> Vec<usize> {
        self.group
            .translation
            .into_iter()
            .chain(self.group.rotation.map(|r| 3 + r))
            .collect()
    }

    fn matrix(&self, amps: &[f64], alpha1: &[f64]) -> Option<DMatrix<f64>> {
        let mut ch = [Channel::Off; 6];
        for (k, &c) in self.channels().iter().enumerate() {
            ch[c] = self.gains.channel(self.kind, amps[k], alpha1[k]);
        }
        let m = self.hover.matrix(self.mt, self.delay, &ch)?;
        Some(submatrix(&m, &self.idx))
    }

    /// σ of channel `c` as a row over the group's states.
    fn sigma_row(&self, c: usize) -> DVector<f64> {
        let n = HoverLoop::states(self.delay);
        let mut row = DVector::zeros(n);
        let (z, zd) = if c < 3 {
            (P + c, V + c)
        } else {
            (ETA + c - 3, OMEGA + c - 3)
        };
        let (z, zd) = if self.delay == 0 {
            (z, zd)
        } else {
            let base = BUF + MEAS * (self.delay - 1);
            (base + z, base + zd)
        };
        let o = OBS + OBS_STATES * c;
        row[z] += 1.0;
        row[zd] += 1.0;
        row[o] -= 1.0;
        row[o + 1] -= 1.0;
        DVector::from_iterator(self.idx.len(), self.idx.iter().map(|&i| row[i]))
    }

    /// The loop's largest-modulus eigenvalue and its eigenvector at amplitudes `amps`.
    fn mode(&self, amps: &[f64], alpha1: &[f64]) -> Option<Mode> {
        let m = self.matrix(amps, alpha1)?;
        let eig = eigenvalues(&m)?;
        let &(re, im) = eig
            .iter()
            .max_by(|a, b| a.0.hypot(a.1).total_cmp(&b.0.hypot(b.1)))?;
        let lambda = Complex::new(re, im);
        // Inverse iteration from a shift just off the eigenvalue.
        let n = m.nrows();
        let mc = m.map(|v| Complex::new(v, 0.0));
        let shift = lambda * Complex::new(1.0 + 1e-9, 1e-9);
        let mut sys = mc;
        for i in 0..n {
            sys[(i, i)] -= shift;
        }
        let lu = sys.lu();
        let mut v = DVector::from_element(n, Complex::new(1.0, 0.3));
        for _ in 0..3 {
            let w = lu.solve(&v)?;
            let norm = w.norm();
            if !(norm.is_finite() && norm > 0.0) {
                return None;
            }
            v = w / Complex::new(norm, 0.0);
        }
        Some(Mode { lambda, vector: v })
    }

    fn radius(&self, amps: &[f64], alpha1: &[f64]) -> f64 {
        self.matrix(amps, alpha1)
            .map_or(f64::INFINITY, |m| radius(&m))
    }

    /// Harmonic balance at fixed gains α1: the largest-amplitude stable limit cycle.
    fn balance(&self, alpha1: &[f64]) -> ObserverPrediction {
        let nc = self.channels().len();
        let mut ratio = vec![1.0; nc];
        let mut found: Option<(f64, Mode)> = None;
        for _ in 0..12 {
            let scaled =
                |s: f64| -> Vec<f64> { ratio.iter().map(|r| (s * r).max(1e-300)).collect() };
            let decades = (AMP_MAX / AMP_MIN).log10();
            let points = (decades * AMP_PER_DECADE as f64) as usize;
            let grid: Vec<f64> = (0..=points)
                .map(|i| AMP_MIN * 10f64.powf(i as f64 / AMP_PER_DECADE as f64))
                .collect();
            let unstable: Vec<bool> = grid
                .iter()
                .map(|&s| self.radius(&scaled(s), alpha1) > 1.0 + RHO_TOLERANCE)
                .collect();
            if unstable.iter().all(|&u| !u) {
                return ObserverPrediction::Converges;
            }
            if unstable.last() == Some(&true) {
                return ObserverPrediction::Diverges;
            }
            // The largest crossing from unstable (smaller A) to stable (larger A).
            let Some(i) = (0..grid.len() - 1)
                .rev()
                .find(|&i| unstable[i] && !unstable[i + 1])
            else {
                return ObserverPrediction::Converges;
            };
            let (mut lo, mut hi) = (grid[i], grid[i + 1]);
            for _ in 0..40 {
                let mid = (lo * hi).sqrt();
                if self.radius(&scaled(mid), alpha1) > 1.0 + RHO_TOLERANCE {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            let s = (lo * hi).sqrt();
            let Some(mode) = self.mode(&scaled(s), alpha1) else {
                return ObserverPrediction::NotModelled("the critical mode could not be computed");
            };
            let sig: Vec<f64> = self
                .channels()
                .iter()
                .map(|&c| {
                    self.sigma_row(c)
                        .map(|v| Complex::new(v, 0.0))
                        .dot(&mode.vector)
                        .norm()
                })
                .collect();
            let max = sig.iter().copied().fold(0.0, f64::max);
            if !(max > 0.0 && max.is_finite()) {
                return ObserverPrediction::NotModelled("the critical mode has no σ component");
            }
            let new_ratio: Vec<f64> = sig.iter().map(|v| (v / max).max(1e-6)).collect();
            let change = new_ratio
                .iter()
                .zip(&ratio)
                .map(|(a, b)| (a.ln() - b.ln()).abs())
                .fold(0.0, f64::max);
            // Damped update: the log of the ratio moves halfway.
            ratio = new_ratio
                .iter()
                .zip(&ratio)
                .map(|(a, b)| (0.5 * (a.ln() + b.ln())).exp())
                .collect();
            found = Some((s, mode));
            if change < 1e-3 {
                break;
            }
        }
        let Some((s, mode)) = found else {
            return ObserverPrediction::Converges;
        };
        self.cycle(s, &ratio, &mode, alpha1)
    }

    /// The limit cycle at scale `s` and ratios `ratio`, from its critical mode.
    fn cycle(&self, s: f64, ratio: &[f64], mode: &Mode, alpha1: &[f64]) -> ObserverPrediction {
        let channels = self.channels();
        let amps: Vec<f64> = ratio.iter().map(|r| s * r).collect();
        // Scale the eigenvector so that its largest σ has the predicted amplitude.
        let (k, _) = ratio
            .iter()
            .enumerate()
            .max_by(|a, b| a.1.total_cmp(b.1))
            .unwrap_or((0, &1.0));
        let sig = self
            .sigma_row(channels[k])
            .map(|v| Complex::new(v, 0.0))
            .dot(&mode.vector)
            .norm();
        let scale = amps[k] / sig;
        let w_index = match self.group.rotation {
            Some(r) => W + 1 + r,
            None => W,
        };
        let Some(pos) = self.idx.iter().position(|&i| i == w_index) else {
            return ObserverPrediction::NotModelled("the group has no wrench state");
        };
        let wrench = mode.vector[pos].norm() * scale;
        let hover = self.hover;
        // Rotor force amplitude from the wrench component (allocation G⁻¹ at hover): the
        // largest rotor's share of it.
        let column = match self.group.rotation {
            None => 0,
            Some(r) => 1 + r.min(2),
        };
        let share = hover
            .allocation
            .inverse
            .iter()
            .fold(0.0f64, |m, row| m.max(row[column].abs()));
        let force = wrench * share;
        ObserverPrediction::Cycle(LimitCycle {
            group: self.group.name,
            sigma: amps,
            frequency: mode.lambda.arg().abs() / (2.0 * std::f64::consts::PI * hover.ts),
            ripple: force / std::f64::consts::SQRT_2,
            alpha1: if self.kind == ObserverKind::Astsmdo {
                alpha1.to_vec()
            } else {
                Vec::new()
            },
        })
    }

    /// ASTSMDO: the gains α1 at which each channel's limit cycle sits at A = √2·μ, within
    /// [α_m, α1_max]; then the harmonic balance there.
    fn adaptive(&self) -> ObserverPrediction {
        let g = self.gains;
        let target = std::f64::consts::SQRT_2 * g.mu;
        let nc = self.channels().len();
        let (lo, hi) = (g.alpha_m.max(1e-9), g.alpha1_max.max(g.alpha_m.max(1e-9)));
        let mut alpha1 = vec![lo; nc];
        let amp = |alpha1: &[f64], k: usize| -> f64 {
            match self.balance(alpha1) {
                ObserverPrediction::Cycle(c) => c.sigma[k],
                ObserverPrediction::Diverges => f64::INFINITY,
                _ => 0.0,
            }
        };
        for _ in 0..3 {
            for k in 0..nc {
                let mut a = alpha1.clone();
                a[k] = hi;
                if amp(&a, k) > target {
                    alpha1[k] = hi;
                    continue;
                }
                a[k] = lo;
                if amp(&a, k) <= target {
                    alpha1[k] = lo;
                    continue;
                }
                let (mut l, mut h) = (lo.ln(), hi.ln());
                for _ in 0..14 {
                    let mid = 0.5 * (l + h);
                    a[k] = mid.exp();
                    if amp(&a, k) > target {
                        l = mid;
                    } else {
                        h = mid;
                    }
                }
                alpha1[k] = (0.5 * (l + h)).exp();
            }
        }
        self.balance(&alpha1)
    }
}

impl HoverLoop {
    /// What the describing-function analysis predicts for observer `kind` with the gains of
    /// `spec`, at truth mass `mt` and `delay` samples: over the four groups, the prediction
    /// that matters most (divergence, else the cycle with the largest ripple).
    pub fn predict(
        &self,
        spec: &Spec,
        kind: ObserverKind,
        mt: f64,
        delay: usize,
    ) -> ObserverPrediction {
        if kind == ObserverKind::None {
            return ObserverPrediction::NotModelled("no observer");
        }
        let o = &spec.observer;
        if o.discretization != quadctl_spec::Discretization::Euler || o.substeps != 1 {
            return ObserverPrediction::NotModelled(
                "only explicit Euler at one substep is modelled",
            );
        }
        let gains = ObserverGains::of(spec);
        let mut best = ObserverPrediction::Converges;
        for group in GROUPS {
            let problem = GroupProblem {
                hover: self,
                group,
                mt,
                delay,
                kind,
                gains,
                idx: Self::group_states(&group, delay),
            };
            let p = if kind == ObserverKind::Astsmdo {
                problem.adaptive()
            } else {
                let nc = problem.channels().len();
                problem.balance(&vec![gains.alpha_m; nc])
            };
            best = match (best, p) {
                (ObserverPrediction::Diverges, _) | (_, ObserverPrediction::Diverges) => {
                    ObserverPrediction::Diverges
                }
                (ObserverPrediction::Cycle(a), ObserverPrediction::Cycle(b)) => {
                    ObserverPrediction::Cycle(if b.ripple > a.ripple { b } else { a })
                }
                (ObserverPrediction::Cycle(a), _) | (_, ObserverPrediction::Cycle(a)) => {
                    ObserverPrediction::Cycle(a)
                }
                (ObserverPrediction::NotModelled(r), _)
                | (_, ObserverPrediction::NotModelled(r)) => ObserverPrediction::NotModelled(r),
                _ => ObserverPrediction::Converges,
            };
        }
        best
    }
}

/// What the analysis says of one observer kind.
#[derive(Debug, Clone, PartialEq)]
pub struct ObserverAnalysis {
    /// The kind.
    pub kind: ObserverKind,
    /// The linearised loop simulated with the runtime's observer ([`HoverLoop::simulate`]);
    /// `None` for no observer.
    pub simulated: Option<ObserverSimulation>,
    /// The describing-function harmonic balance ([`HoverLoop::predict`]).
    pub describing_function: ObserverPrediction,
}

impl HoverLoop {
    /// Both predictions for observer `kind`.
    pub fn observer(
        &self,
        spec: &Spec,
        kind: ObserverKind,
        mt: f64,
        delay: usize,
    ) -> ObserverAnalysis {
        ObserverAnalysis {
            kind,
            simulated: (kind != ObserverKind::None)
                .then(|| self.simulate(spec, kind, mt, delay))
                .flatten(),
            describing_function: self.predict(spec, kind, mt, delay),
        }
    }
}

/// The closed-loop figures of a design, as `quadctl check` reports them.
#[derive(Debug, Clone, PartialEq)]
pub struct Analysis {
    /// The truth mass the point figures are for, kg.
    pub truth_mass: f64,
    /// The inputs (rotor lag, certified masses and delay).
    pub inputs: LoopInputs,
    /// Spectral radius with no observer at the truth mass, no delay.
    pub spectral_radius: f64,
    /// Whether that loop is stable (ρ ≤ 1 + [`RHO_TOLERANCE`]).
    pub stable: bool,
    /// The stable interval of truth masses at the certified delay (`None` ends: not found in
    /// the range searched); `None` when no mass searched is stable.
    pub stable_mass: Option<[Option<f64>; 2]>,
    /// The largest delay (samples) that keeps the loop stable at the truth mass; −1 when it is
    /// unstable without delay.
    pub delay_margin: i64,
    /// −3 dB bandwidth of the translational law on its nominal model, rad/s.
    pub bandwidth_translation: Option<f64>,
    /// −3 dB bandwidth of the rotational law on its nominal model, rad/s.
    pub bandwidth_rotation: Option<f64>,
    /// The slowest decay over the certified mass range at the certified delay.
    pub decay: Decay,
    /// The controller's sample time T_s, s.
    pub sample_time: f64,
    /// Thrust against the certified envelope.
    pub authority: Authority,
    /// The observer's predicted ripple against `analysis.ripple_max` (`None` when the observer
    /// was not analysed).
    pub ripple: Option<RippleCheck>,
    /// Whether the loop is certified: stable over the whole certified mass range at the
    /// certified delay, decaying no slower than `analysis.decay_time` there, with the thrust
    /// the envelope needs, and (when the observer was analysed) its ripple within budget.
    pub certified: bool,
    /// The spec's observer at the truth mass and the certified delay (`None` when not asked
    /// for).
    pub observer: Option<ObserverAnalysis>,
}

/// The slowest mode over the certified masses and delay against `analysis.decay_time`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Decay {
    /// The largest spectral radius over the certified masses at the certified delay.
    pub radius: f64,
    /// The truth mass it is at, kg.
    pub mass: f64,
    /// Its time constant −T_s / ln ρ, s (∞ when ρ ≥ 1).
    pub time_constant: f64,
    /// The slowest time constant certified, s (`analysis.decay_time`).
    pub limit: f64,
}

/// The observer's rotor thrust ripple at the certified delay against the budget.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RippleCheck {
    /// The observer kind.
    pub kind: ObserverKind,
    /// The predicted ripple, N RMS (the linearised loop simulated with the runtime's
    /// observer); `None` when that simulation diverged or could not be made.
    pub ripple: Option<f64>,
    /// `analysis.ripple_max`, N RMS.
    pub budget: f64,
    /// The delay it was predicted at, samples.
    pub delay: usize,
}

impl RippleCheck {
    /// The check of `simulated` (`None`: no prediction) for `kind` against `budget`.
    fn new(
        kind: ObserverKind,
        simulated: Option<&ObserverSimulation>,
        budget: f64,
        delay: usize,
    ) -> Self {
        let ripple = match (kind, simulated) {
            (ObserverKind::None, _) => Some(0.0),
            (_, Some(s)) if !s.diverged && s.ripple.is_finite() => Some(s.ripple),
            _ => None,
        };
        RippleCheck {
            kind,
            ripple,
            budget,
            delay,
        }
    }

    /// Whether the ripple is predicted and within budget.
    pub fn within(&self) -> bool {
        self.ripple.is_some_and(|r| r <= self.budget)
    }

    /// One line for `quadctl check`.
    pub fn describe(&self) -> String {
        format!(
            "{} at {} sample{} of delay: {} against {:.3} N (`analysis.ripple_max`), {}",
            self.kind.as_str(),
            self.delay,
            if self.delay == 1 { "" } else { "s" },
            self.ripple
                .map_or_else(|| "diverges".to_string(), |r| format!("{r:.3} N RMS")),
            self.budget,
            if self.within() { "ok" } else { "OVER" }
        )
    }
}

/// Masses sampled over the certified range for the slowest decay.
const DECAY_SAMPLES: usize = 24;

impl Decay {
    /// The slowest mode of `hover` over `range` at `delay`, against `limit` (s).
    fn new(hover: &HoverLoop, range: [f64; 2], delay: usize, ts: f64, limit: f64) -> Self {
        let [lo, hi] = range;
        let (mut radius, mut mass) = (f64::NEG_INFINITY, lo);
        for i in 0..=DECAY_SAMPLES {
            let m = lo + (hi - lo) * i as f64 / DECAY_SAMPLES as f64;
            let r = hover.mpc_radius(m, delay);
            // A NaN radius is the worst there is.
            if r.is_nan() || r > radius {
                (radius, mass) = (r, m);
            }
        }
        let time_constant = if radius < 1.0 {
            -ts / radius.ln()
        } else {
            f64::INFINITY
        };
        Decay {
            radius,
            mass,
            time_constant,
            limit,
        }
    }

    /// Whether every mode decays at least as fast as the limit asks.
    pub fn sufficient(&self) -> bool {
        self.time_constant <= self.limit
    }
}

impl Analysis {
    /// Whether the loop at the truth mass, no delay, does not grow but does not decay within
    /// `analysis.decay_time` either (ρ = 1: no position feedback, say): not unstable, not fit.
    pub fn marginal(&self) -> bool {
        let limit = (-self.sample_time / self.decay.limit).exp();
        let rho = self.spectral_radius;
        self.stable && (rho.is_nan() || rho > limit)
    }

    /// Rotational over translational bandwidth (how much faster the inner loop is).
    pub fn separation(&self) -> Option<f64> {
        Some(self.bandwidth_rotation? / self.bandwidth_translation?)
    }
}

/// Analyse the whole loop of `design` at truth mass `truth_mass` (kg) with `inputs`; with
/// `observer`, also predict the spec's observer's limit cycle (the slow part: a harmonic
/// balance per group).
pub fn analyse(design: &Design, inputs: &LoopInputs, truth_mass: f64, observer: bool) -> Analysis {
    let depth = if observer {
        ObserverDepth::Full
    } else {
        ObserverDepth::None
    };
    analyse_to(design, inputs, truth_mass, depth)
}

/// How much of the observer [`analyse_to`] looks at.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ObserverDepth {
    /// None: the MPC loop alone is judged.
    None,
    /// The simulated ripple only, what certification needs ([`Analysis::ripple`]).
    Ripple,
    /// Both predictions ([`Analysis::observer`]; the describing functions are the slow part).
    Full,
}

/// [`analyse`] with the observer analysed to `depth`.
pub fn analyse_to(
    design: &Design,
    inputs: &LoopInputs,
    truth_mass: f64,
    depth: ObserverDepth,
) -> Analysis {
    let hover = HoverLoop::new(design, inputs.rotor_time_constant);
    let m = design.spec.vehicle.mass;
    let [lo, hi] = inputs.mass_range;
    let range = [
        (m / MASS_SEARCH_FACTOR).min(lo * 0.9),
        (m * MASS_SEARCH_FACTOR).max(hi * 1.1),
    ];
    let rho = hover.mpc_radius(truth_mass, 0);
    let stable_mass = hover.stable_mass(inputs.delay, range);
    let covers =
        stable_mass.is_some_and(|[a, b]| a.is_none_or(|a| a <= lo) && b.is_none_or(|b| b >= hi));
    // The interval's ends are found on a grid: confirm the certified range's own ends too.
    let decay = Decay::new(
        &hover,
        inputs.mass_range,
        inputs.delay,
        design.spec.sample_time,
        design.spec.analysis.decay_time,
    );
    let authority = Authority::new(&design.spec, inputs.mass_range);
    let kind = design.spec.observer.kind;
    let observer = (depth == ObserverDepth::Full)
        .then(|| hover.observer(&design.spec, kind, truth_mass, inputs.delay));
    let simulated = match (&observer, depth) {
        (Some(o), _) => o.simulated.clone(),
        (None, ObserverDepth::Ripple) if kind != ObserverKind::None => {
            hover.simulate(&design.spec, kind, truth_mass, inputs.delay)
        }
        _ => None,
    };
    let ripple = (depth != ObserverDepth::None).then(|| {
        RippleCheck::new(
            kind,
            simulated.as_ref(),
            design.spec.analysis.ripple_max,
            inputs.delay,
        )
    });
    let certified = covers
        && [lo, hi, 0.5 * (lo + hi)]
            .iter()
            .all(|&mt| hover.mpc_radius(mt, inputs.delay) <= 1.0 + RHO_TOLERANCE)
        && decay.sufficient()
        && authority.sufficient()
        && ripple.is_none_or(|r| r.within());
    Analysis {
        truth_mass,
        inputs: *inputs,
        spectral_radius: rho,
        stable: rho <= 1.0 + RHO_TOLERANCE,
        stable_mass,
        delay_margin: hover.delay_margin(truth_mass),
        bandwidth_translation: hover.bandwidth(false),
        bandwidth_rotation: hover.bandwidth(true),
        decay,
        sample_time: design.spec.sample_time,
        authority,
        ripple,
        certified,
        observer,
    }
}

/// A stable interval of masses in words.
fn interval(s: Option<[Option<f64>; 2]>) -> String {
    match s {
        None => "none in the range searched".to_string(),
        Some([Some(a), Some(b)]) => format!("{a:.3} .. {b:.3} kg"),
        Some([Some(a), None]) => format!("{a:.3} kg and up"),
        Some([None, Some(b)]) => format!("up to {b:.3} kg"),
        Some([None, None]) => "every mass searched".to_string(),
    }
}

impl Analysis {
    /// The text `quadctl check` prints, two-space indented lines.
    pub fn report(&self) -> String {
        let i = &self.inputs;
        let mut out = format!(
            "  closed loop (hover, MPC alone, exact for the linearisation; rotor lag {} s):\n",
            i.rotor_time_constant
        );
        out += &format!(
            "    at {} kg truth, no delay: spectral radius {:.6}, {}\n",
            self.truth_mass,
            self.spectral_radius,
            match (self.stable, self.marginal()) {
                (false, _) => "UNSTABLE",
                (true, true) => "MARGINAL (does not decay within `analysis.decay_time`)",
                (true, false) => "stable",
            }
        );
        out += &match self.stable_mass {
            Some([a, b]) => format!(
                "    stable truth masses at {} sample{} of delay: {} .. {} kg{}\n",
                i.delay,
                if i.delay == 1 { "" } else { "s" },
                a.map_or_else(|| "(below the search)".to_string(), |a| format!("{a:.3}")),
                b.map_or_else(|| "(above the search)".to_string(), |b| format!("{b:.3}")),
                if a.is_none() || b.is_none() {
                    format!(
                        " (searched {}x below and above the model mass and the certified range)",
                        MASS_SEARCH_FACTOR
                    )
                } else {
                    String::new()
                }
            ),
            None => format!(
                "    no truth mass searched is stable at {} samples of delay\n",
                i.delay
            ),
        };
        out += &format!(
            "    delay margin at {} kg: {} sample{}{}\n",
            self.truth_mass,
            self.delay_margin,
            if self.delay_margin == 1 { "" } else { "s" },
            if self.delay_margin < 0 {
                " (unstable without delay)"
            } else {
                ""
            }
        );
        let bw = |b: Option<f64>| b.map_or_else(|| "-".to_string(), |b| format!("{b:.2} rad/s"));
        out += &format!(
            "    bandwidths (-3 dB, input side, nominal model): translation {}, rotation {}, separation {}\n",
            bw(self.bandwidth_translation),
            bw(self.bandwidth_rotation),
            self.separation().map_or_else(|| "-".to_string(), |s| format!("{s:.2}x"))
        );
        let d = &self.decay;
        out += &format!(
            "    slowest decay over the certified masses at that delay: spectral radius {:.6} at {:.3} kg, {} (at most {} s, `analysis.decay_time`)\n",
            d.radius,
            d.mass,
            if d.time_constant.is_finite() {
                format!("time constant {:.2} s", d.time_constant)
            } else {
                "no decay".to_string()
            },
            d.limit
        );
        out += &format!("    thrust authority: {}\n", self.authority.describe());
        match &self.ripple {
            Some(r) => out += &format!("    observer ripple: {}\n", r.describe()),
            None => out += "    observer ripple: not analysed (the MPC loop alone is certified)\n",
        }
        out += &format!(
            "    certified for {} .. {} kg at {} sample{} of delay: {}\n",
            i.mass_range[0],
            i.mass_range[1],
            i.delay,
            if i.delay == 1 { "" } else { "s" },
            if self.certified { "yes" } else { "NO" }
        );
        if let Some(o) = &self.observer {
            if let Some(sim) = &o.simulated {
                out += &format!(
                    "  observer {} (linearised loop simulated with the runtime's observer, approximate): {}\n",
                    o.kind.as_str(),
                    sim.describe()
                );
            }
            out += &format!(
                "  observer {} (describing functions, approximate): {}\n",
                o.kind.as_str(),
                o.describing_function.describe()
            );
        }
        out
    }

    /// What a build should warn about: an unstable loop at the truth mass, a failed
    /// certification. Empty when neither.
    pub fn problems(&self) -> Vec<String> {
        let mut p = Vec::new();
        if !self.stable {
            p.push(format!(
                "the closed loop around hover is unstable at the {} kg truth mass with no delay \
                 (spectral radius {:.6}; stable truth masses: {}): the vehicle would diverge; \
                 slow the translational loop (raise `translation.r`) or see `quadctl check`",
                self.truth_mass,
                self.spectral_radius,
                interval(self.stable_mass),
            ));
        }
        let i = &self.inputs;
        // Certifying only this mass without delay says nothing the line above does not.
        let same = !self.stable && i.delay == 0 && i.mass_range == [self.truth_mass; 2];
        let d = &self.decay;
        // A loop that grows somewhere is reported below; this is the one that does not grow
        // but does not come back either.
        if !d.sufficient() && d.radius <= 1.0 + RHO_TOLERANCE {
            p.push(format!(
                "the closed loop decays too slowly to hold a set-point over the certified masses: \
                 spectral radius {:.6} at {:.3} kg and {} samples of delay, {}, more than \
                 `analysis.decay_time` = {} s; check the translational weights (`translation.q` \
                 holds the position)",
                d.radius,
                d.mass,
                i.delay,
                if d.time_constant.is_finite() {
                    format!("a time constant of {:.2} s", d.time_constant)
                } else {
                    "no decay at all".to_string()
                },
                d.limit
            ));
        }
        if !self.authority.sufficient() {
            let a = &self.authority;
            p.push(format!(
                "the rotors cannot carry the certified envelope: 4*b*w_max^2 = {:.2} N, while \
                 {} kg (`analysis.mass[1]`) at the {} rad tilt limit (`inversion.max_tilt`) needs \
                 {:.2} N; raise `vehicle.rotor_speed_max`, lower the mass or the tilt limit",
                a.thrust_max, a.mass, a.max_tilt, a.thrust_needed
            ));
        }
        if let Some(r) = self.ripple.filter(|r| !r.within()) {
            p.push(format!(
                "the {} observer's rotor thrust ripple at {} samples of delay is predicted {}, \
                 over the {:.3} N budget (`analysis.ripple_max`); lower the observer gains, \
                 certify a shorter `analysis.delay`, or raise the budget",
                r.kind.as_str(),
                r.delay,
                r.ripple
                    .map_or_else(|| "to diverge".to_string(), |x| format!("{x:.3} N RMS")),
                r.budget
            ));
        }
        if !self.certified && !same {
            p.push(format!(
                "the closed loop is not certified stable for truth masses {} .. {} kg at {} \
                 samples of delay (`analysis.mass`, `analysis.delay`; stable there: {})",
                i.mass_range[0],
                i.mass_range[1],
                i.delay,
                interval(self.stable_mass),
            ));
        }
        p
    }
}

impl ObserverSimulation {
    /// One line: what the simulation shows.
    pub fn describe(&self) -> String {
        if self.diverged {
            return "diverges".to_string();
        }
        let sigma = self.sigma.iter().copied().fold(0.0, f64::max);
        format!(
            "rotor thrust ripple {:.3} N RMS at {:.2} Hz, largest |sigma| {:.2e}",
            self.ripple, self.frequency, sigma
        )
    }
}

impl ObserverPrediction {
    /// One line: what the analysis predicts.
    pub fn describe(&self) -> String {
        match self {
            ObserverPrediction::NotModelled(why) => format!("not modelled ({why})"),
            ObserverPrediction::Converges => {
                "no limit cycle (σ decays at every amplitude)".to_string()
            }
            ObserverPrediction::Diverges => {
                "unstable at every amplitude: the flight diverges".to_string()
            }
            ObserverPrediction::Cycle(c) => {
                let sigma: Vec<String> = c.sigma.iter().map(|s| format!("{s:.3e}")).collect();
                let mut line = format!(
                    "limit cycle in the {} group at {:.2} Hz, sigma amplitude {}, rotor thrust ripple ~{:.3} N RMS",
                    c.group,
                    c.frequency,
                    sigma.join(" / "),
                    c.ripple
                );
                if !c.alpha1.is_empty() {
                    let a: Vec<String> = c.alpha1.iter().map(|a| format!("{a:.2}")).collect();
                    line += &format!(" (alpha1 settles at {})", a.join(" / "));
                }
                line
            }
        }
    }
}

/// The build-time warnings of `design` at its model mass with its `[analysis]` inputs. With
/// `required` (the spec's `analysis.require`, or a build's override) the whole certification
/// is judged, the observer's ripple included, as `quadctl check` judges it; otherwise the
/// observer's part (the slow one) is left to `check`.
pub fn warnings(design: &Design, required: bool) -> Vec<String> {
    let inputs = LoopInputs::from_spec(&design.spec);
    let depth = if required {
        ObserverDepth::Ripple
    } else {
        ObserverDepth::None
    };
    analyse_to(design, &inputs, design.spec.vehicle.mass, depth).problems()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn paper() -> (Design, HoverLoop) {
        let d = crate::design(&Spec::paper()).unwrap();
        let h = HoverLoop::new(&d, 0.01);
        (d, h)
    }

    /// The describing-function constant of |σ|^½·sgn σ, by quadrature.
    #[test]
    fn df_sqrt_is_the_integral() {
        let n = 200_000;
        let h = std::f64::consts::PI / n as f64;
        let integral: f64 = (0..n)
            .map(|i| ((i as f64 + 0.5) * h).sin().powf(1.5) * h)
            .sum();
        assert!((2.0 / std::f64::consts::PI * integral - DF_SQRT).abs() < 1e-8);
    }

    /// At hover the per-axis design splits the loop: every group's states only feed
    /// themselves, and the whole matrix has the groups' spectral radius.
    #[test]
    fn the_loop_splits_into_the_four_groups() {
        let (_, h) = paper();
        let channels = [Channel::SuperTwisting { k1: 3.0, k2: 40.0 }; 6];
        for delay in [0, 2] {
            let m = h.matrix(7.0, delay, &channels).unwrap();
            let mut covered = vec![false; m.nrows()];
            for g in &GROUPS {
                let idx = HoverLoop::group_states(g, delay);
                for &i in &idx {
                    covered[i] = true;
                    for j in 0..m.ncols() {
                        if !idx.contains(&j) {
                            assert_eq!(m[(i, j)], 0.0, "{} state {i} reads {j}", g.name);
                        }
                    }
                }
            }
            // States outside every group (the unused observer slots) are never read.
            for (j, c) in covered.iter().enumerate() {
                if !c {
                    assert!(m.column(j).iter().all(|&v| v == 0.0), "state {j}");
                }
            }
            let whole = radius(&m);
            let split = h.spectral_radius(7.0, delay, &channels);
            assert!((whole - split).abs() < 1e-9, "{whole} vs {split}");
        }
    }

    /// With a perfect rotor (τ → 0), no delay and the model mass, the translational loop is
    /// the MPC on its own model closed through an attitude loop; a heavier truth only lowers
    /// the outer gain. The mass interval is monotone in the way the cascade argument says.
    #[test]
    fn heavier_truth_slows_the_outer_loop_and_stabilises_the_paper_cascade() {
        let (_, h) = paper();
        assert!(h.mpc_radius(5.0, 0) > 1.0);
        assert!(h.mpc_radius(7.0, 0) < 1.0);
        let [lo, hi] = h.stable_mass(0, [1.25, 20.0]).unwrap();
        let lo = lo.unwrap();
        assert!(lo > 5.0 && lo < 7.0, "{lo}");
        assert!(hi.is_none(), "{hi:?}");
        assert!(h.mpc_radius(lo - 2.0 * MASS_RESOLUTION, 0) > 1.0 + RHO_TOLERANCE);
        assert!(h.mpc_radius(lo, 0) <= 1.0 + RHO_TOLERANCE);
    }

    /// A delay only removes phase: the margin at 7 kg is finite, and every delay beyond it
    /// up to a few samples more is unstable too.
    #[test]
    fn delay_margin_is_the_last_stable_delay() {
        let (_, h) = paper();
        let d = h.delay_margin(7.0);
        assert!((0..MAX_DELAY as i64).contains(&d), "{d}");
        for extra in 1..=3 {
            assert!(h.mpc_radius(7.0, d as usize + extra) > 1.0 + RHO_TOLERANCE);
        }
        assert_eq!(h.delay_margin(5.0), -1);
    }

    /// The bandwidths are the feedback's: the paper's outer and inner poles are close (≈ 21
    /// and 24 rad/s), and the −3 dB figures keep that order and closeness.
    #[test]
    fn paper_bandwidths_are_close_together() {
        let (_, h) = paper();
        let t = h.bandwidth(false).unwrap();
        let r = h.bandwidth(true).unwrap();
        assert!(t > 10.0 && t < 40.0, "{t}");
        assert!(r > t && r < 3.0 * t, "{t} {r}");
    }

    /// No observer channel: the prediction says so instead of guessing.
    #[test]
    fn observer_predictions_cover_every_case() {
        let (d, h) = paper();
        assert!(matches!(
            h.predict(&d.spec, ObserverKind::None, 7.0, 0),
            ObserverPrediction::NotModelled(_)
        ));
        // Unstable MPC at 5 kg: the quasi-linear loop is unstable at large amplitudes too.
        assert_eq!(
            h.predict(&d.spec, ObserverKind::Stsmdo, 5.0, 0),
            ObserverPrediction::Diverges
        );
        match h.predict(&d.spec, ObserverKind::Stsmdo, 7.0, 0) {
            ObserverPrediction::Cycle(c) => {
                assert!(
                    c.frequency > 0.0 && c.ripple > 0.0 && c.ripple.is_finite(),
                    "{c:?}"
                );
            }
            other => panic!("{other:?}"),
        }
        let mut semi = d.spec.clone();
        semi.observer.discretization = quadctl_spec::Discretization::SemiImplicit;
        assert!(matches!(
            h.predict(&semi, ObserverKind::Stsmdo, 7.0, 0),
            ObserverPrediction::NotModelled(_)
        ));
    }
}
