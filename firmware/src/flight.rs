//! A recorded flight: the measurements a controller was given and the set-points it was shown.

use quadctl_runtime::{Measurement, Real};

/// Measurements at samples k = 0..steps, each (p, v, η, ω), and the set-points s_p(j),
/// j = 0..steps + H_p, so that the preview at sample k is s_p(k..=k+H_p); in the float type
/// of the controller that flies them.
#[derive(Debug, Clone, Copy)]
pub struct Flight<F: 'static = f64> {
    /// Scenario name.
    pub name: &'static str,
    /// (p, v, η, ω) per sample.
    pub measurements: &'static [[F; 12]],
    /// s_p(j) per sample, H_p more than there are measurements.
    pub setpoints: &'static [[F; 3]],
}

impl<F: Real> Flight<F> {
    /// Number of recorded samples.
    pub fn steps(&self) -> usize {
        self.measurements.len()
    }

    /// The measurement at sample `k` (`None` past the end).
    pub fn measurement(&self, k: usize) -> Option<Measurement<F>> {
        let m = self.measurements.get(k)?;
        Some(Measurement {
            p: [m[0], m[1], m[2]],
            v: [m[3], m[4], m[5]],
            eta: [m[6], m[7], m[8]],
            omega: [m[9], m[10], m[11]],
        })
    }

    /// The preview at sample `k`: s_p(k), .., s_p(k + hp), shorter at the end of the table
    /// (a controller holds the last point).
    pub fn preview(&self, k: usize, hp: usize) -> &'static [[F; 3]] {
        let rest = self.setpoints.get(k..).unwrap_or(&[]);
        rest.get(..hp.saturating_add(1)).unwrap_or(rest)
    }
}
