//! What a mission measures, and the report built from it.

use crate::id::PuckId;
pub use crate::mission::clock::EndReason;
use crate::mission::Mission;
pub use crate::world::RobotMetrics;
use serde::Serialize;

#[derive(Clone, Debug, PartialEq, Serialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
pub struct StateTime {
    pub state: String,
    pub seconds: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
pub struct RobotReport {
    pub id: usize,
    /// The kind it specialises in, or "any".
    pub speciality: String,
    /// Seconds from joining until it (last) entered Stop; if it never did, until it failed or the mission ended.
    pub foraging_time_s: f64,
    pub delivered: usize,
    pub distance_m: f64,
    /// Time lost to other robots (see `RobotMetrics::interference`).
    pub interference_s: f64,
    /// Time spent near other robots (see `RobotMetrics::proximity`).
    pub proximity_s: f64,
    pub conflicts: usize,
    pub claims: usize,
    /// Targets given up as unreachable (their tasks went back to the pool).
    pub abandoned: usize,
    /// Messages its allocation strategy sent (bids, broadcasts; docs/allocation.md).
    pub messages: u64,
    pub failed: bool,
    pub time_in_state_s: Vec<StateTime>,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
pub struct Delivery {
    pub time_s: f64,
    pub robot: usize,
    pub puck: usize,
    pub kind: String,
    pub home: String,
}

/// Deliveries of one kind per simulated minute.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
pub struct KindThroughput {
    pub kind: String,
    pub delivered: usize,
    pub per_min: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
pub struct MissionReport {
    /// `complete` (forage every puck once) or `continuous` (delivered pucks
    /// respawn; the mission runs to max_time).
    pub mission: crate::scenario::MissionMode,
    /// Whether the mission finished: every puck was delivered. A run that
    /// did not (it hit `max_time`, stalled, lost every robot, or is a
    /// continuous mission) has no completion time: only a lower bound,
    /// `end_time_s`. Averaging its end time as a completion time would bias
    /// the mean, so it is marked here and in every table.
    pub finished: bool,
    /// Time of the last delivery when the mission finished; `None` (JSON
    /// `null`, an empty CSV cell, NaN in pandas) when it did not.
    pub completion_time_s: Option<f64>,
    /// When the simulation stopped.
    pub end_time_s: f64,
    /// The dissertation's "Total": the sum of the per-robot foraging times.
    pub total_foraging_time_s: f64,
    pub pucks: usize,
    pub delivered: usize,
    pub undelivered: usize,
    pub wrong_home_deliveries: usize,
    pub conflicts: usize,
    /// Robot-seconds lost to other robots, summed over the team.
    pub interference_s: f64,
    /// Robot-seconds spent near other robots, summed over the team.
    pub proximity_s: f64,
    pub distance_m: f64,
    /// Messages the allocation strategy sent, team-wide.
    pub messages: u64,
    pub robots: usize,
    pub failed_robots: usize,
    pub steps: u64,
    pub end_reason: EndReason,
    /// Delivered pucks that came back as new ones (continuous missions).
    pub respawned: usize,
    /// Deliveries per simulated minute over the whole mission (0 to
    /// end_time_s): the main measure of a continuous mission.
    pub throughput_per_min: f64,
    /// The same per kind, in `[[kinds]]` order.
    pub throughput_by_kind: Vec<KindThroughput>,
}

/// The version of forage's output formats: this report as JSON, and the
/// results folder's CSV files and manifest (docs/experiments.md). Bumped
/// when a field or column changes meaning, type or goes away.
/// 2: `time_in_state` long form (`robot_states.csv`), floats always as
/// floats, the time series.
/// 3: `finished`; `completion_time_s` null (empty) for a run that did not
/// finish, where it used to be the end time; times rounded to the step's
/// decimals.
pub const SCHEMA_VERSION: u32 = 3;

/// The full result of one mission, as `forage run --json` prints it.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
pub struct Report {
    /// The version of forage's output formats (see `SCHEMA_VERSION`).
    pub schema_version: u32,
    pub scenario: String,
    pub seed: u64,
    pub dt: f64,
    pub mission: MissionReport,
    pub robots: Vec<RobotReport>,
    /// The delivery curve: every delivery in time order.
    pub deliveries: Vec<Delivery>,
    /// Events that could not be carried out as written.
    pub warnings: Vec<String>,
    /// The time series, when the scenario's `output.every` asked for one.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub series: Option<crate::mission::series::Series>,
}

/// The report of mission `m` as of now (final once it has ended):
/// everything it says is computed here, from the world and the log.
pub fn report(m: &Mission) -> Report {
    let w = &m.world;
    // Every time as the step makes it (380.4, not 380.40000000000003).
    let dt = m.scenario.dt;
    let t = |x: f64| crate::time::round(x, dt);
    let end = t(m.clock.time);
    let delivered = w
        .pucks
        .iter()
        .filter(|p| matches!(p.state, crate::world::PuckState::Delivered(_)))
        .count();
    // The delivery curve, from the log (which keeps ids, not names).
    let deliveries: Vec<Delivery> = m
        .log
        .deliveries()
        .iter()
        .map(|d| Delivery {
            time_s: t(d.time),
            robot: d.robot.index(),
            puck: d.puck.index(),
            kind: w.kinds[d.kind].clone(),
            home: w.homes[d.home].name.clone(),
        })
        .collect();
    let wrong = deliveries
        .iter()
        .filter(|d| {
            let p = &w.pucks[PuckId::new(d.puck)];
            w.homes.iter().any(|h| h.name == d.home && !h.accepts(p.kind))
        })
        .count();
    let robots: Vec<RobotReport> = w
        .robots
        .iter()
        .map(|r| {
            let m = &r.metrics;
            let until = m.failed_at.or(m.stopped_at).unwrap_or(end);
            RobotReport {
                id: r.id.index(),
                speciality: r.speciality.map_or("any".to_string(), |k| w.kinds[k].clone()),
                foraging_time_s: t(until - m.joined_at),
                delivered: m.delivered,
                distance_m: m.distance,
                interference_s: m.interference,
                proximity_s: t(m.proximity),
                conflicts: m.conflicts,
                claims: m.claims,
                abandoned: m.abandoned,
                messages: m.messages,
                failed: m.failed_at.is_some(),
                time_in_state_s: w
                    .fsa
                    .state_names
                    .iter()
                    .zip(r.time_in_state(end))
                    .map(|(s, secs)| StateTime {
                        state: s.clone(),
                        seconds: t(secs),
                    })
                    .collect(),
            }
        })
        .collect();
    let last_delivery = deliveries.last().map_or(0.0, |d| d.time_s);
    let finished = delivered == w.pucks.len();
    let per_min = |n: usize| if end > 0.0 { n as f64 * 60.0 / end } else { 0.0 };
    let mission = MissionReport {
        mission: m.scenario.mission,
        finished,
        completion_time_s: finished.then_some(last_delivery),
        end_time_s: end,
        total_foraging_time_s: t(robots.iter().map(|r| r.foraging_time_s).sum()),
        pucks: w.pucks.len(),
        delivered,
        undelivered: w.pucks.len() - delivered,
        wrong_home_deliveries: wrong,
        conflicts: robots.iter().map(|r| r.conflicts).sum(),
        // Interference is a fraction of a step's time: not rounded.
        interference_s: robots.iter().map(|r| r.interference_s).sum(),
        proximity_s: t(robots.iter().map(|r| r.proximity_s).sum()),
        distance_m: robots.iter().map(|r| r.distance_m).sum(),
        messages: robots.iter().map(|r| r.messages).sum(),
        robots: robots.len(),
        failed_robots: robots.iter().filter(|r| r.failed).count(),
        steps: m.clock.step,
        end_reason: m.clock.ended.unwrap_or(EndReason::MaxTime),
        respawned: m.schedule.respawned,
        throughput_per_min: per_min(deliveries.len()),
        throughput_by_kind: w
            .kinds
            .iter()
            .map(|k| {
                let n = deliveries.iter().filter(|d| &d.kind == k).count();
                KindThroughput {
                    kind: k.clone(),
                    delivered: n,
                    per_min: per_min(n),
                }
            })
            .collect(),
    };
    Report {
        schema_version: SCHEMA_VERSION,
        scenario: m.scenario.name.clone(),
        seed: m.scenario.seed,
        dt: m.scenario.dt,
        mission,
        robots,
        deliveries,
        warnings: m.warnings.clone(),
        series: m.series.as_ref().map(|r| {
            let mut series = r.series().clone();
            series.samples.iter_mut().for_each(|x| x.t_s = t(x.t_s));
            series
        }),
    }
}
