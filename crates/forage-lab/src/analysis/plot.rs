//! Charts as SVG and PNG (plotters). Text is drawn with DejaVu Sans, which
//! is compiled into the program (`assets/DejaVuSans.ttf`, Bitstream Vera
//! licence in `assets/DejaVuSans-LICENSE.txt`), so PNGs need no system fonts.
//!
//! Rules every chart keeps, so that a reader cannot misread one: each
//! series of a chart has its own look ([`style`]: a colour of an 8-colour
//! colour-blind-safe palette, a marker and, for curves, a dash pattern, no
//! two series of one chart alike); the legend sits beside the data, never
//! over it; category labels are wrapped onto lines under their bars; tick
//! labels carry no needless decimals ("200", not "200.0").

use super::stats::Summary;
use crate::LabError;
use forage_scenario::output;
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::path::{Path, PathBuf};
use std::sync::Once;

/// Size of the data part of every chart, in pixels; the legend is added on
/// the right.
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

/// The Okabe-Ito palette (Okabe and Ito 2008, "Color Universal Design"):
/// eight colours told apart with every common colour-vision deficiency.
/// Blue and orange first (homogeneous and heterogeneous teams), yellow
/// late (it is the faintest on white).
pub const PALETTE: [RGBColor; 8] = [
    RGBColor(0x00, 0x72, 0xb2), // blue
    RGBColor(0xe6, 0x9f, 0x00), // orange
    RGBColor(0x00, 0x9e, 0x73), // bluish green
    RGBColor(0xd5, 0x5e, 0x00), // vermillion
    RGBColor(0xcc, 0x79, 0xa7), // reddish purple
    RGBColor(0x56, 0xb4, 0xe9), // sky blue
    RGBColor(0x00, 0x00, 0x00), // black
    RGBColor(0xf0, 0xe4, 0x42), // yellow
];

/// A series' marker.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Marker {
    Circle,
    Square,
    Triangle,
    Diamond,
    Cross,
}

const MARKERS: [Marker; 5] = [
    Marker::Circle,
    Marker::Square,
    Marker::Triangle,
    Marker::Diamond,
    Marker::Cross,
];

/// A curve's line: solid, or dashes of `(dash, gap)` pixels.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Dash {
    Solid,
    Dashed(u32, u32),
}

const DASHES: [Dash; 3] = [Dash::Solid, Dash::Dashed(12, 6), Dash::Dashed(4, 4)];

/// How one series of a chart looks.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Style {
    pub colour: RGBColor,
    pub marker: Marker,
    pub dash: Dash,
}

/// The look of the `i`-th series of a chart. Colour, marker and dash cycle
/// with periods 8, 5 and 3, so the first 120 series of a chart all differ
/// (and the first 8 differ in colour as well).
pub fn style(i: usize) -> Style {
    Style {
        colour: PALETTE[i % PALETTE.len()],
        marker: MARKERS[i % MARKERS.len()],
        dash: DASHES[i % DASHES.len()],
    }
}

/// A tick label without needless decimals: `200`, `0.25`, `1.5`.
pub fn tick(x: f64) -> String {
    if !x.is_finite() {
        return String::new();
    }
    let s = format!("{x:.4}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".into()
    } else {
        s.to_string()
    }
}

/// `text` cut at spaces into lines of at most `width` characters (a word
/// longer than that gets a line of its own).
pub fn wrap(text: &str, width: usize) -> Vec<String> {
    let mut lines: Vec<String> = Vec::new();
    for word in text.split(' ').filter(|w| !w.is_empty()) {
        match lines.last_mut() {
            Some(l) if l.chars().count() + 1 + word.chars().count() <= width => {
                l.push(' ');
                l.push_str(word);
            }
            _ => lines.push(word.to_string()),
        }
    }
    lines
}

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

/// Draws with `$draw(&root)` twice, to `stem.svg` and `stem.png` of
/// `$size`, each written by `forage_scenario::output`'s rules (the PNG
/// encoder writes a file itself: it is given the temporary file).
macro_rules! both {
    ($stem:expr, $size:expr, $draw:expr) => {{
        fonts();
        let stem: &Path = $stem;
        let size: (u32, u32) = $size;
        let svg_path = stem.with_extension("svg");
        let png_path = stem.with_extension("png");
        let mut svg = String::new();
        {
            let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
            $draw(&root).map_err(|e| err(stem, e))?;
            root.present().map_err(|e| err(stem, e))?;
        }
        output::write(&svg_path, svg.as_bytes())?;
        output::write_with(&png_path, |tmp| {
            let root = BitMapBackend::new(tmp, size).into_drawing_area();
            $draw(&root).map_err(|e| err(stem, e).0)?;
            root.present().map_err(|e| err(stem, e).0)
        })?;
        Ok(vec![svg_path, png_path])
    }};
}

fn finite_max(vals: impl Iterator<Item = f64>) -> f64 {
    vals.filter(|v| v.is_finite()).fold(0.0, f64::max)
}

/// Pixels of one character of the 15 px labels, near enough to lay out
/// the legend and wrap labels (DejaVu Sans averages a little under this).
const CHAR_PX: u32 = 8;

/// The legend's width for these names: a sample, a gap and the longest name.
fn legend_width<'a>(names: impl Iterator<Item = &'a str>) -> u32 {
    let longest = names.map(|n| n.chars().count()).max().unwrap_or(0) as u32;
    (56 + CHAR_PX * longest).clamp(120, 420)
}

/// A marker centred on `at` (pixels of `root`).
fn marker<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    at: (i32, i32),
    st: &Style,
    fill: ShapeStyle,
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    let e = EmptyElement::at(at);
    let outline = ShapeStyle {
        filled: false,
        ..fill
    };
    match st.marker {
        Marker::Circle => root.draw(&(e + Circle::new((0, 0), 5, fill)))?,
        Marker::Square => root.draw(&(e + Rectangle::new([(-4, -4), (4, 4)], fill)))?,
        Marker::Triangle => root.draw(&(e + TriangleMarker::new((0, 0), 6, fill)))?,
        Marker::Diamond => root.draw(&(e + Polygon::new(vec![(0, -6), (6, 0), (0, 6), (-6, 0)], fill)))?,
        Marker::Cross => root.draw(&(e + Cross::new((0, 0), 5, outline.stroke_width(3))))?,
    }
    Ok(())
}

/// A line through pixel points in the style's dash.
fn line<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, pts: &[(i32, i32)], st: &Style) -> DrawResult
where
    DB::ErrorType: 'static,
{
    let stroke = st.colour.stroke_width(2);
    match st.dash {
        Dash::Solid => root.draw(&PathElement::new(pts.to_vec(), stroke))?,
        Dash::Dashed(d, g) => root.draw(&DashedPathElement::new(pts.iter().copied(), d, g, stroke))?,
    }
    Ok(())
}

/// The legend, in the column right of the data (pixels from `x0`): per
/// series its sample (a line with its dash for curves, a swatch for bars,
/// and its marker) and its name.
fn legend<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    x0: i32,
    entries: &[(String, Style)],
    curves: bool,
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    let text = TextStyle::from((FONT_NAME, 15).into_font()).pos(Pos::new(HPos::Left, VPos::Center));
    for (i, (name, st)) in entries.iter().enumerate() {
        let y = 60 + 24 * i as i32;
        if curves {
            line(root, &[(x0, y), (x0 + 36, y)], st)?;
            marker(root, (x0 + 18, y), st, st.colour.filled())?;
        } else {
            root.draw(&Rectangle::new(
                [(x0 + 6, y - 9), (x0 + 30, y + 9)],
                st.colour.filled(),
            ))?;
            marker(root, (x0 + 18, y), st, WHITE.filled())?;
        }
        root.draw(&Text::new(name.clone(), (x0 + 46, y), text.clone()))?;
    }
    Ok(())
}

/// Grouped bars with error bars of the confidence interval (Figures
/// 4.13-4.16): one colour and marker per series, the categories' names
/// wrapped under their groups.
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
    let lw = legend_width(series.iter().map(|s| s.name.as_str()));
    // Each group's label wraps to the width of its slot.
    let slot = (SIZE.0 - 110) / categories.len().max(1) as u32;
    let width = ((slot / CHAR_PX) as usize).max(6);
    let labels: Vec<Vec<String>> = categories.iter().map(|c| wrap(c, width)).collect();
    let lines = labels.iter().map(Vec::len).max().unwrap_or(1).max(1) as u32;
    let size = (SIZE.0 + lw, SIZE.1 + 18 * (lines - 1));
    both!(stem, size, |root| draw_bars(
        root, title, &labels, series, y_label, ymax, lw
    ))
}

#[allow(clippy::too_many_arguments)]
fn draw_bars<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    labels: &[Vec<String>],
    series: &[BarSeries],
    y_label: &str,
    ymax: f64,
    legend_w: u32,
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    let (w, _) = root.dim_in_pixel();
    let (data, _) = root.split_horizontally(w - legend_w);
    let n = labels.len();
    let k = series.len().max(1);
    let lines = labels.iter().map(Vec::len).max().unwrap_or(1).max(1) as u32;
    let mut chart = ChartBuilder::on(&data)
        .caption(title, (FONT_NAME, 22))
        .margin(15)
        .x_label_area_size(20 + 18 * lines)
        .y_label_area_size(70)
        .build_cartesian_2d(-0.5f64..(n as f64 - 0.5), 0f64..ymax)?;
    chart
        .configure_mesh()
        .disable_x_mesh()
        .x_labels(0)
        .y_label_formatter(&|y| tick(*y))
        .y_desc(y_label)
        .label_style((FONT_NAME, 15))
        .axis_desc_style((FONT_NAME, 16))
        .draw()?;
    let width = 0.8 / k as f64;
    let mut entries = Vec::new();
    for (si, s) in series.iter().enumerate() {
        let st = style(si);
        let x0 = |ci: usize| ci as f64 - 0.4 + width * si as f64;
        let bars = s.values.iter().enumerate().filter(|(_, v)| v.mean.is_finite());
        chart.draw_series(bars.clone().map(|(ci, v)| {
            Rectangle::new(
                [(x0(ci) + 0.02, 0.0), (x0(ci) + width - 0.02, v.mean)],
                st.colour.filled(),
            )
        }))?;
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
        // The marker inside the bar's foot, white on the colour: the
        // series told apart without its colour.
        for (ci, _) in bars {
            let (px, py) = chart.backend_coord(&(x0(ci) + width / 2.0, 0.0));
            marker(root, (px, py - 12), &st, WHITE.filled())?;
        }
        entries.push((s.name.clone(), st));
    }
    let text = TextStyle::from((FONT_NAME, 15).into_font()).pos(Pos::new(HPos::Center, VPos::Top));
    for (ci, l) in labels.iter().enumerate() {
        let (px, py) = chart.backend_coord(&(ci as f64, 0.0));
        for (li, s) in l.iter().enumerate() {
            root.draw(&Text::new(s.clone(), (px, py + 8 + 18 * li as i32), text.clone()))?;
        }
    }
    legend(root, (w - legend_w) as i32 + 5, &entries, false)?;
    Ok(())
}

/// Curves with shaded bands of the confidence interval (Figure 4.18), and
/// optional reference points: one colour, marker and dash per curve.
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
        let pad = ((xmax - xmin) * 0.03).max(0.5);
        (xmin - pad, xmax + pad)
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
    let lw = legend_width(curves.iter().map(|c| c.name.as_str()).chain(points.map(|p| p.0)));
    both!(stem, (SIZE.0 + lw, SIZE.1), |root| draw_curves(
        root,
        title,
        curves,
        points,
        (x_label, y_label),
        (xmin, xmax, ymax),
        lw
    ))
}

type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

fn draw_curves<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    curves: &[Curve],
    points: Option<(&str, &[(f64, f64)])>,
    (x_label, y_label): (&str, &str),
    (xmin, xmax, ymax): (f64, f64, f64),
    legend_w: u32,
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    // Counts on x (team sizes, history lengths): whole-number ticks only.
    let whole = curves.iter().all(|c| c.xs.iter().all(|x| x.fract() == 0.0));
    let x_tick = |x: &f64| {
        if whole && x.fract().abs() > 1e-9 {
            String::new()
        } else {
            tick(*x)
        }
    };
    let (w, _) = root.dim_in_pixel();
    let (data, _) = root.split_horizontally(w - legend_w);
    let mut chart: Chart<DB> = ChartBuilder::on(&data)
        .caption(title, (FONT_NAME, 22))
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(70)
        .build_cartesian_2d(xmin..xmax, 0f64..ymax)?;
    chart
        .configure_mesh()
        .x_desc(x_label)
        .y_desc(y_label)
        .x_label_formatter(&x_tick)
        .y_label_formatter(&|y| tick(*y))
        .label_style((FONT_NAME, 15))
        .axis_desc_style((FONT_NAME, 16))
        .draw()?;
    let mut entries = Vec::new();
    for (ci, c) in curves.iter().enumerate() {
        let st = style(ci);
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
            chart.draw_series(std::iter::once(Polygon::new(band, st.colour.mix(0.15).filled())))?;
        }
        let px: Vec<(i32, i32)> = pts
            .iter()
            .map(|(x, s)| chart.backend_coord(&(*x, s.mean)))
            .collect();
        line(root, &px, &st)?;
        // A marker per point; on a dense curve (a time series), every
        // few points so the line stays readable.
        let every = (px.len() / 12).max(1);
        for p in px.iter().skip(ci % every).step_by(every) {
            marker(root, *p, &st, st.colour.filled())?;
        }
        entries.push((c.name.clone(), st));
    }
    if let Some((name, p)) = points {
        // Reference points: hollow grey triangles, a look no curve has.
        let grey = RGBColor(0x55, 0x55, 0x55);
        let st = Style {
            colour: grey,
            marker: Marker::Triangle,
            dash: Dash::Solid,
        };
        for q in p {
            let at = chart.backend_coord(q);
            root.draw(&(EmptyElement::at(at) + TriangleMarker::new((0, 0), 7, grey.stroke_width(2))))?;
        }
        entries.push((name.to_string(), st));
    }
    legend(root, (w - legend_w) as i32 + 5, &entries, true)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::BTreeSet;

    #[test]
    fn ticks_and_labels_read_as_written() {
        assert_eq!(tick(200.0), "200");
        assert_eq!(tick(0.25), "0.25");
        assert_eq!(tick(0.30000000000000004), "0.3");
        assert_eq!(tick(-0.0), "0");
        assert_eq!(tick(1500.0), "1500");
        assert_eq!(
            wrap("E1 homogeneous", 8),
            vec!["E1".to_string(), "homogeneous".to_string()]
        );
        assert_eq!(wrap("E5, 1 robot", 20), vec!["E5, 1 robot".to_string()]);
    }

    #[test]
    fn every_series_of_a_chart_has_its_own_look() {
        let looks: BTreeSet<String> = (0..120).map(|i| format!("{:?}", style(i))).collect();
        assert_eq!(looks.len(), 120);
        let colours: BTreeSet<(u8, u8, u8)> = (0..8).map(|i| style(i).colour.rgb()).collect();
        assert_eq!(colours.len(), 8);
    }

    /// The colours of series `i` as the SVG backend writes them.
    fn hex(c: RGBColor) -> String {
        let (r, g, b) = c.rgb();
        format!("#{r:02X}{g:02X}{b:02X}")
    }

    /// A chart of 8 curves: the SVG draws 8 distinct series looks -- each
    /// curve's colour appears as a line (dashed or solid as its style
    /// says) and as filled markers, and the legend names each once, right
    /// of the data.
    #[test]
    fn an_eight_series_svg_has_eight_distinct_series_styles() {
        let dir = tempfile::tempdir().unwrap();
        let curves: Vec<Curve> = (0..8)
            .map(|i| Curve {
                name: format!("strategy {i}"),
                xs: (1..=6).map(f64::from).collect(),
                ys: (1..=6)
                    .map(|n| Summary::point(100.0 + 10.0 * i as f64 + n as f64))
                    .collect(),
            })
            .collect();
        let stem = dir.path().join("eight");
        curve_chart(&stem, "eight", &curves, None, "robots", "time (s)").unwrap();
        let svg = std::fs::read_to_string(stem.with_extension("svg")).unwrap();
        let mut looks = BTreeSet::new();
        for i in 0..8 {
            let st = style(i);
            let c = hex(st.colour);
            // Lines in this colour: one polyline when solid, many short
            // ones when dashed.
            let strokes = svg.matches(&format!("stroke=\"{c}\"")).count();
            let fills = svg.matches(&format!("fill=\"{c}\"")).count();
            // Six markers per curve (and one in the legend): filled
            // shapes, or for a cross two strokes each.
            let cross = st.marker == Marker::Cross;
            let marks = if cross { strokes } else { fills };
            assert!(
                strokes >= 1 && marks >= 6,
                "series {i} ({c}): {strokes} strokes, {fills} fills"
            );
            // A dashed line is drawn as many short strokes, a solid one as
            // a few (the curve and its legend sample).
            // (Black is also the axes' colour: its count says nothing.)
            let dashed = strokes > if cross { 16 } else { 4 };
            if c != "#000000" {
                assert_eq!(dashed, st.dash != Dash::Solid, "series {i}: {strokes} strokes");
            }
            // plotters writes a text's content on its own line.
            assert_eq!(svg.matches(&format!(">\nstrategy {i}\n</text>")).count(), 1);
            looks.insert((c, format!("{:?}", st.marker), dashed));
        }
        assert_eq!(looks.len(), 8);
        // The legend is beside the data: its texts start right of the
        // data area's width.
        let x_of_legend: Vec<f64> = svg
            .split("<text")
            .filter(|t| t.contains(">\nstrategy "))
            .filter_map(|t| t.split("x=\"").nth(1)?.split('"').next()?.parse().ok())
            .collect();
        assert_eq!(x_of_legend.len(), 8);
        assert!(
            x_of_legend.iter().all(|x| *x > (SIZE.0 - 20) as f64),
            "{x_of_legend:?}"
        );
    }
}
