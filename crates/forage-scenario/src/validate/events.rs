//! `[[events]]`: timed changes, checked in the order they fire (by `at`,
//! stably), so that `fail_robot` can name robots added by earlier events.

use super::checker::{pt, Checker, Ctx, Short};
use super::obstacles::{obstacle, Placed};
use super::pucks::puck_group;
use crate::file::EventFile;
use forage_core::id::RobotId;
use forage_core::mission::change::rules;
use forage_core::scenario::{defaults, Change, Event, HomeSpec};
use std::collections::HashMap;

/// The events in the order they fire; `robot_count` is the team at the start.
pub(super) fn check(
    c: &mut Checker,
    events_file: &[EventFile],
    max_time: f64,
    robot_count: usize,
    ctx: &Ctx,
    obstacles: &Placed,
    homes: &[HomeSpec],
) -> Vec<Event> {
    let mut order: Vec<(f64, usize)> = Vec::new();
    let mut built: Vec<Option<Event>> = Vec::new();
    for (i, e) in events_file.iter().enumerate() {
        let p = format!("events[{i}]");
        let at = match e.at {
            None => {
                c.err(&p, "missing `at` (seconds from the start, 0 <= at <= max_time)");
                None
            }
            Some(t) if !c.finite(&format!("{p}.at"), t) => None,
            Some(t) if t < 0.0 || t > max_time => {
                c.err(
                    format!("{p}.at"),
                    format!(
                        "must be between 0 and max_time ({} s), got {t:?}",
                        Short(max_time)
                    ),
                );
                None
            }
            Some(t) => Some(t),
        };
        let n = [
            e.add_pucks.is_some(),
            e.add_obstacle.is_some(),
            e.add_robots.is_some(),
            e.fail_robot.is_some(),
            e.kind_fractions.is_some(),
        ]
        .iter()
        .filter(|b| **b)
        .count();
        if n != 1 {
            c.err(
                &p,
                format!(
                    "an event needs exactly one action (add_pucks, add_obstacle, add_robots, fail_robot or kind_fractions), found {n}; split it into several [[events]]"
                ),
            );
        }
        order.push((at.unwrap_or(0.0), i));
        built.push(None);
    }
    order.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    let mut robots_so_far = robot_count;
    let mut failed: HashMap<usize, usize> = HashMap::new();
    for &(at, i) in &order {
        let e = &events_file[i];
        let p = format!("events[{i}]");
        let action = if let Some(g) = &e.add_pucks {
            puck_group(c, &format!("{p}.add_pucks"), g, ctx, obstacles, homes).map(Change::AddPucks)
        } else if let Some(o) = &e.add_obstacle {
            obstacle(c, &format!("{p}.add_obstacle"), o, ctx).map(Change::AddObstacle)
        } else if let Some(r) = &e.add_robots {
            let rp = format!("{p}.add_robots");
            if r.count.is_none() {
                c.err(&rp, "missing `count` (robots to add, >= 1)");
            }
            let count = c.count(&format!("{rp}.count"), r.count, 1, 1);
            let near = match r.near {
                None => Some(ctx.arena.start),
                Some(np) => c.point(&format!("{rp}.near"), np),
            };
            if let Some(nv) = near {
                if r.near.is_some() && !ctx.circle_inside(nv, ctx.robot_radius) {
                    c.err(
                        format!("{rp}.near"),
                        format!("{} must be inside the {}", pt(nv), ctx.size()),
                    );
                }
            }
            robots_so_far += count;
            near.map(|near| Change::AddRobots { count, near })
        } else if let Some(fr) = &e.kind_fractions {
            kind_fractions(c, &p, fr, e.redraw_free, ctx)
        } else if let Some(id) = e.fail_robot {
            let fp = format!("{p}.fail_robot");
            if id < 0 || id as u64 >= robots_so_far as u64 {
                c.err(
                    &fp,
                    format!(
                        "no robot {id} exists at t = {at}: robot ids run from 0 to {} (robots.count plus robots added by earlier events)",
                        robots_so_far.saturating_sub(1)
                    ),
                );
                None
            } else {
                let id = id as usize;
                if let Some(j) = failed.insert(id, i) {
                    c.err(&fp, format!("robot {id} already fails in events[{j}]"));
                }
                Some(Change::FailRobot {
                    robot: RobotId::new(id),
                })
            }
        } else {
            None
        };
        if e.redraw_free.is_some() && e.kind_fractions.is_none() {
            c.err(
                format!("{p}.redraw_free"),
                "only applies with `kind_fractions`; remove it",
            );
        }
        if let (Some(a), Some(t)) = (action, e.at) {
            built[i] = Some(Event { at: t, change: a });
        }
    }
    order.iter().filter_map(|&(_, i)| built[i].take()).collect()
}

/// `kind_fractions = { red = 0.8, green = 0.2 }`: a fraction in [0, 1] per
/// defined kind (missing kinds get 0), summing to 1.
fn kind_fractions(
    c: &mut Checker,
    p: &str,
    fr: &std::collections::BTreeMap<String, f64>,
    redraw: Option<bool>,
    ctx: &Ctx,
) -> Option<Change> {
    let fp = format!("{p}.kind_fractions");
    let mut fractions = vec![0.0; ctx.kind_names.len()];
    let mut ok = true;
    for (name, &v) in fr {
        let kp = format!("{fp}.{name}");
        let Some(k) = ctx.kind(name) else {
            c.err(
                &kp,
                format!("unknown kind `{name}`; valid kinds: {}", ctx.kinds_list()),
            );
            ok = false;
            continue;
        };
        if !c.finite(&kp, v) {
            ok = false;
        } else if rules::fraction(v).is_err() {
            c.err(&kp, format!("a fraction must be between 0 and 1, got {v:?}"));
            ok = false;
        } else {
            fractions[k.index()] = v;
        }
    }
    if let (true, Err(rules::Broken::FractionsSum(sum))) = (ok, rules::fractions_sum(&fractions)) {
        c.err(
            &fp,
            format!("the fractions sum to {sum:?}; they must sum to 1 (kinds left out count as 0)"),
        );
        ok = false;
    }
    ok.then(|| Change::SetKindFractions {
        fractions,
        redraw: redraw.unwrap_or(defaults::REDRAW_FREE),
    })
}
