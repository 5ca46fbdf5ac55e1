//! Per-rotor values of a vehicle of any supported rotor count, in one fixed-size type, so the
//! logs and metrics of a quadrotor, a hexarotor and an octorotor share their types.

use core::fmt;
use core::ops::{Deref, DerefMut};

/// The most rotors a vehicle has (the runtime commands 4, 6 or 8).
pub const MAX_ROTORS: usize = 8;

/// One value per rotor (speeds, commands, forces, integrals) of a vehicle of up to
/// [`MAX_ROTORS`] rotors; it reads as a slice of its rotor count.
///
/// ```
/// use quadctl_sim::Rotors;
/// let f = Rotors::from_array([1.0, 2.0, 3.0, 4.0, 5.0, 6.0]);
/// assert_eq!(f.len(), 6);
/// assert_eq!(f[5], 6.0);
/// assert_eq!(f.iter().sum::<f64>(), 21.0);
/// ```
#[derive(Clone, Copy, PartialEq)]
pub struct Rotors {
    len: u8,
    values: [f64; MAX_ROTORS],
}

impl Rotors {
    /// `n` zeros (`n` is capped at [`MAX_ROTORS`]).
    pub fn zeros(n: usize) -> Self {
        Rotors {
            len: n.min(MAX_ROTORS) as u8,
            values: [0.0; MAX_ROTORS],
        }
    }

    /// The values of an array of `N` ≤ [`MAX_ROTORS`] rotors (a longer array is cut).
    pub fn from_array<const N: usize>(a: [f64; N]) -> Self {
        Self::from_slice(&a)
    }

    /// The values of a slice (cut at [`MAX_ROTORS`]).
    pub fn from_slice(a: &[f64]) -> Self {
        let mut r = Self::zeros(a.len());
        for (v, x) in r.iter_mut().zip(a) {
            *v = *x;
        }
        r
    }
}

/// A quadrotor's zeros, the paper's vehicle.
impl Default for Rotors {
    fn default() -> Self {
        Self::zeros(4)
    }
}

impl Deref for Rotors {
    type Target = [f64];
    fn deref(&self) -> &[f64] {
        &self.values[..usize::from(self.len)]
    }
}

impl DerefMut for Rotors {
    fn deref_mut(&mut self) -> &mut [f64] {
        &mut self.values[..usize::from(self.len)]
    }
}

impl IntoIterator for Rotors {
    type Item = f64;
    type IntoIter = core::iter::Take<core::array::IntoIter<f64, MAX_ROTORS>>;
    fn into_iter(self) -> Self::IntoIter {
        self.values.into_iter().take(usize::from(self.len))
    }
}

impl<'a> IntoIterator for &'a Rotors {
    type Item = &'a f64;
    type IntoIter = core::slice::Iter<'a, f64>;
    fn into_iter(self) -> Self::IntoIter {
        self.iter()
    }
}

impl AsRef<[f64]> for Rotors {
    fn as_ref(&self) -> &[f64] {
        self
    }
}

impl fmt::Debug for Rotors {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_list().entries(self.iter()).finish()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_as_its_rotor_count_and_compares_by_it() {
        let mut a = Rotors::zeros(6);
        assert_eq!(a.len(), 6);
        a[5] = 2.0;
        assert_eq!(&*a, &[0.0, 0.0, 0.0, 0.0, 0.0, 2.0]);
        assert_ne!(Rotors::zeros(4), Rotors::zeros(6));
        assert_eq!(Rotors::default(), Rotors::from_array([0.0; 4]));
        assert_eq!(Rotors::from_slice(&[1.0; 9]).len(), MAX_ROTORS);
        assert_eq!(
            format!("{:?}", Rotors::from_array([1.0, 2.0])),
            "[1.0, 2.0]"
        );
    }
}
