//! The built-in machines: the dissertation's (Tables 4.4/4.5, Figures
//! 4.3-4.5), with the rule for stopping for good.

use super::model::{Behaviour, Condition, Fsa, State, Transition};

/// When a robot of a built-in machine stops foraging for good.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum StopRule {
    /// The dissertation's rule (section 3.3, Deliver Object: "If the
    /// DetectObject=0 then robot moves to stop state"; Figure 4.4: "if robot
    /// not detect any object, it MoveTo Home_Base and stop the foraging"):
    /// after a delivery, a robot that sees no puck it may take within its
    /// sensor range returns to the home base and stops for good. A robot
    /// still wandering when no puck it may take is left anywhere does the
    /// same, so that it does not wander until `max_time`.
    Local,
    /// forage's original rule: a robot stops once no free puck it may take
    /// is left anywhere in the mission (a global count), and a stopped
    /// robot resumes when one appears again. The thesis reproduction's
    /// reading of section 3.3: with MissionLab's 15 m detection the local
    /// one leaves pucks out of sight, while the dissertation's missions
    /// finish (docs/experiments.md).
    Global,
}

impl StopRule {
    pub const ALL: [StopRule; 2] = [StopRule::Local, StopRule::Global];

    pub fn name(self) -> &'static str {
        match self {
            StopRule::Local => "local",
            StopRule::Global => "global",
        }
    }
}

/// The built-in machines (with the global stop rule): name, what it is,
/// and the FSA.
pub fn library() -> Vec<(&'static str, &'static str, Fsa)> {
    library_with(StopRule::Global)
}

/// The built-in machines with the given stop rule.
pub fn library_with(stop: StopRule) -> Vec<(&'static str, &'static str, Fsa)> {
    vec![
        (
            "table-4.4",
            "Figure 4.1 / Table 4.4: homogeneous robot, one home for every kind",
            dissertation_machine("table-4.4", stop),
        ),
        (
            "table-4.5",
            "Figure 4.2 / Table 4.5: homogeneous robot, one home per kind",
            dissertation_machine("table-4.5", stop),
        ),
        (
            "figure-4.3",
            "Figure 4.3: Robot_Red, specialised to red pucks and Home_Red",
            dissertation_machine("figure-4.3", stop).specialise("red"),
        ),
        (
            "figure-4.4",
            "Figure 4.4: Robot_Green, specialised to green pucks and Home_Green",
            dissertation_machine("figure-4.4", stop).specialise("green"),
        ),
        (
            "figure-4.5",
            "Figure 4.5: Robot_Blue, specialised to blue pucks and Home_Blue",
            dissertation_machine("figure-4.5", stop).specialise("blue"),
        ),
    ]
}

/// Looks a machine up in the built-in library (global stop rule).
pub fn builtin(name: &str) -> Option<Fsa> {
    builtin_with(name, StopRule::Global)
}

/// Looks a machine up in the built-in library, with the given stop rule.
pub fn builtin_with(name: &str, stop: StopRule) -> Option<Fsa> {
    library_with(stop)
        .into_iter()
        .find(|(n, _, _)| *n == name)
        .map(|(_, _, f)| f)
}

/// Tables 4.4 and 4.5 as one machine: which home MoveToHome and NearHome
/// mean follows from the homes' `accepts`, so one home for all kinds and one
/// home per kind differ in the world, not in the controller. When the robot
/// is done (see [`StopRule`]) it returns to the home base and stops (Figure
/// 4.4's text: "it MoveTo Home_Base and stop"); parking at the base rather
/// than in a home keeps finished robots from blocking deliveries. A robot
/// that cannot reach the crowded base within 60 s stops where it is. With
/// the global rule a stopped robot resumes if new tasks appear; with the
/// local rule it has stopped for good.
fn dissertation_machine(name: &str, stop: StopRule) -> Fsa {
    use Behaviour::*;
    let states = [
        ("Start", Start),
        ("WanderForObject", WanderForObject),
        ("MoveToObject", MoveToObject),
        ("PickUp", PickUp),
        ("WanderForHome", WanderForHome),
        ("MoveToHome", MoveToHome),
        ("PutIn", PutIn),
        ("ReturnHome", MoveToHome),
        ("Stop", Stop),
    ];
    let mut t = vec![
        ("Start", "WanderForObject", "Always"),
        ("WanderForObject", "MoveToObject", "DetectObject"),
        ("WanderForObject", "ReturnHome", "NoTaskLeft"),
        ("MoveToObject", "PickUp", "DetectObject & NearObject"),
        ("MoveToObject", "WanderForObject", "!DetectObject"),
        ("PickUp", "MoveToHome", "HoldingObject & DetectHome"),
        ("PickUp", "WanderForHome", "HoldingObject & !DetectHome"),
        ("PickUp", "WanderForObject", "!HoldingObject"),
        ("WanderForHome", "MoveToHome", "HoldingObject & DetectHome"),
        ("MoveToHome", "PutIn", "HoldingObject & DetectHome & NearHome"),
        ("MoveToHome", "WanderForHome", "HoldingObject & !DetectHome"),
    ];
    match stop {
        StopRule::Global => t.extend([
            ("PutIn", "WanderForObject", "!HoldingObject"),
            ("ReturnHome", "MoveToObject", "DetectObject"),
            ("ReturnHome", "Stop", "NearHome"),
            ("ReturnHome", "Stop", "Timer(60)"),
            ("Stop", "WanderForObject", "TaskAvailable"),
        ]),
        StopRule::Local => t.extend([
            ("PutIn", "ReturnHome", "!HoldingObject & !DetectObject"),
            ("PutIn", "WanderForObject", "!HoldingObject"),
            ("ReturnHome", "Stop", "NearHome"),
            ("ReturnHome", "Stop", "Timer(60)"),
        ]),
    }
    Fsa {
        name: match stop {
            StopRule::Global => name.to_string(),
            StopRule::Local => format!("{name} (local stop)"),
        },
        states: states
            .iter()
            .map(|(n, b)| State {
                name: n.to_string(),
                behaviour: *b,
            })
            .collect(),
        transitions: t
            .iter()
            .map(|(a, b, c)| Transition {
                from: a.to_string(),
                to: b.to_string(),
                when: Condition::parse(c).expect("built-in conditions parse"),
            })
            .collect(),
    }
}
