//! The previews a timed case replays, held the way a flight's trajectory buffer holds them.
//!
//! A controller reads its preview from memory the trajectory generator has just written, or
//! from a window sliding along a trajectory buffer: either way it is in the first-level cache.
//! The recorder keeps a separate copy per sample (3.6 KB for the paper spec), and a pass over
//! 100 of them streams 360 KB from the second-level cache: the preview sum then runs at that
//! cache's rate, whatever the loop (measured: 88 ns a law solve, against 62 ns hot, for the
//! same loop). So the step, law and bare-kernel cases read their previews from one buffer in
//! which sample k's window starts one point after sample k−1's: the recorded previews of
//! consecutive samples are the same trajectory shifted by one sample, up to the rounding of
//! t_k + i·Ts against t_k+1 + (i−1)·Ts (one ulp of the time; the slab keeps each point from
//! the first preview that had it). Previews that do not line up that way (different lengths)
//! are stored back to back instead.

use core::ops::Range;

/// Windows into one buffer of preview points, in replay order.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Slab {
    data: Vec<[f64; 3]>,
    spans: Vec<Range<usize>>,
}

impl Slab {
    /// The previews as a sliding window when they all have the same length, else back to
    /// back.
    pub fn new<'p>(previews: impl IntoIterator<Item = &'p [[f64; 3]]>) -> Self {
        let previews: Vec<&[[f64; 3]]> = previews.into_iter().collect();
        let n = previews.first().map_or(0, |p| p.len());
        let sliding = n > 0 && previews.iter().all(|p| p.len() == n);
        let mut slab = Slab::default();
        for (k, p) in previews.iter().enumerate() {
            match (sliding, k, p.last()) {
                (true, 0, _) | (false, _, _) => {
                    let from = slab.data.len();
                    slab.data.extend_from_slice(p);
                    slab.spans.push(from..slab.data.len());
                }
                (true, _, Some(last)) => {
                    slab.data.push(*last);
                    let end = slab.data.len();
                    slab.spans.push(end - n..end);
                }
                (true, _, None) => slab.spans.push(0..0),
            }
        }
        slab
    }

    /// Window `i` (in replay order).
    pub fn get(&self, i: usize) -> Option<&[[f64; 3]]> {
        self.spans.get(i).and_then(|r| self.data.get(r.clone()))
    }

    /// Number of windows.
    pub fn len(&self) -> usize {
        self.spans.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.spans.is_empty()
    }

    /// The largest difference between window `i` and the preview it stands for, over all
    /// windows and coordinates (0 when back to back).
    pub fn max_deviation<'p>(&self, previews: impl IntoIterator<Item = &'p [[f64; 3]]>) -> f64 {
        let mut worst: f64 = 0.0;
        for (i, p) in previews.into_iter().enumerate() {
            let w = self.get(i).unwrap_or(&[]);
            if w.len() != p.len() {
                return f64::INFINITY;
            }
            for (a, b) in w.iter().zip(p) {
                for (x, y) in a.iter().zip(b) {
                    worst = worst.max((x - y).abs());
                }
            }
        }
        worst
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shifted_previews_share_their_points() {
        let traj: Vec<[f64; 3]> = (0..20).map(|i| [i as f64, 2.0 * i as f64, 0.5]).collect();
        let previews: Vec<&[[f64; 3]]> = (0..5).map(|k| &traj[k..k + 10]).collect();
        let slab = Slab::new(previews.iter().copied());
        assert_eq!(slab.len(), 5);
        for (k, p) in previews.iter().enumerate() {
            assert_eq!(slab.get(k), Some(*p));
        }
        // One buffer of 10 + 4 points, not 5 × 10.
        assert_eq!(slab.data.len(), 14);
        assert_eq!(slab.max_deviation(previews.iter().copied()), 0.0);
    }

    #[test]
    fn previews_of_different_lengths_go_back_to_back() {
        let a = [[1.0, 2.0, 3.0]; 4];
        let b = [[4.0, 5.0, 6.0]; 3];
        let slab = Slab::new([&a[..], &b[..]]);
        assert_eq!(slab.get(0), Some(&a[..]));
        assert_eq!(slab.get(1), Some(&b[..]));
        assert_eq!(slab.get(2), None);
        assert_eq!(slab.max_deviation([&a[..], &b[..]]), 0.0);
    }

    #[test]
    fn a_preview_that_is_not_a_shift_is_measured() {
        let a = [[0.0; 3], [1.0; 3]];
        let b = [[1.5; 3], [2.0; 3]];
        let slab = Slab::new([&a[..], &b[..]]);
        // The slab keeps a's second point for b's first: 0.5 off.
        assert_eq!(slab.get(1), Some(&[[1.0; 3], [2.0; 3]][..]));
        assert_eq!(slab.max_deviation([&a[..], &b[..]]), 0.5);
    }
}
