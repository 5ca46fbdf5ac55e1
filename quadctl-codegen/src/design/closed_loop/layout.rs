//! Where each state sits in the full loop's state vector: the plant (p, v, η, ω, W), the held
//! u_mpc of both laws, six observer channels of four states (ẑ, ẑ̇, integral, filtered
//! output), then the delay line of measurements (newest first).

use super::{Group, HoverLoop};

/// Position p (x, y, z).
pub(crate) const P: usize = 0;
/// Velocity v (x, y, z).
pub(crate) const V: usize = 3;
/// Attitude η (roll, pitch, yaw).
pub(crate) const ETA: usize = 6;
/// Body rate ω (roll, pitch, yaw).
pub(crate) const OMEGA: usize = 9;
/// The lagged wrench W = (T, M) (total thrust deviation, then the three moments).
pub(crate) const W: usize = 12;
/// Number of plant states (p, v, η, ω, W).
pub(crate) const PLANT: usize = 16;
/// The translational law's held u_mpc.
pub(crate) const UT: usize = 16;
/// The rotational law's held u_mpc.
pub(crate) const UR: usize = 19;
/// The first observer channel (translation x, y, z, then rotation roll, pitch, yaw).
pub(crate) const OBS: usize = 22;
/// States per observer channel: ẑ, ẑ̇, the super-twisting integral, the SMDO's filtered d̂.
pub(crate) const OBS_STATES: usize = 4;
/// The first slot of the delay line.
pub(crate) const BUF: usize = OBS + 6 * OBS_STATES;
/// States per delay-line slot: the measurement (p, v, η, ω).
pub(crate) const MEAS: usize = 12;

impl HoverLoop {
    /// Number of states of the full loop with `delay` samples of delay.
    pub fn states(delay: usize) -> usize {
        BUF + MEAS * delay
    }

    /// The state indices of one group (closed under the loop: both designs are per axis).
    pub fn group_states(group: &Group, delay: usize) -> Vec<usize> {
        let mut meas = Vec::new();
        if let Some(a) = group.translation {
            meas.extend([P + a, V + a]);
        }
        if let Some(r) = group.rotation {
            meas.extend([ETA + r, OMEGA + r]);
        }
        let mut idx = meas.clone();
        idx.push(match group.rotation {
            Some(r) => W + 1 + r,
            None => W,
        });
        if let Some(a) = group.translation {
            idx.push(UT + a);
            idx.extend((0..OBS_STATES).map(|k| OBS + OBS_STATES * a + k));
        }
        if let Some(r) = group.rotation {
            idx.push(UR + r);
            idx.extend((0..OBS_STATES).map(|k| OBS + OBS_STATES * (3 + r) + k));
        }
        for slot in 0..delay {
            idx.extend(meas.iter().map(|&i| BUF + MEAS * slot + i));
        }
        idx
    }
}
