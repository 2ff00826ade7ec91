//! The key under an image: a disc per speciality (the robots' body
//! colours) and a ring per state, laid out once and drawn as SVG or into
//! a raster with a bitmap font.

use super::svg::xml_escape;
use super::{robot_colour, style, Rgba};
use crate::replay::{FrameState, Header};

/// The key to a scene's robots: each body colour (a speciality: a kind, or
/// "any") and each ring (a state) that the mission's robots can show.
#[derive(Clone, Debug, PartialEq)]
pub struct Legend {
    pub bodies: Vec<(String, Rgba)>,
    /// State name, ring colour, dashed.
    pub rings: Vec<(String, Rgba, bool)>,
}

impl Legend {
    /// The specialities of the frame's robots and the states of the
    /// header's machine (in `style::BEHAVIOURS` order).
    pub fn of(h: &Header, f: &FrameState) -> Legend {
        let mut specialities: Vec<Option<u32>> = f.robots.iter().map(|r| r.speciality).collect();
        specialities.sort();
        specialities.dedup();
        let bodies = specialities
            .into_iter()
            .map(|sp| {
                let name = sp
                    .and_then(|k| h.kinds.get(k as usize))
                    .map_or("any kind".to_string(), |k| k.name.clone());
                (name, robot_colour(h, sp))
            })
            .collect();
        let rings = style::BEHAVIOURS
            .iter()
            .filter(|(b, _, _)| h.behaviours.iter().any(|hb| hb == b))
            .map(|(b, c, d)| (b.to_string(), Rgba::hex(c), *d))
            .collect();
        Legend { bodies, rings }
    }
}

/// Font size and row height of the SVG legend, pixels.
const LEGEND_FONT: f64 = 11.0;
const LEGEND_ROW: f64 = 20.0;
/// Swatch radius in the legend, pixels.
const LEGEND_SWATCH: f64 = 5.5;
const LEGEND_TEXT: &str = "#d8dde3";

/// One placed piece of the legend, in pixels.
pub(super) enum LegendItem {
    /// Text whose vertical middle is at `y`.
    Text {
        x: f64,
        y: f64,
        text: String,
    },
    Body {
        cx: f64,
        cy: f64,
        colour: Rgba,
    },
    Ring {
        cx: f64,
        cy: f64,
        colour: Rgba,
        dashed: bool,
    },
}

/// Lays the legend out in rows `width` pixels wide below `top`, for text
/// `char_w` pixels a character: the pieces and the height used. Row one:
/// "body = speciality:" and a disc per speciality; row two: "ring = state:"
/// and a ring per state; rows wrap at the image's edge.
pub(super) fn legend_layout(lg: &Legend, width: u32, top: f64, char_w: f64) -> (Vec<LegendItem>, f64) {
    let mut items = Vec::new();
    let (mut x, mut y) = (8.0, top + LEGEND_ROW * 0.5 + 4.0);
    let mut rows_used = 0;
    let rad = LEGEND_SWATCH;
    let mut place =
        |items: &mut Vec<LegendItem>, title: &str, swatches: Vec<(String, Rgba, Option<bool>)>| {
            items.push(LegendItem::Text {
                x,
                y,
                text: title.to_string(),
            });
            x += title.len() as f64 * char_w + 8.0;
            for (name, colour, ring) in swatches {
                let w = 2.0 * rad + 4.0 + name.len() as f64 * char_w + 12.0;
                if x + w > width as f64 - 4.0 {
                    x = 8.0 + 16.0;
                    y += LEGEND_ROW;
                    rows_used += 1;
                }
                let (cx, cy) = (x + rad, y);
                items.push(match ring {
                    None => LegendItem::Body { cx, cy, colour },
                    Some(dashed) => LegendItem::Ring {
                        cx,
                        cy,
                        colour,
                        dashed,
                    },
                });
                items.push(LegendItem::Text {
                    x: x + 2.0 * rad + 4.0,
                    y,
                    text: name,
                });
                x += w;
            }
            x = 8.0;
            y += LEGEND_ROW;
            rows_used += 1;
        };
    place(
        &mut items,
        "body = speciality:",
        lg.bodies.iter().map(|(n, c)| (n.clone(), *c, None)).collect(),
    );
    place(
        &mut items,
        "ring = state:",
        lg.rings
            .iter()
            .map(|(n, c, d)| (n.clone(), *c, Some(*d)))
            .collect(),
    );
    (items, rows_used as f64 * LEGEND_ROW + 8.0)
}

/// The legend as SVG below `top`, and its height.
pub(super) fn legend_svg(lg: &Legend, width: u32, top: f64) -> (String, f64) {
    let (items, h) = legend_layout(lg, width, top, LEGEND_FONT * 0.6);
    let rad = LEGEND_SWATCH;
    let mut o = String::new();
    for it in items {
        match it {
            LegendItem::Text { x, y, text } => {
                o += &format!(
                    "<text x=\"{x:.1}\" y=\"{:.1}\" font-family=\"sans-serif\" font-size=\"{LEGEND_FONT}\" fill=\"{LEGEND_TEXT}\">{}</text>\n",
                    y + LEGEND_FONT * 0.35,
                    xml_escape(&text)
                )
            }
            LegendItem::Body { cx, cy, colour } => {
                o += &format!(
                    "<circle class=\"legend-body\" cx=\"{cx:.1}\" cy=\"{cy:.1}\" r=\"{rad}\" fill=\"{}\" stroke=\"{}\" stroke-width=\"1\"/>\n",
                    colour.css(),
                    style::ROBOT_EDGE
                )
            }
            LegendItem::Ring {
                cx,
                cy,
                colour,
                dashed,
            } => {
                let dash = if dashed { " stroke-dasharray=\"3.2 2\"" } else { "" };
                o += &format!(
                    "<circle class=\"legend-ring\" cx=\"{cx:.1}\" cy=\"{cy:.1}\" r=\"{:.1}\" fill=\"{}\" stroke=\"{}\" stroke-width=\"3\"{dash}/>\n",
                    rad - 1.5,
                    style::LEGEND_RING_FILL,
                    colour.css()
                )
            }
        }
    }
    (o, h)
}

/// Draws the legend into `pm` below `top`, text in the 8 x 8 bitmap font
/// (`font8x8`; characters it lacks are drawn as `?`).
pub(super) fn legend_pixmap(pm: &mut tiny_skia::Pixmap, lg: &Legend, top: f64) {
    use font8x8::UnicodeFonts;
    use tiny_skia::{Paint, PathBuilder, Stroke, StrokeDash, Transform};
    let (items, _) = legend_layout(lg, pm.width(), top, 8.0);
    let paint_of = |c: Rgba| {
        let mut p = Paint::default();
        p.set_color_rgba8(c.0, c.1, c.2, 255);
        p.anti_alias = true;
        p
    };
    let rad = LEGEND_SWATCH as f32;
    for it in items {
        match it {
            LegendItem::Text { x, y, text } => {
                let paint = paint_of(Rgba::hex(LEGEND_TEXT));
                let (x0, y0) = (x.round() as i32, (y - 4.0).round() as i32);
                for (i, ch) in text.chars().enumerate() {
                    let glyph = font8x8::BASIC_FONTS
                        .get(ch)
                        .or_else(|| font8x8::BASIC_FONTS.get('?'))
                        .unwrap_or([0; 8]);
                    for (row, bits) in glyph.iter().enumerate() {
                        for col in 0..8 {
                            if bits & (1 << col) != 0 {
                                let px = x0 + i as i32 * 8 + col;
                                let py = y0 + row as i32;
                                if let Some(r) = tiny_skia::Rect::from_xywh(px as f32, py as f32, 1.0, 1.0) {
                                    pm.fill_rect(r, &paint, Transform::identity(), None);
                                }
                            }
                        }
                    }
                }
            }
            LegendItem::Body { cx, cy, colour } => {
                if let Some(path) = PathBuilder::from_circle(cx as f32, cy as f32, rad) {
                    pm.fill_path(
                        &path,
                        &paint_of(colour),
                        tiny_skia::FillRule::Winding,
                        Transform::identity(),
                        None,
                    );
                    let st = Stroke {
                        width: 1.0,
                        ..Stroke::default()
                    };
                    pm.stroke_path(
                        &path,
                        &paint_of(Rgba::hex(style::ROBOT_EDGE)),
                        &st,
                        Transform::identity(),
                        None,
                    );
                }
            }
            LegendItem::Ring {
                cx,
                cy,
                colour,
                dashed,
            } => {
                if let Some(path) = PathBuilder::from_circle(cx as f32, cy as f32, rad - 1.5) {
                    pm.fill_path(
                        &path,
                        &paint_of(Rgba::hex(style::LEGEND_RING_FILL)),
                        tiny_skia::FillRule::Winding,
                        Transform::identity(),
                        None,
                    );
                    let mut st = Stroke {
                        width: 3.0,
                        ..Stroke::default()
                    };
                    if dashed {
                        st.dash = StrokeDash::new(vec![3.2, 2.0], 0.0);
                    }
                    pm.stroke_path(&path, &paint_of(colour), &st, Transform::identity(), None);
                }
            }
        }
    }
}
