//! Thrust authority: whether the rotors can carry the certified masses through the tilts the
//! attitude command allows.
//!
//! The rotors at ω_max give T_max = 4·b·ω_max². Holding altitude at tilt θ takes m·g/cos θ, and
//! the attitude command goes up to `inversion.max_tilt`, so the heaviest certified truth mass
//! `analysis.mass[1]` needs `T_need = m_hi·g / cos(max_tilt)` (a horizontal acceleration of
//! g·tan(max_tilt) at constant height). The reserve is T_max / T_need; below 1 a certified
//! manoeuvre would saturate every rotor.

use quadctl_spec::Spec;

/// The thrust the rotors give against the thrust the certified envelope needs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Authority {
    /// 4·b·ω_max², N.
    pub thrust_max: f64,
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
        Authority {
            thrust_max: 4.0 * v.lift_coefficient * v.rotor_speed_max * v.rotor_speed_max,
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
            "rotors give 4*b*w_max^2 = {:.2} N; {} kg at the {} rad tilt limit needs {:.2} N \
             (hover {:.2} N): reserve {:.2}x, {}",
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
}
