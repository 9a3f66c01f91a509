//! The figures of a run, as SVG: the paper's Figs. 6-12 and the commands behind them.
//!
//! - `tracking-NAME.svg` (Figs. 6-9): desired and actual angle of each joint, and the tracking
//!   errors, for one controller;
//! - `command-NAME.svg`: the command each joint's DAC outputs, with the DAC limits, for one
//!   controller; each panel says how often the command sat at the limit and how much it
//!   chattered (total variation) over the metric window;
//! - `sliding-surfaces.svg` (Fig. 10): the sliding surfaces `s` of every controller that has
//!   one (the SMC), with its boundary layer `±phi` as a band;
//! - `rms.svg`, `emax.svg` (Figs. 11, 12): grouped bars of RMS and maximum error per
//!   controller and joint, on a log axis with the value on each bar (the CTC's errors are 40
//!   times below the others').
//!
//! Colour is the joint; black is the reference; grey marks the limits, the bands and the part
//! of the run before the metric window, which the measures leave out. Legends sit in a strip
//! under the plots. Long series are thinned to a min-max envelope per pixel column, so
//! chattering stays visible while the files stay small.

use anyhow::Result;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::figure::{
    Area, FONT, Mark, SHADE, category_label, chart_builder, color, err, log_axis, log_label,
    number, stacked,
};
use crate::report::RunResult;
use crate::trace::{COLUMNS, Drawn, Envelope, Trace};

pub(crate) type TimeChart<'a, 'b> =
    ChartContext<'a, SVGBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// At most `2 * buckets` points tracing the min-max envelope of `(x, y)` (what
/// [`crate::trace::Envelope`] builds sample by sample).
pub(crate) fn envelope(x: &[f64], y: &[f64], buckets: usize) -> Vec<(f64, f64)> {
    let n = x.len().min(y.len());
    if n <= 2 * buckets {
        return x.iter().zip(y).map(|(&a, &b)| (a, b)).collect();
    }
    let per = n.div_ceil(buckets);
    let mut out = Vec::with_capacity(2 * buckets + 2);
    for start in (0..n).step_by(per) {
        let end = (start + per).min(n);
        let (mut lo, mut hi) = (start, start);
        for j in start..end {
            if y[j] < y[lo] {
                lo = j;
            }
            if y[j] > y[hi] {
                hi = j;
            }
        }
        let (a, b) = if lo <= hi { (lo, hi) } else { (hi, lo) };
        out.push((x[a], y[a]));
        if b != a {
            out.push((x[b], y[b]));
        }
    }
    out
}

/// The smallest and largest finite value of the series (`+inf`, `-inf` when there is none).
fn extremes<'a>(series: impl IntoIterator<Item = &'a [f64]>) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for s in series {
        for &v in s {
            if v.is_finite() {
                lo = lo.min(v);
                hi = hi.max(v);
            }
        }
    }
    (lo, hi)
}

/// The y range of a chart of the series: their finite values, with a margin.
pub(crate) fn range_of<'a>(series: impl IntoIterator<Item = &'a [f64]>) -> (f64, f64) {
    padded(extremes(series))
}

/// The y range of a chart of series of finite extremes `ranges` ([`Envelope::range`]): their
/// union, with a margin.
fn range_union(ranges: impl IntoIterator<Item = (f64, f64)>) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for (a, b) in ranges {
        lo = lo.min(a);
        hi = hi.max(b);
    }
    padded((lo, hi))
}

/// Finite extremes `(lo, hi)` with a margin of 8 % (`-1..1` when there are none).
fn padded((lo, hi): (f64, f64)) -> (f64, f64) {
    if !lo.is_finite() {
        return (-1.0, 1.0);
    }
    let pad = ((hi - lo) * 0.08).max(1e-9 * hi.abs().max(1.0)).max(1e-12);
    (lo - pad, hi + pad)
}

/// A time chart on `area` with a caption and axis names.
pub(crate) fn time_chart<'a, 'b>(
    area: &'a Area<'b>,
    caption: &str,
    t_end: f64,
    (lo, hi): (f64, f64),
    y_desc: &str,
) -> Result<TimeChart<'a, 'b>> {
    let mut chart = chart_builder(area)
        .caption(caption, (FONT, 16))
        .build_cartesian_2d(0.0..t_end, lo..hi)
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc("time [s]")
        .y_desc(y_desc)
        .draw()
        .map_err(err)?;
    Ok(chart)
}

/// Shades the part of the run before the metric window (`t < start`), which the measures
/// leave out, and marks its start with a dashed line.
fn mark_window(chart: &mut TimeChart<'_, '_>, start: f64, (lo, hi): (f64, f64)) -> Result<()> {
    if start <= 0.0 {
        return Ok(());
    }
    chart
        .draw_series(std::iter::once(Rectangle::new(
            [(0.0, lo), (start, hi)],
            SHADE.mix(0.15).filled(),
        )))
        .map_err(err)?;
    chart
        .draw_series(DashedLineSeries::new(
            [(start, lo), (start, hi)],
            6,
            4,
            SHADE.stroke_width(1),
        ))
        .map_err(err)?;
    Ok(())
}

/// The legend entry of [`mark_window`].
fn window_entry(start: f64) -> (Mark, String) {
    (
        Mark::Fill(SHADE.mix(0.15), None),
        format!("t < {start} s: before the metric window, not in the measures"),
    )
}

/// A time series as a 2-pixel line of colour `c`, thinned to the min-max envelope of
/// [`COLUMNS`] columns.
pub(crate) fn draw_line(
    chart: &mut TimeChart<'_, '_>,
    t: &[f64],
    y: &[f64],
    c: RGBColor,
) -> Result<()> {
    chart
        .draw_series(LineSeries::new(envelope(t, y, COLUMNS), c.stroke_width(2)))
        .map_err(err)?;
    Ok(())
}

/// The envelope of a series ([`Envelope::points`]) as a 2-pixel line of colour `c`.
fn draw_envelope(chart: &mut TimeChart<'_, '_>, series: &Envelope, c: RGBColor) -> Result<()> {
    chart
        .draw_series(LineSeries::new(series.points(), c.stroke_width(2)))
        .map_err(err)?;
    Ok(())
}

/// The panel letter of panel `i`: `(a)`, `(b)`, ...
pub(crate) fn letter(i: usize) -> char {
    char::from(b'a' + (i % 26) as u8)
}

fn joint_entries(n: usize, what: &str) -> Vec<(Mark, String)> {
    (0..n)
        .map(|i| {
            (
                Mark::Line(color(i).stroke_width(2)),
                format!("{what} joint {}", i + 1),
            )
        })
        .collect()
}

/// Figs. 6-9 for one controller, from its run's `trace`: one panel per joint (desired vs
/// actual, degrees) and one of the tracking errors (radians). `window_start` [s] is the start
/// of the metric window.
pub fn tracking(
    run: &RunResult,
    trace: &Trace,
    scenario_name: &str,
    window_start: f64,
) -> Result<String> {
    let n = trace.dof();
    let t_end = trace.t_end();
    let mut entries = vec![(
        Mark::Line(BLACK.stroke_width(2)),
        "desired q_ref".to_owned(),
    )];
    entries.extend(joint_entries(n, "actual q, error e,"));
    entries.push(window_entry(window_start));
    let title = format!(
        "{}: desired and actual trajectories and tracking errors ({scenario_name})",
        run.name
    );
    stacked(900, 260, n + 1, &title, &entries, |panels| {
        for (i, panel) in panels.iter().take(n).enumerate() {
            let q_ref = trace.series(Drawn::QRefDeg, i);
            let q = trace.series(Drawn::QDeg, i);
            let range = range_union([q_ref.range(), q.range()]);
            let caption = format!("({}) joint {}", letter(i), i + 1);
            let mut chart = time_chart(panel, &caption, t_end, range, "angle [deg]")?;
            mark_window(&mut chart, window_start, range)?;
            draw_envelope(&mut chart, q_ref, BLACK)?;
            draw_envelope(&mut chart, q, color(i))?;
        }
        let range = range_union((0..n).map(|i| trace.series(Drawn::E, i).range()));
        let caption = format!("({}) tracking errors e = q_ref - q", letter(n));
        let mut chart = time_chart(&panels[n], &caption, t_end, range, "error [rad]")?;
        mark_window(&mut chart, window_start, range)?;
        for i in 0..n {
            draw_envelope(&mut chart, trace.series(Drawn::E, i), color(i))?;
        }
        Ok(())
    })
}

/// Length of the zoom of [`command`] [s]: fifty control periods of the paper's rig.
const ZOOM: f64 = 0.05;

/// The window of the zoom of [`command`]: [`ZOOM`] seconds in the middle of the metric window
/// of a run whose time axis ends at `t_end` [s].
pub(crate) fn zoom_window(window_start: f64, t_end: f64) -> (f64, f64) {
    let z0 = (window_start + 0.5 * (t_end - window_start) - 0.5 * ZOOM).max(0.0);
    (z0, (z0 + ZOOM).min(t_end))
}

/// The commands of one controller: per joint, the DAC output (what the drive receives) with
/// the DAC limits over the whole run, and a zoom on 50 ms in the middle of the metric window
/// where a relay's switching can be seen; the caption gives the share of samples in the
/// metric window whose requested command reached the limit, and the command's total
/// variation there. Drawn from the run's `trace`.
pub fn command(
    run: &RunResult,
    trace: &Trace,
    scenario_name: &str,
    window_start: f64,
    limits: &[Option<f64>],
    unit: &str,
) -> Result<String> {
    let n = trace.dof();
    let t_end = trace.t_end();
    let ((z0, z1), zoom_t, zoom_u, after_zoom) = trace.zoom();
    let mut entries = joint_entries(n, "DAC output u,");
    if limits.iter().any(Option::is_some) {
        entries.push((Mark::Dashed(BLACK, 2), "DAC limit".to_owned()));
    }
    entries.push(window_entry(window_start));
    let title = format!(
        "{}: commands sent to the drives ({scenario_name})",
        run.name
    );
    stacked(900, 260, n, &title, &entries, |panels| {
        for (i, panel) in panels.iter().enumerate().take(n) {
            let (whole, zoom) = panel.split_horizontally(610);
            let u = trace.series(Drawn::Dac, i);
            let limit = limits.get(i).copied().flatten();
            let bounds = limit.map(|l| [-l, l]);
            let range = range_union(
                std::iter::once(u.range()).chain(bounds.as_ref().map(|b| extremes([b.as_slice()]))),
            );
            let c = &run.metrics[i].command;
            let mut caption = format!("({}) joint {}", letter(i), i + 1);
            if limit.is_some() {
                caption += &format!(
                    ": at the limit {:.0} % of t >= {window_start} s",
                    100.0 * c.saturated_fraction
                );
            }
            caption += &format!(", total variation {} {unit}", number(c.total_variation));
            let y_desc = format!("u [{unit}]");
            let mut chart = time_chart(&whole, &caption, t_end, range, &y_desc)?;
            mark_window(&mut chart, window_start, range)?;
            draw_envelope(&mut chart, u, color(i))?;
            draw_limits(&mut chart, limit, (0.0, t_end))?;
            // The zoom: every sample, as the held (stepped) output it is.
            let mut chart = chart_builder(&zoom)
                .y_label_area_size(45)
                .caption(
                    format!("zoom: {} to {} s", number(z0), number(z1)),
                    (FONT, 14),
                )
                .build_cartesian_2d(z0..z1, range.0..range.1)
                .map_err(err)?;
            chart
                .configure_mesh()
                .x_labels(3)
                .x_desc("time [s]")
                .draw()
                .map_err(err)?;
            let steps = zoom_steps(
                zoom_t,
                zoom_u.iter().skip(i).step_by(n).copied(),
                after_zoom,
                z1,
            );
            chart
                .draw_series(LineSeries::new(steps, color(i).stroke_width(2)))
                .map_err(err)?;
            draw_limits(&mut chart, limit, (z0, z1))?;
        }
        Ok(())
    })
}

/// The zoom of a command as the held output it is: each sample `(t_k, u_k)` of the zoom (times
/// `t`, values `u`) held until the next sample's time (`after` for the last, the time of the
/// sample after the zoom, if any), at most `z1`.
fn zoom_steps(
    t: &[f64],
    u: impl Iterator<Item = f64>,
    after: Option<f64>,
    z1: f64,
) -> Vec<(f64, f64)> {
    let mut steps = Vec::with_capacity(2 * t.len());
    for (k, (&tk, uk)) in t.iter().zip(u).enumerate() {
        let next = t.get(k + 1).copied().or(after).unwrap_or(tk).min(z1);
        steps.push((tk, uk));
        steps.push((next, uk));
    }
    steps
}

/// The DAC limits `±limit` as dashed lines over `[t0, t1]`.
fn draw_limits(
    chart: &mut TimeChart<'_, '_>,
    limit: Option<f64>,
    (t0, t1): (f64, f64),
) -> Result<()> {
    if let Some(l) = limit {
        for y in [-l, l] {
            chart
                .draw_series(DashedLineSeries::new(
                    [(t0, y), (t1, y)],
                    8,
                    5,
                    BLACK.stroke_width(2),
                ))
                .map_err(err)?;
        }
    }
    Ok(())
}

/// Fig. 10: the internal signal `name` (`s`, the sliding surface) of each run that has it,
/// one panel per run, from the runs' `traces`. `bands[k]` is run `k`'s boundary layer per
/// joint (`±phi`, drawn as a band) if it has one.
pub fn internal_signal(
    runs: &[&RunResult],
    traces: &[&Trace],
    bands: &[Option<Vec<f64>>],
    name: &str,
    title: &str,
    y_desc: &str,
    window_start: f64,
) -> Result<Option<String>> {
    let with: Vec<(&RunResult, &Trace, Option<&Vec<f64>>)> = runs
        .iter()
        .zip(traces)
        .zip(bands)
        .filter(|((_, t), _)| t.internal_names().contains(&name))
        .map(|((r, t), b)| (*r, *t, b.as_ref()))
        .collect();
    if with.is_empty() {
        return Ok(None);
    }
    let n = with[0].1.dof();
    let mut entries = joint_entries(n, &format!("{name},"));
    if with.iter().any(|(_, _, b)| b.is_some()) {
        entries.push((
            Mark::Fill(SHADE.mix(0.3), None),
            "boundary layer |s| <= phi".to_owned(),
        ));
    }
    entries.push(window_entry(window_start));
    let svg = stacked(900, 360, with.len(), title, &entries, |panels| {
        for (panel, (run, trace, band)) in panels.iter().zip(&with) {
            let t_end = trace.t_end();
            let series: Vec<&Envelope> = (0..trace.dof())
                .map(|i| trace.internal(name, i).expect("has the signal"))
                .collect();
            let range = range_union(series.iter().map(|s| s.range()));
            let caption = match band {
                Some(phi) if phi.iter().all(|p| *p == phi[0]) => {
                    format!(
                        "{}: phi = {} {y_desc_unit}",
                        run.name,
                        phi[0],
                        y_desc_unit = unit_of(y_desc)
                    )
                }
                _ => run.name.clone(),
            };
            let mut chart = time_chart(panel, &caption, t_end, range, y_desc)?;
            mark_window(&mut chart, window_start, range)?;
            if let Some(phi) = band {
                // The widest band in grey, each joint's edges in its colour when they differ.
                let widest = phi.iter().copied().fold(0.0, f64::max);
                chart
                    .draw_series(std::iter::once(Rectangle::new(
                        [(0.0, -widest), (t_end, widest)],
                        SHADE.mix(0.3).filled(),
                    )))
                    .map_err(err)?;
                if phi.iter().any(|p| *p != widest) {
                    for (i, p) in phi.iter().enumerate() {
                        for y in [-p, *p] {
                            chart
                                .draw_series(DashedLineSeries::new(
                                    [(0.0, y), (t_end, y)],
                                    6,
                                    4,
                                    color(i).stroke_width(1),
                                ))
                                .map_err(err)?;
                        }
                    }
                }
            }
            for (i, s) in series.iter().enumerate() {
                draw_envelope(&mut chart, s, color(i))?;
            }
        }
        Ok(())
    })?;
    Ok(Some(svg))
}

/// The unit in a description like `s [rad/s]`.
fn unit_of(desc: &str) -> &str {
    desc.split_once('[')
        .and_then(|(_, u)| u.strip_suffix(']'))
        .unwrap_or("")
}

/// Figs. 11-12: grouped bars of one per-joint value per controller, on a log axis, each bar
/// labelled with its value: to the digits the model supports when the runs carry their
/// spreads (`compare --digits`; `value` applied to a spread gives the spread of the value),
/// else to three.
pub fn bars(
    runs: &[RunResult],
    value: impl Fn(&fuzzytrack::metrics::JointMetrics) -> f64,
    title: &str,
    y_desc: &str,
) -> Result<String> {
    let n = runs.first().map_or(0, |r| r.metrics.len());
    let values: Vec<Vec<f64>> = runs
        .iter()
        .map(|r| r.metrics.iter().map(&value).collect())
        .collect();
    let positive = || {
        values
            .iter()
            .flatten()
            .copied()
            .filter(|v| v.is_finite() && *v > 0.0)
    };
    let top = positive().fold(0.0f64, f64::max);
    let bottom = positive().fold(f64::INFINITY, f64::min);
    let (lo, hi) = if top > 0.0 {
        // A decade of room below the smallest bar, a third of one above the largest for its
        // label.
        (
            0.8 * 10f64.powf((bottom.log10() - 0.3).floor()),
            top * 10f64.powf(0.35),
        )
    } else {
        (1e-3, 1.0)
    };
    let groups = runs.len().max(1);
    let names: Vec<String> = runs.iter().map(|r| r.name.clone()).collect();
    let entries: Vec<(Mark, String)> = (0..n)
        .map(|j| {
            (
                Mark::Fill(color(j).to_rgba(), None),
                format!("joint {}", j + 1),
            )
        })
        .collect();
    stacked(900, 470, 1, title, &entries, |panels| {
        let mut chart = chart_builder(&panels[0])
            .build_cartesian_2d(-0.5f64..groups as f64 - 0.5, log_axis(lo, hi))
            .map_err(err)?;
        chart
            .configure_mesh()
            .disable_x_mesh()
            .x_labels(groups)
            .x_label_formatter(&|x| category_label(&names, *x))
            .y_label_formatter(&|y| log_label(*y))
            .x_desc("controller")
            .y_desc(format!("{y_desc}, log scale"))
            .draw()
            .map_err(err)?;
        let width = 0.8 / n.max(1) as f64;
        // Upright labels while they fit over their bars (about 60 px each), else turned to
        // run up from the bar's top.
        let (pixels, _) = panels[0].dim_in_pixel();
        let upright = f64::from(pixels) * 0.8 / (groups * n.max(1)) as f64 >= 60.0;
        let label = if upright {
            TextStyle::from((FONT, 13).into_font()).pos(Pos::new(HPos::Center, VPos::Bottom))
        } else {
            TextStyle::from((FONT, 12).into_font())
                .transform(FontTransform::Rotate270)
                .pos(Pos::new(HPos::Left, VPos::Center))
        };
        for j in 0..n {
            let c = color(j);
            for (g, v) in values.iter().enumerate() {
                let h = v[j];
                if !(h.is_finite() && h > 0.0) {
                    continue;
                }
                let x0 = g as f64 - 0.4 + j as f64 * width;
                chart
                    .draw_series(std::iter::once(Rectangle::new(
                        [(x0 + 0.05 * width, lo), (x0 + 0.95 * width, h)],
                        c.filled(),
                    )))
                    .map_err(err)?;
                let text = match &runs[g].spread {
                    Some(spread) => {
                        let d = fuzzytrack::study::digits::digits(h, value(&spread[j]));
                        format!("{:.*}", significant_decimals(h, d), h)
                    }
                    None => number(h),
                };
                chart
                    .draw_series(std::iter::once(
                        EmptyElement::at((x0 + 0.5 * width, h))
                            + Text::new(text, (0, -3), label.clone()),
                    ))
                    .map_err(err)?;
            }
        }
        Ok(())
    })
}

/// Decimals that show `d` significant digits of `v` (none for large numbers).
fn significant_decimals(v: f64, d: usize) -> usize {
    if v == 0.0 || !v.is_finite() {
        return 0;
    }
    (d as i32 - 1 - v.abs().log10().floor() as i32).max(0) as usize
}

#[cfg(test)]
mod tests {
    use super::{envelope, significant_decimals, unit_of};

    #[test]
    fn decimals_for_significant_digits() {
        assert_eq!(significant_decimals(0.0922, 2), 3);
        assert_eq!(significant_decimals(0.00248, 3), 5);
        assert_eq!(significant_decimals(48064.0, 2), 0);
    }

    #[test]
    fn envelope_keeps_extremes() {
        let x: Vec<f64> = (0..10_000).map(f64::from).collect();
        let y: Vec<f64> = (0..10_000)
            .map(|i| if i % 2 == 0 { 1.0 } else { -1.0 })
            .collect();
        let e = envelope(&x, &y, 100);
        assert!(e.len() <= 200);
        assert!(e.iter().any(|p| p.1 == 1.0) && e.iter().any(|p| p.1 == -1.0));
    }

    /// The zoom drawn from a trace is every sample of the whole series inside the zoom's
    /// window, each held until the next sample (of the whole series) or the window's end.
    #[test]
    fn the_zoom_holds_every_sample_of_its_window_until_the_next() {
        use fuzzytrack::sim::{LogSink, Row};
        let (n, period, window) = (2, 1e-3, 2.0);
        for samples in [10_000, 4_000, 60] {
            let t: Vec<f64> = (0..samples).map(|k| k as f64 * period).collect();
            let u: Vec<f64> = (0..samples).map(|k| (k as f64 * 0.37).sin()).collect();
            let mut trace = crate::trace::Trace::new(samples, period, window);
            trace.begin(n, &[]);
            let mut values = vec![0.0; fuzzytrack::sim::Channel::ALL.len() * n];
            for (&tk, &uk) in t.iter().zip(&u) {
                let dac = fuzzytrack::sim::Channel::Dac as usize * n;
                values[dac] = uk;
                values[dac + 1] = -uk;
                trace.record(&Row::from_flat(tk, n, &values, &[]));
            }
            let ((z0, z1), zt, zu, after) = trace.zoom();
            let mut want = Vec::new();
            for k in 0..samples {
                if t[k] + 1e-12 >= z0 && t[k] <= z1 + 1e-12 {
                    let next = t.get(k + 1).copied().unwrap_or(t[k]).min(z1);
                    want.push((t[k], -u[k]));
                    want.push((next, -u[k]));
                }
            }
            let got = super::zoom_steps(zt, zu.iter().skip(1).step_by(n).copied(), after, z1);
            assert!(
                samples < 1000 || want.len() == 100,
                "{samples}: {}",
                want.len()
            );
            assert_eq!(got, want, "{samples} samples");
        }
    }

    #[test]
    fn units_come_from_the_description() {
        assert_eq!(unit_of("s [rad/s]"), "rad/s");
        assert_eq!(unit_of("s"), "");
    }
}
