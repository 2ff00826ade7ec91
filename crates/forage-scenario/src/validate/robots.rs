//! `[robots]`: how many, the team, the body; the controller (`robots.fsa`,
//! `robots.stop_rule`) is checked in [`super::fsa`].

use super::checker::{Checker, Short};
use crate::file::{RobotsFile, StrOrNum};
use forage_core::scenario::{defaults, KindSpec, RobotBody, Switch, TeamKind};

/// The table itself and `robots.count`, the robots of one tile (`[scale]`
/// turns it into the team's size).
pub(super) fn count(c: &mut Checker, robots: Option<RobotsFile>) -> (RobotsFile, usize) {
    let rf = match robots {
        Some(r) => r,
        None => {
            c.err(
                "robots",
                "missing [robots] table; it needs at least `count`, e.g. [robots] count = 6",
            );
            RobotsFile {
                count: Some(1),
                team: None,
                radius: None,
                max_speed: None,
                sensor_range: None,
                target_range: None,
                pickup_range: None,
                field_of_view_deg: None,
                home_detection_range: None,
                capacity: None,
                switch: None,
                stop_rule: None,
                fsa: None,
            }
        }
    };
    if rf.count.is_none() {
        c.err("robots", "missing `count` (number of robots, >= 1)");
    }
    let per_tile = c.count("robots.count", rf.count, 1, 1);
    (rf, per_tile)
}

/// The team kind, the body and `switch`.
pub(super) fn body(c: &mut Checker, rf: &RobotsFile, missionlab: bool) -> (TeamKind, RobotBody, Switch) {
    let body_d = defaults::body();
    let team_kind = c.choice(
        "robots.team",
        rf.team.as_deref(),
        defaults::TEAM,
        &[
            ("homogeneous", TeamKind::Homogeneous),
            ("heterogeneous", TeamKind::Heterogeneous),
        ],
    );
    let radius = c.positive("robots.radius", rf.radius, body_d.radius);
    let max_speed = c.positive("robots.max_speed", rf.max_speed, body_d.max_speed);
    let sensor_default = if missionlab {
        defaults::MISSIONLAB_SENSOR_RANGE
    } else {
        body_d.sensor_range
    };
    let sensor_range = c.positive("robots.sensor_range", rf.sensor_range, sensor_default);
    let target_range = match rf.target_range {
        // MissionLab's MoveTo range, or the sensor's if that is longer: a
        // robot targets at least what it senses.
        None if missionlab => Some(defaults::MISSIONLAB_TARGET_RANGE.max(sensor_range)),
        None => None,
        Some(t) => {
            let t = c.positive("robots.target_range", Some(t), sensor_range);
            if t < sensor_range {
                c.err(
                    "robots.target_range",
                    format!(
                        "must be at least robots.sensor_range ({} m), got {t:?}: a robot would detect pucks MoveToObject cannot head for; leave it out to target what the robot senses, or use e.g. {} (MissionLab's MoveTo)",
                        Short(sensor_range),
                        defaults::MISSIONLAB_TARGET_RANGE
                    ),
                );
            }
            Some(t.max(sensor_range))
        }
    };
    let pickup_range = match rf.pickup_range {
        Some(p) => Some(c.positive("robots.pickup_range", Some(p), defaults::MISSIONLAB_PICKUP_RANGE)),
        None => missionlab.then_some(defaults::MISSIONLAB_PICKUP_RANGE),
    };
    let field_of_view = match rf.field_of_view_deg {
        None => body_d.field_of_view,
        Some(d) if !c.finite("robots.field_of_view_deg", d) => body_d.field_of_view,
        Some(d) if d <= 0.0 || d > 360.0 => {
            c.err(
                "robots.field_of_view_deg",
                format!("must be in (0, 360] degrees, got {d:?}"),
            );
            body_d.field_of_view
        }
        Some(360.0) => std::f64::consts::TAU,
        Some(d) => d.to_radians(),
    };
    let home_detection_range = match &rf.home_detection_range {
        None => body_d.home_detection_range,
        Some(StrOrNum::Str(s)) if s == "unlimited" => f64::INFINITY,
        Some(StrOrNum::Str(s)) => {
            c.err(
                "robots.home_detection_range",
                format!("must be \"unlimited\" or a number of metres > 0, got `{s}`"),
            );
            body_d.home_detection_range
        }
        Some(StrOrNum::Num(v)) => c.positive(
            "robots.home_detection_range",
            Some(*v),
            body_d.home_detection_range,
        ),
    };
    let capacity = c.positive("robots.capacity", rf.capacity, body_d.capacity);
    let switch = c.choice(
        "robots.switch",
        rf.switch.as_deref(),
        defaults::SWITCH,
        &[
            ("when_exhausted", Switch::WhenExhausted),
            ("never", Switch::Never),
        ],
    );
    let body = RobotBody {
        radius,
        max_speed,
        sensor_range,
        field_of_view,
        home_detection_range,
        capacity,
        target_range,
        pickup_range,
    };
    (team_kind, body, switch)
}

/// A heterogeneous team that never switches has a robot for every kind.
pub(super) fn check_coverage(
    c: &mut Checker,
    team_kind: TeamKind,
    switch: Switch,
    kinds: &[KindSpec],
    robot_count: usize,
) {
    if team_kind == TeamKind::Heterogeneous
        && switch == Switch::Never
        && !kinds.is_empty()
        && robot_count < kinds.len()
    {
        let k = &kinds[robot_count].name;
        c.err(
            "robots.count",
            format!(
                "a heterogeneous team of {robot_count} with switch = \"never\" leaves kind `{k}` with no robot; use at least {} robots or switch = \"when_exhausted\"",
                kinds.len()
            ),
        );
    }
}
