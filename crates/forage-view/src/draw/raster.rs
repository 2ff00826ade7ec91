//! A scene rasterised with tiny-skia (its legend in an 8 x 8 bitmap font):
//! a pixmap, PNG bytes or RGBA pixels.

use super::caption::caption_layout;
use super::legend::{legend_layout, Legend, LegendItem, LEGEND_SWATCH, LEGEND_TEXT};
use super::scene::{Prim, Scene};
use super::{scale_for, strips, style, Rgba};

/// The scene rasterised, `width` pixels wide.
pub fn to_pixmap(s: &Scene, width: u32) -> Result<tiny_skia::Pixmap, String> {
    render(s, width, s.legend.as_ref())
}

/// The scene rasterised with `legend` (a GIF keeps one legend for all its
/// frames, so they share one size).
pub(super) fn render(s: &Scene, width: u32, legend: Option<&Legend>) -> Result<tiny_skia::Pixmap, String> {
    use tiny_skia::{
        Color, FillRule, LineCap, LineJoin, Paint, PathBuilder, Pixmap, Stroke, StrokeDash, Transform,
    };
    let (k, mg, arena_height) = scale_for(s, width);
    // The caption and the legend go in strips under the arena, as in the SVG.
    let (caption_h, legend_h) = strips(s, legend, width, arena_height, 8.0);
    let height = arena_height + (caption_h + legend_h).ceil() as u32;
    let mut pm =
        Pixmap::new(width, height).ok_or_else(|| format!("cannot make a {width} x {height} image"))?;
    let bg = Rgba::hex(style::BACKGROUND);
    pm.fill(Color::from_rgba8(bg.0, bg.1, bg.2, 255));
    let tx = |x: f64| ((x - s.min.0) * k + mg) as f32;
    let ty = |y: f64| ((s.max.1 - y) * k + mg) as f32;
    let paint_of = |c: Rgba| {
        let mut p = Paint::default();
        p.set_color_rgba8(c.0, c.1, c.2, (c.3 * 255.0).round() as u8);
        p.anti_alias = true;
        p
    };
    let draw = |pm: &mut Pixmap,
                path: tiny_skia::Path,
                fill: Option<Rgba>,
                stroke: Option<(Rgba, f64)>,
                dashed: bool| {
        if let Some(c) = fill {
            pm.fill_path(
                &path,
                &paint_of(c),
                FillRule::Winding,
                Transform::identity(),
                None,
            );
        }
        if let Some((c, w)) = stroke {
            let mut st = Stroke {
                width: (w * k) as f32,
                line_cap: LineCap::Round,
                line_join: LineJoin::Round,
                ..Stroke::default()
            };
            if dashed {
                st.dash = StrokeDash::new(vec![(0.3 * k) as f32, (0.2 * k) as f32], 0.0);
                st.line_cap = LineCap::Butt;
            }
            pm.stroke_path(&path, &paint_of(c), &st, Transform::identity(), None);
        }
    };
    for p in &s.prims {
        match p {
            Prim::Rect {
                x,
                y,
                w,
                h,
                fill,
                stroke,
            } => {
                let r = tiny_skia::Rect::from_xywh(tx(*x), ty(y + h), (w * k) as f32, (h * k) as f32);
                if let Some(r) = r {
                    draw(&mut pm, PathBuilder::from_rect(r), *fill, *stroke, false);
                }
            }
            Prim::Circle {
                x,
                y,
                r,
                fill,
                stroke,
                dashed,
            } => {
                if let Some(path) = PathBuilder::from_circle(tx(*x), ty(*y), (r * k) as f32) {
                    draw(&mut pm, path, *fill, *stroke, *dashed);
                }
            }
            Prim::Poly {
                pts,
                closed,
                fill,
                stroke,
            } => {
                let mut b = PathBuilder::new();
                for (i, (x, y)) in pts.iter().enumerate() {
                    if i == 0 {
                        b.move_to(tx(*x), ty(*y));
                    } else {
                        b.line_to(tx(*x), ty(*y));
                    }
                }
                if *closed {
                    b.close();
                }
                if let Some(path) = b.finish() {
                    draw(&mut pm, path, if *closed { *fill } else { None }, *stroke, false);
                }
            }
            Prim::Ring {
                x,
                y,
                r,
                width,
                colour,
                dash,
            } => {
                if let Some(path) = PathBuilder::from_circle(tx(*x), ty(*y), (r * k) as f32) {
                    let mut st = Stroke {
                        width: (width * k) as f32,
                        ..Stroke::default()
                    };
                    if let Some((a, b)) = dash {
                        st.dash = StrokeDash::new(vec![(a * k) as f32, (b * k) as f32], 0.0);
                    }
                    pm.stroke_path(&path, &paint_of(*colour), &st, Transform::identity(), None);
                }
            }
        }
    }
    if let Some(text) = &s.caption {
        caption_pixmap(&mut pm, text, k, arena_height as f64);
    }
    if let Some(lg) = legend {
        legend_pixmap(&mut pm, lg, arena_height as f64 + caption_h);
    }
    Ok(pm)
}

/// The scene as PNG bytes.
pub fn to_png(s: &Scene, width: u32) -> Result<Vec<u8>, String> {
    to_pixmap(s, width)?
        .encode_png()
        .map_err(|e| format!("cannot encode the PNG: {e}"))
}

/// Un-premultiplied RGBA bytes of a pixmap.
pub fn rgba(pm: &tiny_skia::Pixmap) -> Vec<u8> {
    let mut out = Vec::with_capacity(pm.data().len());
    for p in pm.pixels() {
        let c = p.demultiply();
        out.extend_from_slice(&[c.red(), c.green(), c.blue(), c.alpha()]);
    }
    out
}

/// Writes `text` with its left edge at `x` and its middle at `y` in the
/// 8 x 8 bitmap font (`font8x8`'s Basic Latin and Latin-1; characters it
/// lacks are drawn as `?`).
fn text_pixmap(pm: &mut tiny_skia::Pixmap, x: f64, y: f64, text: &str) {
    use font8x8::UnicodeFonts;
    let c = Rgba::hex(LEGEND_TEXT);
    let mut paint = tiny_skia::Paint::default();
    paint.set_color_rgba8(c.0, c.1, c.2, 255);
    let (x0, y0) = (x.round() as i32, (y - 4.0).round() as i32);
    for (i, ch) in text.chars().enumerate() {
        let glyph = font8x8::BASIC_FONTS
            .get(ch)
            .or_else(|| font8x8::LATIN_FONTS.get(ch))
            .or_else(|| font8x8::BASIC_FONTS.get('?'))
            .unwrap_or([0; 8]);
        for (row, bits) in glyph.iter().enumerate() {
            for col in 0..8 {
                if bits & (1 << col) != 0 {
                    let px = x0 + i as i32 * 8 + col;
                    let py = y0 + row as i32;
                    if let Some(r) = tiny_skia::Rect::from_xywh(px as f32, py as f32, 1.0, 1.0) {
                        pm.fill_rect(r, &paint, tiny_skia::Transform::identity(), None);
                    }
                }
            }
        }
    }
}

/// Draws the caption and the scale bar into `pm` below `top`.
fn caption_pixmap(pm: &mut tiny_skia::Pixmap, text: &str, k: f64, top: f64) {
    let c = caption_layout(text, k, pm.width(), top, 8.0);
    text_pixmap(pm, c.text.0, c.text.1, &c.text.2);
    text_pixmap(pm, c.label.0, c.label.1, &c.label.2);
    let (x0, x1, y) = c.bar;
    let mut b = tiny_skia::PathBuilder::new();
    b.move_to(x0 as f32, (y - 4.0) as f32);
    b.line_to(x0 as f32, (y + 2.0) as f32);
    b.line_to(x1 as f32, (y + 2.0) as f32);
    b.line_to(x1 as f32, (y - 4.0) as f32);
    if let Some(path) = b.finish() {
        let colour = Rgba::hex(LEGEND_TEXT);
        let mut paint = tiny_skia::Paint::default();
        paint.set_color_rgba8(colour.0, colour.1, colour.2, 255);
        let st = tiny_skia::Stroke {
            width: 1.5,
            ..tiny_skia::Stroke::default()
        };
        pm.stroke_path(&path, &paint, &st, tiny_skia::Transform::identity(), None);
    }
}

/// Draws the legend into `pm` below `top`, text in the 8 x 8 bitmap font.
fn legend_pixmap(pm: &mut tiny_skia::Pixmap, lg: &Legend, top: f64) {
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
            LegendItem::Text { x, y, text } => text_pixmap(pm, x, y, &text),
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
