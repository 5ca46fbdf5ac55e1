//! Harmonic balance: with each observer's nonlinearity replaced by its describing function
//! (`describing`), a limit cycle predicted where the quasi-linear loop has an eigenvalue on
//! the unit circle, and the ASTSMDO's gain where its adaptation settles.

use nalgebra::{Complex, DMatrix, DVector};
use quadctl_spec::{ObserverKind, Spec};

use super::describing::ObserverGains;
use super::layout::{BUF, ETA, MEAS, OBS, OBS_STATES, OMEGA, P, V, W};
use super::model::{radius, submatrix};
use super::{Channel, Group, HoverLoop, GROUPS, RHO_TOLERANCE};
use crate::design::stability::eigenvalues;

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
                let ripple = if c.ripple.is_finite() {
                    format!("~{} N RMS", quadctl_spec::shown::fixed(c.ripple, 3))
                } else {
                    "unbounded".to_string()
                };
                let mut line = format!(
                    "limit cycle in the {} group at {:.2} Hz, sigma amplitude {}, rotor thrust ripple {ripple}",
                    c.group,
                    c.frequency,
                    sigma.join(" / "),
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
