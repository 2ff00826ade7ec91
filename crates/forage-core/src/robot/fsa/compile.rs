//! A checked machine compiled for a mission: state indices, and each
//! condition a bit mask over the robot's facts plus lazy literals, so no
//! name is compared during the step.

use super::model::{Behaviour, Condition, Fsa, FsaError, Trigger};
use crate::id::KindId;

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
}
