//! The text `quadctl check` prints of an [`Analysis`].

use super::{Analysis, MASS_SEARCH_FACTOR};

/// A stable interval of masses in words.
pub(super) fn interval(s: Option<[Option<f64>; 2]>) -> String {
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
}
