//! From an overlay's statements to what forage models: the arena, the start,
//! kinds, homes, pucks and obstacles, each remembering the overlay line it
//! came from; everything else becomes a warning naming its line.

use super::lex::{Key, Pos};
use super::parse::{Body, Num, Pt, Statement};
use super::walls::{self, Segment, Source};
use super::{Boundaries, ImportOptions};
use crate::limits::Limits;
use forage_core::scenario::defaults;

/// MissionLab's mission area when an overlay gives none (its console's
/// default, 1000 x 1000 m).
pub const DEFAULT_AREA: f64 = 1000.0;
/// MissionLab's default diameters: an object written with a negative one,
/// an ATTRACTOR and a BASKET written without one.
pub const DEFAULT_OBJECT_DIAMETER: f64 = 0.2;
pub const DEFAULT_BASKET_DIAMETER: f64 = 0.4;
/// MissionLab's default GAP width, metres.
pub const DEFAULT_GAP_WIDTH: f64 = 40.0;
/// The radius of a home made up for an overlay without a container, at
/// most (forage's default home radius).
pub const MADE_UP_HOME_RADIUS: f64 = 1.5;

/// A warning: where, and what happened to the construct. Warnings with the
/// same text are reported once, with the other lines listed.
#[derive(Clone, Debug, PartialEq)]
pub struct Warning {
    pub at: Pos,
    pub text: String,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Kind {
    pub name: String,
    /// `#rrggbb` for a colour forage's palette does not have by name.
    pub colour: Option<&'static str>,
}

/// A disc (home, puck) and the line it came from.
#[derive(Clone, Debug, PartialEq)]
pub struct Disc {
    pub kind: usize,
    pub x: f64,
    pub y: f64,
    pub r: f64,
    pub line: usize,
    /// What it was in the overlay (`OBJECT ... MOVABLE`, `BASKET`, ...).
    pub from: &'static str,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Shape {
    Circle { x: f64, y: f64, r: f64 },
    Rect { x0: f64, y0: f64, x1: f64, y1: f64 },
}

#[derive(Clone, Debug, PartialEq)]
pub struct Obstacle {
    pub shape: Shape,
    pub line: usize,
    /// What it was in the overlay (`OBSTACLE`, `WALL`, `BOUNDARY`).
    pub from: &'static str,
}

#[derive(Clone, Debug, Default)]
pub struct World {
    pub width: f64,
    pub height: f64,
    /// The MISSION-AREA line (0 when absent).
    pub area_line: usize,
    pub scenario: Option<String>,
    pub site: Option<String>,
    /// The start and its line.
    pub start: Option<(f64, f64, usize)>,
    pub kinds: Vec<Kind>,
    pub homes: Vec<Disc>,
    pub pucks: Vec<Disc>,
    pub obstacles: Vec<Obstacle>,
    /// Whether the one home was made up (at the start: the overlay has no
    /// container).
    pub made_up_home: bool,
    pub warnings: Vec<Warning>,
}

/// A refusal at a position.
pub type Error = (Pos, String);

/// What `statements` become under `opts` (slanted walls coarse enough for
/// `limits`); the errors are the overlay's values forage cannot take (a
/// zero radius, a colour that cannot name a kind, an arena over the limit).
pub fn build(statements: &[Statement], opts: &ImportOptions, limits: &Limits) -> Result<World, Vec<Error>> {
    let mut w = World {
        width: DEFAULT_AREA,
        height: DEFAULT_AREA,
        ..World::default()
    };
    let mut errs: Vec<Error> = Vec::new();
    let mut segments: Vec<Segment> = Vec::new();
    let mut openings: Vec<(Pt, Pt, Pos, &'static str)> = Vec::new();
    let mut starts: Vec<Pos> = Vec::new();
    for s in statements {
        let kw = s.key.spelling();
        match (&s.body, s.key) {
            (Body::MissionArea(width, height), _) => {
                for (v, what) in [(width, "width"), (height, "height")] {
                    if v.v <= 0.0 {
                        errs.push((v.at, format!("`MISSION-AREA`: the {what} must be greater than 0 m, got {:?}", v.v)));
                    }
                    // Refused here, before any wall is laid across it.
                    if v.v > limits.side {
                        errs.push((
                            v.at,
                            format!(
                                "`MISSION-AREA`: the {what}, {:?} m, is above forage's limit of {} m for the arena's side; make it smaller, or pass --allow-large if this machine can take it",
                                v.v, limits.side
                            ),
                        ));
                    }
                }
                if w.area_line > 0 {
                    let text = format!("`MISSION-AREA` again (first on line {}): the last one is used, as in MissionLab", w.area_line);
                    warn(&mut w, s.at, text);
                }
                (w.width, w.height, w.area_line) = (width.v, height.v, s.at.line);
            }
            (Body::Name(n), Key::Scenario) => w.scenario = Some(n.clone()),
            (Body::Name(n), Key::Site) => w.site = Some(n.clone()),
            (Body::Numbers(_), Key::Origin) => {}
            (_, Key::Heading) => warn(&mut w, s.at, "`HEADING` (the map's compass heading, which MissionLab gives its robots): forage robots have no compass; not imported".into()),
            (_, Key::GlobalRefPoint) => warn(&mut w, s.at, "`GLOBAL_REF_POINT` (a latitude and longitude for the map): forage has no geography; not imported".into()),
            (_, Key::LoadMap) => warn(&mut w, s.at, "`LOAD-MAP` (a background map image): forage does not draw map images; not imported".into()),
            (_, Key::Heightmap) => warn(&mut w, s.at, "`HEIGHTMAP` (terrain heights): forage's world is flat; not imported".into()),
            (_, Key::Set | Key::Scale) => warn(&mut w, s.at, format!("`{kw}` (a display setting of MissionLab's console): not imported")),
            (_, Key::WaypointFile) => warn(&mut w, s.at, "`WAYPOINT-FILE` (waypoints for MissionLab's robots): forage does not model waypoints; not imported".into()),
            (_, Key::Aa | Key::Atk | Key::Axis | Key::Bp | Key::Obj) => warn(
                &mut w,
                s.at,
                format!("`{kw}` ({}, a labelled region MissionLab draws): forage does not model labelled regions; not imported", region_name(s.key)),
            ),
            (_, Key::Pl | Key::Ldlc) => warn(
                &mut w,
                s.at,
                format!("`{kw}` ({}, a labelled line MissionLab draws): forage does not model labelled lines; not imported", region_name(s.key)),
            ),
            (_, Key::Room | Key::Hallway) => warn(
                &mut w,
                s.at,
                format!("`{kw}` (a labelled region for MissionLab's room and hallway perception; the walls around it are WALL or BOUNDARY lines): forage does not model it; not imported"),
            ),
            (Body::Point { name, at, .. }, Key::Pp | Key::Sp) => {
                if label(name) == opts.start {
                    if let Some(first) = starts.first() {
                        warn(&mut w, s.at, format!("`{}` named again (first on line {}): the last one is the start, as in MissionLab", opts.start, first.line));
                    }
                    starts.push(s.at);
                    w.start = Some((at.x, at.y, s.at.line));
                } else {
                    warn(
                        &mut w,
                        s.at,
                        format!("`{kw}` (a labelled point other than the start, `{}`): forage does not model labelled points; not imported", opts.start),
                    );
                }
            }
            (Body::Measure { name, points, width }, Key::Boundary | Key::Wall) => {
                let zone = ["WeatherZone", "NoFlyZone", "NoCommZone"]
                    .into_iter()
                    .find(|z| name.contains(z));
                if let Some(z) = zone {
                    warn(&mut w, s.at, format!("`BOUNDARY` named `{z}` (a zone MissionLab gives weather, no-fly or no-communication rules): forage does not model zones; not imported"));
                    continue;
                }
                if s.key == Key::Boundary && opts.boundaries == Boundaries::Drawn {
                    warn(&mut w, s.at, "`BOUNDARY` (a line MissionLab draws but its robots do not sense): not imported (--boundaries drawn)".into());
                    continue;
                }
                if let Some(h) = width {
                    warn(&mut w, h.at, "`WALL` height (for MissionLab's 3-D view): forage's world is flat; ignored".into());
                }
                if points.len() == 1 {
                    warn(&mut w, s.at, format!("`{kw}` with a single point: no line to import"));
                }
                let source = if s.key == Key::Wall { Source::Wall } else { Source::Boundary };
                for pair in points.windows(2) {
                    segments.push(Segment {
                        a: (pair[0].x, pair[0].y),
                        b: (pair[1].x, pair[1].y),
                        at: pair[0].at,
                        line: s.at.line,
                        source,
                    });
                }
            }
            (Body::Measure { points, .. }, Key::Door) => {
                if points.len() == 1 {
                    warn(&mut w, s.at, "`DOOR` with a single point: no opening to make".into());
                }
                for pair in points.windows(2) {
                    openings.push((pair[0], pair[1], s.at, "DOOR"));
                }
            }
            (Body::Gap { a, b, width, .. }, _) => {
                let wd = match width {
                    Some(v) if v.v >= 0.0 => v.v,
                    _ => DEFAULT_GAP_WIDTH,
                };
                let (dx, dy) = (b.x - a.x, b.y - a.y);
                let len = dx.hypot(dy);
                if len == 0.0 {
                    warn(&mut w, s.at, "`GAP` whose two points coincide: no direction for the opening; not imported".into());
                    continue;
                }
                // The opening runs across the gap's line, `wd` long, centred.
                let (nx, ny) = (-dy / len * wd / 2.0, dx / len * wd / 2.0);
                let (mx, my) = ((a.x + b.x) / 2.0, (a.y + b.y) / 2.0);
                openings.push((
                    Pt { x: mx - nx, y: my - ny, at: a.at },
                    Pt { x: mx + nx, y: my + ny, at: a.at },
                    s.at,
                    "GAP",
                ));
            }
            (Body::Obstacle { at, radius, height }, _) => {
                if radius.v <= 0.0 {
                    errs.push((radius.at, format!("`OBSTACLE`: the radius must be greater than 0 m, got {:?}", radius.v)));
                    continue;
                }
                if let Some(h) = height {
                    warn(&mut w, h.at, "`OBSTACLE` height (for MissionLab's 3-D view): forage's world is flat; ignored".into());
                }
                circle_obstacle(&mut w, at, radius.v, s.at);
            }
            (Body::Object { at, diameter, style, colour, colour_at }, _) => {
                if *style == Key::Fixed {
                    warn(&mut w, s.at, "`OBJECT ... FIXED` (a landmark MissionLab's robots see by colour but neither pick up nor avoid): forage has no landmarks; not imported".into());
                    continue;
                }
                let d = object_diameter(&mut w, &mut errs, diameter, s.at);
                let Some(d) = d else { continue };
                match kind_of(&mut w, colour, *colour_at) {
                    Ok(k) if *style == Key::Container => place(&mut w, true, k, at, d / 2.0, s.at.line, "OBJECT ... CONTAINER"),
                    Ok(k) => place(&mut w, false, k, at, d / 2.0, s.at.line, "OBJECT ... MOVABLE"),
                    Err(e) => errs.push(e),
                }
            }
            (Body::Thing { at, diameter }, Key::Basket | Key::Attractor) => {
                let (colour, default) = if s.key == Key::Basket {
                    ("green", DEFAULT_BASKET_DIAMETER)
                } else {
                    ("orange", DEFAULT_OBJECT_DIAMETER)
                };
                let d = match diameter {
                    Some(v) if v.v > 0.0 => v.v,
                    Some(v) if v.v == 0.0 => {
                        errs.push((v.at, format!("`{kw}`: the diameter must be greater than 0 m, got 0")));
                        continue;
                    }
                    _ => default,
                };
                let k = kind_of(&mut w, colour, s.at).unwrap_or(0);
                place(&mut w, s.key == Key::Basket, k, at, d / 2.0, s.at.line, if s.key == Key::Basket { "BASKET" } else { "ATTRACTOR" });
            }
            _ => warn(&mut w, s.at, format!("`{kw}`: not imported")),
        }
    }
    if !errs.is_empty() {
        return Err(errs);
    }
    if w.area_line == 0 {
        w.warnings.push(Warning {
            at: Pos { line: 1, column: 1 },
            text: format!("no `MISSION-AREA W H`: MissionLab's default mission area, {DEFAULT_AREA} x {DEFAULT_AREA} m, is the arena"),
        });
    }
    // Boundaries give way where the start or an object lies on them.
    let r = robot_radius(opts);
    let start = w
        .start
        .map_or((defaults::START.x, defaults::START.y), |(x, y, _)| (x, y));
    let mut clear: Vec<(f64, f64, f64)> = vec![(start.0, start.1, r)];
    clear.extend(w.homes.iter().chain(&w.pucks).map(|d| (d.x, d.y, d.r)));
    walls::add(&mut w, &segments, &openings, &clear, opts, limits.obstacles);
    finish(&mut w, opts);
    Ok(w)
}

/// The robots' radius: `--robot-radius`, else forage's default.
pub fn robot_radius(opts: &ImportOptions) -> f64 {
    opts.robot_radius.unwrap_or(defaults::body().radius)
}

fn warn(w: &mut World, at: Pos, text: String) {
    w.warnings.push(Warning { at, text });
}

/// What an AA, ATK, AXIS, BP, OBJ, PL or LD/LC is called.
fn region_name(k: Key) -> &'static str {
    match k {
        Key::Aa => "an assembly area",
        Key::Atk => "an attack position",
        Key::Axis => "an axis of advance",
        Key::Bp => "a battle position",
        Key::Obj => "an objective",
        Key::Pl => "a phase line",
        _ => "a line of departure",
    }
}

/// A measure's name without the `*` that tells MissionLab not to draw it.
pub fn label(name: &str) -> &str {
    name.strip_suffix('*').unwrap_or(name)
}

fn object_diameter(w: &mut World, errs: &mut Vec<Error>, d: &Num, at: Pos) -> Option<f64> {
    if d.v < 0.0 {
        w.warnings.push(Warning {
            at,
            text: format!("`OBJECT` with a negative diameter: MissionLab's default, {DEFAULT_OBJECT_DIAMETER} m, is used"),
        });
        return Some(DEFAULT_OBJECT_DIAMETER);
    }
    if d.v == 0.0 {
        errs.push((
            d.at,
            "`OBJECT`: the diameter must be greater than 0 m, got 0".into(),
        ));
        return None;
    }
    Some(d.v)
}

fn place(w: &mut World, home: bool, kind: usize, at: &Pt, r: f64, line: usize, from: &'static str) {
    let d = Disc {
        kind,
        x: at.x,
        y: at.y,
        r,
        line,
        from,
    };
    if home {
        w.homes.push(d);
    } else {
        w.pucks.push(d);
    }
}

/// The kind an object's colour names (made when first seen): the colour in
/// lower case without spaces (`"Light Blue"` is `lightblue`, X11's name).
fn kind_of(w: &mut World, colour: &str, at: Pos) -> Result<usize, Error> {
    let name: String = colour
        .chars()
        .filter(|c| !c.is_whitespace())
        .flat_map(char::to_lowercase)
        .collect();
    let valid = !name.is_empty()
        && name != "all"
        && name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_');
    if !valid {
        return Err((
            at,
            format!("the colour `{colour}` cannot name a forage kind; use a colour name made of letters, digits, `-` and `_` (not `all`)"),
        ));
    }
    if let Some(i) = w.kinds.iter().position(|k| k.name == name) {
        return Ok(i);
    }
    let colour = super::colours::hex(&name);
    if colour.is_none() && !super::colours::in_palette(&name) {
        w.warnings.push(Warning {
            at,
            text: format!("the colour `{name}` is not one forage knows by name: its kind is drawn in forage's palette colour"),
        });
    }
    w.kinds.push(Kind { name, colour });
    Ok(w.kinds.len() - 1)
}

/// An OBSTACLE: a circle, if it lies inside the mission area.
fn circle_obstacle(w: &mut World, at: &Pt, r: f64, kw: Pos) {
    let (wd, ht) = (w.width, w.height);
    let inside = at.x - r >= 0.0 && at.y - r >= 0.0 && at.x + r <= wd && at.y + r <= ht;
    if inside {
        w.obstacles.push(Obstacle {
            shape: Shape::Circle { x: at.x, y: at.y, r },
            line: kw.line,
            from: "OBSTACLE",
        });
        return;
    }
    let apart = at.x + r <= 0.0 || at.y + r <= 0.0 || at.x - r >= wd || at.y - r >= ht;
    if apart {
        w.warnings.push(Warning {
            at: kw,
            text: "`OBSTACLE` outside the mission area: not imported".into(),
        });
        return;
    }
    // Across the edge: forage's circles lie wholly inside the arena, so
    // the part inside becomes the circle's bounding square, cut at the edge.
    let (x0, y0, x1, y1) = (
        (at.x - r).max(0.0),
        (at.y - r).max(0.0),
        (at.x + r).min(wd),
        (at.y + r).min(ht),
    );
    w.obstacles.push(Obstacle {
        shape: Shape::Rect { x0, y0, x1, y1 },
        line: kw.line,
        from: "OBSTACLE",
    });
    w.warnings.push(Warning {
        at: kw,
        text: "`OBSTACLE` across the edge of the mission area: the part inside is imported as the circle's bounding square cut at the edge (forage's circles lie wholly inside the arena)".into(),
    });
}

/// Room kept beyond a robot's radius at the start, metres.
const START_SLACK: f64 = 0.05;
/// How far the start may be moved to find room for a robot, metres.
const START_SEARCH: f64 = 10.0;

/// The nearest point to (x, y), on a centimetre grid, at least `room` from
/// every obstacle and the arena's edge: searched on rings 5 cm apart out to
/// [`START_SEARCH`], at most 96 points a ring.
fn free_place(w: &World, x: f64, y: f64, room: f64) -> Option<(f64, f64)> {
    let ring = 0.05;
    // Only the obstacles the search can reach matter.
    let reach = START_SEARCH + room;
    let near = World {
        obstacles: w
            .obstacles
            .iter()
            .filter(|o| walls::surface(o, x, y) <= reach)
            .cloned()
            .collect(),
        ..World {
            width: w.width,
            height: w.height,
            ..World::default()
        }
    };
    let cm = |v: f64| (v * 100.0).round() / 100.0;
    // On the first ring with room, the point nearest (x, y) once rounded.
    (1..=(START_SEARCH / ring) as usize).find_map(|i| {
        let rho = i as f64 * ring;
        let n = (8 * i).min(96);
        (0..n)
            .map(|j| {
                let a = j as f64 / n as f64 * std::f64::consts::TAU;
                (cm(x + rho * a.cos()), cm(y + rho * a.sin()))
            })
            .filter(|&(px, py)| walls::clearance(&near, px, py) >= room)
            .min_by(|a, b| (a.0 - x).hypot(a.1 - y).total_cmp(&(b.0 - x).hypot(b.1 - y)))
    })
}

/// What forage needs that the overlay may lack: room at the start, a
/// kind, a home, pucks.
fn finish(w: &mut World, opts: &ImportOptions) {
    let at = Pos { line: 1, column: 1 };
    let r = robot_radius(opts);
    let (sx, sy, line) = match w.start {
        Some(s) => s,
        None => {
            w.warnings.push(Warning {
                at,
                text: format!(
                    "no `PP {} X Y`: the robots start at forage's default start ({}, {})",
                    opts.start,
                    super::write::num(defaults::START.x),
                    super::write::num(defaults::START.y)
                ),
            });
            (defaults::START.x, defaults::START.y, 0)
        }
    };
    // MissionLab's robots have no body; forage's need room at the start.
    if walls::clearance(w, sx, sy) < r + START_SLACK {
        if let Some((x, y)) = free_place(w, sx, sy, r + START_SLACK) {
            w.warnings.push(Warning {
                at: Pos { line: line.max(1), column: 1 },
                text: format!(
                    "the start ({}, {}) has no room for a robot of radius {} m (MissionLab's robots have no body): moved {} m to ({}, {}), the nearest place with room",
                    super::write::num(sx),
                    super::write::num(sy),
                    super::write::num(r),
                    super::write::num(((x - sx).hypot(y - sy) * 100.0).round() / 100.0),
                    super::write::num(x),
                    super::write::num(y)
                ),
            });
            w.start = Some((x, y, line));
        }
    }
    if w.kinds.is_empty() {
        w.kinds.push(Kind {
            name: "orange".into(),
            colour: None,
        });
    }
    if w.homes.is_empty() {
        // A home where the robots start (their home base in MissionLab's
        // missions), as large as fits up to forage's default.
        let (x, y) = w
            .start
            .map_or((defaults::START.x, defaults::START.y), |(x, y, _)| (x, y));
        // Clear of every obstacle (a home may not touch one).
        let r = ((walls::clearance(w, x, y) - START_SLACK) * 100.0).floor() / 100.0;
        // (At least a centimetre: a start with no room is refused anyway.)
        let r = r.clamp(0.01, MADE_UP_HOME_RADIUS);
        w.homes.push(Disc {
            kind: 0,
            x,
            y,
            r,
            line: w.start.map_or(0, |s| s.2),
            from: "the start",
        });
        w.made_up_home = true;
        w.warnings.push(Warning {
            at,
            text: format!(
                "no `OBJECT X Y D CONTAINER COLOUR`: forage needs a home, so one of radius {} m is made at the start ({}, {}), accepting every kind",
                super::write::num(r),
                super::write::num(x),
                super::write::num(y)
            ),
        });
    }
    if w.pucks.is_empty() {
        w.warnings.push(Warning {
            at,
            text: "no `OBJECT X Y D MOVABLE COLOUR`: the scenario has no pucks to forage (an empty `[[pucks]]` group); add a group to give the robots work".into(),
        });
    }
}
