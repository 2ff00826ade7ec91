//! What a strategy is handed and answers: a robot's [`Candidate`] pucks,
//! where it is ([`Chooser`]), its own [`Memory`], its teammates as it sees
//! and hears them ([`Teammates`]); the [`Allocator`] trait every strategy
//! implements and the [`Joint`] side of the strategies that decide for all
//! idle robots at once.

use crate::geom::Vec2;
use crate::grid::Grid;
use crate::id::{IdVec, KindId, PuckId, RobotId};
use crate::rng::RobotRng;
use crate::scenario::{Expiry, Observe};

/// A puck the robot may take, as it perceives it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Candidate {
    pub puck: PuckId,
    pub pos: Vec2,
    pub kind: KindId,
}

/// Where the robot is when it chooses.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Chooser {
    pub id: RobotId,
    pub pos: Vec2,
    /// The home it is at, if any (it has usually just delivered there).
    pub at_home: Option<Vec2>,
    /// Simulated seconds.
    pub now: f64,
}

impl Chooser {
    /// Where MaxPriority measures from: the home when at one (rule II),
    /// else the robot (rule I). Bids use the same distance.
    pub fn reference(&self) -> Vec2 {
        self.at_home.unwrap_or(self.pos)
    }
}

/// What a robot remembers between steps for its strategy. One per robot,
/// owned by the step loop and handed only to that robot's decisions, so
/// strategies with state still run on many threads deterministically.
/// Every field starts empty; a strategy fills what it uses.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Memory {
    /// The kind it forages now and shows its teammates (Lerman's colour,
    /// ALLIANCE's active behaviour set); `None` = none.
    pub kind: Option<KindId>,
    /// One number per kind: thresholds, or ALLIANCE motivations.
    pub levels: Vec<f64>,
    /// One flag per kind (ALLIANCE: heard a teammate on it last step).
    pub flags: Vec<bool>,
    /// Recent observations of puck kinds and of teammates' kinds (Lerman).
    pub pucks_seen: Window,
    pub robots_seen: Window,
    /// The puck and teammate last observed (one encounter, one observation;
    /// the nearest-only model, [`Observe::Nearest`]).
    pub last_puck: Option<PuckId>,
    pub last_robot: Option<RobotId>,
    /// The pucks and teammates counted lately (the fair model,
    /// [`Observe::Fair`]), by id, with when and for how long (`forget_s`,
    /// or a draw of that mean): not counted again within that span.
    pub counted_pucks: Vec<(PuckId, f64, f64)>,
    pub counted_robots: Vec<(RobotId, f64, f64)>,
    /// Sightings so far (pucks, teammates): how often its windows were fed,
    /// the rate an analysis of the strategy needs.
    pub sightings: (u64, u64),
    /// A time: ALLIANCE's activation or last delivery.
    pub since: f64,
    /// When ALLIANCE next broadcasts.
    pub next_message: f64,
    /// When Lerman's robot next re-observes the same puck and teammate.
    pub next_look: f64,
    /// Deliveries as of the last observation (to notice a new one).
    pub delivered: usize,
}

/// The last `len` kinds observed, oldest overwritten first.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Window {
    kinds: Vec<KindId>,
    next: usize,
}

impl Window {
    /// Records `kind`, forgetting the oldest observation once `len` are held.
    pub fn push(&mut self, kind: KindId, len: usize) {
        if self.kinds.len() < len {
            self.kinds.push(kind);
        } else if len > 0 {
            self.kinds[self.next] = kind;
            self.next = (self.next + 1) % len;
        }
    }
    pub fn len(&self) -> usize {
        self.kinds.len()
    }
    pub fn is_empty(&self) -> bool {
        self.kinds.is_empty()
    }
    /// The fraction of held observations that are `kind` (0 when empty).
    pub fn fraction(&self, kind: KindId) -> f64 {
        match self.kinds.len() {
            0 => 0.0,
            n => self.kinds.iter().filter(|&&k| k == kind).count() as f64 / n as f64,
        }
    }
}

/// What [`Teammates::shown`] holds for a robot showing no kind.
pub const SHOWS_NOTHING: KindId = KindId(u32::MAX);

/// What a robot can see and hear of its teammates this step, as of the
/// start of the step.
pub struct Teammates<'a> {
    pub grid: &'a Grid<RobotId>,
    /// Every robot's position, by robot id.
    pub positions: &'a IdVec<RobotId, Vec2>,
    /// The kind each robot shows ([`Memory::kind`]), or [`SHOWS_NOTHING`],
    /// by robot id.
    pub shown: &'a IdVec<RobotId, KindId>,
    /// Robots showing each kind, team-wide (what a global broadcast tells).
    pub shown_by_kind: &'a [usize],
    /// How far robots see each other (the sensor range).
    pub sensor_range: f64,
    /// How far messages reach: the claims model's range (global =
    /// everywhere, none = nowhere).
    pub comm_range: f64,
}

impl Teammates<'_> {
    /// Every other robot within sensor range that shows a kind, and that
    /// kind, in robot-id order, into `out`.
    pub fn shown_in_view(&self, me: RobotId, pos: Vec2, out: &mut Vec<(RobotId, KindId)>) {
        out.clear();
        self.grid.for_each_within(pos, self.sensor_range, |j, _| {
            if j != me && self.shown[j] != SHOWS_NOTHING {
                out.push((j, self.shown[j]));
            }
        });
        out.sort_unstable_by_key(|&(j, _)| j);
    }

    /// The nearest other robot within sensor range that shows a kind, and that kind.
    pub fn nearest_shown(&self, me: RobotId, pos: Vec2) -> Option<(RobotId, KindId)> {
        self.grid
            .nearest(pos, self.sensor_range, |j| {
                j != me && self.shown[j] != SHOWS_NOTHING
            })
            .filter(|&(_, d)| d <= self.sensor_range)
            .map(|(j, _)| (j, self.shown[j]))
    }

    /// Sets `heard[k]` if a teammate within communication range shows kind k.
    pub fn heard(&self, me: RobotId, pos: Vec2, my_kind: Option<KindId>, heard: &mut [bool]) {
        heard.iter_mut().for_each(|h| *h = false);
        if self.comm_range <= 0.0 {
            return;
        }
        if self.comm_range.is_infinite() {
            for (k, h) in heard.iter_mut().enumerate() {
                *h = self.shown_by_kind.get(k).copied().unwrap_or(0)
                    > usize::from(my_kind == Some(KindId::new(k)));
            }
            return;
        }
        self.grid.for_each_within(pos, self.comm_range, |j, _| {
            if j != me {
                if let Some(h) = heard.get_mut(self.shown[j].index()) {
                    *h = true;
                }
            }
        });
    }
}

/// What one robot observes this step, before it may choose.
pub struct Observation<'a> {
    pub robot: RobotId,
    pub pos: Vec2,
    pub now: f64,
    pub dt: f64,
    pub kinds: usize,
    /// The pucks it sees and may take (empty unless it is looking for one).
    pub candidates: &'a [Candidate],
    /// The observation model (`allocation.observe`) and its memory span.
    pub observe: Observe,
    pub forget_s: f64,
    pub expiry: Expiry,
    /// With [`Observe::Fair`]: every puck on the ground in view, any kind,
    /// claimed or not, in puck-id order, whatever the robot is doing
    /// (empty with [`Observe::Nearest`]).
    pub in_view: &'a [Candidate],
    /// The kind of the puck it is fetching or carrying.
    pub working_on: Option<KindId>,
    /// Pucks it has delivered so far.
    pub delivered: usize,
    /// Whether it may take pucks of a kind now (speciality and switch rule).
    pub may_take: &'a dyn Fn(KindId) -> bool,
    pub team: &'a Teammates<'a>,
}

/// A bid of an idle robot for a puck it sees: value - distance cost.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bid {
    pub robot: RobotId,
    pub puck: PuckId,
    pub benefit: f64,
}

/// A joint decision's result: which robot takes which puck, and the
/// messages each robot sent to reach it.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Awards {
    pub awards: Vec<(RobotId, PuckId)>,
    pub messages: Vec<(RobotId, u64)>,
}

/// A task-allocation strategy. Implementations must be deterministic given
/// their inputs and the robot's RNG (candidates arrive in puck-id order)
/// and break ties by the lower puck id, so results never depend on
/// iteration accidents or thread counts.
pub trait Allocator: Send + Sync {
    /// Chooses one of `candidates` for the robot, or none (it keeps looking).
    fn choose(
        &self,
        robot: &Chooser,
        memory: &mut Memory,
        candidates: &[Candidate],
        rng: &mut RobotRng,
    ) -> Option<PuckId>;

    /// Whether [`Allocator::observe`] should run (every step, every
    /// working robot); `false` spares the step loop the call.
    fn observes(&self) -> bool {
        false
    }

    /// Updates the robot's memory from what it perceives and hears;
    /// returns the messages it sent this step.
    fn observe(&self, _memory: &mut Memory, _obs: &Observation, _rng: &mut RobotRng) -> u64 {
        0
    }

    /// Whether teammates' shown kinds ([`Memory::kind`]) must be gathered
    /// each step for [`Teammates`].
    fn shows_kind(&self) -> bool {
        false
    }

    /// A joint strategy: idle robots bid instead of choosing, and this
    /// decides for all of them after the per-robot pass.
    fn joint(&self) -> Option<&dyn Joint> {
        None
    }

    /// Whether robots may be decided on several threads at once. An
    /// allocator that calls into an interpreter (the Python module's) or
    /// keeps state shared between robots returns `false`: the step loop then
    /// decides every robot on one thread, in robot-id order, so its calls
    /// come in the same order on every run.
    fn parallel(&self) -> bool {
        true
    }
}

/// A decision over every idle robot at once (see [`Allocator::joint`]).
pub trait Joint: Send + Sync {
    /// The benefit a bid offers for a puck at `distance` metres.
    fn benefit(&self, distance: f64) -> f64;
    /// Assigns pucks to the bidding robots. `bids` are in robot-id order,
    /// then puck-id order; `team` gives positions (for who can hear whom).
    fn assign(&self, bids: &[Bid], team: &Teammates, out: &mut Awards);
}

/// The candidate MaxPriority picks among those `keep` accepts: nearest to
/// the reference point (rule I / II), ties to the lower puck id.
pub fn nearest(
    robot: &Chooser,
    candidates: &[Candidate],
    keep: impl Fn(&Candidate) -> bool,
) -> Option<PuckId> {
    let reference = robot.reference();
    candidates
        .iter()
        .filter(|c| keep(c))
        .min_by(|a, b| {
            a.pos
                .dist_sq(reference)
                .total_cmp(&b.pos.dist_sq(reference))
                .then(a.puck.cmp(&b.puck))
        })
        .map(|c| c.puck)
}
