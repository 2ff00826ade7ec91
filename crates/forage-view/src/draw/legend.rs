//! The key under an image: a disc per speciality (the robots' body
//! colours) and a ring per state, laid out in rows once for the SVG and
//! the raster to draw.

use super::{behaviour_ring, robot_colour, Rgba};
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
    /// header's machine, in state order, each with its behaviour's ring
    /// (the panel and the tooltips name the state, so the key does too).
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
        let mut rings: Vec<(String, Rgba, bool)> = Vec::new();
        for (state, behaviour) in h.states.iter().zip(&h.behaviours) {
            if rings.iter().any(|(s, _, _)| s == state) {
                continue;
            }
            let (colour, dashed) = behaviour_ring(behaviour);
            rings.push((state.clone(), colour, dashed));
        }
        Legend { bodies, rings }
    }
}

/// Font size and row height of the SVG legend, pixels.
pub(super) const LEGEND_FONT: f64 = 11.0;
pub(super) const LEGEND_ROW: f64 = 20.0;
/// Swatch radius in the legend, pixels.
pub(super) const LEGEND_SWATCH: f64 = 5.5;
pub(super) const LEGEND_TEXT: &str = "#d8dde3";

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
