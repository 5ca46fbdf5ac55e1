//! Metrics scored on a window of the flight (the thrust ripple from 20 s, the time-indexed
//! tracking error from `metrics.tracking_from`): a scenario too short to reach a window gets
//! one warning line per metric on stderr, so a metric not measured is never read as a 0.

use quadctl_spec::Scenario;

use crate::tables;

/// What a command does about a metric it cannot score, per metric.
#[derive(Debug, Clone, Copy)]
pub struct Consequence<'a> {
    /// For the thrust ripple.
    pub ripple: &'a str,
    /// For the time-indexed tracking error.
    pub tracking: &'a str,
}

impl<'a> Consequence<'a> {
    /// The same consequence for every metric (`shown as -`).
    pub fn same(text: &'a str) -> Self {
        Consequence {
            ripple: text,
            tracking: text,
        }
    }
}

/// The warning lines for the metrics `scenario` (named `label`, flown for `duration` s) is
/// too short to score, each saying what the command does about that metric.
pub fn short_scenario(
    label: &str,
    scenario: &Scenario,
    duration: f64,
    consequence: Consequence<'_>,
) -> Vec<String> {
    // A scenario the simulator refuses is reported by the flight itself.
    let Ok(unscored) = quadctl_sim::unscored(duration, scenario.dt, scenario.metrics.tracking_from)
    else {
        return Vec::new();
    };
    unscored
        .into_iter()
        .map(|u| {
            let what = if u.metric.contains("ripple") {
                consequence.ripple
            } else {
                consequence.tracking
            };
            // To the microsecond, where that is a number at all.
            let micro = (u.needs * 1e6).round() / 1e6;
            let needs = if micro.is_finite() { micro } else { u.needs };
            format!(
                "warning: the {} is scored {}, and scenario `{label}` lasts {} s (a flight of at \
                 least {} s scores it): not measured; {what}",
                u.metric,
                u.window,
                tables::num(duration),
                tables::num(needs),
            )
        })
        .collect()
}

/// [`short_scenario`]'s lines, printed to stderr.
pub fn warn_short(label: &str, scenario: &Scenario, duration: f64, consequence: Consequence<'_>) {
    for line in short_scenario(label, scenario, duration, consequence) {
        diag!("{line}");
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_15_s_scenario_is_warned_about_the_ripple_alone() {
        let mut s = Scenario::paper();
        assert!(
            short_scenario("paper", &s, s.duration, Consequence::same("shown as -")).is_empty()
        );
        s.duration = 15.0;
        let lines = short_scenario("short.toml", &s, 15.0, Consequence::same("shown as -"));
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
        let each = Consequence {
            ripple: "no ripple target",
            tracking: "no tracking figure",
        };
        let lines = short_scenario("x", &s, 1.5, each);
        assert_eq!(lines.len(), 2, "{lines:?}");
        assert!(
            lines[0].ends_with("no ripple target") && lines[1].ends_with("no tracking figure"),
            "{lines:?}"
        );
        assert!(
            lines[1].contains("tracking RMS / max is scored from t = 2 s"),
            "{}",
            lines[1]
        );
    }

    /// A start no flight reaches is said as written, not as a saturated step count.
    #[test]
    fn a_tracking_window_past_any_flight_is_said_in_exponent_form() {
        let mut s = Scenario::paper();
        s.metrics.tracking_from = 1e308;
        let lines = short_scenario("x", &s, s.duration, Consequence::same("-"));
        let l = lines.last().expect("a tracking line");
        assert!(
            l.contains("from t = 1e308 s") && l.contains("at least 1e308 s"),
            "{l}"
        );
    }
}
