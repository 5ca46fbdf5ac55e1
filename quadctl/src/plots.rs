//! SVG plots of the paper's Figures 4–9 over the logs of a `fly`.
//!
//! plotters' SVG backend writes text as `<text>` elements, so no font files are needed to make
//! or to read them. Long series are reduced to at most [`MAX_POINTS`] points per line by a
//! min/max decimation that keeps the envelope of chattering signals (the SMDO's d̂).

use plotters::coord::Shift;
use plotters::prelude::*;

/// The largest number of points drawn per line.
pub const MAX_POINTS: usize = 2000;

/// What the figures show of one run, one entry per logged controller sample.
#[derive(Debug, Clone, Default)]
pub struct RunSeries {
    /// Panel title, e.g. `MPC+ASTSMDO`.
    pub label: String,
    /// Time, s.
    pub t: Vec<f64>,
    /// Position (x, y, z), m.
    pub position: Vec<[f64; 3]>,
    /// Set-point s_p(t), m.
    pub setpoint: Vec<[f64; 3]>,
    /// Euler angles (φ, θ, ψ), rad.
    pub euler: Vec<[f64; 3]>,
    /// Rotor thrusts f1..fN, N.
    pub thrust: Vec<quadctl_sim::Rotors>,
    /// Translational disturbance D_t = (m+Δm)·d_t, N.
    pub dist_t: Vec<[f64; 3]>,
    /// Its estimate D̂_t = m·d̂_t, N.
    pub dist_t_hat: Vec<[f64; 3]>,
    /// Rotational disturbance D_r = J·d_r, N·m.
    pub dist_r: Vec<[f64; 3]>,
    /// Its estimate D̂_r = J·d̂_r, N·m.
    pub dist_r_hat: Vec<[f64; 3]>,
    /// Translational observer gain α1 per axis.
    pub gain_t: Vec<[f64; 3]>,
    /// Rotational observer gain α1 per axis.
    pub gain_r: Vec<[f64; 3]>,
    /// Whether the gains adapt (ASTSMDO): only such runs get Figure 9.
    pub adaptive: bool,
}

/// One line of a panel.
struct Line {
    label: String,
    points: Vec<(f64, f64)>,
    color: RGBColor,
    dashed: bool,
}

/// One panel: a titled chart with axis descriptions and lines.
struct Panel {
    title: String,
    x_desc: String,
    y_desc: String,
    lines: Vec<Line>,
}

/// Line colours by axis or rotor (eight, for the most rotors a vehicle has).
const AXIS_COLORS: [RGBColor; 8] = [
    RGBColor(0x1f, 0x77, 0xb4),
    RGBColor(0xd6, 0x27, 0x28),
    RGBColor(0x2c, 0xa0, 0x2c),
    RGBColor(0x94, 0x67, 0xbd),
    RGBColor(0xff, 0x7f, 0x0e),
    RGBColor(0x8c, 0x56, 0x4b),
    RGBColor(0xe3, 0x77, 0xc2),
    RGBColor(0x17, 0xbe, 0xcf),
];
const REF_COLOR: RGBColor = RGBColor(0x40, 0x40, 0x40);

/// Figures 4–9 for the runs as (file name, SVG text); the caller writes them.
/// Figure 9 (adaptive gains) is drawn for the first adaptive run only, as in the paper.
pub fn render_all(runs: &[RunSeries]) -> Result<Vec<(&'static str, String)>, String> {
    if runs.is_empty() {
        return Ok(Vec::new());
    }
    let mut files = Vec::new();
    let cols = if runs.len() == 1 { 1 } else { 2 };
    let figures: [(&str, &str, Vec<Panel>); 4] = [
        (
            "fig4_trajectory.svg",
            "Figure 4: trajectory in the x-y plane against the orbit",
            runs.iter().map(trajectory_panel).collect(),
        ),
        (
            "fig5_position.svg",
            "Figure 5: position against the set-point",
            runs.iter().map(position_panel).collect(),
        ),
        (
            "fig6_euler.svg",
            "Figure 6: Euler angles",
            runs.iter().map(euler_panel).collect(),
        ),
        (
            "fig7_thrust.svg",
            "Figure 7: rotor thrusts",
            runs.iter().map(thrust_panel).collect(),
        ),
    ];
    for (name, caption, panels) in figures {
        files.push((name, draw(name, caption, &panels, cols, (560, 360))?));
    }
    let panels: Vec<Panel> = runs.iter().flat_map(disturbance_panels).collect();
    let name = "fig8_disturbances.svg";
    let svg = draw(
        name,
        "Figure 8: disturbances D (solid) and estimates D^ (dashed)",
        &panels,
        2,
        (560, 300),
    )?;
    files.push((name, svg));
    if let Some(run) = runs.iter().find(|r| r.adaptive) {
        let panels = gain_panels(run);
        let name = "fig9_adaptive_gains.svg";
        let svg = draw(
            name,
            &format!("Figure 9: adaptive gains of {}", run.label),
            &panels,
            2,
            (560, 360),
        )?;
        files.push((name, svg));
    }
    Ok(files)
}

fn axis_lines<V: AsRef<[f64]>, S: AsRef<str>>(
    t: &[f64],
    values: &[V],
    names: &[S],
    dashed: bool,
) -> Vec<Line> {
    (0..names.len())
        .map(|i| Line {
            label: names[i].as_ref().to_string(),
            points: decimate(
                t.iter()
                    .zip(values)
                    .filter_map(|(&t, v)| v.as_ref().get(i).map(|&x| (t, x))),
            ),
            color: AXIS_COLORS[i % AXIS_COLORS.len()],
            dashed,
        })
        .collect()
}

fn trajectory_panel(run: &RunSeries) -> Panel {
    let xy = |v: &[[f64; 3]]| decimate(v.iter().map(|p| (p[0], p[1])));
    Panel {
        title: run.label.clone(),
        x_desc: "x [m]".into(),
        y_desc: "y [m]".into(),
        lines: vec![
            Line {
                label: "set-point".into(),
                points: xy(&run.setpoint),
                color: REF_COLOR,
                dashed: true,
            },
            Line {
                label: "flown".into(),
                points: xy(&run.position),
                color: AXIS_COLORS[0],
                dashed: false,
            },
        ],
    }
}

fn position_panel(run: &RunSeries) -> Panel {
    let mut lines = axis_lines(&run.t, &run.position, &["x", "y", "z"], false);
    lines.extend(axis_lines(
        &run.t,
        &run.setpoint,
        &["x_d", "y_d", "z_d"],
        true,
    ));
    Panel {
        title: run.label.clone(),
        x_desc: "t [s]".into(),
        y_desc: "position [m]".into(),
        lines,
    }
}

fn euler_panel(run: &RunSeries) -> Panel {
    Panel {
        title: run.label.clone(),
        x_desc: "t [s]".into(),
        y_desc: "angle [rad]".into(),
        lines: axis_lines(&run.t, &run.euler, &["phi", "theta", "psi"], false),
    }
}

/// `f1` … `fN`, N the rotors of the run's vehicle.
fn rotor_names(run: &RunSeries) -> Vec<String> {
    let n = run.thrust.first().map_or(4, |f| f.len());
    (1..=n).map(|i| format!("f{i}")).collect()
}

fn thrust_panel(run: &RunSeries) -> Panel {
    Panel {
        title: run.label.clone(),
        x_desc: "t [s]".into(),
        y_desc: "thrust [N]".into(),
        lines: axis_lines(&run.t, &run.thrust, &rotor_names(run), false),
    }
}

fn disturbance_panels(run: &RunSeries) -> [Panel; 2] {
    let mut lt = axis_lines(&run.t, &run.dist_t, &["D_x", "D_y", "D_z"], false);
    lt.extend(axis_lines(
        &run.t,
        &run.dist_t_hat,
        &["D^_x", "D^_y", "D^_z"],
        true,
    ));
    let mut lr = axis_lines(&run.t, &run.dist_r, &["D_phi", "D_theta", "D_psi"], false);
    lr.extend(axis_lines(
        &run.t,
        &run.dist_r_hat,
        &["D^_phi", "D^_theta", "D^_psi"],
        true,
    ));
    [
        Panel {
            title: format!("{} (translational)", run.label),
            x_desc: "t [s]".into(),
            y_desc: "force [N]".into(),
            lines: lt,
        },
        Panel {
            title: format!("{} (rotational)", run.label),
            x_desc: "t [s]".into(),
            y_desc: "moment [N m]".into(),
            lines: lr,
        },
    ]
}

fn gain_panels(run: &RunSeries) -> [Panel; 2] {
    [
        Panel {
            title: "translational".into(),
            x_desc: "t [s]".into(),
            y_desc: "alpha1".into(),
            lines: axis_lines(&run.t, &run.gain_t, &["x", "y", "z"], false),
        },
        Panel {
            title: "rotational".into(),
            x_desc: "t [s]".into(),
            y_desc: "alpha1".into(),
            lines: axis_lines(&run.t, &run.gain_r, &["phi", "theta", "psi"], false),
        },
    ]
}

/// At most [`MAX_POINTS`] points: the finite points in buckets, each bucket kept as its
/// minimum and maximum in time order (so the envelope of a chattering signal survives).
fn decimate(points: impl Iterator<Item = (f64, f64)>) -> Vec<(f64, f64)> {
    let pts: Vec<(f64, f64)> = points
        .filter(|(x, y)| x.is_finite() && y.is_finite())
        .collect();
    if pts.len() <= MAX_POINTS {
        return pts;
    }
    let buckets = MAX_POINTS / 2;
    let size = pts.len().div_ceil(buckets);
    let mut out = Vec::with_capacity(2 * buckets);
    for chunk in pts.chunks(size) {
        let (mut lo, mut hi) = (0, 0);
        for (i, p) in chunk.iter().enumerate() {
            if p.1 < chunk[lo].1 {
                lo = i;
            }
            if p.1 > chunk[hi].1 {
                hi = i;
            }
        }
        let (a, b) = if lo <= hi { (lo, hi) } else { (hi, lo) };
        out.push(chunk[a]);
        if b != a {
            out.push(chunk[b]);
        }
    }
    out
}

/// The range of the points of a panel, padded by 5 %, never empty.
fn bounds(lines: &[Line]) -> ((f64, f64), (f64, f64)) {
    let mut x = (f64::INFINITY, f64::NEG_INFINITY);
    let mut y = (f64::INFINITY, f64::NEG_INFINITY);
    for (px, py) in lines.iter().flat_map(|l| l.points.iter()) {
        x = (x.0.min(*px), x.1.max(*px));
        y = (y.0.min(*py), y.1.max(*py));
    }
    (pad(x), pad(y))
}

fn pad((lo, hi): (f64, f64)) -> (f64, f64) {
    if !(lo.is_finite() && hi.is_finite()) {
        return (0.0, 1.0);
    }
    let span = hi - lo;
    if span <= 1e-12 * lo.abs().max(1.0) {
        let d = 0.5 * lo.abs().max(1.0);
        return (lo - d, hi + d);
    }
    (lo - 0.05 * span, hi + 0.05 * span)
}

fn draw(
    name: &str,
    caption: &str,
    panels: &[Panel],
    cols: usize,
    size: (u32, u32),
) -> Result<String, String> {
    let rows = panels.len().div_ceil(cols).max(1);
    let mut svg = String::new();
    let root = SVGBackend::with_string(&mut svg, (size.0 * cols as u32, size.1 * rows as u32 + 40))
        .into_drawing_area();
    let err = |e: &dyn std::fmt::Display| format!("cannot draw `{name}`: {e}");
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let body = root
        .titled(caption, ("sans-serif", 22))
        .map_err(|e| err(&e))?;
    let areas = body.split_evenly((rows, cols));
    for (area, panel) in areas.iter().zip(panels) {
        draw_panel(area, panel).map_err(|e| err(&e))?;
    }
    root.present().map_err(|e| err(&e))?;
    drop(areas);
    drop(body);
    drop(root);
    Ok(svg)
}

fn draw_panel(
    area: &DrawingArea<SVGBackend<'_>, Shift>,
    panel: &Panel,
) -> Result<(), DrawingAreaErrorKind<std::io::Error>> {
    let ((x0, x1), (y0, y1)) = bounds(&panel.lines);
    let mut chart = ChartBuilder::on(area)
        .caption(&panel.title, ("sans-serif", 16))
        .margin(10)
        .x_label_area_size(38)
        .y_label_area_size(60)
        .build_cartesian_2d(x0..x1, y0..y1)?;
    chart
        .configure_mesh()
        .x_desc(panel.x_desc.as_str())
        .y_desc(panel.y_desc.as_str())
        .label_style(("sans-serif", 12))
        .light_line_style(RGBColor(0xee, 0xee, 0xee))
        .draw()?;
    for line in &panel.lines {
        let style = ShapeStyle::from(&line.color).stroke_width(1);
        if line.dashed {
            // The legend sample is dashed too: two short strokes.
            chart
                .draw_series(DashedLineSeries::new(
                    line.points.iter().copied(),
                    5,
                    4,
                    style,
                ))?
                .label(line.label.as_str())
                .legend(move |(x, y)| {
                    EmptyElement::at((x, y))
                        + PathElement::new(vec![(0, 0), (7, 0)], style)
                        + PathElement::new(vec![(11, 0), (18, 0)], style)
                });
        } else {
            chart
                .draw_series(LineSeries::new(line.points.iter().copied(), style))?
                .label(line.label.as_str())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], style));
        }
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .background_style(WHITE.mix(0.85))
        .border_style(RGBColor(0xbb, 0xbb, 0xbb))
        .label_font(("sans-serif", 11))
        .draw()?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn series(label: &str, adaptive: bool, n: usize) -> RunSeries {
        let t: Vec<f64> = (0..n).map(|k| k as f64 * 0.01).collect();
        let circle = |t: f64| [5.0 * (0.07 * t).sin(), 5.0 * (0.07 * t).cos(), 2.0];
        let v3 = |f: &dyn Fn(f64) -> [f64; 3]| t.iter().map(|&t| f(t)).collect::<Vec<_>>();
        RunSeries {
            label: label.into(),
            position: v3(&|t| {
                let c = circle(t);
                [c[0] + 0.1, c[1], c[2]]
            }),
            setpoint: v3(&circle),
            euler: v3(&|t| [0.01 * t.sin(), 0.0, 0.0]),
            thrust: t
                .iter()
                .map(|_| quadctl_sim::Rotors::from_array([17.2; 4]))
                .collect(),
            dist_t: v3(&|t| [t.sin(), 0.0, -19.6]),
            dist_t_hat: v3(&|t| [t.sin() + 0.1, 0.0, -19.0]),
            dist_r: v3(&|_| [0.0; 3]),
            dist_r_hat: v3(&|t| {
                [
                    if (t * 100.0) as i64 % 2 == 0 {
                        0.1
                    } else {
                        -0.1
                    },
                    0.0,
                    0.0,
                ]
            }),
            gain_t: v3(&|t| [1.0 + t, 1.0, 1.0]),
            gain_r: v3(&|_| [1.0; 3]),
            adaptive,
            t,
        }
    }

    #[test]
    fn writes_every_figure_as_svg_with_text_elements() {
        let runs = [series("MPC", false, 300), series("MPC+ASTSMDO", true, 300)];
        let files = render_all(&runs).unwrap();
        assert_eq!(files.len(), 6);
        for (f, svg) in &files {
            assert!(svg.starts_with("<svg"), "{f}");
            assert!(svg.contains("<text"), "{f}: no text elements");
            assert!(svg.contains("<polyline"), "{f}: no lines");
        }
        let fig8 = &files
            .iter()
            .find(|(f, _)| *f == "fig8_disturbances.svg")
            .unwrap()
            .1;
        assert!(fig8.contains("MPC+ASTSMDO (rotational)"));
    }

    #[test]
    fn no_adaptive_run_no_figure_9() {
        let files = render_all(&[series("MPC", false, 50)]).unwrap();
        assert_eq!(files.len(), 5);
        assert!(files.iter().all(|(f, _)| *f != "fig9_adaptive_gains.svg"));
    }

    #[test]
    fn decimation_bounds_the_count_and_keeps_the_envelope() {
        let pts: Vec<(f64, f64)> = (0..100_000)
            .map(|k| (k as f64, if k % 2 == 0 { 1.0 } else { -1.0 }))
            .collect();
        let d = decimate(pts.iter().copied());
        assert!(d.len() <= MAX_POINTS);
        assert!(d.iter().any(|p| p.1 == 1.0) && d.iter().any(|p| p.1 == -1.0));
        assert!(d.windows(2).all(|w| w[0].0 < w[1].0), "time order kept");
        let with_nan = decimate([(0.0, f64::NAN), (1.0, 2.0)].into_iter());
        assert_eq!(with_nan, vec![(1.0, 2.0)]);
    }

    #[test]
    fn bounds_are_never_empty() {
        assert_eq!(pad((2.0, 2.0)), (1.0, 3.0));
        assert_eq!(pad((f64::INFINITY, f64::NEG_INFINITY)), (0.0, 1.0));
    }
}
