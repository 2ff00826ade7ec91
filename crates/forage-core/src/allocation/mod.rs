//! Task allocation: which of the pucks a robot senses it takes on.
//!
//! The step loop hands an [`Allocator`] what one robot perceives -- the
//! candidate pucks (already filtered by what it may take and by the claims
//! it can see), its position, its own [`Memory`] -- and, for strategies that
//! use them, what it sees and hears of its teammates ([`Teammates`]). An
//! *individual* strategy answers in [`Allocator::choose`], on the robot's
//! own thread; a *joint* one (auctions, the optimal assignment) collects
//! every idle robot's bids and decides for all of them once per step in
//! [`Joint::assign`]. Claims themselves -- the task pool N and who sees
//! what -- are the step loop's, set by `Claims`. docs/allocation.md
//! describes every strategy and how to add one.

pub mod assignment;

use crate::geom::Vec2;
use crate::grid::Grid;
use crate::id::{IdVec, KindId, PuckId, RobotId};
use crate::rng::RobotRng;
use crate::scenario::{
    AllianceParams, AllocationSpec, AuctionKind, AuctionParams, Claims, LermanParams, Strategy,
    ThresholdParams,
};
use assignment::{Arc, Problem};
use rand::RngExt;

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
    /// The puck and teammate last observed (one encounter, one observation).
    pub last_puck: Option<PuckId>,
    pub last_robot: Option<RobotId>,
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

/// The dissertation's `MaxPriority` (Algorithms 3.1 / 3.2): rule I, nearest
/// to the robot when it is away from home; rule II, nearest to the home when
/// it is at home.
#[derive(Clone, Copy, Debug, Default)]
pub struct MaxPriority;

impl Allocator for MaxPriority {
    fn choose(
        &self,
        robot: &Chooser,
        _: &mut Memory,
        candidates: &[Candidate],
        _: &mut RobotRng,
    ) -> Option<PuckId> {
        nearest(robot, candidates, |_| true)
    }
}

/// A uniformly random visible free task of an allowed kind.
#[derive(Clone, Copy, Debug, Default)]
pub struct RandomChoice;

impl Allocator for RandomChoice {
    fn choose(
        &self,
        _: &Chooser,
        _: &mut Memory,
        candidates: &[Candidate],
        rng: &mut RobotRng,
    ) -> Option<PuckId> {
        match candidates.len() {
            0 => None,
            n => Some(candidates[rng.random_range(0..n)].puck),
        }
    }
}

/// Response thresholds (Bonabeau, Theraulaz & Deneubourg 1996; Krieger &
/// Billeter 2000): each robot has a threshold theta per kind; the stimulus
/// s of a kind is the number of its free pucks the robot sees; each step it
/// engages a kind with probability s^2 / (s^2 + theta^2) and takes the
/// nearest puck of the kinds it engaged. Adaptive thresholds (Theraulaz,
/// Bonabeau & Deneubourg 1998) fall while it works on a kind and rise
/// otherwise.
#[derive(Clone, Debug)]
pub struct Threshold(pub ThresholdParams);

impl Threshold {
    fn init(&self, memory: &mut Memory, kinds: usize, rng: &mut RobotRng) {
        if memory.levels.len() < kinds {
            let p = &self.0;
            memory.levels = (0..kinds)
                .map(|_| p.theta * (1.0 + p.spread * (2.0 * rng.random::<f64>() - 1.0)))
                .collect();
        }
    }

    /// P(engage) for stimulus `s` and threshold `theta`.
    pub fn response(s: f64, theta: f64) -> f64 {
        let s2 = s * s;
        if s2 == 0.0 {
            0.0
        } else {
            s2 / (s2 + theta * theta)
        }
    }
}

impl Allocator for Threshold {
    fn choose(
        &self,
        robot: &Chooser,
        memory: &mut Memory,
        candidates: &[Candidate],
        rng: &mut RobotRng,
    ) -> Option<PuckId> {
        let kinds = candidates.iter().map(|c| c.kind.index() + 1).max()?;
        self.init(memory, kinds, rng);
        let mut stimulus = vec![0usize; kinds];
        for c in candidates {
            stimulus[c.kind.index()] += 1;
        }
        let engaged: Vec<bool> = stimulus
            .iter()
            .enumerate()
            .map(|(k, &s)| s > 0 && rng.random::<f64>() < Threshold::response(s as f64, memory.levels[k]))
            .collect();
        nearest(robot, candidates, |c| engaged[c.kind.index()])
    }

    fn observes(&self) -> bool {
        self.0.adaptive
    }

    fn observe(&self, memory: &mut Memory, obs: &Observation, rng: &mut RobotRng) -> u64 {
        self.init(memory, obs.kinds, rng);
        let p = &self.0;
        for (k, theta) in memory.levels.iter_mut().enumerate() {
            let d = match obs.working_on == Some(KindId::new(k)) {
                true => -p.learning,
                false => p.forgetting,
            };
            *theta = (*theta + d * obs.dt).clamp(p.min, p.max);
        }
        0
    }
}

/// Lerman, Jones, Galstyan & Mataric (2006): no claims, no messages. Each
/// robot forages one kind (its colour, which teammates can see), remembers
/// the kinds of the last h pucks and the last h teammates it encountered
/// (a new nearest one in view, or the same one again after `observe_s`),
/// and on each new observation considers the other kind k most
/// under-served in its window -- the largest d = m_k - n_k, m_k the
/// fraction of remembered pucks of kind k, n_k of remembered robots on it
/// -- and switches to it with probability f(d)
/// ([`LermanParams::switch_probability`]; by default f(d) = [d]+).
#[derive(Clone, Debug)]
pub struct Lerman(pub LermanParams);

impl Allocator for Lerman {
    fn choose(
        &self,
        robot: &Chooser,
        memory: &mut Memory,
        candidates: &[Candidate],
        _: &mut RobotRng,
    ) -> Option<PuckId> {
        match memory.kind {
            Some(k) => nearest(robot, candidates, |c| c.kind == k),
            None => nearest(robot, candidates, |_| true),
        }
    }

    fn observes(&self) -> bool {
        true
    }

    fn shows_kind(&self) -> bool {
        true
    }

    fn observe(&self, m: &mut Memory, obs: &Observation, rng: &mut RobotRng) -> u64 {
        let h = self.0.history;
        if m.kind.is_none_or(|k| !(obs.may_take)(k)) {
            // Start on (or fall back to) a kind it may take, spread by id.
            m.kind = (0..obs.kinds)
                .map(|i| KindId::new((obs.robot.index() + i) % obs.kinds))
                .find(|&k| (obs.may_take)(k));
        }
        let mut fresh = false;
        if obs.now >= m.next_look - 1e-9 {
            // Long enough: the same puck or teammate counts again.
            m.next_look = obs.now + self.0.observe_s;
            m.last_puck = None;
            m.last_robot = None;
        }
        let seen = obs.candidates.iter().min_by(|a, b| {
            a.pos
                .dist_sq(obs.pos)
                .total_cmp(&b.pos.dist_sq(obs.pos))
                .then(a.puck.cmp(&b.puck))
        });
        if let Some(c) = seen {
            if m.last_puck != Some(c.puck) {
                m.last_puck = Some(c.puck);
                m.pucks_seen.push(c.kind, h);
                fresh = true;
            }
        }
        if let Some((j, k)) = obs.team.nearest_shown(obs.robot, obs.pos) {
            if m.last_robot != Some(j) {
                m.last_robot = Some(j);
                m.robots_seen.push(k, h);
                fresh = true;
            }
        }
        if fresh && !m.pucks_seen.is_empty() {
            let deficit = |k: KindId| m.pucks_seen.fraction(k) - m.robots_seen.fraction(k);
            let best = (0..obs.kinds)
                .map(KindId::new)
                .filter(|&k| Some(k) != m.kind && (obs.may_take)(k))
                .map(|k| (k, deficit(k)))
                .fold(None, |b: Option<(KindId, f64)>, (k, d)| match b {
                    Some((_, bd)) if bd >= d => b,
                    _ => Some((k, d)),
                });
            if let Some((k, d)) = best {
                let p = self.0.switch_probability(d);
                if p > 0.0 && rng.random::<f64>() < p {
                    m.kind = Some(k);
                }
            }
        }
        0
    }
}

/// Parker's ALLIANCE (1998): a motivation per kind grows with impatience --
/// fast while no teammate in communication range reports that kind, slow
/// while one does -- and resets when a teammate takes the kind on. At the
/// threshold the robot activates that kind (broadcasting it every
/// `broadcast_s`, one message each); it acquiesces (gives the kind up,
/// motivation reset) after `acquiescence_s` without a delivery.
#[derive(Clone, Debug)]
pub struct Alliance(pub AllianceParams);

impl Allocator for Alliance {
    fn choose(
        &self,
        robot: &Chooser,
        memory: &mut Memory,
        candidates: &[Candidate],
        _: &mut RobotRng,
    ) -> Option<PuckId> {
        let k = memory.kind?;
        nearest(robot, candidates, |c| c.kind == k)
    }

    fn observes(&self) -> bool {
        true
    }

    fn shows_kind(&self) -> bool {
        true
    }

    fn observe(&self, m: &mut Memory, obs: &Observation, _: &mut RobotRng) -> u64 {
        let p = &self.0;
        if m.levels.len() < obs.kinds {
            m.levels = vec![0.0; obs.kinds];
            m.flags = vec![false; obs.kinds];
        }
        if obs.delivered != m.delivered {
            m.delivered = obs.delivered;
            m.since = obs.now;
        }
        if let Some(k) = m.kind {
            let gave_up = obs.now - m.since >= p.acquiescence_s - 1e-9 && obs.working_on != Some(k);
            if gave_up || !(obs.may_take)(k) {
                m.levels[k.index()] = 0.0;
                m.kind = None;
            } else if obs.now >= m.next_message - 1e-9 && obs.team.comm_range > 0.0 {
                m.next_message = obs.now + p.broadcast_s;
                return 1;
            } else {
                return 0;
            }
        }
        let mut heard = std::mem::take(&mut m.flags);
        let before = heard.clone();
        obs.team.heard(obs.robot, obs.pos, None, &mut heard);
        for k in 0..obs.kinds {
            if !(obs.may_take)(KindId::new(k)) {
                continue;
            }
            m.levels[k] = match (heard[k], before[k]) {
                // A teammate has just taken it on.
                (true, false) => 0.0,
                (true, true) => m.levels[k] + p.slow_rate * obs.dt,
                (false, _) => m.levels[k] + p.fast_rate * obs.dt,
            };
        }
        m.flags = heard;
        let best = (0..obs.kinds)
            .map(KindId::new)
            .filter(|&k| (obs.may_take)(k) && m.levels[k.index()] >= p.threshold)
            .fold(None, |b: Option<KindId>, k| match b {
                Some(bk) if m.levels[bk.index()] >= m.levels[k.index()] => b,
                _ => Some(k),
            });
        if let Some(k) = best {
            m.kind = Some(k);
            m.since = obs.now;
            m.next_message = obs.now;
        }
        0
    }
}

/// Market allocation (Gerkey & Mataric 2002, 2004): each idle robot bids
/// value - distance_cost * distance for every puck it sees; within each
/// group of robots that can hear each other (claims range, relayed), a
/// sequential greedy auction or Bertsekas's auction assigns them. Re-run
/// every step over the robots still idle, so it reacts within a step to
/// pucks appearing, being taken, or returning from a failed robot.
#[derive(Clone, Debug)]
pub struct Auction(pub AuctionParams);

/// The centralised optimal assignment (Hungarian method) of visible free
/// pucks to idle robots, over the whole team at once whatever the claims
/// model: the instantaneous upper reference, not a deployable scheme.
/// Sends no messages (it is an oracle).
#[derive(Clone, Debug)]
pub struct Optimal(pub AuctionParams);

/// The joint strategies' per-robot side, one impl for both: idle robots
/// bid and [`Joint::assign`] decides for them. The step loop never calls
/// `choose` for a joint strategy; it answers the nearest candidate to a
/// caller that asks one robot alone.
macro_rules! joint_allocator {
    ($($t:ty),*) => {$(
        impl Allocator for $t {
            fn choose(
                &self,
                robot: &Chooser,
                _: &mut Memory,
                candidates: &[Candidate],
                _: &mut RobotRng,
            ) -> Option<PuckId> {
                nearest(robot, candidates, |_| true)
            }
            fn joint(&self) -> Option<&dyn Joint> {
                Some(self)
            }
        }
    )*};
}
joint_allocator!(Auction, Optimal);

/// The bids as an assignment problem: persons are the bidding robots in
/// order, objects the pucks they bid on, in order of first appearance.
fn problem(bids: &[Bid], persons: &mut Vec<RobotId>, objects: &mut Vec<PuckId>) -> Problem {
    persons.clear();
    objects.clear();
    let mut arcs = Vec::with_capacity(bids.len());
    let mut sorted: Vec<PuckId> = bids.iter().map(|b| b.puck).collect();
    sorted.sort_unstable();
    sorted.dedup();
    for b in bids {
        if persons.last() != Some(&b.robot) {
            persons.push(b.robot);
        }
        let object = sorted.binary_search(&b.puck).unwrap_or(0);
        arcs.push(Arc {
            person: persons.len() - 1,
            object,
            benefit: b.benefit,
        });
    }
    *objects = sorted;
    Problem {
        persons: persons.len(),
        objects: objects.len(),
        arcs,
    }
}

/// Splits bids (robot-id order) into groups of robots connected by
/// messages: within `team.comm_range` of each other, transitively.
fn groups(bids: &[Bid], team: &Teammates) -> Vec<Vec<Bid>> {
    let mut robots: Vec<RobotId> = bids.iter().map(|b| b.robot).collect();
    robots.dedup();
    if robots.is_empty() {
        return Vec::new();
    }
    let r = team.comm_range;
    let mut parent: Vec<usize> = (0..robots.len()).collect();
    if r.is_infinite() {
        parent.iter_mut().for_each(|p| *p = 0);
    } else if r > 0.0 {
        for (a, &ra) in robots.iter().enumerate() {
            team.grid.for_each_within(team.positions[ra], r, |j, _| {
                if let Ok(b) = robots.binary_search(&j) {
                    let (x, y) = (find(&mut parent, a), find(&mut parent, b));
                    if x != y {
                        parent[x.max(y)] = x.min(y);
                    }
                }
            });
        }
    }
    collect_groups(bids, &robots, &mut parent)
}

/// Splits bids (robot-id order) into the components of the bid graph:
/// robots linked by bidding on a common puck. Components share no robot
/// and no puck, so solving each alone gives the same optimum (and the same
/// greedy outcome) as solving them together, at a fraction of the cost.
fn components(bids: &[Bid]) -> Vec<Vec<Bid>> {
    let mut robots: Vec<RobotId> = bids.iter().map(|b| b.robot).collect();
    robots.dedup();
    let mut parent: Vec<usize> = (0..robots.len()).collect();
    let mut by_puck: Vec<(PuckId, usize)> = Vec::with_capacity(bids.len());
    let mut person = 0;
    for b in bids {
        if robots[person] != b.robot {
            person += 1;
        }
        by_puck.push((b.puck, person));
    }
    by_puck.sort_unstable();
    for w in by_puck.windows(2) {
        if w[0].0 == w[1].0 {
            let (x, y) = (find(&mut parent, w[0].1), find(&mut parent, w[1].1));
            if x != y {
                parent[x.max(y)] = x.min(y);
            }
        }
    }
    collect_groups(bids, &robots, &mut parent)
}

fn find(p: &mut [usize], mut i: usize) -> usize {
    while p[i] != i {
        p[i] = p[p[i]];
        i = p[i];
    }
    i
}

/// The bids of each union-find root, groups in order of their first robot.
fn collect_groups(bids: &[Bid], robots: &[RobotId], parent: &mut [usize]) -> Vec<Vec<Bid>> {
    let mut out: Vec<Vec<Bid>> = Vec::new();
    let mut slot = vec![usize::MAX; robots.len()];
    let mut person = 0;
    for b in bids {
        if robots[person] != b.robot {
            person += 1;
        }
        let root = find(parent, person);
        if slot[root] == usize::MAX {
            slot[root] = out.len();
            out.push(Vec::new());
        }
        out[slot[root]].push(*b);
    }
    out
}

fn award(solution: &[Option<usize>], persons: &[RobotId], objects: &[PuckId], out: &mut Awards) {
    for (i, o) in solution.iter().enumerate() {
        if let Some(j) = o {
            out.awards.push((persons[i], objects[*j]));
        }
    }
}

impl Joint for Auction {
    fn benefit(&self, distance: f64) -> f64 {
        self.0.value - self.0.distance_cost * distance
    }

    fn assign(&self, bids: &[Bid], team: &Teammates, out: &mut Awards) {
        let (mut persons, mut objects) = (Vec::new(), Vec::new());
        for group in groups(bids, team).iter().flat_map(|g| components(g)) {
            let p = problem(&group, &mut persons, &mut objects);
            match self.0.kind {
                AuctionKind::Greedy => {
                    award(&assignment::greedy(&p), &persons, &objects, out);
                    // One message per bid announced.
                    let mut i = 0;
                    while i < group.len() {
                        let r = group[i].robot;
                        let n = group[i..].iter().take_while(|b| b.robot == r).count();
                        out.messages.push((r, n as u64));
                        i += n;
                    }
                }
                AuctionKind::Bertsekas => {
                    let (sol, rounds) = assignment::bertsekas(&p, self.0.epsilon);
                    award(&sol, &persons, &objects, out);
                    out.messages
                        .extend(persons.iter().zip(rounds).map(|(&r, n)| (r, n)));
                }
            }
        }
    }
}

impl Joint for Optimal {
    fn benefit(&self, distance: f64) -> f64 {
        self.0.value - self.0.distance_cost * distance
    }

    fn assign(&self, bids: &[Bid], _: &Teammates, out: &mut Awards) {
        let (mut persons, mut objects) = (Vec::new(), Vec::new());
        for group in components(bids) {
            let p = problem(&group, &mut persons, &mut objects);
            award(&assignment::hungarian(&p), &persons, &objects, out);
        }
    }
}

/// The allocator a scenario's allocation section selects; `None` for a
/// strategy the embedding program supplies ([`Strategy::Python`]).
pub fn allocator(spec: &AllocationSpec) -> Option<Box<dyn Allocator>> {
    Some(match spec.strategy {
        Strategy::MaxPriority => Box::new(MaxPriority),
        Strategy::Random => Box::new(RandomChoice),
        Strategy::Threshold => Box::new(Threshold(spec.threshold.clone())),
        Strategy::Lerman => Box::new(Lerman(spec.lerman.clone())),
        Strategy::Alliance => Box::new(Alliance(spec.alliance.clone())),
        Strategy::Auction => Box::new(Auction(spec.auction.clone())),
        Strategy::Optimal => Box::new(Optimal(spec.auction.clone())),
        Strategy::Python => return None,
    })
}

/// How far a strategy's messages reach under a claims model.
pub fn comm_range(claims: Claims) -> f64 {
    match claims {
        Claims::Global => f64::INFINITY,
        Claims::Range(r) => r,
        Claims::None => 0.0,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::LermanRule;

    fn c(puck: u32, x: f64, y: f64) -> Candidate {
        Candidate {
            puck: PuckId(puck),
            pos: Vec2::new(x, y),
            kind: KindId(0),
        }
    }

    fn at(pos: Vec2, at_home: Option<Vec2>) -> Chooser {
        Chooser {
            id: RobotId(0),
            pos,
            at_home,
            now: 0.0,
        }
    }

    fn max_priority(robot: &Chooser, cands: &[Candidate]) -> Option<PuckId> {
        let mut rng = crate::rng::robot_stream(1, 0);
        MaxPriority.choose(robot, &mut Memory::default(), cands, &mut rng)
    }

    /// Lerman's transition function, against hand-worked values.
    #[test]
    fn lerman_transition_function() {
        let mut p = LermanParams::default();
        // Default: the deficit itself, never negative.
        for (d, f) in [(-0.5, 0.0), (0.0, 0.0), (0.3, 0.3), (1.0, 1.0)] {
            assert_eq!(p.switch_probability(d), f, "d = {d}");
        }
        // Linear with a floor and a gain: 0.05 + 2 d, clipped to [0, 1].
        p.epsilon = 0.05;
        p.alpha = 2.0;
        for (d, f) in [(-0.5, 0.0), (-0.01, 0.03), (0.0, 0.05), (0.2, 0.45), (0.6, 1.0)] {
            assert!((p.switch_probability(d) - f).abs() < 1e-12, "d = {d}");
        }
        // Step: epsilon without a deficit, epsilon + alpha with one.
        p.rule = LermanRule::Step;
        p.alpha = 0.5;
        for (d, f) in [(-0.5, 0.05), (0.0, 0.05), (0.01, 0.55), (0.9, 0.55)] {
            assert!((p.switch_probability(d) - f).abs() < 1e-12, "d = {d}");
        }
    }

    #[test]
    fn rule_one_nearest_to_robot_away_from_home() {
        // Robot at (10, 10); home at (0, 0). Puck 1 is nearest the robot,
        // puck 0 nearest the home.
        let cands = [c(0, 2.0, 2.0), c(1, 11.0, 10.5), c(2, 14.0, 14.0)];
        assert_eq!(
            max_priority(&at(Vec2::new(10.0, 10.0), None), &cands),
            Some(PuckId(1))
        );
    }

    #[test]
    fn rule_two_nearest_to_home_when_at_home() {
        // Same pucks, robot standing in the home at (0, 0) but slightly
        // off-centre towards puck 1: rule II measures from the home centre.
        let cands = [c(0, 3.0, 1.0), c(1, 0.5, 3.5), c(2, 14.0, 14.0)];
        // |(3,1)| = 3.162, |(0.5,3.5)| = 3.536 from the home centre;
        // from the robot at (0.4, 1.0): 2.6 vs 2.51 -> rule I would pick 1.
        assert_eq!(
            max_priority(&at(Vec2::new(0.4, 1.0), None), &cands),
            Some(PuckId(1))
        );
        assert_eq!(
            max_priority(&at(Vec2::new(0.4, 1.0), Some(Vec2::ZERO)), &cands),
            Some(PuckId(0))
        );
    }

    #[test]
    fn ties_go_to_the_lower_id_and_empty_gives_none() {
        let cands = [c(5, 1.0, 0.0), c(3, -1.0, 0.0)];
        assert_eq!(max_priority(&at(Vec2::ZERO, None), &cands), Some(PuckId(3)));
        assert_eq!(max_priority(&at(Vec2::ZERO, None), &[]), None);
    }

    #[test]
    fn random_choice_is_uniform_over_the_candidates() {
        let cands = [c(0, 1.0, 0.0), c(4, 2.0, 0.0), c(9, 3.0, 0.0)];
        let mut rng = crate::rng::robot_stream(3, 1);
        let mut counts = [0usize; 10];
        let n = 30_000;
        for _ in 0..n {
            let p = RandomChoice.choose(&at(Vec2::ZERO, None), &mut Memory::default(), &cands, &mut rng);
            counts[p.unwrap().index()] += 1;
        }
        // Each third within 4 standard deviations (sd = sqrt(n * 1/3 * 2/3) ~ 82).
        for p in [0, 4, 9] {
            assert!((counts[p] as f64 - n as f64 / 3.0).abs() < 330.0, "{counts:?}");
        }
        assert_eq!(
            RandomChoice.choose(&at(Vec2::ZERO, None), &mut Memory::default(), &[], &mut rng),
            None
        );
    }

    #[test]
    fn threshold_response_is_the_quadratic_rule_and_engagement_follows_it() {
        assert_eq!(Threshold::response(0.0, 1.0), 0.0);
        assert!((Threshold::response(2.0, 2.0) - 0.5).abs() < 1e-12);
        assert!((Threshold::response(1.0, 3.0) - 0.1).abs() < 1e-12);
        // One puck in view, theta = 3 for every robot: engaged 1 time in 10.
        let t = Threshold(ThresholdParams {
            theta: 3.0,
            spread: 0.0,
            ..ThresholdParams::default()
        });
        let mut rng = crate::rng::robot_stream(5, 2);
        let n = 20_000;
        let engaged = (0..n)
            .filter(|_| {
                t.choose(
                    &at(Vec2::ZERO, None),
                    &mut Memory::default(),
                    &[c(7, 1.0, 1.0)],
                    &mut rng,
                )
                .is_some()
            })
            .count();
        // sd = sqrt(n * 0.1 * 0.9) ~ 42.
        assert!((engaged as f64 - 2000.0).abs() < 170.0, "{engaged}");
    }

    fn bid(robot: u32, puck: u32, benefit: f64) -> Bid {
        Bid {
            robot: RobotId(robot),
            puck: PuckId(puck),
            benefit,
        }
    }

    #[test]
    fn bids_split_into_components_that_share_no_puck() {
        // Robots 1 and 4 share puck 7; robot 2 is alone; robot 9 shares puck 3 with 4.
        let bids = [
            bid(1, 7, 5.0),
            bid(2, 8, 1.0),
            bid(4, 3, 2.0),
            bid(4, 7, 1.0),
            bid(9, 3, 4.0),
        ];
        let groups = components(&bids);
        let robots: Vec<Vec<u32>> = groups
            .iter()
            .map(|g| g.iter().map(|b| b.robot.0).collect())
            .collect();
        assert_eq!(robots, vec![vec![1, 4, 4, 9], vec![2]]);
        // Optimal over the components: 1 takes 7, 9 takes 3, 2 takes 8 (4 idle).
        let grid = Grid::new(10.0, 10.0, 1.0);
        let positions = IdVec::from(vec![Vec2::ZERO; 10]);
        let team = Teammates {
            grid: &grid,
            positions: &positions,
            shown: &IdVec::new(),
            shown_by_kind: &[],
            sensor_range: 1.0,
            comm_range: f64::INFINITY,
        };
        let mut out = Awards::default();
        Optimal(AuctionParams::default()).assign(&bids, &team, &mut out);
        out.awards.sort();
        let award = |r, p| (RobotId(r), PuckId(p));
        assert_eq!(out.awards, vec![award(1, 7), award(2, 8), award(9, 3)]);
        let mut greedy = Awards::default();
        Auction(AuctionParams::default()).assign(&bids, &team, &mut greedy);
        greedy.awards.sort();
        assert_eq!(greedy.awards, vec![award(1, 7), award(2, 8), award(9, 3)]);
        // One message per bid.
        assert_eq!(greedy.messages.iter().map(|m| m.1).sum::<u64>(), 5);
    }

    #[test]
    fn window_keeps_the_last_h_observations() {
        let mut w = Window::default();
        for k in [0, 0, 1, 1, 1] {
            w.push(KindId(k), 4);
        }
        // Holds 0, 1, 1, 1.
        assert_eq!(w.len(), 4);
        assert!((w.fraction(KindId(1)) - 0.75).abs() < 1e-12);
        w.push(KindId(2), 4);
        w.push(KindId(2), 4);
        // Holds 1, 1, 2, 2.
        assert!((w.fraction(KindId(2)) - 0.5).abs() < 1e-12);
        assert_eq!(w.fraction(KindId(0)), 0.0);
    }
}
