//! The rotor geometry keys of `[vehicle]` and `[plant]`: `layout = "plus" | "x"` or four
//! `[[...rotor]]` tables, checked for an allocation (G invertible) and a hover every rotor can
//! give.

use quadctl_runtime::{Mixer, Rotor, Spin};

use crate::model::Layout;
use crate::reader::{Ctx, Section};

/// The named layouts with their spellings.
pub const LAYOUTS: [(&str, Layout); 2] = [("plus", Layout::Plus), ("x", Layout::X)];

/// Rotors the runtime commands (`Command::w_cmd` is `[F; 4]`).
pub const ROTORS: usize = 4;

/// The four rotors of a named layout with arm length `arm`, lift `b` and torque `d`
/// (`Layout::Rotors` has no positions of its own: `None`).
pub fn layout_rotors(layout: Layout, arm: f64, b: f64, d: f64) -> Option<[Rotor; 4]> {
    match layout {
        Layout::Plus => Some(quadctl_runtime::mixer::plus_rotors(arm, b, d)),
        Layout::X => Some(quadctl_runtime::mixer::x_rotors(arm, b, d)),
        Layout::Rotors => None,
    }
}

/// G and its inverse for validated rotors. A set the reader did not validate and that has no
/// inverse gives a mixer of NaN, which the allocation commands as 0 with every rotor reported
/// clipped.
pub fn mixer_of(rotors: &[Rotor; 4]) -> Mixer {
    Mixer::from_rotors(rotors).unwrap_or(Mixer {
        g_scale: [f64::NAN; 4],
        g: [[f64::NAN; 4]; 4],
        inverse: [[f64::NAN; 4]; 4],
        inv_lift: [f64::NAN; 4],
        form: quadctl_runtime::MixerForm::Dense,
    })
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
    pub default: (Layout, Option<[Rotor; 4]>),
}

/// `layout` or `[[rotor]]` of section `s`. Errors: both given, a count other than 4, a rotor
/// key that is not valid, a geometry with no allocation or one whose hover needs a rotor to
/// pull. `None` when any was recorded (or an input it needs is invalid).
pub(crate) fn read_geometry(
    ctx: &mut Ctx<'_>,
    s: &mut Section<'_>,
    inputs: GeometryInputs,
) -> Option<(Layout, [Rotor; 4])> {
    let layout_entry = s.get("layout");
    let layout = match &layout_entry {
        Some(e) => Some(e.choice(ctx, &LAYOUTS)?),
        None => None,
    };
    let rotor_entry = s.get("rotor");
    let Some(entry) = rotor_entry else {
        let layout = layout.unwrap_or(inputs.default.0);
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
    if tables.len() != ROTORS {
        let n = tables.len();
        ctx.error(
            &entry.path,
            entry.span.clone(),
            format!(
                "exactly {ROTORS} [[{}]] tables (this version of quadctl commands 4 rotors; \
                 vehicles with 6 or 8 are not supported)",
                entry.path
            ),
            format!("{n} table{}", if n == 1 { "" } else { "s" }),
        );
        for t in tables {
            let mut t = t;
            t.accept_any_key();
            t.finish(ctx);
        }
        return None;
    }
    let mut rotors = Vec::with_capacity(ROTORS);
    for t in tables.iter_mut() {
        rotors.push(read_rotor(ctx, t, inputs.lift, inputs.torque));
    }
    for t in tables {
        t.finish(ctx);
    }
    let rotors: Vec<Rotor> = rotors.into_iter().collect::<Option<_>>()?;
    let rotors: [Rotor; 4] = rotors.try_into().ok()?;
    if let Err(why) = Mixer::from_rotors(&rotors) {
        ctx.error(
            &entry.path,
            entry.span.clone(),
            "rotors that make thrust, roll, pitch and yaw moments independently",
            why.reason(),
        );
        return None;
    }
    check_hover(ctx, &entry.path, entry.span.clone(), &rotors, inputs.weight)?;
    Some((Layout::Rotors, rotors))
}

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
        Some(e) => e.position(ctx),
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
    rotors: &[Rotor; 4],
    weight: Option<f64>,
) -> Option<()> {
    let (Some(weight), Ok(mixer)) = (weight, Mixer::from_rotors(rotors)) else {
        return Some(());
    };
    for (i, row) in mixer.inverse.iter().enumerate() {
        let f = row[0] * weight;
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
