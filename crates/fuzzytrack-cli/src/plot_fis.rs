//! Figures of a fuzzy rule base, as SVG (`fuzzytrack fis plot`).
//!
//! - [`variable`]: one variable's terms over its range: membership functions as curves,
//!   Sugeno constant outputs as stems at their values (singletons), Sugeno linear outputs
//!   listed in the legend (they depend on the inputs and have no shape on the output axis).
//! - [`surface`] (two inputs): an output `u(x1, x2)` sampled on a grid, drawn as a heat map
//!   with contour lines (marching squares) and a colour bar.
//! - [`lyapunov`] (two inputs): where the paper's Lyapunov condition, eq. (24),
//!
//!   ```text
//!   dV/dt = e ed + alpha ed u <= 0,   V = (e^2 + ed^2) / 2   (eq. 22)
//!   ```
//!
//!   holds and where it fails, for a PD-type rule base read as `u(e, ed)`. Eq. (24) takes the
//!   error's acceleration proportional to the controller output, `edd = alpha u`. The failing
//!   region (`> 0`) is shaded and hatched; the zero contour is drawn.
//! - [`response`] (one input): the output as a curve of the input.
//!
//! **Units.** Without [`Scaling`] the axes are the rule base's own variables (normalised,
//! unitless). With it, they are the controller's physical signals, as the fuzzy PD controller
//! uses a normalised rule base (eq. 25 and the `fuzzytrack-fis` crate docs):
//!
//! ```text
//! u = output_scale * fis(e_scale * e, ed_scale * ed),   e [rad], ed [rad/s], u [command unit]
//! ```
//!
//! so the plotted ranges are the input ranges divided by the scales. The colour map is our
//! own diverging blue-white-red map, white at `u = 0` when the surface changes sign.

use anyhow::Result;
use fuzzytrack_fis::{Fis, MembershipFunction};
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

/// The controller's scalings: `u = u * fis(e * e, ed * ed)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Scaling {
    /// Position-error scale `a_ep` [1/rad]: the rule base's first input is `e * e_rad`.
    pub e: f64,
    /// Velocity-error scale `a_ev` [s/rad]: the second input is `ed * ed_rad_s`.
    pub ed: f64,
    /// Output scale `a_u` [command unit]: the command is `u * fis`.
    pub u: f64,
}

/// The shade of the region where the Lyapunov condition fails.
const FAIL: RGBColor = RGBColor(214, 39, 40);

use crate::figure::{Area, FONT, Mark, PALETTE, err, legend_height, legend_strip};

/// A number as a person writes it: shortest round-trip form, at most 4 significant digits
/// for long fractions.
fn num(x: f64) -> String {
    if x == 0.0 {
        return "0".into();
    }
    let s = format!("{x}");
    if s.len() <= 7 {
        return s;
    }
    let short = format!("{x:.4}");
    let short = short.trim_end_matches('0').trim_end_matches('.');
    if short.parse::<f64>().ok() == Some(x) || (x.abs() >= 1e-3 && x.abs() < 1e5) {
        short.to_owned()
    } else {
        format!("{x:.3e}")
    }
}

fn list(p: &[f64]) -> String {
    let v: Vec<String> = p.iter().map(|&x| num(x)).collect();
    format!("[{}]", v.join(" "))
}

/// Our diverging colour map: `t = 0` blue, `0.5` light grey-white, `1` red (after Moreland's
/// cool-warm), piecewise linear in RGB between five anchors.
fn diverging(t: f64) -> RGBColor {
    const ANCHORS: [(f64, [f64; 3]); 5] = [
        (0.0, [59.0, 76.0, 192.0]),
        (0.25, [141.0, 176.0, 254.0]),
        (0.5, [240.0, 240.0, 240.0]),
        (0.75, [244.0, 154.0, 123.0]),
        (1.0, [180.0, 4.0, 38.0]),
    ];
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.5
    };
    let k = ANCHORS
        .windows(2)
        .position(|w| t <= w[1].0)
        .unwrap_or(ANCHORS.len() - 2);
    let (t0, c0) = ANCHORS[k];
    let (t1, c1) = ANCHORS[k + 1];
    let s = (t - t0) / (t1 - t0);
    let ch = |i: usize| (c0[i] + s * (c1[i] - c0[i])).round().clamp(0.0, 255.0) as u8;
    RGBColor(ch(0), ch(1), ch(2))
}

/// The colour scale of a surface: `[lo, hi]`, symmetric about 0 when the values change sign
/// (so white is `u = 0`).
fn color_range(values: &[f64]) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for &v in values.iter().filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() {
        return (-1.0, 1.0);
    }
    if lo < 0.0 && hi > 0.0 {
        let m = hi.max(-lo);
        (lo, hi) = (-m, m);
    }
    if hi - lo <= 1e-12 * hi.abs().max(lo.abs()).max(1.0) {
        let pad = 0.5 * hi.abs().max(1.0);
        (lo, hi) = (lo - pad, hi + pad);
    }
    (lo, hi)
}

/// A round step near `span / target`: 1, 2, 2.5 or 5 times a power of ten.
fn nice_step(span: f64, target: f64) -> f64 {
    let raw = span / target;
    let p = 10f64.powf(raw.log10().floor());
    [1.0, 2.0, 2.5, 5.0, 10.0]
        .iter()
        .map(|m| m * p)
        .find(|&s| s >= raw * 0.999)
        .unwrap_or(10.0 * p)
}

/// Contour levels at round values strictly inside `(lo, hi)`, and their spacing.
fn contour_levels(lo: f64, hi: f64) -> (Vec<f64>, f64) {
    let step = nice_step(hi - lo, 10.0);
    let mut levels = Vec::new();
    let mut k = (lo / step).floor() as i64;
    loop {
        let v = k as f64 * step;
        if v >= hi - 1e-9 * step {
            break;
        }
        if v > lo + 1e-9 * step {
            // Snap to the exact multiple so that 0 is exactly 0.
            levels.push(if v.abs() < 1e-9 * step { 0.0 } else { v });
        }
        k += 1;
    }
    (levels, step)
}

type Segment = [(f64, f64); 2];

/// Marching squares: the segments where the bilinear-free piecewise-linear interpolant of
/// `z` (nodes `z[k * nx + i]` at `(x[i], y[k])`) crosses `level`. A node counts as above
/// when `z > level`; saddles are resolved by the mean of the cell's corners.
fn contour_segments(x: &[f64], y: &[f64], z: &[f64], level: f64) -> Vec<Segment> {
    let nx = x.len();
    let mut out = Vec::new();
    for k in 0..y.len().saturating_sub(1) {
        for i in 0..nx.saturating_sub(1) {
            // Corners counter-clockwise from bottom-left.
            let p = [(i, k), (i + 1, k), (i + 1, k + 1), (i, k + 1)];
            let v = p.map(|(a, b)| z[b * nx + a]);
            let above = v.map(|w| w > level);
            if above.iter().all(|&a| a) || above.iter().all(|&a| !a) {
                continue;
            }
            let mut pts = Vec::with_capacity(4);
            for e in 0..4 {
                let (a, b) = (e, (e + 1) % 4);
                if above[a] != above[b] {
                    let t = (level - v[a]) / (v[b] - v[a]);
                    let (xa, ya) = (x[p[a].0], y[p[a].1]);
                    let (xb, yb) = (x[p[b].0], y[p[b].1]);
                    pts.push((xa + t * (xb - xa), ya + t * (yb - ya)));
                }
            }
            if pts.len() == 2 {
                out.push([pts[0], pts[1]]);
            } else if pts.len() == 4 {
                // Crossings on edges 0..3 in order. Cut corners 1 and 3 off (pairs (0,1),
                // (2,3)) when they are on the other side from the centre.
                let centre_above = v.iter().sum::<f64>() / 4.0 > level;
                if above[1] != centre_above {
                    out.push([pts[0], pts[1]]);
                    out.push([pts[2], pts[3]]);
                } else {
                    out.push([pts[3], pts[0]]);
                    out.push([pts[1], pts[2]]);
                }
            }
        }
    }
    out
}

/// Which side of the rule base a variable is on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Side {
    /// An input.
    Input,
    /// An output.
    Output,
}

/// Sample points on `[lo, hi]`: a uniform grid of `n + 1` points plus every parameter of the
/// terms that falls inside, so corners of piecewise-linear shapes are drawn exactly.
fn sample_points(lo: f64, hi: f64, n: usize, extra: impl IntoIterator<Item = f64>) -> Vec<f64> {
    let mut xs: Vec<f64> = (0..=n)
        .map(|k| lo + (hi - lo) * k as f64 / n as f64)
        .collect();
    xs.extend(extra.into_iter().filter(|p| *p > lo && *p < hi));
    xs.sort_by(f64::total_cmp);
    xs.dedup();
    xs
}

/// Whether a membership function is straight between its parameters (then its corners, and
/// points just beside them for vertical edges, draw it exactly; no sampling staircase).
fn piecewise_linear(mf: &MembershipFunction) -> bool {
    use MembershipFunction as M;
    matches!(
        mf,
        M::Triangular { .. } | M::Trapezoidal { .. } | M::LinearS { .. } | M::LinearZ { .. }
    )
}

/// The points at which to draw `mf` on `[lo, hi]`.
fn mf_points(mf: &MembershipFunction, lo: f64, hi: f64) -> Vec<(f64, f64)> {
    let xs = if piecewise_linear(mf) {
        let eps = 1e-9 * (hi - lo);
        let corners = mf.params().into_iter().flat_map(|p| [p - eps, p, p + eps]);
        sample_points(lo, hi, 1, corners)
    } else {
        sample_points(lo, hi, 400, mf.params())
    };
    xs.into_iter()
        .filter_map(|x| mf.degree(x).map(|m| (x, m)))
        .collect()
}

/// The terms of input or output `index` over the variable's range, with a legend of the
/// term names and their functions.
pub fn variable(fis: &Fis, side: Side, index: usize, scaling: Option<Scaling>) -> Result<String> {
    let def = fis.definition();
    let (name, range, terms, kind) = match side {
        Side::Input => {
            let v = &def.inputs[index];
            (&v.name, v.range, &v.terms, "input")
        }
        Side::Output => {
            let v = &def.outputs[index];
            (&v.name, v.range, &v.terms, "output")
        }
    };
    let [mut lo, mut hi] = range;
    // Sugeno constants outside the output range still get a stem.
    for t in terms {
        if let MembershipFunction::Constant { value } = t.mf {
            lo = lo.min(value);
            hi = hi.max(value);
        }
    }
    let singletons = terms.iter().any(|t| t.mf.is_sugeno_output());
    // Stems on the edges of the range would hide in the axes: pad.
    let pad = 0.05 * (hi - lo);
    let (xlo, xhi) = if singletons || lo != range[0] || hi != range[1] {
        (lo - pad, hi + pad)
    } else {
        (lo, hi)
    };
    // With scales, a second axis on top in the controller's units: `(scale, description)`.
    let physical = match (scaling, side, index) {
        (Some(s), Side::Input, 0) => Some((
            s.e,
            format!("controller's e [rad]; input '{name}' = {} × e", num(s.e)),
        )),
        (Some(s), Side::Input, 1) => Some((
            s.ed,
            format!(
                "controller's ed [rad/s]; input '{name}' = {} × ed",
                num(s.ed)
            ),
        )),
        (Some(s), Side::Output, 0) => Some((
            1.0 / s.u,
            format!("u [command unit] = {} × output '{name}'", num(s.u)),
        )),
        _ => None,
    };
    let x_desc = format!("{name} ({kind} {}, range {})", index + 1, list(&range));
    let y_desc = if singletons {
        "Sugeno singletons (drawn with height 1)"
    } else {
        "degree of membership μ"
    };

    let mut entries = Vec::new();
    for (k, t) in terms.iter().enumerate() {
        let c = PALETTE[k % PALETTE.len()];
        let mark = match t.mf {
            MembershipFunction::Constant { .. } => Mark::Stem(c),
            MembershipFunction::Linear { .. } => Mark::Dashed(c, 2),
            _ => Mark::Line(c.stroke_width(3)),
        };
        let extra = if matches!(t.mf, MembershipFunction::Linear { .. }) {
            " (depends on the inputs; not drawn)"
        } else {
            ""
        };
        entries.push((
            mark,
            format!(
                "{}: {} {}{extra}",
                t.name,
                t.mf.matlab_name(),
                list(&t.mf.params())
            ),
        ));
    }

    let width = 900;
    let lh = legend_height(&entries, width);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (width, 480 + lh)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let title = format!(
            "{} '{}' of {}: {}",
            if side == Side::Input {
                "Input"
            } else {
                "Output"
            },
            name,
            def.name,
            if singletons {
                "Sugeno output functions"
            } else {
                "membership functions"
            }
        );
        let root = root.titled(&title, (FONT, 20)).map_err(err)?;
        let (plot_area, legend_area) = root.split_vertically(480 - 30);
        let ytop = if singletons { 1.15 } else { 1.08 };
        let mut builder = ChartBuilder::on(&plot_area);
        builder
            .margin(15)
            .margin_right(30)
            .x_label_area_size(50)
            .y_label_area_size(70);
        if physical.is_some() {
            builder.top_x_label_area_size(50);
        }
        // The top axis: the same points in the controller's units, `x / scale` (a reversed
        // axis for a negative scale is not drawn; its label says the relation).
        let (sa, sb) = match physical {
            Some((k, _)) if k > 0.0 => (xlo / k, xhi / k),
            _ => (xlo, xhi),
        };
        let mut chart = builder
            .build_cartesian_2d(xlo..xhi, 0.0..ytop)
            .map_err(err)?
            .set_secondary_coord(sa..sb, 0.0..ytop);
        if let Some((k, desc)) = &physical {
            let mut axes = chart.configure_secondary_axes();
            axes.x_desc(desc.clone())
                .label_style((FONT, 14))
                .axis_desc_style((FONT, 15))
                .x_label_formatter(&|v| num(*v));
            if *k < 0.0 {
                axes.x_labels(0);
            }
            axes.draw().map_err(err)?;
        }
        chart
            .configure_mesh()
            .x_desc(x_desc)
            .y_desc(y_desc)
            .label_style((FONT, 14))
            .x_label_formatter(&|v| num(*v))
            .y_label_formatter(&|v| num(*v))
            .axis_desc_style((FONT, 15))
            .light_line_style(WHITE.mix(0.0))
            .bold_line_style(BLACK.mix(0.12))
            .draw()
            .map_err(err)?;
        for (k, t) in terms.iter().enumerate() {
            let c = PALETTE[k % PALETTE.len()];
            match &t.mf {
                MembershipFunction::Constant { value } => {
                    let v = *value;
                    chart
                        .draw_series(std::iter::once(PathElement::new(
                            vec![(v, 0.0), (v, 1.0)],
                            c.stroke_width(3),
                        )))
                        .map_err(err)?;
                    chart
                        .draw_series(std::iter::once(Circle::new((v, 1.0), 5, c.filled())))
                        .map_err(err)?;
                    chart
                        .draw_series(std::iter::once(Text::new(
                            t.name.clone(),
                            (v, 1.04),
                            TextStyle::from((FONT, 15).into_font())
                                .pos(Pos::new(HPos::Center, VPos::Bottom)),
                        )))
                        .map_err(err)?;
                }
                MembershipFunction::Linear { .. } => {}
                mf => {
                    let pts = mf_points(mf, xlo, xhi);
                    chart
                        .draw_series(LineSeries::new(pts, c.stroke_width(3)))
                        .map_err(err)?;
                }
            }
        }
        legend_strip(&legend_area, &entries)?;
        root.present().map_err(err)?;
    }
    Ok(svg)
}

/// An output sampled on a grid of the two inputs, in plotted units.
#[derive(Debug, Clone)]
pub struct Surface {
    /// Node abscissae (first input, plotted units), increasing.
    pub x: Vec<f64>,
    /// Node ordinates (second input), increasing.
    pub y: Vec<f64>,
    /// The output at the nodes: `z[k * nx + i]` at `(x[i], y[k])`, for contours.
    pub z: Vec<f64>,
    /// The output at the cell centres: `zc[k * (nx - 1) + i]`, for the heat map.
    pub zc: Vec<f64>,
    /// The system's name.
    pub system: String,
    /// Axis descriptions.
    pub x_desc: String,
    /// Ordinate description.
    pub y_desc: String,
    /// Colour-bar description.
    pub z_desc: String,
    /// Symbols of the three plotted quantities (`e`, `ed`, `u` when scaled).
    pub symbols: [String; 3],
    /// The scaling used, if any.
    pub scaling: Option<Scaling>,
}

/// Input `i`'s range in plotted units, increasing: `range / scale`.
fn plotted_range(range: [f64; 2], scale: f64) -> (f64, f64) {
    let (a, b) = (range[0] / scale, range[1] / scale);
    if a <= b { (a, b) } else { (b, a) }
}

/// Samples output `output` of a two-input system on `n x n` nodes (and the `(n-1)^2` cell
/// centres) over the inputs' ranges; with `scaling`, in physical units.
///
/// # Panics
/// If the system does not have two inputs or `n < 2`.
pub fn sample_surface(fis: &Fis, output: usize, n: usize, scaling: Option<Scaling>) -> Surface {
    assert!(fis.num_inputs() == 2 && n >= 2);
    let (se, sed, su) = scaling.map_or((1.0, 1.0, 1.0), |s| (s.e, s.ed, s.u));
    let (x0, x1) = plotted_range(fis.input_range(0), se);
    let (y0, y1) = plotted_range(fis.input_range(1), sed);
    let x: Vec<f64> = (0..n)
        .map(|i| x0 + (x1 - x0) * i as f64 / (n - 1) as f64)
        .collect();
    let y: Vec<f64> = (0..n)
        .map(|k| y0 + (y1 - y0) * k as f64 / (n - 1) as f64)
        .collect();
    let mut data = fis.make_data();
    let mut out = vec![0.0; fis.num_outputs()];
    let mut eval = |a: f64, b: f64| {
        fis.evaluate(&mut data, &[se * a, sed * b], &mut out);
        su * out[output]
    };
    let mut z = Vec::with_capacity(n * n);
    for &b in &y {
        for &a in &x {
            z.push(eval(a, b));
        }
    }
    let mut zc = Vec::with_capacity((n - 1) * (n - 1));
    for k in 0..n - 1 {
        let b = 0.5 * (y[k] + y[k + 1]);
        for i in 0..n - 1 {
            zc.push(eval(0.5 * (x[i] + x[i + 1]), b));
        }
    }
    let def = fis.definition();
    let (n1, n2, no) = (
        &def.inputs[0].name,
        &def.inputs[1].name,
        &def.outputs[output].name,
    );
    let r = |i: usize| list(&fis.input_range(i));
    let (x_desc, y_desc, z_desc, symbols) = match scaling {
        None => (
            format!("{n1} (input 1, range {})", r(0)),
            format!("{n2} (input 2, range {})", r(1)),
            format!(
                "{no} (output {}, range {})",
                output + 1,
                list(&fis.output_range(output))
            ),
            [n1.clone(), n2.clone(), no.clone()],
        ),
        Some(s) => (
            format!("e [rad]   (input '{n1}' = {} × e)", num(s.e)),
            format!("ed [rad/s]   (input '{n2}' = {} × ed)", num(s.ed)),
            format!("u [command unit] = {} × output '{no}'", num(s.u)),
            ["e".into(), "ed".into(), "u".into()],
        ),
    };
    Surface {
        x,
        y,
        z,
        zc,
        system: def.name.clone(),
        x_desc,
        y_desc,
        z_desc,
        symbols,
        scaling,
    }
}

/// Horizontal runs of equal colour in a row of cells, as `(first, last, colour)`, so the
/// SVG holds one rectangle per run rather than one per cell.
fn runs<T: PartialEq + Copy>(row: &[T]) -> Vec<(usize, usize, T)> {
    let mut out: Vec<(usize, usize, T)> = Vec::new();
    for (i, &c) in row.iter().enumerate() {
        match out.last_mut() {
            Some(last) if last.2 == c && last.1 + 1 == i => last.1 = i,
            _ => out.push((i, i, c)),
        }
    }
    out
}

/// The rectangle of cells `a..=b` of row `k`, reaching half a cell into the next run and
/// the next row (which are drawn over it), so that no hairline gap shows between
/// neighbours when a viewer scales the figure.
fn cell_rect(s: &Surface, a: usize, b: usize, k: usize) -> [(f64, f64); 2] {
    let (cx, cy) = (s.x.len() - 1, s.y.len() - 1);
    let right = if b + 1 < cx {
        0.5 * (s.x[b + 2] + s.x[b + 1])
    } else {
        s.x[cx]
    };
    let top = if k + 1 < cy {
        0.5 * (s.y[k + 2] + s.y[k + 1])
    } else {
        s.y[cy]
    };
    [(s.x[a], s.y[k]), (right, top)]
}

/// 256 colour steps: enough to look continuous, few enough to merge neighbours.
fn quantise(v: f64, lo: f64, hi: f64) -> u8 {
    (((v - lo) / (hi - lo)).clamp(0.0, 1.0) * 255.0).round() as u8
}

/// The shared chart set-up with room for the larger tick labels of these figures.
fn chart_builder<'a, 'b>(area: &'a Area<'b>) -> ChartBuilder<'a, 'b, SVGBackend<'b>> {
    let mut b = crate::figure::chart_builder(area);
    b.margin(15)
        .margin_right(20)
        .x_label_area_size(55)
        .y_label_area_size(85);
    b
}

/// The control surface: heat map, contour lines every round step (the zero level thicker)
/// and a colour bar with the contour levels marked.
pub fn surface(s: &Surface) -> Result<String> {
    let (lo, hi) = color_range(&s.zc);
    let (levels, step) = contour_levels(lo, hi);
    let sym = &s.symbols;
    let entries = vec![
        (
            Mark::Line(BLACK.mix(0.75).stroke_width(1)),
            format!("contours of {} every {}", sym[2], num(step)),
        ),
        (Mark::Line(BLACK.stroke_width(3)), format!("{} = 0", sym[2])),
    ];
    let (width, plot_h) = (960u32, 720u32);
    let lh = legend_height(&entries, 780);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (width, plot_h + lh)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let title = format!(
            "{}: control surface {}({}, {}){}",
            s.system,
            sym[2],
            sym[0],
            sym[1],
            if s.scaling.is_some() {
                ", physical units"
            } else {
                ""
            }
        );
        let root = root.titled(&title, (FONT, 20)).map_err(err)?;
        let (top, legend_area) = root.split_vertically(plot_h - 30);
        let (main, bar) = top.split_horizontally(800);
        let nx = s.x.len();
        let (x0, x1) = (s.x[0], s.x[nx - 1]);
        let (y0, y1) = (s.y[0], s.y[s.y.len() - 1]);
        let mut chart = chart_builder(&main)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(err)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc(s.x_desc.clone())
            .y_desc(s.y_desc.clone())
            .label_style((FONT, 14))
            .x_label_formatter(&|v| num(*v))
            .y_label_formatter(&|v| num(*v))
            .axis_desc_style((FONT, 15))
            .draw()
            .map_err(err)?;
        let cells = nx - 1;
        let mut rects = Vec::new();
        for k in 0..s.y.len() - 1 {
            let row: Vec<u8> = s.zc[k * cells..(k + 1) * cells]
                .iter()
                .map(|&v| quantise(v, lo, hi))
                .collect();
            for (a, b, q) in runs(&row) {
                rects.push(Rectangle::new(
                    cell_rect(s, a, b, k),
                    diverging(f64::from(q) / 255.0).filled(),
                ));
            }
        }
        chart.draw_series(rects).map_err(err)?;
        for &level in &levels {
            let style = if level == 0.0 {
                BLACK.stroke_width(3)
            } else {
                BLACK.mix(0.75).stroke_width(1)
            };
            let segs = contour_segments(&s.x, &s.y, &s.z, level);
            chart
                .draw_series(
                    segs.into_iter()
                        .map(|g| PathElement::new(g.to_vec(), style)),
                )
                .map_err(err)?;
        }
        // Frame on top of the cells.
        chart
            .plotting_area()
            .draw(&Rectangle::new([(x0, y0), (x1, y1)], BLACK.stroke_width(1)))
            .map_err(err)?;

        // Colour bar, aligned with the plotting area (same top margin and bottom label area).
        let mut cb = ChartBuilder::on(&bar);
        cb.margin_top(15)
            .margin_bottom(15 + 55)
            .margin_left(10)
            .margin_right(10)
            .right_y_label_area_size(95);
        let mut cbar = cb.build_cartesian_2d(0.0..1.0, lo..hi).map_err(err)?;
        cbar.configure_mesh()
            .disable_mesh()
            .disable_x_axis()
            .y_desc(s.z_desc.clone())
            .y_label_formatter(&|v| num(*v))
            .label_style((FONT, 14))
            .axis_desc_style((FONT, 15))
            .draw()
            .map_err(err)?;
        let strips = 200;
        cbar.draw_series((0..strips).map(|k| {
            let a = lo + (hi - lo) * k as f64 / strips as f64;
            let b = lo + (hi - lo) * (k + 1) as f64 / strips as f64;
            let c = diverging((0.5 * (a + b) - lo) / (hi - lo));
            Rectangle::new([(0.0, a), (1.0, b)], c.filled())
        }))
        .map_err(err)?;
        cbar.draw_series(levels.iter().map(|&l| {
            let w = if l == 0.0 { 3 } else { 1 };
            PathElement::new(vec![(0.0, l), (1.0, l)], BLACK.stroke_width(w))
        }))
        .map_err(err)?;
        cbar.plotting_area()
            .draw(&Rectangle::new(
                [(0.0, lo), (1.0, hi)],
                BLACK.stroke_width(1),
            ))
            .map_err(err)?;
        legend_strip(&legend_area, &entries)?;
        root.present().map_err(err)?;
    }
    Ok(svg)
}

/// Where the Lyapunov condition holds, from [`lyapunov`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LyapunovSummary {
    /// Fraction of the plotted plane (of the grid cells) where `e ed + alpha ed u > 0`.
    pub fails_fraction: f64,
}

/// Diagonal hatching clipped to the cells where `fails` is set: lines at 45° in the plot's
/// own proportions, sampled finely and cut where they leave the region.
fn hatch(s: &Surface, fails: &[bool]) -> Vec<Segment> {
    let cx = s.x.len() - 1;
    let cy = s.y.len() - 1;
    let (x0, x1) = (s.x[0], s.x[cx]);
    let (y0, y1) = (s.y[0], s.y[cy]);
    let samples = 8 * cx.max(cy);
    let spacing: f64 = 1.0 / 45.0;
    let inside = |u: f64, v: f64| {
        let i = ((u * cx as f64) as usize).min(cx - 1);
        let k = ((v * cy as f64) as usize).min(cy - 1);
        fails[k * cx + i]
    };
    let to_xy = |u: f64, v: f64| (x0 + u * (x1 - x0), y0 + v * (y1 - y0));
    let mut out = Vec::new();
    let mut c = -1.0 + spacing / 2.0;
    while c < 1.0 {
        // The line v = u + c inside the unit square.
        let (ua, ub) = ((-c).max(0.0), (1.0 - c).min(1.0));
        let mut start: Option<f64> = None;
        let mut last = ua;
        for j in 0..=samples {
            let u = ua + (ub - ua) * j as f64 / samples as f64;
            let inn = inside(u, (u + c).clamp(0.0, 1.0));
            match (inn, start) {
                (true, None) => start = Some(u),
                (false, Some(u0)) => {
                    out.push([to_xy(u0, u0 + c), to_xy(last, last + c)]);
                    start = None;
                }
                _ => {}
            }
            last = u;
        }
        if let Some(u0) = start {
            out.push([to_xy(u0, u0 + c), to_xy(ub, ub + c)]);
        }
        c += spacing;
    }
    out
}

/// The Lyapunov map of eq. (24): `L = e ed + alpha ed u` on the surface's grid, the region
/// `L > 0` (the condition fails) shaded and hatched, the zero contour of `L` and the
/// switching line `u = 0`.
pub fn lyapunov(s: &Surface, alpha: f64) -> Result<(String, LyapunovSummary)> {
    let nx = s.x.len();
    let cells = nx - 1;
    let ny = s.y.len();
    // L at the nodes (contour) and at the cell centres (region).
    let mut l_nodes = Vec::with_capacity(nx * ny);
    for k in 0..ny {
        for i in 0..nx {
            let (e, ed, u) = (s.x[i], s.y[k], s.z[k * nx + i]);
            l_nodes.push(e * ed + alpha * ed * u);
        }
    }
    let mut fails = Vec::with_capacity(cells * (ny - 1));
    for k in 0..ny - 1 {
        let ed = 0.5 * (s.y[k] + s.y[k + 1]);
        for i in 0..cells {
            let e = 0.5 * (s.x[i] + s.x[i + 1]);
            let u = s.zc[k * cells + i];
            fails.push(e * ed + alpha * ed * u > 0.0);
        }
    }
    let fails_fraction = fails.iter().filter(|&&f| f).count() as f64 / fails.len() as f64;
    let sym = &s.symbols;
    let expr = format!("{e}·{ed} + α·{ed}·{u}", e = sym[0], ed = sym[1], u = sym[2]);
    // FAIL at 28 % over white, opaque so that overlapping cells do not darken.
    let fail_fill = RGBColor(244, 195, 195).mix(1.0);
    let entries = vec![
        (
            Mark::Fill(fail_fill, Some(FAIL)),
            format!(
                "fails: {expr} > 0 ({:.1} % of the plane shown)",
                100.0 * fails_fraction
            ),
        ),
        (
            Mark::Fill(WHITE.mix(1.0), None),
            format!("holds: {expr} ≤ 0"),
        ),
        (Mark::Line(BLACK.stroke_width(3)), format!("{expr} = 0")),
        (
            Mark::Dashed(RGBColor(31, 119, 180), 2),
            format!("{} = 0 (switching line)", sym[2]),
        ),
    ];
    let (width, plot_h) = (900u32, 720u32);
    let lh = legend_height(&entries, width);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (width, plot_h + lh)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let title = format!(
            "{}: Lyapunov condition, eq. (24): dV/dt = {expr} ≤ 0, α = {}",
            s.system,
            num(alpha)
        );
        let root = root.titled(&title, (FONT, 20)).map_err(err)?;
        let (main, legend_area) = root.split_vertically(plot_h - 30);
        let (x0, x1) = (s.x[0], s.x[cells]);
        let (y0, y1) = (s.y[0], s.y[ny - 1]);
        let mut chart = chart_builder(&main)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc(s.x_desc.clone())
            .y_desc(s.y_desc.clone())
            .label_style((FONT, 14))
            .x_label_formatter(&|v| num(*v))
            .y_label_formatter(&|v| num(*v))
            .axis_desc_style((FONT, 15))
            .light_line_style(WHITE.mix(0.0))
            .bold_line_style(BLACK.mix(0.1))
            .draw()
            .map_err(err)?;
        let mut rects = Vec::new();
        for k in 0..ny - 1 {
            for (a, b, f) in runs(&fails[k * cells..(k + 1) * cells]) {
                if f {
                    rects.push(Rectangle::new(cell_rect(s, a, b, k), fail_fill.filled()));
                }
            }
        }
        chart.draw_series(rects).map_err(err)?;
        chart
            .draw_series(
                hatch(s, &fails)
                    .into_iter()
                    .map(|g| PathElement::new(g.to_vec(), FAIL.mix(0.8).stroke_width(1))),
            )
            .map_err(err)?;
        let blue = RGBColor(31, 119, 180);
        for g in contour_segments(&s.x, &s.y, &s.z, 0.0) {
            chart
                .draw_series(DashedLineSeries::new(
                    g.to_vec(),
                    6,
                    4,
                    blue.stroke_width(2),
                ))
                .map_err(err)?;
        }
        chart
            .draw_series(
                contour_segments(&s.x, &s.y, &l_nodes, 0.0)
                    .into_iter()
                    .map(|g| PathElement::new(g.to_vec(), BLACK.stroke_width(3))),
            )
            .map_err(err)?;
        chart
            .plotting_area()
            .draw(&Rectangle::new([(x0, y0), (x1, y1)], BLACK.stroke_width(1)))
            .map_err(err)?;
        legend_strip(&legend_area, &entries)?;
        root.present().map_err(err)?;
    }
    Ok((svg, LyapunovSummary { fails_fraction }))
}

/// A one-input system's output `output` as a curve of its input.
pub fn response(fis: &Fis, output: usize) -> Result<String> {
    let def = fis.definition();
    let [lo, hi] = fis.input_range(0);
    let mut data = fis.make_data();
    let mut out = vec![0.0; fis.num_outputs()];
    let params = def.inputs[0].terms.iter().flat_map(|t| t.mf.params());
    let xs = sample_points(lo, hi, 600, params);
    let pts: Vec<(f64, f64)> = xs
        .iter()
        .map(|&x| {
            fis.evaluate(&mut data, &[x], &mut out);
            (x, out[output])
        })
        .collect();
    let (mut ylo, mut yhi) = (f64::INFINITY, f64::NEG_INFINITY);
    for &(_, y) in &pts {
        ylo = ylo.min(y);
        yhi = yhi.max(y);
    }
    let [olo, ohi] = fis.output_range(output);
    ylo = ylo.min(olo);
    yhi = yhi.max(ohi);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (900, 520)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let title = format!(
            "{}: {} as a function of {}",
            def.name, def.outputs[output].name, def.inputs[0].name
        );
        let root = root.titled(&title, (FONT, 20)).map_err(err)?;
        let mut chart = chart_builder(&root)
            .build_cartesian_2d(lo..hi, ylo..yhi)
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc(format!(
                "{} (input 1, range {})",
                def.inputs[0].name,
                list(&[lo, hi])
            ))
            .y_desc(format!(
                "{} (output {}, range {})",
                def.outputs[output].name,
                output + 1,
                list(&[olo, ohi])
            ))
            .label_style((FONT, 14))
            .x_label_formatter(&|v| num(*v))
            .y_label_formatter(&|v| num(*v))
            .axis_desc_style((FONT, 15))
            .light_line_style(WHITE.mix(0.0))
            .bold_line_style(BLACK.mix(0.12))
            .draw()
            .map_err(err)?;
        chart
            .draw_series(LineSeries::new(pts, PALETTE[0].stroke_width(3)))
            .map_err(err)?;
        root.present().map_err(err)?;
    }
    Ok(svg)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn contour_of_a_plane_is_the_line_where_it_crosses() {
        // z = x - y: the zero contour is the diagonal.
        let x: Vec<f64> = (0..11).map(|i| f64::from(i) / 10.0).collect();
        let y = x.clone();
        let z: Vec<f64> = y
            .iter()
            .flat_map(|&b| x.iter().map(move |&a| a - b + 0.05))
            .collect();
        let segs = contour_segments(&x, &y, &z, 0.0);
        assert!(!segs.is_empty());
        for s in segs {
            for (a, b) in s {
                assert!(
                    (a - b + 0.05).abs() < 1e-12,
                    "({a}, {b}) is not on the line"
                );
            }
        }
    }

    #[test]
    fn levels_are_round_and_include_zero() {
        let (levels, step) = contour_levels(-2.0, 2.0);
        assert_eq!(step, 0.5);
        assert!(levels.contains(&0.0));
        assert_eq!(levels.len(), 7);
    }

    #[test]
    fn colour_map_ends_and_middle() {
        assert_eq!(diverging(0.0), RGBColor(59, 76, 192));
        assert_eq!(diverging(0.5), RGBColor(240, 240, 240));
        assert_eq!(diverging(1.0), RGBColor(180, 4, 38));
    }

    #[test]
    fn runs_merge_equal_neighbours() {
        assert_eq!(
            runs(&[1, 1, 2, 2, 2, 1]),
            vec![(0, 1, 1), (2, 4, 2), (5, 5, 1)]
        );
    }
}
