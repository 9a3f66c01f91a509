//! The figures of a robustness study, as SVG. A colour is a controller in every one of them;
//! the legend sits in a strip under the plots.
//!
//! - `box-rms.svg`, `box-emax.svg`: one panel per joint, one box per controller over the runs
//!   that completed: the box spans the 25th to 75th percentiles, the bar inside is the median,
//!   the whiskers reach the 5th and 95th percentiles and a dot marks the worst run; log scale;
//! - `sensitivity-NAME.svg`: the median RMS error against one parameter, one panel per joint:
//!   a line per controller over a numeric parameter (grid points, or equally filled bins of the
//!   drawn values for random and Latin hypercube studies), a dot per controller and category
//!   over a categorical one (`choice`, such as the reference trajectory), the categories side
//!   by side and nothing joining them.

use anyhow::Result;
use fuzzytrack::study::results::Layout;
use fuzzytrack::study::stats::percentile;
use fuzzytrack::study::summary::{Record, Sensitivity};
use plotters::prelude::*;

use crate::figure::{
    Mark, category_label, chart_builder, color, err, log_axis, log_label, stacked,
};

/// Log-axis range covering the positive finite values, with a margin.
fn log_range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, 0.0f64);
    for v in values.filter(|v| v.is_finite() && *v > 0.0) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() {
        return (1e-3, 1.0);
    }
    if hi <= lo {
        hi = lo * 10.0;
    }
    (lo / 1.5, hi * 1.5)
}

fn controller_entries(names: &[String], mark: impl Fn(RGBColor) -> Mark) -> Vec<(Mark, String)> {
    names
        .iter()
        .enumerate()
        .map(|(c, n)| (mark(color(c)), n.clone()))
        .collect()
}

/// Box plot of one measure (in degrees) per controller, one panel per joint.
pub fn boxes(
    records: &[Record],
    layout: &Layout,
    value: fn(&Record, usize) -> f64,
    title: &str,
) -> Result<String> {
    let nc = layout.controllers.len();
    let dof = layout.dof;
    // stats[c][j] = (p5, p25, median, p75, p95, max)
    let mut stats = vec![vec![[f64::NAN; 6]; dof]; nc];
    for (c, row) in stats.iter_mut().enumerate() {
        for (j, cell) in row.iter_mut().enumerate() {
            let mut xs: Vec<f64> = records
                .iter()
                .filter(|r| r.controller == c && r.completed)
                .map(|r| value(r, j).to_degrees())
                .filter(|x| x.is_finite())
                .collect();
            xs.sort_by(f64::total_cmp);
            if !xs.is_empty() {
                *cell = [
                    percentile(&xs, 0.05),
                    percentile(&xs, 0.25),
                    percentile(&xs, 0.5),
                    percentile(&xs, 0.75),
                    percentile(&xs, 0.95),
                    xs[xs.len() - 1],
                ];
            }
        }
    }
    let (lo, hi) = log_range(stats.iter().flatten().flat_map(|s| s.iter().copied()));
    let names = layout.controllers.clone();
    let mut entries = controller_entries(&names, |c| Mark::Fill(c.mix(0.35), None));
    entries.push((
        Mark::Dot(RGBColor(60, 60, 60)),
        "box 25-75 %, bar median, whiskers 5-95 %, dot worst run".to_owned(),
    ));
    stacked(900, 420, dof, title, &entries, |panels| {
        for (j, panel) in panels.iter().enumerate().take(dof) {
            let mut chart = chart_builder(panel)
                .caption(format!("joint {}", j + 1), ("sans-serif", 16))
                .build_cartesian_2d(-0.5f64..nc as f64 - 0.5, log_axis(lo, hi))
                .map_err(err)?;
            chart
                .configure_mesh()
                .disable_x_mesh()
                .x_labels(nc)
                .x_label_formatter(&|x| category_label(&names, *x))
                .y_label_formatter(&|y| log_label(*y))
                .x_desc("controller")
                .y_desc("error [deg], log scale")
                .draw()
                .map_err(err)?;
            for (c, row) in stats.iter().enumerate() {
                let s = row[j];
                if !(s[2].is_finite() && s[0] > 0.0) {
                    continue;
                }
                draw_box(&mut chart, c as f64, 0.25, s, color(c))?;
            }
        }
        Ok(())
    })
}

/// One box at `x` of half-width `half` with the statistics `s` of [`boxes`].
fn draw_box<DB: DrawingBackend, CT: CoordTranslate<From = (f64, f64)>>(
    chart: &mut ChartContext<'_, DB, CT>,
    x: f64,
    half: f64,
    s: [f64; 6],
    col: RGBColor,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    chart
        .draw_series(std::iter::once(Rectangle::new(
            [(x - half, s[1]), (x + half, s[3])],
            col.mix(0.35).filled(),
        )))
        .map_err(err)?;
    let lines = [
        vec![
            (x - half, s[1]),
            (x + half, s[1]),
            (x + half, s[3]),
            (x - half, s[3]),
            (x - half, s[1]),
        ],
        vec![(x - half, s[2]), (x + half, s[2])],
        vec![(x, s[0]), (x, s[1])],
        vec![(x, s[3]), (x, s[4])],
        vec![(x - half / 2.0, s[0]), (x + half / 2.0, s[0])],
        vec![(x - half / 2.0, s[4]), (x + half / 2.0, s[4])],
    ];
    for l in lines {
        chart
            .draw_series(std::iter::once(PathElement::new(l, col.stroke_width(2))))
            .map_err(err)?;
    }
    chart
        .draw_series(std::iter::once(Circle::new((x, s[5]), 3, col.filled())))
        .map_err(err)?;
    Ok(())
}

/// Sensitivity: median RMS error [deg] against one parameter.
pub fn sensitivity(s: &Sensitivity, dof: usize) -> Result<String> {
    let numeric = s.points.iter().all(|p| p.x.is_some());
    let xs: Vec<f64> = s
        .points
        .iter()
        .enumerate()
        .map(|(i, p)| {
            if numeric {
                p.x.unwrap_or(0.0)
            } else {
                i as f64
            }
        })
        .collect();
    let (x0, x1) = if numeric {
        match (xs.first(), xs.last()) {
            (Some(a), Some(b)) if b > a => {
                let pad = (b - a) * 0.05;
                (a - pad, b + pad)
            }
            (Some(a), _) => (a - 0.5, a + 0.5),
            _ => (0.0, 1.0),
        }
    } else {
        (-0.5, s.points.len().max(1) as f64 - 0.5)
    };
    let (lo, hi) = log_range(s.points.iter().flat_map(|p| {
        p.controllers
            .iter()
            .flat_map(|c| c.median_rms_rad.iter().map(|v| v.to_degrees()))
    }));
    let labels: Vec<String> = s.points.iter().map(|p| p.value.clone()).collect();
    let names: Vec<String> = s
        .points
        .first()
        .map(|p| p.controllers.iter().map(|c| c.name.clone()).collect())
        .unwrap_or_default();
    let entries = if numeric {
        controller_entries(&names, |c| Mark::Line(c.stroke_width(2)))
    } else {
        controller_entries(&names, Mark::Dot)
    };
    let title = format!(
        "Median RMS error against {}{}",
        s.param,
        if s.kind == "bins" {
            " (bins of the drawn values)"
        } else {
            ""
        }
    );
    let nc = names.len().max(1);
    stacked(900, 300, dof, &title, &entries, |panels| {
        for (j, panel) in panels.iter().enumerate().take(dof) {
            let mut chart = chart_builder(panel)
                .caption(format!("joint {}", j + 1), ("sans-serif", 16))
                .build_cartesian_2d(x0..x1, log_axis(lo, hi))
                .map_err(err)?;
            let mut mesh = chart.configure_mesh();
            mesh.x_desc(s.param.as_str())
                .y_desc("median RMS [deg]")
                .y_label_formatter(&|y| log_label(*y));
            let fmt = |x: &f64| category_label(&labels, *x);
            if !numeric {
                mesh.disable_x_mesh()
                    .x_labels(labels.len())
                    .x_label_formatter(&fmt);
            }
            mesh.draw().map_err(err)?;
            for (c, _) in names.iter().enumerate() {
                let col = color(c);
                // Categories: the controllers side by side within each category.
                let offset = if numeric {
                    0.0
                } else {
                    0.5 * (c as f64 - (nc as f64 - 1.0) / 2.0) / nc as f64
                };
                let pts: Vec<(f64, f64)> = s
                    .points
                    .iter()
                    .zip(&xs)
                    .filter_map(|(p, &x)| {
                        let v = p.controllers.get(c)?.median_rms_rad.get(j)?.to_degrees();
                        (v.is_finite() && v > 0.0).then_some((x + offset, v))
                    })
                    .collect();
                if numeric {
                    chart
                        .draw_series(LineSeries::new(pts.clone(), col.stroke_width(2)))
                        .map_err(err)?;
                }
                chart
                    .draw_series(pts.iter().map(|&p| Circle::new(p, 4, col.filled())))
                    .map_err(err)?;
            }
        }
        Ok(())
    })
}
