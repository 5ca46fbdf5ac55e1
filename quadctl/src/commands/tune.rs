//! `quadctl tune`: search MPC weights, horizons and observer gains for a tuning that is
//! certified stable over a mass range and delay and flies cleanly; write it as a spec.
//!
//! Three stages, each reproducible (fixed grids, seeded flights):
//! 1. **Analysis** (no flight): every MPC candidate of the grid is designed and its hover loop
//!    analysed; those certified stable over `--mass` at `--delay` samples are ranked by the
//!    translational bandwidth (a faster outer loop tracks better) and the best few kept.
//! 2. **Flights**: each kept MPC is flown on the scenario with every observer setting of the
//!    grid, per kind; a flight that diverged or is `degraded` (more than 1 % of its samples
//!    failed or invalid, [`quadctl_sim::counts`]: its figures are not the controller's) rules its
//!    setting out; a setting qualifies when its rotor thrust ripple is at most `--ripple`; the
//!    qualifying one with the smallest objective (`--objective`: the paper's ISE, or the RMS of
//!    the time-indexed tracking error) wins its kind (when none qualifies, the one with the
//!    smallest ripple, and the trade-off is printed).
//!
//! The defaults come from the spec: `--mass` its vehicle mass ±20 %, `--ripple-delayed` its
//! `analysis.ripple_max` (the budget `check` certifies) and `--ripple` a fifth of that (the
//! ratio of the search that wrote `specs/robust.toml`, 0.2 N and 1 N). A scenario too short to
//! score the ripple (from 20 s) is warned about and the ripple targets are not applied.
//! 3. **Robustness**: the MPC whose ASTSMDO flies best is flown with its four controllers at
//!    masses over `--mass` and at `--delay` samples; the first MPC with no divergence and no
//!    degraded flight anywhere is written, with a comment saying how it was found.
//!
//! Candidates fly the design's unconstrained law from memory ([`DesignLaw`]), on every core.
//!
//! Sharded, stage 2 (most of the flights) is split over machines: `--shard i/n` runs stage 1
//! and flies the stage-2 jobs k (kept MPC c, observer setting o: k = c · settings + o) with
//! k mod n = i − 1 into `tune-i-of-n.csv`; `--from-shards` runs stage 1, reads every flight
//! back from the n files instead of flying it, and runs stage 3. Stage 1 is deterministic, so
//! each process ranks the same candidates; the files' first line names the search, and each row
//! its candidate's and setting's grid numbers, so flights of another search are refused. The
//! figures are written in Rust's shortest round-trip form: read back, they are the same bits,
//! and the spec written is the unsharded search's, byte for byte.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use quadctl_codegen::design::closed_loop::{self, LoopInputs};
use quadctl_codegen::design::law::DesignLaw;
use quadctl_runtime::Core;
use quadctl_spec::{Scenario, Spec};
use rayon::prelude::*;

use crate::cli::{ObjectiveArg, TuneArgs};
use crate::commands::inputs;
use crate::error::{read_error, CliError, CliResult};
use crate::output;

/// When no setting of a kind meets the ripple target with the delay: how much more ISE than
/// the best (without the delay) may be traded for less ripple with it.
const ISE_SLACK: f64 = 1.5;

/// `--ripple`'s default is `--ripple-delayed`'s (`analysis.ripple_max`) over this.
const NOMINAL_RIPPLE_DIVISOR: f64 = 5.0;
/// `--mass`'s default half-width, a fraction of the spec's vehicle mass.
const MASS_SPREAD: f64 = 0.2;

/// The search's settings: the arguments, with the defaults the base spec gives.
#[derive(Debug, Clone, PartialEq)]
struct Settings {
    /// Truth masses certified and flown, kg.
    mass: [f64; 2],
    /// Ripple targets without and with the delay, N RMS.
    ripple: f64,
    ripple_delayed: f64,
    objective: ObjectiveArg,
    grid: Axes,
    /// The lists searched when none is given ([`Axes::defaults`] of the base spec).
    base_grid: Axes,
}

/// The lists the MPC grid takes its horizons and reference time constants from.
#[derive(Debug, Clone, PartialEq)]
struct Axes {
    translation_hp: Vec<usize>,
    translation_hu: Vec<usize>,
    translation_tref: Vec<f64>,
    rotation_hp: Vec<usize>,
    rotation_hu: Vec<usize>,
    rotation_tref: Vec<f64>,
}

impl Axes {
    /// The lists searched when none is given: the base spec's translational horizons, H_u
    /// and T_ref, and the rotational H_p and T_ref of the shipped search.
    fn defaults(base: &Spec) -> Axes {
        Axes {
            translation_hp: vec![base.translation.hp],
            translation_hu: vec![base.translation.hu],
            translation_tref: vec![base.translation.tref],
            rotation_hp: vec![10, 20, 30, 40],
            rotation_hu: vec![base.rotation.hu],
            rotation_tref: vec![0.05, 0.1, 0.2],
        }
    }

    /// The flags that give these lists where they differ from `defaults`, ` --flag a,b` each.
    fn flags(&self, defaults: &Axes) -> String {
        fn list<T: std::fmt::Display>(v: &[T]) -> String {
            v.iter().map(T::to_string).collect::<Vec<_>>().join(",")
        }
        let mut out = String::new();
        for (flag, ours, theirs) in [
            (
                "translation-hp",
                list(&self.translation_hp),
                list(&defaults.translation_hp),
            ),
            (
                "translation-hu",
                list(&self.translation_hu),
                list(&defaults.translation_hu),
            ),
            (
                "translation-tref",
                list(&self.translation_tref),
                list(&defaults.translation_tref),
            ),
            (
                "rotation-hp",
                list(&self.rotation_hp),
                list(&defaults.rotation_hp),
            ),
            (
                "rotation-hu",
                list(&self.rotation_hu),
                list(&defaults.rotation_hu),
            ),
            (
                "rotation-tref",
                list(&self.rotation_tref),
                list(&defaults.rotation_tref),
            ),
        ] {
            if ours != theirs {
                let _ = write!(out, " --{flag} {ours}");
            }
        }
        out
    }
}

/// The search's settings from `args` and the base spec (usage errors for values it cannot use).
fn settings(args: &TuneArgs, base: &Spec) -> CliResult<Settings> {
    let m = base.vehicle.mass;
    let mass = match args.mass {
        Some(r) => [r.lo, r.hi],
        None => [(1.0 - MASS_SPREAD) * m, (1.0 + MASS_SPREAD) * m],
    };
    let budget = base.analysis.ripple_max;
    let ripple_delayed = args.ripple_delayed.unwrap_or(budget);
    let ripple = args.ripple.unwrap_or(budget / NOMINAL_RIPPLE_DIVISOR);
    let defaults = Axes::defaults(base);
    let pick = |given: &[usize], default: &[usize]| {
        if given.is_empty() {
            default.to_vec()
        } else {
            given.to_vec()
        }
    };
    let pick_f = |given: &[f64], default: &[f64]| {
        if given.is_empty() {
            default.to_vec()
        } else {
            given.to_vec()
        }
    };
    let grid = Axes {
        translation_hp: pick(&args.translation_hp, &defaults.translation_hp),
        translation_hu: pick(&args.translation_hu, &defaults.translation_hu),
        translation_tref: pick_f(&args.translation_tref, &defaults.translation_tref),
        rotation_hp: pick(&args.rotation_hp, &defaults.rotation_hp),
        rotation_hu: pick(&args.rotation_hu, &defaults.rotation_hu),
        rotation_tref: pick_f(&args.rotation_tref, &defaults.rotation_tref),
    };
    let max_hp = quadctl_spec::MAX_HORIZON;
    for (flag, v) in [
        ("--translation-hp", &grid.translation_hp),
        ("--translation-hu", &grid.translation_hu),
        ("--rotation-hp", &grid.rotation_hp),
        ("--rotation-hu", &grid.rotation_hu),
    ] {
        if let Some(h) = v.iter().find(|h| !(1..=max_hp).contains(*h)) {
            return Err(CliError::usage(format!(
                "{flag} {h}: give horizons in 1..={max_hp} samples"
            )));
        }
    }
    for (flag, v) in [
        ("--translation-tref", &grid.translation_tref),
        ("--rotation-tref", &grid.rotation_tref),
    ] {
        // NaN is refused too.
        if let Some(t) = v.iter().find(|t| !(t.is_finite() && **t > 0.0)) {
            return Err(CliError::usage(format!(
                "{flag} {t}: give reference time constants > 0 s"
            )));
        }
    }
    for (hu, hp, what) in [
        (&grid.translation_hu, &grid.translation_hp, "translation"),
        (&grid.rotation_hu, &grid.rotation_hp, "rotation"),
    ] {
        let (lo_hu, hi_hp) = (hu.iter().min(), hp.iter().max());
        if let (Some(&u), Some(&p)) = (lo_hu, hi_hp) {
            if u > p {
                return Err(CliError::usage(format!(
                    "--{what}-hu {u} is above every --{what}-hp (at most {p}): H_u <= H_p"
                )));
            }
        }
    }
    let grid_len = grid.translation_hp.len()
        * grid.translation_hu.len()
        * grid.translation_tref.len()
        * grid.rotation_hp.len()
        * grid.rotation_hu.len()
        * grid.rotation_tref.len();
    if grid_len > MAX_AXES_POINTS {
        return Err(CliError::usage(format!(
            "the horizon and tref lists make {grid_len} combinations (each searched with 60 weight \
             settings), more than {MAX_AXES_POINTS}; give shorter lists"
        )));
    }
    Ok(Settings {
        mass,
        ripple,
        ripple_delayed,
        objective: args.objective,
        grid,
        base_grid: defaults,
    })
}

/// Most combinations of the horizon and tref lists (the default grid has 12).
const MAX_AXES_POINTS: usize = 1000;

/// One MPC candidate: the fields the grid varies.
#[derive(Debug, Clone, Copy, PartialEq)]
struct MpcPoint {
    translation_hp: usize,
    translation_hu: usize,
    translation_tref: f64,
    rotation_hu: usize,
    translation_r: f64,
    rotation_hp: usize,
    rotation_r: f64,
    /// Yaw's weight over roll's and pitch's (yaw is outside the cascade, and its moment is the
    /// rotors' most expensive: b/(4d) N of rotor force per N·m).
    yaw_factor: f64,
    rotation_tref: f64,
}

/// One observer setting of one kind.
#[derive(Debug, Clone, Copy, PartialEq)]
enum ObserverPoint {
    None,
    Smdo {
        alpha: f64,
        filter: f64,
    },
    Stsmdo {
        alpha1: f64,
        alpha2: f64,
    },
    Astsmdo {
        alpha_m: f64,
        kappa: f64,
        mu: f64,
        alpha1_max: f64,
    },
}

impl ObserverPoint {
    fn kind(&self) -> quadctl_spec::ObserverKind {
        match self {
            ObserverPoint::None => quadctl_spec::ObserverKind::None,
            ObserverPoint::Smdo { .. } => quadctl_spec::ObserverKind::Smdo,
            ObserverPoint::Stsmdo { .. } => quadctl_spec::ObserverKind::Stsmdo,
            ObserverPoint::Astsmdo { .. } => quadctl_spec::ObserverKind::Astsmdo,
        }
    }

    fn apply(&self, spec: &mut Spec) {
        let o = &mut spec.observer;
        match *self {
            ObserverPoint::None => {}
            ObserverPoint::Smdo { alpha, filter } => {
                o.smdo_alpha = alpha;
                o.smdo_filter = filter;
            }
            ObserverPoint::Stsmdo { alpha1, alpha2 } => {
                o.stsmdo_alpha1 = alpha1;
                o.stsmdo_alpha2 = alpha2;
            }
            ObserverPoint::Astsmdo {
                alpha_m,
                kappa,
                mu,
                alpha1_max,
            } => {
                o.astsmdo_alpha1_max = alpha1_max;
                o.astsmdo_alpha_m = alpha_m;
                o.astsmdo_alpha1_init = alpha_m;
                o.astsmdo_kappa1 = kappa;
                o.astsmdo_kappa2 = kappa;
                o.astsmdo_mu = mu;
            }
        }
    }

    fn describe(&self) -> String {
        match *self {
            ObserverPoint::None => "MPC alone".into(),
            ObserverPoint::Smdo { alpha, filter } => {
                format!("smdo alpha {alpha}, filter {filter} s")
            }
            ObserverPoint::Stsmdo { alpha1, alpha2 } => {
                format!("stsmdo alpha1 {alpha1}, alpha2 {alpha2}")
            }
            ObserverPoint::Astsmdo {
                alpha_m,
                kappa,
                mu,
                alpha1_max,
            } => format!(
                "astsmdo alpha_m {alpha_m}, kappa1 = kappa2 {kappa}, mu {mu}, alpha1_max {alpha1_max}"
            ),
        }
    }
}

/// The MPC grid: the weights, and the horizons and T_ref of `axes` (rotation q stays the base
/// spec's). The lists of `axes` are the outer loops, so with one value each the grid's order
/// is the weights' alone; a pair with H_u > H_p is left out.
fn mpc_grid(axes: &Axes) -> Vec<MpcPoint> {
    let mut g = Vec::new();
    for &translation_hp in &axes.translation_hp {
        for &translation_hu in axes.translation_hu.iter().filter(|&&u| u <= translation_hp) {
            for &translation_tref in &axes.translation_tref {
                for &rotation_hu in &axes.rotation_hu {
                    for translation_r in [0.03, 0.1, 0.3, 1.0, 3.0] {
                        for &rotation_hp in axes.rotation_hp.iter().filter(|&&p| p >= rotation_hu) {
                            for rotation_r in [0.3, 0.5, 1.0, 2.0] {
                                for yaw_factor in [1.0, 10.0, 100.0] {
                                    for &rotation_tref in &axes.rotation_tref {
                                        g.push(MpcPoint {
                                            translation_hp,
                                            translation_hu,
                                            translation_tref,
                                            rotation_hu,
                                            translation_r,
                                            rotation_hp,
                                            rotation_r,
                                            yaw_factor,
                                            rotation_tref,
                                        });
                                    }
                                }
                            }
                        }
                    }
                }
            }
        }
    }
    g
}

/// The observer grid, every kind.
fn observer_grid() -> Vec<ObserverPoint> {
    let mut g = vec![ObserverPoint::None];
    for alpha in [3.0, 4.0, 5.0, 8.0] {
        for filter in [0.05, 0.1, 0.2, 0.3, 0.5, 0.7, 1.0] {
            g.push(ObserverPoint::Smdo { alpha, filter });
        }
    }
    for alpha1 in [2.0, 4.0, 6.0] {
        for alpha2 in [2.0, 4.0, 6.0, 8.0] {
            g.push(ObserverPoint::Stsmdo { alpha1, alpha2 });
        }
    }
    for alpha_m in [2.0, 3.0, 5.0] {
        for kappa in [5.0, 10.0, 20.0, 40.0] {
            for mu in [0.005, 0.01] {
                for alpha1_max in [6.0, 20.0] {
                    g.push(ObserverPoint::Astsmdo {
                        alpha_m,
                        kappa,
                        mu,
                        alpha1_max,
                    });
                }
            }
        }
    }
    g
}

fn with_mpc(base: &Spec, p: &MpcPoint) -> Spec {
    let mut s = base.clone();
    s.translation.hp = p.translation_hp;
    s.translation.hu = p.translation_hu;
    s.translation.tref = p.translation_tref;
    s.rotation.hu = p.rotation_hu;
    s.translation.r = [p.translation_r; 3];
    s.rotation.hp = p.rotation_hp;
    s.rotation.r = [p.rotation_r, p.rotation_r, p.rotation_r * p.yaw_factor];
    s.rotation.tref = p.rotation_tref;
    s
}

/// What one flight gave.
#[derive(Debug, Clone, Copy)]
struct Flight {
    diverged: bool,
    /// More than 1 % of the controller samples failed or were invalid.
    degraded: bool,
    ise: f64,
    iae: f64,
    /// The worst rotor's thrust ripple, N; `None` when the scenario is too short to score it.
    ripple: Option<f64>,
    /// RMS of the time-indexed tracking error, m; `None` when the flight ended before
    /// `metrics.tracking_from`.
    tracking: Option<f64>,
}

impl Flight {
    /// The ripple the targets are compared with: an unmeasured one (a scenario too short for
    /// it, warned about) does not rule a setting out.
    fn ripple_or_zero(&self) -> f64 {
        self.ripple.unwrap_or(0.0)
    }

    /// What `objective` minimises (an unmeasured tracking error is the worst).
    fn score(&self, objective: ObjectiveArg) -> f64 {
        match objective {
            ObjectiveArg::Paper => self.ise,
            ObjectiveArg::Tracking => self.tracking.unwrap_or(f64::INFINITY),
        }
    }

    /// Whether its figures may be compared: it neither diverged nor is degraded.
    fn sound(&self) -> bool {
        !self.diverged && !self.degraded
    }

    /// What makes it unsound, for the messages.
    fn fault(&self) -> &'static str {
        match (self.diverged, self.degraded) {
            (true, _) => "diverged",
            (false, true) => "degraded",
            (false, false) => "sound",
        }
    }
}

/// [`fly`] on a vehicle of `N` rotors (`None` when the spec has another count).
fn fly_rotors<const N: usize>(
    cand: &Candidate,
    spec: &Spec,
    kind: quadctl_spec::ObserverKind,
    scenario: &Scenario,
) -> Option<quadctl_sim::RunResult> {
    let mut params = spec.core_params_for::<N>()?;
    params.observer.kind = kind;
    let (t, r) = &cand.laws;
    let mut c: Core<_, _, f64, N> = Core::new(params, t.clone(), r.clone());
    quadctl_sim::run(&mut c, scenario, &quadctl_sim::RunOptions::default()).ok()
}

/// Fly the candidate's laws with `spec`'s core parameters and observer `kind` (the observer
/// settings do not enter the MPC design, so one design serves every setting).
fn fly(
    cand: &Candidate,
    spec: &Spec,
    kind: quadctl_spec::ObserverKind,
    scenario: &Scenario,
) -> Option<Flight> {
    let r = match spec.vehicle.rotors.len() {
        6 => fly_rotors::<6>(cand, spec, kind, scenario),
        8 => fly_rotors::<8>(cand, spec, kind, scenario),
        _ => fly_rotors::<4>(cand, spec, kind, scenario),
    }?;
    Some(Flight {
        diverged: r.diverged,
        degraded: r.metrics.counts.degraded(),
        ise: r.metrics.ise,
        iae: r.metrics.iae,
        ripple: r.metrics.ripple_measured(),
        tracking: r.metrics.tracking_measured().map(|t| t.0),
    })
}

/// An analysed MPC candidate.
struct Candidate {
    /// Its number in [`mpc_grid`].
    index: usize,
    point: MpcPoint,
    spec: Spec,
    /// Its translational and rotational laws, designed once.
    laws: (DesignLaw, DesignLaw),
    bandwidth: f64,
    delay_margin: i64,
}

/// One setting's flights: on the scenario, and on it with the certified delay.
#[derive(Debug, Clone, Copy)]
struct Scored {
    nominal: Flight,
    delayed: Flight,
}

/// The winner of one kind for one MPC.
#[derive(Debug, Clone, Copy)]
struct Pick {
    point: ObserverPoint,
    flight: Flight,
    delayed: Flight,
    qualified: bool,
}

/// Run `quadctl tune`.
pub fn run(args: TuneArgs) -> CliResult {
    check_numbers(&args)?;
    // What the search reads (the scenario's `plant.from_spec` included): never written over.
    let scenario_files = inputs::scenario_files(&args.scenario);
    let mut read: Vec<&Path> = args.spec.iter().map(|p| p.as_path()).collect();
    read.extend(scenario_files.iter().map(|p| p.as_path()));
    read.extend(args.from_shards.iter().map(|p| p.as_path()));
    if let Some(shard) = args.shard {
        output::not_an_input(&args.shard_dir.join(shard_name(shard)), &read)?;
    } else {
        output::not_an_input(&args.out, &read)?;
    }
    if args.shard.is_none() && args.out.exists() && !args.force {
        return Err(CliError::usage(format!(
            "`{}` exists; give another --out or --force to replace it",
            args.out.display()
        )));
    }
    if args.shard.is_none() {
        let (name, derived) = spec_name(&args.out);
        if derived {
            diag!(
                "note: the written spec's `name` is `{name}`: the file name `{}` does not make \
                 one ({}); edit `name` in it to change that",
                args.out.display(),
                quadctl_spec::NAME_RULE
            );
        }
    }
    let loaded = inputs::spec_or_paper(args.spec.as_deref())?;
    let base = loaded.spec.clone();
    if base.translation.constraints.is_some() || base.rotation.constraints.is_some() {
        return Err(CliError::usage(format!(
            "`{}` has bounds; tune searches unconstrained laws (remove the bounds, tune, add them back)",
            loaded.label
        )));
    }
    let loaded_scenario = inputs::load_scenario(&args.scenario)?;
    inputs::same_rotors(&loaded, &loaded_scenario)?;
    let scenario = loaded_scenario.scenario;
    let set = settings(&args, &base)?;
    crate::windows::warn_short(
        &loaded_scenario.label,
        &scenario,
        scenario.duration,
        crate::windows::Consequence {
            ripple:
                "the --ripple and --ripple-delayed targets are not applied, and its figures show -",
            tracking: "its tracking RMS figures show -",
        },
    );
    if set.objective == ObjectiveArg::Tracking
        && scenario.metrics.tracking_from >= scenario.duration
    {
        return Err(CliError::usage(format!(
            "--objective tracking: scenario `{}` lasts {} s and its tracking error is scored from \
             t = {} s (metrics.tracking_from): there is nothing to minimise; lower \
             metrics.tracking_from or lengthen the scenario",
            loaded_scenario.label,
            crate::tables::num(scenario.duration),
            crate::tables::num(scenario.metrics.tracking_from)
        )));
    }
    let mass = set.mass;
    if !(mass[0] > 0.0 && mass[0] <= mass[1] && mass[1].is_finite()) {
        return Err(CliError::usage(format!(
            "--mass {}..{}: give 0 < LO <= HI in kg",
            mass[0], mass[1]
        )));
    }
    let factor = quadctl_host::check::TRUTH_MASS_FACTOR;
    let model = base.vehicle.mass;
    if mass[0] < model / factor || mass[1] > model * factor {
        return Err(CliError::usage(format!(
            "--mass {}..{}: certify truth masses within {factor}x of the model's {model} kg",
            mass[0], mass[1]
        )));
    }
    // What the flights depend on besides the grids: a shard's first line; shards of another
    // search are refused before the analysis.
    let grid_flags = set.grid.flags(&set.base_grid);
    let settings = format!(
        "# quadctl {} tune flights: spec {}, scenario {}, mass {}..{} kg, delay {}, keep {}{}",
        env!("CARGO_PKG_VERSION"),
        loaded.label,
        loaded_scenario.label,
        mass[0],
        mass[1],
        args.delay,
        args.keep.max(1),
        if grid_flags.is_empty() {
            String::new()
        } else {
            format!(", grid{grid_flags}")
        },
    );
    let from_shards = match args.from_shards.is_empty() {
        true => None,
        false => Some(read_shards(&args.from_shards, &settings)?),
    };
    let inputs = LoopInputs {
        rotor_time_constant: scenario.plant.rotor_time_constant,
        mass_range: mass,
        delay: args.delay,
    };
    let quiet = args.quiet;
    let say = |s: String| {
        if !quiet {
            diag!("{s}");
        }
    };

    // Stage 1: analysis.
    let grid = mpc_grid(&set.grid);
    let bar = output::progress(grid.len() as u64, quiet, "analyse");
    let mut analysed: Vec<Candidate> = grid
        .par_iter()
        .enumerate()
        .filter_map(|(index, p)| {
            let spec = with_mpc(&base, p);
            let out = quadctl_codegen::design(&spec).ok().and_then(|d| {
                let a = closed_loop::analyse(&d, &inputs, base.vehicle.mass, false);
                // An observer adds phase lag to the loop: ask for one sample of delay margin
                // beyond the certified delay at both ends of the mass range.
                let hover = closed_loop::HoverLoop::new(&d, inputs.rotor_time_constant);
                let slack = mass
                    .iter()
                    .all(|&m| hover.delay_margin(m) > args.delay as i64);
                (a.certified && slack).then(|| Candidate {
                    index,
                    point: *p,
                    laws: (DesignLaw::new(&d.translation), DesignLaw::new(&d.rotation)),
                    bandwidth: a.bandwidth_translation.unwrap_or(0.0),
                    delay_margin: a.delay_margin,
                    spec,
                })
            });
            bar.inc(1);
            out
        })
        .collect();
    bar.finish_and_clear();
    analysed.sort_by(|a, b| {
        b.bandwidth
            .total_cmp(&a.bandwidth)
            .then(b.delay_margin.cmp(&a.delay_margin))
    });
    say(format!(
        "analysis: {} of {} MPC candidates certified for {}..{} kg at {} samples of delay, with a sample to spare",
        analysed.len(),
        grid.len(),
        mass[0],
        mass[1],
        args.delay
    ));
    if analysed.is_empty() {
        return Err(CliError::failure(
            "no MPC candidate of the grid is certified for that mass range and delay; widen it \
             with a smaller --mass range or --delay",
        ));
    }
    analysed.truncate(args.keep.max(1));

    // Stage 2: flights of every observer setting on each kept MPC; job k = c · settings + o.
    let observers = observer_grid();
    let jobs: Vec<(usize, ObserverPoint)> = (0..analysed.len())
        .flat_map(|c| observers.iter().map(move |o| (c, *o)))
        .collect();
    let mut delayed = scenario.clone();
    delayed.faults.delay_samples = args.delay;
    let fly_job = |k: usize| {
        let (c, o) = jobs[k];
        let mut spec = analysed[c].spec.clone();
        o.apply(&mut spec);
        fly(&analysed[c], &spec, o.kind(), &scenario).and_then(|nominal| {
            let late = fly(&analysed[c], &spec, o.kind(), &delayed)?;
            Some(Scored {
                nominal,
                delayed: late,
            })
        })
    };
    let fly_jobs = |ks: &[usize]| -> Vec<Option<Scored>> {
        let bar = output::progress(ks.len() as u64, quiet, "fly");
        let f = ks
            .par_iter()
            .map(|&k| {
                let f = fly_job(k);
                bar.inc(1);
                f
            })
            .collect();
        bar.finish_and_clear();
        f
    };
    let search = Search {
        line: settings,
        mpc: analysed.iter().map(|c| c.index).collect(),
        observers: observers.len(),
    };
    if let Some(shard) = args.shard {
        let mine: Vec<usize> = (0..jobs.len()).filter(|&k| shard.owns(k)).collect();
        let flown = fly_jobs(&mine);
        output::create_dir(&args.shard_dir)?;
        let path = args.shard_dir.join(shard_name(shard));
        output::emit(&shard_csv(&search, &mine, &flown), Some(&path))?;
        return output::stdout(&format!(
            "quadctl tune: shard {}/{}: {} of {} observer flights; wrote {}\n",
            shard.index,
            shard.count,
            mine.len(),
            jobs.len(),
            path.display()
        ));
    }
    let scored = match &from_shards {
        None => fly_jobs(&(0..jobs.len()).collect::<Vec<_>>()),
        Some(read) => read.flights(&search)?,
    };
    let flights: Vec<(usize, ObserverPoint, Option<Scored>)> = jobs
        .iter()
        .zip(scored)
        .map(|(&(c, o), f)| (c, o, f))
        .collect();
    let (mut diverged, mut degraded) = (0, 0);
    for f in flights.iter().filter_map(|(_, _, f)| f.as_ref()) {
        for flight in [f.nominal, f.delayed] {
            diverged += usize::from(flight.diverged);
            degraded += usize::from(!flight.diverged && flight.degraded);
        }
    }
    say(format!(
        "flights: {} of {} diverged and {} were degraded (more than 1 % of the samples failed or invalid); their settings are ruled out",
        diverged,
        2 * jobs.len(),
        degraded
    ));
    let kinds = quadctl_spec::ObserverKind::ALL;
    let picks: Vec<Vec<Pick>> = (0..analysed.len())
        .map(|c| {
            kinds
                .iter()
                .filter_map(|&k| best_of(&flights, c, k, &set))
                .collect()
        })
        .collect();

    // Stage 3: robustness of the candidates, best ASTSMDO first.
    let mut order: Vec<usize> = (0..analysed.len())
        .filter(|&c| picks[c].len() == kinds.len())
        .collect();
    if order.is_empty() {
        return Err(CliError::failure(format!(
            "no kept MPC candidate has, for every observer kind, a setting that flew the scenario \
             without diverging or being degraded ({diverged} of {} flights diverged, {degraded} \
             were degraded: more than 1 % of their samples failed or were invalid); check the \
             scenario with `quadctl fly`",
            2 * jobs.len()
        )));
    }
    order.sort_by(|&a, &b| {
        let (qa, ia) = astsmdo_score(&picks[a], set.objective);
        let (qb, ib) = astsmdo_score(&picks[b], set.objective);
        qb.cmp(&qa).then(ia.total_cmp(&ib))
    });
    let masses: Vec<f64> = (0..=6)
        .map(|i| mass[0] + (mass[1] - mass[0]) * f64::from(i) / 6.0)
        .collect();
    for &c in &order {
        let mut spec = analysed[c].spec.clone();
        for p in &picks[c] {
            p.point.apply(&mut spec);
        }
        let mut runs = Vec::new();
        for &m in &masses {
            for delay in [0, args.delay] {
                for &k in &kinds {
                    runs.push((m, delay, k));
                }
            }
        }
        let bar = output::progress(runs.len() as u64, quiet, "robustness");
        let failed: Vec<String> = runs
            .par_iter()
            .filter_map(|&(m, delay, k)| {
                let mut sc = scenario.clone();
                sc.plant.delta_mass = m - sc.plant.mass;
                sc.faults.delay_samples = delay;
                let f = fly(&analysed[c], &spec, k, &sc);
                bar.inc(1);
                match f {
                    Some(f) if f.sound() => None,
                    Some(f) => Some(format!(
                        "{} {} at {m:.2} kg, delay {delay}",
                        k.as_str(),
                        f.fault()
                    )),
                    None => Some(format!(
                        "{} failed to fly at {m:.2} kg, delay {delay}",
                        k.as_str()
                    )),
                }
            })
            .collect();
        bar.finish_and_clear();
        if !failed.is_empty() {
            say(format!(
                "candidate {} diverged or was degraded in {} of {} robustness flights (e.g. {}); next",
                describe_mpc(&analysed[c].point),
                failed.len(),
                runs.len(),
                failed[0]
            ));
            continue;
        }
        let text = write_spec(
            &loaded.label,
            &spec,
            &analysed[c],
            &picks[c],
            &args,
            &set,
            Searched {
                mpc: grid.len(),
                observers: observers.len(),
                seed: scenario.seed,
            },
        )?;
        output::write_new(&args.out, &text, args.force)?;
        let mut summary = format!(
            "wrote {}: {}\n  ruled out: {diverged} diverged and {degraded} degraded of {} observer flights\n",
            args.out.display(),
            describe_mpc(&analysed[c].point),
            2 * jobs.len()
        );
        for p in &picks[c] {
            let _ = writeln!(
                summary,
                "  {:<48} ISE {:.4}  IAE {:.3}  tracking RMS {}  ripple {} ({} with the delay){}",
                p.point.describe(),
                p.flight.ise,
                p.flight.iae,
                tracking_text(p.flight.tracking),
                ripple_text(p.flight.ripple),
                ripple_text(p.delayed.ripple),
                if p.qualified {
                    ""
                } else {
                    "  (no setting met the ripple targets)"
                }
            );
        }
        summary.push_str(&smdo_trade_off(&flights, c, set.objective));
        return output::stdout(&summary);
    }
    Err(CliError::failure(
        "every certified candidate diverged or was degraded somewhere in the robustness flights; see the lines above",
    ))
}

/// A ripple as the summaries print it: `0.107 N`, or `-` when not measured.
fn ripple_text(r: Option<f64>) -> String {
    r.map_or_else(|| "-".to_string(), |r| format!("{r:.3} N"))
}

/// A tracking RMS as the summaries print it: `1.23 cm`, or `-` when not measured.
fn tracking_text(t: Option<f64>) -> String {
    t.map_or_else(|| "-".to_string(), |t| format!("{:.2} cm", 100.0 * t))
}

/// A number of a shard's row: Rust's shortest round-trip form, empty for `None`.
fn cell(x: Option<f64>) -> String {
    x.map_or_else(String::new, |x| x.to_string())
}

/// What a shard's flights belong to: the search's settings and stage 1's outcome.
struct Search {
    /// The first line of a shard's CSV.
    line: String,
    /// The [`mpc_grid`] number of each kept candidate, in rank order.
    mpc: Vec<usize>,
    /// Observer settings per candidate.
    observers: usize,
}

/// The column header of a shard's CSV (its second line).
const SHARD_HEADER: &str = "job,mpc,observer,flew,diverged,degraded,ise,iae,ripple,\
tracking_rms,delayed_diverged,delayed_degraded,delayed_ise,delayed_iae,delayed_ripple,\
delayed_tracking_rms";

/// Columns of one flight in a shard's row.
const FLIGHT_COLUMNS: usize = 6;

fn shard_name(shard: crate::ranges::Shard) -> String {
    format!("tune-{}-of-{}.csv", shard.index, shard.count)
}

/// `(i, n)` of a file named `tune-i-of-n.csv`.
fn shard_of(path: &Path) -> Option<(usize, usize)> {
    let name = path.file_name()?.to_str()?;
    let (i, n) = name
        .strip_prefix("tune-")?
        .strip_suffix(".csv")?
        .split_once("-of-")?;
    let (i, n) = (i.parse().ok()?, n.parse().ok()?);
    (1..=n).contains(&i).then_some((i, n))
}

/// A shard's CSV: the search's line, the header, one row per job `ks[j]` with `flown[j]`
/// (a job that could not fly has `flew` false and empty figures).
fn shard_csv(search: &Search, ks: &[usize], flown: &[Option<Scored>]) -> String {
    let mut s = format!("{}\n{SHARD_HEADER}\n", search.line);
    for (&k, f) in ks.iter().zip(flown) {
        let (c, o) = (k / search.observers, k % search.observers);
        let _ = write!(s, "{k},{},{o},", search.mpc[c]);
        match f {
            Some(f) => {
                let _ = write!(s, "true");
                for x in [f.nominal, f.delayed] {
                    let _ = write!(
                        s,
                        ",{},{},{},{},{},{}",
                        x.diverged,
                        x.degraded,
                        x.ise,
                        x.iae,
                        cell(x.ripple),
                        cell(x.tracking)
                    );
                }
                s.push('\n');
            }
            None => {
                s.push_str("false");
                s.push_str(&",".repeat(2 * FLIGHT_COLUMNS));
                s.push('\n');
            }
        }
    }
    s
}

/// The rows of all n shards of a search, checked as far as they can be without its analysis.
struct ShardRows {
    files: Vec<PathBuf>,
    n: usize,
    /// Per job number: MPC grid number, observer setting, flights, file, line.
    rows: std::collections::BTreeMap<usize, (usize, usize, Option<Scored>, usize, usize)>,
}

/// "`file`:line: what", for a shard that is not of this search.
fn refuse(path: &Path, line: usize, what: String) -> CliError {
    CliError::failure(format!(
        "`{}`:{line}: {what}; give --from-shards the n files of one sharded search, run with \
         the same spec, scenario, --mass, --delay and --keep as this one",
        path.display()
    ))
}

/// Read the CSVs of `tune --shard i/n`: named `tune-i-of-n.csv`, one n, each shard once and
/// all of them, first line `settings`, every row parsed, in its file's shard and not repeated.
fn read_shards(files: &[PathBuf], settings: &str) -> CliResult<ShardRows> {
    let mut rows: std::collections::BTreeMap<usize, (usize, usize, Option<Scored>, usize, usize)> =
        std::collections::BTreeMap::new();
    let mut shards: Vec<(usize, usize)> = Vec::new(); // (i, file)
    let mut count: Option<usize> = None;
    for (file, path) in files.iter().enumerate() {
        let (i, n) = shard_of(path).ok_or_else(|| {
            CliError::usage(format!(
                "`{}` is not named tune-i-of-n.csv, as `tune --shard i/n` names its file",
                path.display()
            ))
        })?;
        match count {
            Some(m) if m != n => {
                return Err(refuse(
                    path,
                    1,
                    format!(
                        "shard {i}/{n}, but `{}` is of {m} shards",
                        files[0].display()
                    ),
                ))
            }
            _ => count = Some(n),
        }
        if let Some(&(_, other)) = shards.iter().find(|s| s.0 == i) {
            return Err(CliError::failure(format!(
                "`{}` and `{}` are both shard {i}/{n}; give each shard once",
                files[other].display(),
                path.display()
            )));
        }
        shards.push((i, file));
        let text = std::fs::read_to_string(path).map_err(|e| read_error("tune shard", path, &e))?;
        let mut lines = text.lines();
        let first = lines.next().unwrap_or("");
        if first != settings {
            return Err(refuse(
                path,
                1,
                format!("the flights of another search: `{first}`, where this one is `{settings}`"),
            ));
        }
        if lines.next() != Some(SHARD_HEADER) {
            return Err(refuse(
                path,
                2,
                format!("the header is not `{SHARD_HEADER}`"),
            ));
        }
        for (j, row) in lines.enumerate() {
            let line = j + 3;
            let (k, mpc, o, f) = parse_shard_row(row).map_err(|m| refuse(path, line, m))?;
            if k % n != i - 1 {
                return Err(refuse(
                    path,
                    line,
                    format!("job {k} is not shard {i}/{n}'s (k mod {n} = {})", i - 1),
                ));
            }
            if let Some(&(_, _, _, f0, l0)) = rows.get(&k) {
                return Err(refuse(
                    path,
                    line,
                    format!("job {k} is also at `{}`:{l0}", files[f0].display()),
                ));
            }
            rows.insert(k, (mpc, o, f, file, line));
        }
    }
    let n = count.unwrap_or(1);
    if let Some(i) = (1..=n).find(|i| !shards.iter().any(|s| s.0 == *i)) {
        return Err(CliError::failure(format!(
            "shard {i}/{n} (`tune-{i}-of-{n}.csv`) is missing; give all {n} shards of the search"
        )));
    }
    Ok(ShardRows {
        files: files.to_vec(),
        n,
        rows,
    })
}

impl ShardRows {
    /// Every job's flights, in job order, once the analysis gave this search's jobs: each row
    /// names the candidate and setting this search has at its job number, and none is missing.
    fn flights(&self, search: &Search) -> CliResult<Vec<Option<Scored>>> {
        let total = search.mpc.len() * search.observers;
        if let Some((&k, &(_, _, _, file, line))) = self.rows.range(total..).next() {
            return Err(refuse(
                &self.files[file],
                line,
                format!("job {k}, but this search has {total} jobs"),
            ));
        }
        (0..total)
            .map(|k| {
                let i = k % self.n + 1;
                let Some(&(mpc, o, f, file, line)) = self.rows.get(&k) else {
                    return Err(CliError::failure(format!(
                        "job {k} (shard {i}/{}, `tune-{i}-of-{}.csv`) is missing: the file is \
                         truncated; fly that shard again",
                        self.n, self.n
                    )));
                };
                let (want_mpc, want_o) = (search.mpc[k / search.observers], k % search.observers);
                if (mpc, o) != (want_mpc, want_o) {
                    return Err(refuse(
                        &self.files[file],
                        line,
                        format!(
                            "job {k} is MPC candidate {mpc} with observer setting {o}; in this \
                             search it is candidate {want_mpc} with setting {want_o}"
                        ),
                    ));
                }
                Ok(f)
            })
            .collect()
    }
}

/// One row of a shard's CSV: job, MPC grid number, observer setting, flights.
fn parse_shard_row(row: &str) -> Result<(usize, usize, usize, Option<Scored>), String> {
    let cols: Vec<&str> = row.split(',').collect();
    let names: Vec<&str> = SHARD_HEADER.split(',').collect();
    if cols.len() != names.len() {
        return Err(format!(
            "{} columns, expected the header's {}",
            cols.len(),
            names.len()
        ));
    }
    let int = |j: usize| {
        cols[j]
            .parse::<usize>()
            .map_err(|_| format!("`{}` ({}) is not a whole number", cols[j], names[j]))
    };
    let flag = |j: usize| match cols[j] {
        "true" => Ok(true),
        "false" => Ok(false),
        other => Err(format!("`{other}` ({}) is not true or false", names[j])),
    };
    let num = |j: usize| {
        cols[j]
            .parse::<f64>()
            .map_err(|_| format!("`{}` ({}) is not a number", cols[j], names[j]))
    };
    let optional = |j: usize| match cols[j] {
        "" => Ok(None),
        _ => num(j).map(Some),
    };
    let flight = |j: usize| -> Result<Flight, String> {
        Ok(Flight {
            diverged: flag(j)?,
            degraded: flag(j + 1)?,
            ise: num(j + 2)?,
            iae: num(j + 3)?,
            ripple: optional(j + 4)?,
            tracking: optional(j + 5)?,
        })
    };
    let scored = if flag(3)? {
        Some(Scored {
            nominal: flight(4)?,
            delayed: flight(4 + FLIGHT_COLUMNS)?,
        })
    } else {
        if let Some(j) = (4..cols.len()).find(|&j| !cols[j].is_empty()) {
            return Err(format!(
                "`{}` ({}) for a job that did not fly",
                cols[j], names[j]
            ));
        }
        None
    };
    Ok((int(0)?, int(1)?, int(2)?, scored))
}

/// How well a candidate's ASTSMDO (the paper's proposal) flies: whether it met both ripple
/// targets, and its objective.
fn astsmdo_score(picks: &[Pick], objective: ObjectiveArg) -> (bool, f64) {
    picks
        .iter()
        .find(|p| matches!(p.point, ObserverPoint::Astsmdo { .. }))
        .map_or((false, f64::INFINITY), |p| {
            (p.qualified, p.flight.score(objective))
        })
}

/// The best setting of kind `k` on candidate `c`: smallest objective (`set.objective`) among
/// those that flew, both ways, neither diverged nor degraded, and with ripple ≤ `set.ripple`
/// (≤ `set.ripple_delayed` with the delay); else, of those that flew, the smallest ripple.
fn best_of(
    flights: &[(usize, ObserverPoint, Option<Scored>)],
    c: usize,
    k: quadctl_spec::ObserverKind,
    set: &Settings,
) -> Option<Pick> {
    let (target, delayed_target, objective) = (set.ripple, set.ripple_delayed, set.objective);
    let flown: Vec<(ObserverPoint, Scored)> = flights
        .iter()
        .filter(|(cc, o, _)| *cc == c && o.kind() == k)
        .filter_map(|(_, o, f)| {
            f.filter(|f| f.nominal.sound() && f.delayed.sound())
                .map(|f| (*o, f))
        })
        .collect();
    let pick = |&(point, f): &(ObserverPoint, Scored), qualified| Pick {
        point,
        flight: f.nominal,
        delayed: f.delayed,
        qualified,
    };
    let nominal_ok: Vec<&(ObserverPoint, Scored)> = flown
        .iter()
        .filter(|(_, f)| f.nominal.ripple_or_zero() <= target)
        .collect();
    let by_ise = |a: &&&(ObserverPoint, Scored), b: &&&(ObserverPoint, Scored)| {
        a.1.nominal
            .score(objective)
            .total_cmp(&b.1.nominal.score(objective))
    };
    nominal_ok
        .iter()
        .filter(|(_, f)| f.delayed.ripple_or_zero() <= delayed_target)
        .min_by(by_ise)
        .map(|p| pick(p, true))
        // None quiet with the delay too: of those quiet without it and within
        // ISE_SLACK of their best ISE, the quietest with the delay.
        .or_else(|| {
            let best = nominal_ok
                .iter()
                .map(|p| p.1.nominal.score(objective))
                .fold(f64::INFINITY, f64::min);
            nominal_ok
                .iter()
                .filter(|p| p.1.nominal.score(objective) <= ISE_SLACK * best)
                .min_by(|a, b| {
                    a.1.delayed
                        .ripple_or_zero()
                        .total_cmp(&b.1.delayed.ripple_or_zero())
                })
                .map(|p| pick(p, false))
        })
        .or_else(|| {
            flown
                .iter()
                .min_by(|a, b| {
                    let worst =
                        |f: &Scored| f.nominal.ripple_or_zero().max(f.delayed.ripple_or_zero());
                    worst(&a.1).total_cmp(&worst(&b.1))
                })
                .map(|p| pick(p, false))
        })
}

/// SMDO's trade-off on candidate `c`: per filter constant, the gain with the least objective
/// among those that flew soundly both ways, and its ripple.
fn smdo_trade_off(
    flights: &[(usize, ObserverPoint, Option<Scored>)],
    c: usize,
    objective: ObjectiveArg,
) -> String {
    let mut rows: Vec<(f64, f64, Flight)> = Vec::new();
    for (cc, o, f) in flights {
        let (ObserverPoint::Smdo { alpha, filter }, Some(f)) = (o, f) else {
            continue;
        };
        if *cc != c || !(f.nominal.sound() && f.delayed.sound()) {
            continue;
        }
        match rows.iter_mut().find(|r| r.0 == *filter) {
            Some(r) if f.nominal.score(objective) < r.2.score(objective) => {
                *r = (*filter, *alpha, f.nominal)
            }
            Some(_) => {}
            None => rows.push((*filter, *alpha, f.nominal)),
        }
    }
    rows.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut out = match objective {
        ObjectiveArg::Paper => {
            String::from("SMDO trade-off (filter s: best alpha, ISE, ripple N):\n")
        }
        ObjectiveArg::Tracking => {
            String::from("SMDO trade-off (filter s: best alpha, ISE, tracking RMS, ripple N):\n")
        }
    };
    for (filter, alpha, f) in rows {
        let ripple = f
            .ripple
            .map_or_else(|| "-".to_string(), |r| format!("{r:.3}"));
        let _ = match objective {
            ObjectiveArg::Paper => writeln!(
                out,
                "  {filter:<5} alpha {alpha:<4} ISE {:<9.4} ripple {ripple}",
                f.ise
            ),
            ObjectiveArg::Tracking => writeln!(
                out,
                "  {filter:<5} alpha {alpha:<4} ISE {:<9.4} tracking RMS {:<9} ripple {ripple}",
                f.ise,
                tracking_text(f.tracking)
            ),
        };
    }
    out
}

fn describe_mpc(p: &MpcPoint) -> String {
    format!(
        "translation r {} (hp {}, hu {}, tref {} s), rotation hp {} / hu {} / r {} (yaw x{}) / tref {} s",
        p.translation_r,
        p.translation_hp,
        p.translation_hu,
        p.translation_tref,
        p.rotation_hp,
        p.rotation_hu,
        p.rotation_r,
        p.yaw_factor,
        p.rotation_tref
    )
}

/// The delay the written spec certifies: the longest up to `--delay` at which the whole
/// certification holds (the MPC loop, and the observer's predicted ripple within
/// `analysis.ripple_max`), with the ripples that decided it.
struct CertifiedDelay {
    delay: usize,
    kind: quadctl_spec::ObserverKind,
    budget: f64,
    /// The predicted ripple at `delay` and at `--delay` (`None`: the prediction diverges).
    ripple: Option<f64>,
    ripple_asked: Option<f64>,
}

impl CertifiedDelay {
    /// The comment above `delay` when it is shorter than `asked`.
    fn note(&self, asked: usize) -> Option<String> {
        if self.delay == asked {
            return None;
        }
        let n = |r: Option<f64>| r.map_or_else(|| "diverging".to_string(), |r| format!("{r:.2} N"));
        Some(format!(
            "# The MPC loop was tuned for {asked} samples of delay, but there the {} observer's\n\
             # predicted rotor ripple is {}, over the {:.2} N budget (`ripple_max`); at {} it is\n\
             # {}, so {} is what this spec certifies (`quadctl check --delay {asked}` says why not {asked}).\n",
            self.kind.as_str(),
            n(self.ripple_asked),
            self.budget,
            self.delay,
            n(self.ripple),
            self.delay,
        ))
    }
}

/// The longest delay up to `--delay` at which `spec`, certified over `--mass`, passes the
/// whole certification, as `check` and the build judge it.
fn certified_delay(spec: &Spec, args: &TuneArgs, set: &Settings) -> CliResult<CertifiedDelay> {
    use quadctl_codegen::design::closed_loop::{analyse_to, ObserverDepth};
    let design = quadctl_codegen::design(spec)
        .map_err(|e| CliError::failure(format!("the tuned spec cannot be designed: {e}")))?;
    let judge = |delay: usize| {
        let inputs = LoopInputs {
            rotor_time_constant: spec.analysis.rotor_time_constant,
            mass_range: set.mass,
            delay,
        };
        let a = analyse_to(&design, &inputs, spec.vehicle.mass, ObserverDepth::Ripple);
        (a.problems(), a.ripple)
    };
    let (_, asked) = judge(args.delay);
    let mut undelayed = Vec::new();
    for delay in (0..=args.delay).rev() {
        let (problems, ripple) = judge(delay);
        if problems.is_empty() {
            return Ok(CertifiedDelay {
                delay,
                kind: spec.observer.kind,
                budget: spec.analysis.ripple_max,
                ripple: ripple.and_then(|r| r.ripple),
                ripple_asked: asked.and_then(|r| r.ripple),
            });
        }
        undelayed = problems;
    }
    Err(CliError::failure(format!(
        "the tuned spec is certified at no delay up to {}; without delay: {}",
        args.delay,
        closed_loop::join(&undelayed)
    )))
}

/// Most MPC candidates `--keep` may send to the flights (each costs a stage of flights).
const MAX_KEEP: usize = 100;

/// The numeric arguments within what a search can use (usage errors otherwise).
fn check_numbers(args: &TuneArgs) -> CliResult {
    let max_delay = quadctl_spec::MAX_ANALYSIS_DELAY;
    if args.delay > max_delay {
        return Err(CliError::usage(format!(
            "--delay {}: at most {max_delay} samples (`analysis.delay`'s limit)",
            args.delay
        )));
    }
    for (flag, x) in [
        ("--ripple", args.ripple),
        ("--ripple-delayed", args.ripple_delayed),
    ] {
        let Some(x) = x else { continue };
        // NaN is refused too.
        if !(x.is_finite() && x > 0.0) {
            return Err(CliError::usage(format!(
                "{flag} {x}: give a positive ripple in N RMS"
            )));
        }
    }
    if !(1..=MAX_KEEP).contains(&args.keep) {
        return Err(CliError::usage(format!(
            "--keep {}: give 1..={MAX_KEEP} candidates",
            args.keep
        )));
    }
    Ok(())
}

/// What the search covered, for the spec's header.
struct Searched {
    /// MPC candidates analysed.
    mpc: usize,
    /// Observer settings flown per kept candidate.
    observers: usize,
    /// The scenario's seed.
    seed: u64,
}

/// The winner as a spec: the base spec's text with the tuned fields set (comments kept), a
/// header saying how it was found, and an `[analysis]` table with what was certified.
/// The `name` of the spec written to `out`: the file's stem when it is a valid name
/// ([`quadctl_spec::valid_name`]), else one made from it (`true`): every character that may
/// not be in a name becomes `_`, leading `_` and `-` are dropped, a leading digit gets
/// `tuned_` before it, nothing left gives `tuned`, and the result is cut to the longest name.
fn spec_name(out: &Path) -> (String, bool) {
    let stem = out
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    if quadctl_spec::valid_name(&stem) {
        return (stem, false);
    }
    let mapped: String = stem
        .chars()
        .map(|c| match c {
            'a'..='z' | 'A'..='Z' | '0'..='9' | '_' | '-' => c,
            _ => '_',
        })
        .collect();
    let mapped = mapped.trim_start_matches(['_', '-']);
    let mut name = match mapped.chars().next() {
        None => "tuned".to_string(),
        Some(c) if c.is_ascii_digit() => format!("tuned_{mapped}"),
        Some(_) => mapped.to_string(),
    };
    // ASCII only by now: any byte is a character boundary.
    name.truncate(quadctl_spec::MAX_NAME_LEN);
    (name, true)
}

fn write_spec(
    label: &str,
    spec: &Spec,
    cand: &Candidate,
    picks: &[Pick],
    args: &TuneArgs,
    set: &Settings,
    searched: Searched,
) -> CliResult<String> {
    let source = match args.spec.as_deref() {
        Some(p) => inputs::read_text("spec", p)?,
        None => quadctl_spec::PAPER_SPEC.to_string(),
    };
    let mut doc: toml_edit::DocumentMut = source
        .parse()
        .map_err(|e| CliError::failure(format!("cannot edit `{label}`: {e}")))?;
    doc["name"] = toml_edit::value(spec_name(&args.out).0);
    let p = &cand.point;
    let o = &spec.observer;
    // (table path, key, value): the fields the search set, each marked in the file.
    let mut fields: Vec<(&[&str], &str, toml_edit::Value)> = vec![
        (&["translation"], "r", p.translation_r.into()),
        (&["rotation"], "hp", (p.rotation_hp as i64).into()),
        (&["rotation"], "r", {
            let mut a = toml_edit::Array::new();
            a.push(p.rotation_r);
            a.push(p.rotation_r);
            a.push(p.rotation_r * p.yaw_factor);
            a.into()
        }),
        (&["rotation"], "tref", p.rotation_tref.into()),
        (&["observer", "smdo"], "alpha", o.smdo_alpha.into()),
        (&["observer", "smdo"], "filter", o.smdo_filter.into()),
        (&["observer", "stsmdo"], "alpha1", o.stsmdo_alpha1.into()),
        (&["observer", "stsmdo"], "alpha2", o.stsmdo_alpha2.into()),
        (&["observer", "astsmdo"], "kappa1", o.astsmdo_kappa1.into()),
        (&["observer", "astsmdo"], "kappa2", o.astsmdo_kappa2.into()),
        (
            &["observer", "astsmdo"],
            "alpha_m",
            o.astsmdo_alpha_m.into(),
        ),
        (
            &["observer", "astsmdo"],
            "alpha1_init",
            o.astsmdo_alpha1_init.into(),
        ),
        (&["observer", "astsmdo"], "mu", o.astsmdo_mu.into()),
        (
            &["observer", "astsmdo"],
            "alpha1_max",
            o.astsmdo_alpha1_max.into(),
        ),
    ];
    // The horizons and T_ref the search varied (left as written when it kept the base's).
    let (g, base_axes) = (&set.grid, &set.base_grid);
    if g.translation_hp != base_axes.translation_hp {
        fields.push((&["translation"], "hp", (p.translation_hp as i64).into()));
    }
    if g.translation_hu != base_axes.translation_hu {
        fields.push((&["translation"], "hu", (p.translation_hu as i64).into()));
    }
    if g.translation_tref != base_axes.translation_tref {
        fields.push((&["translation"], "tref", p.translation_tref.into()));
    }
    if g.rotation_hu != base_axes.rotation_hu {
        fields.push((&["rotation"], "hu", (p.rotation_hu as i64).into()));
    }
    for (path, key, mut value) in fields {
        let mut item = &mut doc[path[0]];
        for seg in &path[1..] {
            item = &mut item[*seg];
        }
        // A scalar weight stays a scalar; a per-axis one stays per-axis.
        if item.get(key).is_some_and(toml_edit::Item::is_array) {
            if let Some(x) = value.as_float() {
                let mut a = toml_edit::Array::new();
                for _ in 0..3 {
                    a.push(x);
                }
                value = a.into();
            }
        }
        value.decor_mut().set_suffix("  # tuned");
        item[key] = toml_edit::Item::Value(value);
    }
    let mut analysis = toml_edit::Table::new();
    analysis["rotor_time_constant"] = toml_edit::value(spec.analysis.rotor_time_constant);
    let mut m = toml_edit::Array::new();
    m.push(set.mass[0]);
    m.push(set.mass[1]);
    analysis["mass"] = toml_edit::value(m);
    let certified = certified_delay(spec, args, set)?;
    analysis["delay"] = toml_edit::value(certified.delay as i64);
    if let (Some(note), Some(mut key)) = (certified.note(args.delay), analysis.key_mut("delay")) {
        key.leaf_decor_mut().set_prefix(note);
    }
    analysis["require"] = toml_edit::value(true);
    doc["analysis"] = toml_edit::Item::Table(analysis);

    let objective = match set.objective {
        ObjectiveArg::Paper => "ISE",
        ObjectiveArg::Tracking => "tracking RMS",
    };
    let mut more_flags = String::new();
    if set.objective == ObjectiveArg::Tracking {
        more_flags.push_str(" --objective tracking");
    }
    more_flags.push_str(&set.grid.flags(&set.base_grid));
    let mut header = format!(
        "# Found by `quadctl tune --mass {}..{} --delay {} --ripple {} --ripple-delayed {} --scenario {}{}`\n\
         # from {label}.\n\
         # Stage 1: {} MPC candidates (translation r x rotation hp, r, yaw weight, tref) analysed; certified\n\
         # stable for {}..{} kg at {} samples of delay (and one more at both ends), ranked by\n\
         # translational bandwidth, {} kept.\n\
         # Stage 2: each kept MPC flown with {} observer settings on the scenario, without and\n\
         # with the delay; per kind the smallest {} with rotor ripple <= {} N (<= {} N with the\n\
         # delay) won. Stage 3: the four controllers flown at 7 masses over the range, with and\n\
         # without the delay: no divergence.\n\
         # This candidate: translational bandwidth {:.2} rad/s, delay margin {} samples at the\n\
         # model mass. On the scenario (seed {}):\n",
        set.mass[0],
        set.mass[1],
        args.delay,
        set.ripple,
        set.ripple_delayed,
        args.scenario,
        more_flags,
        searched.mpc,
        set.mass[0],
        set.mass[1],
        args.delay,
        args.keep.max(1),
        searched.observers,
        objective,
        set.ripple,
        set.ripple_delayed,
        cand.bandwidth,
        cand.delay_margin,
        searched.seed,
    );
    for p in picks {
        let _ = writeln!(
            header,
            "#   {}: ISE {:.4}, IAE {:.3}{}, ripple {} ({} with {} samples of delay){}",
            p.point.describe(),
            p.flight.ise,
            p.flight.iae,
            match set.objective {
                ObjectiveArg::Paper => String::new(),
                ObjectiveArg::Tracking =>
                    format!(", tracking RMS {}", tracking_text(p.flight.tracking)),
            },
            ripple_text(p.flight.ripple),
            ripple_text(p.delayed.ripple),
            args.delay,
            if p.qualified {
                String::new()
            } else {
                format!(
                    "; no setting met both ripple targets: of those within {ISE_SLACK}x of the \
                     best {objective}, the quietest with the delay"
                )
            }
        );
    }
    // The base spec's own opening comment described the base, not this tuning.
    if let Some(mut key) = doc.key_mut("name") {
        key.leaf_decor_mut().set_prefix("\n");
    }
    Ok(format!("{header}{doc}"))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every output file name gives the written spec a name the spec reader accepts; a valid
    /// stem is kept as it is.
    #[test]
    fn the_written_spec_is_named_validly_whatever_the_file_name() {
        let long = format!("{}.toml", "a".repeat(80));
        for (file, want) in [
            ("robust.toml", Some("robust")),
            ("dir.d/my-spec_2.toml", Some("my-spec_2")),
            ("tuned.v2.toml", Some("tuned_v2")),
            ("9lives.toml", Some("tuned_9lives")),
            ("my spec.toml", Some("my_spec")),
            ("été.toml", None),
            (".toml", Some("toml")),
            ("-.toml", Some("tuned")),
            (long.as_str(), None),
        ] {
            let (name, derived) = spec_name(Path::new(file));
            assert!(quadctl_spec::valid_name(&name), "{file} -> {name}");
            assert_eq!(
                derived,
                !file.ends_with("robust.toml") && !file.contains("my-spec_2")
            );
            if let Some(want) = want {
                assert_eq!(name, want, "{file}");
            }
        }
    }

    fn flight(ise: f64, ripple: f64, diverged: bool, degraded: bool) -> Flight {
        Flight {
            diverged,
            degraded,
            ise,
            iae: ise,
            ripple: Some(ripple),
            tracking: Some(ise.sqrt()),
        }
    }

    /// The arguments `quadctl tune ARGS` parses to.
    fn args(more: &[&str]) -> TuneArgs {
        use clap::Parser;
        let mut all = vec!["quadctl", "tune"];
        all.extend_from_slice(more);
        match crate::cli::Cli::try_parse_from(all).unwrap().command {
            crate::cli::Command::Tune(a) => a,
            _ => unreachable!("parsed as tune"),
        }
    }

    /// Settings with the given targets and objective, the paper spec's grid.
    fn targets(ripple: f64, delayed: f64, objective: ObjectiveArg) -> Settings {
        let base = Spec::paper();
        Settings {
            mass: [4.0, 6.0],
            ripple,
            ripple_delayed: delayed,
            objective,
            grid: Axes::defaults(&base),
            base_grid: Axes::defaults(&base),
        }
    }

    /// Without --mass and the ripple targets, a 0.5 kg vehicle is searched over 0.4..0.6 kg
    /// with its own ripple budget (m·g/40 at the default), not the 5 kg paper vehicle's.
    #[test]
    fn the_defaults_come_from_the_spec() {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../specs/hummingbird.toml");
        let humming = quadctl_spec::load_spec(&path).unwrap();
        assert_eq!(humming.vehicle.mass, 0.5);
        let set = settings(&args(&[]), &humming).unwrap();
        assert!((set.mass[0] - 0.4).abs() < 1e-12 && (set.mass[1] - 0.6).abs() < 1e-12);
        let budget = humming.analysis.ripple_max;
        assert!((budget - 0.5 * 9.81 / 40.0).abs() < 1e-12, "{budget}");
        assert_eq!(set.ripple_delayed, budget);
        assert!((set.ripple - budget / 5.0).abs() < 1e-15);
        assert_eq!(set.objective, ObjectiveArg::Paper);
        assert_eq!(set.grid.translation_hp, [humming.translation.hp]);
        assert_eq!(set.grid.flags(&set.base_grid), "");
        // The paper vehicle: 4..6 kg; given flags win.
        let paper = Spec::paper();
        let set = settings(&args(&[]), &paper).unwrap();
        assert_eq!(set.mass, [4.0, 6.0]);
        let set = settings(
            &args(&[
                "--mass",
                "4..10",
                "--ripple",
                "0.2",
                "--ripple-delayed",
                "1",
                "--objective",
                "tracking",
                "--translation-hp",
                "100,150",
                "--rotation-tref",
                "0.1",
            ]),
            &paper,
        )
        .unwrap();
        assert_eq!(
            (set.mass, set.ripple, set.ripple_delayed),
            ([4.0, 10.0], 0.2, 1.0)
        );
        assert_eq!(set.objective, ObjectiveArg::Tracking);
        assert_eq!(
            set.grid.flags(&set.base_grid),
            " --translation-hp 100,150 --rotation-tref 0.1"
        );
        // Two translational horizons and one rotational tref: 2 × 60 × 4 × 1 candidates.
        assert_eq!(mpc_grid(&set.grid).len(), 2 * 5 * 4 * 4 * 3);
        assert_eq!(mpc_grid(&Axes::defaults(&paper)).len(), 720);
        for bad in [
            &["--translation-hu", "200"][..],
            &["--rotation-hp", "0"],
            &["--translation-tref=-1"],
        ] {
            assert!(settings(&args(bad), &paper).is_err(), "{bad:?}");
        }
    }

    /// With one value per axis the grid is the weights' alone, in the order the shipped search
    /// numbered its candidates (shards name candidates by these numbers).
    #[test]
    fn the_default_grid_keeps_its_order() {
        let g = mpc_grid(&Axes::defaults(&Spec::paper()));
        assert_eq!(
            (g[0].translation_r, g[0].rotation_hp, g[0].rotation_tref),
            (0.03, 10, 0.05)
        );
        assert_eq!((g[1].rotation_tref, g[3].yaw_factor), (0.1, 10.0));
        assert_eq!((g[144].translation_r, g[719].translation_r), (0.1, 3.0));
    }

    /// The objective decides: the setting with the least ISE is not the one that tracks the
    /// set-point best in time.
    #[test]
    fn the_objective_picks_the_setting() {
        let mut lags = flight(0.01, 0.1, false, false);
        lags.tracking = Some(0.5);
        let mut on_time = flight(0.02, 0.1, false, false);
        on_time.tracking = Some(0.05);
        let flights = vec![
            (
                0,
                smdo(3.0),
                Some(Scored {
                    nominal: lags,
                    delayed: lags,
                }),
            ),
            (
                0,
                smdo(4.0),
                Some(Scored {
                    nominal: on_time,
                    delayed: on_time,
                }),
            ),
        ];
        let kind = quadctl_spec::ObserverKind::Smdo;
        let paper = best_of(&flights, 0, kind, &targets(1.0, 1.0, ObjectiveArg::Paper)).unwrap();
        assert_eq!(paper.point, smdo(3.0));
        let tracking = best_of(
            &flights,
            0,
            kind,
            &targets(1.0, 1.0, ObjectiveArg::Tracking),
        )
        .unwrap();
        assert_eq!(tracking.point, smdo(4.0));
        // An unmeasured ripple (a short scenario) passes the targets, it is not read as over.
        let mut short = on_time;
        short.ripple = None;
        let flights = vec![(
            0,
            smdo(4.0),
            Some(Scored {
                nominal: short,
                delayed: short,
            }),
        )];
        let p = best_of(&flights, 0, kind, &targets(0.01, 0.01, ObjectiveArg::Paper)).unwrap();
        assert!(p.qualified);
        assert!(smdo_trade_off(&flights, 0, ObjectiveArg::Paper).contains("ripple -"));
    }

    fn smdo(alpha: f64) -> ObserverPoint {
        ObserverPoint::Smdo { alpha, filter: 0.1 }
    }

    /// A shard's rows read back are the flights written, bit for bit; a job that did not fly
    /// stays so; a row with a figure for a job that did not fly, or too few columns, is refused.
    #[test]
    fn shard_rows_read_back_bit_for_bit() {
        let search = Search {
            line: "# line".into(),
            mpc: vec![201, 17],
            observers: 3,
        };
        let f = |ise: f64| Scored {
            nominal: flight(ise, 0.1 + ise, false, true),
            delayed: flight(1.0 / 3.0, 16.000000000000004, true, false),
        };
        let ks = [1, 4, 5];
        let flown = [Some(f(0.1 + 0.2)), None, Some(f(1e-300))];
        let csv = shard_csv(&search, &ks, &flown);
        let mut lines = csv.lines();
        assert_eq!(lines.next(), Some("# line"));
        assert_eq!(lines.next(), Some(SHARD_HEADER));
        for (row, (&k, want)) in lines.zip(ks.iter().zip(&flown)) {
            let (job, mpc, o, got) = parse_shard_row(row).unwrap();
            assert_eq!((job, mpc, o), (k, search.mpc[k / 3], k % 3), "{row}");
            let bits = |s: &Option<Scored>| {
                s.map(|s| {
                    [s.nominal, s.delayed].map(|x| {
                        (
                            x.diverged,
                            x.degraded,
                            x.ise.to_bits(),
                            x.iae.to_bits(),
                            x.ripple.map(f64::to_bits),
                            x.tracking.map(f64::to_bits),
                        )
                    })
                })
            };
            assert_eq!(bits(&got), bits(want), "{row}");
        }
        assert!(parse_shard_row("4,17,1,false,,,,,,,,,,,,").is_ok());
        assert!(parse_shard_row("4,17,1,false,,,1,,,,,,,,,").is_err());
        // An unmeasured ripple or tracking error reads back as not measured.
        let (_, _, _, got) =
            parse_shard_row("4,17,1,true,false,false,1,2,,,false,false,1,2,0.5,0.25").unwrap();
        let got = got.unwrap();
        assert_eq!((got.nominal.ripple, got.nominal.tracking), (None, None));
        assert_eq!(
            (got.delayed.ripple, got.delayed.tracking),
            (Some(0.5), Some(0.25))
        );
        assert!(parse_shard_row("4,17,1,true").is_err());
        assert_eq!(shard_of(Path::new("d/tune-2-of-3.csv")), Some((2, 3)));
        assert_eq!(shard_of(Path::new("tune-0-of-3.csv")), None);
        assert_eq!(shard_of(Path::new("sweep-1-of-3.csv")), None);
    }

    /// The degraded and the diverged settings fly "better" (less ISE, less ripple) than the sound
    /// one; neither is picked, nor listed in the SMDO trade-off.
    #[test]
    fn a_degraded_or_diverged_setting_is_never_picked() {
        let sound = flight(1.0, 0.5, false, false);
        let flights = vec![
            (
                0,
                smdo(3.0),
                Some(Scored {
                    nominal: flight(1e-6, 0.0, false, true),
                    delayed: flight(1e-6, 0.0, false, false),
                }),
            ),
            (
                0,
                smdo(4.0),
                Some(Scored {
                    nominal: flight(1e-3, 0.01, false, false),
                    delayed: flight(1e-3, 0.01, false, true),
                }),
            ),
            (
                0,
                smdo(5.0),
                Some(Scored {
                    nominal: flight(1e-3, 0.01, true, false),
                    delayed: flight(1e-3, 0.01, false, false),
                }),
            ),
            (
                0,
                smdo(8.0),
                Some(Scored {
                    nominal: sound,
                    delayed: sound,
                }),
            ),
        ];
        let kind = quadctl_spec::ObserverKind::Smdo;
        // Within the targets: the sound one qualifies.
        let p = best_of(&flights, 0, kind, &targets(1.0, 1.0, ObjectiveArg::Paper)).unwrap();
        assert_eq!(p.point, smdo(8.0));
        assert!(p.qualified);
        // Beyond them: still the sound one, as the quietest of those that may be compared.
        let p = best_of(&flights, 0, kind, &targets(0.1, 0.1, ObjectiveArg::Paper)).unwrap();
        assert_eq!(p.point, smdo(8.0));
        assert!(!p.qualified);
        // Only unsound flights: no pick at all.
        assert!(best_of(
            &flights[..3],
            0,
            kind,
            &targets(1.0, 1.0, ObjectiveArg::Paper)
        )
        .is_none());
        let table = smdo_trade_off(&flights, 0, ObjectiveArg::Paper);
        assert!(table.contains("alpha 8"), "{table}");
        assert!(!table.contains("alpha 3 "), "{table}");
        assert!(!table.contains("alpha 5 "), "{table}");
    }
}
