//! Set-point trajectories s_p(t), their preview for the MPC, and the tracking error metric.
//!
//! The error of the paper's circle is the distance to the closest point of the orbit,
//! √((ρ − r)² + (z − h)²) with ρ = √(x² + y²), whatever the time. Hover and step use the
//! distance to the current set-point. The figure-eight also uses the distance to the current
//! set-point s_p(t) (not the closest point of the curve, which has no closed form and would
//! forgive lagging behind along the path).

use quadctl_spec::{Trajectory as TrajectorySpec, YawSetpoint, YAW_MIN_SPEED};

/// A set-point trajectory.
pub trait Trajectory {
    /// s_p(t), m.
    fn position(&self, t: f64) -> [f64; 3];
    /// ṡ_p(t), m/s.
    fn velocity(&self, t: f64) -> [f64; 3];
    /// Tracking error of position `p` at time `t`, m (see the module doc for each path).
    fn error(&self, t: f64, p: &[f64; 3]) -> f64;
    /// Fill `out` with s_p(t + i·ts) for i = 0..=hp (hp + 1 points; `out` is cleared first).
    fn preview(&self, t: f64, ts: f64, hp: usize, out: &mut Vec<[f64; 3]>) {
        out.clear();
        out.extend((0..=hp).map(|i| self.position(t + i as f64 * ts)));
    }
}

fn distance(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    let d = [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
    libm::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2])
}

/// The paper's orbit: x = r·sin(ωt), y = r·cos(ωt), z = h.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Circle {
    /// Radius r, m.
    pub radius: f64,
    /// Height h, m.
    pub height: f64,
    /// Angular rate ω, rad/s.
    pub rate: f64,
}

impl Trajectory for Circle {
    fn position(&self, t: f64) -> [f64; 3] {
        let (s, c) = libm::sincos(self.rate * t);
        [self.radius * s, self.radius * c, self.height]
    }
    fn velocity(&self, t: f64) -> [f64; 3] {
        let (s, c) = libm::sincos(self.rate * t);
        let rw = self.radius * self.rate;
        [rw * c, -rw * s, 0.0]
    }
    fn error(&self, _t: f64, p: &[f64; 3]) -> f64 {
        let rho = libm::hypot(p[0], p[1]);
        libm::hypot(rho - self.radius, p[2] - self.height)
    }
}

/// Hold one point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hover {
    /// The point, m.
    pub point: [f64; 3],
}

impl Trajectory for Hover {
    fn position(&self, _t: f64) -> [f64; 3] {
        self.point
    }
    fn velocity(&self, _t: f64) -> [f64; 3] {
        [0.0; 3]
    }
    fn error(&self, _t: f64, p: &[f64; 3]) -> f64 {
        distance(p, &self.point)
    }
}

/// Jump from `from` to `to` at `time` (s_p(time) = `to`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Step {
    /// Before the step, m.
    pub from: [f64; 3],
    /// From the step on, m.
    pub to: [f64; 3],
    /// Step time, s.
    pub time: f64,
}

impl Trajectory for Step {
    fn position(&self, t: f64) -> [f64; 3] {
        if t < self.time {
            self.from
        } else {
            self.to
        }
    }
    fn velocity(&self, _t: f64) -> [f64; 3] {
        // The jump has no finite velocity; the set-point is piecewise constant.
        [0.0; 3]
    }
    fn error(&self, t: f64, p: &[f64; 3]) -> f64 {
        distance(p, &self.position(t))
    }
}

/// Lemniscate of Gerono: x = a·sin(ωt), y = a·sin(ωt)·cos(ωt), z = h.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FigureEight {
    /// Half-width a, m.
    pub size: f64,
    /// Height h, m.
    pub height: f64,
    /// Angular rate ω, rad/s.
    pub rate: f64,
}

impl Trajectory for FigureEight {
    fn position(&self, t: f64) -> [f64; 3] {
        let (s, c) = libm::sincos(self.rate * t);
        [self.size * s, self.size * s * c, self.height]
    }
    fn velocity(&self, t: f64) -> [f64; 3] {
        let th = self.rate * t;
        let aw = self.size * self.rate;
        // d/dt (a·sin·cos) = a·ω·cos(2ωt)
        [aw * libm::cos(th), aw * libm::cos(2.0 * th), 0.0]
    }
    fn error(&self, t: f64, p: &[f64; 3]) -> f64 {
        distance(p, &self.position(t))
    }
}

/// Any of the trajectories a scenario can name (static dispatch, no allocation).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum AnyTrajectory {
    /// The paper's orbit.
    Circle(Circle),
    /// A fixed point.
    Hover(Hover),
    /// A step.
    Step(Step),
    /// A figure-eight.
    FigureEight(FigureEight),
}

impl AnyTrajectory {
    /// The trajectory a scenario describes.
    pub fn from_spec(spec: &TrajectorySpec) -> Self {
        match *spec {
            TrajectorySpec::Circle {
                radius,
                height,
                rate,
            } => AnyTrajectory::Circle(Circle {
                radius,
                height,
                rate,
            }),
            TrajectorySpec::Hover { point } => AnyTrajectory::Hover(Hover { point }),
            TrajectorySpec::Step { from, to, time } => AnyTrajectory::Step(Step { from, to, time }),
            TrajectorySpec::FigureEight { size, height, rate } => {
                AnyTrajectory::FigureEight(FigureEight { size, height, rate })
            }
        }
    }

    fn inner(&self) -> &dyn Trajectory {
        match self {
            AnyTrajectory::Circle(x) => x,
            AnyTrajectory::Hover(x) => x,
            AnyTrajectory::Step(x) => x,
            AnyTrajectory::FigureEight(x) => x,
        }
    }
}

impl Trajectory for AnyTrajectory {
    fn position(&self, t: f64) -> [f64; 3] {
        self.inner().position(t)
    }
    fn velocity(&self, t: f64) -> [f64; 3] {
        self.inner().velocity(t)
    }
    fn error(&self, t: f64, p: &[f64; 3]) -> f64 {
        self.inner().error(t, p)
    }
}

/// The yaw set-point ψ_d(t) of a scenario, unwrapped: each heading is taken within π of the
/// last, so a velocity-facing yaw on a circle grows without a jump at ±π.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct YawTrack {
    setpoint: YawSetpoint,
    last: f64,
}

impl YawTrack {
    /// The yaw of `setpoint` along `trajectory`, started at t = 0.
    pub fn new(setpoint: YawSetpoint, trajectory: &dyn Trajectory) -> Self {
        let mut track = YawTrack {
            setpoint,
            last: 0.0,
        };
        track.last = track.heading(trajectory, 0.0).unwrap_or(0.0);
        track
    }

    /// ψ_d(t), unwrapped against the last value asked for; `None` when the scenario has no yaw
    /// set-point (the controller then commands ψ_c = 0, the paper's law).
    pub fn at(&mut self, trajectory: &dyn Trajectory, t: f64) -> Option<f64> {
        let psi = self.heading(trajectory, t)?;
        let two_pi = 2.0 * core::f64::consts::PI;
        let unwrapped = psi - two_pi * libm::round((psi - self.last) / two_pi);
        self.last = unwrapped;
        Some(unwrapped)
    }

    /// Fill `out` with ψ_d(t + i·ts), i = 0..=hp, unwrapped along the horizon (empty without a
    /// yaw set-point). The track moves on to ψ_d(t) only: the next sample starts from there.
    pub fn preview(
        &mut self,
        trajectory: &dyn Trajectory,
        t: f64,
        ts: f64,
        hp: usize,
        out: &mut Vec<f64>,
    ) {
        out.clear();
        let Some(first) = self.at(trajectory, t) else {
            return;
        };
        out.push(first);
        let mut ahead = *self;
        out.extend((1..=hp).filter_map(|i| ahead.at(trajectory, t + i as f64 * ts)));
    }

    /// The heading in (−π, π] (or the constant), before unwrapping.
    fn heading(&self, trajectory: &dyn Trajectory, t: f64) -> Option<f64> {
        match self.setpoint {
            YawSetpoint::None => None,
            YawSetpoint::Constant(psi) => Some(psi),
            YawSetpoint::Velocity => {
                let v = trajectory.velocity(t);
                if libm::hypot(v[0], v[1]) < YAW_MIN_SPEED {
                    Some(self.last)
                } else {
                    Some(libm::atan2(v[1], v[0]))
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check_velocity(tr: &dyn Trajectory) {
        let h = 1e-5;
        for &t in &[0.0, 0.7, 13.1, 45.0] {
            let (a, b) = (tr.position(t + h), tr.position(t - h));
            let v = tr.velocity(t);
            for i in 0..3 {
                let fd = (a[i] - b[i]) / (2.0 * h);
                assert!((fd - v[i]).abs() < 1e-7, "t {t} axis {i}: {fd} vs {}", v[i]);
            }
        }
    }

    #[test]
    fn yaw_facing_the_velocity_is_unwrapped_around_a_circle() {
        let circle = Circle {
            radius: 1.5,
            height: 1.0,
            rate: 1.0,
        };
        let mut track = YawTrack::new(YawSetpoint::Velocity, &circle);
        // x = r·sin t, y = r·cos t: the velocity (cos t, −sin t) heads at −t.
        let mut last = track.at(&circle, 0.0).unwrap();
        assert!(last.abs() < 1e-12);
        for k in 1..=2000 {
            let t = k as f64 * 0.01;
            let psi = track.at(&circle, t).unwrap();
            assert!((psi + t).abs() < 1e-9, "t {t}: {psi}");
            assert!((psi - last).abs() < 0.1);
            last = psi;
        }
        let hover = Hover { point: [0.0; 3] };
        let mut held = YawTrack::new(YawSetpoint::Velocity, &hover);
        assert_eq!(held.at(&hover, 3.0), Some(0.0));
        let mut none = YawTrack::new(YawSetpoint::None, &circle);
        assert_eq!(none.at(&circle, 1.0), None);
        let mut fixed = YawTrack::new(YawSetpoint::Constant(4.0), &circle);
        assert_eq!(fixed.at(&circle, 1.0), Some(4.0));
    }

    #[test]
    fn velocities_are_the_derivatives_of_positions() {
        check_velocity(&Circle {
            radius: 5.0,
            height: 2.0,
            rate: 2.22e-2 * core::f64::consts::PI,
        });
        check_velocity(&FigureEight {
            size: 3.0,
            height: 1.5,
            rate: 0.3,
        });
    }

    #[test]
    fn circle_starts_at_top_and_error_is_radial() {
        let c = Circle {
            radius: 5.0,
            height: 2.0,
            rate: 0.1,
        };
        assert_eq!(c.position(0.0), [0.0, 5.0, 2.0]);
        // 3-4-5: ρ = 5.3 and z offset 0.4 → 0.5 m.
        assert!((c.error(99.0, &[0.0, -5.3, 2.4]) - 0.5).abs() < 1e-12);
    }

    #[test]
    fn preview_has_hp_plus_one_points_at_ts() {
        let c = AnyTrajectory::Circle(Circle {
            radius: 5.0,
            height: 2.0,
            rate: 0.2,
        });
        let mut out = vec![[9.0; 3]; 3];
        c.preview(1.0, 0.01, 150, &mut out);
        assert_eq!(out.len(), 151);
        assert_eq!(out[0], c.position(1.0));
        assert_eq!(out[150], c.position(1.0 + 150.0 * 0.01));
    }

    #[test]
    fn step_switches_at_its_time() {
        let s = Step {
            from: [0.0; 3],
            to: [1.0, 0.0, 2.0],
            time: 2.0,
        };
        assert_eq!(s.position(1.999), [0.0; 3]);
        assert_eq!(s.position(2.0), [1.0, 0.0, 2.0]);
        assert!((s.error(3.0, &[1.0, 0.0, 0.0]) - 2.0).abs() < 1e-15);
    }
}
