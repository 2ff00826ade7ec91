//! The machine as data: behaviours, triggers, conditions, states and
//! transitions, and the checks a machine must pass (missing and
//! unreachable states).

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
}
