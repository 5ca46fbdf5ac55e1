//! The sampled hover loop of one design as a linear map: the plant's exact discretisation,
//! one sample of the linearised controller, the loop's matrix and its spectral radius.

use nalgebra::DMatrix;
use quadctl_spec::ObserverInput;

use super::first_move::LawGains;
use super::layout::{BUF, ETA, MEAS, OBS, OBS_STATES, OMEGA, P, PLANT, UR, UT, V, W};
use super::{Channel, GROUPS};
use crate::design::stability::eigenvalues;
use crate::design::{c2d, Design};

/// One sample of the linearised controller (see `HoverLoop::control`).
pub(super) struct Control {
    /// u_mpc of the translational law after this sample's move.
    pub(super) u_mpc_t: [f64; 3],
    /// u_mpc of the rotational law after this sample's move.
    pub(super) u_mpc_r: [f64; 3],
    /// u_r = u_mpc,r − d̂_r, what the rotational observer integrates.
    pub(super) u_r: [f64; 3],
    /// The wrench command (T, M).
    pub(super) wrench: [f64; 4],
    /// What the translational observer integrates (`observer.input`).
    pub(super) obs_t: [f64; 3],
}

/// The hover loop of one design: everything but the truth mass, the delay and the observer
/// channels, which each evaluation chooses.
#[derive(Debug, Clone)]
pub struct HoverLoop {
    /// The translational law's first-move gains.
    pub(super) translation: LawGains,
    /// The rotational law's first-move gains.
    pub(super) rotation: LawGains,
    /// Translational and rotational nominal (A, B) and gains, for the bandwidths.
    pub(super) nominal: [(DMatrix<f64>, DMatrix<f64>); 2],
    /// Sample time T_s, s.
    pub(super) ts: f64,
    /// The model mass m, kg.
    pub(super) mass: f64,
    /// The model inertia J (diagonal), kg·m².
    pub(super) inertia: [f64; 3],
    /// The model drag k_d, kg/s.
    pub(super) drag: f64,
    /// Gravity g, m/s².
    pub(super) gravity: f64,
    /// Rotor time constant τ, s.
    pub(super) tau: f64,
    /// Whether the translational observer integrates the realised acceleration
    /// (`observer.input`) rather than the commanded u_t.
    pub(super) realized: bool,
    /// The allocation diag(b)·G⁻¹ (or diag(b)·G⁺): one row a rotor, the rotor's force of a
    /// wrench (T, Mx, My, Mz), as the controller applies it.
    pub(super) allocation: Vec<[f64; 4]>,
}

/// The rows of the spec's allocation, for any of its rotor counts (none for another).
fn allocation_rows(spec: &quadctl_spec::Spec) -> Vec<[f64; 4]> {
    match spec.vehicle.rotors.len() {
        4 => spec.core_params().vehicle.mixer.inverse.to_vec(),
        6 => spec
            .core_params_for::<6>()
            .map(|p| p.vehicle.mixer.inverse.to_vec())
            .unwrap_or_default(),
        8 => spec
            .core_params_for::<8>()
            .map(|p| p.vehicle.mixer.inverse.to_vec())
            .unwrap_or_default(),
        _ => Vec::new(),
    }
}

impl HoverLoop {
    /// The rotor forces of wrench `w` = (T, Mx, My, Mz): each row's sum over its nonzero
    /// entries in order, as the runtime's allocation sums them.
    pub(super) fn rotor_forces(&self, w: &[f64]) -> Vec<f64> {
        self.allocation
            .iter()
            .map(|row| {
                row.iter().zip(w).fold(
                    0.0,
                    |acc, (&e, &x)| if e != 0.0 { acc + e * x } else { acc },
                )
            })
            .collect()
    }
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
            allocation: allocation_rows(&design.spec),
        }
    }

    /// The plant's exact ZOH discretisation at T_s for truth mass `mt`: (A_d, B_d) over the
    /// 16 states (p, v, η, ω, W) and the 4 wrench commands.
    pub(super) fn plant(&self, mt: f64) -> Option<(DMatrix<f64>, DMatrix<f64>)> {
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
    pub(super) fn control(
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

    /// The spectral radius of the loop for `mt`, `delay` and `channels`, over the four groups
    /// (∞ when it cannot be computed).
    pub fn spectral_radius(&self, mt: f64, delay: usize, channels: &[Channel; 6]) -> f64 {
        let Some(loops) = self.group_loops(mt, delay, channels) else {
            return f64::INFINITY;
        };
        loops.iter().map(radius).fold(0.0, f64::max)
    }

    /// The spectral radius with no observer (the exact linear figure).
    pub fn mpc_radius(&self, mt: f64, delay: usize) -> f64 {
        self.spectral_radius(mt, delay, &[Channel::Off; 6])
    }

    /// Each group's closed loop (in the order of [`GROUPS`]): the rows and columns of
    /// [`HoverLoop::matrix`] for truth mass `mt`, `delay` samples and `channels` that
    /// [`HoverLoop::group_states`] gives the group, s_g(k+1) = a·s_g(k). `None` when
    /// [`HoverLoop::matrix`] is.
    pub(crate) fn group_loops(
        &self,
        mt: f64,
        delay: usize,
        channels: &[Channel; 6],
    ) -> Option<Vec<DMatrix<f64>>> {
        let m = self.matrix(mt, delay, channels)?;
        Some(
            GROUPS
                .iter()
                .map(|group| submatrix(&m, &Self::group_states(group, delay)))
                .collect(),
        )
    }
}

/// The rows and columns `idx` of `m`.
pub(super) fn submatrix(m: &DMatrix<f64>, idx: &[usize]) -> DMatrix<f64> {
    DMatrix::from_fn(idx.len(), idx.len(), |i, j| m[(idx[i], idx[j])])
}

/// The largest eigenvalue modulus (∞ when it cannot be computed). States that nothing reads
/// (a zero column) or that are always zero (a zero row) only add eigenvalues 0; they are
/// dropped first, which keeps the Schur iteration on the part that matters.
pub(super) fn radius(m: &DMatrix<f64>) -> f64 {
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
