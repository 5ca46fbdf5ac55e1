//! The scenario reader: TOML text → validated [`Scenario`] (plant truth and flight).

use std::f64::consts::FRAC_PI_2;
use std::path::Path;

use crate::limits::{MAX_DELAY_SAMPLES, MAX_PLANT_STEPS};
use crate::model::*;
use crate::reader::{Ctx, Rule, Section};
use crate::spec::{DEFAULT_GRAVITY, DEFAULT_ROTOR_SPEED_MAX};
use crate::{fields, SpecErrors};

/// Default flight duration in s (Table 4's E_r implies about 100 s; docs/model.md,
/// "Scenario and metrics").
pub const DEFAULT_DURATION: f64 = 100.0;
/// Default plant RK4 step in s.
pub const DEFAULT_DT: f64 = 0.001;
/// Default seed.
pub const DEFAULT_SEED: u64 = 1;
/// Default divergence bound on the position error, in m.
pub const DEFAULT_DIVERGENCE_ERROR: f64 = 50.0;
/// Default Dryden altitude in m.
pub const DEFAULT_WIND_ALTITUDE: f64 = 2.0;
/// Default wind speed at 20 ft in m/s (15 kt, "moderate").
pub const DEFAULT_W20: f64 = 7.7;
/// Default airspeed of the frozen turbulence in m/s.
pub const DEFAULT_AIRSPEED: f64 = 5.0;
/// Default start of the time-indexed tracking metric (`metrics.tracking_from`), s: past the
/// first two seconds a vehicle started on its path has settled onto it.
pub const DEFAULT_TRACKING_FROM: f64 = 2.0;
/// Default lever arm of the `drag_with_moment` coupling in m.
pub const DEFAULT_MOMENT_ARM: f64 = 0.05;

const WIND_MODELS: [(&str, WindModel); 3] = [
    ("none", WindModel::None),
    ("dryden_8785c", WindModel::Dryden8785c),
    ("dryden_1797", WindModel::Dryden1797),
];
const COUPLINGS: [(&str, WindCoupling); 2] = [
    ("drag", WindCoupling::Drag),
    ("drag_with_moment", WindCoupling::DragWithMoment),
];

#[derive(Clone, Copy)]
enum InitialKind {
    OnTrajectory,
    Explicit,
}
const INITIAL_KINDS: [(&str, InitialKind); 2] = [
    ("on_trajectory", InitialKind::OnTrajectory),
    ("explicit", InitialKind::Explicit),
];

#[derive(Clone, Copy)]
enum TrajectoryKind {
    Circle,
    Hover,
    Step,
    FigureEight,
}
const TRAJECTORY_KINDS: [(&str, TrajectoryKind); 4] = [
    ("circle", TrajectoryKind::Circle),
    ("hover", TrajectoryKind::Hover),
    ("step", TrajectoryKind::Step),
    ("figure_eight", TrajectoryKind::FigureEight),
];

/// |φ|, |θ| < π/2: the ZYX kinematics Φ(η) is singular at θ = ±π/2, and a roll past π/2
/// starts the vehicle upside down.
const TILT_ANGLE: Rule = Rule {
    ok: |x| x.abs() < FRAC_PI_2,
    text: "an angle in (-pi/2, pi/2) rad",
    range: None,
};

/// A heading: any direction is within one turn either way, and a larger number is most likely
/// degrees given for radians (the controller itself refuses |ψ| > 1000 rad as a measurement).
const HEADING: Rule = Rule {
    ok: |x| x.abs() <= std::f64::consts::TAU,
    text: "a heading in -2pi..=2pi rad (in radians, not degrees)",
    range: None,
};

/// The Dryden filters' airspeed (τ = L/V): below 0.1 m/s the time constants overflow and the
/// gusts turn NaN (the simulator refuses the same range).
const AIRSPEED: Rule = Rule::plausible(0.1, 1000.0, "an airspeed in 0.1..=1000 m/s");

/// Parse and validate a scenario. `file` is used only in messages; a relative
/// `plant.from_spec` is read from the current directory (see [`parse_scenario_in`]).
///
/// Every problem in the file is reported, in file order; the parser never panics.
pub fn parse_scenario(source: &str, file: &str) -> Result<Scenario, SpecErrors> {
    parse_scenario_in(source, file, Path::new(""))
}

/// [`parse_scenario`] with a relative `plant.from_spec` read from `dir` (the scenario file's
/// directory, as [`load_scenario`](crate::load_scenario) passes).
pub fn parse_scenario_in(source: &str, file: &str, dir: &Path) -> Result<Scenario, SpecErrors> {
    crate::reader::parse_with(
        source,
        file,
        |ctx, root| read_scenario(ctx, root, dir),
        placeholder,
    )
}

/// [`parse_scenario_in`], with the warnings of a scenario that parsed (an old key name, say),
/// in file order.
pub fn parse_scenario_in_with_warnings(
    source: &str,
    file: &str,
    dir: &Path,
) -> Result<(Scenario, Vec<crate::SpecWarning>), SpecErrors> {
    crate::reader::parse_with_warnings(
        source,
        file,
        |ctx, root| read_scenario(ctx, root, dir),
        placeholder,
    )
}

/// The file a scenario's `plant.from_spec` names, resolved as [`parse_scenario_in`] reads it
/// (relative to `dir`), or `None` when it names none. Commands use it to never write over it.
pub fn from_spec_path(source: &str, dir: &Path) -> Option<std::path::PathBuf> {
    let doc = toml_edit::Document::parse(source).ok()?;
    let written = doc.get("plant")?.get("from_spec")?.as_str()?;
    Some(dir.join(written))
}

/// Whether the plant step `dt` divides the controller's `sample_time` as the simulator needs
/// it to: `sample_time / dt` an integer (within 1e-9) of at least 1.
pub fn step_divides(sample_time: f64, dt: f64) -> bool {
    let ratio = sample_time / dt;
    let n = ratio.round();
    (ratio - n).abs() <= 1e-9 && (1.0..=1e12).contains(&n)
}

/// The error of a scenario (its text `source`, named `file`) whose plant step `dt` does not
/// divide the `sample_time` of the spec `spec` it is flown with, at the `dt` key's line and
/// column (or the file's start when `dt` is left at its default); `None` when it divides.
pub fn step_error(
    source: &str,
    file: &str,
    dt: f64,
    sample_time: f64,
    spec: &str,
) -> Option<SpecErrors> {
    if step_divides(sample_time, dt) {
        return None;
    }
    let span = toml_edit::Document::parse(source)
        .ok()
        .and_then(|doc| doc.get("dt").and_then(|item| item.span()))
        .unwrap_or(0..0);
    let written = if span.is_empty() {
        format!("{dt} (the default)")
    } else {
        source[span.clone()].to_string()
    };
    let ratio = sample_time / dt;
    let ratio = if (1e-4..1e9).contains(&ratio.abs()) {
        format!("{ratio}")
    } else {
        format!("{ratio:e}")
    };
    Some(
        crate::SpecError::new(
            file,
            source,
            "dt",
            span,
            format!(
                "a plant step that divides the sample_time {sample_time} s of the spec `{spec}` \
                 (sample_time / dt a whole number)"
            ),
            format!("{written} (sample_time / dt = {ratio})"),
        )
        .into(),
    )
}

/// Never returned: stands in for the scenario when errors were recorded.
fn placeholder() -> Scenario {
    Scenario {
        name: String::new(),
        duration: DEFAULT_DURATION,
        dt: DEFAULT_DT,
        seed: DEFAULT_SEED,
        plant: Plant {
            mass: 1.0,
            delta_mass: 0.0,
            arm_length: 1.0,
            inertia: [1.0; 3],
            drag: 1.0,
            lift_coefficient: 1.0,
            torque_coefficient: 1.0,
            layout: Layout::Plus,
            rotors: quadctl_runtime::mixer::plus_rotors(1.0, 1.0, 1.0).to_vec(),
            rotor_time_constant: 1.0,
            rotor_speed_max: DEFAULT_ROTOR_SPEED_MAX,
            gravity: DEFAULT_GRAVITY,
        },
        initial: InitialState::OnTrajectory,
        trajectory: Trajectory::Hover { point: [0.0; 3] },
        yaw: YawSetpoint::None,
        wind: no_wind(1.0),
        divergence_error: DEFAULT_DIVERGENCE_ERROR,
        faults: Faults::default(),
        metrics: MetricWindows::default(),
    }
}

fn no_wind(drag: f64) -> Wind {
    Wind {
        model: WindModel::None,
        altitude: DEFAULT_WIND_ALTITUDE,
        w20: DEFAULT_W20,
        airspeed: DEFAULT_AIRSPEED,
        mean: [0.0; 3],
        coupling: WindCoupling::Drag,
        drag,
        moment_arm: DEFAULT_MOMENT_ARM,
    }
}

fn read_scenario(ctx: &mut Ctx<'_>, root: &mut Section<'_>, dir: &Path) -> Option<Scenario> {
    let name = fields::name(ctx, root);
    let duration_entry = root.get("duration");
    let duration = match &duration_entry {
        Some(e) => e.number(ctx, Rule::POSITIVE),
        None => Some(DEFAULT_DURATION),
    };
    let dt_entry = root.get("dt");
    let dt = match &dt_entry {
        Some(e) => e.number(ctx, Rule::POSITIVE),
        None => Some(DEFAULT_DT),
    };
    if let (Some(duration), Some(dt)) = (duration, dt) {
        let (path, span) = match (&dt_entry, &duration_entry) {
            (Some(e), _) | (None, Some(e)) => (e.path.clone(), e.span.clone()),
            (None, None) => (root.path_of("dt"), 0..0),
        };
        let dt_text = if dt_entry.is_some() {
            ctx.text(&span)
        } else {
            format!("{dt} (the default)")
        };
        if dt > duration {
            // As written (a tiny duration printed in full would be hundreds of digits).
            let duration_text = match &duration_entry {
                Some(e) => ctx.text(&e.span),
                None => format!("{duration} (the default)"),
            };
            let found = format!("{dt_text} (duration = {duration_text})");
            ctx.error(&path, span, "a step <= duration", found);
        } else if duration / dt > MAX_PLANT_STEPS {
            let found = format!("{dt_text} ({:.3e} steps)", duration / dt);
            ctx.error(
                &path,
                span,
                format!("a step with duration / dt <= {MAX_PLANT_STEPS:e} steps"),
                found,
            );
        }
    }
    let seed = root
        .integer_or(ctx, "seed", DEFAULT_SEED as i64, 0, i64::MAX, "0..=2^63-1")
        .map(|s| s as u64);
    let divergence_error = root.number_or(
        ctx,
        "divergence_error",
        DEFAULT_DIVERGENCE_ERROR,
        Rule::POSITIVE,
    );
    let plant = root.table(ctx, "plant", true).and_then(|mut s| {
        let p = read_plant(ctx, &mut s, dir);
        s.finish(ctx);
        p
    });
    let initial = root.table_or_empty(ctx, "initial").and_then(|mut s| {
        let i = read_initial(ctx, &mut s);
        s.finish(ctx);
        i
    });
    let trajectory = root.table(ctx, "trajectory", true).and_then(|mut s| {
        let t = read_trajectory(ctx, &mut s);
        let yaw = read_yaw(ctx, &mut s);
        s.finish(ctx);
        Some((t?, yaw?))
    });
    // The wind's drag defaults to the plant's body drag (the same air on the same body).
    let plant_drag = plant.as_ref().map_or(0.0, |p| p.drag);
    let wind = match root.table(ctx, "wind", false) {
        Some(mut s) => {
            let w = read_wind(ctx, &mut s, plant_drag);
            s.finish(ctx);
            w
        }
        None if root.get("wind").is_some() => None,
        None => Some(no_wind(plant_drag)),
    };
    let faults = root.table_or_empty(ctx, "faults").and_then(|mut s| {
        let f = read_faults(ctx, &mut s, plant.as_ref().map_or(4, |p| p.rotors.len()));
        s.finish(ctx);
        f
    });
    let metrics = root.table_or_empty(ctx, "metrics").and_then(|mut s| {
        let tracking_from = s.number_or(
            ctx,
            "tracking_from",
            DEFAULT_TRACKING_FROM,
            Rule::NON_NEGATIVE,
        );
        s.finish(ctx);
        Some(MetricWindows {
            tracking_from: tracking_from?,
        })
    });
    Some(Scenario {
        name: name?,
        duration: duration?,
        dt: dt?,
        seed: seed?,
        plant: plant?,
        initial: initial?,
        trajectory: trajectory.as_ref()?.0.clone(),
        yaw: trajectory?.1,
        wind: wind?,
        divergence_error: divergence_error?,
        faults: faults?,
        metrics: metrics?,
    })
}

/// Where the keys a `[plant]` table leaves out come from.
enum PlantBase {
    /// Nowhere: the physical keys are required.
    Nothing,
    /// `from_spec`'s vehicle (Δm = 0, T_c = its `analysis.rotor_time_constant`), boxed: it
    /// carries four rotors.
    Spec(Box<Plant>),
    /// `from_spec` is present but unusable (its error is recorded): keys are optional, so the
    /// one error is not followed by a "required" error per key.
    Failed,
}

impl PlantBase {
    /// The default of one key: `None` when the key is required.
    fn default(&self, of: impl Fn(&Plant) -> f64) -> Option<f64> {
        match self {
            PlantBase::Nothing => None,
            PlantBase::Spec(p) => Some(of(p)),
            PlantBase::Failed => Some(1.0),
        }
    }
}

/// Most errors of a `plant.from_spec` spec listed with the scenario's error (each is bounded;
/// the rest are counted).
const MAX_FROM_SPEC_NOTES: usize = 20;

/// `plant.from_spec`: the vehicle of a controller spec, the path relative to `dir`.
fn plant_base(ctx: &mut Ctx<'_>, s: &mut Section<'_>, dir: &Path) -> PlantBase {
    let Some(entry) = s.get("from_spec") else {
        return PlantBase::Nothing;
    };
    let Some(written) = entry.string(ctx, "the path of a controller spec file") else {
        return PlantBase::Failed;
    };
    let path = dir.join(written);
    let shown = printable(&path.display().to_string());
    let written = printable(written);
    let source = match crate::load::read_bounded(&path) {
        Ok(source) => source,
        Err(refusal) => {
            let (expected, found) = refusal.expected_found();
            let found = format!("\"{written}\" ({shown}: {found})");
            let rule = match refusal {
                crate::load::Refusal::Unreadable(..) => String::new(),
                _ => format!(" ({expected})"),
            };
            ctx.error(
                &entry.path,
                entry.span.clone(),
                format!(
                    "a readable controller spec file{rule}, relative to the scenario's directory"
                ),
                found,
            );
            return PlantBase::Failed;
        }
    };
    match crate::parse_spec(&source, &shown) {
        Ok(spec) => {
            let v = spec.vehicle;
            PlantBase::Spec(Box::new(Plant {
                mass: v.mass,
                delta_mass: 0.0,
                arm_length: v.arm_length,
                inertia: v.inertia,
                drag: v.drag,
                lift_coefficient: v.lift_coefficient,
                torque_coefficient: v.torque_coefficient,
                layout: v.layout,
                rotors: v.rotors,
                rotor_time_constant: spec.analysis.rotor_time_constant,
                rotor_speed_max: v.rotor_speed_max,
                gravity: v.gravity,
            }))
        }
        Err(errors) => {
            let n = errors.errors.len();
            let mut notes: Vec<String> = errors
                .errors
                .iter()
                .take(MAX_FROM_SPEC_NOTES)
                .map(ToString::to_string)
                .collect();
            if n > MAX_FROM_SPEC_NOTES {
                notes.push(format!(
                    "and {} more errors of `{shown}` (`quadctl check` on it lists them all)",
                    n - MAX_FROM_SPEC_NOTES
                ));
            }
            let found = format!(
                "\"{written}\", with {n} error{}{}",
                if n == 1 { "" } else { "s" },
                if n <= MAX_FROM_SPEC_NOTES {
                    ", each below"
                } else {
                    ", the first below"
                }
            );
            ctx.error_with_notes(
                &entry.path,
                entry.span.clone(),
                "a valid controller spec",
                found,
                notes,
            );
            PlantBase::Failed
        }
    }
}

/// Text for a message: control characters escaped, at most 200 characters.
fn printable(text: &str) -> String {
    let mut out: String = text
        .chars()
        .take(200)
        .collect::<String>()
        .escape_debug()
        .to_string();
    if text.chars().count() > 200 {
        out.push('…');
    }
    out
}

/// A number that is required, or optional with the base's default.
fn plant_number(
    ctx: &mut Ctx<'_>,
    s: &mut Section<'_>,
    key: &'static str,
    default: Option<f64>,
) -> Option<f64> {
    match default {
        Some(d) => s.number_or(ctx, key, d, Rule::POSITIVE),
        None => s.number(ctx, key, Rule::POSITIVE),
    }
}

fn read_plant(ctx: &mut Ctx<'_>, s: &mut Section<'_>, dir: &Path) -> Option<Plant> {
    let base = plant_base(ctx, s, dir);
    let mass = plant_number(ctx, s, "mass", base.default(|p| p.mass));
    let delta_entry = s.get("delta_mass");
    let delta_mass = match &delta_entry {
        Some(e) => e.number(ctx, Rule::FINITE),
        None => Some(0.0),
    };
    if let (Some(m), Some(dm), Some(e)) = (mass, delta_mass, &delta_entry) {
        // A failed `from_spec` leaves a stand-in mass, not one to compare with.
        if m + dm <= 0.0 && !matches!(base, PlantBase::Failed) {
            let found = ctx.text(&e.span);
            ctx.error(
                &e.path,
                e.span.clone(),
                format!("a value with mass + delta_mass > 0 (mass = {m})"),
                found,
            );
        }
    }
    let arm_length = plant_number(ctx, s, "arm_length", base.default(|p| p.arm_length));
    let inertia = match &base {
        PlantBase::Nothing => s
            .vec3(ctx, "inertia", Rule::POSITIVE, false)
            .map(|v| v.value),
        PlantBase::Spec(p) => s.vec3_or(ctx, "inertia", p.inertia, Rule::POSITIVE),
        PlantBase::Failed => s.vec3_or(ctx, "inertia", [1.0; 3], Rule::POSITIVE),
    };
    let drag = plant_number(ctx, s, "drag", base.default(|p| p.drag));
    let lift_coefficient = plant_number(
        ctx,
        s,
        "lift_coefficient",
        base.default(|p| p.lift_coefficient),
    );
    let torque_coefficient = crate::spec::torque_coefficient(
        ctx,
        s,
        base.default(|p| p.torque_coefficient),
        Rule::POSITIVE,
    );
    let rotor_time_constant = plant_number(
        ctx,
        s,
        "rotor_time_constant",
        base.default(|p| p.rotor_time_constant),
    );
    let rotor_speed_max = plant_number(
        ctx,
        s,
        "rotor_speed_max",
        Some(
            base.default(|p| p.rotor_speed_max)
                .unwrap_or(DEFAULT_ROTOR_SPEED_MAX),
        ),
    );
    let gravity = plant_number(
        ctx,
        s,
        "gravity",
        Some(base.default(|p| p.gravity).unwrap_or(DEFAULT_GRAVITY)),
    );
    let default_geometry = match &base {
        PlantBase::Spec(p) => (p.layout, Some(p.rotors.clone())),
        _ => (Layout::Plus, None),
    };
    let (layout, rotors) = crate::geometry::read_geometry(
        ctx,
        s,
        crate::geometry::GeometryInputs {
            arm: arm_length,
            lift: lift_coefficient,
            torque: torque_coefficient,
            weight: mass.zip(gravity).map(|(m, g)| m * g),
            default: default_geometry,
        },
    )?;
    Some(Plant {
        mass: mass?,
        delta_mass: delta_mass?,
        arm_length: arm_length?,
        inertia: inertia?,
        drag: drag?,
        lift_coefficient: lift_coefficient?,
        torque_coefficient: torque_coefficient?,
        layout,
        rotors,
        rotor_time_constant: rotor_time_constant?,
        rotor_speed_max: rotor_speed_max?,
        gravity: gravity?,
    })
}

fn read_initial(ctx: &mut Ctx<'_>, s: &mut Section<'_>) -> Option<InitialState> {
    let Some(kind) = s.choice_or(ctx, "kind", InitialKind::OnTrajectory, &INITIAL_KINDS) else {
        s.accept_any_key();
        return None;
    };
    match kind {
        InitialKind::OnTrajectory => Some(InitialState::OnTrajectory),
        InitialKind::Explicit => {
            let p = s.vec3_or(ctx, "p", [0.0; 3], Rule::FINITE);
            let v = s.vec3_or(ctx, "v", [0.0; 3], Rule::FINITE);
            let eta = match s.get("eta") {
                Some(e) => e.vec3(ctx, Rule::FINITE, false).and_then(|eta| {
                    // Roll and pitch must stay inside the kinematics' chart; yaw is any heading.
                    let mut ok = true;
                    for (i, rule) in [TILT_ANGLE, TILT_ANGLE, HEADING].iter().enumerate() {
                        if !(rule.ok)(eta.value[i]) {
                            let found = ctx.text(&eta.spans[i]);
                            ctx.error(
                                &format!("{}[{i}]", e.path),
                                eta.spans[i].clone(),
                                rule.text,
                                found,
                            );
                            ok = false;
                        }
                    }
                    ok.then_some(eta.value)
                }),
                None => Some([0.0; 3]),
            };
            let omega = s.vec3_or(ctx, "omega", [0.0; 3], Rule::FINITE);
            Some(InitialState::Explicit {
                p: p?,
                v: v?,
                eta: eta?,
                omega: omega?,
            })
        }
    }
}

/// `trajectory.yaw`: a heading in rad (within one turn), or `"velocity"` to face the set-point's velocity.
fn read_yaw(ctx: &mut Ctx<'_>, s: &mut Section<'_>) -> Option<YawSetpoint> {
    const EXPECTED: &str = "a heading in -2pi..=2pi rad or \"velocity\"";
    let Some(e) = s.get("yaw") else {
        return Some(YawSetpoint::None);
    };
    match e.item.as_value() {
        Some(toml_edit::Value::String(s)) if s.value() == "velocity" => Some(YawSetpoint::Velocity),
        Some(toml_edit::Value::Float(_) | toml_edit::Value::Integer(_)) => {
            e.number(ctx, HEADING).map(YawSetpoint::Constant)
        }
        _ => {
            let found = ctx.describe(e.item);
            ctx.error(&e.path, e.span.clone(), EXPECTED, found);
            None
        }
    }
}

fn read_trajectory(ctx: &mut Ctx<'_>, s: &mut Section<'_>) -> Option<Trajectory> {
    let Some(kind) = s.choice(ctx, "kind", &TRAJECTORY_KINDS) else {
        s.accept_any_key();
        return None;
    };
    match kind {
        TrajectoryKind::Circle => {
            let radius = s.number(ctx, "radius", Rule::POSITIVE);
            let height = s.number(ctx, "height", Rule::FINITE);
            let rate = s.number(ctx, "rate", Rule::FINITE);
            Some(Trajectory::Circle {
                radius: radius?,
                height: height?,
                rate: rate?,
            })
        }
        TrajectoryKind::Hover => {
            let point = s.vec3(ctx, "point", Rule::FINITE, false);
            Some(Trajectory::Hover {
                point: point?.value,
            })
        }
        TrajectoryKind::Step => {
            let from = s.vec3(ctx, "from", Rule::FINITE, false);
            let to = s.vec3(ctx, "to", Rule::FINITE, false);
            let time = s.number(ctx, "time", Rule::NON_NEGATIVE);
            Some(Trajectory::Step {
                from: from?.value,
                to: to?.value,
                time: time?,
            })
        }
        TrajectoryKind::FigureEight => {
            let size = s.number(ctx, "size", Rule::POSITIVE);
            let height = s.number(ctx, "height", Rule::FINITE);
            let rate = s.number(ctx, "rate", Rule::FINITE);
            Some(Trajectory::FigureEight {
                size: size?,
                height: height?,
                rate: rate?,
            })
        }
    }
}

fn read_wind(ctx: &mut Ctx<'_>, s: &mut Section<'_>, plant_drag: f64) -> Option<Wind> {
    let model = s.choice(ctx, "model", &WIND_MODELS);
    let altitude = s.number_or(ctx, "altitude", DEFAULT_WIND_ALTITUDE, Rule::POSITIVE);
    let w20 = s.number_or(ctx, "w20", DEFAULT_W20, Rule::NON_NEGATIVE);
    let airspeed = s.number_or(ctx, "airspeed", DEFAULT_AIRSPEED, AIRSPEED);
    let mean = s.vec3_or(ctx, "mean", [0.0; 3], Rule::FINITE);
    let coupling = s.choice_or(ctx, "coupling", WindCoupling::Drag, &COUPLINGS);
    let drag = s.number_or(ctx, "drag", plant_drag, Rule::NON_NEGATIVE);
    let moment_arm = s.number_or(ctx, "moment_arm", DEFAULT_MOMENT_ARM, Rule::FINITE);
    Some(Wind {
        model: model?,
        altitude: altitude?,
        w20: w20?,
        airspeed: airspeed?,
        mean: mean?,
        coupling: coupling?,
        drag: drag?,
        moment_arm: moment_arm?,
    })
}

/// `[faults]` of a scenario whose plant has `rotors` rotors.
fn read_faults(ctx: &mut Ctx<'_>, s: &mut Section<'_>, rotors: usize) -> Option<Faults> {
    let rotor = match s.table(ctx, "rotor", false) {
        Some(mut t) => {
            let n = rotors.max(1) as i64;
            let index = t.integer(
                ctx,
                "index",
                1,
                n,
                &format!("1..={n} (a rotor of the plant)"),
            );
            let efficiency = t.number(ctx, "efficiency", Rule::FRACTION);
            let time = t.number(ctx, "time", Rule::NON_NEGATIVE);
            t.finish(ctx);
            match (index, efficiency, time) {
                (Some(index), Some(efficiency), Some(time)) => Some(Some(RotorFault {
                    rotor: index as usize,
                    efficiency,
                    time,
                })),
                _ => None,
            }
        }
        None if s.get("rotor").is_some() => None,
        None => Some(None),
    };
    let noise = s.table_or_empty(ctx, "noise").and_then(|mut t| {
        let p = t.number_or(ctx, "p", 0.0, Rule::NON_NEGATIVE);
        let v = t.number_or(ctx, "v", 0.0, Rule::NON_NEGATIVE);
        let eta = t.number_or(ctx, "eta", 0.0, Rule::NON_NEGATIVE);
        let omega = t.number_or(ctx, "omega", 0.0, Rule::NON_NEGATIVE);
        t.finish(ctx);
        Some([p?, v?, eta?, omega?])
    });
    let max = MAX_DELAY_SAMPLES as i64;
    let delay_samples = s.integer_or(ctx, "delay_samples", 0, 0, max, &format!("0..={max}"));
    let gust_scale = s.number_or(ctx, "gust_scale", 1.0, Rule::NON_NEGATIVE);
    Some(Faults {
        rotor: rotor?,
        noise: noise?,
        delay_samples: delay_samples? as usize,
        gust_scale: gust_scale?,
    })
}
