//! The sampled loop simulated with the runtime's own observers (every kind, discretisation
//! and substep count) about the linearised vehicle and laws: the observers' steady state and
//! the rotor ripple it causes.

use nalgebra::DVector;
use quadctl_spec::{ObserverKind, Spec};

use super::layout::{ETA, MEAS, OMEGA, P, PLANT, V, W};
use super::HoverLoop;

/// Length of the observer simulation, s.
pub const SIMULATION_TIME: f64 = 60.0;
/// The simulation is scored from this time on, s (the start's transient excluded).
pub const SIMULATION_SCORED_FROM: f64 = 30.0;

/// What the sampled simulation of the linearised loop with the runtime's own observers shows
/// in its steady state.
#[derive(Debug, Clone, PartialEq)]
pub struct ObserverSimulation {
    /// The simulated loop left the linear range (a state beyond 1e3) or stopped being finite,
    /// or its rotor forces did (a vehicle whose allocation needs unbounded forces): then
    /// `ripple` is infinite.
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
        let mut forces: Vec<Vec<f64>> = Vec::with_capacity(steps);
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
            let f = self.rotor_forces(w);
            if !f.iter().all(|v| v.is_finite()) {
                diverged = true;
                break;
            }
            forces.push(f);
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
        if !ripple.is_finite() {
            // Finite forces whose spread overflows: as unbounded as the above.
            return Some(ObserverSimulation {
                diverged: true,
                ripple: f64::INFINITY,
                frequency: 0.0,
                sigma: [f64::INFINITY; 6],
                alpha1,
            });
        }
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
fn ripple_of(forces: &[Vec<f64>], from: usize, half: usize, h: f64) -> (f64, f64) {
    let n = forces.len();
    let mut best = (0.0, 0.0);
    let rotors = forces.first().map_or(0, Vec::len);
    for r in 0..rotors {
        let f: Vec<f64> = forces
            .iter()
            .map(|x| x.get(r).copied().unwrap_or(0.0))
            .collect();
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

impl ObserverSimulation {
    /// One line: what the simulation shows.
    pub fn describe(&self) -> String {
        if self.diverged {
            return "diverges".to_string();
        }
        let sigma = self.sigma.iter().copied().fold(0.0, f64::max);
        format!(
            "rotor thrust ripple {} N RMS at {:.2} Hz, largest |sigma| {:.2e}",
            quadctl_spec::shown::fixed(self.ripple, 3),
            self.frequency,
            sigma
        )
    }
}
