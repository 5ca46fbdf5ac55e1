//! The rotor geometry keys of `[vehicle]` and `[plant]`: `layout = "plus" | "x" | "hex-x" |
//! "octo-x"` or four, six or eight `[[...rotor]]` tables, checked for an allocation (G of full
//! rank) and a hover every rotor can give.

use quadctl_runtime::mixer::{hex_x_rotors, octo_x_rotors, plus_rotors, x_rotors};
use quadctl_runtime::{Degenerate, Mixer, Rotor, Spin};

use crate::model::Layout;
use crate::reader::{Ctx, Rule, Section};

/// The named layouts with their spellings.
pub const LAYOUTS: [(&str, Layout); 4] = [
    ("plus", Layout::Plus),
    ("x", Layout::X),
    ("hex-x", Layout::HexX),
    ("octo-x", Layout::OctoX),
];

/// The rotor counts a vehicle may have (`Command::w_cmd` is `[F; N]` for these).
pub const ROTORS: [usize; 3] = [4, 6, 8];

/// The rotors of a named layout with arm length `arm`, lift `b` and torque `d`
/// (`Layout::Rotors` has no positions of its own: `None`).
pub fn layout_rotors(layout: Layout, arm: f64, b: f64, d: f64) -> Option<Vec<Rotor>> {
    match layout {
        Layout::Plus => Some(plus_rotors(arm, b, d).to_vec()),
        Layout::X => Some(x_rotors(arm, b, d).to_vec()),
        Layout::HexX => Some(hex_x_rotors(arm, b, d).to_vec()),
        Layout::OctoX => Some(octo_x_rotors(arm, b, d).to_vec()),
        Layout::Rotors => None,
    }
}

/// G and its inverse for validated rotors, `N` of them. A set the reader did not validate, of
/// another count or with no inverse gives a mixer of NaN, which the allocation commands as 0
/// with every rotor reported clipped.
pub fn mixer_of<const N: usize>(rotors: &[Rotor]) -> Mixer<f64, N> {
    let exact: Result<&[Rotor; N], _> = rotors.try_into();
    match exact.map(Mixer::from_rotors) {
        Ok(Ok(m)) => m,
        _ => Mixer {
            g_scale: [f64::NAN; 4],
            g: [[f64::NAN; N]; 4],
            inverse: [[f64::NAN; 4]; N],
            inv_lift: [f64::NAN; N],
            form: quadctl_runtime::MixerForm::Dense,
        },
    }
}

/// The rotor forces of a level hover at `weight` (G⁻¹ or G⁺ of (weight, 0, 0, 0)), or why the
/// rotors have no allocation (a count other than 4, 6 or 8 included).
pub fn hover_forces(rotors: &[Rotor], weight: f64) -> Result<Vec<f64>, Degenerate> {
    fn of<const N: usize>(rotors: &[Rotor], weight: f64) -> Result<Vec<f64>, Degenerate> {
        let exact: &[Rotor; N] = rotors.try_into().map_err(|_| Degenerate::RotorCount)?;
        Ok(Mixer::from_rotors(exact)?
            .forces(weight, &[0.0; 3])
            .to_vec())
    }
    match rotors.len() {
        4 => of::<4>(rotors, weight),
        6 => of::<6>(rotors, weight),
        8 => of::<8>(rotors, weight),
        _ => Err(Degenerate::RotorCount),
    }
}

/// What [`read_geometry`] needs besides the table.
pub(crate) struct GeometryInputs {
    /// `arm_length`, lift and torque coefficients (the defaults of every rotor's), when valid.
    pub arm: Option<f64>,
    pub lift: Option<f64>,
    pub torque: Option<f64>,
    /// m·g, for the hover check (None: skip it).
    pub weight: Option<f64>,
    /// The layout and rotors when the table names neither (`from_spec`'s, or "plus").
    pub default: (Layout, Option<Vec<Rotor>>),
}

/// `layout` or `[[rotor]]` of section `s`. Errors: both given, a count other than 4, 6 or 8, a rotor
/// key that is not valid, a geometry with no allocation or one whose hover needs a rotor to
/// pull. `None` when any was recorded (or an input it needs is invalid).
pub(crate) fn read_geometry(
    ctx: &mut Ctx<'_>,
    s: &mut Section<'_>,
    inputs: GeometryInputs,
) -> Option<(Layout, Vec<Rotor>)> {
    let layout_entry = s.get("layout");
    let layout = match &layout_entry {
        Some(e) => Some(e.choice(ctx, &LAYOUTS)?),
        None => None,
    };
    let rotor_entry = s.get("rotor");
    let Some(entry) = rotor_entry else {
        let layout = layout.unwrap_or(inputs.default.0);
        if layout == Layout::Rotors {
            // from_spec's own tables fix every rotor's position and coefficients: an override
            // of the vehicle-wide value would change nothing, so it is refused, not ignored.
            let mut overridden = false;
            for key in ["arm_length", "lift_coefficient", "torque_coefficient"] {
                if let Some(e) = s.get(key) {
                    let found = ctx.text(&e.span);
                    ctx.error(
                        &e.path,
                        e.span.clone(),
                        format!(
                            "no `{key}` over a from_spec vehicle of [[vehicle.rotor]] tables (they \
                             fix each rotor's); give [[{}]] tables of the plant's own",
                            s.path_of("rotor")
                        ),
                        found,
                    );
                    overridden = true;
                }
            }
            if overridden {
                return None;
            }
        }
        let rotors = match layout_rotors(layout, inputs.arm?, inputs.lift?, inputs.torque?) {
            Some(r) => r,
            // Only a default can be `Rotors`: from_spec's, already checked.
            None => inputs.default.1?,
        };
        return Some((layout, rotors));
    };
    if layout_entry.is_some() {
        ctx.error(
            &entry.path,
            entry.span.clone(),
            format!(
                "either `{}` or [[{}]] tables, not both",
                s.path_of("layout"),
                entry.path
            ),
            "both",
        );
        return None;
    }
    let mut tables = entry.tables(ctx)?;
    // Every table is read, so that its own errors are reported with a wrong count.
    let mut rotors = Vec::with_capacity(tables.len());
    for t in tables.iter_mut() {
        rotors.push(read_rotor(ctx, t, inputs.lift, inputs.torque));
    }
    for t in tables {
        t.finish(ctx);
    }
    if !ROTORS.contains(&rotors.len()) {
        let n = rotors.len();
        ctx.error(
            &entry.path,
            entry.span.clone(),
            format!(
                "4, 6 or 8 [[{}]] tables, one a rotor (the allocation needs at least 4; the \
                 runtime commands 4, 6 or 8)",
                entry.path
            ),
            format!("{n} table{}", if n == 1 { "" } else { "s" }),
        );
        return None;
    }
    let rotors: Vec<Rotor> = rotors.into_iter().collect::<Option<_>>()?;
    if let Err(why) = hover_forces(&rotors, 1.0) {
        ctx.error(
            &entry.path,
            entry.span.clone(),
            "rotors that make thrust, roll, pitch and yaw moments independently",
            why.reason(),
        );
        return None;
    }
    // Each axis needs a moment arm: rotors spread less than a millimetre along x or y give
    // pitch or roll next to no authority (the independence test above is scale-free).
    let span = |axis: usize| {
        let values = rotors.iter().map(|r| r.position[axis]);
        values.clone().fold(f64::MIN, f64::max) - values.fold(f64::MAX, f64::min)
    };
    let (min_arm, _) = crate::limits::plausible::ARM_LENGTH;
    if span(0) < min_arm || span(1) < min_arm {
        ctx.error(
            &entry.path,
            entry.span.clone(),
            format!(
                "rotors spread at least {min_arm} m along x and along y (moment arms for pitch \
                 and roll)"
            ),
            format!(
                "a spread of {} m along x, {} m along y",
                crate::shown::number(span(0)),
                crate::shown::number(span(1))
            ),
        );
        return None;
    }
    check_hover(ctx, &entry.path, entry.span.clone(), &rotors, inputs.weight)?;
    Some((Layout::Rotors, rotors))
}

/// A rotor's body coordinate: within the plausible arm length of the centre (a position typed
/// in cm or mm is an error at its line, as `arm_length` is).
const ROTOR_COORDINATE: Rule = Rule {
    ok: |x| x.abs() <= crate::limits::plausible::ARM_LENGTH.1,
    text: "a coordinate in -100..=100 m",
    range: None,
};

/// One `[[rotor]]` table: `position` (2 or 3 numbers), `spin`, optional coefficients.
fn read_rotor(
    ctx: &mut Ctx<'_>,
    t: &mut Section<'_>,
    lift: Option<f64>,
    torque: Option<f64>,
) -> Option<Rotor> {
    let position = match t.require(
        ctx,
        "position",
        "an array of 2 or 3 numbers (x, y[, z]) in m",
    ) {
        Some(e) => e.position(ctx, ROTOR_COORDINATE),
        None => None,
    };
    let spin = t.choice(ctx, "spin", &Spin::SPELLINGS);
    let own_lift = match t.get("lift_coefficient") {
        Some(e) => e.number(ctx, crate::spec::LIFT_COEFFICIENT).map(Some),
        None => Some(None),
    };
    let own_torque = match t.get("torque_coefficient") {
        Some(e) => e.number(ctx, crate::spec::TORQUE_COEFFICIENT).map(Some),
        None => Some(None),
    };
    let lift_coefficient = own_lift?.or(lift)?;
    let torque_coefficient = own_torque?.or(torque)?;
    Some(Rotor {
        position: position?,
        spin: spin?,
        lift_coefficient,
        torque_coefficient,
    })
}

/// Hover at weight `weight` must ask every rotor for a positive force (the centre of mass
/// inside the rotors' footprint).
fn check_hover(
    ctx: &mut Ctx<'_>,
    key: &str,
    span: std::ops::Range<usize>,
    rotors: &[Rotor],
    weight: Option<f64>,
) -> Option<()> {
    let Some(weight) = weight else {
        return Some(());
    };
    let Ok(forces) = hover_forces(rotors, weight) else {
        return Some(());
    };
    for (i, &f) in forces.iter().enumerate() {
        if f > 0.0 {
            continue;
        }
        ctx.error(
            key,
            span,
            "rotors around the centre of mass (hover must ask every rotor for a force > 0)",
            format!("hover asks rotor {} for {f:.4} N", i + 1),
        );
        return None;
    }
    Some(())
}
