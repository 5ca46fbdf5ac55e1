//! Metrics scored on a window of the flight (the thrust ripple from 20 s, the time-indexed
//! tracking error from `metrics.tracking_from`): a scenario too short to reach a window gets
//! one warning line per metric on stderr, so a metric not measured is never read as a 0.

use quadctl_spec::Scenario;

use crate::tables;

/// The warning lines for the metrics `scenario` (named `label`, flown for `duration` s) is
/// too short to score; `consequence` says what the command does about it (`shown as -`).
pub fn short_scenario(
    label: &str,
    scenario: &Scenario,
    duration: f64,
    consequence: &str,
) -> Vec<String> {
    // A scenario the simulator refuses is reported by the flight itself.
    let Ok(unscored) = quadctl_sim::unscored(duration, scenario.dt, scenario.metrics.tracking_from)
    else {
        return Vec::new();
    };
    unscored
        .into_iter()
        .map(|u| {
            format!(
                "warning: the {} is scored {}, and scenario `{label}` lasts {} s (a flight of at \
                 least {} s scores it): not measured; {consequence}",
                u.metric,
                u.window,
                tables::num(duration),
                tables::num((u.needs * 1e6).round() / 1e6),
            )
        })
        .collect()
}

/// [`short_scenario`]'s lines, printed to stderr.
pub fn warn_short(label: &str, scenario: &Scenario, duration: f64, consequence: &str) {
    for line in short_scenario(label, scenario, duration, consequence) {
        eprintln!("{line}");
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_15_s_scenario_is_warned_about_the_ripple_alone() {
        let mut s = Scenario::paper();
        assert!(short_scenario("paper", &s, s.duration, "shown as -").is_empty());
        s.duration = 15.0;
        let lines = short_scenario("short.toml", &s, 15.0, "shown as -");
        assert_eq!(lines.len(), 1, "{lines:?}");
        let l = &lines[0];
        for part in [
            "thrust ripple",
            "from t = 20 s",
            "`short.toml` lasts 15 s",
            "20.501 s",
            "shown as -",
        ] {
            assert!(l.contains(part), "{part} not in {l}");
        }
        let lines = short_scenario("x", &s, 1.5, "shown as -");
        assert_eq!(lines.len(), 2, "{lines:?}");
        assert!(
            lines[1].contains("tracking RMS / max is scored from t = 2 s"),
            "{}",
            lines[1]
        );
    }
}
