//! A validated mission description: everything the simulation needs, with
//! every default already filled in. The `forage-scenario` crate builds this
//! from TOML; tests and tools can also build it directly.

use crate::geom::{Obstacle, Rect, Region, Vec2};
use crate::id::{KindId, RobotId};
use crate::robot::fsa::Fsa;

#[derive(Clone, Debug, PartialEq)]
pub struct Scenario {
    pub name: String,
    pub description: String,
    pub seed: u64,
    /// Simulated seconds per step.
    pub dt: f64,
    /// The mission expires at this simulated time.
    pub max_time: f64,
    pub arena: Arena,
    pub physics: Physics,
    pub motion: MotionParams,
    pub kinds: Vec<KindSpec>,
    pub homes: Vec<HomeSpec>,
    pub obstacles: Vec<Obstacle>,
    pub pucks: Vec<PuckGroup>,
    pub robots: Team,
    pub allocation: AllocationSpec,
    pub events: Vec<Event>,
    /// When the mission ends and what a delivered puck does.
    pub mission: MissionMode,
    /// What a grasp does: carry the puck home, or (continuous missions
    /// only) consume it on the spot.
    pub pickup: Pickup,
    /// Copies of the world laid side by side (the scale generator): the
    /// arena, homes, obstacles, pucks and start point describe one tile;
    /// robots are dealt to the tiles' start points round-robin. Events use
    /// whole-arena coordinates and are not copied.
    pub tiles: Tiles,
    /// What a run records beyond its report.
    pub output: Output,
}

/// `[output]`: extra data a run records.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Output {
    /// Sample the time series ([`crate::mission::series`]) every this many simulated
    /// seconds; `None` records none.
    pub every: Option<f64>,
}

/// The mission mode.
// (`mission = "complete" | "continuous"`; named `Mission` in the report's
// schema, as it was before `mission::Mission` took the name.)
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[cfg_attr(feature = "schema", schemars(rename = "Mission"))]
#[serde(rename_all = "snake_case")]
pub enum MissionMode {
    /// The dissertation's missions: the pucks are foraged once; the mission
    /// ends when all are delivered and the robots have stopped (or at
    /// `max_time`). Completion time is the measure.
    Complete,
    /// Continuous foraging (Lerman et al. 2006, ARGoS's foraging loop): a
    /// delivered puck respawns at a random place in its group's region, so
    /// the number of pucks in play stays fixed; the mission runs to
    /// `max_time` and throughput (deliveries per minute) is the measure.
    Continuous,
}

/// What a robot does with a puck it grasps (`pickup`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Pickup {
    /// Carries it to a home that accepts its kind (the dissertation's task).
    #[default]
    Carry,
    /// Consumes it where it lay (continuous missions only), delivered to
    /// the first home accepting its kind, and it respawns as a delivered
    /// puck does: no trip home, the well-mixed world of Lerman's model.
    Consume,
}

impl MissionMode {
    pub fn name(self) -> &'static str {
        match self {
            MissionMode::Complete => "complete",
            MissionMode::Continuous => "continuous",
        }
    }
}

/// How many copies of the one-tile world, across and up.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Tiles {
    pub x: usize,
    pub y: usize,
}

impl Tiles {
    pub const ONE: Tiles = Tiles { x: 1, y: 1 };

    pub fn count(self) -> usize {
        self.x * self.y
    }

    /// The most nearly square tiling with at least `n` tiles.
    pub fn at_least(n: usize) -> Tiles {
        let x = (n.max(1) as f64).sqrt().ceil() as usize;
        let y = n.max(1).div_ceil(x);
        Tiles { x, y }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct Arena {
    pub width: f64,
    pub height: f64,
    /// Where robots start; they are placed around it without overlap.
    pub start: Vec2,
}

impl Arena {
    pub fn rect(&self) -> Rect {
        Rect {
            min: Vec2::ZERO,
            max: Vec2::new(self.width, self.height),
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Contacts {
    /// Bodies never interpenetrate (forage's default).
    Solid,
    /// Walls and obstacles are solid; robots pass through each other
    /// (`physics.robot_collisions = false`: MissionLab's simulator has no
    /// robot-robot collisions).
    StaticOnly,
    /// Robots pass through each other, obstacles and walls (MissionLab).
    None,
}

impl Contacts {
    /// Whether two robots' bodies block each other.
    pub fn robots_collide(self) -> bool {
        self == Contacts::Solid
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum NearTest {
    /// NearObject: the robot's edge within `reach` of the puck's edge;
    /// NearHome: the robot's centre inside the home circle.
    Gripper,
    /// MissionLab's IS_AT_GOAL: the robot's centre within `reach` of the
    /// puck's or home's edge, robot radius ignored.
    Edge,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Physics {
    pub contacts: Contacts,
    pub near_test: NearTest,
    /// Gripper reach / goal tolerance in metres (0.1).
    pub reach: f64,
    /// With `Contacts::None`, robot centres are clamped this far inside the walls.
    pub wall_clearance: f64,
    /// Whether obstacles block the line of sight to pucks.
    pub occlusion: bool,
    /// A robot with nothing to carry that goes home returns to the home base
    /// (the start point) and counts as there within this many metres.
    pub base_radius: f64,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Kinematics {
    /// Moves in any direction; heading follows velocity.
    Holonomic,
    /// Drives forward only and turns at most `max_turn_rate` rad/s.
    Unicycle { max_turn_rate: f64 },
}

/// Motor-schema gains and parameters (docs/scenario-format.md, `[motion]`).
#[derive(Clone, Debug, PartialEq)]
pub struct MotionParams {
    pub kinematics: Kinematics,
    pub goal_gain: f64,
    pub avoid_gain: f64,
    /// Obstacles, walls and robots further than this (surface to surface) are ignored.
    pub sphere_of_influence: f64,
    /// Closer than this the avoid vector is at its maximum.
    pub safety_margin: f64,
    pub wander_gain: f64,
    /// Steps a wander direction is held before it is redrawn.
    pub wander_persistence: u32,
    /// Whether avoidance (and a parked robot's making way) reads other
    /// robots; without it only walls and obstacles repel (MissionLab's
    /// MoveTo avoids static obstacles only).
    pub avoid_robots: bool,
}

#[derive(Clone, Debug, PartialEq)]
pub struct KindSpec {
    pub name: String,
    /// Display colour, `#rrggbb`.
    pub colour: String,
}

#[derive(Clone, Debug, PartialEq)]
pub struct HomeSpec {
    pub name: String,
    /// Its area: a disc (the dissertation's homes) or a rectangle (a strip
    /// like ARGoS's nest). A robot delivers inside it.
    pub region: Region,
    /// `None` accepts every kind.
    pub accepts: Option<Vec<KindId>>,
}

impl HomeSpec {
    pub fn accepts(&self, kind: KindId) -> bool {
        self.accepts.as_ref().is_none_or(|k| k.contains(&kind))
    }

    /// A disc home of `radius` at `position` accepting every kind.
    pub fn disc(name: &str, position: Vec2, radius: f64) -> HomeSpec {
        HomeSpec {
            name: name.to_string(),
            region: Region::Disc {
                centre: position,
                radius,
            },
            accepts: None,
        }
    }

    /// The disc's centre or the rectangle's middle.
    pub fn position(&self) -> Vec2 {
        self.region.centre()
    }

    /// Moves the home, shape unchanged, so that its centre is at `p`.
    pub fn place_at(&mut self, p: Vec2) {
        self.region = self.region.translated(p - self.region.centre());
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Shape {
    Circle,
    Square,
    Triangle,
}

impl Shape {
    pub fn name(self) -> &'static str {
        match self {
            Shape::Circle => "circle",
            Shape::Square => "square",
            Shape::Triangle => "triangle",
        }
    }
}

/// Pucks of one kind, shape and size: at fixed positions, or `count` at random.
#[derive(Clone, Debug, PartialEq)]
pub struct PuckGroup {
    pub kind: KindId,
    pub shape: Shape,
    /// Compared with a robot's gripper capacity.
    pub size: f64,
    pub radius: f64,
    pub placement: Placement,
}

impl PuckGroup {
    /// How many pucks the group places.
    pub fn count(&self) -> usize {
        match &self.placement {
            Placement::At(ps) | Placement::Drawn { at: ps, .. } => ps.len(),
            Placement::Random { count, .. } => *count,
        }
    }

    /// The same group moved by `by` (used to copy a tile).
    pub fn translated(&self, by: Vec2) -> PuckGroup {
        let placement = match &self.placement {
            Placement::At(ps) => Placement::At(ps.iter().map(|&p| p + by).collect()),
            Placement::Random { count, region } => Placement::Random {
                count: *count,
                region: region.translated(by),
            },
            Placement::Drawn { at, from } => Placement::Drawn {
                at: at.iter().map(|&p| p + by).collect(),
                from: from.translated(by),
            },
        };
        PuckGroup {
            placement,
            ..self.clone()
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub enum Placement {
    At(Vec<Vec2>),
    /// Uniformly in the region (a rectangle or a disc), clear of
    /// obstacles, homes and other pucks.
    Random {
        count: usize,
        region: Region,
    },
    /// Random pucks already drawn (a scheduled event's, drawn when the
    /// mission is built): at these positions, from the region `from`,
    /// where a continuous mission respawns them.
    Drawn {
        at: Vec<Vec2>,
        from: Region,
    },
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TeamKind {
    /// Every robot takes every kind.
    Homogeneous,
    /// Robot i specialises in kind i mod (number of kinds).
    Heterogeneous,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Switch {
    /// A specialist stays idle once its kind is gone.
    Never,
    /// A specialist takes other kinds once no free puck of its own kind is left.
    WhenExhausted,
}

/// The body and sensors every robot of the team shares.
#[derive(Clone, Debug, PartialEq)]
pub struct RobotBody {
    pub radius: f64,
    pub max_speed: f64,
    pub sensor_range: f64,
    /// Full field of view in radians (2*pi = all around).
    pub field_of_view: f64,
    /// Homes within this range are detected; infinite = always known.
    pub home_detection_range: f64,
    /// Largest puck size the gripper can lift.
    pub capacity: f64,
    /// MoveToObject chooses its target among the pucks within this range
    /// (centre to centre, the same tests as sensing otherwise), while
    /// `DetectObject` still reads `sensor_range` (MissionLab's MoveTo heads
    /// for the closest object within 1000 m; its Detect sees 15 m).
    /// `None`: the pucks within `sensor_range`.
    pub target_range: Option<f64>,
    /// PickUp grasps the nearest puck the robot may take whose edge lies
    /// within this many metres of the robot's centre, its target or not
    /// (MissionLab's PickUp: the closest object within 1.0 m). `None`:
    /// PickUp grasps its target once `NearObject` holds.
    pub pickup_range: Option<f64>,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Team {
    pub count: usize,
    pub kind: TeamKind,
    pub body: RobotBody,
    pub switch: Switch,
    /// The controller. A heterogeneous robot runs the same machine; its kind
    /// restriction lives in allocation (what it may take), so `DetectObject`
    /// means "a puck this robot may take now" and `switch` can widen it.
    pub fsa: Fsa,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Claims {
    /// A global task board: a claimed puck is invisible to every other robot.
    Global,
    /// A claim is seen only by robots within this many metres of the claimer.
    Range(f64),
    /// No claims: robots may chase the same puck; the first grasp wins.
    None,
}

/// The task-allocation scheme (`allocation.strategy`); docs/allocation.md
/// describes each one's model, parameters and source.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Strategy {
    /// Algorithms 3.1 / 3.2 with the MaxPriority rules I and II.
    MaxPriority,
    /// A uniformly random visible free task of an allowed kind.
    Random,
    /// Response thresholds (Bonabeau et al. 1996; Krieger & Billeter 2000).
    Threshold,
    /// History-window kind switching (Lerman, Jones, Galstyan & Mataric 2006).
    Lerman,
    /// Parker's ALLIANCE: impatience and acquiescence motivations.
    Alliance,
    /// Market allocation: sequential greedy or Bertsekas auctions.
    Auction,
    /// Centralised optimal assignment (Hungarian): an upper reference.
    Optimal,
    /// An allocator the program embedding forage supplies
    /// ([`crate::Simulation::with_allocator`]): the Python module's
    /// `choose(robot, candidates)` objects. Not in [`Strategy::ALL`] (the
    /// CLI, sweeps and comparisons have none to supply).
    Python,
}

impl Strategy {
    /// Every built-in strategy, in the order docs and reports list them.
    pub const ALL: [Strategy; 7] = [
        Strategy::MaxPriority,
        Strategy::Random,
        Strategy::Threshold,
        Strategy::Lerman,
        Strategy::Alliance,
        Strategy::Auction,
        Strategy::Optimal,
    ];

    /// The `allocation.strategy` value that selects it.
    pub fn name(self) -> &'static str {
        match self {
            Strategy::MaxPriority => "max_priority",
            Strategy::Random => "random",
            Strategy::Threshold => "threshold",
            Strategy::Lerman => "lerman",
            Strategy::Alliance => "alliance",
            Strategy::Auction => "auction",
            Strategy::Optimal => "optimal",
            Strategy::Python => "python",
        }
    }

    /// Every value `allocation.strategy` accepts: the built-ins, then the
    /// strategies an embedding program supplies.
    pub const SELECTABLE: [Strategy; 8] = [
        Strategy::MaxPriority,
        Strategy::Random,
        Strategy::Threshold,
        Strategy::Lerman,
        Strategy::Alliance,
        Strategy::Auction,
        Strategy::Optimal,
        Strategy::Python,
    ];

    /// Whether forage-core has an allocator for it (otherwise the embedding
    /// program must supply one).
    pub fn is_builtin(self) -> bool {
        self != Strategy::Python
    }

    /// The strategy an `allocation.strategy` value names.
    pub fn from_name(name: &str) -> Option<Strategy> {
        Strategy::SELECTABLE.into_iter().find(|s| s.name() == name)
    }
}

/// How an observing strategy counts what it sees (`allocation.observe`;
/// docs/allocation.md, "What a robot observes").
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Observe {
    /// Every distinct puck on the ground in view and every distinct
    /// teammate in sensor range, once per encounter, in any state; a
    /// counted one is remembered for `forget_s` and only then counted again.
    Fair,
    /// The model before the fair one (kept so old results rerun): only the
    /// nearest candidate puck (so only while looking for one) and the
    /// nearest teammate showing a kind, each again after `observe_s`.
    Nearest,
}

/// How long the fair model remembers a counted puck or teammate
/// (`allocation.expiry`; docs/allocation.md, "What a robot observes").
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Expiry {
    /// At least `forget_s`, then forgotten at the rate 1 / `forget_s` (a
    /// draw for each count from the robot's own stream; mean 2 `forget_s`):
    /// one pass is still one sighting, and what stays in view is counted
    /// again on each robot's own clock, so a robot's sightings come as the
    /// Poisson stream Lerman's rate equation assumes, not in lock-step.
    Staggered,
    /// Exactly `forget_s` (the model before): with the whole arena in
    /// view every robot re-counts everything in the same step.
    Fixed,
}

#[derive(Clone, Debug, PartialEq)]
pub struct AllocationSpec {
    pub strategy: Strategy,
    pub claims: Claims,
    /// The observation model shared by the strategies that observe.
    pub observe: Observe,
    /// With `Observe::Fair`: seconds a robot remembers a puck or teammate
    /// it counted; within them it is not counted again.
    pub forget_s: f64,
    /// Whether that memory lasts exactly `forget_s` or a random time past it.
    pub expiry: Expiry,
    /// Parameters of each strategy (`[allocation.threshold]` etc.); only the
    /// selected strategy's are used.
    pub threshold: ThresholdParams,
    pub lerman: LermanParams,
    pub alliance: AllianceParams,
    pub auction: AuctionParams,
}

impl AllocationSpec {
    /// `strategy` with `claims` and every parameter at its default.
    pub fn new(strategy: Strategy, claims: Claims) -> AllocationSpec {
        AllocationSpec {
            strategy,
            claims,
            observe: defaults::OBSERVE,
            forget_s: defaults::FORGET_S,
            expiry: defaults::EXPIRY,
            threshold: ThresholdParams::default(),
            lerman: LermanParams::default(),
            alliance: AllianceParams::default(),
            auction: AuctionParams::default(),
        }
    }
}

/// Response thresholds (`[allocation.threshold]`).
#[derive(Clone, Debug, PartialEq)]
pub struct ThresholdParams {
    /// Initial threshold theta, in pucks seen (the stimulus's unit).
    pub theta: f64,
    /// Each robot's initial thresholds are drawn uniformly from
    /// theta * [1 - spread, 1 + spread] (0 = all equal).
    pub spread: f64,
    /// Adaptive thresholds (Theraulaz, Bonabeau & Deneubourg 1998): a
    /// threshold falls by `learning` per second while the robot works on
    /// that kind and rises by `forgetting` per second otherwise.
    pub adaptive: bool,
    pub learning: f64,
    pub forgetting: f64,
    /// Bounds of adaptive thresholds.
    pub min: f64,
    pub max: f64,
}

impl Default for ThresholdParams {
    fn default() -> Self {
        defaults::threshold()
    }
}

/// Lerman et al.'s history window and switching rule (`[allocation.lerman]`).
#[derive(Clone, Debug, PartialEq)]
pub struct LermanParams {
    /// Observations of puck kinds, and of other robots' kinds, remembered (h).
    pub history: usize,
    /// Seconds after which the same puck or teammate, still the nearest in
    /// view, counts as a new observation (so a robot that keeps seeing the
    /// last puck of another kind still learns of it).
    pub observe_s: f64,
    /// When a robot considers switching: with each sighting (the rate
    /// equation's decision process) or once per step that brought any.
    pub decide: LermanDecide,
    /// The transition function's shape (docs/allocation.md).
    pub rule: LermanRule,
    /// The transition function's floor epsilon (a switch probability even
    /// without a deficit, so robots keep sampling the other kind).
    pub epsilon: f64,
    /// The transition function's gain alpha.
    pub alpha: f64,
}

impl LermanParams {
    /// The probability of switching to a kind whose deficit in the robot's
    /// window is `d = m - n` (fraction of remembered pucks of that kind
    /// minus fraction of remembered robots on it).
    pub fn switch_probability(&self, d: f64) -> f64 {
        let f = match self.rule {
            LermanRule::Linear => self.epsilon + self.alpha * d,
            LermanRule::Step => self.epsilon + if d > 0.0 { self.alpha } else { 0.0 },
        };
        f.clamp(0.0, 1.0)
    }
}

/// When Lerman's robot considers switching (`allocation.lerman.decide`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LermanDecide {
    /// Once per sighting (puck or teammate), each entering its window
    /// first: decisions at the rate of observations, as the rate equation
    /// has them.
    Sighting,
    /// Once per step that brought at least one sighting, after all of
    /// them entered (the rule before).
    Step,
}

/// The shape of Lerman's transition function f(d), d = m - n.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LermanRule {
    /// f = epsilon + alpha d, clipped to [0, 1].
    Linear,
    /// f = epsilon + alpha when d > 0, epsilon otherwise.
    Step,
}

impl Default for LermanParams {
    fn default() -> Self {
        defaults::lerman()
    }
}

/// Parker's ALLIANCE (`[allocation.alliance]`).
#[derive(Clone, Debug, PartialEq)]
pub struct AllianceParams {
    /// Motivation growth per second for a kind no teammate reports.
    pub fast_rate: f64,
    /// Growth per second for a kind a teammate in range reports.
    pub slow_rate: f64,
    /// Motivation at which the robot takes the kind on.
    pub threshold: f64,
    /// Seconds without a delivery after which it gives the kind up.
    pub acquiescence_s: f64,
    /// Seconds between an active robot's broadcasts of its kind.
    pub broadcast_s: f64,
}

impl Default for AllianceParams {
    fn default() -> Self {
        defaults::alliance()
    }
}

/// Which auction `strategy = "auction"` runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AuctionKind {
    /// Sequential single-item: the best remaining bid wins, repeatedly.
    Greedy,
    /// Bertsekas's auction with epsilon complementary slackness.
    Bertsekas,
}

/// Market allocation (`[allocation.auction]`); `optimal` uses the same bids.
#[derive(Clone, Debug, PartialEq)]
pub struct AuctionParams {
    pub kind: AuctionKind,
    /// A task's value to any robot; a bid is value - distance_cost * distance.
    pub value: f64,
    /// Cost per metre between the robot (its home, when at one) and the puck.
    pub distance_cost: f64,
    /// Bertsekas's bid increment epsilon.
    pub epsilon: f64,
}

impl Default for AuctionParams {
    fn default() -> Self {
        defaults::auction()
    }
}

/// A change at simulated time `at`: one of the scenario's `[[events]]`
/// (or, in a mission's schedule, the same with its random pucks drawn).
#[derive(Clone, Debug, PartialEq)]
pub struct Event {
    pub at: f64,
    pub change: Change,
}

/// A change to a mission: what a scenario's timed event does, and what a
/// live change (the viewer's, the Python module's `inject`) does -- one
/// vocabulary, checked by the same rules (`mission::change::rules`) and
/// carried out by `mission::change::apply`.
#[derive(Clone, Debug, PartialEq)]
pub enum Change {
    AddPucks(PuckGroup),
    AddObstacle(Obstacle),
    /// Robots of the team's body and FSA, placed around `near` without overlap.
    AddRobots {
        count: usize,
        near: Vec2,
    },
    /// The robot stops where it is; its claimed or carried puck returns to the pool.
    FailRobot {
        robot: RobotId,
    },
    /// A step change in the mix of kinds (Lerman et al. 2006): from now on
    /// the pucks in play are kept at these fractions (one per kind, summing
    /// to 1): respawned pucks take the kind furthest below its share, and
    /// with `redraw` the free (unclaimed) pucks are re-drawn at once.
    SetKindFractions {
        fractions: Vec<f64>,
        redraw: bool,
    },
}

/// Every default of the scenario format, in one table: the TOML layer fills
/// absent fields from it, tests and tools build scenarios from it, and
/// docs/scenario-format.md states the same values (a test in forage-scenario
/// checks the document against the behaviour).
pub mod defaults;
