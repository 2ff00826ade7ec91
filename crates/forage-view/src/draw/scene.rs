//! A frame as a scene: the arena, homes, obstacles, pucks, trails and
//! robots as shapes in arena metres, back to front.

use super::legend::Legend;
use super::{behaviour_ring, grid_step, robot_colour, style, Rgba};
use crate::replay::{FrameState, Header, HEADING_STEPS, QUANTUM};
use forage_core::geom::Obstacle;
use forage_core::scenario::Shape;
use forage_core::world::PuckState;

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
    /// What the robots' colours mean (drawn under the arena).
    pub legend: Option<Legend>,
    /// The line under the arena, beside a scale bar ("t = 60.0 s · 18/54
    /// delivered"); `None` draws neither.
    pub caption: Option<String>,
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
        caption: Some(caption(h, f)),
    }
}

/// The frame's time (to the step's decimals) and deliveries.
pub fn caption(h: &Header, f: &FrameState) -> String {
    format!(
        "t = {} s · {}/{} delivered",
        forage_core::time::format(f.step as f64 * h.dt, h.dt),
        f.delivered(),
        f.pucks.len()
    )
}
