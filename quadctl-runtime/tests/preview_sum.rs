//! The preview sums: the value of Σ_i g_i·s_i per axis (against a plain sequential sum), and
//! the same bits from the whole-window and the held-preview forms.

use quadctl_runtime::{held_window_sum, window_sum};

struct Rng(u64);

impl Rng {
    fn unit(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    }
}

fn case<const P: usize>(rng: &mut Rng) -> ([[f64; 3]; P], [[f64; 3]; P]) {
    let gain = core::array::from_fn(|_| [rng.unit(); 3]);
    let window = core::array::from_fn(|_| [3.0 * rng.unit(), rng.unit(), 10.0 + rng.unit()]);
    (gain, window)
}

/// Σ_i gain_i·window_i per axis in sample order, with its bound on the rounding error
/// (γ_n·Σ|g_i·s_i|, γ_n ≈ n·ε): any summation order lands within it.
fn plain<const P: usize>(gain: &[[f64; 3]; P], window: &[[f64; 3]; P]) -> ([f64; 3], [f64; 3]) {
    let mut sum = [0.0; 3];
    let mut abs = [0.0; 3];
    for (g, s) in gain.iter().zip(window) {
        for a in 0..3 {
            sum[a] += g[a] * s[a];
            abs[a] += (g[a] * s[a]).abs();
        }
    }
    let gamma = 2.0 * (P as f64 + 2.0) * f64::EPSILON;
    (sum, abs.map(|x| gamma * x))
}

fn check<const P: usize>(rng: &mut Rng) {
    for _ in 0..200 {
        let (gain, window) = case::<P>(rng);
        let fast = window_sum(&gain, &window);
        let (slow, bound) = plain(&gain, &window);
        for a in 0..3 {
            assert!(
                (fast[a] - slow[a]).abs() <= bound[a],
                "P = {P}, axis {a}: {} vs {} (bound {})",
                fast[a],
                slow[a],
                bound[a]
            );
        }
        // The held form over the whole window is the same sum, bit for bit.
        let held = held_window_sum(&gain, &window, [f64::NAN; 3]);
        assert_eq!(fast.map(f64::to_bits), held.map(f64::to_bits), "P = {P}");
        // A short preview held at its last point = the padded window, bit for bit.
        for len in [0, 1, P / 2, P.saturating_sub(1)] {
            let last = window
                .get(len.wrapping_sub(1))
                .copied()
                .unwrap_or([7.0, 8.0, 9.0]);
            let padded: [[f64; 3]; P] =
                core::array::from_fn(|i| if i < len { window[i] } else { last });
            let short = held_window_sum(&gain, &window[..len], last);
            assert_eq!(
                short.map(f64::to_bits),
                window_sum(&gain, &padded).map(f64::to_bits),
                "P = {P}, {len} samples"
            );
        }
    }
}

#[test]
fn preview_sums_agree_with_a_plain_sum_and_with_each_other() {
    let mut rng = Rng(0x5eed_1234_abcd_ef01);
    check::<1>(&mut rng);
    check::<2>(&mut rng);
    check::<3>(&mut rng);
    check::<10>(&mut rng);
    check::<149>(&mut rng);
    check::<150>(&mut rng);
}

#[test]
fn an_empty_window_sums_to_zero() {
    assert_eq!(window_sum::<f64>(&[], &[]), [0.0; 3]);
    assert_eq!(held_window_sum::<f64>(&[], &[], [1.0; 3]), [0.0; 3]);
}
