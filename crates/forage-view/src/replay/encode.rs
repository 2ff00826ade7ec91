//! Values and records into bytes: LEB128 varints (signed ones zig-zag),
//! a frame as a keyframe or a delta against the previous one, and a record
//! with its CRC-32.

use super::format::{event, quantise, EndInfo, Event, FrameState, PuckRec, RobotRec, TAG_END};
use forage_core::geom::Obstacle;
use forage_core::scenario::Shape;
use forage_core::world::PuckState;

pub(super) fn put_u(out: &mut Vec<u8>, mut v: u64) {
    loop {
        let b = (v & 0x7f) as u8;
        v >>= 7;
        if v == 0 {
            out.push(b);
            return;
        }
        out.push(b | 0x80);
    }
}

fn put_i(out: &mut Vec<u8>, v: i64) {
    put_u(out, ((v << 1) ^ (v >> 63)) as u64);
}

fn put_opt(out: &mut Vec<u8>, v: Option<u32>) {
    put_u(out, v.map_or(0, |v| v as u64 + 1));
}

fn shape_code(s: Shape) -> u8 {
    match s {
        Shape::Circle => 0,
        Shape::Square => 1,
        Shape::Triangle => 2,
    }
}

fn put_puck_state(out: &mut Vec<u8>, s: PuckState) {
    match s {
        PuckState::Free => out.push(0),
        PuckState::Claimed(r) => {
            out.push(1);
            put_u(out, r.0 as u64)
        }
        PuckState::Carried(r) => {
            out.push(2);
            put_u(out, r.0 as u64)
        }
        PuckState::Delivered(h) => {
            out.push(3);
            put_u(out, h.0 as u64)
        }
    }
}

fn put_obstacle(out: &mut Vec<u8>, o: &Obstacle) {
    match *o {
        Obstacle::Circle { centre, radius } => {
            out.push(0);
            put_i(out, quantise(centre.x));
            put_i(out, quantise(centre.y));
            put_i(out, quantise(radius));
        }
        Obstacle::Rect { rect } => {
            out.push(1);
            put_i(out, quantise(rect.min.x));
            put_i(out, quantise(rect.min.y));
            put_i(out, quantise(rect.max.x));
            put_i(out, quantise(rect.max.y));
        }
    }
}

fn put_robot_full(out: &mut Vec<u8>, r: &RobotRec) {
    put_i(out, r.x);
    put_i(out, r.y);
    out.push(r.heading);
    put_u(out, r.state as u64);
    out.push(r.alive as u8);
    put_opt(out, r.target);
    put_opt(out, r.carrying);
    put_opt(out, r.speciality);
}

fn put_puck_statics(out: &mut Vec<u8>, p: &PuckRec) {
    put_u(out, p.kind as u64);
    out.push(shape_code(p.shape));
    out.extend_from_slice(&p.size.to_le_bytes());
    out.extend_from_slice(&p.radius.to_le_bytes());
}

fn put_event(out: &mut Vec<u8>, e: &Event) {
    match *e {
        Event::Delivered { puck, robot, home } => {
            out.push(event::DELIVERED);
            put_u(out, puck as u64);
            put_opt(out, robot);
            put_u(out, home as u64);
        }
        Event::Failed { robot } => {
            out.push(event::FAILED);
            put_u(out, robot as u64);
        }
        Event::PucksAdded { first, count } => {
            out.push(event::PUCKS_ADDED);
            put_u(out, first as u64);
            put_u(out, count as u64);
        }
        Event::ObstacleAdded { index } => {
            out.push(event::OBSTACLE_ADDED);
            put_u(out, index as u64);
        }
        Event::RobotsAdded { first, count } => {
            out.push(event::ROBOTS_ADDED);
            put_u(out, first as u64);
            put_u(out, count as u64);
        }
    }
}

fn wrap_heading(d: i32) -> i64 {
    (((d % 256) + 384) % 256 - 128) as i64
}

/// Encodes `cur` as a frame body against `prev` (delta) or alone (keyframe).
/// `vel` holds each robot's last per-frame motion, for the prediction; it
/// is updated.
pub(super) fn encode_frame(
    out: &mut Vec<u8>,
    cur: &FrameState,
    prev: Option<&FrameState>,
    vel: &mut Vec<(i64, i64)>,
) {
    put_u(out, cur.step);
    put_u(out, cur.events.len() as u64);
    for e in &cur.events {
        put_event(out, e);
    }
    // Robots.
    put_u(out, cur.robots.len() as u64);
    match prev {
        None => {
            vel.clear();
            for r in &cur.robots {
                put_robot_full(out, r);
                vel.push((0, 0));
            }
        }
        Some(p) => {
            let old = p.robots.len().min(cur.robots.len());
            let mut bitmap = vec![0u8; old.div_ceil(8)];
            let mut moves = Vec::new();
            let mut changes = Vec::new();
            for i in 0..old {
                let (a, b) = (&p.robots[i], &cur.robots[i]);
                let (vx, vy) = vel[i];
                let (rx, ry) = (b.x - (a.x + vx), b.y - (a.y + vy));
                let rh = wrap_heading(b.heading as i32 - a.heading as i32);
                if rx != 0 || ry != 0 || rh != 0 {
                    bitmap[i / 8] |= 1 << (i % 8);
                    put_i(&mut moves, rx);
                    put_i(&mut moves, ry);
                    put_i(&mut moves, rh);
                }
                vel[i] = (b.x - a.x, b.y - a.y);
                if a.state != b.state {
                    changes.push((i, 0u8, b.state as u64));
                }
                if a.alive != b.alive {
                    changes.push((i, 1, b.alive as u64));
                }
                if a.target != b.target {
                    changes.push((i, 2, b.target.map_or(0, |v| v as u64 + 1)));
                }
                if a.carrying != b.carrying {
                    changes.push((i, 3, b.carrying.map_or(0, |v| v as u64 + 1)));
                }
            }
            vel.truncate(old);
            out.extend_from_slice(&bitmap);
            out.extend_from_slice(&moves);
            for r in &cur.robots[old..] {
                put_robot_full(out, r);
                vel.push((0, 0));
            }
            put_u(out, changes.len() as u64);
            for (i, f, v) in changes {
                put_u(out, i as u64);
                out.push(f);
                put_u(out, v);
            }
        }
    }
    // Pucks.
    put_u(out, cur.pucks.len() as u64);
    let old = prev.map_or(0, |p| p.pucks.len().min(cur.pucks.len()));
    for p in &cur.pucks[old..] {
        put_puck_statics(out, p);
    }
    match prev {
        None => {
            for p in &cur.pucks {
                put_puck_state(out, p.state);
                put_i(out, p.x);
                put_i(out, p.y);
            }
        }
        Some(pf) => {
            let mut body = Vec::new();
            let mut n = 0u64;
            for (i, p) in cur.pucks.iter().enumerate() {
                let changed = match pf.pucks.get(i) {
                    None => true,
                    Some(q) => {
                        q.state != p.state
                            || (!matches!(p.state, PuckState::Carried(_)) && (q.x != p.x || q.y != p.y))
                    }
                };
                if changed {
                    n += 1;
                    put_u(&mut body, i as u64);
                    put_puck_state(&mut body, p.state);
                    put_i(&mut body, p.x);
                    put_i(&mut body, p.y);
                }
            }
            put_u(out, n);
            out.extend_from_slice(&body);
        }
    }
    // Obstacles.
    put_u(out, cur.obstacles.len() as u64);
    let old = prev.map_or(0, |p| p.obstacles.len().min(cur.obstacles.len()));
    for o in &cur.obstacles[old..] {
        put_obstacle(out, o);
    }
}

/// A record: tag, body length, body, and the CRC-32 (IEEE) of all three.
pub(super) fn push_record(out: &mut Vec<u8>, tag: u8, body: &[u8]) {
    let start = out.len();
    out.push(tag);
    put_u(out, body.len() as u64);
    out.extend_from_slice(body);
    let crc = crc32fast::hash(&out[start..]);
    out.extend_from_slice(&crc.to_le_bytes());
}

/// An end record (tag, length, JSON, checksum), e.g. to close a copy of a
/// live recording taken before the mission ended.
pub fn end_record(end: &EndInfo) -> Vec<u8> {
    let json = serde_json::to_vec(end).expect("an end record always encodes");
    let mut out = Vec::new();
    push_record(&mut out, TAG_END, &json);
    out
}
