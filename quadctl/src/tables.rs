//! Tables 3 and 4: our metrics beside the paper's, as plain text.

use std::fmt::Write as _;

use quadctl_sim::{Rotors, SampleCounts};

use crate::cli::ControllerArg;

/// The metrics of one run that the tables show.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Metrics {
    /// ∫ error² dt, m²·s.
    pub ise: f64,
    /// ∫ |error| dt, m·s.
    pub iae: f64,
    /// E_r = Σ f_i integrals, N·s.
    pub er: f64,
    /// ∫ |f_i| dt per rotor, N·s.
    pub rotor: Rotors,
    /// The worst rotor's thrust ripple from 20 s, N (`quadctl_sim::metrics`); `None` when the
    /// run was too short to measure it.
    pub ripple: Option<f64>,
    /// The time-indexed tracking error |p(t) − s_p(t)| from the scenario's
    /// `metrics.tracking_from`: (RMS, max), m; `None` when the run ended before it.
    pub tracking: Option<(f64, f64)>,
    /// The run stopped early (non-finite state or error beyond the scenario's bound).
    pub diverged: bool,
    /// Failed solves, iteration-limit hits, invalid measurements and clipped commands.
    pub counts: SampleCounts,
}

impl Metrics {
    /// More than 1 % of the samples failed or were invalid
    /// ([`quadctl_sim::DEGRADED_FRACTION`]): the run's numbers are not the controller's.
    pub fn degraded(&self) -> bool {
        self.counts.degraded()
    }
}

/// The paper's Table 3 (ISE, IAE) and Table 4 (f1..f4, E_r) for one controller.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PaperRow {
    /// ISE.
    pub ise: f64,
    /// IAE.
    pub iae: f64,
    /// f1..f4.
    pub rotor: [f64; 4],
    /// E_r.
    pub er: f64,
}

/// The paper's numbers (Komiyama et al. 2025, Tables 3 and 4;
/// docs/model.md, "Scenario and metrics").
pub fn paper_row(c: ControllerArg) -> PaperRow {
    match c {
        ControllerArg::Mpc => PaperRow {
            ise: 2701.0,
            iae: 515.2,
            rotor: [1727.0, 1723.0, 1729.0, 1746.0],
            er: 6925.0,
        },
        ControllerArg::Smdo => PaperRow {
            ise: 17.77,
            iae: 33.03,
            rotor: [1784.0, 1689.0, 1762.0, 1712.0],
            er: 6947.0,
        },
        ControllerArg::Stsmdo => PaperRow {
            ise: 10.98,
            iae: 11.88,
            rotor: [1751.0, 1700.0, 1742.0, 1724.0],
            er: 6917.0,
        },
        ControllerArg::Astsmdo => PaperRow {
            ise: 3.542,
            iae: 5.502,
            rotor: [1742.0, 1708.0, 1733.0, 1730.0],
            er: 6913.0,
        },
    }
}

/// The tables' and the JSON's label: `mpc`, `mpc+smdo`, ...
pub fn label(c: ControllerArg) -> &'static str {
    match c {
        ControllerArg::Mpc => "mpc",
        ControllerArg::Smdo => "mpc+smdo",
        ControllerArg::Stsmdo => "mpc+stsmdo",
        ControllerArg::Astsmdo => "mpc+astsmdo",
    }
}

/// The paper's spelling: `MPC`, `MPC+SMDO`, ...
pub fn title(c: ControllerArg) -> String {
    label(c).to_uppercase()
}

/// `x` with about four significant digits, as the paper prints them (3.542, 10.98, 2701, 6913).
pub fn sig4(x: f64) -> String {
    if !x.is_finite() {
        return format!("{x}");
    }
    let a = x.abs();
    if a != 0.0 && !(1e-3..1e6).contains(&a) {
        return format!("{x:.3e}");
    }
    let decimals = if a >= 1000.0 {
        0
    } else if a >= 100.0 {
        1
    } else if a >= 10.0 {
        2
    } else {
        3
    };
    format!("{x:.decimals$}")
}

/// `x` as Rust prints it when it is of ordinary size (`100`, `0.25`), in exponent form
/// otherwise (`1e300` instead of 301 digits, `1e-9`).
pub fn num(x: f64) -> String {
    quadctl_spec::shown::number(x)
}

/// Tables 3 and 4 for the runs (in the order given). With `with_paper`, each controller gets
/// a second row with the paper's numbers. `tracking_from` (s) is where the time-indexed
/// tracking columns start scoring (the scenario's `metrics.tracking_from`).
pub fn render(runs: &[(ControllerArg, Metrics)], with_paper: bool, tracking_from: f64) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "Table 3: tracking error (ISE, IAE: distance to the path; tracking: to the set-point of the same instant)"
    );
    let _ = writeln!(
        s,
        "{:<14} {:<6} {:>12} {:>12} {:>24}",
        "controller", "", "ISE m²s", "IAE m·s", "tracking RMS / max, cm"
    );
    for (c, m) in runs {
        let _ = writeln!(
            s,
            "{:<14} {:<6} {:>12} {:>12} {:>24}{}",
            title(*c),
            "ours",
            sig4(m.ise),
            sig4(m.iae),
            tracking_cell(m.tracking),
            flag(m)
        );
        if with_paper {
            // The paper reports no time-indexed error.
            let p = paper_row(*c);
            let _ = writeln!(
                s,
                "{:<14} {:<6} {:>12} {:>12} {:>24}",
                "",
                "paper",
                sig4(p.ise),
                sig4(p.iae),
                "-"
            );
        }
    }
    let _ = writeln!(
        s,
        "tracking: RMS and max of |p(t) - s_p(t)| from t = {} s (metrics.tracking_from; \
         -: not measured, run too short; none published)",
        num(tracking_from)
    );
    let _ = writeln!(s);
    let _ = writeln!(
        s,
        "Table 4: rotor effort ∫|f_i| dt and E_r, N·s, and thrust ripple, N"
    );
    // One column per rotor, as many as the vehicle has (the paper's four).
    let rotors = runs.first().map_or(4, |(_, m)| m.rotor.len());
    let cells = |v: &[f64]| -> String { v.iter().map(|x| format!(" {:>9}", sig4(*x))).collect() };
    let heads: String = (1..=rotors)
        .map(|i| format!(" {:>9}", format!("f{i}")))
        .collect();
    let _ = writeln!(
        s,
        "{:<14} {:<6}{heads} {:>10} {:>11}",
        "controller", "", "E_r", "ripple (N)"
    );
    for (c, m) in runs {
        let _ = writeln!(
            s,
            "{:<14} {:<6}{} {:>10} {:>11}{}",
            title(*c),
            "ours",
            cells(&m.rotor),
            sig4(m.er),
            ripple_cell(m.ripple),
            flag(m)
        );
        if with_paper {
            // The paper does not report a ripple.
            let p = paper_row(*c);
            let _ = writeln!(
                s,
                "{:<14} {:<6}{} {:>10} {:>11}",
                "",
                "paper",
                cells(&p.rotor),
                sig4(p.er),
                "-"
            );
        }
    }
    let _ = writeln!(
        s,
        "ripple: RMS of f_i minus its centred {} s mean from t = {} s, worst rotor \
         (-: not measured, run too short; none published)",
        quadctl_sim::RIPPLE_WINDOW,
        quadctl_sim::RIPPLE_START
    );
    s
}

/// What follows a run's row: `  DIVERGED`, `  DEGRADED`, both, or nothing.
fn flag(m: &Metrics) -> String {
    let mut f = String::new();
    if m.diverged {
        f.push_str("  DIVERGED");
    }
    if m.degraded() {
        f.push_str("  DEGRADED");
    }
    f
}

/// The samples table: per run, the samples flown and how many failed, hit the iteration cap,
/// were refused as invalid or had a clipped rotor command.
pub fn render_samples(runs: &[(ControllerArg, Metrics)]) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "Samples: failed solves, iteration-limit hits, invalid measurements or previews, clipped commands"
    );
    let _ = writeln!(
        s,
        "{:<14} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9}",
        "controller", "samples", "failed", "iter-cap", "invalid", "preview", "clipped"
    );
    for (c, m) in runs {
        let k = &m.counts;
        let _ = writeln!(
            s,
            "{:<14} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9}{}",
            title(*c),
            k.samples,
            k.failed_solves,
            k.iteration_limits,
            k.invalid_measurements,
            k.invalid_previews,
            k.clipped,
            if m.degraded() { "  DEGRADED" } else { "" }
        );
    }
    let _ = writeln!(
        s,
        "(a run with more than {} % of its samples failed, invalid or with a bad preview is DEGRADED)",
        quadctl_sim::DEGRADED_FRACTION * 100.0
    );
    s
}

/// A tracking cell: `RMS / max` in cm ([`sig4`]), or `-` when not measured.
pub fn tracking_cell(tracking: Option<(f64, f64)>) -> String {
    tracking.map_or_else(
        || "-".to_string(),
        |(rms, max)| format!("{} / {}", sig4(100.0 * rms), sig4(100.0 * max)),
    )
}

/// A ripple cell: [`sig4`], or `-` when not measured.
pub fn ripple_cell(ripple: Option<f64>) -> String {
    ripple.map_or_else(|| "-".to_string(), sig4)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sig4_matches_the_papers_style() {
        assert_eq!(sig4(3.5421), "3.542");
        assert_eq!(sig4(10.981), "10.98");
        assert_eq!(sig4(515.24), "515.2");
        assert_eq!(sig4(6913.4), "6913");
        assert_eq!(sig4(1.5e7), "1.500e7");
        assert_eq!(sig4(f64::NAN), "NaN");
    }

    #[test]
    fn num_keeps_ordinary_numbers_and_shortens_huge_ones() {
        assert_eq!(num(100.0), "100");
        assert_eq!(num(0.25), "0.25");
        assert_eq!(num(1e300), "1e300");
        assert_eq!(num(-2.5e-12), "-2.5e-12");
        assert!(num(f64::MAX).len() < 30);
    }

    #[test]
    fn paper_e_r_is_the_sum_of_the_rotor_integrals() {
        // Table 4's own consistency: E_r = f1 + f2 + f3 + f4 to the paper's rounding (±2 N·s).
        for c in [
            ControllerArg::Mpc,
            ControllerArg::Smdo,
            ControllerArg::Stsmdo,
            ControllerArg::Astsmdo,
        ] {
            let p = paper_row(c);
            let sum: f64 = p.rotor.iter().sum();
            assert!((sum - p.er).abs() <= 2.0, "{c:?}: {sum} vs {}", p.er);
        }
    }

    #[test]
    fn render_has_one_row_per_run_and_paper_rows_on_request() {
        let m = Metrics {
            ise: 1.0,
            iae: 2.0,
            er: 4.0,
            rotor: Rotors::from_array([1.0; 4]),
            ripple: Some(0.0625),
            tracking: Some((0.0123, 0.05)),
            diverged: true,
            counts: SampleCounts::default(),
        };
        let short = Metrics {
            ripple: None,
            tracking: None,
            ..m
        };
        let runs = [(ControllerArg::Mpc, m), (ControllerArg::Astsmdo, short)];
        let with = render(&runs, true, 2.0);
        let without = render(&runs, false, 2.0);
        assert_eq!(with.matches("paper").count(), 4);
        assert_eq!(without.matches("paper").count(), 0);
        assert_eq!(without.matches("MPC+ASTSMDO").count(), 2);
        assert_eq!(without.matches("DIVERGED").count(), 4);
        assert!(with.contains("2701") && with.contains("6913"));
        assert!(without.contains("ripple (N)"));
        let table4: Vec<&str> = without
            .lines()
            .skip_while(|l| !l.starts_with("Table 4"))
            .collect();
        assert!(table4[2].contains(" 0.062 "), "{}", table4[2]);
        assert!(table4[3].contains(" - "), "{}", table4[3]);
        // Table 3's tracking columns: cm, and `-` for the run too short to measure them.
        let table3: Vec<&str> = without.lines().take_while(|l| !l.is_empty()).collect();
        assert!(
            table3[1].contains("tracking RMS / max, cm"),
            "{}",
            table3[1]
        );
        assert!(table3[2].contains(" 1.230 / 5.000"), "{}", table3[2]);
        assert!(
            table3[3].trim_end().ends_with("-  DIVERGED"),
            "{}",
            table3[3]
        );
        assert!(table3[4].contains("from t = 2 s"), "{}", table3[4]);
    }
}
