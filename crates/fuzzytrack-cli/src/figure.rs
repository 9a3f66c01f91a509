//! What every figure shares: the palette and what its colours mean, the font, the chart set-up,
//! a legend drawn in its own strip outside the plot (so that it hides no data), axis labels
//! for categories and log scales, and the mark of the metric window.
//!
//! **Colours.** One meaning per figure family: in the figures of a run (`plot`) a colour is a
//! joint (the reference is black); in the figures of a study (`plot_study`) a colour is a
//! controller; in the figures of a rule base (`plot_fis`) a colour is a term. Grey is never a
//! series: it marks what is outside the measures (before the metric window), limits and bands.

use anyhow::{Result, anyhow};
use plotters::coord::Shift;
use plotters::coord::combinators::{LogCoord, WithKeyPoints};
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

/// A drawing area of an SVG figure.
pub type Area<'a> = DrawingArea<SVGBackend<'a>, Shift>;

/// The font of every figure.
pub const FONT: &str = "sans-serif";

/// The series colours (matplotlib's tab10).
pub const PALETTE: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

/// Colour of series `i`: joint `i` in a run's figures, controller `i` in a study's, term `i`
/// in a rule base's.
pub fn color(i: usize) -> RGBColor {
    PALETTE[i % PALETTE.len()]
}

/// The shade of what lies outside the measures (before the metric window) and of bands.
pub const SHADE: RGBColor = RGBColor(150, 150, 150);

/// A plotters error as the figures' error.
pub fn err(e: impl std::fmt::Display) -> anyhow::Error {
    anyhow!("drawing failed: {e}")
}

/// The common set-up of a chart on `area`: margins and room for the axis labels.
pub fn chart_builder<'a, 'b>(area: &'a Area<'b>) -> ChartBuilder<'a, 'b, SVGBackend<'b>> {
    let mut b = ChartBuilder::on(area);
    b.margin(10)
        .margin_right(20)
        .x_label_area_size(45)
        .y_label_area_size(80);
    b
}

/// What a legend entry shows next to its text.
pub enum Mark {
    /// A line in this style.
    Line(ShapeStyle),
    /// A dashed line of this colour and width.
    Dashed(RGBColor, u32),
    /// A filled box; hatched in `hatch` colour if given.
    Fill(RGBAColor, Option<RGBColor>),
    /// A stem with a dot (a singleton).
    Stem(RGBColor),
    /// A dot.
    Dot(RGBColor),
}

fn text_width(s: &str, size: f64) -> i32 {
    (s.chars().count() as f64 * size * 0.56).ceil() as i32
}

const LEGEND_SIZE: f64 = 15.0;
const LEGEND_LEFT: i32 = 70;

/// The width one legend entry takes.
fn entry_width(text: &str) -> i32 {
    30 + text_width(text, LEGEND_SIZE) + 26
}

/// Height of a legend strip for `entries` on a figure `width` pixels wide.
pub fn legend_height(entries: &[(Mark, String)], width: u32) -> u32 {
    let mut rows = 1;
    let mut x = LEGEND_LEFT;
    for (_, text) in entries {
        let need = entry_width(text);
        if x + need > width as i32 - 10 && x > LEGEND_LEFT {
            rows += 1;
            x = LEGEND_LEFT;
        }
        x += need;
    }
    28 + 24 * (rows - 1)
}

/// A legend drawn in its own strip: entries left to right, wrapped onto more rows when they
/// do not fit.
pub fn legend_strip(area: &Area, entries: &[(Mark, String)]) -> Result<()> {
    let (w, _) = area.dim_in_pixel();
    let style =
        TextStyle::from((FONT, LEGEND_SIZE).into_font()).pos(Pos::new(HPos::Left, VPos::Center));
    let (mut x, mut y) = (LEGEND_LEFT, 14i32);
    for (mark, text) in entries {
        let need = entry_width(text);
        if x + need > w as i32 - 10 && x > LEGEND_LEFT {
            x = LEGEND_LEFT;
            y += 24;
        }
        match mark {
            Mark::Line(s) => area
                .draw(&PathElement::new(vec![(x, y), (x + 24, y)], *s))
                .map_err(err)?,
            Mark::Dashed(c, width) => {
                for k in 0..3 {
                    area.draw(&PathElement::new(
                        vec![(x + 9 * k, y), (x + 9 * k + 5, y)],
                        c.stroke_width(*width),
                    ))
                    .map_err(err)?;
                }
            }
            Mark::Fill(c, hatch) => {
                area.draw(&Rectangle::new([(x, y - 7), (x + 24, y + 7)], c.filled()))
                    .map_err(err)?;
                if let Some(h) = hatch {
                    for k in 0..4 {
                        let x0 = x + 6 * k - 4;
                        area.draw(&PathElement::new(
                            vec![(x0.max(x), y + 7 - (x0.max(x) - x0)), (x0 + 10, y - 7)],
                            h.stroke_width(1),
                        ))
                        .map_err(err)?;
                    }
                }
                area.draw(&Rectangle::new(
                    [(x, y - 7), (x + 24, y + 7)],
                    BLACK.stroke_width(1),
                ))
                .map_err(err)?;
            }
            Mark::Stem(c) => {
                area.draw(&PathElement::new(
                    vec![(x + 12, y + 8), (x + 12, y - 6)],
                    c.stroke_width(2),
                ))
                .map_err(err)?;
                area.draw(&Circle::new((x + 12, y - 6), 3, c.filled()))
                    .map_err(err)?;
            }
            Mark::Dot(c) => area
                .draw(&Circle::new((x + 12, y), 4, c.filled()))
                .map_err(err)?,
        }
        area.draw(&Text::new(text.clone(), (x + 30, y), style.clone()))
            .map_err(err)?;
        x += need;
    }
    Ok(())
}

/// A figure `width` pixels wide: a title, `panels` areas of `panel_height` stacked, and a
/// legend strip for `entries` under them. Calls `draw` with the panels, then draws the
/// legend; returns the SVG.
pub fn stacked(
    width: u32,
    panel_height: u32,
    panels: usize,
    title: &str,
    entries: &[(Mark, String)],
    draw: impl FnOnce(&[Area]) -> Result<()>,
) -> Result<String> {
    let legend = legend_height(entries, width);
    let height = panel_height * panels.max(1) as u32 + legend + 50;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (width, height)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let root = root.titled(title, (FONT, 22)).map_err(err)?;
        let (_, h) = root.dim_in_pixel();
        let (plots, strip) = root.split_vertically(h - legend);
        let areas = plots.split_evenly((panels.max(1), 1));
        draw(&areas)?;
        legend_strip(&strip, entries)?;
        root.present().map_err(err)?;
    }
    Ok(svg)
}

/// The legend of every labelled series of `chart` inside the plot at `position` (translucent
/// white box, black border). Only for a corner the data leaves empty (the tune's convergence
/// curves fall from the upper left); the other figures use [`legend_strip`].
pub fn draw_legend<'a, DB, CT>(
    chart: &mut ChartContext<'a, DB, CT>,
    position: SeriesLabelPosition,
) -> Result<()>
where
    DB: DrawingBackend + 'a,
    CT: plotters::coord::CoordTranslate,
{
    chart
        .configure_series_labels()
        .position(position)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()
        .map_err(err)
}

/// The label of category `x` (an integer position on the axis), blank between categories.
pub fn category_label(names: &[String], x: f64) -> String {
    let i = x.round();
    if (x - i).abs() < 1e-6 && i >= 0.0 {
        names.get(i as usize).cloned().unwrap_or_default()
    } else {
        String::new()
    }
}

/// A log axis over `lo..hi` (both positive) with ticks of its own, from [`log_ticks`].
///
/// Plotters' log axis labels nothing below the first power of ten inside the range, and its
/// light lines are spaced linearly (1.1, 1.2, ... 9.9 times a power of ten), which on a log
/// scale piles them into a grey band at the top of each decade.
pub fn log_axis(lo: f64, hi: f64) -> WithKeyPoints<LogCoord<f64>> {
    let (labelled, light) = log_ticks(lo, hi);
    (lo..hi)
        .log_scale()
        .with_key_points(labelled)
        .with_light_points(light)
}

/// The ticks of a log axis over `lo..hi`: (labelled, light).
///
/// The labelled ticks are the densest of these sets that has at least two and at most seven
/// values in the range, each at least a twelfth of the axis from the next (so that labels
/// never crowd): 1, 2, 3, ... 9 times the powers of ten; 1, 2, 3, 5 and 7 times them; 1, 2
/// and 5 times them; the powers of ten; every other, third, ... power of ten. A range too
/// narrow for any of them gets five evenly spaced values rounded to two digits. The light
/// lines mark 1 to 9 times the powers of ten, over at most four decades.
pub fn log_ticks(lo: f64, hi: f64) -> (Vec<f64>, Vec<f64>) {
    if !(lo > 0.0 && hi > lo && hi.is_finite()) {
        return (Vec::new(), Vec::new());
    }
    let span = (hi / lo).log10();
    let (k0, k1) = (lo.log10().floor() as i32, hi.log10().ceil() as i32);
    let multiples = |mantissas: &[f64], every: i32| -> Vec<f64> {
        (k0..=k1)
            .filter(|k| k.rem_euclid(every) == 0)
            .flat_map(|k| mantissas.iter().map(move |&m| times_pow10(m, k)))
            .filter(|v| (lo..=hi).contains(v))
            .collect()
    };
    let readable = |ticks: &[f64]| {
        (2..=7).contains(&ticks.len())
            && ticks
                .windows(2)
                .all(|w| (w[1] / w[0]).log10() >= span / 12.0)
    };
    let all: Vec<f64> = (1..10).map(f64::from).collect();
    let light = if span <= 4.0 {
        multiples(&all, 1)
    } else {
        Vec::new()
    };
    let sets: [&[f64]; 4] = [&all, &[1.0, 2.0, 3.0, 5.0, 7.0], &[1.0, 2.0, 5.0], &[1.0]];
    let candidates = sets
        .iter()
        .map(|set| multiples(set, 1))
        .chain((2..=(k1 - k0).max(2)).map(|every| multiples(&[1.0], every)));
    for ticks in candidates {
        if readable(&ticks) {
            return (ticks, light);
        }
    }
    let mut ticks: Vec<f64> = (0..5)
        .map(|i| lo * (hi / lo).powf(0.1 + 0.2 * f64::from(i)))
        .map(|v| format!("{v:.1e}").parse().unwrap_or(v))
        .collect();
    ticks.dedup();
    (ticks, light)
}

/// `m 10^k`, as close to the decimal value as a double gets (`3 / 10` is 0.3, `3 * 0.1` is not).
fn times_pow10(m: f64, k: i32) -> f64 {
    if k >= 0 {
        m * 10f64.powi(k)
    } else {
        m / 10f64.powi(-k)
    }
}

/// A log-axis tick label, in its shortest form: 0.02, 5, 300, 1e-5.
pub fn log_label(y: f64) -> String {
    if !(y.is_finite() && y > 0.0) {
        return String::new();
    }
    let s = format!("{y}");
    if s.len() <= 6 { s } else { format!("{y:e}") }
}

/// A number as a person writes it: 3 significant digits, plain for 1e-3..1e4, otherwise in
/// scientific notation.
pub fn number(v: f64) -> String {
    if v == 0.0 {
        return "0".to_owned();
    }
    let a = v.abs();
    if (1e-3..1e4).contains(&a) {
        let decimals = (2 - a.log10().floor() as i32).max(0) as usize;
        format!("{v:.decimals$}")
    } else {
        format!("{v:.2e}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn log_labels_are_the_shortest_form() {
        let shown: Vec<String> = [0.01, 0.3, 1.0, 5.0, 300.0, 1e-5, 2e6, f64::NAN, 0.0]
            .iter()
            .map(|&y| log_label(y))
            .collect();
        assert_eq!(
            shown,
            ["0.01", "0.3", "1", "5", "300", "1e-5", "2e6", "", ""]
        );
    }

    #[test]
    fn log_ticks_label_below_the_first_power_of_ten_and_never_crowd() {
        // 0.16 to 8.6 (1.73 decades): labels at 0.2, 0.5, 1, 2, 5, below the first power of
        // ten too; 1, 2, ... 9 times the powers would crowd (8 and 9 are 0.05 decades apart,
        // under a twelfth of 1.73), 1, 2, 3, 5, 7 times them make nine labels.
        let (labelled, light) = log_ticks(0.16, 8.6);
        assert_eq!(labelled, [0.2, 0.5, 1.0, 2.0, 5.0]);
        // Light lines at 1 to 9 times the powers of ten, none beyond the range: log-spaced,
        // no band.
        assert_eq!(light[..3], [0.2, 0.3, 0.4]);
        assert_eq!(light.last(), Some(&8.0));
        assert_eq!(light.len(), 16); // 0.2 to 0.9, 1 to 8
        // 0.046 to 1.3: not 0.1, 0.2, ..., 0.9, 1 (crowded at the top, as plotters draws
        // them), but 0.05 to 1 in steps of 1, 2, 5.
        assert_eq!(log_ticks(0.046, 1.3).0, [0.05, 0.1, 0.2, 0.5, 1.0]);
        // Under a decade: every integer multiple when they keep their distance, else 1, 2, 3,
        // 5, 7 (0.24 to 1.36: 0.9 and 1 are 0.046 decades apart, under a twelfth of 0.75).
        assert_eq!(log_ticks(0.21, 0.69).0, [0.3, 0.4, 0.5, 0.6]);
        assert_eq!(log_ticks(0.24, 1.36).0, [0.3, 0.5, 0.7, 1.0]);
        assert_eq!(log_ticks(2.0, 9.5).0, [2.0, 3.0, 5.0, 7.0]);
        // Many decades: the powers of ten, then every third when every other would make
        // eight labels.
        assert_eq!(log_ticks(1e-4, 2.0).0, [1e-4, 1e-3, 0.01, 0.1, 1.0]);
        assert_eq!(
            log_ticks(1e-12, 1e3).0,
            [1e-12, 1e-9, 1e-6, 1e-3, 1.0, 1000.0]
        );
        assert!(log_ticks(1e-12, 1e3).1.is_empty());
        // Too narrow for any multiple: five values across it, rounded to two digits.
        assert_eq!(log_ticks(1.05, 1.8).0, [1.1, 1.2, 1.4, 1.5, 1.7]);
        assert_eq!(log_ticks(-1.0, 1.0), (vec![], vec![]));
    }

    #[test]
    fn numbers_have_three_significant_digits() {
        assert_eq!(number(0.09135), "0.0914");
        assert_eq!(number(0.002477), "0.00248");
        assert_eq!(number(5.0), "5.00");
        assert_eq!(number(0.12), "0.120");
        assert_eq!(number(48064.0), "4.81e4");
        assert_eq!(number(1.2e-4), "1.20e-4");
    }

    #[test]
    fn categories_label_integer_positions_only() {
        let names = vec!["PD".to_owned(), "FLC".to_owned()];
        assert_eq!(category_label(&names, 1.0), "FLC");
        assert_eq!(category_label(&names, 0.5), "");
        assert_eq!(category_label(&names, 2.0), "");
    }
}
