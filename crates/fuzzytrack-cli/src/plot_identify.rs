//! The figures of an identification, as SVG, one per log (`figures/KIND-K-NAME.svg`): per
//! joint, the measured angle (black) against the twin's at the estimate (the joint's colour)
//! and at the start values (dashed), and under it the residual, simulated minus measured, at
//! the estimate. A fit whose residuals are the sensor's noise shows a flat band around zero; a
//! structured residual is a model error the fit could not absorb.

use anyhow::Result;
use plotters::prelude::*;

use crate::figure::{Mark, color, err, stacked};
use crate::identify_report::LogRun;
use crate::plot::{draw_line, letter, range_of, time_chart};

/// The figure of one log.
pub fn log_figure(run: &LogRun) -> Result<String> {
    let n = run.measured.len();
    let t0 = run.time.first().copied().unwrap_or(0.0);
    let t: Vec<f64> = run.time.iter().map(|x| x - t0).collect();
    let t_end = t.last().copied().unwrap_or(1.0).max(1e-3);
    let deg = |s: &[f64]| s.iter().map(|v| v.to_degrees()).collect::<Vec<_>>();
    let mut entries = vec![(Mark::Line(BLACK.stroke_width(2)), "measured".to_owned())];
    for i in 0..n {
        entries.push((
            Mark::Line(color(i).stroke_width(2)),
            format!("joint {}: simulated, identified values", i + 1),
        ));
        entries.push((
            Mark::Dashed(color(i), 1),
            format!("joint {}: simulated, start values", i + 1),
        ));
    }
    let title = format!(
        "{} log {}: measured and simulated angles, residuals",
        run.kind, run.file
    );
    stacked(1000, 250, 2 * n, &title, &entries, |panels| {
        for i in 0..n {
            let measured = deg(&run.measured[i]);
            let simulated = run.simulated.as_ref().ok().map(|s| deg(&s[i]));
            let start = run.start.as_ref().ok().map(|s| deg(&s[i]));
            let mut all: Vec<&[f64]> = vec![&measured];
            all.extend(simulated.as_deref());
            let range = range_of(all);
            let caption = format!("({}) joint {}: angle", letter(2 * i), i + 1);
            let mut chart = time_chart(&panels[2 * i], &caption, t_end, range, "angle [deg]")?;
            if let Some(s) = &start {
                let pts: Vec<(f64, f64)> = t
                    .iter()
                    .zip(s)
                    .step_by((t.len() / 1500).max(1))
                    .map(|(&a, &b)| (a, b.clamp(range.0, range.1)))
                    .collect();
                chart
                    .draw_series(DashedLineSeries::new(pts, 6, 4, color(i).stroke_width(1)))
                    .map_err(err)?;
            }
            draw_line(&mut chart, &t, &measured, BLACK)?;
            if let Some(s) = &simulated {
                draw_line(&mut chart, &t, s, color(i))?;
            }

            let residual: Vec<f64> = simulated
                .as_ref()
                .map(|s| s.iter().zip(&measured).map(|(a, b)| a - b).collect())
                .unwrap_or_default();
            let caption = match &run.simulated {
                Ok(_) => {
                    let rms = (residual.iter().map(|r| r * r).sum::<f64>()
                        / residual.len().max(1) as f64)
                        .sqrt();
                    format!(
                        "({}) joint {}: residual, simulated - measured (RMS {rms:.4} deg)",
                        letter(2 * i + 1),
                        i + 1
                    )
                }
                Err(why) => format!(
                    "({}) joint {}: not simulated: {why}",
                    letter(2 * i + 1),
                    i + 1
                ),
            };
            let range = range_of([residual.as_slice()]);
            let mut chart =
                time_chart(&panels[2 * i + 1], &caption, t_end, range, "residual [deg]")?;
            if !residual.is_empty() {
                draw_line(&mut chart, &t, &residual, color(i))?;
            }
        }
        Ok(())
    })
}
