//! One record's bytes back into a frame: a cursor that reads varints and
//! refuses values no file of this format can hold, and the frame decoder
//! (a keyframe alone, a delta onto the previous frame).

use super::format::{event, Event, FrameState, Header, PuckRec, RobotRec, HEADING_STEPS, QUANTUM};
use forage_core::geom::{Obstacle, Rect, Vec2};
use forage_core::id::{HomeId, RobotId};
use forage_core::scenario::Shape;
use forage_core::world::PuckState;

/// Reads values from a record's bytes, from `at` on.
pub(super) struct Cursor<'a> {
    pub(super) b: &'a [u8],
    pub(super) at: usize,
}

/// A decoding failure inside a record, turned into a message with context.
pub(super) struct Bad(pub(super) String);

impl<'a> Cursor<'a> {
    fn byte(&mut self) -> Result<u8, Bad> {
        let v = *self
            .b
            .get(self.at)
            .ok_or_else(|| Bad("ends in the middle of a value".into()))?;
        self.at += 1;
        Ok(v)
    }
    pub(super) fn u(&mut self) -> Result<u64, Bad> {
        let mut v = 0u64;
        for shift in (0..64).step_by(7) {
            let b = self.byte()?;
            v |= ((b & 0x7f) as u64) << shift;
            if b & 0x80 == 0 {
                return Ok(v);
            }
        }
        Err(Bad("an integer longer than 64 bits".into()))
    }
    fn u32(&mut self) -> Result<u32, Bad> {
        let v = self.u()?;
        u32::try_from(v).map_err(|_| Bad(format!("a count or index {v} out of range")))
    }
    fn count(&mut self, what: &str) -> Result<usize, Bad> {
        let v = self.u()?;
        // No count can exceed the bytes left (every item takes at least one).
        if v as usize > self.b.len().saturating_sub(self.at) * 8 + 8 {
            return Err(Bad(format!("{what} count {v} is larger than the record")));
        }
        Ok(v as usize)
    }
    /// A total (robots, pucks, obstacles): bounded by what a scenario may hold.
    fn total(&mut self, what: &str) -> Result<usize, Bad> {
        let v = self.u()?;
        if v > 100_000_000 {
            return Err(Bad(format!("{what} count {v} is beyond any scenario")));
        }
        Ok(v as usize)
    }
    fn i(&mut self) -> Result<i64, Bad> {
        let v = self.u()?;
        Ok(((v >> 1) as i64) ^ -((v & 1) as i64))
    }
    fn opt(&mut self) -> Result<Option<u32>, Bad> {
        let v = self.u32()?;
        Ok(v.checked_sub(1))
    }
    fn f32(&mut self) -> Result<f32, Bad> {
        let mut a = [0u8; 4];
        for x in &mut a {
            *x = self.byte()?;
        }
        Ok(f32::from_le_bytes(a))
    }
    fn bytes(&mut self, n: usize) -> Result<&'a [u8], Bad> {
        let end = self.at.checked_add(n).filter(|&e| e <= self.b.len());
        let end = end.ok_or_else(|| Bad("ends in the middle of a value".into()))?;
        let s = &self.b[self.at..end];
        self.at = end;
        Ok(s)
    }
}

fn get_puck_state(c: &mut Cursor) -> Result<PuckState, Bad> {
    Ok(match c.byte()? {
        0 => PuckState::Free,
        1 => PuckState::Claimed(RobotId(c.u32()?)),
        2 => PuckState::Carried(RobotId(c.u32()?)),
        3 => PuckState::Delivered(HomeId(c.u32()?)),
        x => return Err(Bad(format!("unknown puck state code {x}"))),
    })
}

fn get_obstacle(c: &mut Cursor) -> Result<Obstacle, Bad> {
    let m = |v: i64| v as f64 * QUANTUM;
    Ok(match c.byte()? {
        0 => Obstacle::Circle {
            centre: Vec2::new(m(c.pos(0)?), m(c.pos(0)?)),
            radius: m(c.pos(0)?),
        },
        1 => Obstacle::Rect {
            rect: Rect {
                min: Vec2::new(m(c.pos(0)?), m(c.pos(0)?)),
                max: Vec2::new(m(c.pos(0)?), m(c.pos(0)?)),
            },
        },
        x => return Err(Bad(format!("unknown obstacle shape code {x}"))),
    })
}

/// The largest position (in quantum units, either sign) a frame may hold:
/// 2.8 * 10^12 m, far beyond any world, small enough that adding a motion
/// and a residual can never overflow.
pub const MAX_POS: i64 = 1 << 48;

impl Cursor<'_> {
    /// A position, or a residual added to `base` (0 for a full position).
    fn pos(&mut self, base: i64) -> Result<i64, Bad> {
        let v = self.i()?;
        base.checked_add(v)
            .filter(|p| p.abs() <= MAX_POS)
            .ok_or_else(|| Bad(format!("a position of {base} + {v} units, beyond any arena")))
    }
    /// A puck's size or radius: a finite number, not negative.
    fn size(&mut self, what: &str) -> Result<f32, Bad> {
        let v = self.f32()?;
        if v.is_finite() && v >= 0.0 {
            Ok(v)
        } else {
            Err(Bad(format!("a puck {what} of {v}")))
        }
    }
}

/// A robot's FSA state index: one the header names.
fn state_index(v: u64, states: usize) -> Result<u32, Bad> {
    if v < states as u64 {
        Ok(v as u32)
    } else {
        Err(Bad(format!(
            "a robot in FSA state {v}, but the header names {states} state{}",
            if states == 1 { "" } else { "s" }
        )))
    }
}

fn get_robot_full(c: &mut Cursor, states: usize) -> Result<RobotRec, Bad> {
    Ok(RobotRec {
        x: c.pos(0)?,
        y: c.pos(0)?,
        heading: c.byte()?,
        state: state_index(c.u()?, states)?,
        alive: c.byte()? != 0,
        target: c.opt()?,
        carrying: c.opt()?,
        speciality: c.opt()?,
    })
}

fn get_event(c: &mut Cursor) -> Result<Event, Bad> {
    Ok(match c.byte()? {
        event::DELIVERED => Event::Delivered {
            puck: c.u32()?,
            robot: c.opt()?,
            home: c.u32()?,
        },
        event::FAILED => Event::Failed { robot: c.u32()? },
        event::PUCKS_ADDED => Event::PucksAdded {
            first: c.u32()?,
            count: c.u32()?,
        },
        event::OBSTACLE_ADDED => Event::ObstacleAdded { index: c.u32()? },
        event::ROBOTS_ADDED => Event::RobotsAdded {
            first: c.u32()?,
            count: c.u32()?,
        },
        x => return Err(Bad(format!("unknown event code {x}"))),
    })
}

/// Decodes one frame body into `st` (which holds the previous frame for a delta).
pub(super) fn decode_frame(
    body: &[u8],
    key: bool,
    st: &mut FrameState,
    vel: &mut Vec<(i64, i64)>,
    header: &Header,
) -> Result<(), Bad> {
    let mut c = Cursor { b: body, at: 0 };
    st.step = c.u()?;
    let ne = c.count("event")?;
    st.events.clear();
    for _ in 0..ne {
        st.events.push(get_event(&mut c)?);
    }
    let nr = c.total("robot")?;
    if key {
        st.robots.clear();
        vel.clear();
        for _ in 0..nr {
            st.robots.push(get_robot_full(&mut c, header.states.len())?);
            vel.push((0, 0));
        }
    } else {
        let old = st.robots.len();
        if nr < old {
            return Err(Bad(format!("{nr} robots after {old}: robots are never removed")));
        }
        let bitmap = c.bytes(old.div_ceil(8))?.to_vec();
        for (i, r) in st.robots.iter_mut().enumerate() {
            let (vx, vy) = vel[i];
            let (px, py) = (r.x, r.y);
            // Both within MAX_POS of zero, so no sum here can overflow.
            r.x += vx;
            r.y += vy;
            if bitmap[i / 8] & (1 << (i % 8)) != 0 {
                r.x = c.pos(r.x)?;
                r.y = c.pos(r.y)?;
                // Modulo 256: wrapping leaves the remainder as it is.
                r.heading = (r.heading as i64).wrapping_add(c.i()?).rem_euclid(256) as u8;
            } else if r.x.abs() > MAX_POS || r.y.abs() > MAX_POS {
                return Err(Bad(format!("robot {i} predicted beyond any arena")));
            }
            vel[i] = (r.x - px, r.y - py);
        }
        for _ in old..nr {
            st.robots.push(get_robot_full(&mut c, header.states.len())?);
            vel.push((0, 0));
        }
        let nc = c.count("robot change")?;
        for _ in 0..nc {
            let i = c.u()? as usize;
            let f = c.byte()?;
            let v = c.u()?;
            let r = st
                .robots
                .get_mut(i)
                .ok_or_else(|| Bad(format!("a change to robot {i}, which does not exist")))?;
            let opt = |v: u64| (v as u32).checked_sub(1);
            match f {
                0 => r.state = state_index(v, header.states.len())?,
                1 => r.alive = v != 0,
                2 => r.target = opt(v),
                3 => r.carrying = opt(v),
                x => return Err(Bad(format!("unknown robot field code {x}"))),
            }
        }
    }
    let np = c.total("puck")?;
    let old = if key { 0 } else { st.pucks.len() };
    if np < old {
        return Err(Bad(format!("{np} pucks after {old}: pucks are never removed")));
    }
    st.pucks.truncate(old);
    for _ in old..np {
        let kind = c.u32()?;
        let shape = match c.byte()? {
            0 => Shape::Circle,
            1 => Shape::Square,
            2 => Shape::Triangle,
            x => return Err(Bad(format!("unknown puck shape code {x}"))),
        };
        st.pucks.push(PuckRec {
            kind,
            shape,
            size: c.size("size")?,
            radius: c.size("radius")?,
            x: 0,
            y: 0,
            state: PuckState::Free,
        });
    }
    if key {
        for p in st.pucks.iter_mut() {
            p.state = get_puck_state(&mut c)?;
            p.x = c.pos(0)?;
            p.y = c.pos(0)?;
        }
    } else {
        let n = c.count("puck change")?;
        for _ in 0..n {
            let i = c.u()? as usize;
            let s = get_puck_state(&mut c)?;
            let (x, y) = (c.pos(0)?, c.pos(0)?);
            let p = st
                .pucks
                .get_mut(i)
                .ok_or_else(|| Bad(format!("a change to puck {i}, which does not exist")))?;
            p.state = s;
            p.x = x;
            p.y = y;
        }
    }
    let no = c.total("obstacle")?;
    let old = if key { 0 } else { st.obstacles.len() };
    if no < old {
        return Err(Bad(format!(
            "{no} obstacles after {old}: obstacles are never removed"
        )));
    }
    st.obstacles.truncate(old);
    for _ in old..no {
        st.obstacles.push(get_obstacle(&mut c)?);
    }
    if c.at != body.len() {
        return Err(Bad(format!(
            "{} bytes left over at the end of the frame",
            body.len() - c.at
        )));
    }
    // Carried pucks ride in front of their robot.
    for p in st.pucks.iter_mut() {
        if let PuckState::Carried(r) = p.state {
            if let Some(rb) = st.robots.get(r.index()) {
                let a = rb.heading as f64 / HEADING_STEPS * std::f64::consts::TAU;
                let d = (header.robot_radius + p.radius as f64) / QUANTUM;
                p.x = rb.x.saturating_add((a.cos() * d).round() as i64);
                p.y = rb.y.saturating_add((a.sin() * d).round() as i64);
            }
        }
    }
    Ok(())
}
