//! The per-run log: one row per controller sample, written as CSV with a header.
//!
//! Units are SI: m, m/s (inertial velocity), rad, rad/s (body rates, rotor speeds), N, N·m;
//! the wind is the inertial wind velocity (mean + gust). `dt_*`/`dr_*` are the TRUE matched
//! disturbances v̇ − u_t and η̈ − u_r, with u = u_mpc − d̂ as the controller applied it.
//! `status` is `ok`, or the first abnormal one of `invalid_measurement`, `invalid_preview`, then the
//! translational (`t_`) and rotational (`r_`) solve status (`iteration_limit`, `infeasible`,
//! `solver_failed`, `invalid_input`); `saturated` is the bit mask of clipped rotor commands.

use std::io::{self, Write};

use quadctl_runtime::{CommandStatus, SolveStatus};

use crate::rotors::Rotors;

/// One logged controller sample.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LogRow {
    /// Time, s.
    pub t: f64,
    /// Position, m.
    pub p: [f64; 3],
    /// Inertial velocity, m/s.
    pub v: [f64; 3],
    /// Euler angles, rad.
    pub eta: [f64; 3],
    /// Body rates, rad/s.
    pub omega: [f64; 3],
    /// Rotor speeds, rad/s.
    pub w: Rotors,
    /// Rotor speed commands as the plant applies them (after its clamp), rad/s.
    pub w_cmd: Rotors,
    /// Rotor forces, N.
    pub f: Rotors,
    /// Wind velocity, inertial, m/s.
    pub wind: [f64; 3],
    /// Tracking error, m.
    pub err: f64,
    /// Set-point s_p(t), m.
    pub setpoint: [f64; 3],
    /// Attitude command η_c, rad.
    pub eta_c: [f64; 3],
    /// Commanded thrust T, N.
    pub thrust: f64,
    /// Commanded body moment, N·m.
    pub moment: [f64; 3],
    /// Applied translational pseudo-input u_t = u_mpc − d̂, m/s².
    pub u_t: [f64; 3],
    /// Applied rotational pseudo-input u_r = u_mpc − d̂, rad/s².
    pub u_r: [f64; 3],
    /// True translational matched disturbance v̇ − u_t, m/s².
    pub d_t: [f64; 3],
    /// True rotational matched disturbance η̈ − u_r, rad/s².
    pub d_r: [f64; 3],
    /// Translational disturbance estimate d̂_t.
    pub d_hat_t: [f64; 3],
    /// Rotational disturbance estimate d̂_r.
    pub d_hat_r: [f64; 3],
    /// Translational observer gain α1.
    pub alpha1_t: [f64; 3],
    /// Rotational observer gain α1.
    pub alpha1_r: [f64; 3],
    /// Translational sliding variable σ.
    pub sigma_t: [f64; 3],
    /// Rotational sliding variable σ.
    pub sigma_r: [f64; 3],
    /// The command's overall status.
    pub command_status: CommandStatus,
    /// Translational MPC solve status.
    pub status_t: SolveStatus,
    /// Rotational MPC solve status.
    pub status_r: SolveStatus,
    /// Bit mask of saturated rotor commands (bit i = rotor i+1).
    pub saturated: u8,
    /// The preview was not H_p + 1 points long ([`quadctl_runtime::Command::preview_mismatch`]).
    pub preview_mismatch: bool,
}

/// The header's columns after the rotors'.
const TAIL: &str = "wind_x,wind_y,wind_z,err,\
xd,yd,zd,phi_c,theta_c,psi_c,thrust,mx,my,mz,ut_x,ut_y,ut_z,ur_x,ur_y,ur_z,\
dt_x,dt_y,dt_z,dr_x,dr_y,dr_z,dhat_t_x,dhat_t_y,dhat_t_z,dhat_r_x,dhat_r_y,dhat_r_z,\
alpha1_t_x,alpha1_t_y,alpha1_t_z,alpha1_r_x,alpha1_r_y,alpha1_r_z,\
sigma_t_x,sigma_t_y,sigma_t_z,sigma_r_x,sigma_r_y,sigma_r_z,status,saturated";

fn solve_token(s: SolveStatus) -> Option<&'static str> {
    match s {
        SolveStatus::Unconstrained | SolveStatus::Optimal { .. } => None,
        SolveStatus::IterationLimit => Some("iteration_limit"),
        SolveStatus::Infeasible => Some("infeasible"),
        SolveStatus::SolverFailed => Some("solver_failed"),
        SolveStatus::InvalidInput => Some("invalid_input"),
    }
}

impl LogRow {
    /// The CSV header of a vehicle of `rotors` rotors: state, rotor speeds `w1..`, commands
    /// `w1_cmd..` and forces `f1..` (one column each per rotor), wind and error first, then the
    /// extras for plots.
    pub fn header(rotors: usize) -> String {
        let per_rotor =
            |f: &dyn Fn(usize) -> String| (1..=rotors).map(f).collect::<Vec<_>>().join(",");
        format!(
            "t,x,y,z,vx,vy,vz,phi,theta,psi,p,q,r,{},{},{},{TAIL}",
            per_rotor(&|i| format!("w{i}")),
            per_rotor(&|i| format!("w{i}_cmd")),
            per_rotor(&|i| format!("f{i}")),
        )
    }

    /// The `status` column's token (see the module doc).
    pub fn status_token(&self) -> String {
        if self.command_status == CommandStatus::InvalidMeasurement {
            return "invalid_measurement".to_string();
        }
        if self.preview_mismatch {
            return "invalid_preview".to_string();
        }
        if let Some(s) = solve_token(self.status_t) {
            return format!("t_{s}");
        }
        if let Some(s) = solve_token(self.status_r) {
            return format!("r_{s}");
        }
        "ok".to_string()
    }

    /// The numeric columns in header order (everything but `status` and `saturated`).
    pub fn values(&self) -> Vec<f64> {
        let mut v = Vec::with_capacity(57 + 3 * self.w.len());
        v.push(self.t);
        for a in [&self.p, &self.v, &self.eta, &self.omega] {
            v.extend_from_slice(a);
        }
        for a in [&self.w, &self.w_cmd, &self.f] {
            v.extend_from_slice(a);
        }
        v.extend_from_slice(&self.wind);
        v.push(self.err);
        v.extend_from_slice(&self.setpoint);
        v.extend_from_slice(&self.eta_c);
        v.push(self.thrust);
        for a in [
            &self.moment,
            &self.u_t,
            &self.u_r,
            &self.d_t,
            &self.d_r,
            &self.d_hat_t,
            &self.d_hat_r,
            &self.alpha1_t,
            &self.alpha1_r,
            &self.sigma_t,
            &self.sigma_r,
        ] {
            v.extend_from_slice(a);
        }
        v
    }
}

/// Write `rows` as CSV with [`LogRow::header`] of their rotor count (the first row's; a
/// flight's rows all have one); numbers in Rust's shortest round-trip form.
pub fn write_csv(rows: &[LogRow], w: impl Write) -> io::Result<()> {
    let mut w = io::BufWriter::new(w);
    let rotors = rows.first().map_or(4, |r| r.w.len());
    writeln!(w, "{}", LogRow::header(rotors))?;
    for row in rows {
        for x in row.values() {
            write!(w, "{x},")?;
        }
        writeln!(w, "{},{}", row.status_token(), row.saturated)?;
    }
    w.flush()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn header_and_rows_have_the_same_width() {
        let cols = LogRow::header(4).split(',').count();
        assert_eq!(cols, LogRow::default().values().len() + 2);
        let mut out = Vec::new();
        write_csv(&[LogRow::default(), LogRow::default()], &mut out).unwrap();
        let text = String::from_utf8(out).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines.len(), 3);
        assert!(lines.iter().all(|l| l.split(',').count() == cols));
        assert!(lines[0].starts_with(
            "t,x,y,z,vx,vy,vz,phi,theta,psi,p,q,r,w1,w2,w3,w4,w1_cmd,w2_cmd,w3_cmd,w4_cmd,\
             f1,f2,f3,f4,wind_x,wind_y,wind_z,err,"
        ));
        assert!(lines[1].ends_with(",ok,0"));
        // Six rotors: six columns of each per-rotor kind.
        let six = LogRow {
            w: Rotors::zeros(6),
            w_cmd: Rotors::zeros(6),
            f: Rotors::zeros(6),
            ..LogRow::default()
        };
        let mut out = Vec::new();
        write_csv(&[six], &mut out).unwrap();
        let text = String::from_utf8(out).unwrap();
        assert!(text.starts_with(
            "t,x,y,z,vx,vy,vz,phi,theta,psi,p,q,r,w1,w2,w3,w4,w5,w6,w1_cmd,w2_cmd,w3_cmd,w4_cmd,\
             w5_cmd,w6_cmd,f1,f2,f3,f4,f5,f6,wind_x,"
        ));
        assert!(text.lines().all(|l| l.split(',').count() == cols + 6));
    }

    #[test]
    fn status_token_reports_the_first_abnormal_status() {
        let mut r = LogRow {
            status_r: SolveStatus::Infeasible,
            ..LogRow::default()
        };
        assert_eq!(r.status_token(), "r_infeasible");
        r.status_t = SolveStatus::IterationLimit;
        assert_eq!(r.status_token(), "t_iteration_limit");
        r.command_status = CommandStatus::InvalidMeasurement;
        assert_eq!(r.status_token(), "invalid_measurement");
    }
}
