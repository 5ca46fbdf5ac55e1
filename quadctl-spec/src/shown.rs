//! Numbers as messages print them: positional in the range people read, scientific outside
//! it, so a value of 1e300 or 1e-300 (accepted somewhere, or computed from such) is never a
//! 300-digit line.

/// `x` at its shortest round-trip form: positional for 1e-4 <= |x| < 1e9 and 0, scientific
/// otherwise (`1e300`, `2.5e-7`); `inf` and `NaN` as Rust writes them.
pub fn number(x: f64) -> String {
    let a = x.abs();
    if x == 0.0 || !x.is_finite() || (1e-4..1e9).contains(&a) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

/// `x` with `decimals` places (`{:.N}`) when that shows it, else in scientific notation with
/// as many (`{:.Ne}`): |x| >= 1e9, or a non-zero |x| that `decimals` places would round to 0.
pub fn fixed(x: f64, decimals: usize) -> String {
    let a = x.abs();
    let tiny = 0.5 * 10f64.powi(-(decimals.min(300) as i32));
    if x == 0.0 || !x.is_finite() || (tiny..1e9).contains(&a) {
        format!("{x:.decimals$}")
    } else {
        format!("{x:.decimals$e}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_far_from_one_are_scientific_and_short() {
        assert_eq!(number(0.1), "0.1");
        assert_eq!(number(1e308), "1e308");
        assert_eq!(number(-1e-320), "-1e-320");
        assert_eq!(number(0.0), "0");
        assert_eq!(fixed(26.153, 2), "26.15");
        assert_eq!(fixed(0.0, 2), "0.00");
        assert_eq!(fixed(1e-300, 2), "1.00e-300");
        assert_eq!(fixed(3.881e297, 3), "3.881e297");
        assert_eq!(fixed(0.004, 2), "4.00e-3");
        assert_eq!(fixed(0.005, 2), "0.01");
        for x in [1e300, -1e300, 1e-300, 7e15] {
            assert!(fixed(x, 3).len() < 20, "{}", fixed(x, 3));
            assert!(number(x).len() < 20, "{}", number(x));
        }
    }
}
