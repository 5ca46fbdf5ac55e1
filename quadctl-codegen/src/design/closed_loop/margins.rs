//! How far the truth mass and the measurement delay may stray with no observer: the stable
//! interval of truth masses and the delay margin, both exact for the linearisation.

use super::{HoverLoop, RHO_TOLERANCE};

/// Largest delay the delay margin searches, samples.
pub const MAX_DELAY: usize = 20;

/// The truth masses searched for the stable interval: this factor below and above the model
/// mass (and the certified range, when it reaches further).
pub const MASS_SEARCH_FACTOR: f64 = 4.0;

/// Resolution of the stable interval's ends, kg.
pub const MASS_RESOLUTION: f64 = 1e-3;

impl HoverLoop {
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
