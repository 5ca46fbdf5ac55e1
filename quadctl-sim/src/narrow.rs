//! A controller in another float type flown on the f64 simulator.
//!
//! The simulator speaks f64 (`Controller<f64>`); an `f32` build is a `Controller<f32>`.
//! [`Narrow`] stands between them as the sensor interface of a single-precision flight
//! computer would: each measurement and preview point rounded to the nearest `F`, each
//! command widened back exactly.

use quadctl_runtime::{Command, Controller, Measurement, Real};

/// `inner` (a `Controller<F>`) behind the f64 interface the simulator flies.
#[derive(Debug, Clone)]
pub struct Narrow<C, F> {
    inner: C,
    sample_time: f64,
    preview: Vec<[F; 3]>,
    yaw: Vec<F>,
}

impl<C, F: Real> Narrow<C, F> {
    /// Wrap `inner`, whose design sample time is `sample_time` s (the f64 value: an f32
    /// controller's own is that rounded, which the simulator's hold would not divide evenly).
    pub fn new(inner: C, sample_time: f64) -> Self {
        Narrow {
            inner,
            sample_time,
            preview: Vec::new(),
            yaw: Vec::new(),
        }
    }
    /// The wrapped controller.
    pub fn inner(&self) -> &C {
        &self.inner
    }
    /// The wrapped controller, mutably.
    pub fn inner_mut(&mut self) -> &mut C {
        &mut self.inner
    }
}

impl<C: Controller<F, N>, F: Real, const N: usize> Controller<f64, N> for Narrow<C, F> {
    fn sample_time(&self) -> f64 {
        self.sample_time
    }
    fn preview_len(&self) -> usize {
        self.inner.preview_len()
    }
    fn step_with_yaw(
        &mut self,
        measurement: &Measurement,
        preview: &[[f64; 3]],
        yaw: &[f64],
    ) -> Command<f64, N> {
        self.preview.clear();
        self.preview
            .extend(preview.iter().map(|p| p.map(F::from_f64)));
        self.yaw.clear();
        self.yaw.extend(yaw.iter().map(|&y| F::from_f64(y)));
        self.inner
            .step_with_yaw(&measurement.cast::<F>(), &self.preview, &self.yaw)
            .widen()
    }
    fn reset(&mut self) {
        self.inner.reset();
    }
}
