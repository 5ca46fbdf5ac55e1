//! The observers on an exact double integrator z̈ = u + d (sampled, zero-order-held u).
// Index loops over axes read like the maths they check.
#![allow(clippy::needless_range_loop)]

mod common;

use common::observer as gains;
use quadctl_runtime::{Discretization, Observer, ObserverKind, ObserverParams};

/// The d̂ trace (per sample, axis 0..3) and α1 trace of an observer on z̈ = u + d(t), with a
/// known input u(t) = (sin 0.5t, cos 0.3t, 0.2) held over each sample, from rest at the origin.
/// The truth integrates exactly over each sample when d is constant; `fine` > 1 integrates it in
/// that many exact pieces (for a time-varying d).
struct Trace {
    d_hat: Vec<[f64; 3]>,
    alpha1: Vec<[f64; 3]>,
    sigma: Vec<[f64; 3]>,
    ts: f64,
}

fn run(params: ObserverParams, ts: f64, duration: f64, d: impl Fn(f64) -> [f64; 3]) -> Trace {
    let mut obs = Observer::new(&params, ts);
    let mut z = [0.0; 3];
    let mut v = [0.0; 3];
    let steps = (duration / ts).round() as usize;
    let mut out = Trace {
        d_hat: Vec::new(),
        alpha1: Vec::new(),
        sigma: Vec::new(),
        ts,
    };
    let fine = 10;
    let dt = ts / fine as f64;
    for k in 0..steps {
        let t = k as f64 * ts;
        let x = [z[0], z[1], z[2], v[0], v[1], v[2]];
        let dh = obs.estimate(&x);
        out.d_hat.push(dh);
        out.alpha1.push(obs.alpha1());
        out.sigma.push(obs.sigma());
        let u = [(0.5 * t).sin(), (0.3 * t).cos(), 0.2];
        obs.propagate(&u);
        for j in 0..fine {
            let dd = d(t + (j as f64 + 0.5) * dt);
            for i in 0..3 {
                let a = u[i] + dd[i];
                z[i] += dt * v[i] + 0.5 * dt * dt * a;
                v[i] += dt * a;
            }
        }
    }
    out
}

impl Trace {
    /// max |d̂ − d| over samples with t in [from, to).
    fn max_error(&self, from: f64, to: f64, d: &[f64; 3]) -> f64 {
        self.window(from, to)
            .flat_map(|dh| (0..3).map(move |i| (dh[i] - d[i]).abs()))
            .fold(0.0, f64::max)
    }
    /// mean d̂ per axis over [from, to).
    fn mean(&self, from: f64, to: f64) -> [f64; 3] {
        let n = self.window(from, to).count() as f64;
        let mut m = [0.0; 3];
        for dh in self.window(from, to) {
            for i in 0..3 {
                m[i] += dh[i] / n;
            }
        }
        m
    }
    fn window(&self, from: f64, to: f64) -> impl Iterator<Item = &[f64; 3]> {
        let ts = self.ts;
        self.d_hat
            .iter()
            .enumerate()
            .filter(move |(k, _)| {
                let t = *k as f64 * ts;
                t >= from && t < to
            })
            .map(|(_, d)| d)
    }
    /// First time after which |d̂ − d| < tol on every axis for the rest of the run.
    fn settle_time(&self, d: &[f64; 3], tol: f64) -> f64 {
        let last_bad = self
            .d_hat
            .iter()
            .rposition(|dh| (0..3).any(|i| (dh[i] - d[i]).abs() >= tol));
        last_bad.map_or(0.0, |k| (k + 1) as f64 * self.ts)
    }
}

const D: [f64; 3] = [1.0, -0.7, 0.3];

fn with(kind: ObserverKind, disc: Discretization, substeps: u32) -> ObserverParams {
    ObserverParams {
        substeps,
        ..gains(kind, disc)
    }
}

/// Figures for the report: `cargo test -p quadctl-runtime --test observer -- --ignored --nocapture`.
#[test]
#[ignore]
fn report() {
    for disc in [Discretization::Euler, Discretization::SemiImplicit] {
        for kind in [
            ObserverKind::Smdo,
            ObserverKind::Stsmdo,
            ObserverKind::Astsmdo,
        ] {
            for (ts, sub) in [(0.01, 1), (0.001, 1), (0.01, 10)] {
                let tr = run(with(kind, disc, sub), ts, 30.0, |_| D);
                let (amin, amax) = alpha1_range(&tr);
                println!(
                    "{disc:?} {kind:?} Ts={ts} substeps={sub}: settle(0.05) {:.2} s, settle(0.01) {:.2} s, \
                     ripple[20,30) {:.2e}, mean[10,30) {:?}, alpha1 in [{amin:.3}, {amax:.3}]",
                    tr.settle_time(&D, 0.05),
                    tr.settle_time(&D, 0.01),
                    tr.max_error(20.0, 30.0, &D),
                    tr.mean(10.0, 30.0),
                );
            }
        }
    }
}

/// (min, max) of α1 over every axis, after the first sample.
fn alpha1_range(tr: &Trace) -> (f64, f64) {
    tr.alpha1
        .iter()
        .skip(1)
        .flat_map(|a| a.iter().copied())
        .fold((f64::MAX, f64::MIN), |(lo, hi), a| (lo.min(a), hi.max(a)))
}

/// STSMDO (Table 2: α1 = α2 = 2) reaches d = (1, −0.7, 0.3) from d̂ = 0: |d̂ − d| < 0.05 on every
/// axis from 2 s on (measured: 0.79 s Euler, 0.66 s semi-implicit at Ts = 0.01 s). σ reaches 0 in
/// finite time; d̂ then follows d + e_vel, whose e^(−t) tail S = [1 1] sets the last digits.
#[test]
fn stsmdo_reaches_constant_disturbance() {
    for disc in [Discretization::Euler, Discretization::SemiImplicit] {
        let tr = run(with(ObserverKind::Stsmdo, disc, 1), 0.01, 10.0, |_| D);
        let t = tr.settle_time(&D, 0.05);
        assert!(t <= 2.0, "{disc:?}: |d̂ − d| < 0.05 only from {t} s");
        assert!(
            tr.max_error(0.0, 0.3, &D) > 0.5,
            "{disc:?}: starts away from d"
        );
    }
}

/// Explicit Euler: the ripple of d̂ (max |d̂ − d| over 20–30 s) shrinks about tenfold with the
/// step (h = 0.01 → 0.001 s: 2.0e-2 → 2.0e-3); ten substeps of a 0.01 s sample give the ripple of
/// a 0.001 s sample within 20 % (the Hermite interpolation of the measurement is exact here).
#[test]
fn stsmdo_ripple_shrinks_with_step() {
    for kind in [ObserverKind::Stsmdo, ObserverKind::Astsmdo] {
        let coarse =
            run(with(kind, Discretization::Euler, 1), 0.01, 30.0, |_| D).max_error(20.0, 30.0, &D);
        let fine =
            run(with(kind, Discretization::Euler, 1), 0.001, 30.0, |_| D).max_error(20.0, 30.0, &D);
        let sub =
            run(with(kind, Discretization::Euler, 10), 0.01, 30.0, |_| D).max_error(20.0, 30.0, &D);
        assert!(coarse > 1e-3, "{kind:?}: Euler has a ripple ({coarse})");
        assert!(
            fine < 0.2 * coarse,
            "{kind:?}: ripple {fine} at h/10 vs {coarse} at h"
        );
        assert!(
            (sub - fine).abs() < 0.2 * fine,
            "{kind:?}: substeps {sub} vs small sample {fine}"
        );
    }
}

/// The semi-implicit scheme removes the discretisation chatter: its ripple is below 1 % of
/// Euler's at the same step, for every kind (measured ≈ 1e-10 against 2e-2 for STSMDO and 6 for SMDO).
#[test]
fn semi_implicit_ripple_below_euler() {
    for kind in [
        ObserverKind::Smdo,
        ObserverKind::Stsmdo,
        ObserverKind::Astsmdo,
    ] {
        let euler =
            run(with(kind, Discretization::Euler, 1), 0.01, 30.0, |_| D).max_error(20.0, 30.0, &D);
        let implicit = run(
            with(kind, Discretization::SemiImplicit, 1),
            0.01,
            30.0,
            |_| D,
        )
        .max_error(20.0, 30.0, &D);
        assert!(
            implicit < 0.01 * euler,
            "{kind:?}: semi-implicit {implicit} vs Euler {euler}"
        );
    }
}

/// ASTSMDO's α1 stays in [α_m, α1_max] after the first sample, both where |σ| sits above μ (a
/// fast disturbance, 3·sin 20t, which winds α1 up to the bound) and where it settles (constant d).
#[test]
fn astsmdo_gain_stays_bounded() {
    for disc in [Discretization::Euler, Discretization::SemiImplicit] {
        let p = with(ObserverKind::Astsmdo, disc, 1);
        let hard = run(p, 0.01, 30.0, |t| {
            [3.0 * (20.0 * t).sin(), 2.0 * (7.0 * t).cos(), 0.0]
        });
        let (lo, hi) = alpha1_range(&hard);
        assert!(
            lo >= p.alpha_m && hi <= p.alpha1_max,
            "{disc:?}: α1 in [{lo}, {hi}]"
        );
        assert_eq!(hi, p.alpha1_max, "{disc:?}: the bound is reached");
        let easy = run(p, 0.01, 30.0, |_| D);
        let (lo, hi) = alpha1_range(&easy);
        assert!(
            lo >= p.alpha_m && hi <= p.alpha1_max,
            "{disc:?}: α1 in [{lo}, {hi}]"
        );
        let last = easy.alpha1.last().copied().unwrap_or_default();
        assert!(
            last.iter().all(|&a| a < p.alpha_m + 0.1),
            "{disc:?}: α1 comes back down, {last:?}"
        );
        // α2 = λ·α1.
        let mut obs = Observer::new(&p, 0.01);
        obs.estimate(&[0.0; 6]);
        assert_eq!(obs.alpha2(), obs.alpha1().map(|a| p.lambda * a));
    }
}

/// SMDO (α = 5) with explicit Euler chatters between ±α, yet its d̂ averages d: the mean over
/// 10–30 s is within 0.02 of d on every axis (measured 0.005).
#[test]
fn smdo_averages_constant_disturbance() {
    for (ts, sub) in [(0.01, 1), (0.01, 10), (0.001, 1)] {
        let tr = run(
            with(ObserverKind::Smdo, Discretization::Euler, sub),
            ts,
            30.0,
            |_| D,
        );
        let m = tr.mean(10.0, 30.0);
        for i in 0..3 {
            assert!(
                (m[i] - D[i]).abs() < 0.02,
                "Ts {ts}, substeps {sub}: mean {m:?}"
            );
        }
        assert!(tr.max_error(10.0, 30.0, &D) > 0.5, "it does chatter");
    }
}

#[test]
fn d_hat_is_bounded() {
    let big = |_| [80.0, -80.0, 10.0];
    for disc in [Discretization::Euler, Discretization::SemiImplicit] {
        let p = ObserverParams {
            stsmdo_alpha1: 30.0,
            stsmdo_alpha2: 300.0,
            smdo_alpha: 100.0,
            ..with(ObserverKind::Stsmdo, disc, 1)
        };
        for kind in [ObserverKind::Smdo, ObserverKind::Stsmdo] {
            let tr = run(ObserverParams { kind, ..p }, 0.01, 5.0, big);
            let worst = tr
                .d_hat
                .iter()
                .flat_map(|d| d.iter().map(|x| x.abs()))
                .fold(0.0, f64::max);
            assert!(worst <= p.d_hat_max, "{kind:?} {disc:?}: |d̂| = {worst}");
            assert_eq!(worst, p.d_hat_max, "{kind:?} {disc:?}: the bound is active");
        }
    }
}

#[test]
fn kind_none_is_inert_and_bad_measurements_change_nothing() {
    let mut none = Observer::new(&with(ObserverKind::None, Discretization::Euler, 1), 0.01);
    assert_eq!(none.estimate(&[1.0, 2.0, 3.0, 4.0, 5.0, 6.0]), [0.0; 3]);
    none.propagate(&[1.0; 3]);
    assert_eq!(none.estimate(&[9.0; 6]), [0.0; 3]);
    assert_eq!(
        (none.alpha1(), none.alpha2(), none.sigma()),
        ([0.0; 3], [0.0; 3], [0.0; 3])
    );

    let mut obs = Observer::new(
        &with(ObserverKind::Astsmdo, Discretization::SemiImplicit, 4),
        0.01,
    );
    obs.estimate(&[0.0; 6]);
    obs.propagate(&[1.0, 0.0, -1.0]);
    obs.estimate(&[0.001, 0.0, 0.0, 0.02, 0.0, 0.0]);
    obs.propagate(&[0.5, 0.0, 0.0]);
    let before = obs;
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let mut x = [0.0; 6];
        x[4] = bad;
        assert_eq!(obs.estimate(&x), before.d_hat());
        assert_eq!(obs, before);
    }
    obs.propagate(&[f64::NAN, 0.0, 0.0]);
    assert!(obs.estimate(&[0.0; 6]).iter().all(|d| d.is_finite()));
}

/// The `std` feature takes square roots with `f64::sqrt` instead of `libm::sqrt`; both are
/// IEEE 754 correctly rounded, so a controller computes the same bits with or without it.
#[test]
fn std_and_libm_square_roots_are_the_same_bits() {
    let mut seed = 0x9e37_79b9_7f4a_7c15u64;
    let mut specials = vec![
        0.0,
        -0.0,
        f64::MIN_POSITIVE,
        f64::MIN_POSITIVE / 3.0,
        5e-324,
        1.0,
        2.0,
        f64::MAX,
        f64::INFINITY,
    ];
    for _ in 0..100_000 {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        // Random bit patterns of positive doubles: every exponent, subnormals included.
        specials.push(f64::from_bits(seed >> 1));
    }
    for x in specials {
        assert_eq!(x.sqrt().to_bits(), libm::sqrt(x).to_bits(), "√{x:e}");
    }
    assert!(f64::NAN.sqrt().is_nan() && libm::sqrt(f64::NAN).is_nan());
    assert!((-1.0f64).sqrt().is_nan() && libm::sqrt(-1.0).is_nan());
}
