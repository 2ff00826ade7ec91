//! `robots.fsa` and `robots.stop_rule`: the robots' controller, a built-in
//! machine by name or one written inline, checked as a machine and against
//! the kinds.

use super::checker::{list, Checker, Ctx};
use crate::file::FsaSpec;
use forage_core::fsa::{self, Behaviour, Condition, Fsa, FsaError, State, StopRule, Transition, Trigger};
use forage_core::scenario::defaults;

/// The machine the robots run; `n_homes` picks the default one.
pub(super) fn check(
    c: &mut Checker,
    stop: Option<&str>,
    spec: Option<FsaSpec>,
    ctx: &Ctx,
    n_homes: usize,
) -> Fsa {
    let stop_rule = stop_rule(c, stop, spec.as_ref());
    build_fsa(c, spec, ctx, n_homes, stop_rule)
}

/// `robots.stop_rule`: which variant of a built-in machine the robots run
/// (see [`StopRule`]). An inline machine says when to stop in its own
/// transitions, so the field would be ignored there: that is an error.
fn stop_rule(c: &mut Checker, v: Option<&str>, spec: Option<&FsaSpec>) -> StopRule {
    let rule = c.choice(
        "robots.stop_rule",
        v,
        defaults::STOP_RULE,
        &[("local", StopRule::Local), ("global", StopRule::Global)],
    );
    if v.is_some() && matches!(spec, Some(FsaSpec::Inline(_))) {
        c.err(
            "robots.stop_rule",
            "applies to the built-in machines only; an inline [robots.fsa] stops where its own transitions say \
             (for the local rule: PutIn -> ReturnHome when `!HoldingObject & !DetectObject`, and no transition out of Stop); \
             remove stop_rule or use a built-in fsa",
        );
    }
    rule
}

fn build_fsa(c: &mut Checker, spec: Option<FsaSpec>, ctx: &Ctx, n_homes: usize, stop: StopRule) -> Fsa {
    let default_name = defaults::fsa_name(n_homes);
    let fallback = || {
        fsa::builtin_with(default_name, stop).unwrap_or(Fsa {
            name: String::new(),
            states: vec![],
            transitions: vec![],
        })
    };
    let inline = match spec {
        None => return fallback(),
        Some(FsaSpec::Name(n)) => {
            let Some(f) = fsa::builtin_with(&n, stop) else {
                let names: Vec<&str> = fsa::library().iter().map(|(n, _, _)| *n).collect();
                c.err(
                    "robots.fsa",
                    format!("unknown built-in FSA `{n}`; valid: {}, or an inline [robots.fsa] table with states and transitions", list(&names)),
                );
                return fallback();
            };
            for (i, t) in f.transitions.iter().enumerate() {
                check_kinds(c, "robots.fsa", &t.when, ctx, Some(i));
            }
            return f;
        }
        Some(FsaSpec::Inline(f)) => f,
    };
    let names: Vec<&str> = Behaviour::ALL.iter().map(|b| b.name()).collect();
    let mut states = Vec::new();
    for (i, s) in inline.states.iter().enumerate() {
        let behaviour = match Behaviour::parse(&s.behaviour) {
            Some(b) => b,
            None => {
                c.err(
                    format!("robots.fsa.states[{i}].behaviour"),
                    format!("unknown behaviour `{}`; valid: {}", s.behaviour, list(&names)),
                );
                Behaviour::WanderForObject
            }
        };
        if s.name.trim().is_empty() {
            c.err(format!("robots.fsa.states[{i}].name"), "must not be empty");
        }
        states.push(State {
            name: s.name.clone(),
            behaviour,
        });
    }
    let mut transitions = Vec::new();
    for (i, t) in inline.transitions.iter().enumerate() {
        let wp = format!("robots.fsa.transitions[{i}].when");
        let when = match Condition::parse(&t.when) {
            Ok(w) => {
                check_kinds(c, &wp, &w, ctx, None);
                w
            }
            Err(e) => {
                c.err(&wp, e);
                Condition(vec![])
            }
        };
        transitions.push(Transition {
            from: t.from.clone(),
            to: t.to.clone(),
            when,
        });
    }
    let f = Fsa {
        name: inline
            .name
            .unwrap_or_else(|| defaults::INLINE_FSA_NAME.to_string()),
        states,
        transitions,
    };
    for e in f.check() {
        let path = match &e {
            FsaError::NoStates | FsaError::NoStop => "robots.fsa.states".to_string(),
            FsaError::DuplicateState { state, .. } => format!("robots.fsa.states[{state}].name"),
            FsaError::Unreachable { state, .. } => format!("robots.fsa.states[{state}]"),
            FsaError::MissingState { transition, end, .. } => {
                format!("robots.fsa.transitions[{transition}].{end}")
            }
        };
        c.err(path, e.to_string());
    }
    f
}

fn check_kinds(c: &mut Checker, path: &str, when: &Condition, ctx: &Ctx, builtin_transition: Option<usize>) {
    for l in &when.0 {
        if let Trigger::DetectObject(Some(k)) = &l.trigger {
            if ctx.kind(k).is_none() {
                let which = match builtin_transition {
                    Some(i) => format!("the built-in machine's transition {i}: "),
                    None => String::new(),
                };
                c.err(
                    path,
                    format!(
                        "{which}`DetectObject({k})` names unknown kind `{k}`; valid kinds: {}",
                        ctx.kinds_list()
                    ),
                );
                return;
            }
        }
    }
}
