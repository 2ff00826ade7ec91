//! Charts as SVG and PNG (plotters). Text is drawn with DejaVu Sans, which
//! is compiled into the program (`assets/DejaVuSans.ttf`, Bitstream Vera
//! licence in `assets/DejaVuSans-LICENSE.txt`), so PNGs need no system fonts.

use super::stats::Summary;
use crate::LabError;
use forage_scenario::output;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::Once;

/// Size of every chart, in pixels.
pub const SIZE: (u32, u32) = (900, 540);

static FONT: Once = Once::new();
const FONT_NAME: &str = "sans-serif";

fn fonts() {
    FONT.call_once(|| {
        let bytes: &'static [u8] = include_bytes!("../../assets/DejaVuSans.ttf");
        let _ = plotters::style::register_font(FONT_NAME, FontStyle::Normal, bytes);
        let _ = plotters::style::register_font(FONT_NAME, FontStyle::Bold, bytes);
    });
}

/// Bar colours: homogeneous blue, heterogeneous orange, then the palette.
pub const PALETTE: [RGBColor; 4] = [
    RGBColor(0x1f, 0x77, 0xb4),
    RGBColor(0xff, 0x7f, 0x0e),
    RGBColor(0x2c, 0xa0, 0x2c),
    RGBColor(0xd6, 0x27, 0x28),
];

/// One series of bars: a value (mean and interval) per category.
pub struct BarSeries {
    pub name: String,
    pub values: Vec<Summary>,
}

/// A curve with its confidence band.
pub struct Curve {
    pub name: String,
    pub xs: Vec<f64>,
    pub ys: Vec<Summary>,
}

type DrawResult = Result<(), Box<dyn std::error::Error>>;

fn err(stem: &Path, e: impl std::fmt::Display) -> LabError {
    LabError::new(format!("{}: cannot draw: {e}", stem.display()))
}

/// Draws with `$draw(&root)` twice, to `stem.svg` and `stem.png`, each
/// written by `forage_scenario::output`'s rules (the PNG encoder writes a
/// file itself: it is given the temporary file).
macro_rules! both {
    ($stem:expr, $draw:expr) => {{
        fonts();
        let stem: &Path = $stem;
        let svg_path = stem.with_extension("svg");
        let png_path = stem.with_extension("png");
        let mut svg = String::new();
        {
            let root = SVGBackend::with_string(&mut svg, SIZE).into_drawing_area();
            $draw(&root).map_err(|e| err(stem, e))?;
            root.present().map_err(|e| err(stem, e))?;
        }
        output::write(&svg_path, svg.as_bytes())?;
        output::write_with(&png_path, |tmp| {
            let root = BitMapBackend::new(tmp, SIZE).into_drawing_area();
            $draw(&root).map_err(|e| err(stem, e).0)?;
            root.present().map_err(|e| err(stem, e).0)
        })?;
        Ok(vec![svg_path, png_path])
    }};
}

fn finite_max(vals: impl Iterator<Item = f64>) -> f64 {
    vals.filter(|v| v.is_finite()).fold(0.0, f64::max)
}

/// Grouped bars with 95% error bars (Figures 4.13-4.16).
pub fn bar_chart(
    stem: &Path,
    title: &str,
    categories: &[String],
    series: &[BarSeries],
    y_label: &str,
) -> Result<Vec<PathBuf>, LabError> {
    let ymax = finite_max(
        series
            .iter()
            .flat_map(|s| s.values.iter().map(|v| v.ci_hi.max(v.mean))),
    ) * 1.12;
    let ymax = if ymax > 0.0 { ymax } else { 1.0 };
    let n = categories.len();
    let k = series.len().max(1);
    both!(stem, |root| draw_bars(
        root, title, categories, series, y_label, ymax, n, k
    ))
}

#[allow(clippy::too_many_arguments)]
fn draw_bars<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    categories: &[String],
    series: &[BarSeries],
    y_label: &str,
    ymax: f64,
    n: usize,
    k: usize,
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    {
        root.fill(&WHITE)?;
        let mut chart = ChartBuilder::on(root)
            .caption(title, (FONT_NAME, 22))
            .margin(15)
            .x_label_area_size(40)
            .y_label_area_size(70)
            .build_cartesian_2d(-0.5f64..(n as f64 - 0.5), 0f64..ymax)?;
        chart
            .configure_mesh()
            .disable_x_mesh()
            .x_labels(n.max(1) * 2 + 1)
            .x_label_formatter(&|x| {
                let i = x.round();
                if (x - i).abs() < 1e-6 && i >= 0.0 && (i as usize) < n {
                    categories[i as usize].clone()
                } else {
                    String::new()
                }
            })
            .y_desc(y_label)
            .label_style((FONT_NAME, 15))
            .axis_desc_style((FONT_NAME, 16))
            .draw()?;
        let width = 0.8 / k as f64;
        for (si, s) in series.iter().enumerate() {
            let colour = PALETTE[si % PALETTE.len()];
            let x0 = |ci: usize| ci as f64 - 0.4 + width * si as f64;
            chart
                .draw_series(
                    s.values
                        .iter()
                        .enumerate()
                        .filter(|(_, v)| v.mean.is_finite())
                        .map(|(ci, v)| {
                            Rectangle::new(
                                [(x0(ci) + 0.02, 0.0), (x0(ci) + width - 0.02, v.mean)],
                                colour.filled(),
                            )
                        }),
                )?
                .label(s.name.clone())
                .legend(move |(x, y)| Rectangle::new([(x, y - 6), (x + 14, y + 6)], colour.filled()));
            chart.draw_series(
                s.values
                    .iter()
                    .enumerate()
                    .filter(|(_, v)| v.ci_lo.is_finite() && v.ci_hi.is_finite())
                    .map(|(ci, v)| {
                        ErrorBar::new_vertical(
                            x0(ci) + width / 2.0,
                            v.ci_lo,
                            v.mean,
                            v.ci_hi,
                            BLACK.stroke_width(1),
                            8,
                        )
                    }),
            )?;
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperLeft)
            .label_font((FONT_NAME, 15))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .draw()?;
        Ok(())
    }
}

/// Curves with shaded 95% bands (Figure 4.18), and optional reference points.
pub fn curve_chart(
    stem: &Path,
    title: &str,
    curves: &[Curve],
    points: Option<(&str, &[(f64, f64)])>,
    x_label: &str,
    y_label: &str,
) -> Result<Vec<PathBuf>, LabError> {
    let xs = curves.iter().flat_map(|c| c.xs.iter().copied());
    let (xmin, xmax) = xs.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
        (a.min(x), b.max(x))
    });
    let (xmin, xmax) = if xmin.is_finite() {
        (xmin - 0.5, xmax + 0.5)
    } else {
        (0.0, 1.0)
    };
    let ymax = finite_max(
        curves
            .iter()
            .flat_map(|c| c.ys.iter().map(|v| v.ci_hi.max(v.mean)))
            .chain(points.iter().flat_map(|(_, p)| p.iter().map(|q| q.1))),
    ) * 1.1;
    let ymax = if ymax > 0.0 { ymax } else { 1.0 };
    both!(stem, |root| draw_curves(
        root,
        title,
        curves,
        points,
        x_label,
        y_label,
        (xmin, xmax, ymax)
    ))
}

fn draw_curves<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    curves: &[Curve],
    points: Option<(&str, &[(f64, f64)])>,
    x_label: &str,
    y_label: &str,
    (xmin, xmax, ymax): (f64, f64, f64),
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    {
        root.fill(&WHITE)?;
        let mut chart = ChartBuilder::on(root)
            .caption(title, (FONT_NAME, 22))
            .margin(15)
            .x_label_area_size(45)
            .y_label_area_size(70)
            .build_cartesian_2d(xmin..xmax, 0f64..ymax)?;
        chart
            .configure_mesh()
            .x_desc(x_label)
            .y_desc(y_label)
            .x_label_formatter(&|x| format!("{x:.0}"))
            .label_style((FONT_NAME, 15))
            .axis_desc_style((FONT_NAME, 16))
            .draw()?;
        for (ci, c) in curves.iter().enumerate() {
            let colour = PALETTE[ci % PALETTE.len()];
            let pts: Vec<(f64, &Summary)> =
                c.xs.iter()
                    .copied()
                    .zip(c.ys.iter())
                    .filter(|(_, s)| s.mean.is_finite())
                    .collect();
            let band: Vec<(f64, f64)> = pts
                .iter()
                .filter(|(_, s)| s.ci_lo.is_finite())
                .map(|(x, s)| (*x, s.ci_hi))
                .chain(
                    pts.iter()
                        .rev()
                        .filter(|(_, s)| s.ci_lo.is_finite())
                        .map(|(x, s)| (*x, s.ci_lo)),
                )
                .collect();
            if band.len() >= 3 {
                chart.draw_series(std::iter::once(Polygon::new(band, colour.mix(0.2).filled())))?;
            }
            chart
                .draw_series(LineSeries::new(
                    pts.iter().map(|(x, s)| (*x, s.mean)),
                    colour.stroke_width(2),
                ))?
                .label(c.name.clone())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], colour.stroke_width(2)));
            chart.draw_series(
                pts.iter()
                    .map(|(x, s)| Circle::new((*x, s.mean), 3, colour.filled())),
            )?;
        }
        if let Some((name, p)) = points {
            let colour = RGBColor(0x44, 0x44, 0x44);
            chart
                .draw_series(
                    p.iter()
                        .map(|&(x, y)| TriangleMarker::new((x, y), 6, colour.filled())),
                )?
                .label(name.to_string())
                .legend(move |(x, y)| TriangleMarker::new((x + 8, y), 6, colour.filled()));
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .label_font((FONT_NAME, 15))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .draw()?;
        Ok(())
    }
}
