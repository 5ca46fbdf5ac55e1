//! The spec's nonlinear-core settings as a `CoreParams` constant expression: the tokens of
//! the value [`Spec::core_params`] gives, field by field.

use proc_macro2::{Literal, TokenStream};
use quadctl_runtime as rt;
use quadctl_spec::Spec;
use quote::quote;

use super::literal::{float_tokens, vector_in};
use crate::Error;

/// `RT::CoreParams { .. }` for `spec`, with `rt` the runtime crate's path and `F` the
/// spec's precision (an f32 value is the f32 nearest to the spec's, as
/// [`rt::CoreParams::cast`] gives it).
pub fn core_params_tokens(spec: &Spec, rt: &TokenStream) -> Result<TokenStream, Error> {
    let p = spec.core_params();
    let v = &p.vehicle;
    let o = &p.observer;
    let precision = spec.precision;
    let f = |x: f64| float_tokens(x, precision);
    let vector = |x: &[f64; 3]| vector_in(x, precision);
    let kind = match o.kind {
        rt::ObserverKind::None => quote!(None),
        rt::ObserverKind::Smdo => quote!(Smdo),
        rt::ObserverKind::Stsmdo => quote!(Stsmdo),
        rt::ObserverKind::Astsmdo => quote!(Astsmdo),
    };
    let discretization = match o.discretization {
        rt::Discretization::Euler => quote!(Euler),
        rt::Discretization::SemiImplicit => quote!(SemiImplicit),
    };
    let thrust = match p.thrust {
        rt::ThrustMode::Projection => quote!(Projection),
        rt::ThrustMode::Norm => quote!(Norm),
    };
    let feedforward = match p.feedforward {
        rt::Feedforward::None => quote!(None),
        rt::Feedforward::Acceleration => quote!(Acceleration),
    };
    let input = match o.input {
        rt::ObserverInput::Commanded => quote!(Commanded),
        rt::ObserverInput::Realized => quote!(Realized),
    };
    let substeps = Literal::u32_unsuffixed(o.substeps);
    let (ts, mass, arm, inertia, drag) = (
        f(p.sample_time),
        f(v.mass),
        f(v.arm_length),
        vector(&v.inertia),
        f(v.drag),
    );
    let (lift, yaw, g, wmax) = (
        f(v.lift_coefficient),
        f(v.torque_coefficient),
        f(v.gravity),
        f(v.rotor_speed_max),
    );
    let mixer = match spec.vehicle.rotors.len() {
        4 => mixer_tokens(&v.mixer, precision, rt),
        6 => mixer_of::<6>(spec, precision, rt)?,
        8 => mixer_of::<8>(spec, precision, rt)?,
        n => return Err(rotor_count(n)),
    };
    let (alpha, a1, a2) = (f(o.smdo_alpha), f(o.stsmdo_alpha1), f(o.stsmdo_alpha2));
    let (k1, k2, am, mu, lam) = (f(o.kappa1), f(o.kappa2), f(o.alpha_m), f(o.mu), f(o.lambda));
    let (a1_init, a1_max, dmax) = (f(o.alpha1_init), f(o.alpha1_max), f(o.d_hat_max));
    let tilt = f(p.max_tilt);
    let lead = Literal::u32_unsuffixed(p.feedforward_lead);
    let smdo_filter = f(o.smdo_filter);
    Ok(quote! {
        #rt::CoreParams {
            sample_time: #ts,
            vehicle: #rt::VehicleParams {
                mass: #mass,
                arm_length: #arm,
                inertia: #inertia,
                drag: #drag,
                lift_coefficient: #lift,
                torque_coefficient: #yaw,
                gravity: #g,
                rotor_speed_max: #wmax,
                mixer: #mixer,
            },
            observer: #rt::ObserverParams {
                kind: #rt::ObserverKind::#kind,
                substeps: #substeps,
                discretization: #rt::Discretization::#discretization,
                smdo_alpha: #alpha,
                stsmdo_alpha1: #a1,
                stsmdo_alpha2: #a2,
                kappa1: #k1,
                kappa2: #k2,
                alpha_m: #am,
                mu: #mu,
                lambda: #lam,
                alpha1_init: #a1_init,
                alpha1_max: #a1_max,
                smdo_filter: #smdo_filter,
                input: #rt::ObserverInput::#input,
                d_hat_max: #dmax,
            },
            thrust: #rt::ThrustMode::#thrust,
            max_tilt: #tilt,
            feedforward: #rt::Feedforward::#feedforward,
            feedforward_lead: #lead,
        }
    })
}

/// The error of a spec of `n` rotors (the reader admits 4, 6 and 8 only).
fn rotor_count(n: usize) -> Error {
    Error::Design {
        key: "vehicle.rotor".to_string(),
        message: format!("4, 6 or 8 rotors, not {n}"),
    }
}

/// [`mixer_tokens`] of the `N`-rotor mixer of `spec`.
fn mixer_of<const N: usize>(
    spec: &Spec,
    precision: quadctl_spec::Precision,
    rt: &TokenStream,
) -> Result<TokenStream, Error> {
    let p = spec
        .core_params_for::<N>()
        .ok_or_else(|| rotor_count(spec.vehicle.rotors.len()))?;
    Ok(mixer_tokens(&p.vehicle.mixer, precision, rt))
}

/// The generic arguments after the float type for a spec's rotor count: none for four (the
/// runtime's default), `, N` otherwise.
pub(crate) fn rotor_generic(spec: &Spec) -> TokenStream {
    match spec.vehicle.rotors.len() {
        4 => quote!(),
        n => {
            let n = Literal::usize_unsuffixed(n);
            quote!(, #n)
        }
    }
}

/// `RT::Mixer { .. }`: G (row factors and rows) and diag(b)·G⁻¹ (or diag(b)·G⁺) as the design
/// computed them.
fn mixer_tokens<const N: usize>(
    m: &rt::Mixer<f64, N>,
    precision: quadctl_spec::Precision,
    rt: &TokenStream,
) -> TokenStream {
    let f = |x: f64| float_tokens(x, precision);
    let row = |r: &[f64]| {
        let items = r.iter().map(|&x| f(x));
        quote!([#(#items),*])
    };
    let scale = row(&m.g_scale);
    let g = m.g.iter().map(|r| row(r));
    let inverse = m.inverse.iter().map(|r| row(r));
    let inv_lift = row(&m.inv_lift);
    let form = match m.form {
        rt::MixerForm::Plus => quote!(Plus),
        rt::MixerForm::X => quote!(X),
        rt::MixerForm::Dense => quote!(Dense),
    };
    quote! {
        #rt::Mixer {
            g_scale: #scale,
            g: [#(#g),*],
            inverse: [#(#inverse),*],
            inv_lift: #inv_lift,
            form: #rt::MixerForm::#form,
        }
    }
}
