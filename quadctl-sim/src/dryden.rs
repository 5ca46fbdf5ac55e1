//! Dryden turbulence, low altitude (h < 1000 ft), MIL-F-8785C and MIL-HDBK-1797 forms.
//!
//! **Scale lengths and intensities** (8785C, h in ft, floored at 10 ft, capped at 1000 ft,
//! the upper limit of the low-altitude model; this crate has no medium/high-altitude model):
//! L_w = h, L_u = L_v = h/(0.177 + 0.000823 h)^1.2; σ_w = 0.1·W20,
//! σ_u = σ_v = σ_w/(0.177 + 0.000823 h)^0.4. MIL-HDBK-1797 states the same turbulence with
//! its own lengths, 2L_w = h and L_u = 2L_v, and writes 2L in place of L in the v and w forms,
//! so its low-altitude spectra are identical to 8785C's: the option changes the bookkeeping
//! (which L is reported, which formula it goes into), not the flight.
//!
//! **Shaping filters** (time constant τ = L/V, V the airspeed):
//! H_u = σ_u·√(2L_u/(πV))/(1 + τ_u s); H_v = σ_v·√(L_v/(πV))·(1 + √3 τ_v s)/(1 + τ_v s)²,
//! H_w likewise. |H(jω)|² is the one-sided PSD Φ(ω) in (m/s)²/(rad/s), ∫₀^∞ Φ dω = σ².
//!
//! **Discretisation**: exact. Each filter is a linear SDE ẋ = A x + B ξ driven by white
//! noise of intensity π (so that the output variance is ∫₀^∞ |H|² dω = σ²); over one step
//! dt, x ← e^{A dt} x + w with w ~ N(0, Q_d), Q_d = π ∫₀^dt e^{As} B Bᵀ e^{Aᵀs} ds in closed
//! form. The filters are strictly proper, so the samples have exactly the statistics of the
//! continuous process at the sample times: the variance does not depend on dt. The state
//! starts from the stationary distribution, so there is no start-up transient.
//!
//! **Axes**: u along inertial x, v along inertial y, w along inertial z (up). The gust is
//! added to the scenario's mean wind. `gust_scale` (faults) multiplies every σ.
//! The altitude used is the scenario's fixed `wind.altitude`, not the vehicle's.

use core::f64::consts::PI;

use quadctl_spec::{Wind, WindModel};

use crate::error::{finite, non_negative, positive, SimError};
use crate::rng::Rng;

/// Metres per foot.
const FT: f64 = 0.3048;
/// The low-altitude model's range in ft (floor and upper limit).
const H_MIN_FT: f64 = 10.0;
const H_MAX_FT: f64 = 1000.0;
/// RNG stream of the wind (the measurement noise uses another).
pub(crate) const WIND_STREAM: u64 = 0x57494E44; // "WIND"

fn altitude_ft(h_m: f64) -> f64 {
    let h = h_m / FT;
    // NaN compares false everywhere: send it to the floor rather than downstream.
    if h.is_nan() {
        H_MIN_FT
    } else {
        h.clamp(H_MIN_FT, H_MAX_FT)
    }
}

/// MIL-F-8785C low-altitude scale lengths [L_u, L_v, L_w] in m for an altitude in m.
pub fn scale_lengths(h_m: f64) -> [f64; 3] {
    let h = altitude_ft(h_m);
    let lu = h / libm::pow(0.177 + 0.000823 * h, 1.2);
    [lu * FT, lu * FT, h * FT]
}

/// MIL-HDBK-1797 low-altitude scale lengths [L_u, L_v, L_w] in m (L_u as 8785C, L_v = L_u/2,
/// L_w = h/2); used in its forms with 2L, which makes the spectra equal to 8785C's.
pub fn scale_lengths_1797(h_m: f64) -> [f64; 3] {
    let [lu, _, lw] = scale_lengths(h_m);
    [lu, lu / 2.0, lw / 2.0]
}

/// Low-altitude turbulence intensities [σ_u, σ_v, σ_w] in m/s for an altitude in m and the
/// wind speed at 20 ft, W20, in m/s (both specifications agree).
pub fn intensities(h_m: f64, w20: f64) -> [f64; 3] {
    let h = altitude_ft(h_m);
    let sw = 0.1 * w20;
    let su = sw / libm::pow(0.177 + 0.000823 * h, 0.4);
    [su, su, sw]
}

/// One-sided PSD of the longitudinal (u) gust, (m/s)²/(rad/s), at ω rad/s:
/// σ²·(2L/(πV))/(1 + (Lω/V)²). Same in both specifications.
pub fn psd_longitudinal(omega: f64, sigma: f64, l: f64, v: f64) -> f64 {
    let x = l * omega / v;
    sigma * sigma * 2.0 * l / (PI * v) / (1.0 + x * x)
}

/// One-sided PSD of a transverse (v or w) gust, 8785C form with the 8785C L:
/// σ²·(L/(πV))·(1 + 3(Lω/V)²)/(1 + (Lω/V)²)².
pub fn psd_transverse(omega: f64, sigma: f64, l: f64, v: f64) -> f64 {
    let x = l * omega / v;
    let d = 1.0 + x * x;
    sigma * sigma * l / (PI * v) * (1.0 + 3.0 * x * x) / (d * d)
}

/// One-sided PSD of a transverse gust, MIL-HDBK-1797 form with the 1797 L:
/// σ²·(2L/(πV))·(1 + 12(Lω/V)²)/(1 + 4(Lω/V)²)².
pub fn psd_transverse_1797(omega: f64, sigma: f64, l: f64, v: f64) -> f64 {
    psd_transverse(omega, sigma, 2.0 * l, v)
}

/// Autocorrelation of the longitudinal gust at lag τ s: σ²·e^{−V|τ|/L}.
pub fn autocorrelation_longitudinal(tau: f64, sigma: f64, l: f64, v: f64) -> f64 {
    sigma * sigma * libm::exp(-v * tau.abs() / l)
}

/// Autocorrelation of a transverse gust (8785C L) at lag τ s: σ²·(1 − ξ/(2L))·e^{−ξ/L},
/// ξ = V|τ|. It crosses zero at τ = 2L/V (the Fourier pair of [`psd_transverse`]).
pub fn autocorrelation_transverse(tau: f64, sigma: f64, l: f64, v: f64) -> f64 {
    let xi = v * tau.abs();
    sigma * sigma * (1.0 - xi / (2.0 * l)) * libm::exp(-xi / l)
}

/// The turbulence a scenario asks for, in SI units, after `gust_scale`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Turbulence {
    /// Which form.
    pub model: WindModel,
    /// [σ_u, σ_v, σ_w], m/s (already multiplied by `gust_scale`).
    pub sigma: [f64; 3],
    /// Scale lengths [L_u, L_v, L_w] in m, as the model's specification defines them.
    pub length: [f64; 3],
    /// Airspeed V, m/s.
    pub airspeed: f64,
}

impl Turbulence {
    /// From the scenario's wind and the fault multiplier on σ.
    pub fn new(wind: &Wind, gust_scale: f64) -> Result<Self, SimError> {
        finite("wind.altitude", wind.altitude)?;
        non_negative("wind.w20", wind.w20)?;
        non_negative("faults.gust_scale", gust_scale)?;
        if wind.model != WindModel::None {
            positive("wind.airspeed", wind.airspeed)?;
            // τ = L/V: a vanishing airspeed makes the filters' time constants overflow and the
            // gusts NaN, a huge one makes them white noise the plant step cannot resolve.
            if !(MIN_AIRSPEED..=MAX_AIRSPEED).contains(&wind.airspeed) {
                return Err(SimError::InvalidParameter {
                    name: "wind.airspeed",
                    value: wind.airspeed,
                    expected: "an airspeed in 0.1..=1000 m/s",
                });
            }
        }
        let s = intensities(wind.altitude, wind.w20);
        let length = match wind.model {
            WindModel::Dryden1797 => scale_lengths_1797(wind.altitude),
            _ => scale_lengths(wind.altitude),
        };
        let sigma = match wind.model {
            WindModel::None => [0.0; 3],
            _ => [s[0] * gust_scale, s[1] * gust_scale, s[2] * gust_scale],
        };
        Ok(Turbulence {
            model: wind.model,
            sigma,
            length,
            airspeed: wind.airspeed,
        })
    }

    /// The analytic one-sided PSD of `axis` (0 = u, 1 = v, 2 = w) at ω rad/s.
    pub fn psd(&self, axis: usize, omega: f64) -> f64 {
        let (s, l, v) = (self.sigma[axis], self.length[axis], self.airspeed);
        match (self.model, axis) {
            (WindModel::None, _) => 0.0,
            (_, 0) => psd_longitudinal(omega, s, l, v),
            (WindModel::Dryden1797, _) => psd_transverse_1797(omega, s, l, v),
            _ => psd_transverse(omega, s, l, v),
        }
    }

    /// The analytic autocorrelation of `axis` at lag τ s.
    pub fn autocorrelation(&self, axis: usize, tau: f64) -> f64 {
        let (s, l, v) = (self.sigma[axis], self.length[axis], self.airspeed);
        match (self.model, axis) {
            (WindModel::None, _) => 0.0,
            (_, 0) => autocorrelation_longitudinal(tau, s, l, v),
            (WindModel::Dryden1797, _) => autocorrelation_transverse(tau, s, 2.0 * l, v),
            _ => autocorrelation_transverse(tau, s, l, v),
        }
    }

    /// Time constant of the transverse form's denominator for `axis` (τ = L/V in 8785C terms).
    fn transverse_tau(&self, axis: usize) -> f64 {
        match self.model {
            WindModel::Dryden1797 => 2.0 * self.length[axis] / self.airspeed,
            _ => self.length[axis] / self.airspeed,
        }
    }
}

/// ∫₀¹ sⁿ e^{−xs} ds for n = 0, 1, 2 and x ≥ 0, without cancellation at small x.
fn moment_integral(n: u32, x: f64) -> f64 {
    if x < 1.0 {
        // Σ_k (−x)^k / (k!·(n+k+1)); 25 terms leave < 1e-25 for x < 1.
        let mut term = 1.0;
        let mut sum = 0.0;
        for k in 0..25u32 {
            sum += term / f64::from(n + k + 1);
            term *= -x / f64::from(k + 1);
        }
        sum
    } else {
        let e = libm::exp(-x);
        match n {
            0 => -libm::expm1(-x) / x,
            1 => (1.0 - e * (1.0 + x)) / (x * x),
            _ => (2.0 - e * (2.0 + 2.0 * x + x * x)) / (x * x * x),
        }
    }
}

/// First-order Dryden filter (u), exact: x ← a·x + σ·√(1 − a²)·n, a = e^{−dt/τ}.
#[derive(Debug, Clone)]
struct FirstOrder {
    a: f64,
    gain: f64,
    x: f64,
}

impl FirstOrder {
    fn new(sigma: f64, tau: f64, dt: f64, rng: &mut Rng) -> Self {
        let r = dt / tau;
        FirstOrder {
            a: libm::exp(-r),
            gain: sigma * libm::sqrt(-libm::expm1(-2.0 * r)),
            x: sigma * rng.normal(),
        }
    }
    #[inline]
    fn output(&self) -> f64 {
        self.x
    }
    #[inline]
    fn advance(&mut self, rng: &mut Rng) {
        self.x = self.a * self.x + self.gain * rng.normal();
    }
}

/// Second-order Dryden filter (v, w): K·(1 + √3 τ s)/(1 + τ s)², K = σ√(τ/π).
///
/// Realisation with λ = 1/τ and white noise ξ of intensity π:
/// ẋ₁ = −λx₁ + ξ, ẋ₂ = x₁ − λx₂, y = (K/τ²)·(√3 τ x₁ + (1 − √3) x₂).
#[derive(Debug, Clone)]
struct SecondOrder {
    /// e^{A dt} = e^{−λdt}·[[1, 0], [dt, 1]].
    decay: f64,
    dt: f64,
    /// Cholesky factor of Q_d: [[l11, 0], [l21, l22]].
    chol: [f64; 3],
    c: [f64; 2],
    x: [f64; 2],
}

impl SecondOrder {
    fn new(sigma: f64, tau: f64, dt: f64, rng: &mut Rng) -> Self {
        let lambda = 1.0 / tau;
        let c2 = 2.0 * lambda;
        // Q_d = π ∫₀^dt e^{−2λs}·[[1, s], [s, s²]] ds.
        let x = c2 * dt;
        let q11 = PI * dt * moment_integral(0, x);
        let q12 = PI * dt * dt * moment_integral(1, x);
        let q22 = PI * dt * dt * dt * moment_integral(2, x);
        let l11 = libm::sqrt(q11);
        let l21 = q12 / l11;
        let l22 = libm::sqrt((q22 - l21 * l21).max(0.0));
        // Stationary covariance π·[[1/c, 1/c²], [1/c², 2/c³]], c = 2λ; its Cholesky factor:
        let p11 = libm::sqrt(PI / c2);
        let p21 = PI / (c2 * c2) / p11;
        let p22 = libm::sqrt(PI / (c2 * c2 * c2));
        let (n1, n2) = (rng.normal(), rng.normal());
        let k = sigma * libm::sqrt(tau / PI);
        let s3 = libm::sqrt(3.0);
        SecondOrder {
            decay: libm::exp(-lambda * dt),
            dt,
            chol: [l11, l21, l22],
            c: [k / (tau * tau) * s3 * tau, k / (tau * tau) * (1.0 - s3)],
            x: [p11 * n1, p21 * n1 + p22 * n2],
        }
    }
    #[inline]
    fn output(&self) -> f64 {
        self.c[0] * self.x[0] + self.c[1] * self.x[1]
    }
    #[inline]
    fn advance(&mut self, rng: &mut Rng) {
        let (n1, n2) = (rng.normal(), rng.normal());
        let [x1, x2] = self.x;
        let [l11, l21, l22] = self.chol;
        self.x = [
            self.decay * x1 + l11 * n1,
            self.decay * (self.dt * x1 + x2) + l21 * n1 + l22 * n2,
        ];
    }
}

/// Smallest airspeed the Dryden filters accept, m/s.
pub const MIN_AIRSPEED: f64 = 0.1;
/// Largest airspeed the Dryden filters accept, m/s.
pub const MAX_AIRSPEED: f64 = 1000.0;

/// The wind generator: mean wind plus Dryden gusts, sampled at the plant step.
#[derive(Debug, Clone)]
pub struct WindField {
    mean: [f64; 3],
    filters: Option<(FirstOrder, SecondOrder, SecondOrder)>,
    rng: Rng,
    turbulence: Turbulence,
}

impl WindField {
    /// A generator for `wind` (with `gust_scale` on σ) sampled every `dt` s, seeded by `seed`.
    pub fn new(wind: &Wind, gust_scale: f64, dt: f64, seed: u64) -> Result<Self, SimError> {
        positive("dt", dt)?;
        for (name, m) in ["wind.mean[0]", "wind.mean[1]", "wind.mean[2]"]
            .into_iter()
            .zip(wind.mean)
        {
            finite(name, m)?;
        }
        let turbulence = Turbulence::new(wind, gust_scale)?;
        let mut rng = Rng::new(seed, WIND_STREAM);
        let filters = match wind.model {
            WindModel::None => None,
            _ => {
                let tu = turbulence.length[0] / turbulence.airspeed;
                let u = FirstOrder::new(turbulence.sigma[0], tu, dt, &mut rng);
                let v = SecondOrder::new(
                    turbulence.sigma[1],
                    turbulence.transverse_tau(1),
                    dt,
                    &mut rng,
                );
                let w = SecondOrder::new(
                    turbulence.sigma[2],
                    turbulence.transverse_tau(2),
                    dt,
                    &mut rng,
                );
                Some((u, v, w))
            }
        };
        Ok(WindField {
            mean: wind.mean,
            filters,
            rng,
            turbulence,
        })
    }

    /// The turbulence parameters in use.
    pub fn turbulence(&self) -> &Turbulence {
        &self.turbulence
    }

    /// The gust alone (inertial x, y, z), m/s, at the current sample.
    #[inline]
    pub fn gust(&self) -> [f64; 3] {
        match &self.filters {
            Some((u, v, w)) => [u.output(), v.output(), w.output()],
            None => [0.0; 3],
        }
    }

    /// Mean wind plus gust (inertial), m/s, at the current sample.
    #[inline]
    pub fn velocity(&self) -> [f64; 3] {
        let g = self.gust();
        [
            self.mean[0] + g[0],
            self.mean[1] + g[1],
            self.mean[2] + g[2],
        ]
    }

    /// Advance the gust by one step dt.
    #[inline]
    pub fn advance(&mut self) {
        if let Some((u, v, w)) = &mut self.filters {
            u.advance(&mut self.rng);
            v.advance(&mut self.rng);
            w.advance(&mut self.rng);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn moment_integral_series_meets_closed_form() {
        // At x = 1 both branches are accurate; they must agree to rounding.
        for n in 0..3 {
            let series = {
                let mut term = 1.0;
                let mut sum = 0.0;
                for k in 0..40u32 {
                    sum += term / f64::from(n + k + 1);
                    term *= -1.0 / f64::from(k + 1);
                }
                sum
            };
            assert!((series - moment_integral(n, 1.0)).abs() < 1e-14, "n = {n}");
        }
    }

    #[test]
    fn process_noise_keeps_the_stationary_covariance() {
        // P = Φ·P·Φᵀ + Q_d must hold for the closed-form Q_d at small and large steps.
        for &(tau, dt) in &[(0.6, 1e-3), (0.6, 0.01), (0.015, 0.01), (2.0, 5.0)] {
            let mut rng = Rng::new(0, 0);
            let f = SecondOrder::new(1.0, tau, dt, &mut rng);
            let c2 = 2.0 / tau;
            let p = [
                [PI / c2, PI / (c2 * c2)],
                [PI / (c2 * c2), 2.0 * PI / (c2 * c2 * c2)],
            ];
            let phi = [[f.decay, 0.0], [f.decay * dt, f.decay]];
            let [l11, l21, l22] = f.chol;
            let q = [[l11 * l11, l11 * l21], [l11 * l21, l21 * l21 + l22 * l22]];
            for i in 0..2 {
                for j in 0..2 {
                    let mut v = q[i][j];
                    for a in 0..2 {
                        for b in 0..2 {
                            v += phi[i][a] * p[a][b] * phi[j][b];
                        }
                    }
                    assert!(
                        (v - p[i][j]).abs() < 1e-12 * p[1][1].max(p[0][0]),
                        "τ {tau} dt {dt} ({i},{j})"
                    );
                }
            }
        }
    }

    #[test]
    fn exact_autocorrelation_of_the_realisation() {
        // The discrete model's own covariance C·Φ^k·P·Cᵀ must equal the analytic Dryden
        // transverse autocorrelation σ²(1 − ξ/2L)e^{−ξ/L} at every lag (to rounding).
        let (sigma, tau, dt) = (1.3, 0.7, 0.01);
        let mut rng = Rng::new(0, 0);
        let f = SecondOrder::new(sigma, tau, dt, &mut rng);
        let c2 = 2.0 / tau;
        let p = [PI / c2, PI / (c2 * c2), 2.0 * PI / (c2 * c2 * c2)];
        // P·Cᵀ
        let mut pc = [p[0] * f.c[0] + p[1] * f.c[1], p[1] * f.c[0] + p[2] * f.c[1]];
        for k in 0..300 {
            let r = f.c[0] * pc[0] + f.c[1] * pc[1];
            let expect = autocorrelation_transverse(k as f64 * dt, sigma, tau, 1.0);
            assert!((r - expect).abs() < 1e-12, "lag {k}: {r} vs {expect}");
            pc = [f.decay * pc[0], f.decay * (dt * pc[0] + pc[1])];
        }
    }
}
