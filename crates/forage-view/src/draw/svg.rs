//! A scene and its legend as an SVG document.

use super::caption::caption_layout;
use super::legend::{legend_layout, Legend, LegendItem, LEGEND_FONT, LEGEND_SWATCH, LEGEND_TEXT};
use super::scene::{Prim, Scene};
use super::{scale_for, strips, style, Rgba};

/// The scene as an SVG document `width` pixels wide.
pub fn to_svg(s: &Scene, width: u32, title: &str) -> String {
    let (k, mg, arena_height) = scale_for(s, width);
    let tx = |x: f64| (x - s.min.0) * k + mg;
    let ty = |y: f64| (s.max.1 - y) * k + mg;
    // The caption and the legend go in strips under the arena.
    let (caption_h, _) = strips(s, s.legend.as_ref(), width, arena_height, LEGEND_FONT * 0.6);
    let caption = s.caption.as_ref().map_or(String::new(), |text| {
        caption_svg(text, k, width, arena_height as f64)
    });
    let (legend, legend_h) = s.legend.as_ref().map_or((String::new(), 0.0), |lg| {
        legend_svg(lg, width, arena_height as f64 + caption_h)
    });
    let height = arena_height + (caption_h + legend_h).ceil() as u32;
    let mut o = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{width}\" height=\"{height}\" viewBox=\"0 0 {width} {height}\">\n<title>{}</title>\n<rect width=\"100%\" height=\"100%\" fill=\"{}\"/>\n",
        xml_escape(title),
        style::BACKGROUND
    );
    let paint = |fill: Option<Rgba>, stroke: Option<(Rgba, f64)>, dashed: bool| {
        let mut a = String::new();
        match fill {
            Some(c) => {
                a += &format!(" fill=\"{}\"", c.css());
                if c.3 < 1.0 {
                    a += &format!(" fill-opacity=\"{:.3}\"", c.3);
                }
            }
            None => a += " fill=\"none\"",
        }
        if let Some((c, w)) = stroke {
            a += &format!(" stroke=\"{}\" stroke-width=\"{:.2}\"", c.css(), w * k);
            if c.3 < 1.0 {
                a += &format!(" stroke-opacity=\"{:.3}\"", c.3);
            }
            a += " stroke-linecap=\"round\" stroke-linejoin=\"round\"";
            if dashed {
                a += &format!(" stroke-dasharray=\"{:.2} {:.2}\"", 0.3 * k, 0.2 * k);
            }
        }
        a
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
                o += &format!(
                    "<rect x=\"{:.2}\" y=\"{:.2}\" width=\"{:.2}\" height=\"{:.2}\"{}/>\n",
                    tx(*x),
                    ty(y + h),
                    w * k,
                    h * k,
                    paint(*fill, *stroke, false)
                )
            }
            Prim::Circle {
                x,
                y,
                r,
                fill,
                stroke,
                dashed,
            } => {
                o += &format!(
                    "<circle cx=\"{:.2}\" cy=\"{:.2}\" r=\"{:.2}\"{}/>\n",
                    tx(*x),
                    ty(*y),
                    r * k,
                    paint(*fill, *stroke, *dashed)
                )
            }
            Prim::Poly {
                pts,
                closed,
                fill,
                stroke,
            } => {
                let d: Vec<String> = pts
                    .iter()
                    .map(|(x, y)| format!("{:.2},{:.2}", tx(*x), ty(*y)))
                    .collect();
                let tag = if *closed { "polygon" } else { "polyline" };
                o += &format!(
                    "<{tag} points=\"{}\"{}/>\n",
                    d.join(" "),
                    paint(if *closed { *fill } else { None }, *stroke, false)
                )
            }
            Prim::Ring {
                x,
                y,
                r,
                width,
                colour,
                dash,
            } => {
                let dash = dash.map_or(String::new(), |(a, b)| {
                    format!(" stroke-dasharray=\"{:.2} {:.2}\"", a * k, b * k)
                });
                o += &format!(
                    "<circle class=\"ring\" cx=\"{:.2}\" cy=\"{:.2}\" r=\"{:.2}\" fill=\"none\" stroke=\"{}\" stroke-width=\"{:.2}\"{dash}/>\n",
                    tx(*x),
                    ty(*y),
                    r * k,
                    colour.css(),
                    width * k
                )
            }
        }
    }
    o += &caption;
    o += &legend;
    o += "</svg>\n";
    o
}

fn xml_escape(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;")
}

/// The caption line and the scale bar as SVG below `top`.
fn caption_svg(text: &str, k: f64, width: u32, top: f64) -> String {
    let c = caption_layout(text, k, width, top, LEGEND_FONT * 0.6);
    let (x0, x1, y) = c.bar;
    let tick = 4.0;
    format!(
        "<text class=\"caption\" x=\"{:.1}\" y=\"{:.1}\" font-family=\"sans-serif\" font-size=\"{LEGEND_FONT}\" fill=\"{LEGEND_TEXT}\">{}</text>\n\
         <text class=\"scale\" x=\"{:.1}\" y=\"{:.1}\" font-family=\"sans-serif\" font-size=\"{LEGEND_FONT}\" fill=\"{LEGEND_TEXT}\" text-anchor=\"end\">{}</text>\n\
         <path class=\"scale-bar\" d=\"M{x0:.1},{:.1}V{:.1}H{x1:.1}V{:.1}\" fill=\"none\" stroke=\"{LEGEND_TEXT}\" stroke-width=\"1.5\"/>\n",
        c.text.0,
        c.text.1 + LEGEND_FONT * 0.35,
        xml_escape(&c.text.2),
        x0 - 6.0,
        c.label.1 + LEGEND_FONT * 0.35,
        xml_escape(&c.label.2),
        y - tick,
        y + tick * 0.5,
        y - tick,
    )
}

/// The legend as SVG below `top`, and its height.
fn legend_svg(lg: &Legend, width: u32, top: f64) -> (String, f64) {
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
