//! The event log: what happened in the mission, as typed events stamped
//! with the step and the simulated time. The step publishes its events here
//! as it changes shared state (claims, grasps, deliveries, respawns, in
//! robot-id order), and so do the scenario's timed events and live changes
//! (`Simulation::inject`); readers -- the replay recorder, the live server,
//! the report -- read them instead of guessing from differences between
//! snapshots.
//!
//! What it costs: publishing is a push into a buffer that is reused from
//! step to step, and only the sequential phases publish, so the order is
//! the same for any thread count. Only the last step's events (and live
//! changes made since) are held, unless a reader asks for the whole log
//! ([`EventLog::keep_all`]); the deliveries are always kept, because the
//! report lists them.
//!
//! Reading: [`EventLog::recent`] is the last step's events;
//! [`EventLog::cursor`] and [`EventLog::since`] let a reader that looks
//! after every step (or after every live change) take each event exactly
//! once.

use crate::id::{HomeId, KindId, ObstacleId, PuckId, RobotId};

/// Something that happened to the robots, the pucks or the arena.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Event {
    /// The robot claimed a free puck as its task: the puck is now claimed
    /// by it (`claims = "global"` or `"range"`).
    Claimed { robot: RobotId, puck: PuckId },
    /// The robot took the puck as its task without a claim on it: with
    /// `claims = "none"`, or when the puck's claim is held by a robot out
    /// of its communication range. It chases it all the same.
    Chasing { robot: RobotId, puck: PuckId },
    /// The robot's claim was refused: a robot earlier in this step's
    /// robot-id order claimed the puck first (`claims = "global"`), or a
    /// claimant within range holds it. The robot looks for another.
    ClaimRefused { robot: RobotId, puck: PuckId },
    /// The robot's claim on the puck ended without a grasp (it left the
    /// chase, gave the puck up as unreachable, or failed): it is free again.
    Released { robot: RobotId, puck: PuckId },
    /// The robot's target was grasped by another robot first: a
    /// *conflict* (the report's `conflicts`), found as it claimed or
    /// grasped it, or when it perceived it gone.
    Conflict { robot: RobotId, puck: PuckId },
    /// The robot gave its target up as unreachable (the report's
    /// `abandoned`): it ignores it for a while, and its claim is
    /// `Released`.
    Abandoned { robot: RobotId, puck: PuckId },
    /// The robot picked the puck up.
    Grasped { robot: RobotId, puck: PuckId },
    /// The robot put the puck, of `kind`, into `home`.
    Delivered {
        robot: RobotId,
        puck: PuckId,
        kind: KindId,
        home: HomeId,
    },
    /// A failing robot put down the puck it carried (free again, at its
    /// gripper or the nearest clear spot).
    Dropped { robot: RobotId, puck: PuckId },
    /// The robot stopped for good (a `fail_robot` event or live change).
    RobotFailed { robot: RobotId },
    /// Robots `first .. first + count` joined.
    RobotsAdded { first: RobotId, count: u32 },
    /// Pucks `first .. first + count` were placed.
    PucksAdded { first: PuckId, count: u32 },
    /// The obstacle appeared; robots and pucks it covered were moved out
    /// of it.
    ObstacleAdded { obstacle: ObstacleId },
    /// A continuous mission brought the `delivered` puck back as a new
    /// puck `new`, of `kind` (see `respawn`).
    Respawned {
        delivered: PuckId,
        new: PuckId,
        kind: KindId,
    },
    /// A `kind_fractions` step changed the mix of kinds respawns aim for;
    /// `redrawn` free pucks changed kind at once (`redraw = true`).
    KindFractionsChanged { redrawn: u32 },
}

impl Event {
    /// The robot it happened to, if one.
    pub fn robot(&self) -> Option<RobotId> {
        match *self {
            Event::Claimed { robot, .. }
            | Event::Chasing { robot, .. }
            | Event::ClaimRefused { robot, .. }
            | Event::Released { robot, .. }
            | Event::Conflict { robot, .. }
            | Event::Abandoned { robot, .. }
            | Event::Grasped { robot, .. }
            | Event::Delivered { robot, .. }
            | Event::Dropped { robot, .. }
            | Event::RobotFailed { robot } => Some(robot),
            _ => None,
        }
    }
}

/// An event and when it happened.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Logged {
    /// The step it belongs to, counted from 0: the step whose run published
    /// it (a timed event fires at the start of its step, a delivery takes
    /// effect at its end), or, for a live change made between steps, the
    /// step that runs next (`Simulation::steps()` when it was made).
    pub step: u64,
    /// The simulated time at which it took effect, in seconds (a
    /// delivery: the end of its step; a timed event or a live change: the
    /// time it fired).
    pub time: f64,
    pub event: Event,
}

/// A delivery as the log keeps it for the report (always kept).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Delivered {
    pub step: u64,
    /// The end of the step it was made in.
    pub time: f64,
    pub robot: RobotId,
    pub puck: PuckId,
    /// The puck's kind when it was delivered.
    pub kind: KindId,
    pub home: HomeId,
}

/// The mission's events (see the module documentation).
#[derive(Clone, Debug, Default)]
pub struct EventLog {
    /// The events held: the last step's and later ones, or every event
    /// since keeping began.
    events: Vec<Logged>,
    /// The sequence number of `events[0]` (events are numbered from 0 in
    /// the order they were published).
    first: u64,
    /// Where in `events` the last step's events begin.
    step_from: usize,
    /// `events.len()` when the last step ended: what follows was published
    /// between steps (live changes) and belongs to the next one.
    step_end: usize,
    keep: bool,
    deliveries: Vec<Delivered>,
}

impl EventLog {
    /// An empty log that holds only the last step's events.
    pub fn new() -> EventLog {
        EventLog::default()
    }

    /// Whether every event is kept from now on (`true`), or only the last
    /// step's (`false`, the default: a long mission's log is not held in
    /// memory unless a reader wants it). Turning it off drops nothing yet;
    /// the next step drops what is older than the last step.
    pub fn keep_all(&mut self, on: bool) {
        self.keep = on;
    }

    /// Whether every event is being kept.
    pub fn keeps_all(&self) -> bool {
        self.keep
    }

    /// The events of the last step, and of live changes made since it, in
    /// the order they happened.
    pub fn recent(&self) -> &[Logged] {
        &self.events[self.step_from..]
    }

    /// Every event held: since keeping began ([`EventLog::keep_all`]), or
    /// the last step's.
    pub fn held(&self) -> &[Logged] {
        &self.events
    }

    /// The sequence number the next event will get: a reader remembers it,
    /// and reads what came after with [`EventLog::since`].
    pub fn cursor(&self) -> u64 {
        self.first + self.events.len() as u64
    }

    /// The events published since `cursor` (an earlier [`EventLog::cursor`])
    /// that are still held, and how many published since then are no
    /// longer held (0 for a reader that looks after every step, or when
    /// the whole log is kept).
    pub fn since(&self, cursor: u64) -> (&[Logged], u64) {
        let end = self.cursor();
        let cursor = cursor.min(end);
        if cursor >= self.first {
            (&self.events[(cursor - self.first) as usize..], 0)
        } else {
            (&self.events[..], self.first - cursor)
        }
    }

    /// Every delivery so far, in the order they were made (by step, and
    /// within a step in robot-id order).
    pub fn deliveries(&self) -> &[Delivered] {
        &self.deliveries
    }

    /// Called by the step as it starts: the events of the step before are
    /// dropped (unless the whole log is kept); live changes made since that
    /// step ended stay, as part of this one.
    pub(crate) fn begin_step(&mut self) {
        let old = self.step_end;
        if self.keep {
            self.step_from = old;
            return;
        }
        if old == self.events.len() {
            self.events.clear();
        } else {
            self.events.drain(..old);
        }
        self.first += old as u64;
        self.step_from = 0;
        self.step_end = 0;
    }

    /// Called by the step when it has ended: what is published from now
    /// until the next step starts belongs to that next step.
    pub(crate) fn end_step(&mut self) {
        self.step_end = self.events.len();
    }

    /// Publishes an event.
    #[inline]
    pub(crate) fn push(&mut self, step: u64, time: f64, event: Event) {
        self.events.push(Logged { step, time, event });
    }

    /// Publishes a delivery (an event, and kept for the report).
    pub(crate) fn deliver(&mut self, d: Delivered) {
        self.deliveries.push(d);
        self.push(
            d.step,
            d.time,
            Event::Delivered {
                robot: d.robot,
                puck: d.puck,
                kind: d.kind,
                home: d.home,
            },
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn failed(robot: usize) -> Event {
        Event::RobotFailed {
            robot: RobotId::new(robot),
        }
    }

    /// One step of a log: begin, publish `events` stamped `step`, end.
    fn step(log: &mut EventLog, step: u64, events: &[Event]) {
        log.begin_step();
        for &e in events {
            log.push(step, step as f64, e);
        }
        log.end_step();
    }

    fn robots(l: &[Logged]) -> Vec<usize> {
        l.iter().map(|e| e.event.robot().unwrap().index()).collect()
    }

    #[test]
    fn recent_holds_the_last_step_and_live_changes_made_since() {
        let mut log = EventLog::new();
        step(&mut log, 0, &[failed(0), failed(1)]);
        assert_eq!(robots(log.recent()), [0, 1]);
        step(&mut log, 1, &[]);
        assert!(log.recent().is_empty());
        assert!(log.held().is_empty(), "the step before the last is dropped");
        step(&mut log, 2, &[failed(2)]);
        // A live change between steps 2 and 3: shown with step 2's events
        // now, and part of step 3's once that runs.
        log.push(3, 3.0, failed(3));
        assert_eq!(robots(log.recent()), [2, 3]);
        step(&mut log, 3, &[failed(4)]);
        assert_eq!(robots(log.recent()), [3, 4]);
        assert_eq!(log.cursor(), 5);
    }

    #[test]
    fn a_reader_after_every_step_and_change_sees_each_event_once() {
        let mut log = EventLog::new();
        let mut cursor = log.cursor();
        let mut seen = Vec::new();
        let read = |log: &EventLog, cursor: &mut u64, seen: &mut Vec<usize>| {
            let (events, missed) = log.since(*cursor);
            assert_eq!(missed, 0);
            seen.extend(robots(events));
            *cursor = log.cursor();
        };
        let mut next = 0;
        for s in 0..50u64 {
            // Some steps publish nothing, some several; some are followed
            // by live changes, read at once or only after the next step.
            let n = (s * 7 % 4) as usize;
            let events: Vec<Event> = (next..next + n).map(failed).collect();
            next += n;
            step(&mut log, s, &events);
            if s % 3 != 0 {
                read(&log, &mut cursor, &mut seen);
            }
            if s % 5 == 0 {
                log.push(s + 1, 0.0, failed(next));
                next += 1;
                if s % 2 == 0 {
                    read(&log, &mut cursor, &mut seen);
                }
            }
            if s % 3 == 0 {
                read(&log, &mut cursor, &mut seen);
            }
        }
        assert_eq!(seen, (0..next).collect::<Vec<_>>());
    }

    #[test]
    fn a_reader_that_fell_behind_is_told_how_many_it_missed() {
        let mut log = EventLog::new();
        let cursor = log.cursor();
        step(&mut log, 0, &[failed(0), failed(1)]);
        step(&mut log, 1, &[failed(2)]);
        let (events, missed) = log.since(cursor);
        assert_eq!((robots(events), missed), (vec![2], 2));
        // A cursor from the future (another log) reads nothing.
        assert_eq!(log.since(99).0.len(), 0);
    }

    #[test]
    fn the_whole_log_is_kept_when_asked_and_deliveries_always() {
        let mut log = EventLog::new();
        log.keep_all(true);
        for s in 0..10u64 {
            log.begin_step();
            log.push(s, s as f64, failed(s as usize));
            log.deliver(Delivered {
                step: s,
                time: s as f64 + 0.1,
                robot: RobotId::new(s as usize),
                puck: PuckId::new(2 * s as usize),
                kind: KindId::new(0),
                home: HomeId::new(1),
            });
            log.end_step();
        }
        assert_eq!(log.held().len(), 20);
        assert_eq!(log.since(0), (log.held(), 0));
        assert_eq!(log.recent().len(), 2);
        assert_eq!(log.recent()[0].step, 9);
        log.keep_all(false);
        step(&mut log, 10, &[]);
        assert!(log.held().is_empty());
        let d = log.deliveries();
        assert_eq!(d.len(), 10);
        assert_eq!(
            d.iter().map(|d| d.puck.index()).collect::<Vec<_>>(),
            [0, 2, 4, 6, 8, 10, 12, 14, 16, 18]
        );
    }

    #[test]
    fn the_buffer_is_reused_not_grown() {
        // Without keeping, memory is bounded by the busiest step.
        let mut log = EventLog::new();
        for s in 0..1000u64 {
            let events: Vec<Event> = (0..(s % 8) as usize).map(failed).collect();
            step(&mut log, s, &events);
        }
        assert!(log.events.capacity() <= 16, "{}", log.events.capacity());
    }
}
