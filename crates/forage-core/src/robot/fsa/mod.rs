//! The robot controller as data: a finite-state automaton whose states run
//! behaviours and whose transitions fire on triggers (MissionLab's CDL
//! missions; the dissertation's Figures 4.1-4.5 and Tables 4.4-4.5).

use crate::id::KindId;
use std::fmt;

/// What a robot does while in a state. Obstacle and robot avoidance is blended
/// into every moving behaviour, so it is not a state of its own.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Behaviour {
    Start,
    WanderForObject,
    MoveToObject,
    PickUp,
    WanderForHome,
    /// Go to the home for the carried puck; with nothing carried, back to the
    /// home base (the start point), where finished robots park.
    MoveToHome,
    PutIn,
    /// Done: the robot parks, moving only to make way for others.
    Stop,
}

impl Behaviour {
    pub const ALL: [Behaviour; 8] = [
        Behaviour::Start,
        Behaviour::WanderForObject,
        Behaviour::MoveToObject,
        Behaviour::PickUp,
        Behaviour::WanderForHome,
        Behaviour::MoveToHome,
        Behaviour::PutIn,
        Behaviour::Stop,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Behaviour::Start => "Start",
            Behaviour::WanderForObject => "WanderForObject",
            Behaviour::MoveToObject => "MoveToObject",
            Behaviour::PickUp => "PickUp",
            Behaviour::WanderForHome => "WanderForHome",
            Behaviour::MoveToHome => "MoveToHome",
            Behaviour::PutIn => "PutIn",
            Behaviour::Stop => "Stop",
        }
    }

    pub fn parse(s: &str) -> Option<Behaviour> {
        Behaviour::ALL.into_iter().find(|b| b.name() == s)
    }
}

impl fmt::Display for Behaviour {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// One perceptual or internal condition a transition can test.
#[derive(Clone, Debug, PartialEq)]
pub enum Trigger {
    /// Always true: the transition fires on the first step in the state.
    Always,
    /// The robot sees a puck it may take (of this kind, if given) or already has a target.
    DetectObject(Option<String>),
    /// The target puck is within gripper reach.
    NearObject,
    /// The gripper holds a puck.
    HoldingObject,
    /// A home for the carried puck is within detection range (carrying
    /// nothing: the home base, always known).
    DetectHome,
    /// The robot is at that home (or at the home base).
    NearHome,
    /// No free puck the robot may take is left anywhere in the mission.
    NoTaskLeft,
    /// Some free puck the robot may take exists (the negation of NoTaskLeft).
    TaskAvailable,
    /// The robot has been in the current state for at least this many seconds.
    Timer(f64),
}

impl Trigger {
    /// Parses one trigger name: `DetectObject`, `DetectObject(red)`, `Timer(30)`, ...
    pub fn parse(s: &str) -> Result<Trigger, String> {
        let s = s.trim();
        let (name, arg) = match s.find('(') {
            Some(i) if s.ends_with(')') => (s[..i].trim(), Some(s[i + 1..s.len() - 1].trim())),
            Some(_) => return Err(format!("`{s}` has an unclosed `(`")),
            None => (s, None),
        };
        let no_arg = |t: Trigger| match arg {
            None => Ok(t),
            Some(_) => Err(format!("trigger `{name}` takes no argument")),
        };
        match name {
            "Always" => no_arg(Trigger::Always),
            "DetectObject" => Ok(Trigger::DetectObject(
                arg.filter(|a| !a.is_empty()).map(str::to_string),
            )),
            "NearObject" => no_arg(Trigger::NearObject),
            "HoldingObject" => no_arg(Trigger::HoldingObject),
            "DetectHome" => no_arg(Trigger::DetectHome),
            "NearHome" => no_arg(Trigger::NearHome),
            "NoTaskLeft" => no_arg(Trigger::NoTaskLeft),
            "TaskAvailable" => no_arg(Trigger::TaskAvailable),
            "Timer" => {
                let a = arg.ok_or("trigger `Timer` needs seconds, e.g. `Timer(30)`")?;
                match a.parse::<f64>() {
                    Ok(v) if v.is_finite() && v >= 0.0 => Ok(Trigger::Timer(v)),
                    _ => Err(format!("`Timer({a})`: seconds must be a number >= 0")),
                }
            }
            _ => Err(format!(
                "unknown trigger `{name}`; valid: Always, DetectObject, DetectObject(KIND), \
                 NearObject, HoldingObject, DetectHome, NearHome, NoTaskLeft, TaskAvailable, Timer(SECONDS)"
            )),
        }
    }
}

impl fmt::Display for Trigger {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Trigger::Always => f.write_str("Always"),
            Trigger::DetectObject(None) => f.write_str("DetectObject"),
            Trigger::DetectObject(Some(k)) => write!(f, "DetectObject({k})"),
            Trigger::NearObject => f.write_str("NearObject"),
            Trigger::HoldingObject => f.write_str("HoldingObject"),
            Trigger::DetectHome => f.write_str("DetectHome"),
            Trigger::NearHome => f.write_str("NearHome"),
            Trigger::NoTaskLeft => f.write_str("NoTaskLeft"),
            Trigger::TaskAvailable => f.write_str("TaskAvailable"),
            Trigger::Timer(s) => write!(f, "Timer({s})"),
        }
    }
}

/// A trigger or its negation.
#[derive(Clone, Debug, PartialEq)]
pub struct Literal {
    pub negated: bool,
    pub trigger: Trigger,
}

/// A conjunction of literals, written `HoldingObject & !DetectHome`.
#[derive(Clone, Debug, PartialEq)]
pub struct Condition(pub Vec<Literal>);

impl Condition {
    pub fn parse(s: &str) -> Result<Condition, String> {
        let mut lits = Vec::new();
        for part in s.split('&') {
            let part = part.trim();
            if part.is_empty() {
                return Err(format!("empty term in condition `{s}`"));
            }
            let (negated, rest) = match part.strip_prefix('!') {
                Some(r) => (true, r),
                None => (false, part),
            };
            lits.push(Literal {
                negated,
                trigger: Trigger::parse(rest)?,
            });
        }
        Ok(Condition(lits))
    }

    /// Evaluates the condition with `eval` giving each trigger's truth.
    #[inline]
    pub fn holds(&self, mut eval: impl FnMut(&Trigger) -> bool) -> bool {
        self.0.iter().all(|l| eval(&l.trigger) != l.negated)
    }
}

impl fmt::Display for Condition {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, l) in self.0.iter().enumerate() {
            if i > 0 {
                f.write_str(" & ")?;
            }
            if l.negated {
                f.write_str("!")?;
            }
            write!(f, "{}", l.trigger)?;
        }
        Ok(())
    }
}

/// `from --when--> to`; transitions out of a state are tried in order and
/// the first whose condition holds fires.
#[derive(Clone, Debug, PartialEq)]
pub struct Transition {
    pub from: String,
    pub to: String,
    pub when: Condition,
}

#[derive(Clone, Debug, PartialEq)]
pub struct State {
    pub name: String,
    pub behaviour: Behaviour,
}

/// A controller. States are named by the user; each runs one behaviour.
/// The first state is the initial one.
#[derive(Clone, Debug, PartialEq)]
pub struct Fsa {
    pub name: String,
    pub states: Vec<State>,
    pub transitions: Vec<Transition>,
}

/// A structural fault in an FSA, with the index of what is wrong.
#[derive(Clone, Debug, PartialEq)]
pub enum FsaError {
    NoStates,
    DuplicateState {
        state: usize,
        name: String,
    },
    MissingState {
        transition: usize,
        end: &'static str,
        name: String,
    },
    Unreachable {
        state: usize,
        name: String,
    },
    NoStop,
}

impl fmt::Display for FsaError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            FsaError::NoStates => f.write_str("the FSA has no states; it needs at least a start state"),
            FsaError::DuplicateState { name, .. } => {
                write!(f, "state `{name}` is defined twice; state names must be unique")
            }
            FsaError::MissingState { end, name, .. } => write!(
                f,
                "transition {end} state `{name}`, which is not defined; define it under states or use an existing name"
            ),
            FsaError::Unreachable { name, .. } => write!(
                f,
                "state `{name}` is unreachable from the initial state; add a transition into it or remove it"
            ),
            FsaError::NoStop => f.write_str(
                "no state with behaviour Stop is reachable, so robots could never finish; add one",
            ),
        }
    }
}

/// The triggers a robot's perception answers with one bit each, gathered
/// once per robot and step into a [`Facts`] mask (see [`CompiledCondition`]).
pub mod fact {
    /// Set in every mask: `Always` is this bit, `!Always` its absence.
    pub const ALWAYS: u8 = 1;
    pub const NEAR_OBJECT: u8 = 1 << 1;
    pub const HOLDING_OBJECT: u8 = 1 << 2;
    pub const DETECT_HOME: u8 = 1 << 3;
    pub const NEAR_HOME: u8 = 1 << 4;
    /// `NoTaskLeft`; `TaskAvailable` is its absence.
    pub const NO_TASK_LEFT: u8 = 1 << 5;
}

/// One robot's [`fact`] bits this step.
pub type Facts = u8;

/// A trigger that takes more than a bit of perception: evaluated only when
/// the rest of its condition holds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Lazy {
    /// `DetectObject`: of any kind (`None`) or of the kind with this index
    /// (the name resolved when the machine is compiled, so the step
    /// compares no strings).
    DetectObject(Option<KindId>),
    Timer(f64),
}

/// A condition compiled for the step loop: it holds when the robot's facts
/// agree with `want` on the bits of `mask` and every lazy literal holds.
#[derive(Clone, Debug, PartialEq)]
pub struct CompiledCondition {
    pub mask: Facts,
    pub want: Facts,
    /// (trigger, negated), in the condition's order.
    pub lazy: Vec<(Lazy, bool)>,
}

impl CompiledCondition {
    /// Compiles `c`, with `DetectObject(kind)` resolved against `kinds`. A
    /// kind not among them (forage-scenario refuses one) is detected never.
    pub fn new(c: &Condition, kinds: &[String]) -> CompiledCondition {
        let (mut mask, mut want, mut lazy) = (0, 0, Vec::new());
        let mut never = false;
        for l in &c.0 {
            // The bit, and whether the trigger holds when the bit is set.
            let (bit, set_means) = match &l.trigger {
                Trigger::Always => (fact::ALWAYS, true),
                Trigger::NearObject => (fact::NEAR_OBJECT, true),
                Trigger::HoldingObject => (fact::HOLDING_OBJECT, true),
                Trigger::DetectHome => (fact::DETECT_HOME, true),
                Trigger::NearHome => (fact::NEAR_HOME, true),
                Trigger::NoTaskLeft => (fact::NO_TASK_LEFT, true),
                Trigger::TaskAvailable => (fact::NO_TASK_LEFT, false),
                Trigger::DetectObject(kind) => {
                    match kind.as_ref().map(|k| kinds.iter().position(|n| n == k)) {
                        None => lazy.push((Lazy::DetectObject(None), l.negated)),
                        Some(Some(k)) => lazy.push((Lazy::DetectObject(Some(KindId::new(k))), l.negated)),
                        // An unknown kind: the literal is constant.
                        Some(None) => never |= !l.negated,
                    }
                    continue;
                }
                Trigger::Timer(t) => {
                    lazy.push((Lazy::Timer(*t), l.negated));
                    continue;
                }
            };
            let value = if set_means != l.negated { bit } else { 0 };
            // `X & !X` never holds.
            never |= mask & bit != 0 && want & bit != value;
            mask |= bit;
            want |= value;
        }
        if never {
            // No mask has ALWAYS clear.
            return CompiledCondition {
                mask: fact::ALWAYS,
                want: 0,
                lazy: Vec::new(),
            };
        }
        CompiledCondition { mask, want, lazy }
    }

    /// Whether the condition holds for a robot with `facts`; `eval` gives
    /// a lazy trigger's truth.
    #[inline]
    pub fn holds(&self, facts: Facts, mut eval: impl FnMut(Lazy) -> bool) -> bool {
        facts & self.mask == self.want && self.lazy.iter().all(|&(t, negated)| eval(t) != negated)
    }
}

/// Compiled form used by the step loop: state indices instead of names,
/// conditions as bit masks.
#[derive(Clone, Debug)]
pub struct CompiledFsa {
    pub name: String,
    pub behaviours: Vec<Behaviour>,
    pub state_names: Vec<String>,
    /// Outgoing transitions per state, in order: (condition, target state).
    pub out: Vec<Vec<(CompiledCondition, usize)>>,
    /// Whether a robot in this state needs the pucks it can see this step:
    /// a condition tests DetectObject, or the state (or one it may enter)
    /// moves to an object and so allocates. Parked robots skip the search.
    pub looks_for_pucks: Vec<bool>,
}

impl Fsa {
    pub fn state_index(&self, name: &str) -> Option<usize> {
        self.states.iter().position(|s| s.name == name)
    }

    /// Every structural fault: duplicate or missing states, unreachable states, no Stop.
    pub fn check(&self) -> Vec<FsaError> {
        let mut errs = Vec::new();
        if self.states.is_empty() {
            return vec![FsaError::NoStates];
        }
        for (i, s) in self.states.iter().enumerate() {
            if self.states[..i].iter().any(|o| o.name == s.name) {
                errs.push(FsaError::DuplicateState {
                    state: i,
                    name: s.name.clone(),
                });
            }
        }
        for (i, t) in self.transitions.iter().enumerate() {
            if self.state_index(&t.from).is_none() {
                errs.push(FsaError::MissingState {
                    transition: i,
                    end: "from",
                    name: t.from.clone(),
                });
            }
            if self.state_index(&t.to).is_none() {
                errs.push(FsaError::MissingState {
                    transition: i,
                    end: "to",
                    name: t.to.clone(),
                });
            }
        }
        let reach = self.reachable();
        for (i, s) in self.states.iter().enumerate() {
            if !reach[i] && self.state_index(&s.name) == Some(i) {
                errs.push(FsaError::Unreachable {
                    state: i,
                    name: s.name.clone(),
                });
            }
        }
        let stop_reachable = self
            .states
            .iter()
            .enumerate()
            .any(|(i, s)| reach[i] && s.behaviour == Behaviour::Stop);
        if !stop_reachable {
            errs.push(FsaError::NoStop);
        }
        errs
    }

    fn reachable(&self) -> Vec<bool> {
        let mut reach = vec![false; self.states.len()];
        let mut stack = vec![0usize];
        reach[0] = true;
        while let Some(i) = stack.pop() {
            let name = &self.states[i].name;
            for t in self.transitions.iter().filter(|t| &t.from == name) {
                if let Some(j) = self.state_index(&t.to) {
                    if !reach[j] {
                        reach[j] = true;
                        stack.push(j);
                    }
                }
            }
        }
        reach
    }

    /// Compiles a checked FSA for a mission with these puck `kinds`; fails
    /// with the faults `check` reports.
    pub fn compile(&self, kinds: &[String]) -> Result<CompiledFsa, Vec<FsaError>> {
        let errs = self.check();
        if !errs.is_empty() {
            return Err(errs);
        }
        let mut out = vec![Vec::new(); self.states.len()];
        for t in &self.transitions {
            let (Some(a), Some(b)) = (self.state_index(&t.from), self.state_index(&t.to)) else {
                unreachable!("checked above")
            };
            out[a].push((&t.when, b));
        }
        let behaviours: Vec<Behaviour> = self.states.iter().map(|s| s.behaviour).collect();
        let looks_for_pucks = (0..self.states.len())
            .map(|i| {
                behaviours[i] == Behaviour::MoveToObject
                    || out[i].iter().any(|(c, to)| {
                        behaviours[*to] == Behaviour::MoveToObject
                            || c.0.iter().any(|l| matches!(l.trigger, Trigger::DetectObject(_)))
                    })
            })
            .collect();
        let out = out
            .into_iter()
            .map(|ts| {
                ts.into_iter()
                    .map(|(c, to)| (CompiledCondition::new(c, kinds), to))
                    .collect()
            })
            .collect();
        Ok(CompiledFsa {
            name: self.name.clone(),
            behaviours,
            state_names: self.states.iter().map(|s| s.name.clone()).collect(),
            out,
            looks_for_pucks,
        })
    }

    /// The same machine restricted to one kind: every `DetectObject` looks
    /// for that kind only (Figures 4.3-4.5 from Table 4.5's machine).
    pub fn specialise(&self, kind: &str) -> Fsa {
        let mut f = self.clone();
        f.name = format!("{}[{kind}]", self.name);
        for t in &mut f.transitions {
            for l in &mut t.when.0 {
                if let Trigger::DetectObject(None) = l.trigger {
                    l.trigger = Trigger::DetectObject(Some(kind.to_string()));
                }
            }
        }
        f
    }

    /// Graphviz DOT, one node per state labelled with its behaviour.
    pub fn to_dot(&self, graph_name: &str) -> String {
        let mut s = String::new();
        s.push_str(&format!("digraph \"{}\" {{\n", escape(graph_name)));
        s.push_str("  rankdir=LR;\n  node [shape=box, style=rounded];\n");
        self.dot_body(&mut s, "", "  ");
        s.push_str("}\n");
        s
    }

    /// The machine as one `subgraph cluster_...` of a larger DOT graph, so
    /// several robot groups' machines make one graph (one SVG with `dot`).
    /// Node ids are prefixed with `id/` to keep the groups apart; nodes are
    /// still labelled with the bare state names.
    pub fn to_dot_cluster(&self, id: &str, label: &str) -> String {
        let mut s = String::new();
        s.push_str(&format!(
            "  subgraph \"cluster_{}\" {{\n    label=\"{}\";\n",
            escape(id),
            escape(label)
        ));
        self.dot_body(&mut s, &format!("{id}/"), "    ");
        s.push_str("  }\n");
        s
    }

    /// Nodes then edges, node ids prefixed with `prefix`.
    fn dot_body(&self, s: &mut String, prefix: &str, indent: &str) {
        for (i, st) in self.states.iter().enumerate() {
            let shape = if st.behaviour == Behaviour::Stop {
                ", peripheries=2"
            } else {
                ""
            };
            let init = if i == 0 { ", penwidth=2" } else { "" };
            let label = if st.name == st.behaviour.name() {
                st.name.clone()
            } else {
                format!("{}\\n({})", st.name, st.behaviour)
            };
            s.push_str(&format!(
                "{indent}\"{}\" [label=\"{}\"{shape}{init}];\n",
                escape(&format!("{prefix}{}", st.name)),
                escape_keep_newline(&label)
            ));
        }
        for t in &self.transitions {
            s.push_str(&format!(
                "{indent}\"{}\" -> \"{}\" [label=\"{}\"];\n",
                escape(&format!("{prefix}{}", t.from)),
                escape(&format!("{prefix}{}", t.to)),
                escape(&t.when.to_string())
            ));
        }
    }
}

fn escape(s: &str) -> String {
    s.replace('\\', "\\\\").replace('"', "\\\"")
}
fn escape_keep_newline(s: &str) -> String {
    s.replace('"', "\\\"")
}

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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn builtins_are_well_formed() {
        for stop in StopRule::ALL {
            for (name, _, f) in library_with(stop) {
                assert!(f.check().is_empty(), "{name} ({stop:?}): {:?}", f.check());
            }
        }
    }

    #[test]
    fn the_local_stop_rule_stops_for_good_after_a_delivery_with_nothing_in_sight() {
        let f = builtin_with("table-4.5", StopRule::Local).unwrap();
        let from = |s: &str| -> Vec<String> {
            f.transitions
                .iter()
                .filter(|t| t.from == s)
                .map(|t| format!("{} -> {}", t.when, t.to))
                .collect()
        };
        assert_eq!(
            from("PutIn"),
            [
                "!HoldingObject & !DetectObject -> ReturnHome",
                "!HoldingObject -> WanderForObject"
            ]
        );
        // Stopped for good: no way out of Stop, and no detour on the way.
        assert!(from("Stop").is_empty());
        assert_eq!(from("ReturnHome"), ["NearHome -> Stop", "Timer(60) -> Stop"]);
        let g = builtin("table-4.5").unwrap();
        assert!(g
            .transitions
            .iter()
            .any(|t| t.from == "Stop" && t.when.to_string() == "TaskAvailable"));
        assert_eq!(builtin_with("table-4.5", StopRule::Global), builtin("table-4.5"));
    }

    #[test]
    fn conditions_round_trip() {
        let c = Condition::parse("HoldingObject & !DetectHome & Timer(2.5) & DetectObject(red)").unwrap();
        assert_eq!(
            c.to_string(),
            "HoldingObject & !DetectHome & Timer(2.5) & DetectObject(red)"
        );
        assert!(Condition::parse("Holding")
            .unwrap_err()
            .contains("unknown trigger `Holding`"));
        assert!(Condition::parse("NearHome(3)").is_err());
        assert!(Condition::parse("A &").is_err());
    }

    #[test]
    fn check_finds_missing_and_unreachable_states() {
        let mut f = builtin("table-4.4").unwrap();
        f.states.push(State {
            name: "Lonely".into(),
            behaviour: Behaviour::Stop,
        });
        f.transitions.push(Transition {
            from: "PutIn".into(),
            to: "Nowhere".into(),
            when: Condition::parse("Always").unwrap(),
        });
        let errs = f.check();
        assert!(errs.contains(&FsaError::Unreachable {
            state: 9,
            name: "Lonely".into()
        }));
        assert!(errs
            .iter()
            .any(|e| matches!(e, FsaError::MissingState { name, .. } if name == "Nowhere")));
    }

    /// A compiled condition holds exactly when the condition read trigger
    /// by trigger does: every conjunction of up to three literals (each
    /// trigger, negated or not, an unknown kind and contradictions
    /// included) under every combination of perception bits and lazy
    /// answers.
    #[test]
    fn compiled_conditions_agree_with_the_triggers() {
        let kinds = ["red".to_string(), "green".to_string()];
        let triggers = [
            "Always",
            "DetectObject",
            "DetectObject(red)",
            "DetectObject(green)",
            "DetectObject(blue)",
            "NearObject",
            "HoldingObject",
            "DetectHome",
            "NearHome",
            "NoTaskLeft",
            "TaskAvailable",
            "Timer(5)",
        ];
        let literals: Vec<String> = triggers
            .iter()
            .flat_map(|t| [t.to_string(), format!("!{t}")])
            .collect();
        let mut conditions: Vec<String> = literals.clone();
        for a in &literals {
            for b in &literals {
                conditions.push(format!("{a} & {b}"));
                for c in ["NearHome", "!DetectObject(red)", "Timer(5)"] {
                    conditions.push(format!("{a} & {b} & {c}"));
                }
            }
        }
        for text in &conditions {
            let cond = Condition::parse(text).unwrap();
            let compiled = CompiledCondition::new(&cond, &kinds);
            for bits in 0..32u8 {
                let facts = fact::ALWAYS | (bits << 1);
                for answers in 0..16u8 {
                    let on = |i: u8| answers & (1 << i) != 0;
                    let truth = |t: &Trigger| match t {
                        Trigger::Always => true,
                        Trigger::NearObject => facts & fact::NEAR_OBJECT != 0,
                        Trigger::HoldingObject => facts & fact::HOLDING_OBJECT != 0,
                        Trigger::DetectHome => facts & fact::DETECT_HOME != 0,
                        Trigger::NearHome => facts & fact::NEAR_HOME != 0,
                        Trigger::NoTaskLeft => facts & fact::NO_TASK_LEFT != 0,
                        Trigger::TaskAvailable => facts & fact::NO_TASK_LEFT == 0,
                        Trigger::DetectObject(None) => on(0),
                        Trigger::DetectObject(Some(k)) if k == "red" => on(1),
                        Trigger::DetectObject(Some(k)) if k == "green" => on(2),
                        Trigger::DetectObject(Some(_)) => false,
                        Trigger::Timer(_) => on(3),
                    };
                    let lazy = |t: Lazy| match t {
                        Lazy::DetectObject(None) => on(0),
                        Lazy::DetectObject(Some(KindId(0))) => on(1),
                        Lazy::DetectObject(Some(KindId(1))) => on(2),
                        Lazy::DetectObject(Some(k)) => panic!("kind {k} does not exist"),
                        Lazy::Timer(s) => {
                            assert_eq!(s, 5.0);
                            on(3)
                        }
                    };
                    assert_eq!(
                        compiled.holds(facts, lazy),
                        cond.holds(truth),
                        "`{text}`, facts {facts:#08b}, lazy answers {answers:#06b}"
                    );
                }
            }
        }
    }

    #[test]
    fn specialise_restricts_detect_object() {
        let f = builtin("figure-4.3").unwrap();
        assert!(f.to_dot("x").contains("DetectObject(red)"));
        assert!(!f.to_dot("x").contains("DetectObject\""));
    }
}
