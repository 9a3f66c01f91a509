//! The figures of a tune, as SVG:
//!
//! - `convergence.svg`: the best feasible objective after each evaluation, one line per
//!   controller (log scale), so that equal budgets can be compared at a glance;
//! - `convergence-NAME.svg`: one controller: every feasible evaluation as a dot, the best so
//!   far as a line, and the count of infeasible and diverged evaluations in the caption.

use anyhow::Result;
use fuzzytrack::tune::Status;
use fuzzytrack::tune::search::{Record, best_so_far};
use plotters::prelude::*;

use crate::figure::{color, draw_legend, err, log_axis, log_label};

fn log_range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, 0.0f64);
    for v in values.filter(|v| v.is_finite() && *v > 0.0) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() {
        return (1e-3, 1.0);
    }
    if hi <= lo * 1.01 {
        hi = lo * 10.0;
    }
    (lo / 1.3, hi * 1.3)
}

/// The best feasible objective against evaluations, one line per controller.
pub fn convergence(runs: &[(&str, &[Record])], objective: &str, title: &str) -> Result<String> {
    let curves: Vec<Vec<f64>> = runs.iter().map(|(_, r)| best_so_far(r)).collect();
    let budget = runs.iter().map(|(_, r)| r.len()).max().unwrap_or(1).max(2);
    let (lo, hi) = log_range(curves.iter().flatten().copied());
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (900, 540)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 20))
            .margin(15)
            .x_label_area_size(45)
            .y_label_area_size(90)
            .build_cartesian_2d(1f64..budget as f64, log_axis(lo, hi))
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc("evaluations")
            .x_label_formatter(&|v| format!("{v:.0}"))
            .y_desc(format!("best feasible {objective}"))
            .y_label_formatter(&|v| log_label(*v))
            .draw()
            .map_err(err)?;
        for (i, ((name, _), curve)) in runs.iter().zip(&curves).enumerate() {
            let c = color(i);
            let pts: Vec<(f64, f64)> = curve
                .iter()
                .enumerate()
                .filter(|(_, y)| y.is_finite())
                .map(|(k, y)| ((k + 1) as f64, *y))
                .collect();
            chart
                .draw_series(LineSeries::new(pts, c.stroke_width(2)))
                .map_err(err)?
                .label(*name)
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2))
                });
        }
        draw_legend(&mut chart, SeriesLabelPosition::UpperRight)?;
        root.present().map_err(err)?;
    }
    Ok(svg)
}

/// One controller: every feasible evaluation and the best so far.
pub fn convergence_one(
    name: &str,
    index: usize,
    records: &[Record],
    objective: &str,
    title: &str,
) -> Result<String> {
    let curve = best_so_far(records);
    let feasible: Vec<(f64, f64)> = records
        .iter()
        .filter(|r| r.eval.status == Status::Feasible && r.eval.objective > 0.0)
        .map(|r| ((r.index + 1) as f64, r.eval.objective))
        .collect();
    let count = |s: Status| records.iter().filter(|r| r.eval.status == s).count();
    let budget = records.len().max(2);
    let (lo, hi) = log_range(feasible.iter().map(|p| p.1));
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (900, 540)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let mut chart = ChartBuilder::on(&root)
            .caption(
                format!(
                    "{title}: {} feasible, {} infeasible, {} diverged, {} invalid",
                    feasible.len(),
                    count(Status::Infeasible),
                    count(Status::Diverged),
                    count(Status::Invalid)
                ),
                ("sans-serif", 18),
            )
            .margin(15)
            .x_label_area_size(45)
            .y_label_area_size(90)
            .build_cartesian_2d(1f64..budget as f64, log_axis(lo, hi))
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc("evaluations")
            .x_label_formatter(&|v| format!("{v:.0}"))
            .y_desc(objective.to_owned())
            .y_label_formatter(&|v| log_label(*v))
            .draw()
            .map_err(err)?;
        let c = color(index);
        chart
            .draw_series(
                feasible
                    .iter()
                    .map(|p| Circle::new(*p, 2, c.mix(0.45).filled())),
            )
            .map_err(err)?
            .label(format!("{name}: feasible evaluations"))
            .legend(move |(x, y)| Circle::new((x + 10, y), 3, c.mix(0.45).filled()));
        let pts: Vec<(f64, f64)> = curve
            .iter()
            .enumerate()
            .filter(|(_, y)| y.is_finite())
            .map(|(k, y)| ((k + 1) as f64, *y))
            .collect();
        chart
            .draw_series(LineSeries::new(pts, BLACK.stroke_width(2)))
            .map_err(err)?
            .label("best so far")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK.stroke_width(2)));
        draw_legend(&mut chart, SeriesLabelPosition::UpperRight)?;
        root.present().map_err(err)?;
    }
    Ok(svg)
}
