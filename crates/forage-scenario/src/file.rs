//! The scenario file as written: every field optional where the format has a
//! default, so that validation (not deserialisation) reports what is missing
//! and every problem can be collected in one pass.
//!
//! Fields whose TOML type varies (`accepts`, `claims`, `home_detection_range`,
//! `robots.fsa`) have small hand-written `Deserialize` impls so that a wrong
//! type is still reported by the TOML layer with its exact span.

use schemars::{json_schema, JsonSchema, Schema, SchemaGenerator};
use serde::de::{self, Deserializer, MapAccess, SeqAccess, Visitor};
use serde::Deserialize;
use std::borrow::Cow;
use std::fmt;

/// An `[x, y]` pair; any other length is a type error at the array.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Point(pub [f64; 2]);

impl<'de> Deserialize<'de> for Point {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Point;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("an [x, y] pair of numbers")
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Point, A::Error> {
                let mut v: Vec<f64> = Vec::new();
                while let Some(x) = seq.next_element::<f64>()? {
                    v.push(x);
                }
                match v[..] {
                    [x, y] => Ok(Point([x, y])),
                    _ => Err(de::Error::invalid_length(v.len(), &self)),
                }
            }
        }
        d.deserialize_seq(V)
    }
}

/// A forage scenario file: the arena, puck kinds, homes, obstacles, pucks,
/// the team and its controller, allocation, timed events. Every field and
/// default is documented in docs/scenario-format.md.
#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
#[schemars(title = "forage scenario")]
pub struct ScenarioFile {
    pub name: Option<String>,
    pub description: Option<String>,
    pub seed: Option<i64>,
    pub dt: Option<f64>,
    pub max_time: Option<f64>,
    pub profile: Option<String>,
    /// `"complete"` or `"continuous"`.
    pub mission: Option<String>,
    /// `"carry"` or `"consume"` (continuous missions: the well-mixed world).
    pub pickup: Option<String>,
    pub arena: Option<ArenaFile>,
    pub physics: Option<PhysicsFile>,
    pub motion: Option<MotionFile>,
    #[serde(default)]
    pub kinds: Vec<KindFile>,
    #[serde(default)]
    pub homes: Vec<HomeFile>,
    #[serde(default)]
    pub obstacles: Vec<ObstacleFile>,
    #[serde(default)]
    pub pucks: Vec<PuckFile>,
    pub robots: Option<RobotsFile>,
    pub allocation: Option<AllocationFile>,
    #[serde(default)]
    pub events: Vec<EventFile>,
    pub scale: Option<ScaleFile>,
    pub output: Option<OutputFile>,
}

/// `[output]`: extra data a run records.
#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct OutputFile {
    /// Sample the time series every this many simulated seconds.
    pub every: Option<f64>,
}

/// `[scale]`: copies of the world side by side, for large teams.
#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ScaleFile {
    /// `[x, y]` tiles.
    pub tiles: Option<Vec<i64>>,
    /// At least this many tiles, as square as possible (instead of `tiles`).
    pub factor: Option<i64>,
    /// The whole team; default `robots.count` per tile.
    pub robots: Option<i64>,
}

#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ArenaFile {
    pub width: Option<f64>,
    pub height: Option<f64>,
    pub start: Option<Point>,
}

#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PhysicsFile {
    pub contacts: Option<String>,
    pub near_test: Option<String>,
    pub reach: Option<f64>,
    pub wall_clearance: Option<f64>,
    pub occlusion: Option<bool>,
    pub base_radius: Option<f64>,
    /// With `contacts = "solid"`: `false` lets robots pass through each
    /// other (walls and obstacles stay solid).
    pub robot_collisions: Option<bool>,
}

#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct MotionFile {
    pub kinematics: Option<String>,
    pub max_turn_rate: Option<f64>,
    pub goal_gain: Option<f64>,
    pub avoid_gain: Option<f64>,
    pub sphere_of_influence: Option<f64>,
    pub safety_margin: Option<f64>,
    pub wander_gain: Option<f64>,
    pub wander_persistence: Option<i64>,
    /// `false`: avoidance reads walls and obstacles only, not other robots.
    pub avoid_robots: Option<bool>,
}

#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct KindFile {
    pub name: Option<String>,
    #[serde(alias = "color")]
    pub colour: Option<String>,
}

#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct HomeFile {
    pub name: Option<String>,
    /// A disc home's centre (with `radius`).
    pub position: Option<Point>,
    pub radius: Option<f64>,
    /// A rectangular home instead of `position`.
    pub rect: Option<RectFile>,
    pub accepts: Option<Accepts>,
}

#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ObstacleFile {
    pub circle: Option<CircleFile>,
    pub rect: Option<RectFile>,
}

#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct CircleFile {
    pub centre: Point,
    pub radius: f64,
}

#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RectFile {
    pub min: Point,
    pub max: Point,
}

/// A puck group's `region`: exactly one of `{ min, max }` (a rectangle),
/// `{ centre, radius }` (a disc) or `{ near, distance }` (around a home).
#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RegionFile {
    pub min: Option<Point>,
    pub max: Option<Point>,
    #[serde(alias = "center")]
    pub centre: Option<Point>,
    pub radius: Option<f64>,
    /// A home's name: the region is that home grown by `distance`.
    pub near: Option<String>,
    pub distance: Option<f64>,
}

#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PuckFile {
    pub kind: Option<String>,
    pub count: Option<i64>,
    pub positions: Option<Vec<Point>>,
    pub region: Option<RegionFile>,
    pub edge_margin: Option<f64>,
    pub shape: Option<String>,
    pub size: Option<f64>,
    pub radius: Option<f64>,
}

#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RobotsFile {
    pub count: Option<i64>,
    pub team: Option<String>,
    pub radius: Option<f64>,
    pub max_speed: Option<f64>,
    pub sensor_range: Option<f64>,
    /// MoveToObject heads for pucks within this range (default: `sensor_range`).
    pub target_range: Option<f64>,
    /// PickUp grasps the nearest puck whose edge is within this range of
    /// the robot's centre (default: its target, once `NearObject` holds).
    pub pickup_range: Option<f64>,
    pub field_of_view_deg: Option<f64>,
    pub home_detection_range: Option<StrOrNum>,
    pub capacity: Option<f64>,
    pub switch: Option<String>,
    pub stop_rule: Option<String>,
    pub fsa: Option<FsaSpec>,
}

#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct FsaFile {
    pub name: Option<String>,
    #[serde(default)]
    pub states: Vec<StateFile>,
    #[serde(default)]
    pub transitions: Vec<TransitionFile>,
}

#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct StateFile {
    pub name: String,
    #[serde(alias = "behavior")]
    pub behaviour: String,
}

#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct TransitionFile {
    pub from: String,
    pub to: String,
    pub when: String,
}

#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct AllocationFile {
    pub strategy: Option<String>,
    pub claims: Option<StrOrNum>,
    /// The observation model: "fair" or "nearest" (docs/allocation.md).
    pub observe: Option<String>,
    pub forget_s: Option<f64>,
    /// How long a count is remembered: "staggered" (`forget_s`, then forgotten at rate 1 / `forget_s`) or "fixed".
    pub expiry: Option<String>,
    pub threshold: Option<ThresholdFile>,
    pub lerman: Option<LermanFile>,
    pub alliance: Option<AllianceFile>,
    pub auction: Option<AuctionFile>,
}

/// `[allocation.threshold]` (docs/allocation.md).
#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ThresholdFile {
    pub theta: Option<f64>,
    pub spread: Option<f64>,
    pub adaptive: Option<bool>,
    pub learning: Option<f64>,
    pub forgetting: Option<f64>,
    pub min: Option<f64>,
    pub max: Option<f64>,
}

/// `[allocation.lerman]`.
#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct LermanFile {
    pub history: Option<i64>,
    pub observe_s: Option<f64>,
    /// When a robot considers switching: "sighting" or "step".
    pub decide: Option<String>,
    /// The transition function: "linear" or "step".
    pub rule: Option<String>,
    pub epsilon: Option<f64>,
    pub alpha: Option<f64>,
}

/// `[allocation.alliance]`.
#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct AllianceFile {
    pub fast_rate: Option<f64>,
    pub slow_rate: Option<f64>,
    pub threshold: Option<f64>,
    pub acquiescence_s: Option<f64>,
    pub broadcast_s: Option<f64>,
}

/// `[allocation.auction]` (also the bids of `optimal`).
#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct AuctionFile {
    pub method: Option<String>,
    pub value: Option<f64>,
    pub distance_cost: Option<f64>,
    pub epsilon: Option<f64>,
}

#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct EventFile {
    pub at: Option<f64>,
    pub add_pucks: Option<PuckFile>,
    pub add_obstacle: Option<ObstacleFile>,
    pub add_robots: Option<AddRobotsFile>,
    pub fail_robot: Option<i64>,
    /// A step change in the mix of kinds: kind name -> fraction.
    pub kind_fractions: Option<std::collections::BTreeMap<String, f64>>,
    /// With `kind_fractions`: re-draw the free pucks at once (default true).
    pub redraw_free: Option<bool>,
}

#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct AddRobotsFile {
    pub count: Option<i64>,
    pub near: Option<Point>,
}

/// A string keyword or a number (`claims`, `home_detection_range`).
#[derive(Debug, Clone, PartialEq)]
pub enum StrOrNum {
    Str(String),
    Num(f64),
}

impl<'de> Deserialize<'de> for StrOrNum {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = StrOrNum;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("a keyword string or a number")
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<StrOrNum, E> {
                Ok(StrOrNum::Str(v.to_string()))
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<StrOrNum, E> {
                Ok(StrOrNum::Num(v))
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<StrOrNum, E> {
                Ok(StrOrNum::Num(v as f64))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<StrOrNum, E> {
                Ok(StrOrNum::Num(v as f64))
            }
        }
        d.deserialize_any(V)
    }
}

/// `accepts = "all"`, `accepts = "red"` or `accepts = ["red", "green"]`.
#[derive(Debug, Clone, PartialEq)]
pub enum Accepts {
    One(String),
    List(Vec<String>),
}

impl<'de> Deserialize<'de> for Accepts {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Accepts;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("\"all\", a kind name, or a list of kind names")
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<Accepts, E> {
                Ok(Accepts::One(v.to_string()))
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Accepts, A::Error> {
                let mut v = Vec::new();
                while let Some(s) = seq.next_element::<String>()? {
                    v.push(s);
                }
                Ok(Accepts::List(v))
            }
        }
        d.deserialize_any(V)
    }
}

/// `fsa = "table-4.5"` or an inline machine under `[robots.fsa]`.
#[derive(Debug)]
pub enum FsaSpec {
    Name(String),
    Inline(FsaFile),
}

impl<'de> Deserialize<'de> for FsaSpec {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = FsaSpec;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("a built-in FSA name or a table with `states` and `transitions`")
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<FsaSpec, E> {
                Ok(FsaSpec::Name(v.to_string()))
            }
            fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<FsaSpec, A::Error> {
                FsaFile::deserialize(de::value::MapAccessDeserializer::new(map)).map(FsaSpec::Inline)
            }
        }
        d.deserialize_any(V)
    }
}

// JSON Schema of the types with hand-written `Deserialize` impls: what
// they accept, for `forage schema scenario` and editor completion.

impl JsonSchema for Point {
    fn schema_name() -> Cow<'static, str> {
        "Point".into()
    }
    fn json_schema(_: &mut SchemaGenerator) -> Schema {
        json_schema!({
            "description": "An [x, y] position in metres.",
            "type": "array",
            "items": { "type": "number" },
            "minItems": 2,
            "maxItems": 2
        })
    }
}

impl JsonSchema for StrOrNum {
    fn schema_name() -> Cow<'static, str> {
        "KeywordOrNumber".into()
    }
    fn json_schema(_: &mut SchemaGenerator) -> Schema {
        json_schema!({
            "description": "A keyword or a number.",
            "type": ["string", "number"]
        })
    }
}

impl JsonSchema for Accepts {
    fn schema_name() -> Cow<'static, str> {
        "Accepts".into()
    }
    fn json_schema(_: &mut SchemaGenerator) -> Schema {
        json_schema!({
            "description": "\"all\", a kind name, or a list of kind names.",
            "anyOf": [
                { "type": "string" },
                { "type": "array", "items": { "type": "string" } }
            ]
        })
    }
}

impl JsonSchema for FsaSpec {
    fn schema_name() -> Cow<'static, str> {
        "Fsa".into()
    }
    fn json_schema(generator: &mut SchemaGenerator) -> Schema {
        let inline = generator.subschema_for::<FsaFile>();
        json_schema!({
            "description": "A built-in machine's name (table-4.4, table-4.5, figure-4.3 ... figure-4.5) or an inline machine.",
            "anyOf": [{ "type": "string" }, inline]
        })
    }
}
