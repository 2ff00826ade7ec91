//! Statements of an overlay, by MissionLab's grammar: a header (SCENARIO,
//! SITE, ORIGIN, MISSION-AREA, ...), the line `CONTROL MEASURES:`, then
//! control measures and objects. A statement ends where the next keyword
//! begins, so a BOUNDARY's points may run over many lines; a list of
//! points takes numbers two by two, and one number left over is the
//! statement's optional width (or height, or diameter).
//!
//! Coordinates are shifted by ORIGIN as MissionLab shifts them: a plain
//! `X Y` adds the origin, a `UTM LAT a LON b` point subtracts it.

use super::lex::{describe, Key, Pos, Tok};
use super::utm;

/// A number and where it was written.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Num {
    pub v: f64,
    pub at: Pos,
}

/// A point in the mission area's metres (origin applied).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pt {
    pub x: f64,
    pub y: f64,
    pub at: Pos,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Statement {
    /// Where its keyword is.
    pub at: Pos,
    pub key: Key,
    pub body: Body,
}

#[derive(Clone, Debug, PartialEq)]
pub enum Body {
    /// SCENARIO, SITE, LOAD-MAP, WAYPOINT-FILE, HEIGHTMAP: a name (the
    /// file name of HEIGHTMAP; its four numbers are not kept).
    Name(String),
    /// ORIGIN (already applied to the points), GLOBAL_REF_POINT, HEADING,
    /// SET ZOOM-FACTOR, SCALE: their numbers.
    Numbers(Vec<Num>),
    MissionArea(Num, Num),
    /// AA ATK AXIS BP OBJ BOUNDARY LDLC PL WALL ROOM DOOR: a name, points
    /// and an optional width (a WALL's height).
    Measure {
        name: String,
        points: Vec<Pt>,
        width: Option<Num>,
    },
    Hallway {
        name: String,
        centerline: Vec<Pt>,
        width: Num,
        extents: Vec<Pt>,
    },
    Gap {
        name: String,
        a: Pt,
        b: Pt,
        width: Option<Num>,
    },
    /// PP (with an optional diameter) and SP.
    Point {
        name: String,
        at: Pt,
        diameter: Option<Num>,
    },
    Obstacle {
        at: Pt,
        radius: Num,
        height: Option<Num>,
    },
    /// OBJECT X Y DIAMETER MOVABLE|FIXED|CONTAINER COLOUR.
    Object {
        at: Pt,
        diameter: Num,
        style: Key,
        colour: String,
        colour_at: Pos,
    },
    /// BASKET and ATTRACTOR: a point and an optional diameter.
    Thing {
        at: Pt,
        diameter: Option<Num>,
    },
}

/// A refusal: where, and what is wrong and what would be valid.
pub type Error = (Pos, String);

/// The statements of `tokens`, or every error found (after an error the
/// reader skips to the next keyword that starts a statement).
pub fn statements(tokens: &[(Pos, Tok)], end: Pos) -> Result<Vec<Statement>, Vec<Error>> {
    let mut p = Parser {
        toks: tokens,
        i: 0,
        end,
        origin: (0.0, 0.0),
    };
    let mut out = Vec::new();
    let mut errs = Vec::new();
    let mut control: Option<Pos> = None;
    let mut header = 0usize;
    while let Some((at, tok)) = p.peek().cloned() {
        let Tok::Key(key) = tok else {
            errs.push((
                at,
                format!("{} where a statement should begin; a statement begins with a keyword such as MISSION-AREA, OBSTACLE, WALL, BOUNDARY or OBJECT", describe(&tok)),
            ));
            p.recover();
            continue;
        };
        if key == Key::ControlMeasures {
            p.i += 1;
            if let Some(first) = control {
                errs.push((
                    at,
                    format!(
                        "a second `CONTROL MEASURES:` (the first is on line {}); an overlay has one",
                        first.line
                    ),
                ));
            } else if header == 0 {
                errs.push((at, "`CONTROL MEASURES:` before any header statement; MissionLab wants at least one of MISSION-AREA, SCENARIO, SITE, ORIGIN, HEADING, LOAD-MAP, ... first".into()));
            }
            control.get_or_insert(at);
            continue;
        }
        let Some(is_header) = section(key) else {
            errs.push((
                at,
                format!("the keyword `{}` cannot begin a statement", key.spelling()),
            ));
            p.recover();
            continue;
        };
        match (is_header, control) {
            (true, Some(c)) => errs.push((
                at,
                format!("`{}` belongs to the header, before `CONTROL MEASURES:` (line {}); move it up", key.spelling(), c.line),
            )),
            (false, None) => errs.push((
                at,
                format!("`{}` before `CONTROL MEASURES:`; MissionLab reads control measures and objects only after that line: add it above this one", key.spelling()),
            )),
            _ => {}
        }
        p.i += 1;
        match p.body(key) {
            Ok(body) => {
                header += usize::from(is_header);
                out.push(Statement { at, key, body });
            }
            Err(e) => {
                errs.push(e);
                p.recover();
            }
        }
    }
    match control {
        None if errs.is_empty() => errs.push((
            end,
            "no `CONTROL MEASURES:` line; an overlay is a header (MISSION-AREA W H, ...), then `CONTROL MEASURES:`, then the obstacles, walls and objects".into(),
        )),
        Some(c) if errs.is_empty() && !out.iter().any(|s| section(s.key) == Some(false)) => errs.push((
            c,
            "nothing after `CONTROL MEASURES:`; MissionLab wants at least one statement there (e.g. `PP StartPlace X Y`)".into(),
        )),
        _ => {}
    }
    if errs.is_empty() {
        Ok(out)
    } else {
        Err(errs)
    }
}

/// Whether a keyword begins a header statement (`Some(true)`), a control
/// measure (`Some(false)`) or no statement.
fn section(k: Key) -> Option<bool> {
    use Key::*;
    match k {
        Scenario | Site | Origin | GlobalRefPoint | Heading | MissionArea | LoadMap | Set | Scale
        | Heightmap => Some(true),
        Aa | Atk | Axis | Boundary | Attractor | Object | Basket | Bp | Gap | Ldlc | Obj | Obstacle | Pl
        | Pp | Sp | Wall | Room | Door | Hallway | WaypointFile => Some(false),
        ControlMeasures | Lat | Lon | Utm | Centerline | Width | Extents | Movable | Fixed | Container
        | ZoomFactor => None,
    }
}

struct Parser<'a> {
    toks: &'a [(Pos, Tok)],
    i: usize,
    /// Where the text ends (for "expected ..., got the end of the file").
    end: Pos,
    origin: (f64, f64),
}

impl Parser<'_> {
    fn peek(&self) -> Option<&(Pos, Tok)> {
        self.toks.get(self.i)
    }

    fn peek_at(&self, k: usize) -> Option<&Tok> {
        self.toks.get(self.i + k).map(|(_, t)| t)
    }

    fn here(&self) -> Pos {
        self.peek().map_or(self.end, |(p, _)| *p)
    }

    /// Skips to the next keyword that begins a statement.
    fn recover(&mut self) {
        self.i += 1;
        while let Some((_, t)) = self.peek() {
            if matches!(t, Tok::Key(k) if section(*k).is_some() || *k == Key::ControlMeasures) {
                break;
            }
            self.i += 1;
        }
    }

    fn got(&self) -> String {
        self.peek()
            .map_or_else(|| "the end of the file".to_string(), |(_, t)| describe(t))
    }

    fn number(&mut self, what: &str, key: Key) -> Result<Num, Error> {
        match self.peek() {
            Some((at, Tok::Number(v))) => {
                let (at, v) = (*at, *v);
                self.i += 1;
                if !v.is_finite() {
                    return Err((
                        at,
                        format!("`{}`: {what} is too large to be a number", key.spelling()),
                    ));
                }
                Ok(Num { v, at })
            }
            _ => Err((
                self.here(),
                format!("`{}` needs {what} (a number), got {}", key.spelling(), self.got()),
            )),
        }
    }

    fn name(&mut self, key: Key) -> Result<String, Error> {
        match self.peek() {
            Some((_, Tok::Word(w) | Tok::Quoted(w))) => {
                let w = w.clone();
                self.i += 1;
                Ok(w)
            }
            _ => Err((
                self.here(),
                format!(
                    "`{}` needs a name (a word, or a \"quoted string\"; keywords such as `Door` or `Fixed` must be quoted), got {}",
                    key.spelling(),
                    self.got()
                ),
            )),
        }
    }

    /// `X Y` or `UTM LAT a LON b` (or `LON b LAT a`), shifted by the origin.
    fn point(&mut self, key: Key) -> Result<Pt, Error> {
        let (at, x, y, utm) = self.raw_point(key)?;
        let (ox, oy) = self.origin;
        Ok(if utm {
            Pt {
                x: x - ox,
                y: y - oy,
                at,
            }
        } else {
            Pt {
                x: x + ox,
                y: y + oy,
                at,
            }
        })
    }

    /// A point as written (UTM converted to metres), and whether it was UTM.
    fn raw_point(&mut self, key: Key) -> Result<(Pos, f64, f64, bool), Error> {
        let at = self.here();
        if let Some(Tok::Key(Key::Utm)) = self.peek_at(0) {
            self.i += 1;
            let first = self.peek_at(0).cloned();
            let (lat, lon) = match first {
                Some(Tok::Key(Key::Lat)) => {
                    self.i += 1;
                    let lat = self.number("the latitude in degrees", key)?;
                    self.keyword(Key::Lon, key)?;
                    (lat, self.number("the longitude in degrees", key)?)
                }
                Some(Tok::Key(Key::Lon)) => {
                    self.i += 1;
                    let lon = self.number("the longitude in degrees", key)?;
                    self.keyword(Key::Lat, key)?;
                    (self.number("the latitude in degrees", key)?, lon)
                }
                _ => {
                    return Err((
                        self.here(),
                        format!(
                            "`{}`: `UTM` is followed by `LAT a LON b` or `LON b LAT a`, got {}",
                            key.spelling(),
                            self.got()
                        ),
                    ))
                }
            };
            if lat.v.abs() > 84.0 || lon.v.abs() > 180.0 {
                return Err((
                    lat.at,
                    format!("`{}`: UTM covers latitudes from -84 to 84 degrees and longitudes from -180 to 180, got LAT {} LON {}", key.spelling(), lat.v, lon.v),
                ));
            }
            let (x, y) = utm::from_lat_lon(lat.v, lon.v);
            return Ok((at, x, y, true));
        }
        let x = self.number("an x coordinate in metres", key)?;
        let y = self.number("a y coordinate in metres (coordinates come in pairs)", key)?;
        Ok((at, x.v, y.v, false))
    }

    fn keyword(&mut self, want: Key, key: Key) -> Result<(), Error> {
        match self.peek() {
            Some((_, Tok::Key(k))) if *k == want => {
                self.i += 1;
                Ok(())
            }
            _ => Err((
                self.here(),
                format!(
                    "`{}` expects `{}` here, got {}",
                    key.spelling(),
                    want.spelling(),
                    self.got()
                ),
            )),
        }
    }

    fn starts_point(&self) -> bool {
        matches!(self.peek_at(0), Some(Tok::Key(Key::Utm)))
            || matches!(
                (self.peek_at(0), self.peek_at(1)),
                (Some(Tok::Number(_)), Some(Tok::Number(_)))
            )
    }

    /// One point or more; then, if `trailing` names it, one number left
    /// over (`None` when absent).
    fn points(&mut self, key: Key, trailing: Option<&str>) -> Result<(Vec<Pt>, Option<Num>), Error> {
        let mut pts = vec![self.point(key)?];
        while self.starts_point() {
            pts.push(self.point(key)?);
        }
        let extra = match (self.peek_at(0), trailing) {
            (Some(Tok::Number(_)), Some(what)) => Some(self.number(what, key)?),
            (Some(Tok::Number(_)), None) => {
                return Err((
                    self.here(),
                    format!("`{}`: a number left over after {} points; its points are X Y pairs and it takes no width", key.spelling(), pts.len()),
                ))
            }
            _ => None,
        };
        Ok((pts, extra))
    }

    fn optional(&mut self, what: &str, key: Key) -> Result<Option<Num>, Error> {
        match self.peek_at(0) {
            Some(Tok::Number(_)) => Ok(Some(self.number(what, key)?)),
            _ => Ok(None),
        }
    }

    fn body(&mut self, key: Key) -> Result<Body, Error> {
        use Key::*;
        Ok(match key {
            Scenario | Site | LoadMap | WaypointFile => Body::Name(self.name(key)?),
            Heightmap => match self.peek() {
                Some((_, Tok::FileName(f))) => {
                    let f = f.clone();
                    self.i += 1;
                    for what in ["the map's width", "its height", "the sea level", "the scale"] {
                        self.number(what, key)?;
                    }
                    Body::Name(f)
                }
                _ => {
                    return Err((
                        self.here(),
                        format!(
                        "`HEIGHTMAP` needs a file name with a dot (`terrain.hm`), then four numbers; got {}",
                        self.got()
                    ),
                    ))
                }
            },
            Origin => {
                // Later points are shifted by it (MissionLab sets the origin
                // to the point as written, plain or UTM).
                let (at, x, y, _) = self.raw_point(key)?;
                self.origin = (x, y);
                Body::Numbers(vec![Num { v: x, at }, Num { v: y, at }])
            }
            GlobalRefPoint => Body::Numbers(vec![
                self.number("a latitude", key)?,
                self.number("a longitude", key)?,
            ]),
            Heading | Scale => Body::Numbers(vec![self.number("a value", key)?]),
            Set => {
                self.keyword(ZoomFactor, key)?;
                Body::Numbers(vec![self.number("a zoom factor in per cent", key)?])
            }
            MissionArea => Body::MissionArea(
                self.number("a width in metres", key)?,
                self.number("a height in metres", key)?,
            ),
            Aa | Atk | Axis | Bp | Obj => {
                let name = self.name(key)?;
                let (points, width) = self.points(key, Some("a diameter"))?;
                Body::Measure { name, points, width }
            }
            Wall => {
                let name = self.name(key)?;
                let (points, width) = self.points(key, Some("a height"))?;
                Body::Measure { name, points, width }
            }
            Boundary | Ldlc | Pl | Room | Door => {
                let name = self.name(key)?;
                let (points, _) = self.points(key, None)?;
                Body::Measure {
                    name,
                    points,
                    width: None,
                }
            }
            Hallway => {
                let name = self.name(key)?;
                self.keyword(Centerline, key)?;
                let (centerline, _) = self.points(key, None)?;
                self.keyword(Width, key)?;
                let width = self.number("the hallway's width", key)?;
                self.keyword(Extents, key)?;
                let (extents, _) = self.points(key, None)?;
                Body::Hallway {
                    name,
                    centerline,
                    width,
                    extents,
                }
            }
            Gap => {
                let name = self.name(key)?;
                let a = self.point(key)?;
                let b = self.point(key)?;
                let width = self.optional("a width", key)?;
                Body::Gap { name, a, b, width }
            }
            Pp => {
                let name = self.name(key)?;
                let at = self.point(key)?;
                let diameter = self.optional("a diameter", key)?;
                Body::Point { name, at, diameter }
            }
            Sp => {
                let name = self.name(key)?;
                let at = self.point(key)?;
                Body::Point {
                    name,
                    at,
                    diameter: None,
                }
            }
            Obstacle => {
                let at = self.point(key)?;
                let radius = self.number("a radius in metres", key)?;
                let height = self.optional("a height", key)?;
                Body::Obstacle { at, radius, height }
            }
            Object => {
                let at = self.point(key)?;
                let diameter = self.number("a diameter in metres", key)?;
                let style = match self.peek() {
                    Some((_, Tok::Key(k @ (Movable | Fixed | Container)))) => {
                        let k = *k;
                        self.i += 1;
                        k
                    }
                    _ => {
                        return Err((
                            self.here(),
                            format!(
                                "`OBJECT X Y DIAMETER` is followed by MOVABLE, FIXED or CONTAINER, got {}",
                                self.got()
                            ),
                        ))
                    }
                };
                let colour_at = self.here();
                let colour = match self.peek() {
                    Some((_, Tok::Word(w) | Tok::Quoted(w))) => {
                        let w = w.clone();
                        self.i += 1;
                        w
                    }
                    _ => {
                        return Err((
                            colour_at,
                            format!("`OBJECT ... {}` needs a colour (a word such as `orange`, or a \"quoted string\"), got {}", style.spelling(), self.got()),
                        ))
                    }
                };
                Body::Object {
                    at,
                    diameter,
                    style,
                    colour,
                    colour_at,
                }
            }
            Basket | Attractor => {
                let at = self.point(key)?;
                let diameter = self.optional("a diameter", key)?;
                Body::Thing { at, diameter }
            }
            ControlMeasures | Lat | Lon | Utm | Centerline | Width | Extents | Movable | Fixed
            | Container | ZoomFactor => {
                return Err((
                    self.here(),
                    format!("the keyword `{}` cannot begin a statement", key.spelling()),
                ))
            }
        })
    }
}
