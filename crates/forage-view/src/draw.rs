//! Drawing one frame: a display list of shapes in arena metres, turned into
//! SVG text or a PNG/GIF raster. The browser page (`assets/viewer.js`)
//! follows the same rules and colours; keep the two in step (the constants
//! here are mirrored in its `STYLE` object).

use crate::replay::{FrameState, Header, HEADING_STEPS, QUANTUM};
use forage_core::geom::Obstacle;
use forage_core::scenario::Shape;
use forage_core::world::PuckState;

/// An sRGB colour with alpha in 0..=1.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rgba(pub u8, pub u8, pub u8, pub f32);

impl Rgba {
    pub fn hex(s: &str) -> Rgba {
        let s = s.trim_start_matches('#');
        let p = |i: usize| {
            s.get(i..i + 2)
                .and_then(|h| u8::from_str_radix(h, 16).ok())
                .unwrap_or(128)
        };
        Rgba(p(0), p(2), p(4), 1.0)
    }
    pub fn alpha(self, a: f32) -> Rgba {
        Rgba(self.0, self.1, self.2, a)
    }
    fn css(self) -> String {
        format!("#{:02x}{:02x}{:02x}", self.0, self.1, self.2)
    }
}

/// The drawing rules shared with the page.
pub mod style {
    pub const BACKGROUND: &str = "#20242b";
    pub const FLOOR: &str = "#f4f1e8";
    pub const GRID: &str = "#e2ddcf";
    pub const WALL: &str = "#2b2f36";
    pub const OBSTACLE: &str = "#5d6572";
    pub const OBSTACLE_EDGE: &str = "#394049";
    /// Robots that take any kind.
    pub const ROBOT_ANY: &str = "#37474f";
    pub const ROBOT_FAILED: &str = "#b0b0b0";
    pub const HOME_ALL: &str = "#6d6d6d";
    pub const BASE: &str = "#8a8a8a";
    /// The ring of each behaviour (the robot's FSA state), in `Behaviour`
    /// order: its colour and whether it is dashed. The body shows the
    /// robot's speciality in its kind's colour (kinds default to the tab10
    /// palette), so the ring has a palette of its own with none of those
    /// hues: black = after a puck, white = carrying one home, yellow =
    /// picking up or putting in, light grey = not foraging; dashed =
    /// wandering (searching), solid = heading for what it has found.
    pub const BEHAVIOURS: [(&str, &str, bool); 8] = [
        ("Start", "#d0d0d0", true),
        ("WanderForObject", "#111111", true),
        ("MoveToObject", "#111111", false),
        ("PickUp", "#ffd600", false),
        ("WanderForHome", "#ffffff", true),
        ("MoveToHome", "#ffffff", false),
        ("PutIn", "#ffd600", true),
        ("Stop", "#d0d0d0", false),
    ];
    /// The thin outline around every robot, so white and grey rings show
    /// on the light floor.
    pub const ROBOT_EDGE: &str = "#263238";
    /// The body of the legend's ring swatches: a mid grey on which black,
    /// white and yellow rings all show.
    pub const LEGEND_RING_FILL: &str = "#8f969e";
    /// Dash and gap of a dashed ring, as fractions of the robot radius.
    pub const RING_DASH: (f64, f64) = (0.7, 0.45);
    /// Grid spacing, metres, in arenas up to `GRID_STEP * MAX_GRID_LINES`
    /// across; larger ones space the lines 10, 100, ... times wider
    /// ([`super::grid_step`]).
    pub const GRID_STEP: f64 = 5.0;
    /// The most grid lines drawn across an arena, each way.
    pub const MAX_GRID_LINES: f64 = 100.0;
    /// Trail length, simulated seconds.
    pub const TRAIL_SECONDS: f64 = 15.0;
    /// Width of the behaviour ring, as a fraction of the robot radius.
    pub const RING: f64 = 0.28;
}

/// The grid spacing for an arena `extent` metres across (its longer side):
/// [`style::GRID_STEP`] times the smallest power of ten that keeps it within
/// [`style::MAX_GRID_LINES`] lines, so a huge arena costs no more to draw
/// than a small one; no lines at all for an unbounded extent. viewer.js
/// has the same rule (`gridStep`).
pub fn grid_step(extent: f64) -> f64 {
    if !extent.is_finite() {
        return f64::INFINITY;
    }
    let lines = extent / style::GRID_STEP;
    if lines <= style::MAX_GRID_LINES {
        return style::GRID_STEP;
    }
    let mut step = style::GRID_STEP * 10f64.powi((lines / style::MAX_GRID_LINES).log10().ceil() as i32);
    // Rounding in log10 may leave it one power short.
    while extent / step > style::MAX_GRID_LINES {
        step *= 10.0;
    }
    step
}

pub fn behaviour_colour(name: &str) -> Rgba {
    behaviour_ring(name).0
}

/// The ring of a behaviour: its colour and whether it is dashed.
pub fn behaviour_ring(name: &str) -> (Rgba, bool) {
    style::BEHAVIOURS
        .iter()
        .find(|(b, _, _)| *b == name)
        .map_or((Rgba::hex("#d0d0d0"), true), |(_, c, d)| (Rgba::hex(c), *d))
}

#[derive(Clone, Debug, PartialEq)]
pub enum Prim {
    Rect {
        x: f64,
        y: f64,
        w: f64,
        h: f64,
        fill: Option<Rgba>,
        stroke: Option<(Rgba, f64)>,
    },
    Circle {
        x: f64,
        y: f64,
        r: f64,
        fill: Option<Rgba>,
        stroke: Option<(Rgba, f64)>,
        dashed: bool,
    },
    Poly {
        pts: Vec<(f64, f64)>,
        closed: bool,
        fill: Option<Rgba>,
        stroke: Option<(Rgba, f64)>,
    },
    /// A robot's state ring: a circle stroked `width` wide, dashed
    /// (dash, gap in metres) or solid.
    Ring {
        x: f64,
        y: f64,
        r: f64,
        width: f64,
        colour: Rgba,
        dash: Option<(f64, f64)>,
    },
}

/// The scene: the arena's bounds and the shapes, back to front, in metres
/// with y up.
pub struct Scene {
    pub min: (f64, f64),
    pub max: (f64, f64),
    pub prims: Vec<Prim>,
    /// What the robots' colours mean (drawn under the arena in SVG).
    pub legend: Option<Legend>,
}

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
enum LegendItem {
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
fn legend_layout(lg: &Legend, width: u32, top: f64, char_w: f64) -> (Vec<LegendItem>, f64) {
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

/// Draws the legend into `pm` below `top`, text in the 8 x 8 bitmap font
/// (`font8x8`; characters it lacks are drawn as `?`).
fn legend_pixmap(pm: &mut tiny_skia::Pixmap, lg: &Legend, top: f64) {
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

fn puck_outline(shape: Shape, x: f64, y: f64, r: f64) -> Option<Vec<(f64, f64)>> {
    match shape {
        Shape::Circle => None,
        Shape::Square => {
            let h = r * 0.88;
            Some(vec![
                (x - h, y - h),
                (x + h, y - h),
                (x + h, y + h),
                (x - h, y + h),
            ])
        }
        Shape::Triangle => {
            let k = r * 1.2;
            Some(
                (0..3)
                    .map(|i| {
                        let a = std::f64::consts::FRAC_PI_2 + i as f64 * std::f64::consts::TAU / 3.0;
                        (x + k * a.cos(), y + k * a.sin())
                    })
                    .collect(),
            )
        }
    }
}

fn puck_prim(shape: Shape, x: f64, y: f64, r: f64, fill: Rgba) -> Prim {
    let stroke = Some((Rgba(0, 0, 0, 0.45 * fill.3), r * 0.18));
    match puck_outline(shape, x, y, r) {
        None => Prim::Circle {
            x,
            y,
            r,
            fill: Some(fill),
            stroke,
            dashed: false,
        },
        Some(pts) => Prim::Poly {
            pts,
            closed: true,
            fill: Some(fill),
            stroke,
        },
    }
}

/// Builds the scene of one frame. `trails` holds, per robot, its recent
/// positions in metres (oldest first).
pub fn scene(h: &Header, f: &FrameState, trails: &[Vec<(f64, f64)>]) -> Scene {
    let [x0, y0, x1, y1] = h.arena;
    let mut p = Vec::new();
    let m = |v: i64| v as f64 * QUANTUM;
    let kind_colour = |k: u32| {
        h.kinds
            .get(k as usize)
            .map_or(Rgba::hex("#888888"), |k| Rgba::hex(&k.colour))
    };
    p.push(Prim::Rect {
        x: x0,
        y: y0,
        w: x1 - x0,
        h: y1 - y0,
        fill: Some(Rgba::hex(style::FLOOR)),
        stroke: None,
    });
    let grid = Rgba::hex(style::GRID);
    let step = grid_step((x1 - x0).max(y1 - y0));
    let mut gx = x0 + step;
    while gx < x1 - 1e-9 {
        p.push(Prim::Poly {
            pts: vec![(gx, y0), (gx, y1)],
            closed: false,
            fill: None,
            stroke: Some((grid, 0.05)),
        });
        gx += step;
    }
    let mut gy = y0 + step;
    while gy < y1 - 1e-9 {
        p.push(Prim::Poly {
            pts: vec![(x0, gy), (x1, gy)],
            closed: false,
            fill: None,
            stroke: Some((grid, 0.05)),
        });
        gy += step;
    }
    // Home base.
    p.push(Prim::Circle {
        x: h.start[0],
        y: h.start[1],
        r: h.robot_radius * 1.6,
        fill: None,
        stroke: Some((Rgba::hex(style::BASE), 0.08)),
        dashed: true,
    });
    // Homes, coloured by the kind they accept (grey for several or all).
    for home in &h.homes {
        let c = match &home.accepts {
            Some(ks) if ks.len() == 1 => kind_colour(ks[0] as u32),
            _ => Rgba::hex(style::HOME_ALL),
        };
        p.push(match home.rect {
            Some([x0, y0, x1, y1]) => Prim::Rect {
                x: x0,
                y: y0,
                w: x1 - x0,
                h: y1 - y0,
                fill: Some(c.alpha(0.18)),
                stroke: Some((c, 0.12)),
            },
            None => Prim::Circle {
                x: home.pos[0],
                y: home.pos[1],
                r: home.radius,
                fill: Some(c.alpha(0.18)),
                stroke: Some((c, 0.12)),
                dashed: false,
            },
        });
    }
    // Obstacles.
    for o in &f.obstacles {
        let fill = Some(Rgba::hex(style::OBSTACLE));
        let stroke = Some((Rgba::hex(style::OBSTACLE_EDGE), 0.08));
        p.push(match *o {
            Obstacle::Circle { centre, radius } => Prim::Circle {
                x: centre.x,
                y: centre.y,
                r: radius,
                fill,
                stroke,
                dashed: false,
            },
            Obstacle::Rect { rect } => Prim::Rect {
                x: rect.min.x,
                y: rect.min.y,
                w: rect.width(),
                h: rect.height(),
                fill,
                stroke,
            },
        });
    }
    // Trails.
    for (i, t) in trails.iter().enumerate() {
        if t.len() < 2 {
            continue;
        }
        let c = robot_colour(h, f.robots.get(i).and_then(|r| r.speciality));
        p.push(Prim::Poly {
            pts: t.clone(),
            closed: false,
            fill: None,
            stroke: Some((c.alpha(0.3), 0.09)),
        });
    }
    // Pucks on the ground and delivered ones (faded, in their home).
    for pk in &f.pucks {
        let c = kind_colour(pk.kind);
        let (a, claimed) = match pk.state {
            PuckState::Free => (1.0, false),
            PuckState::Claimed(_) => (1.0, true),
            PuckState::Delivered(_) => (0.35, false),
            PuckState::Carried(_) => continue,
        };
        let (x, y, r) = (m(pk.x), m(pk.y), pk.radius as f64);
        p.push(puck_prim(pk.shape, x, y, r, c.alpha(a)));
        if claimed {
            p.push(Prim::Circle {
                x,
                y,
                r: r + 0.18,
                fill: None,
                stroke: Some((Rgba::hex(style::WALL).alpha(0.6), 0.06)),
                dashed: true,
            });
        }
    }
    // Robots: body in the speciality colour, ring in the state's own
    // palette and dash (style::BEHAVIOURS), an outline, heading tick, the
    // carried puck at the gripper.
    for r in &f.robots {
        let (x, y) = (m(r.x), m(r.y));
        let rad = h.robot_radius;
        let a = r.heading as f64 / HEADING_STEPS * std::f64::consts::TAU;
        let body = if r.alive {
            robot_colour(h, r.speciality)
        } else {
            Rgba::hex(style::ROBOT_FAILED)
        };
        let beh = h.behaviours.get(r.state as usize).map_or("Start", |s| s.as_str());
        let (ring, dashed) = if r.alive {
            behaviour_ring(beh)
        } else {
            (Rgba::hex(style::ROBOT_FAILED), false)
        };
        p.push(Prim::Circle {
            x,
            y,
            r: rad * (1.0 - style::RING),
            fill: Some(body),
            stroke: None,
            dashed: false,
        });
        p.push(Prim::Ring {
            x,
            y,
            r: rad * (1.0 - style::RING / 2.0),
            width: rad * style::RING,
            colour: ring,
            dash: dashed.then_some((rad * style::RING_DASH.0, rad * style::RING_DASH.1)),
        });
        p.push(Prim::Circle {
            x,
            y,
            r: rad,
            fill: None,
            stroke: Some((Rgba::hex(style::ROBOT_EDGE).alpha(0.85), rad * 0.08)),
            dashed: false,
        });
        let tip = (x + a.cos() * rad * 0.85, y + a.sin() * rad * 0.85);
        p.push(Prim::Poly {
            pts: vec![(x, y), tip],
            closed: false,
            fill: None,
            stroke: Some((Rgba(255, 255, 255, 0.9), rad * 0.16)),
        });
        if !r.alive {
            let k = rad * 0.5;
            for (dx, dy) in [(k, k), (k, -k)] {
                p.push(Prim::Poly {
                    pts: vec![(x - dx, y - dy), (x + dx, y + dy)],
                    closed: false,
                    fill: None,
                    stroke: Some((Rgba(200, 30, 30, 1.0), rad * 0.18)),
                });
            }
        }
        if let Some(c) = r.carrying {
            if let Some(pk) = f.pucks.get(c as usize) {
                p.push(puck_prim(
                    pk.shape,
                    m(pk.x),
                    m(pk.y),
                    pk.radius as f64,
                    kind_colour(pk.kind),
                ));
            }
        }
    }
    p.push(Prim::Rect {
        x: x0,
        y: y0,
        w: x1 - x0,
        h: y1 - y0,
        fill: None,
        stroke: Some((Rgba::hex(style::WALL), 0.25)),
    });
    Scene {
        min: (x0, y0),
        max: (x1, y1),
        prims: p,
        legend: Some(Legend::of(h, f)),
    }
}

pub fn robot_colour(h: &Header, speciality: Option<u32>) -> Rgba {
    match speciality.and_then(|k| h.kinds.get(k as usize)) {
        Some(k) => Rgba::hex(&k.colour),
        None => Rgba::hex(style::ROBOT_ANY),
    }
}

/// Pixels per metre for an image `width` pixels wide (with a margin).
/// The most an image may be taller than it is wide: a tall, narrow arena
/// is drawn narrower than `width` rather than as an unbounded image.
pub const MAX_ASPECT: f64 = 4.0;

fn scale_for(s: &Scene, width: u32) -> (f64, f64, u32) {
    let margin = 8.0;
    let w = s.max.0 - s.min.0;
    let h = s.max.1 - s.min.1;
    let max_height = width as f64 * MAX_ASPECT;
    let k = ((width as f64 - 2.0 * margin) / w).min((max_height - 2.0 * margin) / h);
    let height = (h * k + 2.0 * margin).round().clamp(1.0, max_height) as u32;
    (k, margin, height)
}

/// The scene as an SVG document `width` pixels wide.
pub fn to_svg(s: &Scene, width: u32, title: &str) -> String {
    let (k, mg, arena_height) = scale_for(s, width);
    let tx = |x: f64| (x - s.min.0) * k + mg;
    let ty = |y: f64| (s.max.1 - y) * k + mg;
    // The legend goes in a strip under the arena.
    let (legend, legend_h) = s.legend.as_ref().map_or((String::new(), 0.0), |lg| {
        legend_svg(lg, width, arena_height as f64)
    });
    let height = arena_height + legend_h.ceil() as u32;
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
    o += &legend;
    o += "</svg>\n";
    o
}

fn xml_escape(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;")
}

/// The scene rasterised, `width` pixels wide.
pub fn to_pixmap(s: &Scene, width: u32) -> Result<tiny_skia::Pixmap, String> {
    render(s, width, s.legend.as_ref())
}

/// The scene rasterised with `legend` (a GIF keeps one legend for all its
/// frames, so they share one size).
fn render(s: &Scene, width: u32, legend: Option<&Legend>) -> Result<tiny_skia::Pixmap, String> {
    use tiny_skia::{
        Color, FillRule, LineCap, LineJoin, Paint, PathBuilder, Pixmap, Stroke, StrokeDash, Transform,
    };
    let (k, mg, arena_height) = scale_for(s, width);
    // The legend goes in a strip under the arena, as in the SVG.
    let legend_h = legend.map_or(0.0, |lg| legend_layout(lg, width, arena_height as f64, 8.0).1);
    let height = arena_height + legend_h.ceil() as u32;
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
    if let Some(lg) = legend {
        legend_pixmap(&mut pm, lg, arena_height as f64);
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

/// An animated GIF of scenes (all the same size), `delay_cs` hundredths of
/// a second per frame, looping.
pub fn to_gif(scenes: &[Scene], width: u32, delay_cs: u16) -> Result<Vec<u8>, String> {
    let mut out = Vec::new();
    let first = scenes.first().ok_or("no frames to animate")?;
    // One legend for every frame: all the specialities and states shown.
    let mut legend: Option<Legend> = None;
    for lg in scenes.iter().filter_map(|s| s.legend.as_ref()) {
        let all = legend.get_or_insert_with(|| Legend {
            bodies: Vec::new(),
            rings: Vec::new(),
        });
        for b in &lg.bodies {
            if !all.bodies.contains(b) {
                all.bodies.push(b.clone());
            }
        }
        for r in &lg.rings {
            if !all.rings.contains(r) {
                all.rings.push(r.clone());
            }
        }
    }
    let (_, _, arena_height) = scale_for(first, width);
    let height = arena_height
        + legend
            .as_ref()
            .map_or(0.0, |lg| legend_layout(lg, width, arena_height as f64, 8.0).1)
            .ceil() as u32;
    let (w16, h16) = (
        u16::try_from(width).map_err(|_| "the GIF is too wide")?,
        u16::try_from(height).map_err(|_| "the GIF is too tall")?,
    );
    {
        let mut enc = gif::Encoder::new(&mut out, w16, h16, &[]).map_err(|e| e.to_string())?;
        enc.set_repeat(gif::Repeat::Infinite).map_err(|e| e.to_string())?;
        for s in scenes {
            let pm = render(s, width, legend.as_ref())?;
            if (pm.width(), pm.height()) != (width, height) {
                return Err("the GIF's frames differ in size".into());
            }
            let mut px = rgba(&pm);
            let mut fr = gif::Frame::from_rgba_speed(w16, h16, &mut px, 20);
            fr.delay = delay_cs;
            enc.write_frame(&fr).map_err(|e| e.to_string())?;
        }
    }
    Ok(out)
}

#[cfg(test)]
mod grid_tests {
    use super::{grid_step, style};

    #[test]
    fn grid_lines_stay_few_whatever_the_arena() {
        assert_eq!(grid_step(31.0), 5.0);
        assert_eq!(grid_step(500.0), 5.0);
        assert_eq!(grid_step(501.0), 50.0);
        assert_eq!(grid_step(3999.0), 50.0);
        assert_eq!(grid_step(1e7), 500_000.0);
        for extent in [1.0, 77.7, 5e4, 1.23e9, 1e308, f64::MAX] {
            let step = grid_step(extent);
            assert!(extent / step <= style::MAX_GRID_LINES, "{extent}: {step}");
            assert!(
                step == 5.0 || extent / step > style::MAX_GRID_LINES / 10.0,
                "{extent}: {step}"
            );
        }
        assert_eq!(grid_step(f64::INFINITY), f64::INFINITY);
    }
}
