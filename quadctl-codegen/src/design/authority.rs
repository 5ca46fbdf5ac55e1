//! Thrust authority: whether the rotors can carry the certified masses through the tilts the
//! attitude command allows.
//!
//! The rotors at ω_max give T_max = Σ_i b_i·ω_max² (n·b·ω_max² for n rotors of one lift
//! coefficient b). Holding altitude at tilt θ takes m·g/cos θ, and
//! the attitude command goes up to `inversion.max_tilt`, so the heaviest certified truth mass
//! `analysis.mass[1]` needs `T_need = m_hi·g / cos(max_tilt)` (a horizontal acceleration of
//! g·tan(max_tilt) at constant height). The reserve is T_max / T_need; below 1 a certified
//! manoeuvre would saturate every rotor.

use quadctl_spec::Spec;

/// The thrust the rotors give against the thrust the certified envelope needs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Authority {
    /// Σ_i b_i·ω_max² over the rotors, N.
    pub thrust_max: f64,
    /// How `thrust_max` is formed, for messages: `"4*b*w_max^2"` for four rotors of one lift
    /// coefficient, `"sum of b_i*w_max^2"` when they differ.
    pub formula: &'static str,
    /// m_hi·g, the hover thrust of the heaviest certified mass, N.
    pub hover_thrust: f64,
    /// m_hi·g / cos(max_tilt), N.
    pub thrust_needed: f64,
    /// The tilt of the envelope, rad (`inversion.max_tilt`).
    pub max_tilt: f64,
    /// The heaviest certified mass, kg.
    pub mass: f64,
}

impl Authority {
    /// The authority of `spec`'s vehicle over `mass_range` (kg).
    pub fn new(spec: &Spec, mass_range: [f64; 2]) -> Self {
        let v = &spec.vehicle;
        let mass = mass_range[1];
        let hover_thrust = mass * v.gravity;
        let max_tilt = spec.inversion.max_tilt;
        let w2 = v.rotor_speed_max * v.rotor_speed_max;
        let n = v.rotors.len();
        let first = v
            .rotors
            .first()
            .map_or(v.lift_coefficient, |r| r.lift_coefficient);
        let uniform = v.rotors.iter().all(|r| r.lift_coefficient == first);
        let (thrust_max, formula) = if uniform {
            // In the order 4·b·ω·ω of the four-rotor figure it replaces.
            let w = v.rotor_speed_max;
            let formula = match n {
                4 => "4*b*w_max^2",
                6 => "6*b*w_max^2",
                8 => "8*b*w_max^2",
                _ => "n*b*w_max^2",
            };
            (n as f64 * first * w * w, formula)
        } else {
            let sum: f64 = v.rotors.iter().map(|r| r.lift_coefficient * w2).sum();
            (sum, "sum of b_i*w_max^2")
        };
        Authority {
            thrust_max,
            formula,
            hover_thrust,
            thrust_needed: hover_thrust / max_tilt.cos(),
            max_tilt,
            mass,
        }
    }

    /// T_max / T_need: at least 1 when the envelope is within the rotors' limits.
    pub fn reserve(&self) -> f64 {
        self.thrust_max / self.thrust_needed
    }

    /// Whether the envelope is within the rotors' limits (false for a non-finite figure too).
    pub fn sufficient(&self) -> bool {
        self.reserve() >= 1.0
    }

    /// One line for `quadctl check`.
    pub fn describe(&self) -> String {
        format!(
            "rotors give {} = {:.2} N; {} kg at the {} rad tilt limit needs {:.2} N \
             (hover {:.2} N): reserve {:.2}x, {}",
            self.formula,
            self.thrust_max,
            self.mass,
            self.max_tilt,
            self.thrust_needed,
            self.hover_thrust,
            self.reserve(),
            if self.sufficient() {
                "ok"
            } else {
                "NOT ENOUGH"
            }
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_paper_vehicle_carries_ten_kilograms_at_its_tilt_limit() {
        let spec = Spec::paper();
        let a = Authority::new(&spec, [4.0, 10.0]);
        // 4 · 3e-6 · 4000² = 192 N against 10 · 9.81 / cos 0.6 = 118.9 N.
        assert!((a.thrust_max - 192.0).abs() < 1e-9);
        assert!((a.thrust_needed - 98.1 / 0.6f64.cos()).abs() < 1e-9);
        assert!(a.sufficient(), "{}", a.describe());
        // Twenty kilograms at that tilt would take 237.8 N: more than the rotors give.
        assert!(!Authority::new(&spec, [4.0, 20.0]).sufficient());
    }

    #[test]
    fn slow_rotors_are_not_enough() {
        let mut spec = Spec::paper();
        spec.vehicle.rotor_speed_max = 2200.0;
        // 4 · 3e-6 · 2200² = 58.1 N: lifts 5 kg (49.05 N) but not at 0.6 rad (59.5 N).
        let a = Authority::new(&spec, [5.0, 5.0]);
        assert!(a.thrust_max > a.hover_thrust && !a.sufficient(), "{a:?}");
        assert!(a.describe().contains("NOT ENOUGH"));
    }

    #[test]
    fn every_rotor_counts_with_its_own_coefficient() {
        let mut spec = Spec::paper();
        let w2 = 4000.0f64 * 4000.0;
        // Six rotors of the paper's b: 6 · 3e-6 · 4000² = 288 N.
        spec.vehicle.rotors =
            quadctl_spec::layout_rotors(quadctl_spec::Layout::HexX, 0.5, 3.0e-6, 1.0e-7)
                .expect("named layout");
        let a = Authority::new(&spec, [4.0, 10.0]);
        assert!((a.thrust_max - 288.0).abs() < 1e-9, "{a:?}");
        assert!(a.describe().contains("6*b*w_max^2"));
        // One rotor 20 % weaker: 288 − 0.2 · 48 N.
        spec.vehicle.rotors[2].lift_coefficient = 0.8 * 3.0e-6;
        let a = Authority::new(&spec, [4.0, 10.0]);
        assert!(
            (a.thrust_max - (288.0 - 0.2 * 3.0e-6 * w2)).abs() < 1e-9,
            "{a:?}"
        );
        assert!(a.describe().contains("sum of b_i"));
    }
}
