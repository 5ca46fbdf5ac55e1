//! A validated spec as the runtime core's parameters: the one mapping from spec to
//! [`CoreParams`] (codegen prints its tokens from this value; the reference and the CLI build
//! their cores with it).

use quadctl_runtime as rt;

use crate::model::Spec;

impl Spec {
    /// `inversion.feedforward_lead` in whole samples, at least one (the acceleration is taken
    /// by a central difference about that sample); 0 without feed-forward.
    pub fn feedforward_lead_samples(&self) -> u32 {
        if self.inversion.feedforward == rt::Feedforward::None {
            return 0;
        }
        let samples = (self.inversion.feedforward_lead / self.sample_time).round();
        // The validator bounds the lead by 10 s and Ts from below by 1e-5 s: ≤ 1e6 samples.
        (samples as u32).max(1)
    }

    /// The runtime core's parameters of a four-rotor spec (see [`Self::core_params_for`]; a
    /// spec of another count gets a mixer of NaN).
    ///
    /// ```
    /// let params = quadctl_spec::Spec::paper().core_params();
    /// assert_eq!(params.vehicle.mass, 5.0);
    /// assert_eq!(params.observer.kind, quadctl_runtime::ObserverKind::Astsmdo);
    /// ```
    pub fn core_params(&self) -> rt::CoreParams {
        self.core_params_of()
    }

    /// The runtime core's parameters for a spec of `N` rotors: vehicle (with G and G⁻¹, or
    /// G⁺, of its rotors, computed here once for the generated code and the in-memory design
    /// alike), observer, inversion, T_s. `None` when the spec has another number of rotors.
    pub fn core_params_for<const N: usize>(&self) -> Option<rt::CoreParams<f64, N>> {
        (self.vehicle.rotors.len() == N).then(|| self.core_params_of())
    }

    /// [`Self::core_params_for`] without the count check: a mixer of NaN for another count.
    fn core_params_of<const N: usize>(&self) -> rt::CoreParams<f64, N> {
        let v = &self.vehicle;
        let o = &self.observer;
        // The validator bounds substeps by MAX_SUBSTEPS, far inside u32.
        debug_assert!(o.substeps <= crate::MAX_SUBSTEPS);
        rt::CoreParams {
            sample_time: self.sample_time,
            vehicle: rt::VehicleParams {
                mass: v.mass,
                arm_length: v.arm_length,
                inertia: v.inertia,
                drag: v.drag,
                lift_coefficient: v.lift_coefficient,
                torque_coefficient: v.torque_coefficient,
                gravity: v.gravity,
                rotor_speed_max: v.rotor_speed_max,
                mixer: crate::geometry::mixer_of(&v.rotors),
            },
            observer: rt::ObserverParams {
                kind: o.kind,
                substeps: u32::try_from(o.substeps).unwrap_or(rt::MAX_SUBSTEPS),
                discretization: o.discretization,
                smdo_alpha: o.smdo_alpha,
                stsmdo_alpha1: o.stsmdo_alpha1,
                stsmdo_alpha2: o.stsmdo_alpha2,
                kappa1: o.astsmdo_kappa1,
                kappa2: o.astsmdo_kappa2,
                alpha_m: o.astsmdo_alpha_m,
                mu: o.astsmdo_mu,
                lambda: o.astsmdo_lambda,
                alpha1_init: o.astsmdo_alpha1_init,
                alpha1_max: o.astsmdo_alpha1_max,
                d_hat_max: o.d_hat_max,
                smdo_filter: o.smdo_filter,
                input: o.input,
            },
            thrust: self.inversion.thrust,
            max_tilt: self.inversion.max_tilt,
            feedforward: self.inversion.feedforward,
            feedforward_lead: self.feedforward_lead_samples(),
        }
    }
}
